//! Stepping: exact against itself and RK4, drift, overflow, retuning, and the caches.

use super::*;
use crate::model::params::Suspension;

fn road(t: f64) -> Inputs {
    Inputs::from_column_slice(&[
        0.01 * (2.0 * t).sin(),
        0.008 * (9.0 * t).sin(),
        0.005 * (15.0 * t + 1.0).sin() + if t > 0.3 { 0.01 } else { 0.0 },
        0.012 * (40.0 * t).cos(),
    ])
}

fn run(params: Params, steps: &[f64]) -> DVector<f64> {
    let mut sim = Simulation::at_equilibrium(params, &road(0.0)).unwrap();
    let mut t = 0.0;
    for &h in steps {
        sim.step(h, &road(t), &Inputs::zeros()).unwrap();
        t += h;
    }
    sim.state().clone()
}

fn rel_diff(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

#[test]
fn one_exact_step_of_2h_equals_two_of_h() {
    for rear in [Suspension::Air, Suspension::Leaf] {
        let p = Params { rear_suspension: rear, ..Params::default() };
        let sim0 = Simulation::at_equilibrium(p, &Inputs::zeros()).unwrap();
        let q = Inputs::from_column_slice(&[0.01, 0.0, -0.02, 0.005]);
        let (mut one, mut two) = (sim0.clone(), sim0);
        one.step(0.01, &q, &Inputs::zeros()).unwrap();
        two.step(0.005, &q, &Inputs::zeros()).unwrap();
        two.step(0.005, &q, &Inputs::zeros()).unwrap();
        assert!(rel_diff(one.state(), two.state()) < 1e-12, "{rear:?}: {}", rel_diff(one.state(), two.state()));
    }
}

#[test]
fn a_linear_input_step_equals_fine_held_substeps() {
    let sim0 = Simulation::at_equilibrium(Params::default(), &Inputs::zeros()).unwrap();
    let slope = Inputs::from_column_slice(&[0.5, -0.2, 0.1, 0.3]);
    let (mut foh, mut zoh) = (sim0.clone(), sim0);
    foh.step(0.01, &Inputs::zeros(), &slope).unwrap();
    let n = 2000;
    for k in 0..n {
        let mid = slope * ((k as f64 + 0.5) * 0.01 / n as f64);
        zoh.step(0.01 / n as f64, &mid, &Inputs::zeros()).unwrap();
    }
    assert!(rel_diff(zoh.state(), foh.state()) < 1e-6, "{}", rel_diff(zoh.state(), foh.state()));
}

/// RK4 is fourth order in the truck's states; the weighting, stepped exactly on the seat
/// acceleration held linear over each sub-step, at least second order.
#[test]
fn rk4_converges_to_the_exact_integrator() {
    let steps = vec![0.0025; 400];
    let exact = run(Params::default(), &steps);
    let truck = StateSpace::new(&Params::default(), OPEN).weighting();
    let (exact_truck, exact_weighting) = (exact.rows(0, truck).into_owned(), exact.rows(truck, 8).into_owned());
    let errors: Vec<(f64, f64)> = [0.0025, 0.00125, 0.000625]
        .iter()
        .map(|&s| {
            let x = run(Params { integrator: Integrator::Rk4, rk4_step: s, ..Params::default() }, &steps);
            let truck_error = rel_diff(&x.rows(0, truck).into_owned(), &exact_truck);
            (truck_error, rel_diff(&x.rows(truck, 8).into_owned(), &exact_weighting))
        })
        .collect();
    assert!(errors[0].0 < 1e-2 && errors[0].1 < 1e-2, "{errors:?}");
    // Fourth order: halving the step divides the error by about 16; second: by 4.
    assert!(errors[0].0 / errors[1].0 > 10.0 && errors[1].0 / errors[2].0 > 10.0, "{errors:?}");
    assert!(errors[0].1 / errors[1].1 > 3.5 && errors[1].1 / errors[2].1 > 3.5, "{errors:?}");
}

/// The weighting's 100 Hz low-pass does not bound RK4's step: 10 ms sub-steps stay stable.
#[test]
fn rk4_takes_steps_beyond_the_weightings_own_limit() {
    let p = Params { integrator: Integrator::Rk4, rk4_step: 0.01, ..Params::default() };
    let mut sim = Simulation::at_equilibrium(p, &Inputs::zeros()).unwrap();
    for k in 0..1000 {
        sim.step(0.01, &road(k as f64 * 0.01), &Inputs::zeros()).unwrap();
    }
    assert!(sim.weighted_seat_acceleration().abs() < 10.0, "{}", sim.weighted_seat_acceleration());
}

#[test]
fn a_quiet_road_stays_at_rest_for_an_hour() {
    let q = Inputs::from_column_slice(&[0.02, -0.01, 0.0, 0.03]);
    let mut sim = Simulation::at_equilibrium(Params::default(), &q).unwrap();
    let start = sim.state().clone();
    for _ in 0..3600 {
        sim.step(1.0, &q, &Inputs::zeros()).unwrap();
    }
    // Only rounding may move it: the conserved pneumatic mode must not let the state wander.
    let drift = (sim.state() - &start).amax() / start.amax();
    assert!(drift < 1e-9, "{drift}");
}

/// K13: a slope of −9e307 m/s (finite, so accepted) overflows the state; the step is an
/// error and the state is the one before it, with either integrator.
#[test]
fn a_step_that_overflows_leaves_the_state_where_it_was() {
    for integrator in [Integrator::Exact, Integrator::Rk4] {
        let q = Inputs::from_column_slice(&[0.01, 0.0, -0.02, 0.0]);
        let mut sim = Simulation::at_equilibrium(Params { integrator, ..Params::default() }, &q).unwrap();
        sim.step(0.0025, &q, &Inputs::zeros()).unwrap();
        let before = sim.state().clone();
        let slope = Inputs::from_column_slice(&[0.0, -9e307, 0.0, 0.0]);
        let error = sim.step(0.0025, &q, &slope).unwrap_err();
        let outside = matches!(&error, Refusal::OutsideDomain { states, .. } if !states.is_empty());
        assert!(
            outside && error.to_string().contains("far beyond the model's linear range"),
            "{integrator:?}: {error}"
        );
        assert_eq!(sim.state(), &before, "{integrator:?}");
    }
}

#[test]
fn retuning_rf_keeps_the_state_and_changes_the_response() {
    let q = Inputs::from_column_slice(&[0.01, 0.0, 0.0, 0.0]);
    let mut a = Simulation::at_equilibrium(Params::default(), &Inputs::zeros()).unwrap();
    a.step(0.1, &q, &Inputs::zeros()).unwrap();
    let mut b = a.clone();
    b.retune(Params { rf: 8e6, ..Params::default() }).unwrap();
    assert_eq!(a.state(), b.state());
    a.step(0.1, &q, &Inputs::zeros()).unwrap();
    b.step(0.1, &q, &Inputs::zeros()).unwrap();
    assert!(rel_diff(a.state(), b.state()) > 1e-3);
}

/// fmpy steps to start + (k+1)·h from the previous point, so its step sizes wobble in the
/// last bits (a dozen distinct values over 10 s); each is built about once.
#[test]
fn fmpys_wobbling_step_sizes_reuse_their_discretizations() {
    let mut sim = Simulation::at_equilibrium(Params::default(), &Inputs::zeros()).unwrap();
    let (h, mut t, mut sizes, mut builds) = (0.0025, 0.0, Vec::new(), 0);
    for k in 0..4000 {
        let next = (k + 1) as f64 * h;
        let step = next - t;
        let newest = sim.exact.last().map(|(_, e)| Arc::as_ptr(e));
        sim.step(step, &road(t), &Inputs::zeros()).unwrap();
        builds += usize::from(sim.exact.last().map(|(_, e)| Arc::as_ptr(e)) != newest);
        if !sizes.contains(&step) {
            sizes.push(step);
        }
        t = next;
    }
    assert!(sizes.len() > CACHED_DISCRETIZATIONS, "{} distinct step sizes", sizes.len());
    assert!(builds <= sizes.len() + 2, "{builds} discretizations for {} step sizes", sizes.len());
}

/// A controller switching the valves every step pays two matrix exponentials in all; the
/// same RF set again costs nothing; a new RF or opening reuses what it saw before.
#[test]
fn switching_between_settings_reuses_their_discretizations() {
    let mut sim = Simulation::at_equilibrium(Params::default(), &Inputs::zeros()).unwrap();
    let mut builds = 0;
    let mut t = 0.0;
    for k in 0..200 {
        sim.set_valves(if k % 2 == 0 { [0.0, 1.0] } else { OPEN }).unwrap();
        let same_rf = Params { rf: sim.params().rf, ..sim.params().clone() };
        sim.retune(same_rf).unwrap();
        let newest = sim.exact.last().map(|(_, e)| Arc::as_ptr(e));
        sim.step(0.0025, &road(t), &Inputs::zeros()).unwrap();
        builds += usize::from(sim.exact.last().map(|(_, e)| Arc::as_ptr(e)) != newest);
        t += 0.0025;
    }
    assert_eq!(builds, 2);
    for rf in [2e6, 0.5e6, 2e6] {
        sim.retune(Params { rf, ..sim.params().clone() }).unwrap();
        sim.step(0.0025, &road(t), &Inputs::zeros()).unwrap();
    }
    assert_eq!(sim.exact.len(), 3, "RF 2e6 (valves open) was built once, then reused");
}

/// Closing a valve mid-run keeps the state and stiffens the side: the same road moves the
/// rear-right main chamber more (it no longer vents into the auxiliary chamber).
#[test]
fn a_closed_valve_keeps_the_state_and_raises_the_pressure_swing() {
    let mut open = Simulation::at_equilibrium(Params::default(), &Inputs::zeros()).unwrap();
    open.step(0.1, &road(0.0), &Inputs::zeros()).unwrap();
    let mut closed = open.clone();
    closed.set_valves([1.0, 0.0]).unwrap();
    assert_eq!(open.state(), closed.state());
    let swing = |sim: &mut Simulation| {
        let mut peak = 0.0f64;
        for k in 0..400 {
            sim.step(0.0025, &road(0.1 + k as f64 * 0.0025), &Inputs::zeros()).unwrap();
            peak = peak.max(sim.state()[crate::model::state_space::pressure_state(1)].abs());
        }
        peak
    };
    let (p_open, p_closed) = (swing(&mut open), swing(&mut closed));
    assert!(p_closed > 1.2 * p_open, "{p_closed} vs {p_open}");
}
