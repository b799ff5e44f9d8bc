//! Directional derivatives with continuous states among the knowns in the nonlinear mode,
//! about the current point: the state derivatives from the model's Jacobian ∂ẋ/∂x (exact, as a
//! Model Exchange solver wants them), every other unknown as the central difference of the
//! point's values along the seed.

use super::super::states::{Point, SLOTS, STATE_COUNT};
use super::super::variables::{STATES, VARIABLES};
use super::super::NONLINEAR_PROBE;
use super::Run;
use crate::fmi::{Causality, ModelResult};
use crate::model::Inputs;

/// The index among the continuous states of the state `vr`, if it is one.
pub(super) fn state_index(vr: u32) -> Option<usize> {
    STATES.iter().position(|s| s.state == vr)
}

impl Run {
    /// J·dv for `seeds` (state, dv) at the current point. The difference moves no state by
    /// more than NONLINEAR_PROBE of its nominal value (the pressures' is some 1e5 Pa, a
    /// position's 1e-3 m), so that its rounding is that of the values, not of the units.
    pub(super) fn state_response(&mut self, unknowns: &[u32], seeds: &[(usize, f64)]) -> ModelResult<Vec<f64>> {
        self.sync_valves()?;
        let mut seed = Point::origin();
        for &(k, dv) in seeds {
            seed.x[k] += dv;
        }
        let dx = seed.deviation(&self.sim);
        let model = self.sim.nonlinear_model().ok_or("the Jacobian is the nonlinear mode's")?;
        let dxdot = model.jacobian(self.sim.state(), &self.inputs, &self.road_rate(), self.valves) * &dx;
        let derivative = |vr: u32| STATES.iter().position(|s| s.derivative == vr);
        let reach = (0..STATE_COUNT).map(|k| seed.x[k].abs() / STATES[k].nominal).fold(0.0, f64::max);
        let differences = match unknowns.iter().any(|&vr| derivative(vr).is_none()) && reach > 0.0 {
            true => {
                let by = NONLINEAR_PROBE / reach;
                let at = |by: f64| -> ModelResult<Vec<f64>> {
                    let mut probe = self.clone();
                    probe.slopes = Inputs::zeros();
                    probe.set_state((self.sim.state() + &dx * by).as_slice())?;
                    Ok(probe.observe().to_vec())
                };
                let (up, down) = (at(by)?, at(-by)?);
                Some((up, down, 2.0 * by))
            }
            false => None,
        };
        let rate = |vr: u32| match (derivative(vr), &differences) {
            (Some(k), _) => SLOTS[k].rate(&self.sim, &dxdot),
            (None, _) if VARIABLES[vr as usize].causality == Causality::CalculatedParameter => 0.0,
            (None, Some((up, down, step))) => (up[vr as usize] - down[vr as usize]) / step,
            (None, None) => 0.0,
        };
        Ok(unknowns.iter().map(|&vr| rate(vr)).collect())
    }
}
