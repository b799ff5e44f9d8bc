//! The continuous states a host integrates (Model Exchange): which of the simulation's states
//! each of the modelDescription's `<Derivatives>` is, in the interface's units. There are 44
//! whatever the mode and the rear suspension: with leaf springs the four pressures stay at P10
//! with rate 0, and where the model has no chamber temperatures (the linear mode, leaf springs)
//! the four temperatures stay at T0 with rate 0. Both modes share the layout (positions from the
//! reference configuration, pressures as deviations from P10 in MPa, the Wk states, then the
//! nonlinear mode's temperatures as deviations from T0 in K), so one map serves both; the
//! nonlinear mode adds its contacts as event indicators.

use super::motion::TEMPERATURES;
use super::variables::{vr, EVENT_INDICATORS, STATES, VARIABLES};
use super::{motion_of, Stage, VehicleCargo};
use crate::fmi::{ContinuousState, ContinuousStates, ModelError, ModelResult, Outcome};
use crate::model::nonlinear::{temperature_state, EVENTS};
use crate::model::state_space::{pressure_state, PRESSURE_UNIT};
use crate::model::{dof, Inputs, Refusal, Simulation};
use nalgebra::DVector;

pub(super) const STATE_COUNT: usize = STATES.len();

/// Displacement and velocity locals of each degree of freedom, in dof order.
pub(super) const DOF_LOCALS: [(u32, u32); dof::N] = [
    (vr::WHEEL_FL_Z, vr::WHEEL_FL_Z_VEL),
    (vr::WHEEL_FR_Z, vr::WHEEL_FR_Z_VEL),
    (vr::WHEEL_RL_Z, vr::WHEEL_RL_Z_VEL),
    (vr::WHEEL_RR_Z, vr::WHEEL_RR_Z_VEL),
    (vr::SEAT_Z, vr::SEAT_Z_VEL),
    (vr::BODY_Z, vr::BODY_Z_VEL),
    (vr::BODY_PITCH, vr::BODY_PITCH_VEL),
    (vr::BODY_ROLL, vr::BODY_ROLL_VEL),
    (vr::CARGO1_Z, vr::CARGO1_Z_VEL),
    (vr::CARGO1_PITCH, vr::CARGO1_PITCH_VEL),
    (vr::CARGO1_ROLL, vr::CARGO1_ROLL_VEL),
    (vr::CARGO2_Z, vr::CARGO2_Z_VEL),
    (vr::CARGO2_PITCH, vr::CARGO2_PITCH_VEL),
    (vr::CARGO2_ROLL, vr::CARGO2_ROLL_VEL),
];

/// The chambers' pressures (main, auxiliary) of each rear side.
pub(super) const PRESSURES: [(u32, u32); 2] = [(vr::P1_RL, vr::P2_RL), (vr::P1_RR, vr::P2_RR)];

/// The Wk weighting's states, in the simulation's order.
const WEIGHTING: [u32; 8] = [
    vr::WK_STATE1,
    vr::WK_STATE2,
    vr::WK_STATE3,
    vr::WK_STATE4,
    vr::WK_STATE5,
    vr::WK_STATE6,
    vr::WK_STATE7,
    vr::WK_STATE8,
];

/// Where an interface state lives in the simulation's state.
#[derive(Clone, Copy)]
pub(super) enum Slot {
    /// A displacement (index = dof) or a velocity (dof::N + dof): the same numbers.
    Dof(usize),
    /// p1_rl, p2_rl, p1_rr, p2_rr: absolute in Pa here, deviations in MPa there.
    Pressure(usize),
    /// The Wk weighting's k-th state: the same numbers.
    Weighting(usize),
    /// T1_rl, T2_rl, T1_rr, T2_rr: absolute in K here, deviations from T0 there.
    Temperature(usize),
}

