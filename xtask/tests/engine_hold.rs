//! The run engine's first-order hold (`hold linear`) through the debug cdylib of VehicleCargo:
//! the rows of a hand-stepped host loop that sets q(t_k) and the slope (q(t_k+1) − q(t_k))/h
//! with fmi2SetRealInputDerivatives before each step (the loop studies/bump.py ran through
//! fmpy before it ran on the engine), bit for bit; other rows than the zero-order hold's; and
//! the cases a linear hold cannot run, refused with the reason.

mod common;

use road::{Coherence, Profile, Road};
use xtask::cosim::{Fmu, Value};
use xtask::engine::{surface, Case, Engine, Hold, Inputs, RoadCase};

const H: f64 = 0.0025;
const STEPS: usize = 800;
const SPEED: f64 = 20.0 / 3.6;
const WHEELBASE: f64 = 6.5;
const OUTPUTS: [&str; 4] = ["cargo2_acc_z", "floor_cargo_acc_z", "wheel_fl_z", "cushion2_margin"];
/// A speed bump 2 m ahead, crossed by the front axle in 0.18 s (72 steps).
const BUMP: [&str; 5] = ["bump", "2", "0.5", "0.075", "both"];

fn truck() -> Fmu {
    Fmu::load(common::cdylib(), vehicle_cargo::package::MODEL_DESCRIPTION_XML).unwrap()
}

fn road() -> RoadCase {
    RoadCase {
        class: "B".parse().unwrap(),
        seed: 1,
        speed: SPEED,
        coherence: Coherence::Correlation(0.0),
        wheelbase: Some(WHEELBASE),
        surface: xtask::engine::Surface { events: vec![surface::event(&BUMP).unwrap()], cam: None },
    }
}

fn case(hold: Hold) -> Case {
    let mut case = Case::new("hold", H, STEPS, &OUTPUTS, Inputs::Road(road()));
    case.starts.push(("rearSuspension".into(), Value::Integer(2)));
    case.hold = hold;
    case.keep_series = true;
    case
}

/// The outputs at t_0 and after every step of the hand loop: start values, setup, the road at
/// t_0 in initialization mode, then per step q(t_k), its slope, fmi2DoStep from the sum of the
/// steps so far (as fmpy counts time; OK, or the warning that the linear model leaves its range
/// as the bump lifts a cushion corner), the outputs.
fn hand_stepped(fmu: &Fmu) -> Vec<Vec<f64>> {
    let spec = road();
    let mut road = Road::new(Profile::with(spec.class, spec.seed, spec.coherence), spec.surface.events, WHEELBASE);
    let q: Vec<[f64; 4]> = (0..=STEPS).map(|k| road.wheels(SPEED * (k as f64 * H))).collect();
    let (inputs, outputs) = (fmu.vrs(&["q1", "q2", "q3", "q4"]).unwrap(), fmu.vrs(&OUTPUTS).unwrap());
    let mut instance = fmu.instantiate("hand").unwrap();
    fmu.set_start(&mut instance, "rearSuspension", Value::Integer(2)).unwrap();
    let ok = |status: xtask::host::Status, call: &str| assert_eq!(status, xtask::host::Status::Ok, "{call}");
    ok(instance.setup_experiment(None, 0.0, None), "setup");
    ok(instance.enter_initialization_mode(), "enter");
    ok(instance.set_real(&inputs, &q[0]), "q(t_0)");
    ok(instance.exit_initialization_mode(), "exit");
    let mut y = vec![0.0; OUTPUTS.len()];
    ok(instance.get_real(&outputs, &mut y), "outputs at t_0");
    let mut rows = vec![y.clone()];
    let mut t = 0.0;
    for k in 0..STEPS {
        let slopes: Vec<f64> = (0..4).map(|i| (q[k + 1][i] - q[k][i]) / H).collect();
        ok(instance.set_real(&inputs, &q[k]), "q(t_k)");
        ok(instance.set_real_input_derivatives(&inputs, &[1; 4], &slopes), "slopes");
        let status = instance.do_step(t, H);
        assert!(common::stepped(&instance, status), "step {k}: {status:?}");
        t += H;
        ok(instance.get_real(&outputs, &mut y), "outputs");
        rows.push(y.clone());
    }
    rows
}

#[test]
fn the_linear_hold_is_the_hand_stepped_loop_bit_for_bit_and_not_the_zero_order_hold() {
    let fmu = truck();
    let mut engine = Engine::new(&fmu);
    let linear = engine.run(&case(Hold::Linear)).unwrap();
    let zero = engine.run(&case(Hold::Zero)).unwrap();
    let hand = hand_stepped(&fmu);
    for (o, name) in OUTPUTS.iter().enumerate() {
        assert_eq!(linear.initial[o], hand[0][o], "{name} at t_0");
        let column: Vec<f64> = hand[1..].iter().map(|row| row[o]).collect();
        assert_eq!(linear.columns[o], column, "{name}");
    }
    // The inputs set at t_k are the same road either way; the responses are not the same.
    assert_eq!(linear.inputs, zero.inputs);
    assert_eq!(linear.initial, zero.initial);
    assert_ne!(linear.columns[0], zero.columns[0], "the zero-order hold's staircase is another input");
}

#[test]
fn a_linear_hold_without_the_inputs_at_the_end_is_refused() {
    let fmu = truck();
    let mut engine = Engine::new(&fmu);
    let mut none = Case::new("none", H, 4, &OUTPUTS, Inputs::None);
    none.hold = Hold::Linear;
    let error = engine.run(&none).unwrap_err().to_string();
    assert!(error.contains("hold linear") && error.contains("no road"), "{error}");
    let mut table = Case::new("table", H, 4, &OUTPUTS, Inputs::Table(vec![[0.0; 4]; 4]));
    table.hold = Hold::Linear;
    table.keep_series = true;
    let error = engine.run(&table).unwrap_err().to_string();
    assert!(error.contains("4 input rows for 4 steps") && error.contains("t_n"), "{error}");
    table.inputs = Inputs::Table(vec![[0.0; 4]; 5]);
    assert_eq!(engine.run(&table).unwrap().columns[0].len(), 4, "steps + 1 rows are enough");
}
