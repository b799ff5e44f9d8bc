//! The systems the integrators step: a model with the inputs of one communication step,
//! q(τ) = q0 + τ·slope, and the orifice openings held over it.

use super::adaptive::Ode;
use super::nonlinear::{Nonlinear, EVENTS};
use super::rk4::Dynamics;
use super::state_space::{Inputs, StateSpace, Valves};
use nalgebra::DVector;

/// Below this a component's error counts as absolute (a millimetre, a milliradian, a
/// kilopascal, their rates): the tolerance of state i is rtol·(ABSOLUTE + |x_i|).
const ABSOLUTE: f64 = 1e-3;

pub struct LinearDrive<'a> {
    pub ss: &'a StateSpace,
    pub q0: Inputs,
    pub slope: Inputs,
}

impl Ode for LinearDrive<'_> {
    fn rate(&self, t: f64, x: &DVector<f64>, out: &mut DVector<f64>) {
        self.ss.derivative_into(x, &(self.q0 + self.slope * t), &self.slope, out);
    }
    fn scale(&self, _: usize) -> f64 {
        ABSOLUTE
    }
}

pub struct NonlinearDrive<'a> {
    pub model: &'a Nonlinear,
    pub q0: Inputs,
    pub slope: Inputs,
    pub valves: Valves,
}

impl Ode for NonlinearDrive<'_> {
    fn rate(&self, t: f64, x: &DVector<f64>, out: &mut DVector<f64>) {
        self.model.derivative_into(x, &(self.q0 + self.slope * t), &self.slope, self.valves, out);
    }
    fn event_count(&self) -> usize {
        EVENTS
    }
    fn events(&self, t: f64, x: &DVector<f64>, out: &mut [f64]) {
        self.model.events(x, &(self.q0 + self.slope * t), &self.slope, out);
    }
    fn scale(&self, _: usize) -> f64 {
        ABSOLUTE
    }
}

impl Dynamics for NonlinearDrive<'_> {
    fn weighting(&self) -> usize {
        self.model.weighting()
    }
    fn seat_acceleration(&self, x: &DVector<f64>) -> f64 {
        self.model.seat_acceleration(x)
    }
    fn derivative_into(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs, out: &mut DVector<f64>) {
        self.model.derivative_into(x, q, q_rate, self.valves, out);
    }
}
