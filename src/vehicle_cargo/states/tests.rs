//! The Model Exchange states against the simulation: ModelStructure's dependencies are the
//! model's structure, derivatives are the rates a step takes, states round-trip.

use super::*;
use crate::fmi::{Causality, Model, Values, Variable};
use crate::model::{Integrator, ModelType, Params, Suspension};
use crate::vehicle_cargo::variables::VARIABLES;
use crate::vehicle_cargo::{Drive, ROAD_VELOCITIES};

/// A run with every damping and both suspensions' parameters generic, away from equilibrium.
fn run(rear: Suspension) -> VehicleCargo {
    run_in(Params { rear_suspension: rear, ..Params::default() })
}

fn run_in(params: Params) -> VehicleCargo {
    run_on(params, 1.0)
}

/// `run_in` with the road offsets and rates times `sign` (−1: the springs extend instead).
fn run_on(params: Params, sign: f64) -> VehicleCargo {
    let params = Params { ctfl: 1e3, ctfr: 2e3, ctrl: 3e3, ctrr: 4e3, ..params };
    let mut run = VehicleCargo {
        drive: Drive::default(),
        stage: Stage::Configuring { params: Box::new(params), equilibrium: None },
    };
    run.start().unwrap();
    for (k, &vr) in [vr::Q1, vr::Q2, vr::Q3, vr::Q4].iter().chain(&ROAD_VELOCITIES).enumerate() {
        run.set_real(vr, sign * 0.01 * (k as f64 + 1.0)).unwrap();
    }
    run.do_step(0.05).unwrap();
    run
}

/// The nonlinear mode where everything it adds is active: the end stops engaged (clearances of
/// 1 mm, which the run's road offsets pass), the chambers exchanging heat, and the orifice's
/// flow (whose upwind temperature is the chamber it leaves) from the main chamber to the
/// auxiliary one (`sign` 1: compressed) or back (−1).
fn nonlinear_run(sign: f64) -> VehicleCargo {
    let stops = 0.001;
    run_on(
        Params {
            model_type: ModelType::Nonlinear,
            integrator: Integrator::Adaptive,
            bump_clearance_front: stops,
            bump_clearance_rear: stops,
            rebound_clearance_front: stops,
            rebound_clearance_rear: stops,
            ..Params::default()
        },
        sign,
    )
}

/// The knowns an unknown's J row is not zero for, by name, for either suspension and either
/// mode (ModelStructure holds for every configuration, so it is the union).
fn structure(unknown: u32, runs: &mut [VehicleCargo]) -> Vec<&'static str> {
    let knowns: Vec<u32> = VARIABLES
        .iter()
        .filter(|v| (v.causality == Causality::Input && !v.name.starts_with("valve")) || v.state)
        .map(|v| v.vr)
        .collect();
    let mut names: Vec<&str> = knowns
        .iter()
        .filter(|&&k| {
            runs.iter_mut().any(|run| run.directional_derivative(&[unknown], &[k], &[1.0]).unwrap()[0] != 0.0)
        })
        .map(|&k| VARIABLES[k as usize].name)
        .collect();
    names.sort_unstable();
    names
}

/// ModelStructure's dependencies (from the XML's annotations) are exactly what the model depends
/// on in some configuration, for every output and derivative. On a mismatch the message is the
/// annotation.
#[test]
fn declared_dependencies_are_the_models_structure() {
    let mut wrong = Vec::new();
    let mut runs = [run(Suspension::Air), run(Suspension::Leaf), nonlinear_run(1.0), nonlinear_run(-1.0)];
    // out_of_range is piecewise constant: its Jacobian row is zero wherever it exists, while it
    // depends on what its conditions read (the XML lists that); no Jacobian can check it.
    let checked = |v: &&Variable| v.vr != vr::OUT_OF_RANGE;
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output || STATES.iter().any(|s| s.derivative == v.vr))
        .filter(checked)
    {
        let mut declared: Vec<&str> = v.dependencies.iter().map(|&d| VARIABLES[d as usize].name).collect();
        declared.sort_unstable();
        let actual = structure(v.vr, &mut runs);
        if declared != actual {
            wrong.push(format!(
                "{}\t<Annotations><Tool name=\"directDependencies\"><Knowns names=\"{}\"/></Tool></Annotations>",
                v.name,
                actual.join(" ")
            ));
        }
    }
    assert!(wrong.is_empty(), "declared dependencies differ from the model's:\n{}", wrong.join("\n"));
}

