//! The paper's scheme: classical fourth-order Runge–Kutta, a communication step split into equal
//! sub-steps no longer than `max_step`, the inputs held (or linear) over the step.

use super::params::ParamError;
use super::state_space::{Inputs, StateSpace, WeightingStep, WEIGHTING_STATES};
use nalgebra::{Complex, DMatrix, DVector};

/// |R(z)| of RK4's amplification R(z) = 1 + z + z²/2 + z³/6 + z⁴/24.
fn amplification(z: Complex<f64>) -> f64 {
    (1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)))).norm()
}

/// The largest step for which every mode of the truck stays inside RK4's stability region, or
/// None when the eigenvalues cannot be found (the weighting is stepped exactly, [`advance`]). A
/// is balanced first (a diagonal similarity: the same eigenvalues) and the Schur iteration is
/// bounded: unbalanced stiff sets took seconds.
pub fn stable_step_limit(ss: &StateSpace) -> Option<f64> {
    let truck = ss.weighting();
    let mut a = ss.a.view((0, 0), (truck, truck)).into_owned();
    balance(&mut a)?;
    let n = a.nrows();
    let eigenvalues = nalgebra::linalg::Schur::try_new(a, f64::EPSILON, 30 * n)?.complex_eigenvalues();
    let mut limit = f64::INFINITY;
    for &lambda in eigenvalues.iter().filter(|l| l.norm() > 1e-9) {
        // The region is star-shaped about 0 and reaches |z| ≈ 2.8: bisect along the ray.
        let (mut stable, mut unstable) = (0.0, 3.0 / lambda.norm());
        for _ in 0..60 {
            let mid = 0.5 * (stable + unstable);
            if amplification(lambda * mid) <= 1.0 + 1e-12 {
                stable = mid;
            } else {
                unstable = mid;
            }
        }
        limit = limit.min(stable);
    }
    Some(limit)
}

/// A bound of the truck's spectral radius: the largest absolute row sum of A (Gershgorin), after
/// balancing where it settles (which brings the bound close to the radius).
pub fn spectral_radius_bound(ss: &StateSpace) -> f64 {
    let truck = ss.weighting();
    let mut a = ss.a.view((0, 0), (truck, truck)).into_owned();
    if balance(&mut a).is_none() {
        a = ss.a.view((0, 0), (truck, truck)).into_owned();
    }
    a.row_iter().map(|row| row.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max)
}

/// Sweeps of [`balance`]: a few suffice for any matrix a parameter set gives (the ratios of its
/// entries are bounded by those of the parameters' ranges).
const BALANCING_SWEEPS: usize = 64;

/// Parlett–Reinsch balancing by powers of two (a diagonal similarity: the same eigenvalues,
/// exactly) with a bounded number of sweeps: nalgebra's own loops until the scaling settles,
/// which a fuzzed parameter set made it never do (a hang in fmi2ExitInitializationMode). None for
/// a non-finite matrix, which has no eigenvalues to find.
fn balance(a: &mut DMatrix<f64>) -> Option<()> {
    if a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let n = a.nrows();
    for _ in 0..BALANCING_SWEEPS {
        let mut settled = true;
        for i in 0..n {
            let column: f64 = (0..n).filter(|&j| j != i).map(|j| a[(j, i)].abs()).sum();
            let row: f64 = (0..n).filter(|&j| j != i).map(|j| a[(i, j)].abs()).sum();
            if column == 0.0 || row == 0.0 || !(column + row).is_finite() {
                continue;
            }
            // The power of two f that brings column·f and row/f closest (bounded: f64's exponents).
            let (mut f, mut c) = (1.0, column);
            while c < row / 2.0 && f < 1e300 {
                f *= 2.0;
                c *= 4.0;
            }
            while c >= row * 2.0 && f > 1e-300 {
                f /= 2.0;
                c /= 4.0;
            }
            if (c + row) / f < 0.95 * (column + row) {
                settled = false;
                a.row_mut(i).iter_mut().for_each(|v| *v /= f);
                a.column_mut(i).iter_mut().for_each(|v| *v *= f);
            }
        }
        if settled {
            break;
        }
    }
    Some(())
}

/// Refuses an `rk4_step` that would let a mode of the model grow.
pub fn check_stability(ss: &StateSpace, max_step: f64) -> Result<(), ParamError> {
    let Some(limit) = stable_step_limit(ss) else {
        return Err(ParamError {
            name: "rk4_step",
            value: max_step,
            reason: "cannot be checked: RK4's stability limit cannot be determined for this parameter set; use the exact integrator"
                .into(),
        });
    };
    if max_step <= limit {
        return Ok(());
    }
    Err(ParamError {
        name: "rk4_step",
        value: max_step,
        reason: format!(
            "is beyond RK4's stability limit {limit:.4e} s for this parameter set; use integrator = exact or a smaller rk4_step"
        ),
    })
}

