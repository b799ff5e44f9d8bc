//! The safe side of Model Exchange's own functions, for models that know their
//! [continuous states](crate::ContinuousStates), the same in both standards: the host
//! integrates; the instance checks the state machine, the sizes and finiteness, and the model
//! answers. There are no time events and no step events; state events are the host's to
//! locate, from the sign changes of the event indicators. No event moves a state or needs a
//! new discrete one (the model has none): whether it comes from an indicator or from the host
//! (discrete inputs, tunable parameters), one update of the discrete states settles it, with
//! the states where they are. `what` is the name the standard gives the host's array.

use super::continuous::ContinuousStates;
use super::instance::Instance;
use super::life::Phase;
use super::state_machine::{Call, Standard};
use super::{Model, Status};

impl<M: Model + ContinuousStates, S: Standard> Instance<M, S> {
    /// Sets Model Exchange's mode of a running instance (event or continuous-time).
    fn set_mode(&mut self, call: Call, continuous: bool) -> Status {
        self.run(call, |i| {
            if let Phase::Running { continuous_time, .. } = &mut i.life.phase {
                *continuous_time = continuous;
            }
            Ok(Status::Ok)
        })
    }

    pub fn enter_event_mode(&mut self) -> Status {
        self.set_mode(Call::EnterEventMode, false)
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        self.set_mode(Call::EnterContinuousTimeMode, true)
    }

    /// Nothing is discrete inside the model: one call settles every event, with no next one
    /// and no jump of the states, so every flag the standard reports is false.
    pub fn update_discrete_states(&mut self) -> Status {
        self.run(Call::UpdateDiscreteStates, |_| Ok(Status::Ok))
    }

    /// No step event and no termination: the host goes on integrating; what the model says of
    /// the accepted point is logged (Warning then).
    pub fn completed_integrator_step(&mut self) -> Status {
        self.run(Call::CompletedIntegratorStep, |i| Ok(i.news()))
    }

    /// The model does not depend on time explicitly: only the instance's clock moves.
    pub fn set_time(&mut self, t: f64) -> Status {
        self.run(Call::SetTime, |i| i.life.set_time(t).map(|_| Status::Ok))
    }

    /// States outside the model's domain are Discard with the states as they were (FMI 3.0.2,
    /// 3.2.1: Discard "should be returned if the FMU rejects any of the state values"; FMI
    /// 2.0.4, 2.1.3 lists fmi2SetContinuousStates among the functions that may discard): the
    /// getters then answer for the last states set, and the solver tries a smaller step.
    pub fn set_continuous_states(&mut self, x: &[f64], what: &str) -> Status {
        self.attempt(Call::SetContinuousStates, |i| i.life.set_continuous_states(x, what).map(|_| Status::Ok))
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64], what: &str) -> Status {
        self.run(Call::GetContinuousStates, |i| i.life.continuous_states(x, what).map(|_| Status::Ok))
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64], what: &str) -> Status {
        self.run(Call::GetDerivatives, |i| i.life.derivatives(dx, what).map(|_| Status::Ok))
    }

    pub fn get_nominals(&mut self, nominals: &mut [f64], what: &str) -> Status {
        self.run(Call::GetNominals, |i| i.life.nominals(nominals, what).map(|_| Status::Ok))
    }

    pub fn get_event_indicators(&mut self, z: &mut [f64], what: &str) -> Status {
        self.run(Call::GetEventIndicators, |i| i.life.event_indicators(z, what).map(|_| Status::Ok))
    }
}
