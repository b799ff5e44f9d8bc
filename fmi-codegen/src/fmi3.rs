//! The FMI 3.0 modelDescription of a model, generated from its FMI 2.0 one as fmi2's codegen
//! renders it from the model's single source: the same variables under the same names and
//! value references, so nothing about the interface is written twice.
//!
//! The translation (FMI 3.0, chapter 2.4): `guid` becomes `instantiationToken`; the interface
//! elements take FMI 3.0's capability names; `<SimpleType>` becomes `<EnumerationType>` (or
//! `Float64Type`, `Int32Type`); every `<ScalarVariable>` with its type element becomes one
//! element of FMI 3.0's type (`Float64`, `Int32`, `Enumeration`), a `derivative` pointing at a
//! value reference instead of an index; the tool annotations of the source are dropped (their
//! facts are in the structure); the independent variable `time` FMI 3.0 requires is appended
//! with the next free value reference, then a local continuous `Float64` for each event
//! indicator (FMI 3.0 makes each a variable: their names and descriptions are the source's
//! `eventIndicators` vendor annotation, which goes); and the `<ModelStructure>` is FMI 2.0's,
//! by value reference instead of index, with an `<EventIndicator>` for each.

use quick_xml::events::{BytesStart, BytesText, Event};
use quick_xml::{Reader, Writer, XmlVersion};
use std::{env, fs, path::Path};

use crate::fmi2::{render, Sources, EVENT_INDICATORS_TOOL};

mod documentation;

type Attrs = Vec<(String, String)>;

fn attributes(e: &BytesStart) -> Attrs {
    e.attributes()
        .map(|a| {
            let a = a.expect("malformed attribute");
            let value = a.normalized_value(XmlVersion::Implicit1_0).unwrap().into_owned();
            (a.key.as_ref().to_string(), value)
        })
        .collect()
}

fn element(name: &str, attrs: &[(String, String)]) -> BytesStart<'static> {
    let mut e = BytesStart::new(name.to_owned());
    for (k, v) in attrs {
        e.push_attribute((k.as_str(), v.as_str()));
    }
    e
}

fn get<'a>(attrs: &'a Attrs, key: &str) -> Option<&'a str> {
    attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

/// FMI 2.0's capability attributes of an interface element, renamed or dropped for FMI 3.0;
/// FMI 3.0's own flags this layer never sets are written out as false for the reader.
fn interface(name: &str, attrs: &Attrs) -> Attrs {
    let mut out = Attrs::new();
    for (k, v) in attrs {
        let renamed = match k.as_str() {
            "canGetAndSetFMUstate" => "canGetAndSetFMUState",
            "canSerializeFMUstate" => "canSerializeFMUState",
            "providesDirectionalDerivative" => {
                out.push(("providesDirectionalDerivatives".into(), v.clone()));
                "providesAdjointDerivatives"
            }
            "completedIntegratorStepNotNeeded" => {
                out.push(("needsCompletedIntegratorStep".into(), (v != "true").to_string()));
                continue;
            }
            // FMI 2.0 only: input derivatives, asynchronous steps, the memory callbacks.
            "canInterpolateInputs" | "canRunAsynchronuously" | "canNotUseMemoryManagementFunctions" => continue,
            other => other,
        };
        out.push((renamed.into(), v.clone()));
    }
    if name == "CoSimulation" {
        for flag in ["hasEventMode", "providesIntermediateUpdate", "canReturnEarlyAfterIntermediateUpdate"] {
            out.push((flag.into(), "false".into()));
        }
    }
    out
}

/// The FMI 3.0 element of an FMI 2.0 type element.
fn type_name(fmi2: &str) -> &'static str {
    match fmi2 {
        "Real" => "Float64",
        "Integer" => "Int32",
        "Enumeration" => "Enumeration",
        other => panic!("modelDescription: no FMI 3.0 translation for <{other}> variables"),
    }
}

