//! The build-time half of the layer, for an FMU crate's build.rs: reads the crate's
//! modelDescription source, the single source of truth for its variable table, and generates
//! from it (in OUT_DIR):
//! - `variables.rs`: the Rust variable table, value-reference constants, the GUID, the list of
//!   Real parameters and one Rust enum per enumeration type, so a variable or an item cannot
//!   exist on one side only;
//! - `modelDescription.xml`: the XML with the derived GUID and a generated `<ModelStructure>`;
//! - `index.html`: the documentation page, from `modelDescription/documentation.html`.

mod description;
mod documentation;
mod guid;
mod model_structure;
mod rust_table;

use std::{env, fs, path::Path};

pub use description::EVENT_INDICATORS_TOOL;
use description::{derivatives, index_of};
pub use documentation::{render_page, Page, Row};

/// Where an FMU crate keeps its sources, relative to its manifest directory.
pub struct Sources<'a> {
    /// The modelDescription with `guid="@GUID@"`, `version="@VERSION@"` and no ModelStructure.
    pub model_description: &'a str,
    /// The documentation page, with `@STANDARD@`, `@INTERFACE@`, `@VARIABLES@`, `@GUID@` and
    /// `@VERSION@` placeholders and blocks of one standard (`documentation::render_page`).
    pub documentation: &'a str,
}

/// Everything generated from one modelDescription source.
pub struct Generated {
    pub guid: String,
    /// The Rust variable table, value references, GUID and parameter slots.
    pub rust: String,
    /// The modelDescription.xml an FMU carries.
    pub model_description: String,
    /// documentation/index.html.
    pub documentation: String,
}

/// Renders the sources (paths relative to the current directory) for an FMU of `version`.
/// The packer calls this too, so the packed XML is the one the binary was built from.
pub fn render(sources: &Sources, version: &str) -> Generated {
    let xml = fs::read_to_string(sources.model_description).expect("read modelDescription source");
    let description = description::parse(&xml);
    let vars = &description.vars;
    description::check(&description);
    let guid = guid::guid(&description);
    let closing = "</fmiModelDescription>";
    let mut model_description = xml
        .replace("@GUID@", &guid)
        .replace("@VERSION@", version)
        .replace(closing, &(model_structure::model_structure(vars) + closing));
    for (_, der) in derivatives(vars) {
        let state = der.derivative_of().unwrap();
        let named = format!("derivative=\"{state}\"");
        model_description = model_description.replace(&named, &format!("derivative=\"{}\"", index_of(vars, state)));
    }
    let template = fs::read_to_string(sources.documentation).expect("read documentation template");
    let documentation = render_page(&template, &guid, version, &documentation::fmi2_page(&description));
    Generated { rust: rust_table::generate_rust(&description, &guid), guid, model_description, documentation }
}

