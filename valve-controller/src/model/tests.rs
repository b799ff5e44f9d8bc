//! ValveController's glue: start values, outputs that follow the inputs at once, refused steps,
//! serialized states that continue identically, and states it cannot be in.

use super::*;
use fmi2::{Causality, ValueType};
use std::f64::consts::PI;

#[test]
fn start_values_of_the_xml_are_the_defaults() {
    let mut m = ValveController::new();
    for v in VARIABLES.iter().filter(|v| v.start.is_some()) {
        let actual = match v.value_type {
            ValueType::Real => m.get_real(v.vr).unwrap(),
            _ => m.get_integer(v.vr).unwrap() as f64,
        };
        assert_eq!(actual, v.start.unwrap(), "{}", v.name);
    }
    assert_eq!(Params::default().strategy, Strategy::Skyhook);
    assert_eq!(VARIABLES[vr::STRATEGY as usize].start, Some(ValveStrategy::Skyhook as i32 as f64));
}

#[test]
fn every_item_means_a_strategy_and_back() {
    for item in ValveStrategy::ITEMS {
        assert_eq!(strategy_item(strategy(item)), item);
        let mut m = ValveController::new();
        m.set_integer(vr::STRATEGY, item as i32).unwrap();
        assert_eq!(m.get_integer(vr::STRATEGY).unwrap(), item as i32);
    }
    assert_eq!(
        ValveStrategy::ITEMS.map(|i| i.name()),
        ["passiveOpen", "passiveClosed", "skyhook", "stateSwitched", "frequencySelective"]
    );
}

/// Sets one side's sensors.
fn set(m: &mut ValveController, side: usize, s: Sensors) {
    for (&vr, value) in INPUTS[side].iter().zip([s.h, s.h_vel, s.body_z_vel]) {
        m.set_real(vr, value).unwrap();
    }
}

#[test]
fn an_output_follows_a_new_input_at_once_on_its_own_side_only() {
    let mut m = ValveController::new();
    m.set_real(vr::MIN_DWELL_TIME, 0.0).unwrap();
    let up = Sensors { h: 0.0, h_vel: 0.1, body_z_vel: 0.2 };
    let down = Sensors { body_z_vel: -0.2, ..up };
    // Configuring: from the start state.
    set(&mut m, 0, down);
    assert_eq!((m.get_real(vr::VALVE_RL).unwrap(), m.get_real(vr::VALVE_RR).unwrap()), (0.0, 1.0));
    set(&mut m, 0, up);
    assert_eq!(m.get_real(vr::VALVE_RL).unwrap(), 1.0);
    // Running: between steps, with no step in between.
    m.start().unwrap();
    let mut c = m;
    c.do_step(0.01).unwrap();
    set(&mut c, 1, down);
    assert_eq!((c.get_real(vr::VALVE_RL).unwrap(), c.get_real(vr::VALVE_RR).unwrap()), (1.0, 0.0));
    set(&mut c, 1, up);
    assert_eq!(c.get_real(vr::VALVE_RR).unwrap(), 1.0);
    // What was read is what the step commits.
    set(&mut c, 1, down);
    c.do_step(0.01).unwrap();
    assert_eq!(c.sides[1].valve, Valve::Closed);
    assert_eq!(c.sides[0].valve, Valve::Open);
}

/// A run of `strategy` on sines with different frequencies on each side; every output and
/// local read at every point, and the serialized state after every step.
fn run(strategy: Strategy, steps: &[f64]) -> (ValveController, Vec<Vec<f64>>) {
    let mut c = ValveController::new();
    c.set_integer(vr::STRATEGY, strategy_item(strategy) as i32).unwrap();
    c.start().unwrap();
    let mut t = 0.0;
    let mut rows = Vec::new();
    for &dt in steps {
        drive(&mut c, t);
        rows.push(read(&mut c));
        c.do_step(dt).unwrap();
        t += dt;
    }
    (c, rows)
}

fn drive(c: &mut ValveController, t: f64) {
    for (side, hz) in [(0, 1.1), (1, 2.9)] {
        let w = 2.0 * PI * hz;
        let s = Sensors {
            h: 0.01 * (w * t).sin(),
            h_vel: 0.01 * w * (w * t).cos(),
            body_z_vel: 0.05 * (w * t + 1.0).sin(),
        };
        set(c, side, s);
    }
}

fn read(c: &mut ValveController) -> Vec<f64> {
    let values: Vec<f64> = [VALVES, FREQUENCIES].concat().iter().map(|&vr| c.get_real(vr).unwrap()).collect();
    assert!(values[..2].iter().all(|&v| v == 0.0 || v == 1.0), "{values:?}");
    assert!(values.iter().all(|v| v.is_finite()));
    values
}