/// What the stream is inside of, where the translation differs from a copy.
enum Inside {
    Nothing,
    /// A `<SimpleType>`, until its type element names the FMI 3.0 element.
    SimpleType(Attrs),
    /// A `<ScalarVariable>` with its type element's attributes merged in; inside its tool
    /// annotations (dropped with everything in them) while `annotations` counts open elements.
    Variable {
        attrs: Attrs,
        type_name: Option<&'static str>,
        annotations: usize,
    },
    ModelStructure,
    /// `<VendorAnnotations>`, dropped with everything in it (the event indicators' names
    /// became variables).
    VendorAnnotations,
}

/// The value references of the ScalarVariables, in file order (FMI 2.0's indices minus one):
/// a `derivative` may point at a state further down.
fn value_references(fmi2_xml: &str) -> Vec<String> {
    let mut reader = Reader::from_str(fmi2_xml);
    let mut vrs = Vec::new();
    loop {
        match reader.read_event().expect("the rendered modelDescription is not well formed") {
            Event::Eof => return vrs,
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == "ScalarVariable" => {
                vrs.push(get(&attributes(&e), "valueReference").expect("valueReference").to_owned())
            }
            _ => {}
        }
    }
}

/// The event indicators' names, descriptions and units, from the source's vendor annotation
/// (fmi2's codegen checked that it names each of `numberOfEventIndicators`).
fn event_indicators(fmi2_xml: &str) -> Vec<Attrs> {
    let mut reader = Reader::from_str(fmi2_xml);
    let (mut indicators, mut tool) = (Vec::new(), None);
    loop {
        match reader.read_event().expect("the rendered modelDescription is not well formed") {
            Event::Eof => return indicators,
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                "Tool" => tool = get(&attributes(&e), "name").map(str::to_owned),
                "EventIndicator" if tool.as_deref() == Some(EVENT_INDICATORS_TOOL) => {
                    let attrs = attributes(&e);
                    let field = |k: &str| {
                        let value =
                            get(&attrs, k).unwrap_or_else(|| panic!("modelDescription: an event indicator has no {k}"));
                        (k.to_owned(), value.to_owned())
                    };
                    indicators.push(vec![field("name"), field("description"), field("unit")]);
                }
                _ => {}
            },
            Event::End(e) if e.name().as_ref() == "Tool" => tool = None,
            _ => {}
        }
    }
}

/// The names of the `<Unit>`s of `<UnitDefinitions>`: FMI 3.0's own variables need theirs.
fn declared_units(fmi2_xml: &str) -> Vec<String> {
    let mut reader = Reader::from_str(fmi2_xml);
    let mut units = Vec::new();
    loop {
        match reader.read_event().expect("the rendered modelDescription is not well formed") {
            Event::Eof => return units,
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == "Unit" => {
                units.extend(get(&attributes(&e), "name").map(str::to_owned))
            }
            _ => {}
        }
    }
}