/// For build.rs: writes `variables.rs`, `modelDescription.xml` and `index.html` to OUT_DIR.
pub fn generate(sources: &Sources) {
    println!("cargo:rerun-if-changed={}", sources.model_description);
    println!("cargo:rerun-if-changed={}", sources.documentation);
    let generated = render(sources, &env::var("CARGO_PKG_VERSION").unwrap());
    let out = env::var("OUT_DIR").unwrap();
    let out = Path::new(&out);
    fs::write(out.join("variables.rs"), generated.rust).unwrap();
    fs::write(out.join("modelDescription.xml"), generated.model_description).unwrap();
    fs::write(out.join("index.html"), generated.documentation).unwrap();
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="T" guid="@GUID@" version="@VERSION@">
  <CoSimulation modelIdentifier="T"/>
  <TypeDefinitions><SimpleType name="E"><Enumeration><Item name="a" value="1"/><Item name="b" value="2"/></Enumeration></SimpleType></TypeDefinitions>
  <UnitDefinitions><Unit name="1"/><Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit><Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit></UnitDefinitions>
  <LogCategories><Category name="logEvents"/><Category name="logStatusWarning"/><Category name="logStatusError"/><Category name="logStatusFatal"/><Category name="logAll"/></LogCategories>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" description="an input"><Real unit="m" displayUnit="mm" start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" description="an output"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed" description="a gain"><Real unit="1" start="2" min="0" max="5"/></ScalarVariable>
    <ScalarVariable name="e" valueReference="3" causality="parameter" variability="fixed" description="a choice"><Enumeration declaredType="E" start="1"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

    fn render_xml(xml: &str) -> Generated {
        // Tests run in parallel: every call gets a folder of its own.
        static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("fmi2-codegen-{}-{call}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let (md, doc) = (dir.join("md.xml"), dir.join("doc.html"));
        fs::write(&md, xml).unwrap();
        fs::write(&doc, "@GUID@ @STANDARD@<!--fmi3-->not FMI 2.0<!--/fmi3--> @INTERFACE@ @VARIABLES@").unwrap();
        let sources = Sources { model_description: md.to_str().unwrap(), documentation: doc.to_str().unwrap() };
        let generated = render(&sources, "1.2.3");
        fs::remove_dir_all(&dir).unwrap();
        generated
    }

    #[test]
    fn renders_the_table_structure_and_guid() {
        let g = render_xml(XML);
        assert!(g.model_description.contains(&format!("guid=\"{}\"", g.guid)));
        assert!(g.model_description.contains("version=\"1.2.3\""));
        assert!(g.model_description.contains("<Unknown index=\"2\" dependencies=\"\"/>"));
        assert!(g.rust.contains("pub const K: u32 = 2;"));
        assert!(g.rust.contains("pub const REAL_PARAMETERS: [(u32, &str, f64); 1] = [\n    (vr::K, \"k\", 2.0),\n];"));
        assert!(g.rust.contains("value_type: ValueType::Enumeration, causality: Causality::Parameter, variability: Variability::Fixed, start: Some(1.0), min: Some(1.0), max: Some(2.0), items: &[\"a\", \"b\"], dependencies: &[], state: false }"));
        assert!(g.documentation.starts_with(&format!("{} FMI 2.0 Co-Simulation <h2>FMI 2.0 interface</h2>", g.guid)));
        assert!(!g.documentation.contains("not FMI 2.0") && !g.documentation.contains("<!--"));
        assert!(g.documentation.contains(
            "<tr><td><code>u</code></td><td>0</td><td>input</td><td>continuous</td><td>Real</td><td>m</td><td>mm</td>"
        ));
    }

    /// An output's direct dependencies come from its annotation, into the ModelStructure and
    /// the Rust table; the GUID follows them.
    #[test]
    fn direct_dependencies_come_from_the_annotation() {
        let annotated = XML.replace(
            r#"description="an output"><Real unit="m"/>"#,
            r#"description="an output"><Real unit="m"/><Annotations><Tool name="directDependencies"><Inputs names="u"/></Tool></Annotations>"#,
        );
        let g = render_xml(&annotated);
        assert!(g.model_description.contains("<Unknown index=\"2\" dependencies=\"1\"/>"), "{}", g.model_description);
        assert!(g.rust.contains("dependencies: &[vr::U], state: false }"));
        assert_ne!(g.guid, render_xml(XML).guid);
    }

    #[test]
    #[should_panic(expected = "y depends on k, which is no input")]
    fn a_dependency_must_be_an_input() {
        render_xml(&XML.replace(
            r#"description="an output"><Real unit="m"/>"#,
            r#"description="an output"><Real unit="m"/><Annotations><Tool name="directDependencies"><Inputs names="k"/></Tool></Annotations>"#,
        ));
    }

    /// Each enumeration type becomes a Rust enum with the XML's item names and values.
    #[test]
    fn enumerations_become_rust_enums_with_their_items() {
        let g = render_xml(XML);
        for line in [
            "pub enum E {",
            "    A = 1,",
            "    B = 2,",
            "pub const ITEMS: [Self; 2] = [Self::A, Self::B];",
            "Self::B => \"b\",",
        ] {
            assert!(g.rust.contains(line), "{line} missing in\n{}", g.rust);
        }
    }

    #[test]
    #[should_panic(expected = "<LogCategories> must list exactly the categories the FMI layer logs to")]
    fn the_log_categories_must_be_the_layers() {
        render_xml(&XML.replace(r#"<Category name="logAll"/>"#, ""));
    }

    #[test]
    fn the_guid_follows_the_interface_not_the_prose() {
        let g = render_xml(XML).guid;
        assert_eq!(render_xml(&XML.replace("a gain", "the gain")).guid, g);
        assert_ne!(render_xml(&XML.replace("max=\"5\"", "max=\"6\"")).guid, g);
        assert_ne!(render_xml(&XML.replace("name=\"k\"", "name=\"kk\"")).guid, g);
    }

    /// A model with a state: `<ModelExchange>` before `<CoSimulation>`, the derivative named in
    /// the source and indexed in the result, `<Derivatives>` with its dependencies, the state
    /// and its derivative initial unknowns, and the Rust table of states with its nominal.
    fn with_a_state(xml: &str) -> String {
        xml.replace(
            r#"<CoSimulation modelIdentifier="T"/>"#,
            r#"<ModelExchange modelIdentifier="T"/><CoSimulation modelIdentifier="T"/>"#,
        )
        .replace(
            "  </ModelVariables>",
            r#"    <ScalarVariable name="x" valueReference="4" causality="local" initial="calculated" description="a state"><Real unit="m" nominal="0.5"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="5" causality="local" initial="calculated" description="its rate"><Real unit="m/s" derivative="x"/><Annotations><Tool name="directDependencies"><Knowns names="u x"/></Tool></Annotations></ScalarVariable>
  </ModelVariables>"#,
        )
    }

    #[test]
    fn states_become_derivatives_and_a_rust_table() {
        let g = render_xml(&with_a_state(XML));
        let md = &g.model_description;
        assert!(md.contains(r#"<Real unit="m/s" derivative="5"/>"#), "{md}");
        assert!(
            md.contains("<Derivatives>\n      <Unknown index=\"6\" dependencies=\"1 5\"/>\n    </Derivatives>"),
            "{md}"
        );
        assert!(md.contains(r#"<Unknown index="5"/>"#) && md.contains(r#"<Unknown index="6"/>"#), "{md}");
        assert!(g.rust.contains("pub const MODEL_EXCHANGE: bool = true;"));
        assert!(g.rust.contains("state: vr::X, derivative: vr::DER_X, nominal: 0.5 }"), "{}", g.rust);
        assert!(g.rust.contains("name: \"x\", vr: 4,") && g.rust.contains("dependencies: &[], state: true }"));
    }

    #[test]
    #[should_panic(expected = "<ModelExchange> comes before <CoSimulation>")]
    fn model_exchange_must_come_first() {
        render_xml(&with_a_state(XML).replace(
            r#"<ModelExchange modelIdentifier="T"/><CoSimulation modelIdentifier="T"/>"#,
            r#"<CoSimulation modelIdentifier="T"/><ModelExchange modelIdentifier="T"/>"#,
        ));
    }

    #[test]
    #[should_panic(expected = "go together")]
    fn states_need_model_exchange() {
        render_xml(&with_a_state(XML).replace(r#"<ModelExchange modelIdentifier="T"/>"#, ""));
    }

    /// `xml` with `numberOfEventIndicators` and the annotation naming them.
    fn with_indicators(xml: &str, names: &[&str]) -> String {
        let tool: String = names.iter().map(|n| format!(r#"<EventIndicator name="{n}" description="d"/>"#)).collect();
        xml.replace(
            r#"version="@VERSION@">"#,
            &format!(r#"version="@VERSION@" numberOfEventIndicators="{}">"#, names.len().max(1)),
        )
        .replace(
            "  <ModelVariables>",
            &format!(
                r#"  <VendorAnnotations><Tool name="eventIndicators"><EventIndicators>{tool}</EventIndicators></Tool></VendorAnnotations><ModelVariables>"#
            ),
        )
    }

    #[test]
    fn event_indicators_become_a_constant_and_move_the_guid() {
        let declared = |names: &[&str]| render_xml(&with_indicators(&with_a_state(XML), names));
        let (plain, with) = (render_xml(&with_a_state(XML)), declared(&["a", "b", "c"]));
        assert!(plain.rust.contains("pub const EVENT_INDICATORS: usize = 0;"), "{}", plain.rust);
        assert!(with.rust.contains("pub const EVENT_INDICATORS: usize = 3;"), "{}", with.rust);
        assert!(with.model_description.contains(r#"numberOfEventIndicators="3""#));
        assert!(with.model_description.contains(r#"<EventIndicator name="b" description="d"/>"#));
        assert_ne!(plain.guid, with.guid);
        assert_ne!(declared(&["a", "b", "z"]).guid, with.guid, "FMI 3.0 names a variable after each");
    }

    #[test]
    #[should_panic(expected = "must name each of the numberOfEventIndicators")]
    fn every_event_indicator_has_a_name() {
        render_xml(&with_indicators(&with_a_state(XML), &[]));
    }

    #[test]
    #[should_panic(expected = "event indicator x has a variable's or another's name")]
    fn event_indicators_have_names_of_their_own() {
        render_xml(&with_indicators(&with_a_state(XML), &["x"]));
    }

    #[test]
    #[should_panic(expected = "event indicators need <ModelExchange>")]
    fn event_indicators_need_model_exchange() {
        render_xml(&XML.replace(r#"version="@VERSION@">"#, r#"version="@VERSION@" numberOfEventIndicators="1">"#));
    }

    #[test]
    #[should_panic(expected = "y has no unit (`1` for a pure number)")]
    fn every_real_has_a_unit() {
        render_xml(&XML.replace(r#"<Real unit="m"/>"#, "<Real/>"));
    }

    #[test]
    #[should_panic(expected = "y's unit km is not in <UnitDefinitions>")]
    fn a_unit_is_declared() {
        render_xml(&XML.replace(r#"<Real unit="m"/>"#, r#"<Real unit="km"/>"#));
    }

    #[test]
    #[should_panic(expected = "k's displayUnit mm is no display unit of 1")]
    fn a_display_unit_is_one_of_its_units() {
        render_xml(&XML.replace(r#"<Real unit="1" start="2""#, r#"<Real unit="1" displayUnit="mm" start="2""#));
    }

    #[test]
    #[should_panic(expected = "must have valueReference 1")]
    fn value_references_must_be_dense() {
        render_xml(&XML.replace("valueReference=\"1\"", "valueReference=\"7\""));
    }
}
