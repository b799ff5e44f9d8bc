//! What every FMI standard does with values, whatever its function names: value references
//! checked against the table, causality, phase, range and finiteness checks, all-or-nothing
//! setting, and every Real handed out finite. The instance wraps these in the standard's state
//! machine and logs their errors under the standard's names.

use super::continuous::ContinuousStates;
use super::life::{Life, Phase};
use super::variables::{Causality, ValueType, Variable};
use super::{Model, ModelResult, Outcome};

/// Every Real handed to the host with OK is finite: anything else is an error naming it.
/// (Inline, with the message out of line: every value of every get passes here.)
#[inline]
pub fn finite(v: &Variable, what: &str, value: f64) -> ModelResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(not_finite(v, what, value))
    }
}

#[cold]
fn not_finite(v: &Variable, what: &str, value: f64) -> String {
    format!("{what}{} is {value}, not a finite number: the model cannot go on from here", v.name)
}

/// The variable of `vr` if it has one of `types` (the first names the expected type).
#[inline]
pub fn variable<M: Model>(vr: u32, types: &[ValueType]) -> ModelResult<&'static Variable> {
    match M::VARIABLES.get(vr as usize) {
        Some(v) if types.contains(&v.value_type) => Ok(v),
        v => Err(not_of(vr, v, types)),
    }
}

#[cold]
fn not_of(vr: u32, v: Option<&Variable>, types: &[ValueType]) -> String {
    match v {
        Some(v) => format!("value reference {vr} ({}) is a {:?} variable, not {:?}", v.name, v.value_type, types[0]),
        None => format!("unknown value reference {vr}"),
    }
}

/// Integer and Enumeration variables share the integer accessors of FMI 2.0.
pub const INTEGERS: [ValueType; 2] = [ValueType::Integer, ValueType::Enumeration];

/// Why [`Life::check_set`] refused a value.
#[derive(Clone, Copy)]
enum Refused {
    NotSettable,
    Fixed,
    NotContinuous,
    NotFinite,
    OutOfRange,
}

impl Refused {
    #[cold]
    fn message(self, v: &Variable, value: f64) -> String {
        let name = v.name;
        match self {
            Refused::NotSettable => format!("{name} is a {:?} and cannot be set", v.causality),
            Refused::Fixed => format!("{name} is a fixed {:?} and cannot change after initialization", v.causality),
            Refused::NotContinuous => {
                format!("{name} is not a continuous input: it may change in event mode, not in continuous-time mode")
            }
            Refused::NotFinite => format!("{name} = {value} is not a finite number"),
            Refused::OutOfRange => format!("{name} = {value} is outside {}", v.expected()),
        }
    }
}

/// Whether the host's time `a` is ours, `b`, "up to rounding" for a step of `h`: both add up
/// step sizes (or count them in integer nanoseconds), which differ by a few ulps of the time,
/// so the tolerance is a thousand ulps plus a billionth of the step, never seconds late in a
/// long run.
fn same_time(a: f64, b: f64, h: f64) -> bool {
    (a - b).abs() <= 1024.0 * f64::EPSILON * a.abs().max(b.abs()) + 1e-9 * h
}

impl<M: Model> Life<M> {
    /// The experiment's (optional) tolerance, start and (optional) stop time. The model keeps
    /// its own accuracy parameters, so a tolerance is only checked: one that is not a positive
    /// finite number is a host's mistake, not a request to ignore.
    pub fn set_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> ModelResult<()> {
        if let Some(tolerance) = tolerance.filter(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(format!("tolerance = {tolerance} must be a positive finite number"));
        }
        if !start.is_finite() {
            return Err(format!("startTime = {start} is not finite"));
        }
        if let Some(stop) = stop.filter(|s| !(s.is_finite() && *s >= start)) {
            return Err(format!("stopTime = {stop} must be finite and not before startTime = {start}"));
        }
        self.time = start;
        self.stop_time = stop;
        Ok(())
    }

    /// Instantiated → Initialization Mode.
    pub fn enter_initialization(&mut self) {
        if let Phase::Configuring { initializing, .. } = &mut self.phase {
            *initializing = true;
        }
    }

    /// The end of initialization (the state machine allows it in initialization mode only):
    /// the model starts its run, and what it warns about its configuration (the instance logs
    /// it).
    pub fn start_running(&mut self) -> ModelResult<Vec<String>> {
        let warnings = self.model.warnings();
        self.model.start()?;
        self.phase = Phase::Running { terminated: false, continuous_time: false, step_failed: false };
        Ok(warnings)
    }

    /// What the running model says of the point it has reached ([`Model::news`]).
    pub fn news(&mut self) -> Vec<String> {
        self.model.news()
    }

