//! Exact discretization of one communication step: with the inputs linear over the step,
//! q(τ) = q0 + τ·r, the state moves as x(h) = Φ·x + Γ0·q0 + Γ1·r, read off the exponential of
//! an augmented matrix. It is exact for any h, so it only has to be recomputed when h or a
//! parameter changes.

use super::state_space::{is_zero, matvec, Inputs, StateSpace};
use nalgebra::{DMatrix, DVector};

#[derive(Clone, Debug)]
pub struct ExactStep {
    pub h: f64,
    /// [Φ Γ0 Γ1]: n rows, n + 8 columns, stored by columns (contiguous for the product).
    columns: DMatrix<f64>,
}

impl ExactStep {
    /// exp(h·[[A, Bq, Bq̇], [0, 0, I], [0, 0, 0]]): the state, the input value and its slope.
    /// None when the exponential is not finite (a step far beyond the model's time scales).
    pub fn new(ss: &StateSpace, h: f64) -> Option<Self> {
        let n = ss.states();
        let mut aug = DMatrix::zeros(n + 8, n + 8);
        aug.view_mut((0, 0), (n, n)).copy_from(&ss.a);
        aug.view_mut((0, n), (n, 4)).copy_from(&ss.bq);
        aug.view_mut((0, n + 4), (n, 4)).copy_from(&ss.bqd);
        aug.view_mut((n, n + 4), (4, 4)).fill_with_identity();
        let e = (aug * h).exp();
        let columns = e.rows(0, n).into_owned();
        columns.iter().all(|v| v.is_finite()).then_some(ExactStep { h, columns })
    }

    /// Advances x in place over one step; `scratch` holds the old state (no allocation).
    pub fn advance(&self, x: &mut DVector<f64>, scratch: &mut DVector<f64>, q0: &Inputs, slope: &Inputs) {
        let n = x.len();
        scratch.copy_from(x);
        let (phi, gammas) = self.columns.as_slice().split_at(n * n);
        let (gamma0, gamma1) = gammas.split_at(4 * n);
        let parts = [(phi, scratch.as_slice()), (gamma0, q0.as_slice()), (gamma1, slope.as_slice())];
        // Without input derivatives (the usual case) the slope's terms are zeros: skip them.
        let used = if is_zero(slope) { 2 } else { 3 };
        matvec::product(x.as_mut_slice(), &parts[..used]);
    }
}
