//! RoadProfile's tyres that envelop the road (`enveloping = tandemCam`) and its block event,
//! through its real debug cdylib: the cam's sizes within their ranges are taken and hostile ones
//! refused naming the parameter, a block reaches the wheels rounded and every output (and its
//! derivative) stays finite, and a saved run with the cam goes on bit for bit.

#[allow(dead_code)] // VehicleCargo's cdylib is not built here
mod common;

use common::road_profile::{library, texts, vr};

use xtask::host::{Instance, Library, Status};

const OUTPUTS: [&str; 5] = ["q1", "q2", "q3", "q4", "distance"];
const H: f64 = 0.0025;
/// The block: 12 cm high, 5 cm long (shorter than a tyre's contact), under the left wheels 5 m
/// down the road.
const BLOCK: (f64, f64, f64) = (5.0, 0.05, 0.12);

fn instance<'lib>(library: &'lib Library, name: &str) -> Instance<'lib> {
    Instance::instantiate(library, name, &texts().guid, true).unwrap_or_else(|r| panic!("{r}"))
}

/// A RoadProfile at 10 m/s on a class-A road with [`BLOCK`] and `enveloping` (1 none, 2
/// tandemCam), in initialization mode.
fn configured<'lib>(library: &'lib Library, enveloping: i32) -> Instance<'lib> {
    let mut fmu = instance(library, "enveloping");
    let integers = ["road_class", "event1_kind", "event1_tracks", "enveloping"].map(vr);
    assert_eq!(fmu.set_integer(&integers, &[1, 4, 1, enveloping]), Status::Ok, "{:#?}", fmu.log());
    let (position, length, height) = BLOCK;
    let reals = ["event1_position", "event1_length", "event1_height", "speed"].map(vr);
    assert_eq!(fmu.set_real(&reals, &[position, length, height, 10.0]), Status::Ok);
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    fmu
}

fn reals(fmu: &Instance, names: &[&str]) -> Vec<f64> {
    let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    let mut values = vec![f64::NAN; vrs.len()];
    assert_eq!(fmu.get_real(&vrs, &mut values), Status::Ok, "{:#?}", fmu.log());
    assert!(values.iter().all(|v| v.is_finite()), "{values:?} read with fmi2OK");
    values
}

/// `steps` steps of [`H`] from `t`: every output after each, and its rate.
fn run(fmu: &mut Instance, t: f64, steps: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
    let vrs: Vec<u32> = OUTPUTS.iter().map(|n| vr(n)).collect();
    (0..steps)
        .map(|k| {
            assert_eq!(fmu.do_step(t + k as f64 * H, H), Status::Ok, "{:#?}", fmu.log());
            let mut rates = vec![f64::NAN; vrs.len()];
            assert_eq!(fmu.get_real_output_derivatives(&vrs, &vec![1; vrs.len()], &mut rates), Status::Ok);
            assert!(rates.iter().all(|r| r.is_finite()), "{rates:?}");
            (reals(fmu, &OUTPUTS), rates)
        })
        .collect()
}

/// The block under the front-left wheel: with point tyres q1 jumps by all of its height at its
/// edge; with the cam q1 rises before the edge, peaks lower than the block is tall (it is shorter
/// than the contact: one cam at a time rests on it) and moves continuously; the right wheels, off the block, differ only by the
/// cam's bridging of the class-A road (under a millimetre).
#[test]
fn a_block_reaches_enveloping_wheels_rounded_and_every_output_is_finite() {
    let library = library();
    let runs = [1, 2].map(|enveloping| {
        let mut fmu = configured(&library, enveloping);
        assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
        run(&mut fmu, 0.0, 400)
    });
    let [point, cam] = runs.map(|run| run.into_iter().map(|(q, _)| q).collect::<Vec<_>>());
    let (position, _, height) = BLOCK;
    let peak = |run: &[Vec<f64>]| run.iter().map(|q| q[0]).fold(f64::MIN, f64::max);
    assert!(peak(&point) > 0.99 * height, "the point tyre feels all of the block: {}", peak(&point));
    // Each cam rests on an edge 6.5 cm from its centre, where it lifts 5.5 mm.
    assert!(peak(&cam) < peak(&point) - 0.004 && peak(&cam) > 0.9 * height, "the cam bridges it: {}", peak(&cam));
    let lifted_at = |run: &[Vec<f64>]| run.iter().find(|q| q[0] > 0.02).map(|q| q[4]).unwrap();
    assert!(
        lifted_at(&point) >= position && lifted_at(&cam) < position - 0.05,
        "{} {}",
        lifted_at(&point),
        lifted_at(&cam)
    );
    let largest_jump = cam.windows(2).map(|w| (w[1][0] - w[0][0]).abs()).fold(0.0, f64::max);
    assert!(largest_jump < 0.3 * height, "a jump of {largest_jump} m in one step of 2.5 cm");
    for (p, c) in point.iter().zip(&cam) {
        assert!((p[1] - c[1]).abs() < 1e-3, "the right wheel at {} m: {} against {}", p[4], p[1], c[1]);
    }
}