    /// A communication step from `t` by `h`: `t` must be the current time and the step must
    /// end finite and not after the stop time (the state machine allows it in the run only). A
    /// step the model discards leaves the model and the time as they were.
    pub fn do_step(&mut self, t: f64, h: f64) -> Outcome<()> {
        self.check_step(t, h)?;
        self.model.do_step(h)?;
        self.time = t + h;
        Ok(())
    }

    fn check_step(&self, t: f64, h: f64) -> ModelResult<()> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("communicationStepSize = {h} must be finite and positive"));
        }
        if !(t.is_finite() && same_time(t, self.time, h)) {
            return Err(format!("currentCommunicationPoint = {t} is not the FMU's current time {}", self.time));
        }
        if !(t + h).is_finite() {
            return Err(format!("a step from {t} by {h} would end at a time that is not finite"));
        }
        if let Some(stop) = self.stop_time.filter(|&stop| t + h > stop && !same_time(t + h, stop, h)) {
            return Err(format!("a step from {t} by {h} would pass the stop time {stop}"));
        }
        Ok(())
    }

    /// Model Exchange's continuous-time mode (not terminated, no error): only continuous inputs
    /// may change there.
    pub fn in_continuous_time(&self) -> bool {
        !self.failed && matches!(self.phase, Phase::Running { continuous_time: true, terminated: false, .. })
    }

    /// May `v` take `value` now? Checks causality, the life-cycle phase and the declared range
    /// (every value of every set passes here: the checks inline, the messages out of line).
    #[inline]
    fn check_set(&self, v: &Variable, value: f64) -> ModelResult<()> {
        let refused = if !v.is_settable() {
            Some(Refused::NotSettable)
        } else if !v.is_settable_while_running() && matches!(self.phase, Phase::Running { .. }) {
            Some(Refused::Fixed)
        } else if !v.is_continuous_input() && self.in_continuous_time() {
            Some(Refused::NotContinuous)
        } else if !value.is_finite() {
            Some(Refused::NotFinite)
        } else if v.range_violation(value).is_some() {
            Some(Refused::OutOfRange)
        } else {
            None
        };
        refused.map_or(Ok(()), |why| Err(why.message(v, value)))
    }

    pub fn get_reals(&mut self, vrs: &[u32], values: &mut [f64]) -> ModelResult<()> {
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            let v = variable::<M>(vr, &[ValueType::Real])?;
            *value = finite(v, "", self.model.get_real(vr)?)?;
        }
        Ok(())
    }

    /// The integers of variables of `types` (FMI 2.0 reads Integer and Enumeration alike).
    pub fn get_integers(&mut self, vrs: &[u32], values: &mut [i32], types: &[ValueType]) -> ModelResult<()> {
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            variable::<M>(vr, types)?;
            *value = self.model.get_integer(vr)?;
        }
        Ok(())
    }

    /// Setting is all-or-nothing: every value is checked before any is applied.
    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> ModelResult<()> {
        let mut inputs_only = true;
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = variable::<M>(vr, &[ValueType::Real])?;
            self.check_set(v, value)?;
            inputs_only &= v.causality == Causality::Input;
        }
        self.apply(vrs, values, inputs_only, |model, vr, value| model.set_real(vr, value))
    }

    pub fn set_integers(&mut self, vrs: &[u32], values: &[i32], types: &[ValueType]) -> ModelResult<()> {
        for (&vr, &value) in vrs.iter().zip(values) {
            self.check_set(variable::<M>(vr, types)?, value as f64)?;
        }
        self.apply(vrs, values, false, |model, vr, value| model.set_integer(vr, value))
    }

    /// Applies checked values. A parameter can still be refused by the model (it validates the
    /// whole set): several are applied to a copy then, so that a refused call changes nothing.
    /// Inputs alone, or one value (a refused set changes nothing: the `Values` contract), need
    /// no copy.
    fn apply<T: Copy>(
        &mut self,
        vrs: &[u32],
        values: &[T],
        inputs_only: bool,
        set: impl Fn(&mut M, u32, T) -> ModelResult<()>,
    ) -> ModelResult<()> {
        if inputs_only || vrs.len() == 1 {
            for (&vr, &value) in vrs.iter().zip(values) {
                set(&mut self.model, vr, value)?;
            }
            Ok(())
        } else {
            self.apply_to_copy(vrs, values, set)
        }
    }

    /// [`Life::apply`] through a copy of the model, out of line: the copy would otherwise take
    /// the stack frame of every set, an input's included.
    #[inline(never)]
    fn apply_to_copy<T: Copy>(
        &mut self,
        vrs: &[u32],
        values: &[T],
        set: impl Fn(&mut M, u32, T) -> ModelResult<()>,
    ) -> ModelResult<()> {
        let mut model = self.model.clone();
        for (&vr, &value) in vrs.iter().zip(values) {
            set(&mut model, vr, value)?;
        }
        self.model = model;
        Ok(())
    }

    /// First-order time derivatives of Real inputs, for the next step (FMI 2.0 Co-Simulation).
    pub fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> ModelResult<()> {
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
            self.model.set_input_derivative(vr, value)?;
        }
        Ok(())
    }

    /// First-order time derivatives of Real outputs at the current point.
    pub fn output_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &mut [f64]) -> ModelResult<()> {
        for ((&vr, &order), value) in vrs.iter().zip(orders).zip(values.iter_mut()) {
            let v = variable::<M>(vr, &[ValueType::Real])?;
            if v.causality != Causality::Output {
                return Err(format!("{} is not an output", v.name));
            }
            if order != 1 {
                return Err(format!("derivative order {order} of {} is not supported (only order 1)", v.name));
            }
            *value = finite(v, "the derivative of ", self.model.output_derivative(vr)?)?;
        }
        Ok(())
    }

    /// dv_unknown = J·dv_known, J = ∂unknowns/∂knowns, with the knowns inputs or continuous
    /// states and the unknowns outputs, locals or calculated parameters.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> ModelResult<()> {
        for &vr in knowns {
            let v = variable::<M>(vr, &[ValueType::Real])?;
            if v.causality != Causality::Input && !v.state {
                return Err(format!("known {} is not an input or a continuous state", v.name));
            }
        }
        for &vr in unknowns {
            let v = variable::<M>(vr, &[ValueType::Real])?;
            if !matches!(v.causality, Causality::Output | Causality::Local | Causality::CalculatedParameter) {
                return Err(format!("unknown {} is not an output, local or calculated parameter", v.name));
            }
        }
        if let Some(bad) = dv_known.iter().find(|x| !x.is_finite()) {
            return Err(format!("dvKnown contains {bad}"));
        }
        let derivatives = self.model.directional_derivative(unknowns, knowns, dv_known)?;
        for ((&vr, out), value) in unknowns.iter().zip(dv_unknown.iter_mut()).zip(derivatives) {
            *out = finite(&M::VARIABLES[vr as usize], "the directional derivative of ", value)?;
        }
        Ok(())
    }
}

