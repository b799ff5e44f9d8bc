//! Recoverable failures through the real shared library, both standards: in Model Exchange a
//! state outside the nonlinear mode's gas laws answers Discard, names the continuous state and
//! the cause, and changes nothing (the solver's next, valid state is evaluated as if the
//! discarded one had never been tried); in Co-Simulation a step that would leave them answers
//! Discard with the state as before the step (FMI 2.0: stepFailed, its status queries, a retry
//! from a saved state; FMI 3.0: Step Mode and lastSuccessfulTime, a shorter step at once); and
//! the nonlinear mode's directional derivatives with states as knowns (and FMI 3.0's adjoints)
//! agree with finite differences of the derivatives.

#[path = "common/mod.rs"]
mod common;
#[path = "common/raw_fmu3.rs"]
mod raw_fmu3;

use std::ffi::CString;

use vehicle_cargo::package::{EVENT_INDICATORS, GUID, STATES};
use xtask::host::raw3::Api3;
use xtask::host::{log, raw, Callbacks, FmuType, Instance, Instantiation, Library, Status, StatusKind};
use xtask::model::{vr, INPUTS, OUTPUTS};

use raw_fmu3::{RawFmu3, OK};

const NX: usize = STATES.len();
const NZ: usize = EVENT_INDICATORS;
const DISCARD: i32 = 2;
/// The host's RK4 step over the block, and how long it drives.
const DT: f64 = 1e-4;
const STEPS: usize = 1500;
/// Where the solver tries a state outside the gas laws: on the block, the front wheels on it.
const TRIALS: [usize; 2] = [250, 400];

fn library() -> Library {
    Library::load(common::cdylib()).unwrap_or_else(|error| panic!("{error}"))
}

fn instance(library: &Library, fmu_type: FmuType) -> Instance<'_> {
    let arguments = Instantiation {
        name: Some("recoverable"),
        fmu_type,
        guid: GUID,
        callbacks: Callbacks::Complete,
        logging_on: true,
    };
    Instance::instantiate_with(library, &arguments).unwrap_or_else(|rejected| panic!("{rejected}"))
}

fn state_index(name: &str) -> usize {
    STATES.iter().position(|s| s.state == vr(name)).unwrap_or_else(|| panic!("{name} is no continuous state"))
}

/// A 12 cm block 0.5 m long at 20 m/s under the front wheels from 20 ms (1 ms ramps), under
/// the rear ones 0.2 s later.
fn road(t: f64) -> [f64; 4] {
    let block = |t: f64| 0.12 * ((t / 1e-3).clamp(0.0, 1.0) - ((t - 0.025) / 1e-3).clamp(0.0, 1.0));
    let (front, rear) = (block(t - 0.02), block(t - 0.22));
    [front, front, rear, rear]
}

/// The nonlinear mode, initialized on the level road, in continuous-time mode.
fn nonlinear_model_exchange(library: &Library) -> Instance<'_> {
    let mut fmu = instance(library, FmuType::ModelExchange);
    assert_eq!(fmu.set_integer(&[vr("modelType"), vr("integrator")], &[2, 3]), Status::Ok);
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
    assert_eq!(fmu.new_discrete_states().0, Status::Ok);
    assert_eq!(fmu.enter_continuous_time_mode(), Status::Ok);
    fmu
}

/// ẋ at (t, x), every value finite.
fn derivatives(fmu: &mut Instance, t: f64, x: &[f64; NX]) -> [f64; NX] {
    assert_eq!(fmu.set_time(t), Status::Ok);
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &road(t)), Status::Ok);
    assert_eq!(fmu.set_continuous_states(x), Status::Ok, "at t = {t}: {:#?}", fmu.log());
    let mut dx = [f64::NAN; NX];
    assert_eq!(fmu.get_derivatives(&mut dx), Status::Ok);
    assert!(dx.iter().all(|v| v.is_finite()), "{dx:?}");
    dx
}

