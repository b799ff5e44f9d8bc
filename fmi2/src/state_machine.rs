//! FMI 2.0's state table, for Co-Simulation and Model Exchange in one: for every group of
//! functions, the states in which it may be called (FMI 2.0.4, the tables of sections 3.2.3
//! for Model Exchange and 4.2.4 for Co-Simulation, as the standard's own fmuTemplate and the
//! Modelica Reference FMUs encode them). The two interfaces share Instantiated,
//! InitializationMode, Terminated and Error; a call of the other interface is refused whatever
//! the state (the core's [`Call::belongs_to`]). Three cells that look odd are the standard's:
//! fmi2GetDerivatives is not allowed in Initialization Mode while fmi2GetEventIndicators and
//! fmi2GetContinuousStates are, and fmi2SetTime is allowed in Event Mode as well as in
//! Continuous-Time Mode.

use fmi_core::state_machine::{Call, FmuStateNames, Standard, State::*, States};

/// The FMI 2.0 standard, as the core sees it.
pub struct Fmi2;

const ALL_BUT_FATAL: States = States::ALL_BUT_FATAL;
const AFTER_INSTANTIATION: States = ALL_BUT_FATAL.without(States::of(&[Instantiated]));
const RUNNING_ME: States = States::of(&[EventMode, ContinuousTimeMode]);

impl Standard for Fmi2 {
    fn allowed(call: Call) -> States {
        match call {
            Call::SetDebugLogging | Call::Reset | Call::FmuState => ALL_BUT_FATAL,
            Call::FreeInstance => ALL_BUT_FATAL.and(States::of(&[Fatal])),
            Call::SetupExperiment | Call::EnterInitializationMode => States::of(&[Instantiated]),
            Call::ExitInitializationMode => States::of(&[InitializationMode]),
            Call::Terminate => States::of(&[StepComplete, StepFailed]).and(RUNNING_ME),
            Call::Get | Call::Derivatives => AFTER_INSTANTIATION,
            // Which values may change in continuous-time mode is the instance's check.
            Call::Set => States::of(&[Instantiated, InitializationMode, StepComplete]).and(RUNNING_ME),
            Call::SetInputDerivatives => States::of(&[Instantiated, InitializationMode, StepComplete]),
            Call::GetOutputDerivatives => States::of(&[StepComplete, StepFailed, Terminated, Error]),
            Call::DoStep => States::of(&[StepComplete]),
            // No asynchronous stepping: a step is never in progress when the host can call.
            Call::CancelStep => States::NONE,
            Call::GetStatus => States::of(&[StepComplete, StepFailed, Terminated]),
            Call::EnterEventMode | Call::SetTime => RUNNING_ME,
            Call::UpdateDiscreteStates | Call::EnterContinuousTimeMode => States::of(&[EventMode]),
            Call::CompletedIntegratorStep | Call::SetContinuousStates => States::of(&[ContinuousTimeMode]),
            Call::GetContinuousStates | Call::GetEventIndicators => {
                States::of(&[InitializationMode, Terminated, Error]).and(RUNNING_ME)
            }
            Call::GetDerivatives => States::of(&[Terminated, Error]).and(RUNNING_ME),
            Call::GetNominals => States::of(&[Instantiated, Terminated, Error]).and(RUNNING_ME),
            // FMI 3.0's alone.
            Call::Count | Call::EnterStepMode => States::NONE,
        }
    }

    const STEP_COMPLETE: &'static str = "StepComplete";
    const STATE_TAG: &'static [u8; 8] = b"FMI2CSST";
    #[rustfmt::skip]
    const FMU_STATE: FmuStateNames = FmuStateNames { handle: "FMUstate",
        get: "fmi2GetFMUstate", set: "fmi2SetFMUstate", free: "fmi2FreeFMUstate", size: "fmi2SerializedFMUstateSize",
        serialize: "fmi2SerializeFMUstate", deserialize: "fmi2DeSerializeFMUstate" };
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_core::Interface;

    fn allowed(call: Call, state: fmi_core::State) -> bool {
        Fmi2::allowed(call).contains(state)
    }

    #[test]
    fn spot_checks_of_the_table() {
        assert!(allowed(Call::DoStep, StepComplete));
        assert!(!allowed(Call::DoStep, Error));
        assert!(!allowed(Call::Get, Instantiated));
        assert!(allowed(Call::Reset, Error));
        assert!(!allowed(Call::Reset, Fatal));
        assert!(allowed(Call::FreeInstance, Fatal));
        assert!(!allowed(Call::CancelStep, StepComplete));
        assert!(!allowed(Call::Set, Terminated));
        assert!(allowed(Call::SetContinuousStates, ContinuousTimeMode));
        assert!(!allowed(Call::SetContinuousStates, EventMode));
        assert!(allowed(Call::GetNominals, Instantiated));
        assert!(!allowed(Call::GetDerivatives, InitializationMode));
        assert!(!allowed(Call::DoStep, EventMode));
        assert!(!Call::DoStep.belongs_to(Interface::ModelExchange));
        assert!(!Call::SetTime.belongs_to(Interface::CoSimulation));
        assert!(Call::Get.belongs_to(Interface::ModelExchange));
        // After a discarded step: read, query, restore or end; no step, no setter.
        assert!(!allowed(Call::DoStep, StepFailed) && !allowed(Call::Set, StepFailed));
        assert!([Call::Get, Call::GetStatus, Call::FmuState, Call::Reset, Call::Terminate]
            .into_iter()
            .all(|call| allowed(call, StepFailed)));
    }
}
