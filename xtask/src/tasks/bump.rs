//! `cargo xtask bump`: the speed-bump study (studies/bump.py) through the packed FMU on the
//! native run engine: peak and RMS cargo accelerations over a bump at 10, 20 and 30 km/h with
//! air and leaf rear suspension; writes docs/bump.md and docs/figures/bump_*.png.

use crate::tasks;
use crate::{paths, python, Result};

/// `cargo xtask bump [--help | options of python -m studies.bump]`.
pub fn run(args: &[String]) -> Result<()> {
    let docs = paths::workspace_root().join("docs");
    let mut arguments = vec!["--docs".to_owned(), docs.display().to_string()];
    arguments.extend_from_slice(args);
    if args.iter().any(|arg| arg == "--help" || arg == "-h") {
        return python::run_module("studies.bump", &arguments);
    }
    tasks::fmu::build()?;
    let engine = tasks::engine::build()?;
    python::run_module_on_engine("studies.bump", &arguments, &engine)
}
