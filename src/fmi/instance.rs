//! One FMU instance: the safe side of every FMI function, generic over the model.

use super::logger::Log;
use super::state_machine::{Call, State};
use super::types::{Status, FMI_FALSE};
use super::variables::{ValueType, Variable};
use super::{Model, ModelResult};

pub struct Instance<M: Model> {
    state: State,
    log: Log,
    time: f64,
    stop_time: Option<f64>,
    model: M,
}

/// Relative tolerance when comparing the host's time with ours (both add up step sizes).
const TIME_TOLERANCE: f64 = 1e-9;

fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= TIME_TOLERANCE * a.abs().max(b.abs()).max(1.0)
}

impl<M: Model> Instance<M> {
    pub fn new(log: Log) -> Self {
        Instance { state: State::Instantiated, log, time: 0.0, stop_time: None, model: M::new() }
    }

    pub fn state(&self) -> State {
        self.state
    }

    pub fn log(&self) -> &Log {
        &self.log
    }

    /// Logs an error and moves to the error state: the instance cannot go on until reset.
    pub fn fail(&mut self, function: &str, message: &str) -> Status {
        self.log.log(Status::Error, &format!("{function}: {message}"));
        if self.state != State::Fatal {
            self.state = State::Error;
        }
        Status::Error
    }

    /// Runs `body` if `call` is allowed now; any refusal becomes fmi2Error with a message.
    fn run(&mut self, call: Call, function: &str, body: impl FnOnce(&mut Self) -> ModelResult<Status>) -> Status {
        if !call.is_allowed_in(self.state) {
            let state = self.state;
            return self.fail(function, &format!("illegal call sequence: not allowed in state {state}"));
        }
        match body(self) {
            Ok(status) => status,
            Err(message) => self.fail(function, &message),
        }
    }

