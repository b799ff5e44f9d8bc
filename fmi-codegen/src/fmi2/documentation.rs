//! The documentation page an archive carries: the FMU's template with the standard's own names,
//! its interface section and its table of variables filled in. The template is written once, in
//! FMI 2.0's words: a passage true of one standard only sits in `<!--fmi2-->…<!--/fmi2-->` or
//! `<!--fmi3-->…<!--/fmi3-->`, and every other `fmi2…` name is renamed for FMI 3.0 from a table
//! (fmi3's codegen), so an FMI 3.0 page cannot keep an FMI 2.0 name unnoticed.

use std::fmt::Write as _;

use super::description::{Description, ScalarVariable};

/// One row of the table of variables.
pub struct Row {
    pub name: String,
    pub value_reference: String,
    pub causality: String,
    pub variability: String,
    /// The type element, or the declared type of an enumeration.
    pub type_name: String,
    pub unit: String,
    pub display_unit: String,
    pub start: String,
    pub min: String,
    pub max: String,
    pub description: String,
}

/// What the page of one standard fills into the template.
pub struct Page<'a> {
    /// `fmi2` or `fmi3`: the template's blocks of this standard stay, the others go.
    pub standard: &'a str,
    /// For `@STANDARD@`, e.g. "FMI 3.0 Co-Simulation and Model Exchange".
    pub title: String,
    /// For `@INTERFACE@`: how this standard's functions, types, time and event indicators apply.
    pub interface: String,
    /// For FMI 3.0, each FMI 2.0 name of the template with its FMI 3.0 name; empty for FMI 2.0.
    pub renames: &'a [(&'a str, &'a str)],
    pub rows: Vec<Row>,
}

/// The template rendered as `page`'s standard: its blocks, names and placeholders.
pub fn render_page(template: &str, guid: &str, version: &str, page: &Page) -> String {
    for placeholder in ["@STANDARD@", "@INTERFACE@", "@VARIABLES@"] {
        assert!(template.contains(placeholder), "documentation template: no {placeholder}");
    }
    let kept = keep_blocks(template, page.standard);
    let named = if page.standard == "fmi2" { kept } else { rename(&kept, page.renames) };
    named
        .replace("@GUID@", guid)
        .replace("@VERSION@", version)
        .replace("@STANDARD@", &page.title)
        .replace("@INTERFACE@", &page.interface)
        .replace("@VARIABLES@", &variables_html(&page.rows))
}

/// `text` without the `<!--fmiN-->…<!--/fmiN-->` blocks of the other standards, and without the
/// markers of its own.
fn keep_blocks(text: &str, standard: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(open) = rest.find("<!--fmi") {
        out.push_str(&rest[..open]);
        let tag_end = open + rest[open..].find("-->").expect("documentation template: an unclosed <!--fmi");
        let tag = &rest[open + 4..tag_end];
        let close = format!("<!--/{tag}-->");
        let body_start = tag_end + 3;
        let body_end = body_start
            + rest[body_start..]
                .find(&close)
                .unwrap_or_else(|| panic!("documentation template: <!--{tag}--> without {close}"));
        if tag == standard {
            out.push_str(&rest[body_start..body_end]);
        }
        rest = &rest[body_end + close.len()..];
    }
    out + rest
}

/// `text` with every `fmi2…` identifier replaced by its name in `renames`.
fn rename(text: &str, renames: &[(&str, &str)]) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find("fmi2") {
        out.push_str(&rest[..at]);
        let len = rest[at..].find(|c: char| !c.is_ascii_alphanumeric()).unwrap_or(rest.len() - at);
        let word = &rest[at..at + len];
        let (_, renamed) = renames.iter().find(|(fmi2, _)| *fmi2 == word).unwrap_or_else(|| {
            panic!("documentation template: {word} has no FMI 3.0 name; rename it or put it in a <!--fmi2--> block")
        });
        out.push_str(renamed);
        rest = &rest[at + len..];
    }
    out + rest
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

