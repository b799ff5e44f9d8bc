//! The tasks behind `cargo xtask …` and what they are built on. A library so that the
//! integration tests can reuse what the tasks run on (the FMI host among it).
//!
//! Two layers, imports pointing down only (`tests::lower_modules_use_no_task` checks it):
//! - `tasks`: one module per task (fmu, simulate, test, bench, paper, picture, sweep, bump,
//!   liftoff, ssp, semi_active, validity, win64);
//! - below them, what several tasks share: `archive` (packing, reading and unpacking FMUs and
//!   the SSPs), `python` (the harness venv), `host` (the FMI host: the `fmu-host` crate, which
//!   the fuzz harness shares), `cosim` (a co-simulation master on it: the road, VehicleCargo
//!   and ValveController), `model` (the FMU's variables), `units` (their units and the display
//!   unit g), `paths` and `command`.

pub mod archive;
pub mod command;
pub mod cosim;
pub mod engine;
pub use fmu_host as host;
pub mod model;
pub mod paths;
pub mod python;
pub mod tasks;
pub mod units;

/// Tasks report failures as text for a person; no caller matches on error kinds.
pub type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

#[cfg(test)]
mod tests {
    use std::fs;
    use std::path::Path;

    /// Every .rs file below `dir`.
    fn sources(dir: &Path, files: &mut Vec<std::path::PathBuf>) {
        for entry in fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                sources(&path, files);
            } else if path.extension().is_some_and(|ext| ext == "rs") {
                files.push(path);
            }
        }
    }

    #[test]
    fn lower_modules_use_no_task() {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut files = Vec::new();
        sources(&src, &mut files);
        let lower: Vec<_> = files
            .iter()
            .filter(|path| {
                !path.starts_with(src.join("tasks")) && !path.ends_with("main.rs") && !path.ends_with("lib.rs")
            })
            .collect();
        assert!(lower.iter().any(|path| path.ends_with("archive/mod.rs")), "{lower:?}");
        for path in lower {
            let text = fs::read_to_string(path).unwrap();
            assert!(!text.contains("tasks::") && !text.contains("tasks;"), "{} uses a task", path.display());
        }
    }
}
