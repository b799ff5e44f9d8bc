//! FMI 3.0's state table, for Co-Simulation and Model Exchange in one: for every group of
//! functions, the states in which it may be called (FMI 3.0, sections 3.2 and 4.2, as the
//! Modelica Reference FMUs' fmi3Functions.c encodes them, for an FMU without event mode in
//! Co-Simulation, clocks, structural parameters or intermediate update).
//! Configuration, Reconfiguration, Clock Activation and Intermediate Update Mode are never
//! entered, and Co-Simulation's Step Mode is the core's [`StepComplete`].
//!
//! Where the Reference FMUs and the standard's text differ, the text (FMI 3.0.2, section 2.3,
//! "State: Terminated") decides: an fmi3Error moves the FMU to Terminated, so the core's
//! [`Error`] is that state, with Terminated's calls: getters, state derivatives, states, event
//! indicators and nominals (Model Exchange), output derivatives (Co-Simulation), partial
//! derivatives, the FMU-state calls, Reset and FreeInstance. Setters are not among them
//! (fmi3Functions.c accepts them there).

use fmi_core::state_machine::{Call, FmuStateNames, Standard, State::*, States};

/// The FMI 3.0 standard, as the core sees it.
pub struct Fmi3;

/// FMI 3.0 has no stepFailed state.
const ALL_BUT_FATAL: States = States::ALL_BUT_FATAL.without(States::of(&[StepFailed]));
/// Where partial derivatives can be asked for: everywhere after instantiation, the error state
/// included (the host may want to see what went wrong).
const READABLE: States =
    States::of(&[InitializationMode, EventMode, ContinuousTimeMode, StepComplete, Terminated, Error]);

impl Standard for Fmi3 {
    /// Co-Simulation between steps is FMI 3.0's Step Mode.
    const STEP_COMPLETE: &'static str = "StepMode";
    /// Not FMI 2.0's tag: bytes an FMI 2.0 instance serialized are refused here, and back.
    const STATE_TAG: &'static [u8; 8] = b"FMI3STAT";
    #[rustfmt::skip]
    const FMU_STATE: FmuStateNames = FmuStateNames {
        handle: "FMUState", get: "fmi3GetFMUState", set: "fmi3SetFMUState", free: "fmi3FreeFMUState",
        size: "fmi3SerializedFMUStateSize", serialize: "fmi3SerializeFMUState", deserialize: "fmi3DeserializeFMUState" };

    fn allowed(call: Call) -> States {
        match call {
            Call::SetDebugLogging | Call::Reset | Call::FmuState | Call::Count => ALL_BUT_FATAL,
            Call::FreeInstance => ALL_BUT_FATAL.and(States::of(&[Fatal])),
            Call::EnterInitializationMode => States::of(&[Instantiated]),
            Call::ExitInitializationMode => States::of(&[InitializationMode]),
            Call::EnterEventMode => States::of(&[ContinuousTimeMode]),
            Call::Terminate => States::of(&[EventMode, ContinuousTimeMode, StepComplete]),
            // FMI 3.0 (unlike 2.0) lets values be read in Instantiated too: the start values.
            Call::Get => READABLE.and(States::of(&[Instantiated])),
            Call::Derivatives => READABLE,
            // Which variables may be set in which state is the variable's business (inputs and
            // tunable parameters while running, continuous inputs alone in Continuous-Time Mode).
            Call::Set => States::of(&[Instantiated, InitializationMode, EventMode, ContinuousTimeMode, StepComplete]),
            Call::UpdateDiscreteStates | Call::EnterContinuousTimeMode => States::of(&[EventMode]),
            Call::CompletedIntegratorStep | Call::SetContinuousStates => States::of(&[ContinuousTimeMode]),
            Call::SetTime => States::of(&[EventMode, ContinuousTimeMode]),
            Call::GetContinuousStates | Call::GetDerivatives | Call::GetEventIndicators | Call::GetNominals => {
                States::of(&[InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error])
            }
            Call::GetOutputDerivatives => States::of(&[StepComplete, Terminated, Error]),
            Call::DoStep => States::of(&[StepComplete]),
            // Only after event mode, which Co-Simulation without hasEventMode never enters.
            Call::EnterStepMode => States::NONE,
            // FMI 2.0's alone.
            Call::SetupExperiment | Call::SetInputDerivatives | Call::CancelStep | Call::GetStatus => States::NONE,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_core::{Interface, State};

    fn allowed(call: Call, state: State) -> bool {
        Fmi3::allowed(call).contains(state)
    }

    #[test]
    fn spot_checks_of_the_table() {
        assert!(allowed(Call::DoStep, StepComplete));
        assert!(!allowed(Call::DoStep, InitializationMode));
        assert!(!Call::DoStep.belongs_to(Interface::ModelExchange));
        assert!(!Call::SetTime.belongs_to(Interface::CoSimulation));
        assert!(allowed(Call::SetContinuousStates, ContinuousTimeMode));
        assert!(!allowed(Call::SetContinuousStates, EventMode));
        assert!(allowed(Call::Get, Instantiated));
        assert!(!allowed(Call::Derivatives, Instantiated));
        assert!(allowed(Call::Reset, Error) && !allowed(Call::Reset, Fatal));
        assert!(allowed(Call::FreeInstance, Fatal));
        assert!(!allowed(Call::Set, Terminated));
        let every = [Instantiated, InitializationMode, EventMode, ContinuousTimeMode, StepComplete, Terminated, Error];
        assert!(every.into_iter().chain([Fatal]).all(|s| !allowed(Call::EnterStepMode, s)));
    }
}