/// Translates a rendered FMI 2.0 modelDescription (with its ModelStructure) to FMI 3.0.
pub fn translate(fmi2_xml: &str) -> String {
    let mut reader = Reader::from_str(fmi2_xml);
    let mut writer = Writer::new(Vec::new());
    let mut inside = Inside::Nothing;
    // Value references by 1-based ScalarVariable index, for the structure and `derivative`.
    let vrs = value_references(fmi2_xml);
    // Each event indicator's variable, after time: (value reference, name and description).
    let indicators: Vec<(String, Attrs)> =
        event_indicators(fmi2_xml).into_iter().enumerate().map(|(k, a)| ((vrs.len() + 1 + k).to_string(), a)).collect();
    let units = declared_units(fmi2_xml);
    for (name, unit) in
        [("time", "s")].into_iter().chain(indicators.iter().map(|(_, a)| (a[0].1.as_str(), a[2].1.as_str())))
    {
        assert!(units.iter().any(|u| u == unit), "modelDescription: {name}'s unit {unit} is not in <UnitDefinitions>");
    }
    let mut structure = String::new();
    let mut section = "";
    let mut co_simulation: Option<BytesStart> = None;
    loop {
        let event = reader.read_event().expect("the rendered modelDescription is not well formed");
        let (start, empty) = match &event {
            Event::Start(e) => (Some(e.clone()), false),
            Event::Empty(e) => (Some(e.clone()), true),
            _ => (None, false),
        };
        if let Inside::Variable { annotations, .. } = &mut inside {
            let entering = matches!(&event, Event::Start(e) if e.name().as_ref() == "Annotations");
            match &event {
                Event::Start(_) if *annotations > 0 || entering => *annotations += 1,
                Event::End(_) if *annotations > 0 => *annotations -= 1,
                _ => {}
            }
            if *annotations > 0 || matches!(&event, Event::End(e) if e.name().as_ref() == "Annotations") {
                continue;
            }
        }
        if let Some(e) = start {
            let tag = e.name().as_ref().to_string();
            if let Some(cs) = co_simulation.take_if(|_| !matches!(tag.as_str(), "CoSimulation" | "ModelExchange")) {
                writer.write_event(Event::Empty(cs)).unwrap();
                writer.write_event(Event::Text(BytesText::from_escaped("\n\n  "))).unwrap();
            }
            let attrs = attributes(&e);
            match (&mut inside, tag.as_str()) {
                (_, "fmiModelDescription") => {
                    let root: Attrs = attrs
                        .into_iter()
                        .filter(|(k, _)| k != "numberOfEventIndicators")
                        .map(|(k, v)| match k.as_str() {
                            "fmiVersion" => (k, "3.0".into()),
                            "guid" => ("instantiationToken".into(), v),
                            _ => (k, v),
                        })
                        .collect();
                    writer.write_event(Event::Start(element(&tag, &root))).unwrap();
                }
                (_, "CoSimulation" | "ModelExchange") if !empty => {
                    panic!("modelDescription: <{tag}> with children has no FMI 3.0 translation here")
                }
                // FMI 3.0's schema wants <ModelExchange> first: <CoSimulation> waits for it.
                (_, "CoSimulation") => co_simulation = Some(element(&tag, &interface(&tag, &attrs))),
                (_, "ModelExchange") => {
                    writer.write_event(Event::Empty(element(&tag, &interface(&tag, &attrs)))).unwrap();
                    if let Some(cs) = co_simulation.take() {
                        writer.write_event(Event::Text(BytesText::from_escaped("\n\n  "))).unwrap();
                        writer.write_event(Event::Empty(cs)).unwrap();
                    }
                }
                (Inside::Nothing, "SimpleType") => inside = Inside::SimpleType(attrs),
                (Inside::SimpleType(outer), ty @ ("Enumeration" | "Real" | "Integer")) => {
                    // A type's description is optional in FMI 3.0, and fmpy up to 0.3.20 refuses
                    // the whole file over it (its SimpleType takes no description): FMI 2.0's
                    // archive keeps it, and each item keeps its own.
                    let mut merged: Attrs =
                        std::mem::take(outer).into_iter().filter(|(k, _)| k != "description").collect();
                    merged.extend(attrs);
                    let name = match ty {
                        "Enumeration" => "EnumerationType".to_string(),
                        other => format!("{}Type", type_name(other)),
                    };
                    let e = element(&name, &merged);
                    writer.write_event(if empty { Event::Empty(e) } else { Event::Start(e) }).unwrap();
                    inside = Inside::Nothing;
                }
                (Inside::Nothing, "ScalarVariable") => {
                    inside = Inside::Variable { attrs, type_name: None, annotations: 0 }
                }
                (Inside::Variable { attrs: outer, type_name: slot, .. }, ty @ ("Real" | "Integer" | "Enumeration")) => {
                    *slot = Some(type_name(ty));
                    outer.extend(attrs.into_iter().map(|(k, v)| match k.as_str() {
                        "derivative" => (k, vrs[v.parse::<usize>().expect("derivative index") - 1].clone()),
                        _ => (k, v),
                    }));
                }
                (Inside::Nothing, "ModelStructure") => inside = Inside::ModelStructure,
                (Inside::Nothing, "VendorAnnotations") if !empty => inside = Inside::VendorAnnotations,
                (Inside::ModelStructure, s @ ("Outputs" | "Derivatives" | "InitialUnknowns")) => {
                    section = match s {
                        "Outputs" => "Output",
                        "Derivatives" => "ContinuousStateDerivative",
                        _ => "InitialUnknown",
                    }
                }
                (Inside::ModelStructure, "Unknown") => {
                    let by_vr = |indices: &str| -> String {
                        let vr = |i: &str| vrs[i.parse::<usize>().expect("an index") - 1].clone();
                        indices.split_whitespace().map(vr).collect::<Vec<_>>().join(" ")
                    };
                    let mut unknown: Attrs = vec![("valueReference".into(), by_vr(get(&attrs, "index").unwrap()))];
                    if let Some(dependencies) = get(&attrs, "dependencies") {
                        unknown.push(("dependencies".into(), by_vr(dependencies)));
                    }
                    if let Some(kinds) = get(&attrs, "dependenciesKind") {
                        unknown.push(("dependenciesKind".into(), kinds.to_owned()));
                    }
                    let mut w = Writer::new(Vec::new());
                    w.write_event(Event::Empty(element(section, &unknown))).unwrap();
                    structure.push_str(&format!("    {}\n", String::from_utf8(w.into_inner()).unwrap()));
                }
                (Inside::Nothing, _) => writer.write_event(event.clone()).unwrap(),
                _ => {}
            }
            continue;
        }
        match (&mut inside, &event) {
            (_, Event::Eof) => break,
            (Inside::Variable { attrs, type_name, .. }, Event::End(e)) if e.name().as_ref() == "ScalarVariable" => {
                let name = type_name.unwrap_or_else(|| panic!("a variable without a type element"));
                writer.write_event(Event::Empty(element(name, attrs))).unwrap();
                inside = Inside::Nothing;
            }
            (Inside::VendorAnnotations, Event::End(e)) if e.name().as_ref() == "VendorAnnotations" => {
                inside = Inside::Nothing
            }
            (Inside::ModelStructure, Event::End(e)) if e.name().as_ref() == "ModelStructure" => {
                for (vr, _) in &indicators {
                    structure.push_str(&format!("    <EventIndicator valueReference=\"{vr}\"/>\n"));
                }
                writer.write_event(Event::Start(BytesStart::new("ModelStructure"))).unwrap();
                writer.write_event(Event::Text(BytesText::from_escaped(format!("\n{structure}  ")))).unwrap();
                writer.write_event(Event::End(quick_xml::events::BytesEnd::new("ModelStructure"))).unwrap();
                inside = Inside::Nothing;
            }
            (Inside::Nothing, Event::End(e)) if e.name().as_ref() == "ModelVariables" => {
                let time = vec![
                    ("name".to_string(), "time".to_string()),
                    ("valueReference".into(), vrs.len().to_string()),
                    ("causality".into(), "independent".into()),
                    ("variability".into(), "continuous".into()),
                    ("description".into(), "Simulation time (FMI 3.0's independent variable)".into()),
                    ("unit".into(), "s".into()),
                ];
                assert!(
                    !fmi2_xml.contains("name=\"time\""),
                    "modelDescription: a variable named time clashes with FMI 3.0's"
                );
                writer.write_event(Event::Text(BytesText::from_escaped("  "))).unwrap();
                writer.write_event(Event::Empty(element("Float64", &time))).unwrap();
                for (vr, attrs) in &indicators {
                    let mut variable = vec![attrs[0].clone(), ("valueReference".into(), vr.clone())];
                    variable.push(("causality".into(), "local".into()));
                    variable.push(("variability".into(), "continuous".into()));
                    variable.push(attrs[1].clone());
                    variable.push(attrs[2].clone());
                    writer.write_event(Event::Text(BytesText::from_escaped("\n  "))).unwrap();
                    writer.write_event(Event::Empty(element("Float64", &variable))).unwrap();
                }
                writer.write_event(Event::Text(BytesText::from_escaped("\n  "))).unwrap();
                writer.write_event(event.clone()).unwrap();
            }
            (Inside::Nothing, Event::End(e)) => {
                // Outside variables, these close the type element of a <SimpleType>.
                let name = match e.name().as_ref() {
                    "SimpleType" => None,
                    "Enumeration" => Some("EnumerationType".to_string()),
                    ty @ ("Real" | "Integer") => Some(format!("{}Type", type_name(ty))),
                    _ => Some(e.name().as_ref().to_string()),
                };
                if let Some(name) = name {
                    writer.write_event(Event::End(quick_xml::events::BytesEnd::new(name))).unwrap();
                }
            }
            (Inside::Nothing, _) => writer.write_event(event.clone()).unwrap(),
            _ => {}
        }
    }
    String::from_utf8(writer.into_inner()).unwrap()
}

