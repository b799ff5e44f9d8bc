//! Model Exchange through the C ABI with the host's own integrator: classical RK4 on
//! fmi2GetDerivatives equals the exact Co-Simulation step with first-order hold, valves change
//! in event mode, the directional derivatives of the derivatives are the state matrix, and the
//! event indicators are the nonlinear mode's contacts (constants in the linear mode).

mod common;

use vehicle_cargo::package::{EVENT_INDICATORS, GUID, STATES};
use xtask::host::{Callbacks, FmuType, Instance, Instantiation, Library, Status};
use xtask::model::{vr, INPUTS, OUTPUTS};

const NX: usize = STATES.len();
const NZ: usize = EVENT_INDICATORS;
/// Communication step of the Co-Simulation run, and RK4 sub-steps per step in Model Exchange.
const H: f64 = 1e-3;
const SUBSTEPS: usize = 10;
const ROAD_VELOCITIES: [&str; 4] = ["q1_vel", "q2_vel", "q3_vel", "q4_vel"];
const TYRE_DAMPING: [(&str, f64); 4] = [("Ctfl", 800.0), ("Ctfr", 900.0), ("Ctrl", 1500.0), ("Ctrr", 1600.0)];

fn library() -> Library {
    Library::load(common::cdylib()).unwrap_or_else(|error| panic!("{error}"))
}

fn instance<'l>(library: &'l Library, fmu_type: FmuType) -> Instance<'l> {
    let arguments =
        Instantiation { name: Some("me"), fmu_type, guid: GUID, callbacks: Callbacks::Complete, logging_on: true };
    Instance::instantiate_with(library, &arguments).unwrap_or_else(|rejected| panic!("{rejected}"))
}

/// The road at sample k (every H): piecewise linear between samples.
fn road(k: usize) -> [f64; 4] {
    let t = k as f64 * H;
    let wave = |a: f64, hz: f64, phase: f64| a * (2.0 * std::f64::consts::PI * hz * t + phase).sin();
    [wave(0.01, 1.3, 0.0) + 0.003, wave(0.008, 2.1, 1.0), wave(0.01, 3.7, -2.0), wave(0.006, 2.9, -1.0)]
}

fn slope(k: usize) -> [f64; 4] {
    let (a, b) = (road(k), road(k + 1));
    std::array::from_fn(|i| (b[i] - a[i]) / H)
}

/// Start values, initialization at equilibrium for road(0): the instance in event mode (ME) or
/// step complete (CS).
fn initialize(fmu: &mut Instance) {
    let (names, values): (Vec<u32>, Vec<f64>) = TYRE_DAMPING.iter().map(|&(n, v)| (vr(n), v)).unzip();
    assert_eq!(fmu.set_real(&names, &values), Status::Ok);
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &road(0)), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
}

fn outputs(fmu: &Instance) -> [f64; OUTPUTS.len()] {
    let mut y = [0.0; OUTPUTS.len()];
    assert_eq!(fmu.get_real(&OUTPUTS.map(vr), &mut y), Status::Ok);
    y
}

/// ẋ at time t of interval k, with the road and its velocity there.
fn derivatives(fmu: &mut Instance, k: usize, tau: f64, x: &[f64]) -> [f64; NX] {
    let (q0, r) = (road(k), slope(k));
    let q: [f64; 4] = std::array::from_fn(|i| q0[i] + tau * r[i]);
    assert_eq!(fmu.set_time(k as f64 * H + tau), Status::Ok);
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &q), Status::Ok);
    assert_eq!(fmu.set_real(&ROAD_VELOCITIES.map(vr), &r), Status::Ok);
    assert_eq!(fmu.set_continuous_states(x), Status::Ok, "{:#?}", fmu.log());
    let mut dx = [0.0; NX];
    assert_eq!(fmu.get_derivatives(&mut dx), Status::Ok);
    dx
}

