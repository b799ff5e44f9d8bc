//! The paper's scheme: classical fourth-order Runge–Kutta, a communication step split into equal
//! sub-steps no longer than `max_step`, the inputs held (or linear) over the step.

use super::state_space::{Inputs, StateSpace};
use nalgebra::DVector;

/// Number of equal sub-steps no longer than `max_step` (tolerant of rounding: 0.01/0.0025 is 4).
pub fn substeps(h: f64, max_step: f64) -> usize {
    ((h / max_step) * (1.0 - 1e-12)).ceil().max(1.0) as usize
}

/// The stage buffers, kept between steps so that stepping does not allocate.
#[derive(Clone, Debug)]
pub struct Stages {
    k: [DVector<f64>; 4],
    probe: DVector<f64>,
}

impl Stages {
    pub fn new(states: usize) -> Self {
        Stages { k: std::array::from_fn(|_| DVector::zeros(states)), probe: DVector::zeros(states) }
    }
}

/// Advances x over h with inputs q(τ) = q0 + τ·slope.
pub fn advance(
    ss: &StateSpace,
    x: &mut DVector<f64>,
    h: f64,
    max_step: f64,
    q0: &Inputs,
    slope: &Inputs,
    s: &mut Stages,
) {
    let n = substeps(h, max_step);
    let dt = h / n as f64;
    // Stage i is evaluated at x + weight·k[i−1], time offset `at`.
    let stages = [(0.0, 0.0), (0.5, 0.5), (0.5, 0.5), (1.0, 1.0)];
    for step in 0..n {
        let t = step as f64 * dt;
        for (i, &(weight, at)) in stages.iter().enumerate() {
            s.probe.copy_from(x);
            if i > 0 {
                s.probe.axpy(weight * dt, &s.k[i - 1], 1.0);
            }
            let q = q0 + slope * (t + at * dt);
            ss.derivative_into(&s.probe, &q, slope, &mut s.k[i]);
        }
        for (k, w) in s.k.iter().zip([1.0, 2.0, 2.0, 1.0]) {
            x.axpy(w * dt / 6.0, k, 1.0);
        }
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
