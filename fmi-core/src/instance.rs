//! One FMU instance, generic over the model and the standard: its life, its log, and the
//! calls whose body is the same in every standard (they differ only in the state table and
//! the function's name, which the C boundary records as the call comes in).

use std::marker::PhantomData;

use super::access::variable;
use super::life::{Life, Phase, Snapshot};
use super::logger::Log;
use super::state_machine::{Call, Interface, Named, Standard, State};
use super::variables::ValueType;
use super::{Failure, Model, ModelError, ModelResult, Outcome, Status};

pub struct Instance<M: Model, S: Standard> {
    pub life: Life<M>,
    log: Log,
    /// The C function being served, for messages (set by [`crate::ffi::with`]).
    function: &'static str,
    standard: PhantomData<S>,
}

impl<M: Model, S: Standard> Instance<M, S> {
    pub fn new(log: Log, interface: Interface) -> Self {
        Instance { life: Life::start(interface), log, function: "", standard: PhantomData }
    }

    /// The standard's state, as the interface, the phase and the error flag say.
    pub fn state(&self) -> State {
        match (&self.life.phase, self.life.failed) {
            (_, true) => State::Error,
            (Phase::Configuring { initializing: false, .. }, _) => State::Instantiated,
            (Phase::Configuring { initializing: true, .. }, _) => State::InitializationMode,
            (Phase::Running { terminated: true, .. }, _) => State::Terminated,
            (Phase::Running { step_failed: true, .. }, _) => State::StepFailed,
            (Phase::Running { .. }, _) if self.life.interface == Interface::CoSimulation => State::StepComplete,
            (Phase::Running { continuous_time: false, .. }, _) => State::EventMode,
            (Phase::Running { continuous_time: true, .. }, _) => State::ContinuousTimeMode,
        }
    }

    pub fn log(&self) -> &Log {
        &self.log
    }

