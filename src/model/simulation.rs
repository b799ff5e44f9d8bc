//! A running model: the state, the current discretization and the integrator.

use super::adaptive::{self, Stats, Work};
use super::dof::{self, N};
use super::drive::{LinearDrive, NonlinearDrive};
use super::elements::{self, Vector14};
use super::exact::ExactStep;
use super::kernels::{self, dispatch};
use super::nonlinear::{Nonlinear, EVENTS};
use super::params::{Integrator, ModelType, ParamError, Params};
use super::refusal::Refusal;
use super::rk4::{self, Stages};
use super::sensors;
use super::state_space::{Inputs, StateSpace, Valves, WeightingStep, OPEN, SPRUNG};
use nalgebra::DVector;
use std::sync::Arc;

mod start;
pub use start::StartError;

/// How many discretizations are kept: masters alternate step sizes near input events and the
/// stop time, and a controller switches between a few valve and RF settings; each costs a
/// matrix exponential.
const CACHED_DISCRETIZATIONS: usize = 8;
/// How many state spaces (one per orifice setting) are kept.
const CACHED_SETTINGS: usize = 8;

/// The largest magnitude of a state value (m, rad, m/s, rad/s, MPa). Inputs within their ±10 m
/// keep the linear model far below it, and below it every output is finite (no gain of the
/// model comes near 1e300). Steps and restored states are held to the same bound, so every
/// state a step reaches can be saved and restored.
const MAX_STATE: f64 = 1e6;

/// Finite and within ±MAX_STATE (NaN fails the comparison).
fn within_bound(v: f64) -> bool {
    v.abs() <= MAX_STATE
}

dispatch! {
    /// Every value within the bound, as one fold without early exit that vectorizes at the
    /// step's own width: every step asks, and the answer is nearly always yes.
    fn within_bounds_on(x: &[f64]) -> bool {
        baseline: all_within,
        avx2: all_within,
        avx512: all_within,
    }
}

#[inline(always)]
fn all_within(x: &[f64]) -> bool {
    x.iter().fold(true, |all, &v| all & within_bound(v))
}

fn within_bounds(x: &[f64]) -> bool {
    within_bounds_on(kernels::current(), x)
}

/// What the pneumatics' coefficients depend on beyond the fixed parameters: the orifice
/// resistance and the two openings.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Setting {
    rf: f64,
    valves: Valves,
}

/// The model and its discretizations never change once built, so clones (saved FMU states,
/// probes) share them: a clone copies the state, not the matrices.
#[derive(Clone, Debug)]
pub struct Simulation {
    params: Params,
    valves: Valves,
    /// The state space of the current setting (in the nonlinear mode: its linearization at the
    /// reference, which gives the outputs that are linear maps of the state).
    ss: Arc<StateSpace>,
    /// The nonlinear mode's equations (docs/model.md, "Large motion").
    nonlinear: Option<Arc<Nonlinear>>,
    /// State spaces of the last few settings, newest last (the current one among them).
    spaces: Vec<(Setting, Arc<StateSpace>)>,
    x: DVector<f64>,
    /// Buffers of the stepping path, so that a step does not allocate; `scratch` holds the
    /// state before the step, for putting it back when the step fails.
    scratch: DVector<f64>,
    stages: Stages,
    /// The adaptive integrator's buffers and its next step size.
    work: Work,
    /// Discretizations of the last few (setting, step size) pairs, newest last.
    exact: Vec<(Setting, Arc<ExactStep>)>,
    /// The weighting's discretizations for the last few RK4 sub-steps.
    weighting: Vec<(f64, Arc<WeightingStep>)>,
}

impl Simulation {
    /// A simulation at state `x` of `ss` (and of the nonlinear mode's `nonlinear`).
    fn with(params: Params, ss: Arc<StateSpace>, nonlinear: Option<Arc<Nonlinear>>, x: DVector<f64>) -> Self {
        let n = x.len();
        let setting = Setting { rf: params.rf, valves: OPEN };
        let mut spaces = Vec::with_capacity(CACHED_SETTINGS);
        spaces.push((setting, ss.clone()));
        Simulation {
            params,
            valves: OPEN,
            ss,
            nonlinear,
            spaces,
            x,
            scratch: DVector::zeros(n),
            stages: Stages::new(n),
            work: Work::new(0),
            exact: Vec::with_capacity(CACHED_DISCRETIZATIONS),
            weighting: Vec::with_capacity(CACHED_DISCRETIZATIONS),
        }
    }

