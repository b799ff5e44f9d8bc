//! Exact discretization of one communication step: with the inputs linear over the step,
//! q(τ) = q0 + τ·r, the state moves as x(h) = Φ·x + Γ0·q0 + Γ1·r, read off the exponential of
//! an augmented matrix. It is exact for any h, so it only has to be recomputed when h or a
//! parameter changes.

use super::aligned::Aligned;
use super::expm;
use super::kernels::{self, Kernel};
use super::state_space::{is_zero, matvec, Inputs, StateSpace, WEIGHTING_STATES};
use nalgebra::DVector;

/// The largest ‖h·M‖ (Frobenius) a discretization is computed for: about 2e6 s at the paper's
/// parameters, and far below where the exponential's norm estimates overflow.
const MAX_SCALED_NORM: f64 = 1e10;

#[derive(Clone, Debug)]
pub struct ExactStep {
    pub h: f64,
    /// The number of the truck's states (the weighting's follow).
    truck: usize,
    /// [Φ Γ0 Γ1]: n rows, n + 8 columns, stored by columns (contiguous for the product).
    columns: Aligned,
    /// The path the products run on.
    kernel: Kernel,
}

impl ExactStep {
    /// exp(h·[[A, Bq, Bq̇], [0, 0, I], [0, 0, 0]]): the state, the input value and its slope.
    /// None for a step far beyond the model's time scales (beyond MAX_SCALED_NORM, or whose
    /// exponential is not finite).
    pub fn new(ss: &StateSpace, h: f64) -> Option<Self> {
        Self::with_kernel(ss, h, kernels::current())
    }

    /// The same on a given kernel path (every path gives the same bits).
    pub fn with_kernel(ss: &StateSpace, h: f64, kernel: Kernel) -> Option<Self> {
        let n = ss.states();
        let truck = ss.weighting();
        // No weighting state feeds the truck: the structure the exponential relies on.
        assert!(
            ss.a.view((0, truck), (truck, n - truck)).iter().all(|&v| v == 0.0),
            "the truck's rows are the truck's"
        );
        let scaled = h * (ss.a.norm_squared() + ss.bq.norm_squared() + ss.bqd.norm_squared() + 4.0).sqrt();
        if !scaled.is_finite() || scaled > MAX_SCALED_NORM {
            return None;
        }
        // h·M in the exponential's order: the truck's states (T), the inputs (U: q, then its
        // slope), the weighting's states (W); a column of [A Bq Bq̇] is T's rows, then W's.
        let d = n + 8;
        let place = |j: usize| {
            if j < truck {
                j
            } else if j < n {
                j + 8
            } else {
                j - WEIGHTING_STATES
            }
        };
        let mut m = vec![0.0; d * d];
        let sources = [&ss.a, &ss.bq, &ss.bqd].into_iter().flat_map(|s| s.as_slice().chunks_exact(n));
        for (j, source) in sources.enumerate() {
            let (top, inputs_and_weighting) = m[place(j) * d..][..d].split_at_mut(truck);
            let (truck_rows, weighting_rows) = source.split_at(truck);
            for (to, from) in [(top, truck_rows), (&mut inputs_and_weighting[8..], weighting_rows)] {
                for (v, a) in to.iter_mut().zip(from) {
                    *v = h * a;
                }
            }
        }
        for i in 0..4 {
            m[place(n + i) + place(n + 4 + i) * d] = h;
        }
        let e = expm::exponential(kernel, &m, truck)?;
        let mut columns = vec![0.0; n * d];
        for (j, column) in columns.chunks_exact_mut(n).enumerate() {
            let source = &e[place(j) * d..][..d];
            column[..truck].copy_from_slice(&source[..truck]);
            column[truck..].copy_from_slice(&source[truck + 8..]);
        }
        let columns = Aligned::new(&columns);
        columns.as_slice().iter().all(|v| v.is_finite()).then_some(ExactStep { h, truck, columns, kernel })
    }

    /// [Φ Γ0 Γ1] as a matrix (for the tests' comparisons).
    #[cfg(test)]
    fn matrix(&self) -> nalgebra::DMatrixView<'_, f64> {
        let n = self.truck + WEIGHTING_STATES;
        nalgebra::DMatrixView::from_slice(self.columns.as_slice(), n, n + 8)
    }

    /// Advances x over one step; `scratch` is left holding the old state (no allocation, no
    /// copy: the new state is written there and the two swap), which `Simulation::step`
    /// restores when the new one is not finite.
    pub fn advance(&self, x: &mut DVector<f64>, scratch: &mut DVector<f64>, q0: &Inputs, slope: &Inputs) {
        let n = x.len();
        let (phi, gammas) = self.columns.as_slice().split_at(n * n);
        let (gamma0, gamma1) = gammas.split_at(4 * n);
        let parts = [(phi, x.as_slice()), (gamma0, q0.as_slice()), (gamma1, slope.as_slice())];
        // Without input derivatives (the usual case) the slope's terms are zeros: skip them.
        let used = if is_zero(slope) { 2 } else { 3 };
        matvec::truck_first(self.kernel, scratch.as_mut_slice(), &parts[..used], self.truck);
        std::mem::swap(x, scratch);
    }
}

#[cfg(test)]
mod tests;
