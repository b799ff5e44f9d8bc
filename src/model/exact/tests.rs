//! The structured exponential against nalgebra's dense one, on every kernel path.

use super::*;
use crate::model::params::{Params, Suspension};
use crate::model::state_space::OPEN;
use nalgebra::DMatrix;

/// [Φ Γ0 Γ1] as the dense exponential of the augmented matrix gives it (the reference).
fn reference(ss: &StateSpace, h: f64) -> DMatrix<f64> {
    let n = ss.states();
    let mut aug = DMatrix::zeros(n + 8, n + 8);
    aug.view_mut((0, 0), (n, n)).copy_from(&ss.a);
    aug.view_mut((0, n), (n, 4)).copy_from(&ss.bq);
    aug.view_mut((0, n + 4), (n, 4)).copy_from(&ss.bqd);
    aug.view_mut((n, n + 4), (4, 4)).fill_with_identity();
    (aug * h).exp().rows(0, n).into_owned()
}

/// Every block of [Φ Γ0 Γ1] within a few units of rounding of its largest entry, for step sizes
/// from 0.01 ms to 1 s (at the paper's parameters every Padé degree: [3/3] at 0.01 ms, [5/5],
/// [7/7], [9/9] at 2.5 ms, [13/13] with 1 to 8 halvings), both suspensions, RF, closed and
/// half-open valves, and tyre damping (Γ's slope columns).
#[test]
fn the_structured_exponential_equals_the_dense_one() {
    let cases = [
        (Params::default(), OPEN),
        (Params { rear_suspension: Suspension::Leaf, ..Params::default() }, OPEN),
        (Params { rf: 8e6, ctfl: 2e3, ctrr: 4e3, ..Params::default() }, [0.0, 0.5]),
    ];
    for (p, valves) in cases {
        let ss = StateSpace::new(&p, valves);
        let n = ss.states();
        for h in [1e-5, 1e-4, 1e-3, 0.0025, 0.01, 0.1, 1.0] {
            let expected = reference(&ss, h);
            for kernel in Kernel::available() {
                let step = ExactStep::with_kernel(&ss, h, kernel).unwrap();
                let matrix = step.matrix();
                for (name, cols) in [("Φ", 0..n), ("Γ0", n..n + 4), ("Γ1", n + 4..n + 8)] {
                    let (got, want) =
                        (matrix.columns(cols.start, cols.len()), expected.columns(cols.start, cols.len()));
                    let error = (got - want).amax() / want.amax();
                    assert!(error < 1e-12, "{:?} h {h} {} {name}: {error:e}", p.rear_suspension, kernel.name());
                }
            }
        }
    }
}

/// Every kernel path gives the bits of the baseline, for the exponential and the step.
#[test]
fn every_path_discretizes_and_steps_to_the_same_bits() {
    let ss = StateSpace::new(&Params { rf: 1.3e6, ..Params::default() }, [0.7, 1.0]);
    let n = ss.states();
    let baseline = Kernel::named("baseline").unwrap();
    let step_on = |kernel| ExactStep::with_kernel(&ss, 0.0025, kernel).unwrap();
    let reference = step_on(baseline);
    let advance = |step: &ExactStep| {
        let mut x = DVector::from_fn(n, |i, _| 1e-3 * (i as f64 * 0.37).sin());
        let mut scratch = DVector::zeros(n);
        for k in 0..50 {
            let q = Inputs::from_fn(|i, _| 0.01 * ((k + i) as f64).cos());
            step.advance(&mut x, &mut scratch, &q, &Inputs::from_element(0.1));
            step.advance(&mut x, &mut scratch, &q, &Inputs::zeros());
        }
        x
    };
    let expected = advance(&reference);
    for kernel in Kernel::available() {
        let step = step_on(kernel);
        let same = step.matrix().iter().zip(reference.matrix().iter()).all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "{}: the discretization differs from the baseline's", kernel.name());
        let x = advance(&step);
        assert!(
            x.iter().zip(expected.iter()).all(|(a, b)| a.to_bits() == b.to_bits()),
            "{}: the steps differ",
            kernel.name()
        );
    }
}
