//! The `<ModelStructure>` FMI 2.0 wants, generated from the variables' causalities, states and
//! dependency annotations.

use std::fmt::Write as _;

use super::description::{dependency_indices, derivatives, is_state, ScalarVariable};

pub(super) fn model_structure(vars: &[ScalarVariable]) -> String {
    let index = |pred: &dyn Fn(&ScalarVariable) -> bool| -> Vec<usize> {
        vars.iter().enumerate().filter(|(_, v)| pred(v)).map(|(i, _)| i + 1).collect()
    };
    let outputs = index(&|v| v.causality() == "output");
    // Outputs, calculated parameters, and states and derivatives the FMU computes at the start.
    let initial = index(&|v| {
        let computed = v.get("initial").unwrap_or("calculated") != "exact";
        v.causality() == "calculatedParameter"
            || (v.causality() == "output" && computed)
            || ((is_state(vars, v) || v.derivative_of().is_some()) && computed)
    });
    let unknown = |s: &mut String, i: usize| {
        let dependencies = dependency_indices(vars, &vars[i - 1]).iter().map(usize::to_string).collect::<Vec<_>>();
        writeln!(s, "      <Unknown index=\"{i}\" dependencies=\"{}\"/>", dependencies.join(" ")).unwrap();
    };
    let mut s = String::from("  <ModelStructure>\n    <Outputs>\n");
    for i in outputs {
        unknown(&mut s, i);
    }
    s.push_str("    </Outputs>\n");
    if vars.iter().any(|v| v.derivative_of().is_some()) {
        s.push_str("    <Derivatives>\n");
        for (i, _) in derivatives(vars) {
            unknown(&mut s, i + 1);
        }
        s.push_str("    </Derivatives>\n");
    }
    s.push_str("    <InitialUnknowns>\n");
    for i in initial {
        writeln!(s, "      <Unknown index=\"{i}\"/>").unwrap();
    }
    s.push_str("    </InitialUnknowns>\n  </ModelStructure>\n\n");
    s
}
