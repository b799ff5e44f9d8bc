//! The native run engine: one run of an FMU (its start values, its inputs — an ISO 8608 road of
//! the `road` crate or a given table — its step and duration) driven through the FMU's C ABI
//! as an importer drives it, handing back the outputs' time series or their accumulated
//! metrics. `cargo xtask simulate` calls it in-process; the sweep's Dask workers and the paper
//! study reach it through `engine serve` (`serve`), a long-lived process per worker that
//! reads cases on stdin and answers one JSON line each (docs/sweeps.md says why that way).
//!
//! The call sequence is the one of fmpy.simulate_fmu, preceded by fmi2Reset from the second
//! run of an instance on: start values, fmi2SetupExperiment(0), fmi2EnterInitializationMode,
//! copies of calculated parameters, the inputs of step 0, fmi2ExitInitializationMode, then per
//! step k: inputs u[k] (with `Hold::Linear` also their slopes to u[k + 1], through
//! fmi2SetRealInputDerivatives), fmi2DoStep(t_k, h), outputs (row k, at t_{k+1}).

mod analysis;
pub mod case;
pub mod protocol;
mod roads;
mod run;
pub mod serve;
pub mod spectral;
pub mod surface;

pub use analysis::{Analysis, OutputMetrics};
pub use case::{Case, Hold, Inputs, RoadCase, Value};
pub use run::{Engine, OutOfRange, Outcome};
pub use surface::Surface;