/// Where the FMI 3.0 texts go in OUT_DIR.
pub const OUT_SUBDIR: &str = "fmi3";

/// What an FMI 3.0 archive carries of the sources, besides the binaries.
pub struct Rendered {
    /// The instantiation token: FMI 2.0's GUID of the same source.
    pub guid: String,
    pub model_description: String,
    /// documentation/index.html, from the same template as FMI 2.0's page.
    pub documentation: String,
}

/// The FMI 3.0 modelDescription and documentation page of `sources`, rendered as fmi2's codegen
/// renders FMI 2.0's.
pub fn render_fmi3(sources: &Sources, version: &str) -> Rendered {
    let fmi2 = render(sources, version);
    let model_description = translate(&fmi2.model_description);
    let template = fs::read_to_string(sources.documentation).expect("read documentation template");
    let documentation = documentation::page(&template, &model_description, &fmi2.guid, version);
    Rendered { guid: fmi2.guid, model_description, documentation }
}

/// For build.rs, after `fmi2::generate`: writes `fmi3/modelDescription.xml` to OUT_DIR.
pub fn generate(sources: &Sources) {
    let xml = render_fmi3(sources, &env::var("CARGO_PKG_VERSION").unwrap()).model_description;
    let out = Path::new(&env::var("OUT_DIR").unwrap()).join(OUT_SUBDIR);
    fs::create_dir_all(&out).unwrap();
    fs::write(out.join("modelDescription.xml"), xml).unwrap();
}