/// A state set is the state read back; the derivatives are the rates a step takes (the exact
/// step's, and the nonlinear mode's, whose temperatures are states of their own).
#[test]
fn states_round_trip_and_derivatives_are_the_step_rates() {
    let nonlinear = Params { model_type: ModelType::Nonlinear, integrator: Integrator::Adaptive, ..Params::default() };
    for params in [Params::default(), Params { rear_suspension: Suspension::Leaf, ..Params::default() }, nonlinear] {
        let (rear, linear) = (params.rear_suspension, params.model_type == ModelType::Linear);
        let mut r = run_in(params);
        let mut x = [0.0; STATE_COUNT];
        r.continuous_states(&mut x).unwrap();
        let moved: Vec<f64> =
            x.iter().enumerate().map(|(k, v)| v + 1e-4 * (k as f64).cos() * STATES[k].nominal).collect();
        r.set_continuous_states(&moved).unwrap();
        let mut back = [0.0; STATE_COUNT];
        r.continuous_states(&mut back).unwrap();
        for (k, (a, b)) in moved.iter().zip(back).enumerate() {
            let leaf_pressure = rear == Suspension::Leaf && matches!(SLOTS[k], Slot::Pressure(_));
            let no_temperature = (linear || rear == Suspension::Leaf) && matches!(SLOTS[k], Slot::Temperature(_));
            let expected = if leaf_pressure || no_temperature { x[k] } else { *a };
            assert!((expected - b).abs() <= 1e-9 * expected.abs().max(1.0), "{rear:?} state {k}: {expected} vs {b}");
        }
        let mut dx = [0.0; STATE_COUNT];
        r.derivatives(&mut dx).unwrap();
        let h = 1e-7;
        r.do_step(h).unwrap();
        let (mut after, mut dx_after) = ([0.0; STATE_COUNT], [0.0; STATE_COUNT]);
        r.continuous_states(&mut after).unwrap();
        r.derivatives(&mut dx_after).unwrap();
        for k in 0..STATE_COUNT {
            // The trapezoid's rate: second order in h.
            let (rate, mean) = ((after[k] - back[k]) / h, 0.5 * (dx[k] + dx_after[k]));
            let tol = 1e-6 * mean.abs() + 1e-6 * STATES[k].nominal;
            let name = VARIABLES[STATES[k].state as usize].name;
            assert!((rate - mean).abs() <= tol, "{rear:?} {name}: step rate {rate} vs derivative {mean}");
        }
    }
}

/// A derivative's directional derivative along a state is the change of the derivatives when
/// that state moves (the model is linear).
#[test]
fn directional_derivatives_along_states_are_exact() {
    let mut r = run(Suspension::Air);
    let mut x = [0.0; STATE_COUNT];
    r.continuous_states(&mut x).unwrap();
    let mut before = [0.0; STATE_COUNT];
    r.derivatives(&mut before).unwrap();
    let derivatives: Vec<u32> = STATES.iter().map(|s| s.derivative).collect();
    for k in [0, 7, 20, 30, 35] {
        let dv = STATES[k].nominal;
        let j = r.directional_derivative(&derivatives, &[STATES[k].state], &[dv]).unwrap();
        let mut moved = x;
        moved[k] += dv;
        r.set_continuous_states(&moved).unwrap();
        let mut after = [0.0; STATE_COUNT];
        r.derivatives(&mut after).unwrap();
        r.set_continuous_states(&x).unwrap();
        for (i, &ji) in j.iter().enumerate() {
            let diff = after[i] - before[i];
            let tol = 1e-8 * diff.abs() + 1e-12 * (before[i].abs() + after[i].abs()) + 1e-300;
            assert!((ji - diff).abs() <= tol, "d{i}/dx{k}: {ji} vs {diff}");
        }
    }
}

/// Before the run the model answers with its equilibrium: at rest, for level road inputs.
#[test]
fn before_the_run_the_states_are_the_equilibrium_at_rest() {
    let mut m = VehicleCargo::new();
    let mut dx = [1.0; STATE_COUNT];
    m.derivatives(&mut dx).unwrap();
    assert!(dx.iter().all(|&d| d.abs() < 1e-9), "{dx:?}");
    assert!(m.set_continuous_states(&[0.0; STATE_COUNT]).is_err());
}