const fn slot(vr: u32) -> Slot {
    let mut i = 0;
    while i < dof::N {
        if DOF_LOCALS[i].0 == vr {
            return Slot::Dof(i);
        }
        if DOF_LOCALS[i].1 == vr {
            return Slot::Dof(dof::N + i);
        }
        i += 1;
    }
    let mut j = 0;
    while j < 2 {
        if PRESSURES[j].0 == vr {
            return Slot::Pressure(2 * j);
        }
        if PRESSURES[j].1 == vr {
            return Slot::Pressure(2 * j + 1);
        }
        j += 1;
    }
    let mut k = 0;
    while k < WEIGHTING.len() {
        if WEIGHTING[k] == vr {
            return Slot::Weighting(k);
        }
        k += 1;
    }
    let mut t = 0;
    while t < TEMPERATURES.len() {
        if TEMPERATURES[t] == vr {
            return Slot::Temperature(t);
        }
        t += 1;
    }
    panic!("a continuous state of the modelDescription that the simulation does not have")
}

/// The slot of every state, in `<Derivatives>` order; the build fails if one has none.
pub(super) const SLOTS: [Slot; STATE_COUNT] = {
    let mut slots = [Slot::Dof(0); STATE_COUNT];
    let mut k = 0;
    while k < STATE_COUNT {
        slots[k] = slot(STATES[k].state);
        k += 1;
    }
    slots
};

impl Slot {
    /// The simulation's index, if it has this state (leaf springs have no pressures).
    fn index(self, sim: &Simulation) -> Option<usize> {
        let ss = sim.state_space();
        match self {
            Slot::Dof(i) => Some(i),
            Slot::Pressure(p) => ss.air.map(|_| pressure_state(0) + p),
            Slot::Weighting(k) => Some(ss.weighting() + k),
            Slot::Temperature(t) => sim.nonlinear_model().and(ss.air).map(|_| temperature_state(0) + t),
        }
    }

    /// What the state reads where the simulation does not have it, and the offset of the
    /// simulation's deviation from the interface's absolute value.
    fn reference(self, sim: &Simulation) -> f64 {
        match self {
            Slot::Pressure(_) => sim.params().p10_used(),
            Slot::Temperature(_) => sim.params().t0,
            _ => 0.0,
        }
    }

    /// The state in the interface's units, from the simulation's state x.
    pub(super) fn value(self, sim: &Simulation, x: &DVector<f64>) -> f64 {
        match (self, self.index(sim)) {
            (Slot::Pressure(_), i) => sim.params().p10_used() + i.map_or(0.0, |i| x[i] * PRESSURE_UNIT),
            (Slot::Temperature(_), i) => sim.params().t0 + i.map_or(0.0, |i| x[i]),
            (_, i) => x[i.expect("every other state exists")],
        }
    }

    /// Its rate in the interface's units, from the simulation's ẋ.
    pub(super) fn rate(self, sim: &Simulation, xdot: &DVector<f64>) -> f64 {
        let scale = if matches!(self, Slot::Pressure(_)) { PRESSURE_UNIT } else { 1.0 };
        self.index(sim).map_or(0.0, |i| xdot[i] * scale)
    }

    /// The simulation's value for the interface's `value`; a deviation when `absolute` is off.
    fn to_simulation(self, sim: &Simulation, value: f64, absolute: bool) -> f64 {
        let offset = if absolute { self.reference(sim) } else { 0.0 };
        match self {
            Slot::Pressure(_) => (value - offset) / PRESSURE_UNIT,
            _ => value - offset,
        }
    }
}

/// A point of the linear model: road inputs, road velocities and the states' deviations from
/// zero in the interface's units (a directional derivative's seed).
#[derive(Clone, Copy)]
pub(super) struct Point {
    pub q: Inputs,
    pub q_vel: Inputs,
    pub x: [f64; STATE_COUNT],
}

impl Point {
    pub(super) fn origin() -> Point {
        Point { q: Inputs::zeros(), q_vel: Inputs::zeros(), x: [0.0; STATE_COUNT] }
    }

