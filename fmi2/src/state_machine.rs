//! The FMI 2.0 Co-Simulation state machine, kept as data: for every function, the states in
//! which it may be called (as in the standard and the Modelica Reference FMUs).

use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

impl State {
    const fn bit(self) -> u8 {
        1 << self as u8
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

/// The instance functions of the API, for the table below and for messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    FmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

const fn mask(states: &[State]) -> u8 {
    let mut m = 0;
    let mut i = 0;
    while i < states.len() {
        m |= states[i].bit();
        i += 1;
    }
    m
}

use State::*;
const ALL_BUT_FATAL: u8 = mask(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error]);
const AFTER_INSTANTIATION: u8 = mask(&[InitializationMode, StepComplete, StepFailed, Terminated, Error]);

impl Call {
    /// The states in which the call is allowed.
    const fn allowed(self) -> u8 {
        match self {
            Call::SetDebugLogging | Call::Reset | Call::FmuState => ALL_BUT_FATAL,
            Call::FreeInstance => ALL_BUT_FATAL | Fatal.bit(),
            Call::SetupExperiment | Call::EnterInitializationMode => Instantiated.bit(),
            Call::ExitInitializationMode => InitializationMode.bit(),
            Call::Terminate => mask(&[StepComplete, StepFailed]),
            Call::Get | Call::GetDirectionalDerivative => AFTER_INSTANTIATION,
            Call::Set | Call::SetRealInputDerivatives => mask(&[Instantiated, InitializationMode, StepComplete]),
            Call::GetRealOutputDerivatives => mask(&[StepComplete, StepFailed, Terminated, Error]),
            Call::DoStep => StepComplete.bit(),
            // No asynchronous stepping: a step is never in progress when the host can call.
            Call::CancelStep => 0,
            Call::GetStatus => mask(&[StepComplete, StepFailed, Terminated]),
        }
    }

    pub fn is_allowed_in(self, state: State) -> bool {
        self.allowed() & state.bit() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spot_checks_of_the_table() {
        assert!(Call::DoStep.is_allowed_in(StepComplete));
        assert!(!Call::DoStep.is_allowed_in(Error));
        assert!(!Call::Get.is_allowed_in(Instantiated));
        assert!(Call::Reset.is_allowed_in(Error));
        assert!(!Call::Reset.is_allowed_in(Fatal));
        assert!(Call::FreeInstance.is_allowed_in(Fatal));
        assert!(!Call::CancelStep.is_allowed_in(StepComplete));
        assert!(!Call::Set.is_allowed_in(Terminated));
    }
}
