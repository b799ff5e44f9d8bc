use super::*;
use crate::model::params::{Integrator, Params};
use crate::model::state_space::{pressure_state, PRESSURE_UNIT};

/// The monitor's news at the current point, with the code it checks there.
fn news(monitor: &mut Monitor, sim: &Simulation, q: &Inputs, q_rate: &Inputs) -> Vec<String> {
    let code = monitor.code(sim, q, q_rate);
    monitor.news(code, sim, q, q_rate)
}

fn linear() -> Simulation {
    Simulation::at_equilibrium(Params::default(), &Inputs::zeros()).unwrap()
}

fn nonlinear() -> Simulation {
    let p = Params { model_type: ModelType::Nonlinear, integrator: Integrator::Adaptive, ..Params::default() };
    Simulation::at_equilibrium(p, &Inputs::zeros()).unwrap()
}

/// `sim` with state value i moved to v.
fn moved(mut sim: Simulation, moves: &[(usize, f64)]) -> Simulation {
    let mut x = sim.state().clone();
    for &(i, v) in moves {
        x[i] = v;
    }
    sim.set_state(x.as_slice()).unwrap();
    sim
}

fn code(sim: &Simulation, q: &Inputs) -> u32 {
    Monitor::new(sim).code(sim, q, &Inputs::zeros())
}

#[test]
fn at_rest_both_modes_hold() {
    for sim in [linear(), nonlinear()] {
        assert_eq!(code(&sim, &Inputs::zeros()), 0);
    }
}

/// The upper layer raised by more than its cushion's static compression (5.9 mm) lifts it off;
/// by less it does not.
#[test]
fn a_raised_layer_lifts_its_cushion_off() {
    let statics = crate::model::sensors::static_cushion_compressions(&Params::default());
    let sim = moved(linear(), &[(dof::CARGO2_Z, 0.99 * statics[1])]);
    assert_eq!(code(&sim, &Inputs::zeros()), 0);
    let sim = moved(linear(), &[(dof::CARGO2_Z, 1.01 * statics[1])]);
    assert_eq!(code(&sim, &Inputs::zeros()), Condition::CushionLiftOff.bit());
    let news = news(&mut Monitor::new(&sim), &sim, &Inputs::zeros(), &Inputs::zeros());
    assert!(news.len() == 1 && news[0].contains("cushion2_margin = -0.06 mm"), "{news:?}");
}

/// A road falling away under the front-left wheel by more than its static tyre deflection
/// unloads that tyre: the message names it and its (negative) total load.
#[test]
fn a_road_falling_away_unloads_the_tyre() {
    let sim = linear();
    let deflection = sim.static_wheel_loads().unwrap()[0] / Params::default().ktfl;
    let q = Inputs::new(-1.01 * deflection, 0.0, 0.0, 0.0);
    assert_eq!(code(&sim, &Inputs::new(-0.99 * deflection, 0.0, 0.0, 0.0)), 0);
    assert_eq!(code(&sim, &q), Condition::TyreLiftOff.bit());
    let news = news(&mut Monitor::new(&sim), &sim, &q, &Inputs::zeros());
    assert!(news[0].contains("wheel_load_fl + static_wheel_load_fl = -"), "{news:?}");
}

#[test]
fn large_angles_are_out_of_range_in_both_modes() {
    for sim in [linear(), nonlinear()] {
        let sim = moved(sim, &[(dof::BODY_ROLL, -0.099)]);
        assert_eq!(code(&sim, &Inputs::zeros()) & Condition::LargeAngle.bit(), 0);
        let sim = moved(sim, &[(dof::BODY_ROLL, -0.101)]);
        assert_ne!(code(&sim, &Inputs::zeros()) & Condition::LargeAngle.bit(), 0);
        let news = news(&mut Monitor::new(&sim), &sim, &Inputs::zeros(), &Inputs::zeros());
        assert!(news.iter().any(|n| n.contains("body_roll = -0.101 rad")), "{news:?}");
    }
}