#[cfg(test)]
mod tests {
    use super::translate;

    const FMI2: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="T" guid="{1}" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="T" completedIntegratorStepNotNeeded="true" canGetAndSetFMUstate="true"/>
  <CoSimulation modelIdentifier="T" canInterpolateInputs="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions><Unit name="1"/><Unit name="s"><BaseUnit s="1"/></Unit></UnitDefinitions>
  <TypeDefinitions><SimpleType name="E" description="a type"><Enumeration><Item name="a" value="1" description="an item"/></Enumeration></SimpleType></TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="der(x)" valueReference="0" causality="output"><Real derivative="3"/>
      <Annotations><Tool name="directDependencies"><States names="x"/></Tool></Annotations></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2"><Real nominal="1e5"/></ScalarVariable>
    <ScalarVariable name="e" valueReference="3" causality="parameter" variability="fixed"><Enumeration declaredType="E" start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1" dependencies="3"/></Outputs>
    <Derivatives><Unknown index="1" dependencies="2 3" dependenciesKind="dependent fixed"/></Derivatives>
    <InitialUnknowns><Unknown index="1"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn every_element_becomes_its_fmi3_form() {
        let xml = translate(FMI2);
        for expected in [
            r#"<fmiModelDescription fmiVersion="3.0" modelName="T" instantiationToken="{1}">"#,
            r#"<ModelExchange modelIdentifier="T" needsCompletedIntegratorStep="false" canGetAndSetFMUState="true"/>"#,
            r#"<CoSimulation modelIdentifier="T" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" hasEventMode="false""#,
            r#"<EnumerationType name="E"><Item name="a" value="1" description="an item"/></EnumerationType>"#,
            r#"<Float64 name="der(x)" valueReference="0" causality="output" derivative="2"/>"#,
            r#"<Float64 name="x" valueReference="2" nominal="1e5"/>"#,
            r#"<Enumeration name="e" valueReference="3" causality="parameter" variability="fixed" declaredType="E" start="1"/>"#,
            r#"<Float64 name="time" valueReference="4" causality="independent" variability="continuous" description="Simulation time (FMI 3.0&apos;s independent variable)" unit="s"/>"#,
            r#"<Output valueReference="0" dependencies="2"/>"#,
            r#"<ContinuousStateDerivative valueReference="0" dependencies="1 2" dependenciesKind="dependent fixed"/>"#,
            r#"<InitialUnknown valueReference="0"/>"#,
        ] {
            assert!(xml.contains(expected), "{expected} missing in\n{xml}");
        }
        assert!(xml.find("<ModelExchange").unwrap() < xml.find("<CoSimulation").unwrap());
        for gone in
            ["ScalarVariable", "Annotations", "directDependencies", "canInterpolateInputs", "guid=", "SimpleType"]
        {
            assert!(!xml.contains(gone), "{gone} left in\n{xml}");
        }
    }