    fn variable(vr: u32, types: &[ValueType]) -> ModelResult<&'static Variable> {
        match M::VARIABLES.get(vr as usize) {
            Some(v) if types.contains(&v.value_type) => Ok(v),
            Some(v) => {
                Err(format!("value reference {vr} ({}) is a {:?} variable, not {:?}", v.name, v.value_type, types[0]))
            }
            None => Err(format!("unknown value reference {vr}")),
        }
    }

    /// May `v` take `value` now? Checks causality, the life-cycle phase and the declared range.
    fn check_set(&self, v: &Variable, value: f64) -> ModelResult<()> {
        if !v.is_settable() {
            return Err(format!("{} is a {:?} and cannot be set", v.name, v.causality));
        }
        let running = !matches!(self.state, State::Instantiated | State::InitializationMode);
        if running && !v.is_settable_while_running() {
            return Err(format!("{} is a fixed {:?} and cannot change after initialization", v.name, v.causality));
        }
        if !value.is_finite() {
            return Err(format!("{} = {value} is not a finite number", v.name));
        }
        if let Some((lo, hi)) = v.range_violation(value) {
            return Err(format!("{} = {value} is outside its range [{lo}, {hi}]", v.name));
        }
        Ok(())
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
            if !start.is_finite() {
                return Err(format!("startTime = {start} is not finite"));
            }
            if let Some(stop) = stop.filter(|s| !(s.is_finite() && *s >= start)) {
                return Err(format!("stopTime = {stop} must be finite and not before startTime = {start}"));
            }
            i.time = start;
            i.stop_time = stop;
            Ok(Status::Ok)
        })
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        self.run(Call::EnterInitializationMode, "fmi2EnterInitializationMode", |i| {
            i.state = State::InitializationMode;
            Ok(Status::Ok)
        })
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        self.run(Call::ExitInitializationMode, "fmi2ExitInitializationMode", |i| {
            i.model.exit_initialization()?;
            i.state = State::StepComplete;
            i.log.log(Status::Ok, &format!("initialized at t = {}", i.time));
            Ok(Status::Ok)
        })
    }

    pub fn terminate(&mut self) -> Status {
        self.run(Call::Terminate, "fmi2Terminate", |i| {
            i.state = State::Terminated;
            Ok(Status::Ok)
        })
    }

    pub fn reset(&mut self) -> Status {
        self.run(Call::Reset, "fmi2Reset", |i| {
            i.model = M::new();
            i.time = 0.0;
            i.stop_time = None;
            i.state = State::Instantiated;
            i.log.log(Status::Ok, "reset to start values");
            Ok(Status::Ok)
        })
    }

    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Status {
        self.run(Call::Get, "fmi2GetReal", |i| {
            for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
                Self::variable(vr, &[ValueType::Real])?;
                *value = i.model.get_real(vr)?;
            }
            Ok(Status::Ok)
        })
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Status {
        self.run(Call::Get, "fmi2GetInteger", |i| {
            for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
                Self::variable(vr, &[ValueType::Integer, ValueType::Enumeration])?;
                *value = i.model.get_integer(vr)?;
            }
            Ok(Status::Ok)
        })
    }

    /// The model has no Boolean or String variables: any value reference is refused.
    pub fn get_none(&mut self, function: &str, vrs: &[u32], value_type: ValueType) -> Status {
        self.run(Call::Get, function, |_| match vrs.first() {
            Some(&vr) => Self::variable(vr, &[value_type]).map(|_| Status::Ok),
            None => Ok(Status::Ok),
        })
    }

    /// Setting is all-or-nothing: every value is checked before any is applied.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.run(Call::Set, "fmi2SetReal", |i| {
            for (&vr, &value) in vrs.iter().zip(values) {
                i.check_set(Self::variable(vr, &[ValueType::Real])?, value)?;
            }
            for (&vr, &value) in vrs.iter().zip(values) {
                i.model.set_real(vr, value)?;
            }
            Ok(Status::Ok)
        })
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.run(Call::Set, "fmi2SetInteger", |i| {
            for (&vr, &value) in vrs.iter().zip(values) {
                i.check_set(Self::variable(vr, &[ValueType::Integer, ValueType::Enumeration])?, value as f64)?;
            }
            for (&vr, &value) in vrs.iter().zip(values) {
                i.model.set_integer(vr, value)?;
            }
            Ok(Status::Ok)
        })
    }

    pub fn set_none(&mut self, function: &str, vrs: &[u32], value_type: ValueType) -> Status {
        self.run(Call::Set, function, |_| match vrs.first() {
            Some(&vr) => Self::variable(vr, &[value_type]).map(|_| Status::Ok),
            None => Ok(Status::Ok),
        })
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        self.run(Call::DoStep, "fmi2DoStep", |i| {
            if !(h.is_finite() && h > 0.0) {
                return Err(format!("communicationStepSize = {h} must be finite and positive"));
            }
            if !(t.is_finite() && same_time(t, i.time)) {
                return Err(format!("currentCommunicationPoint = {t} is not the FMU's current time {}", i.time));
            }
            if let Some(stop) = i.stop_time.filter(|&stop| t + h > stop && !same_time(t + h, stop)) {
                return Err(format!("a step from {t} by {h} would pass the stop time {stop}"));
            }
            i.model.do_step(h)?;
            i.time = t + h;
            Ok(Status::Ok)
        })
    }

    /// No asynchronous stepping, so there is never a step to cancel.
    pub fn cancel_step(&mut self) -> Status {
        self.run(Call::CancelStep, "fmi2CancelStep", |_| Ok(Status::Ok))
    }

    /// fmi2GetStatus and friends: a step never pends, so only three kinds have an answer.
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        self.status_query("fmi2GetRealStatus", |i| i.time)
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

    /// Functions of capabilities not offered yet.
    pub fn unsupported(&mut self, call: Call, function: &str) -> Status {
        self.run(call, function, |_| Err("not supported by this version of the FMU".into()))
    }
}
