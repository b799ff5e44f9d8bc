//! One FMI 3.0 instance: the safe side of every fmi3 function, generic over the model. The
//! values, checks and life of an instance are the fmi2 crate's ([`fmi2::access`],
//! [`fmi2::life`]); this file adds FMI 3.0's state machine, names and independent variable.

use fmi2::access::{finite, variable};
use fmi2::life::{Life, Phase, Snapshot};
use fmi2::logger::Log;
use fmi2::{Model, ModelResult, ValueType};

use super::state_machine::{Call, Interface, State};
use super::types::Status;

pub struct Instance<M: Model> {
    pub(crate) life: Life<M>,
    log: Log,
}

/// The event indicators FMI 3.0 declares as Float64 variables after `time` (its codegen gives
/// them the value references `TIME + 1 …`): how many, and how the instance computes them
/// (`Indicators::DECLARED` for a model with continuous states; a model without has a count of 0).
pub struct Indicators<M: Model> {
    pub count: usize,
    pub compute: fn(&mut Life<M>, &mut [f64]) -> ModelResult<()>,
}

impl<M: Model> Indicators<M> {
    /// A Co-Simulation-only model's: none.
    pub const NONE: Self = Indicators { count: 0, compute: |_, _| Ok(()) };

    /// Which indicator `vr` is, if it is one.
    fn index(&self, vr: u32) -> Option<usize> {
        let k = vr.checked_sub(Instance::<M>::TIME + 1)? as usize;
        (k < self.count).then_some(k)
    }
}

/// What fmi3DoStep reports besides its status.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepResult {
    pub last_successful_time: f64,
}

impl<M: Model> Instance<M> {
    /// The value reference of the independent variable `time`, which FMI 3.0 requires: the one
    /// after the model's own variables (the generated modelDescription declares it there).
    pub const TIME: u32 = M::VARIABLES.len() as u32;

    pub fn new(log: Log, interface: Interface) -> Self {
        Instance { life: Life::start(interface), log }
    }