fn bytes(c: &ValveController) -> Vec<u8> {
    let mut w = Writer::default();
    c.serialize(&mut w, true);
    w.0
}

fn restored(bytes: &[u8]) -> ModelResult<ValveController> {
    let mut r = Reader::new(bytes);
    let c = ValveController::deserialize(&mut r, true)?;
    r.finish()?;
    Ok(c)
}

const STRATEGIES: [Strategy; 5] = [
    Strategy::PassiveOpen,
    Strategy::PassiveClosed,
    Strategy::Skyhook,
    Strategy::StateSwitched,
    Strategy::FrequencySelective,
];

#[test]
fn a_serialized_state_continues_identically() {
    for strategy in STRATEGIES {
        let steps: Vec<f64> = (0..800).map(|k| [0.0025, 0.001, 0.004][k % 3]).collect();
        let (mut a, _) = run(strategy, &steps);
        let mut b = restored(&bytes(&a)).unwrap();
        let mut t: f64 = steps.iter().sum();
        let mut switched = 0;
        for k in 0..800 {
            drive(&mut a, t);
            drive(&mut b, t);
            let (ra, rb) = (read(&mut a), read(&mut b));
            assert_eq!(ra, rb, "{strategy:?} step {k}");
            let before = a.sides[0].valve;
            a.do_step(0.002).unwrap();
            b.do_step(0.002).unwrap();
            switched += (a.sides[0].valve != before) as usize;
            t += 0.002;
        }
        assert_eq!(bytes(&a), bytes(&b));
        if matches!(strategy, Strategy::Skyhook | Strategy::StateSwitched) {
            assert!(switched > 0, "{strategy:?} never switched");
        }
    }
}

#[test]
fn every_state_a_run_reaches_is_restorable() {
    for strategy in STRATEGIES {
        let mut c = ValveController::new();
        c.set_integer(vr::STRATEGY, strategy_item(strategy) as i32).unwrap();
        c.set_real(vr::FREQUENCY_WINDOW, 0.6).unwrap();
        c.start().unwrap();
        let mut t = 0.0;
        for k in 0..3000 {
            // Steps from a nanosecond to the window's length (and past it, where allowed).
            let dt = [1e-9, 0.0007, 0.0025, 0.013, 0.1, 0.6, 3.0][k % 7];
            drive(&mut c, t);
            if c.do_step(dt).is_err() {
                assert_eq!(strategy, Strategy::FrequencySelective);
                assert!(dt > 0.147, "a step of {dt} s refused");
                continue;
            }
            t += dt;
            let mut copy = restored(&bytes(&c)).unwrap_or_else(|e| panic!("{strategy:?} step {k}: {e}"));
            assert_eq!(read(&mut copy), read(&mut c));
        }
    }
}

#[test]
fn a_step_the_frequency_law_cannot_sample_is_refused_and_changes_nothing() {
    let (mut c, _) = run(Strategy::FrequencySelective, &[0.0025; 400]);
    let before = bytes(&c);
    let message = c.do_step(0.2).unwrap_err();
    assert!(message.message.contains("take steps of at most 0.14705882352941177 s"), "{message}");
    assert_eq!(bytes(&c), before);
    c.do_step(0.1).unwrap();
}

#[test]
fn initialization_refuses_a_window_shorter_than_a_crossover_period() {
    let mut m = ValveController::new();
    m.set_integer(vr::STRATEGY, ValveStrategy::FrequencySelective as i32).unwrap();
    m.set_real(vr::FREQUENCY_WINDOW, 0.5).unwrap();
    let message = m.start().err().unwrap();
    assert!(message.contains("parameter frequency_window"), "{message}");
    m.set_real(vr::FREQUENCY_WINDOW, 1.0 / 1.7).unwrap();
    m.start().unwrap();
}

/// Before initialization any values in range may be set, consistent or not (the frequency
/// fuzzer found a configuration with a 10 ms window saved with fmi2GetFMUstate and refused by
/// fmi2DeSerializeFMUstate): a configuration restores whatever its consistency, a run only
/// with consistent parameters.
#[test]
fn an_inconsistent_configuration_restores_and_is_refused_when_it_starts() {
    let mut m = ValveController::new();
    m.set_integer(vr::STRATEGY, ValveStrategy::FrequencySelective as i32).unwrap();
    m.set_real(vr::FREQUENCY_WINDOW, 0.01).unwrap();
    let mut w = Writer::default();
    m.serialize(&mut w, false);
    let mut r = Reader::new(&w.0);
    let mut restored = ValveController::deserialize(&mut r, false).expect("a configuration the FMU can be in");
    r.finish().unwrap();
    assert!(restored.start().err().unwrap().contains("parameter frequency_window = 0.01 s"));
    let (mut running, _) = run(Strategy::FrequencySelective, &[0.0025; 10]);
    running.params.frequency_window = 0.01;
    assert!(restored_run_refused(&bytes(&running)).contains("the state's parameters: parameter frequency_window"));
}

