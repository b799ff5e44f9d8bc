//! One FMU instance: the safe side of every FMI function, generic over the model.

use super::access::{variable, INTEGERS};
use super::life::{each_half, Life, Phase, Snapshot};
use super::logger::Log;
use super::state_machine::{Call, Interface, State};
use super::types::{Status, FMI_FALSE};
use super::variables::{Causality, ValueType};
use super::{Model, ModelResult, Values};

pub struct Instance<M: Model> {
    pub(crate) life: Life<M>,
    log: Log,
}

impl<M: Model> Instance<M> {
    pub fn new(log: Log, interface: Interface) -> Self {
        Instance { life: Life::start(interface), log }
    }

    /// The standard's state, as the interface, the phase and the error flag say.
    pub fn state(&self) -> State {
        let me = self.life.interface == Interface::ModelExchange;
        match (&self.life.phase, self.life.failed) {
            (_, true) => State::Error,
            (Phase::Configuring { initializing: false, .. }, _) => State::Instantiated,
            (Phase::Configuring { initializing: true, .. }, _) => State::InitializationMode,
            (Phase::Running { terminated: true, .. }, _) => State::Terminated,
            (Phase::Running { .. }, _) if !me => State::StepComplete,
            (Phase::Running { continuous_time: false, .. }, _) => State::EventMode,
            (Phase::Running { continuous_time: true, .. }, _) => State::ContinuousTimeMode,
        }
    }

    pub fn log(&self) -> &Log {
        &self.log
    }

    /// Logs an error and moves to the error state: the instance cannot go on until reset.
    pub fn fail(&mut self, function: &str, message: &str) -> Status {
        self.log.log(Status::Error, &format!("{function}: {message}"));
        self.life.failed = true;
        Status::Error
    }

