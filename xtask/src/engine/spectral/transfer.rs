//! The transfer functions H(j·2πf) = C·(j2πf·I − A)⁻¹·B + D of a linearization, on a frequency
//! grid fine where the model's lightly damped modes are.
//!
//! Why a Hessenberg form: A = Q·Hs·Qᵀ once (real, O(n³)), then every frequency solves the
//! Hessenberg system (jω·I − Hs)·X = Qᵀ·B by Gaussian elimination with row swaps between
//! neighbours: O(n²) a frequency (about 6,000 complex multiply-adds for 40 states, four inputs
//! and ten outputs) against O(n³) for a dense LU, and as robust (no eigenvector basis, which a
//! nearly defective pair of modes, e.g. the symmetric truck's left and right wheel hops, would
//! make ill-conditioned).

use nalgebra::{Complex, DMatrix, Schur};

use super::linearize::Linear;
use crate::Result;

/// The road inputs q1..q4 (their velocities are the next four columns of B and D).
const ROAD: usize = 4;
/// The grid's ends, Hz: below 1e-4 Hz a road's elevation has < 0.1 % of its variance at any
/// speed over 2 m/s (the OU corner is nc·v = 0.022 Hz there), and above 100 Hz the model's
/// accelerations have fallen by over 60 dB from their peaks.
const F_MIN: f64 = 1e-4;
const F_MAX: f64 = 100.0;
/// The grid's spacing away from the modes, as a fraction of the frequency (a log grid)...
const RATIO: f64 = 0.02;
/// ...at most this, Hz, so that the front–rear delay's ripple (period v/wheelbase: 0.77 Hz at
/// 5 m/s on the 6.5 m truck) gets four or more points a period.
const MAX_SPACING: f64 = 0.2;
/// At a mode of damping σ = −Re λ (rad/s) the spacing falls to HALF_WIDTHS of its half-power
/// half-width σ/2π Hz, growing with the distance from it: a resonance's peak is then
/// integrated by the trapezoid rule to far better than 0.1 % (for a Lorentzian sampled at
/// half its half-width the error is of order e^(−4π)).
const HALF_WIDTHS: f64 = 0.5;

/// The frequency grid for `a` (Hz, increasing): the log grid, refined at every oscillatory
/// mode of the model's eigenvalues.
pub fn grid(a: &DMatrix<f64>) -> Result<Vec<f64>> {
    let schur = Schur::try_new(a.clone(), 1e-14, 10_000).ok_or("the state matrix's eigenvalues did not converge")?;
    let modes: Vec<(f64, f64)> = schur
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| (l.im / (2.0 * std::f64::consts::PI), -l.re / (2.0 * std::f64::consts::PI)))
        .collect();
    let spacing = |f: f64| {
        let near = modes.iter().map(|&(fk, bk)| HALF_WIDTHS * bk.abs() + RATIO * (f - fk).abs());
        near.fold((RATIO * f).min(MAX_SPACING), f64::min).max(1e-6 * f)
    };
    let mut frequencies = vec![F_MIN];
    let mut f = F_MIN;
    while f < F_MAX {
        f = (f + spacing(f)).min(F_MAX);
        frequencies.push(f);
    }
    Ok(frequencies)
}

/// H of a linearization, ready to be evaluated at any frequency.
pub struct Transfer {
    n: usize,
    /// Qᵀ·A·Q, row-major.
    hessenberg: Vec<f64>,
    /// Qᵀ·B of the elevations and of their velocities, row-major n × 4.
    b_q: Vec<f64>,
    b_v: Vec<f64>,
    /// C·Q, row-major outputs × n.
    c: Vec<f64>,
    d_q: Vec<f64>,
    d_v: Vec<f64>,
}

impl Transfer {
    pub fn new(linear: &Linear) -> Transfer {
        let (q, h) = nalgebra::linalg::Hessenberg::new(linear.a.clone()).unpack();
        let b = q.transpose() * &linear.b;
        let c = &linear.c * &q;
        let rows = |m: &DMatrix<f64>, from: usize, count: usize| -> Vec<f64> {
            (0..m.nrows()).flat_map(|i| (from..from + count).map(move |j| m[(i, j)])).collect()
        };
        Transfer {
            n: h.nrows(),
            hessenberg: rows(&h, 0, h.ncols()),
            b_q: rows(&b, 0, ROAD),
            b_v: rows(&b, ROAD, ROAD),
            c: rows(&c, 0, c.ncols()),
            d_q: rows(&linear.d, 0, ROAD),
            d_v: rows(&linear.d, ROAD, ROAD),
        }
    }

