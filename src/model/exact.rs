//! Exact discretization of one communication step: with the inputs linear over the step,
//! q(τ) = q0 + τ·r, the state moves as x(h) = Φ·x + Γ0·q0 + Γ1·r, read off the exponential of
//! an augmented matrix. It is exact for any h, so it only has to be recomputed when h or a
//! parameter changes.

use super::state_space::{Inputs, StateSpace};
use nalgebra::{DMatrix, DVector};

#[derive(Clone, Debug)]
pub struct ExactStep {
    pub h: f64,
    phi: DMatrix<f64>,
    gamma0: DMatrix<f64>,
    gamma1: DMatrix<f64>,
}

impl ExactStep {
    /// exp(h·[[A, Bq, Bq̇], [0, 0, I], [0, 0, 0]]): the state, the input value and its slope.
    pub fn new(ss: &StateSpace, h: f64) -> Self {
        let n = ss.states();
        let mut aug = DMatrix::zeros(n + 8, n + 8);
        aug.view_mut((0, 0), (n, n)).copy_from(&ss.a);
        aug.view_mut((0, n), (n, 4)).copy_from(&ss.bq);
        aug.view_mut((0, n + 4), (n, 4)).copy_from(&ss.bqd);
        aug.view_mut((n, n + 4), (4, 4)).fill_with_identity();
        let e = (aug * h).exp();
        ExactStep {
            h,
            phi: e.view((0, 0), (n, n)).into_owned(),
            gamma0: e.view((0, n), (n, 4)).into_owned(),
            gamma1: e.view((0, n + 4), (n, 4)).into_owned(),
        }
    }

    /// Advances x in place over one step; `scratch` holds the old state (no allocation).
    pub fn advance(&self, x: &mut DVector<f64>, scratch: &mut DVector<f64>, q0: &Inputs, slope: &Inputs) {
        scratch.copy_from(x);
        x.gemv(1.0, &self.phi, scratch, 0.0);
        x.gemv(1.0, &self.gamma0, q0, 1.0);
        x.gemv(1.0, &self.gamma1, slope, 1.0);
    }
}