/// A rear wheel pushed up (with the road under it, so that the tyre keeps its load) past the
/// bump clearance of 70 mm, or pulled down past the rebound clearance, is on a stop the linear
/// model does not have; within the clearances it is not.
#[test]
fn a_corner_past_its_clearance_reaches_an_end_stop() {
    let at = |h: f64| (moved(linear(), &[(dof::WHEEL_RL, h)]), Inputs::new(0.0, 0.0, h, 0.0));
    for h in [0.069, -0.069] {
        let (sim, q) = at(h);
        assert_eq!(code(&sim, &q), 0, "h_rl = {h}");
    }
    for (h, side) in [(0.071, "bump clearance of 70 mm"), (-0.071, "rebound clearance of 70 mm")] {
        let (sim, q) = at(h);
        assert_eq!(code(&sim, &q), Condition::EndStop.bit(), "h_rl = {h}");
        let news = news(&mut Monitor::new(&sim), &sim, &q, &Inputs::zeros());
        let value = format!("h_rl = {:+.1} mm, past its {side}", 1e3 * h);
        assert!(news.len() == 1 && news[0].contains(&value), "{value}: {news:?}");
    }
}

/// The nonlinear mode holds its own lift-offs, pressures and end stops (here the rear-right
/// corner 20 mm into its bump stop): only angles are out of its range.
#[test]
fn the_nonlinear_mode_holds_lift_off_and_pressure() {
    let deflection = nonlinear().static_wheel_loads().unwrap()[0] / Params::default().ktfl;
    let sim = moved(nonlinear(), &[(dof::CARGO2_Z, 0.01), (pressure_state(0), 0.3 * 0.57), (dof::WHEEL_RR, 0.09)]);
    assert_eq!(code(&sim, &Inputs::new(-2.0 * deflection, 0.0, 0.0, 0.09)), 0);
}

#[test]
fn pressures_far_from_p10_are_out_of_range() {
    let p10 = Params::default().p10;
    let at = |share: f64| moved(linear(), &[(pressure_state(1) + 1, share * p10 / PRESSURE_UNIT)]);
    assert_eq!(code(&at(0.199), &Inputs::zeros()), 0);
    assert_eq!(code(&at(-0.201), &Inputs::zeros()), Condition::PressureFar.bit());
    let leaf = Params { rear_suspension: Suspension::Leaf, ..Params::default() };
    let sim = Simulation::at_equilibrium(leaf, &Inputs::zeros()).unwrap();
    assert_eq!(code(&sim, &Inputs::zeros()), 0, "leaf springs have no chambers");
}

/// Several failing conditions add their bits; each is described once per run.
#[test]
fn each_condition_is_reported_once() {
    let sim = moved(linear(), &[(dof::CARGO1_PITCH, 0.2)]);
    let mut monitor = Monitor::new(&sim);
    let expected = Condition::LargeAngle.bit() | Condition::CushionLiftOff.bit();
    assert_eq!(monitor.code(&sim, &Inputs::zeros(), &Inputs::zeros()), expected);
    assert_eq!(Condition::of(expected).collect::<Vec<_>>(), [Condition::CushionLiftOff, Condition::LargeAngle]);
    assert_eq!(news(&mut monitor, &sim, &Inputs::zeros(), &Inputs::zeros()).len(), 2);
    assert!(news(&mut monitor, &sim, &Inputs::zeros(), &Inputs::zeros()).is_empty());
    let sim = moved(sim, &[(pressure_state(0), 0.5)]);
    let news = news(&mut monitor, &sim, &Inputs::zeros(), &Inputs::zeros());
    assert!(news.len() == 1 && news[0].contains("p1_rl = 1070 kPa"), "{news:?}");
}

/// The monitor's compressions (the nonzero taps of each geometry row) are the outputs' h_* to
/// rounding, in a state that moves every displacement.
#[test]
fn the_checked_compressions_are_the_outputs() {
    let sim = linear();
    let mut x = sim.state().clone();
    for i in 0..dof::N {
        x[i] = 1e-3 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 };
    }
    let mut sim = sim;
    sim.set_state(x.as_slice()).unwrap();
    let monitor = Monitor::new(&sim);
    let taps = &monitor.linear.as_ref().unwrap().compressions;
    let outputs = sim.compressions();
    for w in 0..4 {
        let checked = taps[w].apply(mechanical(x.as_slice()).0);
        assert!(
            (checked - outputs[w]).abs() <= 4.0 * f64::EPSILON * outputs[w].abs(),
            "corner {w}: {checked} vs {}",
            outputs[w]
        );
    }
}