/// One classical RK4 step of dt from τ within interval k.
fn rk4(fmu: &mut Instance, k: usize, tau: f64, dt: f64, x: &mut [f64; NX]) {
    let shifted = |x: &[f64; NX], d: &[f64; NX], f: f64| -> [f64; NX] { std::array::from_fn(|i| x[i] + f * d[i]) };
    let k1 = derivatives(fmu, k, tau, x);
    let k2 = derivatives(fmu, k, tau + dt / 2.0, &shifted(x, &k1, dt / 2.0));
    let k3 = derivatives(fmu, k, tau + dt / 2.0, &shifted(x, &k2, dt / 2.0));
    let k4 = derivatives(fmu, k, tau + dt, &shifted(x, &k3, dt));
    for i in 0..NX {
        x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

#[test]
fn rk4_on_the_derivatives_equals_the_exact_step_with_first_order_hold() {
    let library = library();
    let steps = 400;
    let mut cs = instance(&library, FmuType::CoSimulation);
    initialize(&mut cs);
    let mut expected = vec![outputs(&cs)];
    for k in 0..steps {
        assert_eq!(cs.set_real(&INPUTS.map(vr), &road(k)), Status::Ok);
        assert_eq!(cs.set_real_input_derivatives(&INPUTS.map(vr), &[1; 4], &slope(k)), Status::Ok);
        assert_eq!(cs.do_step(k as f64 * H, H), Status::Ok, "{:#?}", cs.log());
        expected.push(outputs(&cs));
    }
    let mut me = instance(&library, FmuType::ModelExchange);
    initialize(&mut me);
    assert_eq!(me.new_discrete_states().0, Status::Ok);
    assert_eq!(me.enter_continuous_time_mode(), Status::Ok);
    let mut x = [0.0; NX];
    assert_eq!(me.get_continuous_states(&mut x), Status::Ok);
    let mut actual = vec![outputs(&me)];
    for k in 0..steps {
        let dt = H / SUBSTEPS as f64;
        for s in 0..SUBSTEPS {
            rk4(&mut me, k, s as f64 * dt, dt, &mut x);
        }
        // The point at the end of interval k, with the road of that instant.
        derivatives(&mut me, k, H, &x);
        assert_eq!(me.completed_integrator_step(), (Status::Ok, false, false));
        actual.push(outputs(&me));
    }
    for (column, name) in OUTPUTS.iter().enumerate() {
        let peak = expected.iter().map(|row| row[column].abs()).fold(0.0, f64::max);
        let error = expected.iter().zip(&actual).map(|(e, a)| (e[column] - a[column]).abs()).fold(0.0, f64::max);
        assert!(peak > 1e-3, "{name} is not excited");
        assert!(error <= 1e-7 * peak, "{name}: RK4 differs from the exact step by {error:e} (peak {peak:e})");
    }
}

#[test]
fn valves_change_in_event_mode_and_move_the_pressure_rates() {
    let library = library();
    let mut me = instance(&library, FmuType::ModelExchange);
    initialize(&mut me);
    assert_eq!(me.enter_continuous_time_mode(), Status::Ok);
    let mut x = [0.0; NX];
    assert_eq!(me.get_continuous_states(&mut x), Status::Ok);
    let p2 = STATES.iter().position(|s| s.state == vr("p2_rl")).unwrap();
    let p1 = STATES.iter().position(|s| s.state == vr("p1_rl")).unwrap();
    x[p1] += 1e4;
    assert_eq!(me.set_continuous_states(&x), Status::Ok);
    let mut open = [0.0; NX];
    assert_eq!(me.get_derivatives(&mut open), Status::Ok);
    assert!(open[p2] > 0.0, "gas flows into the auxiliary chamber");
    assert_eq!(me.set_real(&[vr("valve_rl")], &[0.0]), Status::Error, "a valve in continuous time");
    let mut me = instance(&library, FmuType::ModelExchange);
    initialize(&mut me);
    assert_eq!(me.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(me.set_continuous_states(&x), Status::Ok);
    assert_eq!(me.enter_event_mode(), Status::Ok);
    assert_eq!(me.set_real(&[vr("valve_rl")], &[0.0]), Status::Ok, "{:#?}", me.log());
    assert_eq!(me.new_discrete_states().0, Status::Ok);
    assert_eq!(me.enter_continuous_time_mode(), Status::Ok);
    let mut closed = [0.0; NX];
    assert_eq!(me.get_derivatives(&mut closed), Status::Ok);
    assert_eq!(closed[p2], 0.0, "a closed orifice lets no gas through");
}

#[test]
fn directional_derivatives_of_the_derivatives_are_the_change_of_the_derivatives() {
    let library = library();
    let mut me = instance(&library, FmuType::ModelExchange);
    initialize(&mut me);
    assert_eq!(me.enter_continuous_time_mode(), Status::Ok);
    let mut x = [0.0; NX];
    assert_eq!(me.get_continuous_states(&mut x), Status::Ok);
    // The derivatives at x as set (its pressures converted as every moved state's are): a state
    // the linear mode ignores (a temperature) changes nothing, to the bit.
    assert_eq!(me.set_continuous_states(&x), Status::Ok);
    let mut before = [0.0; NX];
    assert_eq!(me.get_derivatives(&mut before), Status::Ok);
    let derivatives: Vec<u32> = STATES.iter().map(|s| s.derivative).collect();
    for (k, state) in STATES.iter().enumerate() {
        let mut column = [0.0; NX];
        let status = me.get_directional_derivative(&derivatives, &[state.state], &[state.nominal], &mut column);
        assert_eq!(status, Status::Ok, "{:#?}", me.log());
        let mut moved = x;
        moved[k] += state.nominal;
        assert_eq!(me.set_continuous_states(&moved), Status::Ok);
        let mut after = [0.0; NX];
        assert_eq!(me.get_derivatives(&mut after), Status::Ok);
        assert_eq!(me.set_continuous_states(&x), Status::Ok);
        // Rounding of the derivatives' sums: relative to the column's and the values' sizes.
        let scale = column.iter().chain(&after).fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..NX {
            let change = after[i] - before[i];
            let tol = 1e-8 * change.abs() + 1e-12 * scale;
            assert!((column[i] - change).abs() <= tol, "d{i}/dx{k}: {} vs {change}", column[i]);
        }
    }
}

/// Where an ME instance is before the call under test.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Setup {
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
}

impl Setup {
    const ALL: [Setup; 6] = [
        Setup::Instantiated,
        Setup::InitializationMode,
        Setup::EventMode,
        Setup::ContinuousTimeMode,
        Setup::Terminated,
        Setup::Error,
    ];

    fn enter(self, fmu: &mut Instance) {
        if self == Setup::Instantiated {
            return;
        }
        assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
        if self == Setup::InitializationMode {
            return;
        }
        assert_eq!(fmu.exit_initialization_mode(), Status::Ok);
        match self {
            Setup::Terminated => assert_eq!(fmu.terminate(), Status::Ok),
            Setup::ContinuousTimeMode => assert_eq!(fmu.enter_continuous_time_mode(), Status::Ok),
            Setup::Error => {
                assert_eq!(fmu.enter_continuous_time_mode(), Status::Ok);
                assert_eq!(fmu.set_continuous_states(&[f64::NAN; NX]), Status::Error);
            }
            _ => {}
        }
    }
}

/// Every Model Exchange call in every state, against the Modelica Reference FMUs' masks
/// (fmi2Functions.c), written out here independently of the FMU's own table.
/// The index among the continuous states of the state named `name`.
fn state_index(name: &str) -> usize {
    STATES.iter().position(|s| s.state == vr(name)).unwrap_or_else(|| panic!("{name} is no continuous state"))
}

/// Raises the upper cargo layer 0.2 m above its cushion in continuous-time mode of `model_type`
/// (1 linear, 2 nonlinear): the event indicators at rest and lifted, and the layer's
/// acceleration lifted.
fn indicators_at_rest_and_lifted(model_type: i32) -> ([f64; NZ], [f64; NZ], f64) {
    let library = library();
    let mut fmu = instance(&library, FmuType::ModelExchange);
    // The adaptive integrator (3) is the nonlinear mode's; ME integrates with the host's.
    assert_eq!(fmu.set_integer(&[vr("modelType"), vr("integrator")], &[model_type, 3]), Status::Ok);
    initialize(&mut fmu);
    assert_eq!(fmu.new_discrete_states().0, Status::Ok);
    assert_eq!(fmu.enter_continuous_time_mode(), Status::Ok);
    let (mut rest, mut lifted, mut x, mut dx) = ([f64::NAN; NZ], [f64::NAN; NZ], [0.0; NX], [0.0; NX]);
    assert_eq!(fmu.get_event_indicators(&mut rest), Status::Ok, "{:#?}", fmu.log());
    assert_eq!(fmu.get_continuous_states(&mut x), Status::Ok);
    x[state_index("cargo2_z")] += 0.2;
    assert_eq!(fmu.set_continuous_states(&x), Status::Ok);
    assert_eq!(fmu.get_event_indicators(&mut lifted), Status::Ok);
    assert_eq!(fmu.get_derivatives(&mut dx), Status::Ok);
    (rest, lifted, dx[state_index("cargo2_z_vel")])
}

#[test]
fn the_event_indicators_are_the_nonlinear_contacts_and_constants_in_the_linear_mode() {
    let (rest, lifted, acc) = indicators_at_rest_and_lifted(2);
    // At rest every contact carries about its static load (the road of road(0) barely tilts it).
    assert!(rest.iter().all(|&z| (z - 1.0).abs() < 0.1), "{rest:?}");
    // Lifted: the upper cushion's four corners open, the lower cushion, the tyres and the end
    // stops stay as they were, and the layer falls at exactly g (in the interface's convention,
    // upwards positive).
    assert!(lifted[8..12].iter().all(|&z| z < -1.0), "{lifted:?}");
    let others = |z: &[f64; NZ]| [&z[..8], &z[12..]].concat();
    assert_eq!(others(&lifted), others(&rest));
    assert!((acc + 9.81).abs() < 1e-9, "{acc}");
    // The linear model's contacts never open: the indicators stay 1 whatever the states.
    let (rest, lifted, acc) = indicators_at_rest_and_lifted(1);
    assert_eq!((rest, lifted), ([1.0; NZ], [1.0; NZ]));
    assert!(acc < -100.0, "the linear cushion pulls the layer back: {acc}");
}

/// A Model Exchange instance of the nonlinear mode, initialized, in continuous-time mode.
fn nonlinear_in_continuous_time(library: &Library) -> Instance<'_> {
    let mut fmu = instance(library, FmuType::ModelExchange);
    assert_eq!(fmu.set_integer(&[vr("modelType"), vr("integrator")], &[2, 3]), Status::Ok);
    initialize(&mut fmu);
    assert_eq!(fmu.new_discrete_states().0, Status::Ok);
    assert_eq!(fmu.enter_continuous_time_mode(), Status::Ok);
    fmu
}

/// The end stops' indicators (bump fl…rr, then rebound fl…rr, after the 12 contacts) are the
/// free travel left over the clearance: a front-left wheel raised 0.1 m into its 80 mm bump
/// stop crosses its indicator, and its stop pushes the body up; the chambers'
/// temperatures are states whose rates follow a compression.
#[test]
fn the_end_stops_are_event_indicators_and_the_temperatures_states_in_the_nonlinear_mode() {
    let library = library();
    let mut fmu = nonlinear_in_continuous_time(&library);
    let (mut rest, mut raised, mut x, mut dx) = ([f64::NAN; NZ], [f64::NAN; NZ], [0.0; NX], [0.0; NX]);
    assert_eq!(fmu.get_event_indicators(&mut rest), Status::Ok);
    assert!(rest[12..].iter().all(|&z| (z - 1.0).abs() < 0.01), "{rest:?}");
    assert_eq!(fmu.get_continuous_states(&mut x), Status::Ok);
    assert!((x[state_index("T1_rl")] - 293.0).abs() < 1e-9 && (x[state_index("T2_rr")] - 293.0).abs() < 1e-9);
    x[state_index("wheel_fl_z")] += 0.1;
    x[state_index("wheel_rl_z_vel")] = 0.5; // compressing the rear-left spring
    assert_eq!(fmu.set_continuous_states(&x), Status::Ok);
    assert_eq!(fmu.get_event_indicators(&mut raised), Status::Ok);
    // Its bump indicator crosses zero, its rebound indicator grows; the other corners' stay.
    assert!(raised[12] < 0.0 && raised[16] > rest[16], "{raised:?}");
    assert!((13..NZ).filter(|&i| i != 16).all(|i| raised[i] == rest[i]), "{raised:?} against {rest:?}");
    let mut force = [0.0];
    assert_eq!(fmu.get_real(&[vr("stop_force_fl")], &mut force), Status::Ok);
    assert!(force[0] > 1e3, "{force:?}");
    assert_eq!(fmu.get_derivatives(&mut dx), Status::Ok);
    // The compression heats the main chamber as an adiabat (at T0 the wall takes nothing, at
    // rest the orifice carries nothing): Ṫ1 = (γ − 1)·T0·ν·ḣ/V1(h) with the defaults.
    let heating = dx[state_index("T1_rl")];
    let mut h = [0.0];
    assert_eq!(fmu.get_real(&[vr("h_rl")], &mut h), Status::Ok);
    let adiabat = 0.4 * 293.0 * 0.01686 * 0.5 / (0.00292 - 0.01686 * h[0]);
    assert!((heating / adiabat - 1.0).abs() < 1e-9, "{heating} against {adiabat}");
    assert_eq!(dx[state_index("T1_rr")], 0.0);
}

#[test]
fn a_state_outside_the_gas_laws_is_discarded_in_the_nonlinear_mode_and_changes_nothing() {
    let library = library();
    let mut fmu = nonlinear_in_continuous_time(&library);
    let (mut before, mut after) = ([0.0; NX], [0.0; NX]);
    assert_eq!(fmu.get_continuous_states(&mut before), Status::Ok);
    let mut x = before;
    x[state_index("p1_rl")] = -1.0;
    // Outside the model's domain, not an error: the instance goes on (xtask/tests/recoverable.rs).
    assert_eq!(fmu.set_continuous_states(&x), Status::Discard);
    assert!(fmu.log().iter().any(|r| r.message.contains("pressure is not positive")), "{:#?}", fmu.log());
    assert_eq!(fmu.get_continuous_states(&mut after), Status::Ok);
    assert_eq!(after, before);
    assert_eq!(fmu.set_continuous_states(&before), Status::Ok);
}

#[test]
fn every_model_exchange_call_in_every_state_errs_exactly_where_the_reference_fmus_do() {
    use Setup::*;
    type Call = fn(&mut Instance) -> Status;
    let running: &[Setup] = &[EventMode, ContinuousTimeMode];
    let after_instantiation: &[Setup] = &[InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error];
    let calls: [(&str, Call, &[Setup]); 17] = [
        ("fmi2GetReal", |f| f.get_real(&[vr("floor_acc_z")], &mut [0.0]), after_instantiation),
        (
            "fmi2SetReal(q1)",
            |f| f.set_real(&[vr("q1")], &[0.01]),
            &[Instantiated, InitializationMode, EventMode, ContinuousTimeMode],
        ),
        (
            "fmi2SetReal(valve_rl)",
            |f| f.set_real(&[vr("valve_rl")], &[0.0]),
            &[Instantiated, InitializationMode, EventMode],
        ),
        ("fmi2SetReal(RF)", |f| f.set_real(&[vr("RF")], &[1e6]), &[Instantiated, InitializationMode, EventMode]),
        ("fmi2EnterEventMode", |f| f.enter_event_mode(), running),
        ("fmi2NewDiscreteStates", |f| f.new_discrete_states().0, &[EventMode]),
        ("fmi2EnterContinuousTimeMode", |f| f.enter_continuous_time_mode(), &[EventMode]),
        ("fmi2CompletedIntegratorStep", |f| f.completed_integrator_step().0, &[ContinuousTimeMode]),
        ("fmi2SetTime", |f| f.set_time(0.5), running),
        ("fmi2SetContinuousStates", |f| f.set_continuous_states(&[0.0; NX]), &[ContinuousTimeMode]),
        ("fmi2GetContinuousStates", |f| f.get_continuous_states(&mut [0.0; NX]), after_instantiation),
        (
            "fmi2GetDerivatives",
            |f| f.get_derivatives(&mut [0.0; NX]),
            &[EventMode, ContinuousTimeMode, Terminated, Error],
        ),
        (
            "fmi2GetNominalsOfContinuousStates",
            |f| f.get_nominals(&mut [0.0; NX]),
            &[Instantiated, EventMode, ContinuousTimeMode, Terminated, Error],
        ),
        ("fmi2GetEventIndicators", |f| f.get_event_indicators(&mut [0.0; NZ]), after_instantiation),
        ("fmi2Terminate", |f| f.terminate(), running),
        ("fmi2DoStep", |f| f.do_step(0.0, H), &[]),
        ("fmi2SetRealInputDerivatives", |f| f.set_real_input_derivatives(&[vr("q1")], &[1], &[0.1]), &[]),
    ];
    let library = library();
    let mut mismatches = Vec::new();
    for setup in Setup::ALL {
        for &(name, call, allowed) in &calls {
            let mut fmu = instance(&library, FmuType::ModelExchange);
            setup.enter(&mut fmu);
            let status = call(&mut fmu);
            let expected = if allowed.contains(&setup) { Status::Ok } else { Status::Error };
            if status != expected {
                mismatches.push(format!("{name} in {setup:?}: {status:?}, expected {expected:?}"));
            }
        }
    }
    assert!(mismatches.is_empty(), "{mismatches:#?}");
}
