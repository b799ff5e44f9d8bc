//! FMI 2.0, Co-Simulation and Model Exchange, on the core (`fmi-core`): this crate adds only
//! FMI 2.0's C types ([`types`]), its state table ([`state_machine`]), the functions only FMI
//! 2.0 has ([`instance`]), its logger callback ([`logger`]), its thin C boundary ([`ffi`],
//! [`export_fmi2!`]). A model is written against the core's traits, re-exported here; its
//! variable table and modelDescription come from its source through the fmi-codegen crate.

mod export;
pub mod ffi;
pub mod instance;
pub mod logger;
pub mod state_machine;
pub mod types;

pub use fmi_core::{access, bytes, continuous, handles, life, variables};
pub use fmi_core::{Causality, ValueType, Variability, Variable};
pub use fmi_core::{ContinuousState, ContinuousStates, Interface, Model, ModelResult, Reader, Snapshot};
pub use fmi_core::{Failure, ModelError, Outcome, Values, Writer};
pub use instance::Instance;

/// For the exported symbols, which call the core in the model's crate.
#[doc(hidden)]
pub use fmi_core;