fn variables_html(rows: &[Row]) -> String {
    let mut s = String::from(
        "<table>\n<tr><th>name</th><th>vr</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>display unit</th><th>start</th><th>min</th><th>max</th><th>description</th></tr>\n",
    );
    for r in rows {
        writeln!(
            s,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            r.name,
            r.value_reference,
            r.causality,
            r.variability,
            r.type_name,
            r.unit,
            r.display_unit,
            r.start,
            r.min,
            r.max,
            escape_html(&r.description),
        )
        .unwrap();
    }
    s.push_str("</table>\n");
    s
}

/// FMI 2.0's rows: the source's variables.
fn rows(vars: &[ScalarVariable]) -> Vec<Row> {
    vars.iter()
        .map(|v| {
            let t = |k: &str| v.type_attrs.get(k).cloned().unwrap_or_default();
            Row {
                name: v.name().to_owned(),
                value_reference: v.get("valueReference").unwrap().to_owned(),
                causality: v.causality().to_owned(),
                variability: v.variability().to_owned(),
                type_name: v.type_attrs.get("declaredType").unwrap_or(&v.type_name).clone(),
                unit: t("unit"),
                display_unit: t("displayUnit"),
                start: t("start"),
                min: t("min"),
                max: t("max"),
                description: v.get("description").unwrap().to_owned(),
            }
        })
        .collect()
}

/// FMI 2.0's page of the source `d`.
pub(super) fn fmi2_page(d: &Description) -> Page<'static> {
    let interfaces = if d.model_exchange { "Co-Simulation and Model Exchange" } else { "Co-Simulation" };
    let mut interface = String::from("<h2>FMI 2.0 interface</h2>\n<ul>\n");
    let instantiate = "fmi2Instantiate checks the GUID above";
    writeln!(
        interface,
        "<li>{interfaces}, <code>modelIdentifier</code> <code>{}</code>; {instantiate}.</li>",
        d.model_identifier
    )
    .unwrap();
    let has = |ty: &str| d.vars.iter().any(|v| v.type_name == ty);
    let mut types = vec!["<code>Real</code> variables through fmi2GetReal and fmi2SetReal".to_owned()];
    if has("Integer") || has("Enumeration") {
        types.push("<code>Integer</code> and enumerations through fmi2GetInteger and fmi2SetInteger".into());
    }
    writeln!(interface, "<li>Types: {}.</li>", types.join("; ")).unwrap();
    let time = if d.model_exchange {
        "fmi2DoStep advances it (Model Exchange: fmi2SetTime)"
    } else {
        "fmi2DoStep advances it"
    };
    writeln!(interface, "<li>Time is no variable: fmi2SetupExperiment sets its start, {time}.</li>").unwrap();
    if d.event_indicators > 0 {
        let names: Vec<String> = d.event_indicator_names.iter().map(|n| format!("<code>{n}</code>")).collect();
        writeln!(
            interface,
            "<li>Event indicators: {} (<code>numberOfEventIndicators</code>), which fmi2GetEventIndicators returns in this order: {}.</li>",
            d.event_indicators,
            names.join(", ")
        )
        .unwrap();
    }
    interface.push_str("</ul>\n");
    Page { standard: "fmi2", title: format!("FMI 2.0 {interfaces}"), interface, renames: &[], rows: rows(&d.vars) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_standards_blocks_stay_and_the_others_go() {
        let text = "a<!--fmi2-->b<!--/fmi2--><!--fmi3-->c<!--/fmi3-->d";
        assert_eq!(keep_blocks(text, "fmi2"), "abd");
        assert_eq!(keep_blocks(text, "fmi3"), "acd");
    }

    #[test]
    fn whole_names_are_renamed() {
        let renames = [("fmi2SetReal", "fmi3SetFloat64"), ("fmi2SetRealInputDerivatives", "none")];
        assert_eq!(rename("fmi2SetReal, fmi2SetRealInputDerivatives.", &renames), "fmi3SetFloat64, none.");
    }

    #[test]
    #[should_panic(expected = "fmi2Terminate has no FMI 3.0 name")]
    fn a_name_without_a_rename_is_refused() {
        rename("<code>fmi2Terminate</code>", &[("fmi2DoStep", "fmi3DoStep")]);
    }

    #[test]
    #[should_panic(expected = "<!--fmi3--> without <!--/fmi3-->")]
    fn an_unclosed_block_is_refused() {
        keep_blocks("a<!--fmi3-->b", "fmi2");
    }
}
