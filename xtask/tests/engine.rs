//! The native run engine (`xtask::engine`) through the debug cdylib of VehicleCargo: the same
//! rows as the co-simulation master's own stepping loop on the same road, a reused instance
//! (fmi2Reset) and a kept road that change nothing, the metrics of what it ran, and a failed
//! case that leaves the next one unharmed.

mod common;

use xtask::cosim::{self, Clock, Fmu, RoadSource, Run, Start, Value};
use xtask::engine::{surface, Case, Engine, Inputs, RoadCase};

const H: f64 = 0.0025;
const STEPS: usize = 1200;
const OUTPUTS: [&str; 4] = ["floor_acc_z", "cargo2_acc_z", "cargo2_acc_pitch", "cushion2_margin"];

fn truck() -> Fmu {
    Fmu::load(common::cdylib(), vehicle_cargo::package::MODEL_DESCRIPTION_XML).unwrap()
}

fn road_case(suspension: i32) -> Case {
    let road = RoadCase {
        class: "C".parse().unwrap(),
        seed: 3,
        speed: 20.0,
        coherence: road::Coherence::Correlation(0.0),
        wheelbase: None,
        surface: Default::default(),
    };
    let mut case = Case::new("c", H, STEPS, &OUTPUTS, Inputs::Road(road));
    case.starts.push(("rearSuspension".into(), Value::Integer(suspension)));
    case.keep_series = true;
    case
}

#[test]
fn the_engine_runs_the_masters_rows_and_reduces_them() {
    let fmu = truck();
    let mut engine = Engine::new(&fmu);
    let run = Run {
        road: RoadSource::Iso { class: "C".parse().unwrap(), speed: 20.0, seed: 3 },
        truck: vec![("rearSuspension".into(), Value::Integer(2))],
        controller: None,
        start: Start::Libcosim,
        clock: Clock::Multiples,
        step: H,
        steps: STEPS,
    };
    let master = cosim::simulate(&fmu, None, None, &run, &OUTPUTS).unwrap();
    // Twice: the second run is on the reset instance and on the kept road.
    for instance_run in [1, 2] {
        let mut case = road_case(2);
        case.skip = 200;
        let outcome = engine.run(&case).unwrap();
        assert_eq!(outcome.instance_run, instance_run);
        for (o, name) in OUTPUTS.iter().enumerate() {
            let theirs = master.column(name);
            assert_eq!(outcome.initial[o], theirs[0], "{name} at t_0");
            assert_eq!(outcome.columns[o], theirs[1..], "{name}");
            let after = &theirs[1 + 200..];
            let mean_square = after.iter().map(|y| y * y).sum::<f64>() / after.len() as f64;
            let metrics = &outcome.metrics[o];
            assert!((metrics.mean_square - mean_square).abs() <= 1e-12 * mean_square, "{name}");
            assert_eq!(metrics.peak, after.iter().fold(0.0, |p: f64, y| p.max(y.abs())));
            let below = after.iter().filter(|&&y| y < 0.0).count() as f64 / after.len() as f64;
            assert_eq!(metrics.below_zero, below, "{name}");
        }
        assert_eq!(outcome.inputs.len(), STEPS + 1);
    }
    // The air suspension is another run on the same road: other numbers.
    let air = engine.run(&road_case(1)).unwrap();
    assert_ne!(air.columns[1], master.column("cargo2_acc_z")[1..]);
}

#[test]
fn a_failed_case_is_an_error_and_the_next_case_runs_on_a_new_instance() {
    let fmu = truck();
    let mut engine = Engine::new(&fmu);
    let good = engine.run(&road_case(1)).unwrap();
    let mut bad = road_case(1);
    bad.starts.push(("Mc".into(), Value::Real(-5.0)));
    let error = engine.run(&bad).unwrap_err().to_string();
    // The call that failed, and why in the FMU's own words.
    let (call, logged) = error.split_once("the FMU logged:").unwrap_or_else(|| panic!("no log in {error:?}"));
    assert!(call.contains("setting Mc") && logged.contains("Mc"), "{error}");
    let mut unknown = road_case(1);
    unknown.outputs.push("no_such_output".into());
    assert!(engine.run(&unknown).unwrap_err().to_string().contains("no_such_output"));
    let again = engine.run(&road_case(1)).unwrap();
    assert_eq!(again.instance_run, 1, "a new instance after the failure");
    assert_eq!(again.columns, good.columns);
}

/// A block on the road, and the tandem cam, are other roads: the engine keeps a road per
/// surface (a run with the cam after one without gets the cam's inputs, not the kept ones), and
/// the cam meets the block earlier and lower than a point does.
#[test]
fn events_and_the_cam_make_roads_of_their_own() {
    let fmu = truck();
    let mut engine = Engine::new(&fmu);
    let with = |events: &[&str], cam: bool| {
        let mut case = road_case(1);
        let Inputs::Road(road) = &mut case.inputs else { unreachable!() };
        road.surface.events =
            events.iter().map(|e| surface::event(&e.split(' ').collect::<Vec<_>>()).unwrap()).collect();
        road.surface.cam = cam.then(|| surface::enveloping(&["tandem-cam"]).unwrap().unwrap());
        case
    };
    let plain = engine.run(&with(&[], false)).unwrap();
    let block = ["block 5 0.3 0.12 left"];
    let point = engine.run(&with(&block, false)).unwrap();
    let cam = engine.run(&with(&block, true)).unwrap();
    assert_eq!(engine.run(&with(&block, false)).unwrap().inputs, point.inputs, "the kept road");
    // The front-left wheel reaches the block's edge at 5 m: step 100 at 20 m/s and 2.5 ms.
    let lift = |run: &xtask::engine::Outcome, k: usize| run.inputs[k][0] - plain.inputs[k][0];
    assert_eq!((lift(&point, 99), lift(&point, 100)), (0.0, 0.12));
    assert!(lift(&cam, 98) > 0.01 && lift(&cam, 100) < 0.12, "{} {}", lift(&cam, 98), lift(&cam, 100));
    assert!(plain.inputs.iter().zip(&point.inputs).all(|(a, b)| a[1] == b[1]), "the right track has no block");
    assert_ne!(cam.columns, point.columns);
}