    /// Runs `body` if `call` is allowed now; any refusal becomes fmi2Error with a message.
    pub(crate) fn run(
        &mut self,
        call: Call,
        function: &str,
        body: impl FnOnce(&mut Self) -> ModelResult<Status>,
    ) -> Status {
        if !call.belongs_to(self.life.interface) {
            let interface = self.life.interface;
            return self.fail(
                function,
                &format!("not a function of {interface:?}, the interface this instance was instantiated for"),
            );
        }
        if !call.is_allowed_in(self.state()) {
            let state = self.state();
            return self.fail(function, &format!("illegal call sequence: not allowed in state {state}"));
        }
        match body(self) {
            Ok(status) => status,
            Err(message) => self.fail(function, &message),
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        self.run(Call::SetDebugLogging, "fmi2SetDebugLogging", |i| {
            let unknown = i.log.set_categories(on, categories);
            if unknown.is_empty() {
                return Ok(Status::Ok);
            }
            i.log.log(Status::Warning, &format!("fmi2SetDebugLogging: unknown log categories {unknown:?} ignored"));
            Ok(Status::Warning)
        })
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Status {
        self.run(Call::SetupExperiment, "fmi2SetupExperiment", |i| {
            i.life.set_experiment(start, stop).map(|_| Status::Ok)
        })
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        self.run(Call::EnterInitializationMode, "fmi2EnterInitializationMode", |i| {
            if let Phase::Configuring { initializing, .. } = &mut i.life.phase {
                *initializing = true;
            }
            Ok(Status::Ok)
        })
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        self.run(Call::ExitInitializationMode, "fmi2ExitInitializationMode", |i| {
            let warnings = i.life.start_running()?;
            for warning in &warnings {
                i.log.log(Status::Warning, &format!("fmi2ExitInitializationMode: {warning}"));
            }
            i.log.log(Status::Ok, &format!("initialized at t = {}", i.life.time));
            Ok(if warnings.is_empty() { Status::Ok } else { Status::Warning })
        })
    }

    pub fn terminate(&mut self) -> Status {
        self.run(Call::Terminate, "fmi2Terminate", |i| {
            if let Phase::Running { terminated, .. } = &mut i.life.phase {
                *terminated = true;
            }
            Ok(Status::Ok)
        })
    }

    pub fn reset(&mut self) -> Status {
        self.run(Call::Reset, "fmi2Reset", |i| {
            i.life = Life::start(i.life.interface);
            i.log.log(Status::Ok, "reset to start values");
            Ok(Status::Ok)
        })
    }

    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Status {
        self.run(Call::Get, "fmi2GetReal", |i| i.life.get_reals(vrs, values).map(|_| Status::Ok))
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Status {
        self.run(Call::Get, "fmi2GetInteger", |i| i.life.get_integers(vrs, values, &INTEGERS).map(|_| Status::Ok))
    }

    /// The model has no Boolean or String variables: any value reference is refused.
    pub fn get_none(&mut self, function: &str, vrs: &[u32], value_type: ValueType) -> Status {
        self.run(Call::Get, function, |_| match vrs.first() {
            Some(&vr) => variable::<M>(vr, &[value_type]).map(|_| Status::Ok),
            None => Ok(Status::Ok),
        })
    }

    /// Setting is all-or-nothing: every value is checked before any is applied.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.run(Call::Set, "fmi2SetReal", |i| i.life.set_reals(vrs, values).map(|_| Status::Ok))
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.run(Call::Set, "fmi2SetInteger", |i| i.life.set_integers(vrs, values, &INTEGERS).map(|_| Status::Ok))
    }

    pub fn set_none(&mut self, function: &str, vrs: &[u32], value_type: ValueType) -> Status {
        self.run(Call::Set, function, |_| match vrs.first() {
            Some(&vr) => variable::<M>(vr, &[value_type]).map(|_| Status::Ok),
            None => Ok(Status::Ok),
        })
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        self.run(Call::DoStep, "fmi2DoStep", |i| {
            i.life.do_step(t, h)?;
            let news = i.life.news("fmi2DoStep");
            Ok(i.warn(&news))
        })
    }

    /// Logs each message as a warning: fmi2Warning if there was one, else fmi2OK.
    pub(crate) fn warn(&self, messages: &[String]) -> Status {
        for message in messages {
            self.log.log(Status::Warning, message);
        }
        if messages.is_empty() {
            Status::Ok
        } else {
            Status::Warning
        }
    }

    /// No asynchronous stepping, so there is never a step to cancel.
    pub fn cancel_step(&mut self) -> Status {
        self.run(Call::CancelStep, "fmi2CancelStep", |_| Ok(Status::Ok))
    }

    /// fmi2GetStatus and friends: a step never pends, so only three kinds have an answer.
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        self.status_query("fmi2GetRealStatus", |i| i.life.time)
    }

    pub fn do_step_status(&mut self) -> Result<Status, Status> {
        self.status_query("fmi2GetStatus", |_| Status::Ok)
    }

    pub fn terminated_status(&mut self) -> Result<i32, Status> {
        self.status_query("fmi2GetBooleanStatus", |_| FMI_FALSE)
    }

    fn status_query<T>(&mut self, function: &str, answer: impl FnOnce(&Self) -> T) -> Result<T, Status> {
        let mut out = None;
        let status = self.run(Call::GetStatus, function, |i| {
            out = Some(answer(i));
            Ok(Status::Ok)
        });
        out.ok_or(status)
    }

    /// A status kind with no answer for this FMU (e.g. pending status: nothing ever pends).
    pub fn no_status(&mut self, function: &str, kind: i32) -> Status {
        self.run(Call::GetStatus, function, |i| {
            i.log.log(
                Status::Warning,
                &format!("{function}: status kind {kind} is not available (no asynchronous steps)"),
            );
            Ok(Status::Discard)
        })
    }

    pub fn get_fmu_state(&mut self) -> Result<Snapshot<M>, Status> {
        let mut out = None;
        let status = self.run(Call::FmuState, "fmi2GetFMUstate", |i| {
            out = Some(Snapshot(i.life.clone()));
            Ok(Status::Ok)
        });
        out.ok_or(status)
    }

    /// Restores a saved state, the state machine's included (so it also leaves the error state).
    pub fn set_fmu_state(&mut self, snapshot: &Snapshot<M>) -> Status {
        self.run(Call::FmuState, "fmi2SetFMUstate", |i| {
            if snapshot.0.interface != i.life.interface {
                return Err(format!("the FMU state was saved by a {:?} instance", snapshot.0.interface));
            }
            i.life = snapshot.0.clone();
            Ok(Status::Ok)
        })
    }

    /// Checks that an FMU-state function may run now (for the ones that only touch the state).
    pub fn fmu_state_call(&mut self, function: &str, body: impl FnOnce() -> ModelResult<()>) -> Status {
        self.run(Call::FmuState, function, |_| body().map(|_| Status::Ok))
    }

    pub fn set_real_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Status {
        self.run(Call::SetRealInputDerivatives, "fmi2SetRealInputDerivatives", |i| {
            for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
                let v = variable::<M>(vr, &[ValueType::Real])?;
                if v.causality != Causality::Input {
                    return Err(format!("{} is not an input", v.name));
                }
                if order != 1 {
                    return Err(format!("derivative order {order} of {} is not supported (only 1)", v.name));
                }
                if !value.is_finite() {
                    return Err(format!("the derivative of {} = {value} is not finite", v.name));
                }
            }
            for (&vr, &value) in vrs.iter().zip(values) {
                each_half!(&mut i.life.phase, m => m.set_input_derivative(vr, value))?;
            }
            Ok(Status::Ok)
        })
    }

    pub fn get_real_output_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &mut [f64]) -> Status {
        self.run(Call::GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives", |i| {
            i.life.output_derivatives(vrs, orders, values).map(|_| Status::Ok)
        })
    }

    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Status {
        self.run(Call::GetDirectionalDerivative, "fmi2GetDirectionalDerivative", |i| {
            i.life.directional_derivative(unknowns, knowns, dv_known, dv_unknown).map(|_| Status::Ok)
        })
    }
}