    #[test]
    fn each_event_indicator_becomes_a_local_after_time_and_an_event_indicator_of_the_structure() {
        let with = FMI2.replace(r#"numberOfEventIndicators="0""#, r#"numberOfEventIndicators="2""#).replace(
            "  <ModelVariables>",
            r#"  <VendorAnnotations><Tool name="other"><EventIndicator name="no"/></Tool>
    <Tool name="eventIndicators"><EventIndicators><EventIndicator name="z1" description="one" unit="1"/><EventIndicator name="z2" description="two" unit="1"/></EventIndicators></Tool></VendorAnnotations>
  <ModelVariables>"#,
        );
        let xml = translate(&with);
        for expected in [
            r#"<Float64 name="time" valueReference="4" causality="independent""#,
            r#"<Float64 name="z1" valueReference="5" causality="local" variability="continuous" description="one" unit="1"/>"#,
            r#"<Float64 name="z2" valueReference="6" causality="local" variability="continuous" description="two" unit="1"/>"#,
            "<InitialUnknown valueReference=\"0\"/>\n    <EventIndicator valueReference=\"5\"/>\n    <EventIndicator valueReference=\"6\"/>\n  </ModelStructure>",
        ] {
            assert!(xml.contains(expected), "{expected} missing in\n{xml}");
        }
        for gone in ["VendorAnnotations", "Tool", r#"name="no""#, "numberOfEventIndicators"] {
            assert!(!xml.contains(gone), "{gone} left in\n{xml}");
        }
        assert!(!translate(FMI2).contains("EventIndicator"));
    }

    #[test]
    #[should_panic(expected = "time's unit s is not in <UnitDefinitions>")]
    fn time_needs_the_unit_s() {
        translate(&FMI2.replace(r#"<Unit name="s"><BaseUnit s="1"/></Unit>"#, ""));
    }

    #[test]
    fn co_simulation_moves_after_model_exchange_whatever_the_source_order() {
        let swapped = FMI2.replace(
            r#"<ModelExchange modelIdentifier="T" completedIntegratorStepNotNeeded="true" canGetAndSetFMUstate="true"/>
  <CoSimulation modelIdentifier="T" canInterpolateInputs="true" providesDirectionalDerivative="true"/>"#,
            r#"<CoSimulation modelIdentifier="T" canInterpolateInputs="true" providesDirectionalDerivative="true"/>
  <ModelExchange modelIdentifier="T" completedIntegratorStepNotNeeded="true" canGetAndSetFMUstate="true"/>"#,
        );
        assert_ne!(swapped, FMI2);
        let xml = translate(&swapped);
        assert!(xml.find("<ModelExchange").unwrap() < xml.find("<CoSimulation").unwrap(), "{xml}");
    }
}
