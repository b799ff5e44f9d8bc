//! The state machine as data: the states an instance can be in (the same life in both
//! standards: FMI 3.0's Step Mode is FMI 2.0's stepComplete), the instance functions both
//! standards' tables speak of, and the [`Standard`] each layer implements with its own table,
//! the set of states in which each function may be called.

use std::fmt;

/// Which of the two interfaces an instance was created for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    /// Co-Simulation between steps: FMI 2.0's stepComplete, FMI 3.0's Step Mode.
    StepComplete,
    /// FMI 2.0 Co-Simulation after a step that could not be completed (fmi2Discard).
    StepFailed,
    /// Model Exchange: discrete inputs and tunable parameters may change, time stands still.
    EventMode,
    /// Model Exchange: the host integrates the states; only continuous inputs may change.
    ContinuousTimeMode,
    Terminated,
    Error,
    Fatal,
}

/// A set of states, as a standard's table gives it for a function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct States(u16);

impl States {
    pub const NONE: States = States(0);
    /// Every state but Fatal, where nothing but freeing the instance is left.
    pub const ALL_BUT_FATAL: States = States((1 << State::Fatal as u16) - 1);

    pub const fn of(states: &[State]) -> States {
        let mut m = 0;
        let mut i = 0;
        while i < states.len() {
            m |= 1 << states[i] as u16;
            i += 1;
        }
        States(m)
    }

    pub const fn and(self, other: States) -> States {
        States(self.0 | other.0)
    }

    pub const fn without(self, other: States) -> States {
        States(self.0 & !other.0)
    }

    pub const fn contains(self, state: State) -> bool {
        self.0 & (1 << state as u16) != 0
    }
}

/// The instance functions of both standards, in groups that share a row of the tables. A
/// standard gives the functions it lacks no state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    /// FMI 2.0 only (FMI 3.0 sets the experiment up in EnterInitializationMode).
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    /// Every getter of variable values.
    Get,
    /// Every setter of variable values.
    Set,
    /// Get, set and free an FMU state, and its serialization.
    FmuState,
    /// Directional (and FMI 3.0's adjoint) derivatives.
    Derivatives,
    /// FMI 3.0's fmi3GetNumberOf*.
    Count,
    SetInputDerivatives,
    GetOutputDerivatives,
    DoStep,
    CancelStep,
    /// FMI 2.0's fmi2Get*Status.
    GetStatus,
    EnterStepMode,
    EnterEventMode,
    /// fmi2NewDiscreteStates, fmi3UpdateDiscreteStates.
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetNominals,
}

impl Call {
    /// The interface whose API has the call, None for the calls both share (the same in both
    /// standards for an FMU without Co-Simulation's event mode).
    const fn interface(self) -> Option<Interface> {
        match self {
            Call::SetInputDerivatives
            | Call::GetOutputDerivatives
            | Call::DoStep
            | Call::CancelStep
            | Call::GetStatus
            | Call::EnterStepMode => Some(Interface::CoSimulation),
            Call::EnterEventMode
            | Call::UpdateDiscreteStates
            | Call::EnterContinuousTimeMode
            | Call::CompletedIntegratorStep
            | Call::SetTime
            | Call::SetContinuousStates
            | Call::GetContinuousStates
            | Call::GetDerivatives
            | Call::GetEventIndicators
            | Call::GetNominals => Some(Interface::ModelExchange),
            _ => None,
        }
    }

    /// Whether an instance of `interface` has this function at all.
    pub fn belongs_to(self, interface: Interface) -> bool {
        self.interface().is_none_or(|i| i == interface)
    }
}

/// What a standard's layer tells the core: its state table, its names and its tags.
pub trait Standard: Sized + 'static {
    /// The states in which `call` may be called (the standard's table, cell by cell).
    fn allowed(call: Call) -> States;
    /// The standard's name of [`State::StepComplete`], for messages.
    const STEP_COMPLETE: &'static str;
    /// Tags a serialized FMU state of this standard (and no other), and salts the tags of its
    /// handles, so that one standard's handle is refused by the other's functions.
    const STATE_TAG: &'static [u8; 8];
    /// The names of the FMU-state functions and of the handle, for messages.
    const FMU_STATE: FmuStateNames;
}

/// The six FMU-state functions as a standard spells them.
pub struct FmuStateNames {
    /// "FMUstate" or "FMUState".
    pub handle: &'static str,
    pub get: &'static str,
    pub set: &'static str,
    pub free: &'static str,
    pub size: &'static str,
    pub serialize: &'static str,
    pub deserialize: &'static str,
}

/// A state under the standard's name.
pub struct Named<S>(pub State, pub std::marker::PhantomData<S>);

impl<S: Standard> fmt::Display for Named<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            State::StepComplete => f.write_str(S::STEP_COMPLETE),
            state => fmt::Debug::fmt(&state, f),
        }
    }
}