/// Each size in its range is taken; NaN, negative, zero and huge ones, and items that do not
/// exist, are refused as they are set, naming the parameter; two sizes that make no cam
/// together (a spacing of at least twice the half length) refuse initialization, naming both.
#[test]
fn hostile_cam_sizes_are_refused_naming_them() {
    let library = library();
    let mut fmu = configured(&library, 2);
    let sizes = ["cam_a", "cam_b", "cam_c", "cam_spacing"];
    assert_eq!(fmu.set_real(&sizes.map(vr), &[0.5, 0.5, 2.5, 0.2]), Status::Ok, "{:#?}", fmu.log());
    assert_eq!(reals(&fmu, &sizes), [0.5, 0.5, 2.5, 0.2]);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
    // An error ends an instance: one for each.
    let refused = |set: &dyn Fn(&mut Instance) -> Status, says: &str| {
        let mut fmu = configured(&library, 2);
        assert_eq!(set(&mut fmu), Status::Error, "{says} accepted");
        let log = fmu.log();
        assert!(log.iter().any(|r| r.status == Status::Error && r.message.contains(says)), "{says}: {log:#?}");
    };
    for (name, value) in [
        ("cam_a", f64::NAN),
        ("cam_a", -0.6),
        ("cam_a", 0.0),
        ("cam_a", 1e9),
        ("cam_b", 0.0),
        ("cam_b", f64::INFINITY),
        ("cam_c", 0.0),
        ("cam_c", 0.5),
        ("cam_spacing", 0.0),
        ("cam_spacing", -0.18),
        ("cam_spacing", 1e9),
        ("event1_length", -0.05),
    ] {
        refused(&|fmu| fmu.set_real(&[vr(name)], &[value]), &format!("{name} = {value}"));
    }
    for (name, value) in [("enveloping", 0), ("enveloping", 3), ("event1_kind", 5)] {
        refused(&|fmu| fmu.set_integer(&[vr(name)], &[value]), &format!("{name} = {value}"));
    }
    let mut fmu = configured(&library, 2);
    assert_eq!(fmu.set_real(&[vr("cam_a"), vr("cam_spacing")], &[0.1, 0.2]), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Error);
    let log = fmu.log();
    assert!(
        log.iter().any(|r| r.status == Status::Error
            && r.message.contains("cam_spacing = 0.2")
            && r.message.contains("cam_a = 0.1")),
        "{log:#?}"
    );
    // Without the cam its sizes are not used, and the same sizes start a run.
    let mut fmu = configured(&library, 1);
    assert_eq!(fmu.set_real(&[vr("cam_a"), vr("cam_spacing")], &[0.1, 0.2]), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
}

/// A run with the cam saved on the block and restored goes on as the run itself does, bit for
/// bit: the state holds the road the cams read, ahead of the front axle and behind the rear one.
#[test]
fn a_saved_run_with_the_cam_goes_on_bit_for_bit() {
    let library = library();
    let mut fmu = configured(&library, 2);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
    run(&mut fmu, 0.0, 195);
    let state = fmu.get_fmu_state().unwrap();
    let bytes = fmu.serialize_fmu_state(&state).unwrap();
    assert_eq!(fmu.free_fmu_state(state), Status::Ok);
    let ahead = run(&mut fmu, 195.0 * H, 30);
    let mut other = configured(&library, 1);
    assert_eq!(other.exit_initialization_mode(), Status::Ok);
    let state = other.deserialize_fmu_state(&bytes).unwrap();
    assert_eq!(other.set_fmu_state(&state), Status::Ok, "{:#?}", other.log());
    assert_eq!(other.free_fmu_state(state), Status::Ok);
    let mut enveloping = [0];
    assert_eq!(other.get_integer(&[vr("enveloping")], &mut enveloping), Status::Ok);
    assert_eq!(enveloping, [2]);
    assert_eq!(run(&mut other, 195.0 * H, 30), ahead);
}