    fn nonlinear(params: &Params) -> Result<Option<Arc<Nonlinear>>, ParamError> {
        match params.model_type {
            ModelType::Nonlinear => Ok(Some(Arc::new(Nonlinear::new(params)?))),
            ModelType::Linear => Ok(None),
        }
    }

    fn setting(&self) -> Setting {
        Setting { rf: self.params.rf, valves: self.valves }
    }

    /// Makes the state space of `params` with `valves` current: from the cache when that
    /// setting was seen, else built (and checked). Nothing changes when it is refused.
    fn select(&mut self, params: &Params, valves: Valves) -> Result<(), ParamError> {
        let setting = Setting { rf: params.rf, valves };
        let ss = match self.spaces.iter().position(|(s, _)| *s == setting) {
            Some(i) => self.spaces[i].1.clone(),
            None => {
                // A new RF or opening alone changes the orifice terms of the current model.
                let only_orifices = Params { rf: self.params.rf, ..params.clone() } == self.params;
                let ss = Self::model(params, || match only_orifices {
                    true => self.ss.with_orifices(params, valves),
                    false => StateSpace::new(params, valves),
                })?;
                if self.spaces.len() == CACHED_SETTINGS {
                    self.spaces.remove(0);
                }
                self.spaces.push((setting, ss.clone()));
                ss
            }
        };
        self.ss = ss;
        self.valves = valves;
        Ok(())
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    pub fn valves(&self) -> Valves {
        self.valves
    }

    pub fn state_space(&self) -> &StateSpace {
        &self.ss
    }

    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }

    /// Replaces the state (a restored FMU state, a probe of the linear map, a host's solver's);
    /// one outside ±MAX_STATE, or outside the gas laws' validity in the nonlinear mode, is
    /// outside the model's domain, so it is refused as `step` refuses it.
    pub fn set_state(&mut self, x: &[f64]) -> Result<(), Refusal> {
        if x.len() != self.x.len() {
            return Err(format!("a state of {} values does not fit a model of {} states", x.len(), self.x.len()).into());
        }
        if let Some(i) = x.iter().position(|&v| !within_bound(v)) {
            let reason = format!("beyond ±{MAX_STATE} (or not finite): not a state of this model");
            return Err(Refusal::OutsideDomain { states: vec![i], reason });
        }
        // A host's solver (Model Exchange) may try any state: the gas laws refuse theirs as a step does.
        if let Some(model) = &self.nonlinear {
            model.check(&DVector::from_column_slice(x))?;
        }
        self.x.copy_from_slice(x);
        Ok(())
    }

    /// Changes parameters mid-run (e.g. the orifice resistance): the state stays continuous.
    /// The same parameters change nothing; a resistance seen before reuses its model. The
    /// suspension type fixes the state layout, so it cannot change here.
    pub fn retune(&mut self, params: Params) -> Result<(), ParamError> {
        if params == self.params {
            return Ok(());
        }
        if params.rear_suspension != self.params.rear_suspension || params.model_type != self.params.model_type {
            let reason = "cannot change during a run (it fixes the state layout)".to_string();
            return Err(ParamError { name: "rear_suspension", value: f64::NAN, reason });
        }
        let only_rf = Params { rf: self.params.rf, ..params.clone() } == self.params;
        if !only_rf {
            self.spaces.clear();
            self.exact.clear();
        }
        let before = (self.ss.clone(), self.spaces.clone());
        let nonlinear = match self.select(&params, self.valves).and_then(|_| Self::nonlinear(&params)) {
            Ok(model) => model,
            Err(e) => {
                (self.ss, self.spaces) = before;
                return Err(e);
            }
        };
        self.nonlinear = nonlinear;
        self.params = params;
        Ok(())
    }

    /// Opens or closes the rear orifices from now on (held over the following steps): the
    /// state stays continuous; a setting seen before reuses its model and discretizations.
    pub fn set_valves(&mut self, valves: Valves) -> Result<(), ParamError> {
        if valves == self.valves {
            return Ok(());
        }
        let params = self.params.clone();
        self.select(&params, valves)
    }