/// The host's array `what` has one element per continuous state.
fn check_size<M: ContinuousStates>(n: usize, what: &str) -> ModelResult<()> {
    match n == M::STATES.len() {
        true => Ok(()),
        false => Err(format!("{what} has {n} elements, this FMU has {} continuous states", M::STATES.len())),
    }
}

/// Every value handed to the host is finite; `what` names the array in the message.
fn finite_all(values: &[f64], what: &str) -> ModelResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(format!("{what}[{k}] is {}, not a finite number: the model cannot go on from here", values[k])),
    }
}

/// Model Exchange's continuous states, with sizes and finiteness checked; `what` is the name
/// the calling standard gives the host's array.
impl<M: Model + ContinuousStates> Life<M> {
    /// The model does not depend on time explicitly: only the instance's clock moves.
    pub fn set_time(&mut self, t: f64) -> ModelResult<()> {
        if !t.is_finite() {
            return Err(format!("time = {t} is not finite"));
        }
        self.time = t;
        Ok(())
    }

    /// Not finite is an error of the host; outside the model's domain is the model's to say
    /// (the state machine allows it in continuous-time mode only: the model is running).
    pub fn set_continuous_states(&mut self, x: &[f64], what: &str) -> Outcome<()> {
        check_size::<M>(x.len(), what)?;
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            let name = M::VARIABLES[M::STATES[k].state as usize].name;
            return Err(format!("{what}[{k}] ({name}) = {} is not a finite number", x[k]).into());
        }
        self.model.set_continuous_states(x)
    }

    pub fn continuous_states(&mut self, x: &mut [f64], what: &str) -> ModelResult<()> {
        check_size::<M>(x.len(), what)?;
        self.model.continuous_states(x)?;
        finite_all(x, what)
    }

    pub fn derivatives(&mut self, dx: &mut [f64], what: &str) -> ModelResult<()> {
        check_size::<M>(dx.len(), what)?;
        self.model.derivatives(dx)?;
        finite_all(dx, what)
    }

    pub fn event_indicators(&mut self, z: &mut [f64], what: &str) -> ModelResult<()> {
        if z.len() != M::EVENT_INDICATORS {
            return Err(format!(
                "{what} has {} elements, this FMU has {} event indicators",
                z.len(),
                M::EVENT_INDICATORS
            ));
        }
        self.model.event_indicators(z)?;
        finite_all(z, what)
    }

    pub fn nominals(&mut self, nominals: &mut [f64], what: &str) -> ModelResult<()> {
        check_size::<M>(nominals.len(), what)?;
        self.model.nominals(nominals)?;
        finite_all(nominals, what)
    }
}