fn restored_run_refused(bytes: &[u8]) -> String {
    restored(bytes).err().expect("an inconsistent run was restored")
}

#[test]
fn no_derivatives_of_inputs_or_outputs() {
    let mut c = ValveController::new();
    c.start().unwrap();
    assert!(c.set_input_derivative(vr::H_RL, 1.0).unwrap_err().contains("canInterpolateInputs = false"));
    assert!(c.output_derivative(vr::VALVE_RL).unwrap_err().contains("maxOutputDerivativeOrder = 0"));
    assert_eq!(c.directional_derivative(&[vr::VALVE_RL, vr::FREQ_RR], &[vr::H_RL], &[1.0]).unwrap(), [0.0, 0.0]);
}

#[test]
fn the_outputs_declare_their_own_sides_inputs() {
    for (side, &valve) in VALVES.iter().enumerate() {
        let v = &VARIABLES[valve as usize];
        assert_eq!(v.causality, Causality::Output);
        assert_eq!(v.dependencies, INPUTS[side]);
        assert_eq!((v.min, v.max), (Some(0.0), Some(1.0)));
    }
}

#[test]
fn states_the_fmu_cannot_be_in_are_refused() {
    let (good, _) = run(Strategy::FrequencySelective, &[0.0025; 1000]);
    assert!(restored(&bytes(&good)).is_ok());
    let mut hostile: Vec<(&str, Vec<u8>)> = Vec::new();
    let mut with = |what, change: &dyn Fn(&mut ValveController)| {
        let mut c = good.clone();
        change(&mut c);
        hostile.push((what, bytes(&c)));
    };
    with("a window shorter than a crossover period", &|c| c.params.frequency_window = 0.1);
    with("a dead band beyond its range", &|c| c.params.velocity_dead_band = 11.0);
    with("a NaN parameter", &|c| c.params.min_dwell_time = f64::NAN);
    with("an input beyond its range", &|c| c.sensors[1].h = 11.0);
    with("an infinite input", &|c| c.sensors[0].body_z_vel = f64::INFINITY);
    with("a sample beyond the input's range", &|c| c.sides[0].estimator.last = Some((0.001, -20.0)));
    with("a dwell beyond min_dwell_time", &|c| c.sides[1].held = 1.0);
    with("a crossing older than the window", &|c| c.sides[0].estimator.crossings[0] = 2.5);
    with("a NaN crossing", &|c| c.sides[1].estimator.crossings[1] = f64::NAN);
    for (what, blob) in hostile {
        let message = restored(&blob).err().unwrap_or_else(|| panic!("{what}: accepted"));
        assert!(message.starts_with("the state"), "{what}: {message}");
    }
    // Codes no writer produces.
    let blob = bytes(&good);
    let configuration = {
        let mut w = Writer::default();
        write_configuration(&good.params, &good.sensors, &mut w);
        w.0.len()
    };
    for (what, at, value) in [
        ("strategy 6", configuration - 4 - 6 * 8 - 1, 6u8),
        ("strategy 0", configuration - 4 - 6 * 8 - 1, 0),
        ("valve 2", configuration, 2),
        ("half-wave 3", configuration + 9, 3),
        ("last-sample flag 7", configuration + 10, 7),
    ] {
        let mut bad = blob.clone();
        bad[at] = value;
        assert!(restored(&bad).is_err(), "{what}: accepted");
    }
    for cut in 0..blob.len() {
        assert!(restored(&blob[..cut]).is_err(), "cut at {cut}");
    }
}

/// Each Real parameter of the XML has a field of its own, whose default is its start value.
#[test]
fn every_real_parameter_has_its_own_field_with_the_start_value() {
    let mut params = Params::default();
    for (k, &(vr, name, start)) in REAL_PARAMETERS.iter().enumerate() {
        let field = real_parameter(&mut params, vr).unwrap_or_else(|| panic!("{name} has no field"));
        assert_eq!(*field, start, "{name}");
        *field = 1000.0 + k as f64;
    }
    for (k, &(vr, name, _)) in REAL_PARAMETERS.iter().enumerate() {
        assert_eq!(*real_parameter(&mut params, vr).unwrap(), 1000.0 + k as f64, "{name} shares a field");
    }
}
