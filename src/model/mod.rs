//! The physics of the vehicle–cargo coupling model (docs/model.md). Knows nothing of FMI.

pub mod adaptive;
pub mod air_spring;
pub mod aligned;
mod dense;
pub mod dof;
pub mod drive;
pub mod elements;
pub mod exact;
mod expm;
pub mod kernels;
pub mod nonlinear;
pub mod params;
pub mod range;
pub mod refusal;
pub mod rk4;
pub mod sensors;
pub mod simulation;
pub mod state_space;
pub mod weighting;

pub use params::{Integrator, ModelType, ParamError, Params, Suspension};
pub use refusal::Refusal;
pub use simulation::{Simulation, StartError};
pub use state_space::{Inputs, Valves, OPEN};