/// Number of equal sub-steps no longer than `max_step` (tolerant of rounding: 0.01/0.0025 is 4).
pub fn substeps(h: f64, max_step: f64) -> usize {
    ((h / max_step) * (1.0 - 1e-12)).ceil().max(1.0) as usize
}

/// The most sub-steps one communication step may take (about a second of work): beyond it a
/// step is refused rather than left to run for hours.
pub const MAX_SUBSTEPS: f64 = 1e6;

/// Refuses a step that would need more than [`MAX_SUBSTEPS`] sub-steps.
pub fn check_substeps(h: f64, max_step: f64) -> Result<(), String> {
    match h / max_step <= MAX_SUBSTEPS {
        true => Ok(()),
        false => Err(format!(
            "a step of {h} s needs more than {MAX_SUBSTEPS:e} RK4 sub-steps of rk4_step = {max_step} s: use integrator = exact or shorter communication steps"
        )),
    }
}

/// What RK4 steps: the truck's ẋ and the seat's acceleration that drives the weighting.
pub trait Dynamics {
    /// The index of the first weighting state.
    fn weighting(&self) -> usize;
    fn seat_acceleration(&self, x: &DVector<f64>) -> f64;
    fn derivative_into(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs, out: &mut DVector<f64>);
}

impl Dynamics for StateSpace {
    fn weighting(&self) -> usize {
        StateSpace::weighting(self)
    }
    fn seat_acceleration(&self, x: &DVector<f64>) -> f64 {
        StateSpace::seat_acceleration(self, x)
    }
    fn derivative_into(&self, x: &DVector<f64>, q: &Inputs, q_rate: &Inputs, out: &mut DVector<f64>) {
        StateSpace::derivative_into(self, x, q, q_rate, out)
    }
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

/// Advances x over h with inputs q(τ) = q0 + τ·slope: RK4 for the truck's states, in sub-steps
/// of `dt = h / substeps(h, max_step)`; the weighting's states, which nothing of the truck reads,
/// by their exact discretization `weighting` (for that dt) with the seat's acceleration linear
/// over each sub-step, so that its 100 Hz low-pass puts no bound on the step.
#[allow(clippy::too_many_arguments)]
pub fn advance(
    ss: &impl Dynamics,
    x: &mut DVector<f64>,
    h: f64,
    max_step: f64,
    q0: &Inputs,
    slope: &Inputs,
    weighting: &WeightingStep,
    s: &mut Stages,
) {
    let n = substeps(h, max_step);
    let dt = h / n as f64;
    let w = ss.weighting();
    // Stage i is evaluated at x + weight·k[i−1], time offset `at`.
    let stages = [(0.0, 0.0), (0.5, 0.5), (0.5, 0.5), (1.0, 1.0)];
    for step in 0..n {
        let t = step as f64 * dt;
        let seat_before = ss.seat_acceleration(x);
        let mut weighted = [0.0; WEIGHTING_STATES];
        weighted.copy_from_slice(&x.as_slice()[w..w + WEIGHTING_STATES]);
        for (i, &(weight, at)) in stages.iter().enumerate() {
            s.probe.copy_from(x);
            if i > 0 {
                s.probe.axpy(weight * dt, &s.k[i - 1], 1.0);
            }
            let q = q0 + slope * (t + at * dt);
            ss.derivative_into(&s.probe, &q, slope, &mut s.k[i]);
        }
        for (k, weight) in s.k.iter().zip([1.0, 2.0, 2.0, 1.0]) {
            x.axpy(weight * dt / 6.0, k, 1.0);
        }
        weighting.advance(&mut weighted, seat_before, ss.seat_acceleration(x), dt);
        x.as_mut_slice()[w..w + WEIGHTING_STATES].copy_from_slice(&weighted);
    }
}

/// The sub-step RK4 takes for a communication step of h.
pub fn substep(h: f64, max_step: f64) -> f64 {
    h / substeps(h, max_step) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::OPEN;

    use crate::model::params::{Integrator, Params};

    #[test]
    fn balancing_keeps_the_eigenvalues_and_ends_on_any_finite_matrix() {
        // Similar to [[1, 1, 0], [1, 2, 1], [0, 1, 3]] (eigenvalues 2 − √3, 2, 2 + √3), with
        // entries 600 decades apart: unbalanced, the eigenvalues come out wrong.
        let mut a = DMatrix::from_row_slice(3, 3, &[1.0, 1e12, 0.0, 1e-12, 2.0, 1e-300, 0.0, 1e300, 3.0]);
        assert!(balance(&mut a).is_some());
        let mut eig: Vec<f64> = a.complex_eigenvalues().iter().map(|l| l.re).collect();
        eig.sort_by(f64::total_cmp);
        for (x, y) in eig.iter().zip([2.0 - 3f64.sqrt(), 2.0, 2.0 + 3f64.sqrt()]) {
            assert!((x - y).abs() < 1e-9, "{x} against {y}");
        }
        let mut broken = DMatrix::from_element(2, 2, 1.0);
        broken[(0, 1)] = f64::INFINITY;
        assert!(balance(&mut broken).is_none());
    }

    /// K11: leaf springs, Cc = 1e8 − 100, cargo_height = 0.1424 m (the parameters fuzzer's
    /// slow-eigenvalues input) took 12 s in an unbounded Schur iteration. Counted in work, not
    /// time: this A needs more than 1000 iterations per row even balanced, and
    /// [`stable_step_limit`] gives up at its bound of 30 (None: rk4_step is refused as
    /// uncheckable) instead of iterating to the end.
    #[test]
    fn a_stiff_set_gives_up_on_its_eigenvalues_at_the_iteration_bound() {
        let height = ((0.01f64).ln() + (28013.0 / 65535.0) * ((5.0f64).ln() - (0.01f64).ln())).exp();
        let p = Params {
            cc: 1e8 - 100.0,
            cargo_height: height,
            rear_suspension: crate::model::Suspension::Leaf,
            integrator: Integrator::Rk4,
            ..Params::default()
        };
        let ss = StateSpace::new(&p, OPEN);
        let truck = ss.weighting();
        let mut a = ss.a.view((0, 0), (truck, truck)).into_owned();
        balance(&mut a).unwrap();
        assert!(nalgebra::linalg::Schur::try_new(a, f64::EPSILON, 1000 * truck).is_none());
        assert_eq!(stable_step_limit(&ss), None);
        assert!(check_stability(&ss, p.rk4_step).unwrap_err().reason.contains("cannot be checked"));
    }

    #[test]
    fn the_papers_step_is_stable_for_the_papers_truck() {
        let ss = StateSpace::new(&Params::default(), OPEN);
        let limit = stable_step_limit(&ss).unwrap();
        assert!(limit > 0.0025, "{limit}");
        check_stability(&ss, 0.0025).unwrap();
    }

    /// A small orifice resistance makes the chamber exchange fast (τ ≈ 0.2 ms at RF = 1e4).
    #[test]
    fn a_fast_orifice_is_refused_at_the_default_step() {
        let p = Params { rf: 1e4, integrator: Integrator::Rk4, ..Params::default() };
        let ss = StateSpace::new(&p, OPEN);
        let e = check_stability(&ss, p.rk4_step).unwrap_err();
        assert_eq!(e.name, "rk4_step");
        let limit = stable_step_limit(&ss).unwrap();
        // Just inside the limit the integration does not grow; just outside it does.
        for (step, grows) in [(0.95 * limit, false), (1.05 * limit, true)] {
            let mut x = ss.equilibrium(&Inputs::from_element(0.0)).unwrap();
            x[0] = 0.01;
            let mut stages = Stages::new(x.len());
            let weighting = ss.weighting_step(step);
            for _ in 0..4000 {
                advance(&ss, &mut x, step, step, &Inputs::zeros(), &Inputs::zeros(), &weighting, &mut stages);
            }
            let bounded = x.iter().all(|v| v.abs() <= 1.0);
            assert_eq!(!bounded, grows, "step {step}: {}", x.amax());
        }
    }

    #[test]
    fn steps_needing_too_many_substeps_are_refused() {
        check_substeps(2500.0, 0.0025).unwrap();
        assert!(check_substeps(2500.1, 0.0025).unwrap_err().contains("integrator = exact"));
        assert!(check_substeps(1e300, 0.0025).is_err());
    }

    #[test]
    fn substeps_round_sensibly() {
        assert_eq!(substeps(0.0025, 0.0025), 1);
        assert_eq!(substeps(0.01, 0.0025), 4);
        assert_eq!(substeps(0.011, 0.0025), 5);
        assert_eq!(substeps(1e-6, 0.0025), 1);
    }
}