/// States a solver may try that no gas law holds at, with what the message must name (the
/// continuous state and the cause): a negative pressure, and a rear-left wheel pushed up until
/// the main chamber has no volume.
fn outside_the_gas_laws(x: &[f64; NX]) -> [([f64; NX], [String; 2]); 2] {
    let (p, wheel) = (state_index("p1_rl"), state_index("wheel_rl_z"));
    let (mut negative, mut crushed) = (*x, *x);
    negative[p] = -1.0;
    crushed[wheel] += 0.2;
    [
        (negative, [format!("continuous state {p} (p1_rl) = -1"), "pressure is not positive".into()]),
        (crushed, [format!("continuous state {wheel} (wheel_rl_z) = {}", crushed[wheel]), "zero volume".into()]),
    ]
}

/// The run over the block with RK4; at the trial steps, the states outside the gas laws are
/// tried first (each is discarded, logged, and leaves the instance as it was). The states and
/// the event indicators at the end.
fn over_the_block(try_outside: bool) -> ([f64; NX], [f64; NZ]) {
    let library = library();
    let mut fmu = nonlinear_model_exchange(&library);
    let mut x = [0.0; NX];
    assert_eq!(fmu.get_continuous_states(&mut x), Status::Ok);
    let shifted = |x: &[f64; NX], d: &[f64; NX], f: f64| -> [f64; NX] { std::array::from_fn(|i| x[i] + f * d[i]) };
    for k in 0..STEPS {
        let t = k as f64 * DT;
        if try_outside && TRIALS.contains(&k) {
            let (mut before, mut dx_before, mut z_before) = ([0.0; NX], [0.0; NX], [0.0; NZ]);
            assert_eq!(fmu.get_continuous_states(&mut before), Status::Ok);
            assert_eq!(fmu.get_derivatives(&mut dx_before), Status::Ok);
            assert_eq!(fmu.get_event_indicators(&mut z_before), Status::Ok);
            for (bad, mentions) in outside_the_gas_laws(&x) {
                assert_eq!(fmu.set_continuous_states(&bad), Status::Discard, "{:#?}", fmu.log());
                let log = fmu.log();
                let record = log.last().expect("a message");
                assert_eq!(record.status, Status::Discard);
                let named = mentions.iter().all(|m| record.message.contains(m.as_str()));
                assert!(
                    named && record.message.starts_with("fmi2SetContinuousStates: "),
                    "{mentions:?} in {record:#?}"
                );
                // The FMU is as before the call: the same states, derivatives and indicators.
                let (mut after, mut dx, mut z) = ([0.0; NX], [0.0; NX], [0.0; NZ]);
                assert_eq!(fmu.get_continuous_states(&mut after), Status::Ok);
                assert_eq!(fmu.get_derivatives(&mut dx), Status::Ok);
                assert_eq!(fmu.get_event_indicators(&mut z), Status::Ok);
                assert_eq!((after, dx, z), (before, dx_before, z_before));
            }
            assert!(road(t)[0] > 0.1, "the trial at {t} s is not on the block");
        }
        let k1 = derivatives(&mut fmu, t, &x);
        let k2 = derivatives(&mut fmu, t + DT / 2.0, &shifted(&x, &k1, DT / 2.0));
        let k3 = derivatives(&mut fmu, t + DT / 2.0, &shifted(&x, &k2, DT / 2.0));
        let k4 = derivatives(&mut fmu, t + DT, &shifted(&x, &k3, DT));
        x = std::array::from_fn(|i| x[i] + DT / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        assert_eq!(fmu.completed_integrator_step(), (Status::Ok, false, false));
    }
    assert_eq!(fmu.set_continuous_states(&x), Status::Ok);
    let mut z = [f64::NAN; NZ];
    assert_eq!(fmu.get_event_indicators(&mut z), Status::Ok);
    assert!(z.iter().all(|v| v.is_finite()), "{z:?}");
    (x, z)
}

#[test]
fn fmi2_model_exchange_over_the_block_discards_states_outside_the_gas_laws_and_goes_on_unchanged() {
    let (tried, z) = over_the_block(true);
    let (clean, z_clean) = over_the_block(false);
    // The discarded states left no trace: bit for bit the run that never tried them.
    assert_eq!((tried.map(f64::to_bits), z.map(f64::to_bits)), (clean.map(f64::to_bits), z_clean.map(f64::to_bits)));
    // The block moved the truck: the front tyres' contacts are far from their static load.
    assert!(z[..2].iter().any(|&zi| (zi - 1.0).abs() > 0.1), "{z:?}");
}

/// The nonlinear mode with the adaptive integrator and the rear rebound limits out of reach
/// (0.5 m), on a level road: a rear-left road that drops away 1 m lets the wheel fall until the
/// air spring has no effective area left (at 0.146 m of extension with the defaults).
fn falling_wheel(library: &Library) -> Instance<'_> {
    let mut fmu = instance(library, FmuType::CoSimulation);
    assert_eq!(fmu.set_integer(&[vr("modelType"), vr("integrator")], &[2, 3]), Status::Ok);
    assert_eq!(fmu.set_real(&[vr("rebound_clearance_rear")], &[0.5]), Status::Ok);
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
    assert_eq!(fmu.set_real(&[vr("q3")], &[-1.0]), Status::Ok);
    fmu
}

