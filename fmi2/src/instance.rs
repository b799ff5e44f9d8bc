//! The FMI 2.0 instance: the core's instance under FMI 2.0's table, with the functions only
//! FMI 2.0 has (its experiment setup, Real and Integer access, Co-Simulation's step, status
//! queries and input derivatives, Model Exchange's event info).

use fmi_core::access::INTEGERS;
use fmi_core::life::Phase;
use fmi_core::{Call, Model};

use super::state_machine::Fmi2;
use super::types::{EventInfo, Status, FMI_FALSE};

fmi_core::standard_instance!(
    /// One FMI 2.0 component.
    Instance,
    Fmi2
);

impl<M: Model> Instance<M> {
    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        self.run(Call::SetupExperiment, |i| i.life.set_experiment(tolerance, start, stop).map(|_| Status::Ok))
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        self.run(Call::EnterInitializationMode, |i| {
            i.life.enter_initialization();
            Ok(Status::Ok)
        })
    }

    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Status {
        self.run(Call::Get, |i| i.life.get_reals(vrs, values).map(|_| Status::Ok))
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Status {
        self.run(Call::Get, |i| i.life.get_integers(vrs, values, &INTEGERS).map(|_| Status::Ok))
    }

    /// Setting is all-or-nothing: every value is checked before any is applied.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.run(Call::Set, |i| i.life.set_reals(vrs, values).map(|_| Status::Ok))
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.run(Call::Set, |i| i.life.set_integers(vrs, values, &INTEGERS).map(|_| Status::Ok))
    }

    /// A step the model cannot complete but a shorter one might (it would leave the model's
    /// domain) answers fmi2Discard with the model and the time as before the step, and the
    /// instance is in stepFailed (FMI 2.0.4, section 4.2.2: "the slave computed successfully
    /// only a subinterval of the communication step", here an empty one; redoing the step is
    /// fmi2SetFMUstate, then fmi2DoStep with a shorter communicationStepSize). There, section
    /// 4.2.4's table allows the getters ("retrieved values are usable for debugging only": they
    /// are those of the step's start), the status queries, the FMU-state functions, fmi2Reset and
    /// fmi2Terminate, and refuses fmi2DoStep and the setters.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        let status = self.0.do_step(t, h);
        if let (Status::Discard, Phase::Running { step_failed, .. }) = (status, &mut self.life.phase) {
            *step_failed = true;
        }
        status
    }

    /// No asynchronous stepping, so there is never a step to cancel.
    pub fn cancel_step(&mut self) -> Status {
        self.run(Call::CancelStep, |_| Ok(Status::Ok))
    }

    /// fmi2GetStatus and friends: a step never pends, so only three kinds have an answer.
    /// fmi2LastSuccessfulTime is "the end time of the last successfully completed
    /// communication step" (FMI 2.0.4, section 4.2.3): the instance's time, where a discarded
    /// step left it.
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        self.status_query(|i| i.life.time)
    }

    pub fn do_step_status(&mut self) -> Result<Status, Status> {
        self.status_query(|_| Status::Ok)
    }

    /// fmi2Terminated is true "if the slave wants to terminate the simulation" (section 4.2.3):
    /// never, a discarded step included (the state is the step's start, from which a shorter
    /// step may go on).
    pub fn terminated_status(&mut self) -> Result<i32, Status> {
        self.status_query(|_| FMI_FALSE)
    }

    fn status_query<T>(&mut self, answer: impl FnOnce(&fmi_core::Instance<M, Fmi2>) -> T) -> Result<T, Status> {
        let mut out = None;
        let status = self.run(Call::GetStatus, |i| {
            out = Some(answer(i));
            Ok(Status::Ok)
        });
        out.ok_or(status)
    }

    /// A status kind with no answer for this FMU (e.g. pending status: nothing ever pends).
    pub fn no_status(&mut self, kind: i32) -> Status {
        self.run(Call::GetStatus, |i| {
            i.warn(&format!("status kind {kind} is not available (no asynchronous steps)"));
            Ok(Status::Discard)
        })
    }

    pub fn set_real_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Status {
        self.run(Call::SetInputDerivatives, |i| i.life.set_input_derivatives(vrs, orders, values).map(|_| Status::Ok))
    }

    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Status {
        self.run(Call::Derivatives, |i| {
            i.life.directional_derivative(unknowns, knowns, dv_known, dv_unknown).map(|_| Status::Ok)
        })
    }

    /// Nothing is discrete inside the model: one call settles every event, with no next one and
    /// no jump of the states (a state event changes which right-hand side holds, not the states:
    /// the host need not re-initialize its integrator beyond restarting at the event).
    pub fn new_discrete_states(&mut self, info: &mut EventInfo) -> Status
    where
        M: fmi_core::ContinuousStates,
    {
        let status = self.update_discrete_states();
        if status == Status::Ok {
            *info = EventInfo {
                new_discrete_states_needed: FMI_FALSE,
                terminate_simulation: FMI_FALSE,
                nominals_of_continuous_states_changed: FMI_FALSE,
                values_of_continuous_states_changed: FMI_FALSE,
                next_event_time_defined: FMI_FALSE,
                next_event_time: 0.0,
            };
        }
        status
    }
}
