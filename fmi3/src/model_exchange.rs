//! The safe side of FMI 3.0 Model Exchange's own functions, for models whose halves both know
//! their [continuous states](fmi2::ContinuousStates): the checks are fmi2's
//! ([`fmi2::access`]), the names and the state machine FMI 3.0's. The event indicators are the
//! model's (as FMI 2.0's are), each also a Float64 variable; there are no time events, and no
//! event, a state event or one from the host (discrete inputs, tunable parameters), moves the
//! states.

use fmi2::life::Phase;
use fmi2::{ContinuousStates, Model};

use super::instance::{Indicators, Instance};
use super::state_machine::Call;
use super::types::Status;

impl<M> Indicators<M>
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    /// The model's event indicators, as many as its modelDescription declares.
    pub const DECLARED: Self =
        Indicators { count: M::EVENT_INDICATORS, compute: |life, z| life.event_indicators(z, "eventIndicators") };
}

impl<M> Instance<M>
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    /// Sets the mode of a running Model Exchange instance (event or continuous-time).
    fn set_mode(&mut self, call: Call, function: &str, continuous: bool) -> Status {
        self.run(call, function, |i| {
            if let Phase::Running { continuous_time, .. } = &mut i.life.phase {
                *continuous_time = continuous;
            }
            Ok(())
        })
    }

    pub fn enter_event_mode(&mut self) -> Status {
        self.set_mode(Call::EnterEventMode, "fmi3EnterEventMode", false)
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        self.set_mode(Call::EnterContinuousTimeMode, "fmi3EnterContinuousTimeMode", true)
    }

    /// Nothing is discrete inside the model: one call settles every event, with no next one,
    /// so every flag fmi3UpdateDiscreteStates reports is false.
    pub fn update_discrete_states(&mut self) -> Status {
        self.run(Call::UpdateDiscreteStates, "fmi3UpdateDiscreteStates", |_| Ok(()))
    }

    /// No step event and no termination: the host goes on integrating; what the model says of
    /// the accepted point is logged (fmi3Warning then).
    pub fn completed_integrator_step(&mut self) -> Status {
        let mut news = Vec::new();
        let status = self.run(Call::CompletedIntegratorStep, "fmi3CompletedIntegratorStep", |i| {
            news = i.life.news("fmi3CompletedIntegratorStep");
            Ok(())
        });
        self.warn(status, &news)
    }

    pub fn set_time(&mut self, t: f64) -> Status {
        self.run(Call::SetTime, "fmi3SetTime", |i| i.life.set_time(t))
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        self.run(Call::SetContinuousStates, "fmi3SetContinuousStates", |i| {
            i.life.set_continuous_states(x, "continuousStates")
        })
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        self.run(Call::GetContinuousStates, "fmi3GetContinuousStates", |i| {
            i.life.continuous_states(x, "continuousStates")
        })
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Status {
        self.run(Call::GetContinuousStates, "fmi3GetContinuousStateDerivatives", |i| {
            i.life.derivatives(dx, "derivatives")
        })
    }

    pub fn get_nominals(&mut self, nominals: &mut [f64]) -> Status {
        self.run(Call::GetContinuousStates, "fmi3GetNominalsOfContinuousStates", |i| {
            i.life.nominals(nominals, "nominals")
        })
    }

    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Status {
        self.run(Call::GetContinuousStates, "fmi3GetEventIndicators", |i| {
            (Indicators::DECLARED.compute)(&mut i.life, z)
        })
    }
}