fn outputs(fmu: &Instance) -> Vec<u64> {
    let mut y = [0.0; OUTPUTS.len()];
    assert_eq!(fmu.get_real(&OUTPUTS.map(vr), &mut y), Status::Ok);
    y.map(f64::to_bits).to_vec()
}

const H: f64 = 0.01;

#[test]
fn fmi2_co_simulation_discards_a_step_that_would_leave_the_gas_laws_with_the_state_restored() {
    let library = library();
    let mut fmu = falling_wheel(&library);
    let mut t = 0.0;
    let (status, saved, before) = loop {
        assert!(t < 2.0, "the wheel never left the gas laws: {:#?}", fmu.log());
        let saved = fmu.get_fmu_state().expect("fmi2GetFMUstate");
        let before = outputs(&fmu);
        let status = fmu.do_step(t, H);
        // Taken (the fall tilts the truck past the small angles first: a warning), or not.
        if !common::stepped(&fmu, status) {
            break (status, saved, before);
        }
        assert_eq!(fmu.free_fmu_state(saved), Status::Ok);
        t += H;
    };
    assert_eq!(status, Status::Discard, "{:#?}", fmu.log());
    let log = fmu.log();
    let message = &log.last().unwrap().message;
    for mention in ["fmi2DoStep", "zero effective area", "corner rl", "the state is as before the step"] {
        assert!(message.contains(mention), "{mention:?} in {message:?}");
    }
    // stepFailed: the step's start is the last successful time, the slave does not ask to
    // terminate, the values are those before the step.
    assert_eq!(fmu.get_real_status(StatusKind::LastSuccessfulTime), (Status::Ok, t));
    assert_eq!(fmu.get_boolean_status(StatusKind::Terminated), (Status::Ok, false));
    assert_eq!(outputs(&fmu), before);
    // Another step from stepFailed is an illegal call sequence (FMI 2.0.4, section 4.2.4), also
    // in a state saved there and restored through its bytes.
    let failed = fmu.get_fmu_state().expect("fmi2GetFMUstate in stepFailed");
    let bytes = fmu.serialize_fmu_state(&failed).expect("fmi2SerializeFMUstate");
    let restored = fmu.deserialize_fmu_state(&bytes).expect("fmi2DeSerializeFMUstate");
    assert_eq!(fmu.set_fmu_state(&restored), Status::Ok);
    assert_eq!(outputs(&fmu), before);
    assert_eq!(fmu.do_step(t, H / 2.0), Status::Error);
    assert!(fmu.log().last().unwrap().message.contains("StepFailed"), "{:#?}", fmu.log().last());
    assert_eq!((fmu.free_fmu_state(failed), fmu.free_fmu_state(restored)), (Status::Ok, Status::Ok));
    // Redone from the saved state: the same step is discarded again, shorter ones go on.
    assert_eq!(fmu.set_fmu_state(&saved), Status::Ok);
    assert_eq!(fmu.do_step(t, H), Status::Discard);
    assert_eq!(fmu.set_fmu_state(&saved), Status::Ok);
    let mut h = H;
    while fmu.do_step(t, h) != Status::Ok {
        assert_eq!(fmu.set_fmu_state(&saved), Status::Ok);
        h /= 2.0;
        assert!(h > H / 1024.0, "no shorter step went on");
    }
    assert_eq!(fmu.get_real_status(StatusKind::LastSuccessfulTime), (Status::Ok, t + h));
    assert_eq!(fmu.free_fmu_state(saved), Status::Ok);
}

