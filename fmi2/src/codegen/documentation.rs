//! The documentation page's table of variables.

use std::fmt::Write as _;

use super::description::ScalarVariable;

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

pub(super) fn variables_html(vars: &[ScalarVariable]) -> String {
    let mut s = String::from(
        "<table>\n<tr><th>name</th><th>vr</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th><th>min</th><th>max</th><th>description</th></tr>\n",
    );
    for v in vars {
        let t = |k: &str| v.type_attrs.get(k).map(String::as_str).unwrap_or("");
        let ty = v.type_attrs.get("declaredType").map(String::as_str).unwrap_or(&v.type_name);
        writeln!(
            s,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{ty}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            v.name(),
            v.get("valueReference").unwrap(),
            v.causality(),
            v.variability(),
            t("unit"),
            t("start"),
            t("min"),
            t("max"),
            escape_html(v.get("description").unwrap()),
        )
        .unwrap();
    }
    s.push_str("</table>\n");
    s
}
