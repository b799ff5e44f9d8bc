//! The safe side of FMI 2.0 Model Exchange's own functions, for models whose halves both know
//! their [continuous states](crate::ContinuousStates). The host integrates; the instance checks
//! the state machine, the sizes and finiteness, and the model answers. There are no time
//! events and no step events; state events are the host's to locate, from the sign changes of
//! the event indicators. No event moves a state or needs a new discrete one (the model has
//! none): whether it comes from an indicator or from the host (discrete inputs, tunable
//! parameters), one fmi2NewDiscreteStates settles it, with the states where they are.

use super::continuous::ContinuousStates;
use super::instance::Instance;
use super::life::Phase;
use super::state_machine::Call;
use super::types::{EventInfo, Status, FMI_FALSE};
use super::Model;

impl<M> Instance<M>
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    /// Sets Model Exchange's mode of a running instance (event or continuous-time).
    fn set_mode(&mut self, call: Call, function: &str, continuous: bool) -> Status {
        self.run(call, function, |i| {
            if let Phase::Running { continuous_time, .. } = &mut i.life.phase {
                *continuous_time = continuous;
            }
            Ok(Status::Ok)
        })
    }

    pub fn enter_event_mode(&mut self) -> Status {
        self.set_mode(Call::EnterEventMode, "fmi2EnterEventMode", false)
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        self.set_mode(Call::EnterContinuousTimeMode, "fmi2EnterContinuousTimeMode", true)
    }

    /// Nothing is discrete inside the model: one call settles every event, with no next one and
    /// no jump of the states (a state event changes which right-hand side holds, not the states:
    /// the host need not re-initialize its integrator beyond restarting at the event).
    pub fn new_discrete_states(&mut self, info: &mut EventInfo) -> Status {
        self.run(Call::NewDiscreteStates, "fmi2NewDiscreteStates", |_| {
            *info = EventInfo {
                new_discrete_states_needed: FMI_FALSE,
                terminate_simulation: FMI_FALSE,
                nominals_of_continuous_states_changed: FMI_FALSE,
                values_of_continuous_states_changed: FMI_FALSE,
                next_event_time_defined: FMI_FALSE,
                next_event_time: 0.0,
            };
            Ok(Status::Ok)
        })
    }

    /// No step event: the host goes on integrating; what the model says of the accepted point
    /// is logged (fmi2Warning then).
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool, Status), Status> {
        let status = self.run(Call::CompletedIntegratorStep, "fmi2CompletedIntegratorStep", |i| {
            let news = i.life.news("fmi2CompletedIntegratorStep");
            Ok(i.warn(&news))
        });
        match status {
            Status::Ok | Status::Warning => Ok((false, false, status)),
            s => Err(s),
        }
    }

    /// The model does not depend on time explicitly: only the instance's clock moves.
    pub fn set_time(&mut self, t: f64) -> Status {
        self.run(Call::SetTime, "fmi2SetTime", |i| i.life.set_time(t).map(|_| Status::Ok))
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        self.run(Call::SetContinuousStates, "fmi2SetContinuousStates", |i| {
            i.life.set_continuous_states(x, "x").map(|_| Status::Ok)
        })
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        self.run(Call::GetContinuousStates, "fmi2GetContinuousStates", |i| {
            i.life.continuous_states(x, "x").map(|_| Status::Ok)
        })
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Status {
        self.run(Call::GetDerivatives, "fmi2GetDerivatives", |i| {
            i.life.derivatives(dx, "derivatives").map(|_| Status::Ok)
        })
    }

    pub fn get_nominals(&mut self, nominals: &mut [f64]) -> Status {
        self.run(Call::GetNominalsOfContinuousStates, "fmi2GetNominalsOfContinuousStates", |i| {
            i.life.nominals(nominals, "x_nominal").map(|_| Status::Ok)
        })
    }

    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Status {
        self.run(Call::GetContinuousStates, "fmi2GetEventIndicators", |i| {
            i.life.event_indicators(z, "eventIndicators").map(|_| Status::Ok)
        })
    }
}