fn api3() -> Api3 {
    raw::open_with::<Api3>(common::cdylib()).unwrap_or_else(|e| panic!("{e}")).1
}

#[test]
fn fmi3_co_simulation_discards_the_step_in_step_mode_and_a_shorter_one_goes_on() {
    let fmu = RawFmu3::co_simulation(api3(), c"recoverable3", &CString::new(GUID).unwrap(), false).unwrap();
    // SAFETY: a live instance; arrays valid for their counts.
    unsafe {
        let (modes, items) = ([vr("modelType"), vr("integrator")], [2i64, 3]);
        assert_eq!((fmu.api.set_int64)(fmu.i, modes.as_ptr(), 2, items.as_ptr(), 2), OK);
    }
    assert_eq!(fmu.set(&[vr("rebound_clearance_rear")], &[0.5]), OK);
    fmu.initialize();
    assert_eq!(fmu.set(&[vr("q3")], &[-1.0]), OK);
    let mut t = 0.0;
    let (status, last, before) = loop {
        assert!(t < 2.0, "the wheel never left the gas laws: {:?}", fmu.log());
        let before = fmu.get(&OUTPUTS.map(vr)).1;
        let (status, last) = fmu.step(t, H);
        // Taken: OK, or the warning that the fall tilted the truck past the small angles.
        if !log::stepped(Status::from_raw(status), &fmu.log()) {
            break (status, last, before);
        }
        t = last;
    };
    assert_eq!((status, last), (DISCARD, t), "{:?}", fmu.log());
    let message = fmu.log().last().unwrap().message.clone();
    assert!(message.contains("fmi3DoStep") && message.contains("zero effective area"), "{message}");
    // The same state as before the call, still in Step Mode: the values, and a shorter step.
    assert_eq!(
        fmu.get(&OUTPUTS.map(vr)).1.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        before.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    let mut h = H / 2.0;
    loop {
        let (status, last) = fmu.step(t, h);
        if status == OK {
            assert_eq!(last, t + h);
            break;
        }
        assert_eq!((status, last), (DISCARD, t));
        h /= 2.0;
        assert!(h > H / 1024.0, "no shorter step went on");
    }
}

/// An FMI 3.0 Model Exchange instance of the nonlinear mode, initialized on the level road, in
/// Continuous-Time Mode.
fn fmi3_nonlinear_model_exchange(api: Api3) -> RawFmu3 {
    let fmu = RawFmu3::model_exchange(api, c"recoverable-me", &CString::new(GUID).unwrap()).unwrap();
    let i = fmu.i;
    let mut flags = [true; 5];
    let mut next = f64::NAN;
    let [a, b, c, d, e] = flags.each_mut();
    // SAFETY: a live instance, arrays valid for their counts.
    unsafe {
        let (modes, items) = ([vr("modelType"), vr("integrator")], [2i64, 3]);
        assert_eq!((api.set_int64)(i, modes.as_ptr(), 2, items.as_ptr(), 2), OK);
        assert_eq!((api.enter_initialization_mode)(i, false, 0.0, 0.0, false, 0.0), OK);
        assert_eq!((api.exit_initialization_mode)(i), OK);
        assert_eq!((api.update_discrete_states)(i, a, b, c, d, e, &mut next), OK);
        assert_eq!((api.enter_continuous_time_mode)(i), OK);
    }
    fmu
}

#[test]
fn fmi3_model_exchange_discards_a_state_outside_the_gas_laws_and_keeps_the_last_good_one() {
    let fmu = fmi3_nonlinear_model_exchange(api3());
    let (api, i) = (fmu.api, fmu.i);
    let (mut x, mut dx, mut after) = ([0.0; NX], [0.0; NX], [0.0; NX]);
    // SAFETY: a live instance, arrays valid for their counts.
    unsafe {
        assert_eq!((api.get_continuous_states)(i, x.as_mut_ptr(), NX), OK);
        assert_eq!((api.get_continuous_state_derivatives)(i, dx.as_mut_ptr(), NX), OK);
        for (bad, [name, cause]) in outside_the_gas_laws(&x) {
            assert_eq!((api.set_continuous_states)(i, bad.as_ptr(), NX), DISCARD);
            let record = fmu.log().last().unwrap().clone();
            let message = record.message;
            assert!(record.status == Status::Discard && message.contains("fmi3SetContinuousStates"), "{message}");
            assert!(message.contains(name.as_str()) && message.contains(cause.as_str()), "{message}");
            assert_eq!((api.get_continuous_states)(i, after.as_mut_ptr(), NX), OK);
            assert_eq!(after, x);
        }
        let mut moved = x;
        moved[state_index("wheel_rl_z")] += 0.01;
        assert_eq!((api.set_continuous_states)(i, moved.as_ptr(), NX), OK);
        assert_eq!((api.get_continuous_state_derivatives)(i, after.as_mut_ptr(), NX), OK);
        assert!(after.iter().all(|v| v.is_finite()) && after != dx, "{after:?}");
    }
}

/// A point of the nonlinear mode off its rest: the rear-left spring compressing, the body
/// pitched, every contact closed (no kink within the differences' reach).
fn moving(x: &[f64; NX]) -> [f64; NX] {
    let mut x = *x;
    x[state_index("wheel_rl_z_vel")] = 0.3;
    x[state_index("body_pitch")] += 0.004;
    x[state_index("cargo1_z_vel")] = -0.05;
    x
}

/// The smooth outputs (the margins are a least of four corners: kinked at rest) that are no
/// derivatives, beside the derivatives: unknowns of the differences.
const SMOOTH_OUTPUTS: [&str; 3] = ["spring_force_rl", "wheel_load_fl", "h_rl"];

/// ∂(derivatives, outputs)/∂x by central differences of `values` at x (each state moved by a
/// millionth of its nominal), column by column.
fn differences(mut values: impl FnMut(&[f64; NX]) -> Vec<f64>, x: &[f64; NX]) -> Vec<Vec<f64>> {
    (0..NX)
        .map(|k| {
            let delta = 1e-6 * STATES[k].nominal;
            let (mut up, mut down) = (*x, *x);
            up[k] += delta;
            down[k] -= delta;
            let (u, d) = (values(&up), values(&down));
            u.iter().zip(d).map(|(u, d)| (u - d) / (2.0 * delta)).collect()
        })
        .collect()
}

/// `column` agrees with `expected` to 1e-5 of the larger's largest magnitude.
#[track_caller]
fn agree(column: &[f64], expected: &[f64], what: &str) {
    let scale = column.iter().chain(expected).fold(0.0f64, |m, v| m.max(v.abs()));
    for (i, (a, b)) in column.iter().zip(expected).enumerate() {
        assert!((a - b).abs() <= 1e-5 * scale, "{what}, unknown {i}: {a} against {b} (scale {scale})");
    }
}

fn unknowns() -> Vec<u32> {
    STATES.iter().map(|s| s.derivative).chain(SMOOTH_OUTPUTS.map(vr)).collect()
}

#[test]
fn fmi2_nonlinear_directional_derivatives_with_states_as_knowns_agree_with_finite_differences() {
    let library = library();
    let mut fmu = nonlinear_model_exchange(&library);
    let mut x = [0.0; NX];
    assert_eq!(fmu.get_continuous_states(&mut x), Status::Ok);
    let x = moving(&x);
    let unknowns = unknowns();
    let expected = differences(
        |at| {
            assert_eq!(fmu.set_continuous_states(at), Status::Ok);
            let mut values = vec![0.0; unknowns.len()];
            assert_eq!(fmu.get_derivatives(&mut values[..NX]), Status::Ok);
            assert_eq!(fmu.get_real(&SMOOTH_OUTPUTS.map(vr), &mut values[NX..]), Status::Ok);
            values
        },
        &x,
    );
    assert_eq!(fmu.set_continuous_states(&x), Status::Ok);
    for (k, state) in STATES.iter().enumerate() {
        let mut column = vec![f64::NAN; unknowns.len()];
        let status = fmu.get_directional_derivative(&unknowns, &[state.state], &[1.0], &mut column);
        assert_eq!(status, Status::Ok, "{:#?}", fmu.log());
        agree(&column, &expected[k], &format!("column {k}"));
    }
    // A seed of two states and an input at once is the sum of their columns and the input's.
    let (p, z, q) = (state_index("p1_rl"), state_index("body_z"), vr("q3"));
    let (mut both, mut input) = (vec![0.0; unknowns.len()], vec![0.0; unknowns.len()]);
    let knowns = [STATES[p].state, STATES[z].state, q];
    assert_eq!(fmu.get_directional_derivative(&unknowns, &knowns, &[2.0, -3.0, 0.5], &mut both), Status::Ok);
    assert_eq!(fmu.get_directional_derivative(&unknowns, &[q], &[0.5], &mut input), Status::Ok);
    let sum: Vec<f64> = (0..unknowns.len()).map(|i| 2.0 * expected[p][i] - 3.0 * expected[z][i] + input[i]).collect();
    agree(&both, &sum, "two states and an input");
}

#[test]
fn fmi3_nonlinear_directional_and_adjoint_derivatives_agree_with_finite_differences() {
    let fmu = fmi3_nonlinear_model_exchange(api3());
    let (api, i) = (fmu.api, fmu.i);
    let mut x = [0.0; NX];
    // SAFETY: a live instance, arrays valid for their counts (here and below).
    assert_eq!(unsafe { (api.get_continuous_states)(i, x.as_mut_ptr(), NX) }, OK);
    let x = moving(&x);
    let unknowns = unknowns();
    let n = unknowns.len();
    let expected = differences(
        |at| unsafe {
            assert_eq!((api.set_continuous_states)(i, at.as_ptr(), NX), OK);
            let mut values = vec![0.0; n];
            assert_eq!((api.get_continuous_state_derivatives)(i, values.as_mut_ptr(), NX), OK);
            let outputs = SMOOTH_OUTPUTS.map(vr);
            assert_eq!((api.get_float64)(i, outputs.as_ptr(), 3, values[NX..].as_mut_ptr(), 3), OK);
            values
        },
        &x,
    );
    let knowns: Vec<u32> = STATES.iter().map(|s| s.state).collect();
    unsafe {
        assert_eq!((api.set_continuous_states)(i, x.as_ptr(), NX), OK);
        for k in 0..NX {
            let mut column = vec![f64::NAN; n];
            let f = api.get_directional_derivative;
            assert_eq!(f(i, unknowns.as_ptr(), n, &knowns[k], 1, &1.0, 1, column.as_mut_ptr(), n), OK);
            agree(&column, &expected[k], &format!("column {k}"));
        }
        // The adjoint of unknown r's unit seed is row r of the same Jacobian.
        for r in [state_index("wheel_rl_z_vel"), state_index("p1_rl"), state_index("T1_rl"), NX] {
            let (mut seed, mut row) = (vec![0.0; n], vec![f64::NAN; NX]);
            seed[r] = 1.0;
            let f = api.get_adjoint_derivative;
            assert_eq!(f(i, unknowns.as_ptr(), n, knowns.as_ptr(), NX, seed.as_ptr(), n, row.as_mut_ptr(), NX), OK);
            let fd: Vec<f64> = (0..NX).map(|k| expected[k][r]).collect();
            agree(&row, &fd, &format!("row {r}"));
        }
    }
}
