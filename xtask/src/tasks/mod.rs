//! One module per `cargo xtask` task (`main.rs` maps the command line onto their `run`). A task
//! may use another (most start with `fmu::build`; `fmu` and `test` use `cross`), never the
//! other way round, and nothing outside this folder uses a task.

pub mod bench;
pub mod bump;
pub mod cosim;
pub mod cross;
pub mod engine;
pub mod fmu;
pub mod liftoff;
pub mod paper;
pub mod picture;
pub mod semi_active;
pub mod simulate;
pub mod ssp;
pub mod sweep;
pub mod test;
pub mod validity;

/// A command line's words, for the tests of the tasks' option parsers.
#[cfg(test)]
fn args(text: &str) -> Vec<String> {
    text.split_whitespace().map(str::to_owned).collect()
}
