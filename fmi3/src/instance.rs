//! The FMI 3.0 instance: the core's instance under FMI 3.0's table, with what only FMI 3.0
//! has: the experiment set up as initialization begins, typed integer access, the
//! independent variable `time` and the event indicators as Float64 variables, Step Mode's
//! step with its last successful time, adjoint derivatives and the fmi3GetNumberOf* counts.

use fmi_core::access::{finite, variable};
use fmi_core::life::Life;
use fmi_core::{Call, Model, ModelResult, ValueType};

use super::state_machine::Fmi3;
use super::types::Status;

fmi_core::standard_instance!(
    /// One FMI 3.0 instance.
    Instance,
    Fmi3
);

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

    /// FMI 3.0 sets up the experiment as it enters initialization.
    pub fn enter_initialization_mode(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        self.run(Call::EnterInitializationMode, |i| {
            i.life.set_experiment(tolerance, start, stop)?;
            i.life.enter_initialization();
            Ok(Status::Ok)
        })
    }

    /// Co-Simulation without event mode is in Step Mode from initialization on: never allowed.
    pub fn enter_step_mode(&mut self) -> Status {
        self.run(Call::EnterStepMode, |_| Ok(Status::Ok))
    }

    /// The model's Float64 variables, `time` and the event indicators (each as
    /// fmi3GetEventIndicators gives it).
    pub fn get_float64(&mut self, vrs: &[u32], values: &mut [f64], indicators: &Indicators<M>) -> Status {
        self.run(Call::Get, |i| {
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
            Ok(Status::Ok)
        })
    }

    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64], indicators: &Indicators<M>) -> Status {
        self.run(Call::Set, |i| {
            if vrs.contains(&Self::TIME) {
                return Err("time is the independent variable: it cannot be set".into());
            }
            if let Some((vr, k)) = vrs.iter().find_map(|&vr| indicators.index(vr).map(|k| (vr, k))) {
                return Err(format!("value reference {vr} is event indicator {k}, a local: it cannot be set"));
            }
            i.life.set_reals(vrs, values).map(|_| Status::Ok)
        })
    }

    /// Integer variables are fmi3Int32, enumerations fmi3Int64 (FMI 3.0, section 2.4.7.6).
    pub fn get_integers<T: From<i32>>(&mut self, vrs: &[u32], values: &mut [T], ty: ValueType) -> Status {
        self.run(Call::Get, |i| {
            for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
                let mut x = 0;
                i.life.get_integers(&[vr], std::slice::from_mut(&mut x), &[ty])?;
                *value = T::from(x);
            }
            Ok(Status::Ok)
        })
    }

    /// All or nothing, as for Float64; a value outside Int32 is outside any declared range.
    pub fn set_integers<T>(&mut self, vrs: &[u32], values: &[T], ty: ValueType) -> Status
    where
        T: Copy + TryInto<i32> + std::fmt::Display,
    {
        self.run(Call::Set, |i| {
            let narrowed: Vec<i32> = vrs
                .iter()
                .zip(values)
                .map(|(&vr, &x)| {
                    let v = variable::<M>(vr, &[ty])?;
                    x.try_into().map_err(|_| format!("{} = {x} is outside {}", v.name, v.expected()))
                })
                .collect::<ModelResult<_>>()?;
            i.life.set_integers(vrs, &narrowed, &[ty]).map(|_| Status::Ok)
        })
    }

    /// A type the model has no variables of: any value reference is refused.
    pub fn no_variables_of(&mut self, call: Call, type_name: &str, vrs: &[u32]) -> Status {
        self.run(call, |_| match vrs.first() {
            None => Ok(Status::Ok),
            Some(&vr) => Err(match M::VARIABLES.get(vr as usize) {
                Some(v) => format!("{} is not a {type_name} variable (this FMU has none)", v.name),
                None if vr == Self::TIME => format!("time is not a {type_name} variable"),
                None => format!("unknown value reference {vr}"),
            }),
        })
    }

    /// A step the model cannot complete but a shorter one might answers fmi3Discard "if the
    /// FMU is in the same state as before the call" (FMI 3.0.2, fmi3DoStep in section 4.2.1):
    /// it is, in Step Mode, and lastSuccessfulTime is the step's start.
    pub fn do_step(&mut self, t: f64, h: f64) -> (Status, StepResult) {
        let status = self.0.do_step(t, h);
        (status, StepResult { last_successful_time: self.life.time })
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
    pub fn get_directional_derivative(&mut self, u: &[u32], k: &[u32], seed: &[f64], out: &mut [f64]) -> Status {
        self.run(Call::Derivatives, |i| {
            Self::check_derivative_arguments(u, k, seed)?;
            i.life.directional_derivative(u, k, seed, out).map(|_| Status::Ok)
        })
    }

    /// sensitivity = Jᵀ·seed: one directional derivative per known (its column of J).
    pub fn get_adjoint_derivative(&mut self, u: &[u32], k: &[u32], seed: &[f64], out: &mut [f64]) -> Status {
        self.run(Call::Derivatives, |i| {
            Self::check_derivative_arguments(u, k, seed)?;
            let mut column = vec![0.0; u.len()];
            for (&known, out) in k.iter().zip(out.iter_mut()) {
                i.life.directional_derivative(u, &[known], &[1.0], &mut column)?;
                let v = variable::<M>(known, &[ValueType::Real])?;
                *out = finite(v, "the adjoint derivative for ", column.iter().zip(seed).map(|(j, s)| j * s).sum())?;
            }
            Ok(Status::Ok)
        })
    }

    /// fmi3GetNumberOf*: `count` when the call belongs here.
    pub fn count(&mut self, count: usize) -> Result<usize, Status> {
        match self.run(Call::Count, |_| Ok(Status::Ok)) {
            Status::Ok => Ok(count),
            status => Err(status),
        }
    }
}