    /// The index in `exact` of the discretization of a step of h at the current setting, from
    /// the cache or new.
    fn discretization(&mut self, h: f64) -> Result<usize, String> {
        let setting = self.setting();
        let i = match self.exact.iter().position(|(s, e)| *s == setting && e.h == h) {
            Some(i) => i,
            None => {
                let step = ExactStep::new(&self.ss, h)
                    .ok_or_else(|| format!("a step of {h} s overflows the exact discretization"))?;
                if self.exact.len() == CACHED_DISCRETIZATIONS {
                    self.exact.remove(0);
                }
                self.exact.push((setting, Arc::new(step)));
                self.exact.len() - 1
            }
        };
        Ok(i)
    }

    /// Advances by h with inputs q(τ) = q0 + τ·slope.
    /// A step that cannot be taken (its discretization overflows, or RK4 would need too many
    /// sub-steps) is refused before the state changes; a state that is no longer finite after
    /// it (inputs far beyond the linear range) or outside the gas laws is reported, never
    /// returned silently, and the state (with the next step size) goes back to where it was, so
    /// what is read after the error is the last good point.
    pub fn step(&mut self, h: f64, q0: &Inputs, slope: &Inputs) -> Result<(), Refusal> {
        let next_dt = self.work.next_dt;
        let result = self.advance(h, q0, slope);
        if result.is_err() {
            self.work.next_dt = next_dt;
        }
        result
    }

    fn advance(&mut self, h: f64, q0: &Inputs, slope: &Inputs) -> Result<(), Refusal> {
        // A clone of the handle (no allocation) so that the exact arm may borrow self.
        let handle = self.nonlinear.clone();
        let nonlinear = handle.as_deref();
        match (self.params.integrator, nonlinear) {
            (Integrator::Exact, Some(_)) => {
                return Err(Refusal::Other("the exact integrator cannot step the nonlinear model".into()))
            }
            (Integrator::Exact, None) => {
                let i = self.discretization(h)?;
                self.exact[i].1.advance(&mut self.x, &mut self.scratch, q0, slope);
            }
            (Integrator::Adaptive, _) => {
                self.scratch.copy_from(&self.x);
                let (x, work, rtol) = (&mut self.x, &mut self.work, self.params.rtol);
                let result = match nonlinear {
                    Some(model) => {
                        let drive = NonlinearDrive { model, q0: *q0, slope: *slope, valves: self.valves };
                        adaptive::advance(&drive, x, 0.0, h, rtol, work)
                    }
                    None => {
                        adaptive::advance(&LinearDrive { ss: &self.ss, q0: *q0, slope: *slope }, x, 0.0, h, rtol, work)
                    }
                };
                if let Err(e) = result {
                    self.x.copy_from(&self.scratch);
                    return Err(Refusal::Unfinished(e));
                }
            }
            (Integrator::Rk4, _) => {
                rk4::check_substeps(h, self.params.rk4_step)?;
                let dt = rk4::substep(h, self.params.rk4_step);
                let i = match self.weighting.iter().position(|(d, _)| *d == dt) {
                    Some(i) => i,
                    None => {
                        if self.weighting.len() == CACHED_DISCRETIZATIONS {
                            self.weighting.remove(0);
                        }
                        self.weighting.push((dt, Arc::new(self.ss.weighting_step(dt))));
                        self.weighting.len() - 1
                    }
                };
                self.scratch.copy_from(&self.x);
                let step = &self.weighting[i].1;
                let (max_step, stages) = (self.params.rk4_step, &mut self.stages);
                match nonlinear {
                    Some(model) => {
                        let drive = NonlinearDrive { model, q0: *q0, slope: *slope, valves: self.valves };
                        rk4::advance(&drive, &mut self.x, h, max_step, q0, slope, step, stages)
                    }
                    None => rk4::advance(&*self.ss, &mut self.x, h, max_step, q0, slope, step, stages),
                }
            }
        }
        let valid = match (within_bounds(self.x.as_slice()), nonlinear) {
            (false, Some(_)) if self.params.integrator == Integrator::Rk4 => Err(Refusal::Other(format!(
                "the state would leave ±{MAX_STATE}: rk4 at rk4_step = {} s is unstable on this motion (its limit was checked on the linearization at rest, and the gas laws stiffen with the stroke): use integrator = adaptive or a smaller rk4_step",
                self.params.rk4_step
            ))),
            (false, _) => Err(Refusal::OutsideDomain {
                states: (0..self.x.len()).filter(|&i| !within_bound(self.x[i])).collect(),
                reason: format!(
                    "the state would leave ±{MAX_STATE}: the inputs (or their derivatives) are far beyond the model's {}",
                    if nonlinear.is_some() { "range" } else { "linear range" }
                ),
            }),
            (true, Some(model)) => model.check(&self.x),
            (true, None) => Ok(()),
        };
        if valid.is_err() {
            self.x.copy_from(&self.scratch);
        }
        valid
    }

