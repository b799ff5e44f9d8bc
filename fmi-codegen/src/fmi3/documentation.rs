//! The FMI 3.0 documentation page: the FMU's one template (fmi2's codegen renders FMI 2.0's from
//! it) with FMI 3.0's function names, its interface section (types, the `time` variable, the
//! event indicators as variables) and the table of the FMI 3.0 variables, read from the
//! translated modelDescription so the page shows what the archive declares.

use quick_xml::events::Event;
use quick_xml::Reader;
use std::fmt::Write as _;

use crate::fmi2::{render_page, Page, Row};

use super::{attributes, get, Attrs};

/// The FMI 2.0 names the templates use, as FMI 3.0 spells them. A name with no counterpart
/// (`fmi2SetRealInputDerivatives`) or more than one (`fmi2SetInteger`: Int32 or, for an
/// enumeration, Int64) goes in a `<!--fmi2-->` block of the template with a `<!--fmi3-->` twin.
const RENAMES: [(&str, &str); 13] = [
    ("fmi2OK", "fmi3OK"),
    ("fmi2Warning", "fmi3Warning"),
    ("fmi2Error", "fmi3Error"),
    ("fmi2Fatal", "fmi3Fatal"),
    ("fmi2EnterInitializationMode", "fmi3EnterInitializationMode"),
    ("fmi2ExitInitializationMode", "fmi3ExitInitializationMode"),
    ("fmi2DoStep", "fmi3DoStep"),
    ("fmi2Reset", "fmi3Reset"),
    ("fmi2GetReal", "fmi3GetFloat64"),
    ("fmi2SetReal", "fmi3SetFloat64"),
    ("fmi2GetRealOutputDerivatives", "fmi3GetOutputDerivatives"),
    ("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
    ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
];

/// What the page needs of a translated modelDescription.
struct Fmi3Description {
    model_identifier: String,
    model_exchange: bool,
    /// The element name (`Float64`, `Int32`, `Enumeration`) and attributes of each variable.
    variables: Vec<(String, Attrs)>,
    /// The value references of the `<EventIndicator>`s of the structure, in order.
    event_indicators: Vec<String>,
}

fn read(xml: &str) -> Fmi3Description {
    let mut reader = Reader::from_str(xml);
    let (mut model_identifier, mut model_exchange) = (String::new(), false);
    let (mut variables, mut event_indicators, mut in_variables) = (Vec::new(), Vec::new(), false);
    loop {
        match reader.read_event().expect("the FMI 3.0 modelDescription is not well formed") {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) => {
                let (tag, attrs) = (e.name().as_ref().to_string(), attributes(&e));
                match tag.as_str() {
                    "ModelVariables" => in_variables = true,
                    "CoSimulation" => model_identifier = get(&attrs, "modelIdentifier").unwrap_or_default().to_owned(),
                    "ModelExchange" => model_exchange = true,
                    "EventIndicator" => event_indicators.push(get(&attrs, "valueReference").unwrap().to_owned()),
                    _ if in_variables => variables.push((tag, attrs)),
                    _ => {}
                }
            }
            Event::End(e) if e.name().as_ref() == "ModelVariables" => in_variables = false,
            _ => {}
        }
    }
    Fmi3Description { model_identifier, model_exchange, variables, event_indicators }
}

fn rows(d: &Fmi3Description) -> Vec<Row> {
    d.variables
        .iter()
        .map(|(element, attrs)| {
            let a = |k: &str| get(attrs, k).unwrap_or_default().to_owned();
            let causality = get(attrs, "causality").unwrap_or("local").to_owned();
            let variability = get(attrs, "variability").unwrap_or("continuous").to_owned();
            Row {
                name: a("name"),
                value_reference: a("valueReference"),
                causality,
                variability,
                type_name: get(attrs, "declaredType").unwrap_or(element).to_owned(),
                unit: a("unit"),
                display_unit: a("displayUnit"),
                start: a("start"),
                min: a("min"),
                max: a("max"),
                description: a("description"),
            }
        })
        .collect()
}

fn interface(d: &Fmi3Description) -> String {
    let interfaces = if d.model_exchange { "Co-Simulation and Model Exchange" } else { "Co-Simulation" };
    let instantiate = if d.model_exchange {
        "fmi3InstantiateCoSimulation and fmi3InstantiateModelExchange check"
    } else {
        "fmi3InstantiateCoSimulation checks"
    };
    let mut s = String::from("<h2>FMI 3.0 interface</h2>\n<ul>\n");
    writeln!(
        s,
        "<li>{interfaces}, <code>modelIdentifier</code> <code>{}</code>; {instantiate} the instantiation token (the GUID above).</li>",
        d.model_identifier
    )
    .unwrap();
    let has = |ty: &str| d.variables.iter().any(|(element, _)| element == ty);
    let mut types = vec!["<code>Float64</code> variables through fmi3GetFloat64 and fmi3SetFloat64".to_owned()];
    if has("Int32") {
        types.push("<code>Int32</code> through fmi3GetInt32 and fmi3SetInt32".into());
    }
    if has("Enumeration") {
        types.push("enumerations through fmi3GetInt64 and fmi3SetInt64 (FMI 3.0's enumerations are 64-bit)".into());
    }
    writeln!(s, "<li>Types: {}.</li>", types.join("; ")).unwrap();
    let (time, attrs) = d
        .variables
        .iter()
        .find(|(_, a)| get(a, "causality") == Some("independent"))
        .expect("FMI 3.0 has a time variable");
    let advance = if d.model_exchange {
        "fmi3DoStep advances it (Model Exchange: fmi3SetTime)"
    } else {
        "fmi3DoStep advances it"
    };
    writeln!(
        s,
        "<li>Time is the independent {time} variable <code>{}</code> (value reference {}, unit {}): fmi3EnterInitializationMode sets its start, {advance}.</li>",
        get(attrs, "name").unwrap(),
        get(attrs, "valueReference").unwrap(),
        get(attrs, "unit").unwrap_or("none"),
    )
    .unwrap();
    if !d.event_indicators.is_empty() {
        let names: Vec<String> = d
            .event_indicators
            .iter()
            .map(|vr| {
                let (_, a) = d.variables.iter().find(|(_, a)| get(a, "valueReference") == Some(vr)).unwrap();
                format!("<code>{}</code>", get(a, "name").unwrap())
            })
            .collect();
        writeln!(
            s,
            "<li>Event indicators: {} local <code>Float64</code> variables (value references {} to {}), each an <code>&lt;EventIndicator&gt;</code> of the <code>&lt;ModelStructure&gt;</code>, which fmi3GetEventIndicators returns in this order: {}.</li>",
            d.event_indicators.len(),
            d.event_indicators[0],
            d.event_indicators.last().unwrap(),
            names.join(", ")
        )
        .unwrap();
    }
    s.push_str("</ul>\n");
    s
}

/// The FMI 3.0 page of `template`, for the translated modelDescription `fmi3_xml`.
pub(super) fn page(template: &str, fmi3_xml: &str, guid: &str, version: &str) -> String {
    let d = read(fmi3_xml);
    let interfaces = if d.model_exchange { "Co-Simulation and Model Exchange" } else { "Co-Simulation" };
    let page = Page {
        standard: "fmi3",
        title: format!("FMI 3.0 {interfaces}"),
        interface: interface(&d),
        renames: &RENAMES,
        rows: rows(&d),
    };
    render_page(template, guid, version, &page)
}