    /// The standard's state, as the phase, the error flag and the interface say.
    pub fn state(&self) -> State {
        match (&self.life.phase, self.life.failed) {
            (_, true) => State::Error,
            (Phase::Configuring { initializing: false, .. }, _) => State::Instantiated,
            (Phase::Configuring { initializing: true, .. }, _) => State::InitializationMode,
            (Phase::Running { terminated: true, .. }, _) => State::Terminated,
            (Phase::Running { .. }, _) if self.life.interface == Interface::CoSimulation => State::StepMode,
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

    /// Runs `body` if `call` belongs to this interface and is allowed now; any refusal becomes
    /// fmi3Error with a message.
    pub(crate) fn run(
        &mut self,
        call: Call,
        function: &str,
        body: impl FnOnce(&mut Self) -> ModelResult<()>,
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
            Ok(()) => Status::Ok,
            Err(message) => self.fail(function, &message),
        }
    }

    /// A function this FMU does not offer (its capability flag is false): always fmi3Error.
    pub fn unsupported(&mut self, function: &str, why: &str) -> Status {
        self.fail(function, &format!("not supported: {why}"))
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let mut unknown = Vec::new();
        let status = self.run(Call::SetDebugLogging, "fmi3SetDebugLogging", |i| {
            unknown = i.log.set_categories(on, categories);
            Ok(())
        });
        if status != Status::Ok || unknown.is_empty() {
            return status;
        }
        self.log.log(Status::Warning, &format!("fmi3SetDebugLogging: unknown log categories {unknown:?} ignored"));
        Status::Warning
    }

    /// FMI 3.0 sets up the experiment as it enters initialization.
    pub fn enter_initialization_mode(&mut self, start: f64, stop: Option<f64>) -> Status {
        self.run(Call::EnterInitializationMode, "fmi3EnterInitializationMode", |i| {
            i.life.set_experiment(start, stop)?;
            if let Phase::Configuring { initializing, .. } = &mut i.life.phase {
                *initializing = true;
            }
            Ok(())
        })
    }

    /// fmi3Warning when the model warns about its configuration (logged, the run started).
    pub fn exit_initialization_mode(&mut self) -> Status {
        let mut warnings = Vec::new();
        let status = self.run(Call::ExitInitializationMode, "fmi3ExitInitializationMode", |i| {
            warnings = i.life.start_running()?;
            i.log.log(Status::Ok, &format!("initialized at t = {}", i.life.time));
            Ok(())
        });
        if status != Status::Ok || warnings.is_empty() {
            return status;
        }
        for warning in &warnings {
            self.log.log(Status::Warning, &format!("fmi3ExitInitializationMode: {warning}"));
        }
        Status::Warning
    }

    /// Co-Simulation without event mode is in Step Mode from initialization on: never allowed.
    pub fn enter_step_mode(&mut self) -> Status {
        self.run(Call::EnterStepMode, "fmi3EnterStepMode", |_| Ok(()))
    }

    pub fn terminate(&mut self) -> Status {
        self.run(Call::Terminate, "fmi3Terminate", |i| {
            if let Phase::Running { terminated, .. } = &mut i.life.phase {
                *terminated = true;
            }
            Ok(())
        })
    }

    pub fn reset(&mut self) -> Status {
        self.run(Call::Reset, "fmi3Reset", |i| {
            i.life = Life::start(i.life.interface);
            i.log.log(Status::Ok, "reset to start values");
            Ok(())
        })
    }

    /// The model's Float64 variables, `time` and the event indicators (each as
    /// fmi3GetEventIndicators gives it).
    pub fn get_float64(&mut self, vrs: &[u32], values: &mut [f64], indicators: &Indicators<M>) -> Status {
        self.run(Call::Get, "fmi3GetFloat64", |i| {
            for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
                match (vr == Self::TIME, indicators.index(vr)) {
                    (true, _) => *value = i.life.time,
                    (false, Some(k)) => {
                        let mut z = vec![0.0; indicators.count];
                        (indicators.compute)(&mut i.life, &mut z)?;
                        *value = z[k];
                    }
                    (false, None) => i.life.get_reals(&[vr], std::slice::from_mut(value))?,
                }
            }
            Ok(())
        })
    }

    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64], indicators: &Indicators<M>) -> Status {
        self.run(Call::Set, "fmi3SetFloat64", |i| {
            if vrs.contains(&Self::TIME) {
                return Err("time is the independent variable: it cannot be set".into());
            }
            if let Some((vr, k)) = vrs.iter().find_map(|&vr| indicators.index(vr).map(|k| (vr, k))) {
                return Err(format!("value reference {vr} is event indicator {k}, a local: it cannot be set"));
            }
            i.life.set_reals(vrs, values)
        })
    }

    /// Integer variables are fmi3Int32, enumerations fmi3Int64 (FMI 3.0, section 2.4.7.6).
    pub fn get_integers<T: From<i32>>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &mut [T],
        ty: ValueType,
    ) -> Status {
        self.run(Call::Get, function, |i| {
            for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
                let mut x = 0;
                i.life.get_integers(&[vr], std::slice::from_mut(&mut x), &[ty])?;
                *value = T::from(x);
            }
            Ok(())
        })
    }

    /// All or nothing, as for Float64; a value outside Int32 is outside any declared range.
    pub fn set_integers<T: Copy + TryInto<i32> + std::fmt::Display>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &[T],
        ty: ValueType,
    ) -> Status {
        self.run(Call::Set, function, |i| {
            let narrowed: Vec<i32> = vrs
                .iter()
                .zip(values)
                .map(|(&vr, &x)| {
                    let v = variable::<M>(vr, &[ty])?;
                    x.try_into().map_err(|_| format!("{} = {x} is outside {}", v.name, v.expected()))
                })
                .collect::<ModelResult<_>>()?;
            i.life.set_integers(vrs, &narrowed, &[ty])
        })
    }

    /// A type the model has no variables of: any value reference is refused.
    pub fn no_variables(&mut self, function: &str, call: Call, type_name: &str, vrs: &[u32]) -> Status {
        self.run(call, function, |_| match vrs.first() {
            None => Ok(()),
            Some(&vr) => Err(match M::VARIABLES.get(vr as usize) {
                Some(v) => format!("{} is not a {type_name} variable (this FMU has none)", v.name),
                None if vr == Self::TIME => format!("time is not a {type_name} variable"),
                None => format!("unknown value reference {vr}"),
            }),
        })
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> (Status, StepResult) {
        let mut news = Vec::new();
        let status = self.run(Call::DoStep, "fmi3DoStep", |i| {
            i.life.do_step(t, h)?;
            news = i.life.news("fmi3DoStep");
            Ok(())
        });
        (self.warn(status, &news), StepResult { last_successful_time: self.life.time })
    }

    /// After a call that succeeded with `status`: logs each message as a warning, and the call
    /// returns fmi3Warning if there was one.
    pub(crate) fn warn(&self, status: Status, messages: &[String]) -> Status {
        if status != Status::Ok || messages.is_empty() {
            return status;
        }
        for message in messages {
            self.log.log(Status::Warning, message);
        }
        Status::Warning
    }

    pub fn get_output_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &mut [f64]) -> Status {
        self.run(Call::GetOutputDerivatives, "fmi3GetOutputDerivatives", |i| {
            i.life.output_derivatives(vrs, orders, values)
        })
    }

    /// The seeds and the time variable are checked here so that messages speak FMI 3.0.
    fn check_derivative_arguments(unknowns: &[u32], knowns: &[u32], seed: &[f64]) -> ModelResult<()> {
        if unknowns.contains(&Self::TIME) || knowns.contains(&Self::TIME) {
            return Err("time is neither a known nor an unknown of a partial derivative here".into());
        }
        match seed.iter().find(|x| !x.is_finite()) {
            Some(bad) => Err(format!("seed contains {bad}")),
            None => Ok(()),
        }
    }

    /// sensitivity = J·seed, J = ∂unknowns/∂knowns at the current point.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Status {
        self.run(Call::Derivatives, "fmi3GetDirectionalDerivative", |i| {
            Self::check_derivative_arguments(unknowns, knowns, seed)?;
            i.life.directional_derivative(unknowns, knowns, seed, sensitivity)
        })
    }

    /// sensitivity = Jᵀ·seed: one directional derivative per known (its column of J).
    pub fn get_adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Status {
        self.run(Call::Derivatives, "fmi3GetAdjointDerivative", |i| {
            Self::check_derivative_arguments(unknowns, knowns, seed)?;
            let mut column = vec![0.0; unknowns.len()];
            for (&known, out) in knowns.iter().zip(sensitivity.iter_mut()) {
                i.life.directional_derivative(unknowns, &[known], &[1.0], &mut column)?;
                let v = variable::<M>(known, &[ValueType::Real])?;
                *out = finite(v, "the adjoint derivative for ", column.iter().zip(seed).map(|(j, s)| j * s).sum())?;
            }
            Ok(())
        })
    }

    pub fn get_fmu_state(&mut self) -> Result<Snapshot<M>, Status> {
        let mut out = None;
        let status = self.run(Call::FmuState, "fmi3GetFMUState", |i| {
            out = Some(Snapshot(i.life.clone()));
            Ok(())
        });
        out.ok_or(status)
    }

    /// Restores a saved state, the state machine's included (so it also leaves the error state).
    pub fn set_fmu_state(&mut self, snapshot: &Snapshot<M>) -> Status {
        self.run(Call::FmuState, "fmi3SetFMUState", |i| {
            if snapshot.0.interface != i.life.interface {
                return Err(format!("the FMU state was saved by a {:?} instance", snapshot.0.interface));
            }
            i.life = snapshot.0.clone();
            Ok(())
        })
    }

    /// Checks that an FMU-state function may run now (for the ones that only touch the state).
    pub fn fmu_state_call(&mut self, function: &str, body: impl FnOnce() -> ModelResult<()>) -> Status {
        self.run(Call::FmuState, function, |_| body())
    }

    /// fmi3GetNumberOf*: `count` when the call belongs here.
    pub fn count(&mut self, function: &str, count: usize) -> Result<usize, Status> {
        match self.run(Call::Count, function, |_| Ok(())) {
            Status::Ok => Ok(count),
            status => Err(status),
        }
    }
}
