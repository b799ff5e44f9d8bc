//! The paper's scheme: classical fourth-order Runge–Kutta, a communication step split into equal
//! sub-steps no longer than `max_step`, the inputs held (or linear) over the step.

use super::state_space::{Inputs, StateSpace};
use nalgebra::DVector;

/// Number of equal sub-steps no longer than `max_step` (tolerant of rounding: 0.01/0.0025 is 4).
pub fn substeps(h: f64, max_step: f64) -> usize {
    ((h / max_step) * (1.0 - 1e-12)).ceil().max(1.0) as usize
}

/// Advances x over h with inputs q(τ) = q0 + τ·slope.
pub fn advance(ss: &StateSpace, x: &mut DVector<f64>, h: f64, max_step: f64, q0: &Inputs, slope: &Inputs) {
    let n = substeps(h, max_step);
    let dt = h / n as f64;
    let f = |x: &DVector<f64>, tau: f64| ss.derivative(x, &(q0 + slope * tau), slope);
    for k in 0..n {
        let t = k as f64 * dt;
        let k1 = f(x, t);
        let k2 = f(&(&*x + &k1 * (dt / 2.0)), t + dt / 2.0);
        let k3 = f(&(&*x + &k2 * (dt / 2.0)), t + dt / 2.0);
        let k4 = f(&(&*x + &k3 * dt), t + dt);
        *x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substeps_round_sensibly() {
        assert_eq!(substeps(0.0025, 0.0025), 1);
        assert_eq!(substeps(0.01, 0.0025), 4);
        assert_eq!(substeps(0.011, 0.0025), 5);
        assert_eq!(substeps(1e-6, 0.0025), 1);
    }
}