    /// The C function being served.
    pub fn function(&self) -> &'static str {
        self.function
    }

    pub(crate) fn serve(&mut self, function: &'static str) {
        self.function = function;
    }

    /// Logs an error of the current function and moves to the error state: the instance
    /// cannot go on until reset.
    pub fn fail(&mut self, message: &str) -> Status {
        self.log.log(Status::Error, &format!("{}: {message}", self.function));
        self.life.failed = true;
        Status::Error
    }

    /// Logs why the current function was discarded and answers Discard: the model is as it
    /// was before the call, and the instance goes on. What the standards say of it: FMI 3.0.2,
    /// section 2.2.4 (fmi3Discard: "the FMU is in the same state as before the call. The output
    /// argument values are undefined, but the computation may continue"); FMI 2.0.4, section
    /// 2.1.3 (fmi2Discard, for Model Exchange "perform a smaller step size and evaluate the
    /// model equations again", e.g. "a function is outside of its domain").
    pub fn discard(&mut self, message: &str) -> Status {
        self.log.log(Status::Discard, &format!("{}: {message}", self.function));
        Status::Discard
    }

    /// Logs a warning of the current function.
    pub fn warn(&self, message: &str) {
        self.log.log(Status::Warning, &format!("{}: {message}", self.function));
    }

    /// Logs what the running model says of the point it reached as warnings led by the function
    /// and the time (to the microsecond: a sum of steps is no round number): Warning if it said
    /// anything, else OK.
    pub fn news(&mut self) -> Status {
        let news = self.life.news();
        if news.is_empty() {
            return Status::Ok;
        }
        let time = (self.life.time * 1e6).round() / 1e6;
        for message in &news {
            self.log.log(Status::Warning, &format!("{} at t = {time} s: {message}", self.function));
        }
        Status::Warning
    }

    /// A communication step (both standards), then what the model says of its end; a step the
    /// model cannot complete but a shorter one might is Discard.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        self.attempt(Call::DoStep, |i| {
            i.life.do_step(t, h)?;
            Ok(i.news())
        })
    }

    /// Runs `body` if `call` belongs to this interface and the standard's table allows it now;
    /// any refusal becomes Error with a message.
    pub fn run(&mut self, call: Call, body: impl FnOnce(&mut Self) -> ModelResult<Status>) -> Status {
        self.attempt(call, |i| body(i).map_err(ModelError::from))
    }

    /// As [`Instance::run`], for a body that may fail recoverably: its failure becomes Discard
    /// or Error, as its kind says.
    pub fn attempt(&mut self, call: Call, body: impl FnOnce(&mut Self) -> Outcome<Status>) -> Status {
        if !call.belongs_to(self.life.interface) {
            let interface = self.life.interface;
            return self
                .fail(&format!("not a function of {interface:?}, the interface this instance was instantiated for"));
        }
        let state = self.state();
        if !S::allowed(call).contains(state) {
            return self
                .fail(&format!("illegal call sequence: not allowed in state {}", Named::<S>(state, PhantomData)));
        }
        match body(self) {
            Ok(status) => status,
            Err(ModelError { kind: Failure::Discard, message }) => self.discard(&message),
            Err(ModelError { kind: Failure::Error, message }) => self.fail(&message),
        }
    }

    /// A function this FMU does not offer (its capability flag is false): always Error.
    pub fn unsupported(&mut self, why: &str) -> Status {
        self.fail(&format!("not supported: {why}"))
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        self.run(Call::SetDebugLogging, |i| {
            let unknown = i.log.set_categories(on, categories);
            if unknown.is_empty() {
                return Ok(Status::Ok);
            }
            i.warn(&format!("unknown log categories {unknown:?} ignored"));
            Ok(Status::Warning)
        })
    }

    /// Warning when the model warns about its configuration (each logged; the run started).
    pub fn exit_initialization_mode(&mut self) -> Status {
        self.run(Call::ExitInitializationMode, |i| {
            let warnings = i.life.start_running()?;
            for warning in &warnings {
                i.warn(warning);
            }
            i.log.log(Status::Ok, &format!("initialized at t = {}", i.life.time));
            Ok(if warnings.is_empty() { Status::Ok } else { Status::Warning })
        })
    }

    pub fn terminate(&mut self) -> Status {
        self.run(Call::Terminate, |i| {
            if let Phase::Running { terminated, .. } = &mut i.life.phase {
                *terminated = true;
            }
            Ok(Status::Ok)
        })
    }

    pub fn reset(&mut self) -> Status {
        self.run(Call::Reset, |i| {
            i.life = Life::start(i.life.interface);
            i.log.log(Status::Ok, "reset to start values");
            Ok(Status::Ok)
        })
    }

    /// Getters and setters of a type the model has no variables of: a value reference is
    /// refused (by the type of its variable, or as unknown).
    pub fn no_variables(&mut self, call: Call, vrs: &[u32], value_type: ValueType) -> Status {
        self.run(call, |_| match vrs.first() {
            Some(&vr) => variable::<M>(vr, &[value_type]).map(|_| Status::Ok),
            None => Ok(Status::Ok),
        })
    }

    pub fn get_fmu_state(&mut self) -> Result<Snapshot<M>, Status> {
        let mut out = None;
        let status = self.run(Call::FmuState, |i| {
            out = Some(Snapshot(i.life.clone()));
            Ok(Status::Ok)
        });
        out.ok_or(status)
    }

    /// Restores a saved state, the state machine's included (so it also leaves the error state).
    pub fn set_fmu_state(&mut self, snapshot: &Snapshot<M>) -> Status {
        self.run(Call::FmuState, |i| {
            if snapshot.0.interface != i.life.interface {
                return Err(format!("the FMU state was saved by a {:?} instance", snapshot.0.interface));
            }
            i.life = snapshot.0.clone();
            Ok(Status::Ok)
        })
    }

    /// Checks that an FMU-state function may run now (for the ones that only touch the state).
    pub fn fmu_state_call(&mut self, body: impl FnOnce() -> ModelResult<()>) -> Status {
        self.run(Call::FmuState, |_| body().map(|_| Status::Ok))
    }

    /// Output derivatives of Co-Simulation (the standards differ only in the call's name).
    pub fn get_output_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &mut [f64]) -> Status {
        self.run(Call::GetOutputDerivatives, |i| i.life.output_derivatives(vrs, orders, values).map(|_| Status::Ok))
    }
}

/// Declares a standard's instance type: the core's instance for `$standard`, wrapped so that
/// the standard's crate can give it the functions only that standard has.
#[macro_export]
macro_rules! standard_instance {
    ($(#[$doc:meta])* $name:ident, $standard:ty) => {
        $(#[$doc])*
        pub struct $name<M: $crate::Model>(pub $crate::Instance<M, $standard>);

        impl<M: $crate::Model> std::ops::Deref for $name<M> {
            type Target = $crate::Instance<M, $standard>;
            fn deref(&self) -> &Self::Target {
                &self.0
            }
        }

        impl<M: $crate::Model> std::ops::DerefMut for $name<M> {
            fn deref_mut(&mut self) -> &mut Self::Target {
                &mut self.0
            }
        }

        impl<M: $crate::Model> $crate::ffi::Shell for $name<M> {
            type Model = M;
            type Standard = $standard;
            fn new(core: $crate::Instance<M, $standard>) -> Self {
                $name(core)
            }
        }
    };
}
