//! FMI 3.0, Co-Simulation and Model Exchange, on the core (`fmi-core`), beside the fmi2 crate
//! and knowing nothing of it: a model written once against the core's traits runs under both.
//! This crate adds only FMI 3.0's C types ([`types`]), its state table ([`state_machine`]),
//! the functions only FMI 3.0 has and its independent variable ([`instance`], and the event
//! indicators as variables for models with [continuous states](fmi_core::ContinuousStates)),
//! and its thin C boundary ([`ffi`], [`export_fmi3!`]). Its modelDescription is generated from
//! the model's one source by the fmi-codegen crate.

mod export;
pub mod ffi;
pub mod instance;
mod model_exchange;
pub mod state_machine;
pub mod types;

pub use fmi_core::{ContinuousStates, ValueType};
pub use instance::Instance;

/// For the exported symbols, which call the core in the model's crate.
#[doc(hidden)]
pub use fmi_core;