    /// This point moved by `by` times `seed`.
    pub(super) fn moved(&self, seed: &Point, by: f64) -> Point {
        Point {
            q: self.q + seed.q * by,
            q_vel: self.q_vel + seed.q_vel * by,
            x: std::array::from_fn(|k| self.x[k] + seed.x[k] * by),
        }
    }

    /// The simulation's state for this point's deviations.
    pub(super) fn deviation(&self, sim: &Simulation) -> DVector<f64> {
        let mut x = DVector::zeros(sim.state().len());
        for (&value, slot) in self.x.iter().zip(SLOTS) {
            if let Some(i) = slot.index(sim) {
                x[i] = slot.to_simulation(sim, value, false);
            }
        }
        x
    }
}

// The modelDescription's numberOfEventIndicators is the physics' count of contacts.
const _: () = assert!(EVENT_INDICATORS == EVENTS, "numberOfEventIndicators is not the model's contact count");

/// Before the run, the states and derivatives of the equilibrium it would start from.
impl ContinuousStates for VehicleCargo {
    const STATES: &'static [ContinuousState] = &STATES;
    const EVENT_INDICATORS: usize = EVENT_INDICATORS;

    fn continuous_states(&mut self, out: &mut [f64]) -> ModelResult<()> {
        let sim = &motion_of(&mut self.stage, &self.drive)?.sim;
        for (out, slot) in out.iter_mut().zip(SLOTS) {
            *out = slot.value(sim, sim.state());
        }
        Ok(())
    }

    /// With leaf springs the pressures are no states of the simulation, nor are the
    /// temperatures in the linear mode: their values are ignored (they read back as P10, T0).
    /// States outside the model's domain are discarded, naming the ones that put them there.
    fn set_continuous_states(&mut self, values: &[f64]) -> Outcome<()> {
        let Stage::Running(motion) = &mut self.stage else {
            return Err("the continuous states can be set once the model runs, not before".into());
        };
        let sim = &motion.sim;
        let mut x = sim.state().clone();
        for (&value, slot) in values.iter().zip(SLOTS) {
            if let Some(i) = slot.index(sim) {
                x[i] = slot.to_simulation(sim, value, true);
            }
        }
        match motion.set_state(x.as_slice()) {
            Ok(()) => Ok(()),
            Err(Refusal::OutsideDomain { states, reason }) => {
                let sim = &motion.sim;
                let named: Vec<String> = (0..STATE_COUNT)
                    .filter(|&k| SLOTS[k].index(sim).is_some_and(|i| states.contains(&i)))
                    .map(|k| {
                        format!("continuous state {k} ({}) = {}", VARIABLES[STATES[k].state as usize].name, values[k])
                    })
                    .collect();
                Err(ModelError::discard(format!("{}: {reason}; the states are as they were", named.join(", "))))
            }
            Err(Refusal::Unfinished(reason) | Refusal::Other(reason)) => Err(reason.into()),
        }
    }

    fn derivatives(&mut self, out: &mut [f64]) -> ModelResult<()> {
        let motion = motion_of(&mut self.stage, &self.drive)?;
        let xdot = motion.state_rate(&self.drive)?;
        for (out, slot) in out.iter_mut().zip(SLOTS) {
            *out = slot.rate(&motion.sim, &xdot);
        }
        Ok(())
    }

    /// The contacts (tyres fl, fr, rl, rr, then the lower and the upper cushion's footprint
    /// corners): each one's total load or compression over its static one, zero where it opens.
    fn event_indicators(&mut self, out: &mut [f64]) -> ModelResult<()> {
        let mut z = [0.0; EVENTS];
        motion_of(&mut self.stage, &self.drive)?.events(&self.drive, &mut z);
        out.copy_from_slice(&z);
        Ok(())
    }
}

#[cfg(test)]
mod tests;