    /// Z̈ of the sprung degrees of freedom (index `dof − dof::SEAT`) for the current inputs.
    pub fn sprung_accelerations(&self, q: &Inputs, q_rate: &Inputs) -> [f64; SPRUNG] {
        match &self.nonlinear {
            Some(model) => {
                let zdd = model.accelerations(&self.x, q, q_rate);
                std::array::from_fn(|k| zdd[dof::SEAT + k])
            }
            None => self.ss.sprung_accelerations(&self.x, q, q_rate),
        }
    }

    /// d/dt Z̈ (the jerks) for inputs q moving at `slope`, with the tyre damping's road
    /// velocity `q_rate` (held: its own rate is zero): rows of A·ẋ + Bq·slope; in the nonlinear
    /// mode J·ẋ with J the current linearization (the sprung coordinates feel the road only
    /// through the state), a one-sided derivative at a contact change.
    pub fn jerks(&self, q: &Inputs, q_rate: &Inputs, slope: &Inputs) -> Vector14 {
        let xdot = self.state_rate(q, q_rate);
        let xddot = match &self.nonlinear {
            Some(model) => model.jacobian(&self.x, q, q_rate, self.valves) * xdot,
            None => &self.ss.a * xdot + &self.ss.bq * slope,
        };
        Vector14::from_fn(|i, _| xddot[N + i])
    }

    /// The nonlinear mode's equations, when it is the mode.
    pub fn nonlinear_model(&self) -> Option<&Nonlinear> {
        self.nonlinear.as_deref()
    }

    /// The step size the adaptive integrator tries next: part of the FMU state, so that a
    /// restored run continues bit for bit as the original.
    pub fn next_step_size(&self) -> f64 {
        self.work.next_dt
    }