    pub fn outputs(&self) -> usize {
        self.d_q.len() / ROAD
    }

    /// H(j·2πf), one row of four (q1..q4, the velocities folded in as jω times) per output.
    pub fn at(&self, f: f64) -> Vec<[Complex<f64>; ROAD]> {
        let n = self.n;
        let w = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        let mut m: Vec<Complex<f64>> = self.hessenberg.iter().map(|&h| Complex::new(-h, 0.0)).collect();
        (0..n).for_each(|i| m[i * n + i] += w);
        let mut x: Vec<Complex<f64>> =
            self.b_q.iter().zip(&self.b_v).map(|(&bq, &bv)| Complex::new(bq, 0.0) + w * bv).collect();
        // Elimination of the subdiagonal: rows k and k + 1 alone, the larger pivot on top.
        for k in 0..n.saturating_sub(1) {
            if m[(k + 1) * n + k].norm_sqr() > m[k * n + k].norm_sqr() {
                for j in k..n {
                    m.swap(k * n + j, (k + 1) * n + j);
                }
                for j in 0..ROAD {
                    x.swap(k * ROAD + j, (k + 1) * ROAD + j);
                }
            }
            let l = m[(k + 1) * n + k] / m[k * n + k];
            for j in k + 1..n {
                let upper = m[k * n + j];
                m[(k + 1) * n + j] -= l * upper;
            }
            for j in 0..ROAD {
                let upper = x[k * ROAD + j];
                x[(k + 1) * ROAD + j] -= l * upper;
            }
        }
        for k in (0..n).rev() {
            for j in 0..ROAD {
                let mut sum = x[k * ROAD + j];
                for i in k + 1..n {
                    sum -= m[k * n + i] * x[i * ROAD + j];
                }
                x[k * ROAD + j] = sum / m[k * n + k];
            }
        }
        (0..self.outputs())
            .map(|o| {
                std::array::from_fn(|j| {
                    let direct = Complex::new(self.d_q[o * ROAD + j], 0.0) + w * self.d_v[o * ROAD + j];
                    (0..n).fold(direct, |sum, i| sum + x[i * ROAD + j] * self.c[o * n + i])
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mass on a spring and damper driven through its base (q1), the classic closed form:
    /// the absolute acceleration's transfer from the base elevation is −ω²·(k + jωc)/(k − mω² + jωc).
    #[test]
    fn a_base_excited_oscillator_has_its_closed_form_transfer() {
        let (m, k, c) = (2.0, 800.0, 12.0);
        let mut a = DMatrix::zeros(2, 2);
        a[(0, 1)] = 1.0;
        a[(1, 0)] = -k / m;
        a[(1, 1)] = -c / m;
        let mut b = DMatrix::zeros(2, 8);
        b[(1, 0)] = k / m;
        b[(1, 4)] = c / m; // the base's velocity
        let c_out = DMatrix::from_row_slice(1, 2, &[-k / m, -c / m]);
        let mut d = DMatrix::zeros(1, 8);
        d[(0, 0)] = k / m;
        d[(0, 4)] = c / m;
        let transfer = Transfer::new(&Linear { a: a.clone(), b, c: c_out, d });
        for f in [0.1, 1.0, 3.18, 10.0, 50.0] {
            let w = 2.0 * std::f64::consts::PI * f;
            let s = Complex::new(0.0, w);
            let exact = -(w * w) * (k + s * c) / (k - m * w * w + s * c);
            let got = transfer.at(f)[0][0];
            assert!((got - exact).norm() <= 1e-12 * exact.norm(), "at {f} Hz: {got} vs {exact}");
        }
        // The grid resolves the mode: √(k/m)/2π = 3.18 Hz, half-width c/(2m)/2π = 0.48 Hz.
        let grid = grid(&a).unwrap();
        let near = grid.windows(2).find(|p| p[0] <= 3.18 && p[1] > 3.18).unwrap();
        assert!(near[1] - near[0] <= 0.5 * 0.48 + 1e-9, "{near:?}");
        assert!(grid.windows(2).all(|p| p[1] > p[0]) && grid[0] == F_MIN && *grid.last().unwrap() == F_MAX);
    }
}
