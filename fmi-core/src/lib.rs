//! What every FMI standard's layer shares, whatever its C names: the model traits a model is
//! written against once, the registry of live handles, the life of an instance (its phase,
//! time and FMU state, serialized under the standard's tag), value access and its checks,
//! logging and its categories, continuous states, and the state machine as data over each
//! standard's table ([`Standard`]). The crates `fmi2` and `fmi3` add only their standard's C
//! symbols, C types, state table and names on top; neither knows the other.

pub mod access;
pub mod bytes;
pub mod continuous;
pub mod ffi;
pub mod handles;
pub mod instance;
pub mod life;
pub mod logger;
pub mod model_exchange;
pub mod state_machine;
pub mod variables;

pub use bytes::{Reader, Writer};
pub use continuous::{ContinuousState, ContinuousStates};
pub use instance::Instance;
pub use life::Snapshot;
pub use state_machine::{Call, Interface, Standard, State};
pub use variables::{Causality, ValueType, Variability, Variable};

/// fmi2Status and fmi3Status, ordered by severity: both standards give these five the same
/// values. (fmi2Pending, 5, answers an asynchronous step, which no FMU of this layer takes.)
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// Why a model refused a call; the FMI layer logs it with the function's name and answers
/// Error (the instance goes on only after a reset or a restored FMU state).
pub type ModelResult<T> = Result<T, String>;

/// What the calls that can fail recoverably answer (a step, states a host sets): the failure
/// says whether the host may go on.
pub type Outcome<T> = Result<T, ModelError>;

/// A failure, and whether the host can recover from it; a plain refusal (`String`) is an error.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError {
    pub kind: Failure,
    pub message: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Failure {
    /// The call asked for a point outside the model's domain (a state no law of the model
    /// holds at, a step that would reach one); the model is as it was before the call, and the
    /// host may try another point (a solver's smaller step): the standards' Discard.
    Discard,
    /// Anything else: the standards' Error.
    Error,
}

impl ModelError {
    /// Outside the model's domain: `message` says where and why.
    pub fn discard(message: impl Into<String>) -> Self {
        ModelError { kind: Failure::Discard, message: message.into() }
    }
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<String> for ModelError {
    fn from(message: String) -> Self {
        ModelError { kind: Failure::Error, message }
    }
}

impl From<&str> for ModelError {
    fn from(message: &str) -> Self {
        message.to_string().into()
    }
}

/// What a model answers by value reference: values, derivatives. Value references reaching
/// these methods have been checked against [`Model::VARIABLES`]: they exist, have the right
/// type and may be set in the instance's phase (a fixed parameter only before the run, and so
/// on), and set values are finite and inside their declared range. A setter that returns an
/// error leaves the model as it was (the layer relies on it to set one value without a copy).
pub trait Values {
    fn get_real(&mut self, vr: u32) -> ModelResult<f64>;
    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()>;
    /// Integer and Enumeration variables.
    fn get_integer(&mut self, vr: u32) -> ModelResult<i32>;
    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult<()>;
    /// The first time derivative of Real input `vr`, for the next step only.
    fn set_input_derivative(&mut self, vr: u32, value: f64) -> ModelResult<()>;
    /// The first time derivative of Real output `vr` at the current point.
    fn output_derivative(&mut self, vr: u32) -> ModelResult<f64>;
    /// dv_unknown = J·dv_known with J = ∂unknowns/∂knowns at the current point; the knowns are
    /// inputs or continuous states, the unknowns outputs, locals (state derivatives among them)
    /// or calculated parameters.
    fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], dv_known: &[f64]) -> ModelResult<Vec<f64>>;
}

/// A model, written once for its whole life, as the Reference FMUs' `model.c` is: one type
/// holds the parameters, the inputs and what the run adds to them. The FMI layer keeps the
/// phase (before the run or in it) and its state machine decides what may be called and set
/// when; it tells the model of the phase only by calling [`Model::start`] (and by the
/// `running` flag of a serialized state; a reset replaces the model by [`Model::new`]'s), so a
/// model answers differently before and during the run only where the answer really differs.
pub trait Model: Values + Sized + Clone + 'static {
    /// Identifies the variable table; a host that asks for another one is refused.
    const GUID: &'static str;
    /// Indexed by value reference.
    const VARIABLES: &'static [Variable];
    /// Whether the instantiate functions accept Model Exchange (the model then implements
    /// [`ContinuousStates`], and its library exports Model Exchange's symbols).
    const MODEL_EXCHANGE: bool = false;

    /// A model with every variable at its start value, before its run.
    fn new() -> Self;
    /// The end of initialization: the run starts from the configuration (a model refusing it
    /// stays as it was). Called once per run, before any [`Model::do_step`] (which, like the
    /// news and a host's states, comes in the run only).
    fn start(&mut self) -> ModelResult<()>;
    /// What the user should hear about a configuration the model runs with but probably did
    /// not mean; the layer logs each and ExitInitializationMode returns Warning.
    fn warnings(&self) -> Vec<String> {
        Vec::new()
    }
    /// Advances the running model by h (time itself is kept by the FMI layer). A step it
    /// cannot complete leaves the model as it was; a [`Failure::Discard`] says a shorter one
    /// may do.
    fn do_step(&mut self, h: f64) -> Outcome<()>;
    /// What the user should hear about the point just reached (after a communication step, or
    /// a Model Exchange host's completed integrator step), e.g. that the model left its range
    /// there: the layer logs each message as a warning with the function and the time, and the
    /// call returns Warning. Each is said once; a model with nothing to say need not implement it.
    fn news(&mut self) -> Vec<String> {
        Vec::new()
    }
    /// Everything needed to go on from here, as plain bytes; `running` is whether the run has
    /// started (the layer saves the phase beside these bytes).
    fn serialize(&self, out: &mut Writer, running: bool);
    /// What [`Model::serialize`] wrote in that phase, each value checked as a setter would.
    fn deserialize(input: &mut Reader, running: bool) -> ModelResult<Self>;
}