    /// Restores it; a value that is no step size is refused.
    pub fn set_next_step_size(&mut self, dt: f64) -> Result<(), String> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(format!("{dt} is not a step size of the adaptive integrator"));
        }
        self.work.next_dt = dt;
        Ok(())
    }

    /// What the adaptive integrator has done since the start.
    pub fn adaptive_stats(&self) -> Stats {
        self.work.stats
    }

    /// Vertical acceleration (or its derivative) of the floor point under the cargo centre, at
    /// x = −L9, from the body's heave and pitch acceleration (or their derivatives).
    pub fn floor_acc_under_cargo(&self, body_z: f64, body_pitch: f64) -> f64 {
        body_z + self.params.l9 * body_pitch
    }

    /// Absolute chamber pressures (p1, p2) of the rear-left and rear-right air springs; P10
    /// with leaf springs, where no air spring is fitted.
    pub fn pressures(&self) -> [(f64, f64); 2] {
        self.ss.pressure_deviations(&self.x).map(|(p1, p2)| (self.params.p10_used() + p1, self.params.p10_used() + p2))
    }

    /// Gas temperatures (T1, T2) of the rear-left and rear-right chambers; T0 without them.
    pub fn temperatures(&self) -> [(f64, f64); 2] {
        self.nonlinear.as_ref().and_then(|m| m.temperatures(&self.x)).unwrap_or([(self.params.t0, self.params.t0); 2])
    }

    /// The end stops' forces (q1–q4 order), and their rates for the road at q moving at
    /// q_rate; zero in the linear mode, which has none.
    pub fn stop_forces(&self) -> Inputs {
        self.nonlinear.as_ref().map_or(Inputs::zeros(), |model| model.stop_forces(&self.x))
    }

    pub fn stop_force_rates(&self, q: &Inputs, q_rate: &Inputs) -> Inputs {
        self.nonlinear.as_ref().map_or(Inputs::zeros(), |m| m.stop_force_rates(&self.x, &self.state_rate(q, q_rate)))
    }

    /// Suspension compressions (q1–q4 order).
    pub fn compressions(&self) -> Inputs {
        self.ss.compressions(&self.x)
    }

    /// Their rates.
    pub fn compression_rates(&self) -> Inputs {
        self.ss.compression_rates(&self.x)
    }

    /// Absolute vertical velocity of the body at each suspension point (q1–q4 order): the
    /// wheel's velocity less the compression's rate.
    pub fn body_corner_velocities(&self) -> Inputs {
        let rates = self.compression_rates();
        Inputs::from_fn(|i, _| self.x[N + dof::WHEELS[i]] - rates[i])
    }

    /// Dynamic suspension spring forces, positive in compression (q1–q4 order).
    pub fn spring_forces(&self) -> Inputs {
        match &self.nonlinear {
            Some(model) => model.spring_forces(&self.x),
            None => self.ss.spring_forces(&self.x),
        }
    }

    /// Their time derivatives, the tyre damping seeing the road velocity q_rate.
    pub fn spring_force_rates(&self, q: &Inputs, q_rate: &Inputs) -> Inputs {
        let xdot = self.state_rate(q, q_rate);
        match &self.nonlinear {
            Some(model) => model.spring_force_rates(&self.x, &xdot),
            None => self.ss.spring_forces(&xdot),
        }
    }

    /// Dynamic tyre forces for road elevations q moving at q_rate (q1–q4 order): in the
    /// nonlinear mode the total load (never below zero) less the static one.
    pub fn wheel_loads(&self, q: &Inputs, q_rate: &Inputs) -> Inputs {
        match &self.nonlinear {
            Some(model) => model.tyre_loads(&self.x, q, q_rate) - model.static_tyre_loads(),
            None => self.ss.wheel_loads(&self.x, q, q_rate),
        }
    }

    /// Their time derivatives for inputs q moving at `slope`, the tyre damping seeing the road
    /// velocity q_rate (held: the road's second derivative taken as zero); zero for a wheel in
    /// the air.
    pub fn wheel_load_rates(&self, q: &Inputs, q_rate: &Inputs, slope: &Inputs) -> Inputs {
        let xdot = self.state_rate(q, q_rate);
        let rates = self.ss.wheel_loads(&xdot, slope, &Inputs::zeros());
        match &self.nonlinear {
            Some(model) => {
                let loads = model.tyre_loads(&self.x, q, q_rate);
                Inputs::from_fn(|w, _| if loads[w] > 0.0 { rates[w] } else { 0.0 })
            }
            None => rates,
        }
    }

    /// The seat acceleration weighted by ISO 2631-1 Wk.
    pub fn weighted_seat_acceleration(&self) -> f64 {
        self.ss.weighted_seat_acceleration(&self.x)
    }

    /// The cushions' smallest total compressions (lower, upper).
    pub fn cushion_margins(&self) -> [f64; 2] {
        sensors::cushion_margins(&self.params, &self.x)
    }

    /// The static tyre forces under gravity (q1–q4 order); None without a static equilibrium.
    pub fn static_wheel_loads(&self) -> Option<Inputs> {
        match &self.nonlinear {
            Some(model) => Some(model.static_tyre_loads()),
            None => self.ss.static_wheel_loads(&elements::masses(&self.params), Params::G),
        }
    }

    /// The contacts' event functions at the current state for inputs q moving at q_rate
    /// ([`EVENTS`] of them: the nonlinear mode's, [`Nonlinear::events`]). The linear model's
    /// contacts never open: each is its static load or compression over itself, 1.
    pub fn events(&self, q: &Inputs, q_rate: &Inputs, out: &mut [f64; EVENTS]) {
        match &self.nonlinear {
            Some(model) => model.events(&self.x, q, q_rate, out),
            None => out.fill(1.0),
        }
    }

    /// ẋ at the current state for inputs q moving at q_rate.
    pub fn state_rate(&self, q: &Inputs, q_rate: &Inputs) -> DVector<f64> {
        match &self.nonlinear {
            Some(model) => {
                let mut out = DVector::zeros(self.x.len());
                model.derivative_into(&self.x, q, q_rate, self.valves, &mut out);
                out
            }
            None => self.ss.derivative(&self.x, q, q_rate),
        }
    }
}

#[cfg(test)]
mod tests;
