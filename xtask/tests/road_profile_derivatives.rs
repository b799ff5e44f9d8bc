//! RoadProfile's output derivatives through its real debug cdylib: each elevation's rate is the
//! road's slope times the speed (checked against the elevations a tiny step later), so that a
//! master can give VehicleCargo a first-order hold of q1–q4.

#[allow(dead_code)] // VehicleCargo's cdylib is not built here
mod common;

use common::road_profile::{library, texts, vr};

use xtask::host::{Instance, Library, Status};

const WHEELS: [&str; 4] = ["q1", "q2", "q3", "q4"];

/// A running RoadProfile at `speed` (class C, a bump under the left wheels from 3 m on).
fn started(library: &Library, speed: f64) -> Instance<'_> {
    let mut fmu = Instance::instantiate(library, "road", &texts().guid, true).unwrap_or_else(|r| panic!("{r}"));
    assert_eq!(fmu.set_integer(&[vr("road_class"), vr("event1_kind"), vr("event1_tracks")], &[3, 1, 1]), Status::Ok);
    assert_eq!(
        fmu.set_real(&[vr("event1_position"), vr("event1_length"), vr("event1_height")], &[3.0, 2.0, 0.05]),
        Status::Ok
    );
    assert_eq!(fmu.set_real(&[vr("speed")], &[speed]), Status::Ok);
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
    fmu
}

fn reals(fmu: &Instance, names: &[&str]) -> Vec<f64> {
    let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    let mut values = vec![f64::NAN; vrs.len()];
    assert_eq!(fmu.get_real(&vrs, &mut values), Status::Ok);
    values
}

fn rates(fmu: &mut Instance, names: &[&str]) -> Vec<f64> {
    let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    let mut values = vec![f64::NAN; vrs.len()];
    assert_eq!(fmu.get_real_output_derivatives(&vrs, &vec![1; vrs.len()], &mut values), Status::Ok, "{:#?}", fmu.log());
    values
}

#[test]
fn each_elevation_moves_at_the_road_s_slope_times_the_speed() {
    let library = library();
    let speed = 17.0;
    let mut fmu = started(&library, speed);
    let (mut t, tiny) = (0.0, 1e-6);
    let mut bump_seen = false;
    // Points off the grid (steps of 13.7 ms = 0.2329 m), through the bump on the left.
    for _ in 0..40 {
        let rate = rates(&mut fmu, &WHEELS);
        let before = reals(&fmu, &WHEELS);
        let distance = reals(&fmu, &["distance"])[0];
        assert_eq!(fmu.do_step(t, tiny), Status::Ok);
        let after = reals(&fmu, &WHEELS);
        for (k, name) in WHEELS.iter().enumerate() {
            let quotient = (after[k] - before[k]) / tiny;
            // Exact within a grid segment; on the bump the curvature adds up to ½·q̈·tiny, with
            // q̈ ≤ height·2π²/length²·speed² = 71 m/s²: 4e-5 m/s.
            assert!(
                (quotient - rate[k]).abs() < 1e-6 * rate[k].abs() + 1e-4,
                "{name} at {distance} m: {quotient} vs {}",
                rate[k]
            );
        }
        bump_seen |= (3.0..5.0).contains(&distance) && rate[0].abs() > 10.0 * rate[1].abs();
        assert_eq!(fmu.do_step(t + tiny, 0.0137 - tiny), Status::Ok);
        t += 0.0137;
    }
    assert!(bump_seen, "the bump's slope was never seen on q1");
    assert_eq!(rates(&mut fmu, &["distance"]), [speed]);
}

#[test]
fn rates_scale_with_the_speed_and_vanish_at_rest() {
    let library = library();
    let (mut slow, mut fast) = (started(&library, 5.0), started(&library, 20.0));
    let (a, b) = (rates(&mut slow, &WHEELS), rates(&mut fast, &WHEELS));
    for k in 0..4 {
        assert!((4.0 * a[k] - b[k]).abs() <= 1e-12 * b[k].abs(), "{k}: {a:?} {b:?}");
    }
    assert!(b.iter().all(|r| *r != 0.0));
    assert_eq!(fast.set_real(&[vr("speed")], &[0.0]), Status::Ok);
    assert_eq!(rates(&mut fast, &WHEELS), [0.0; 4]);
}

#[test]
fn orders_other_than_one_and_inputs_are_refused() {
    let library = library();
    let mut fmu = started(&library, 20.0);
    for (names, order) in [(["q1"], 2), (["q1"], 0), (["speed"], 1)] {
        let status = fmu.get_real_output_derivatives(&[vr(names[0])], &[order], &mut [0.0]);
        assert_eq!(status, Status::Error, "{names:?} order {order}");
        assert!(fmu.log().iter().any(|r| r.message.starts_with("fmi2GetRealOutputDerivatives")), "{:#?}", fmu.log());
        assert_eq!(fmu.reset(), Status::Ok);
        fmu = started(&library, 20.0);
    }
}

#[test]
fn the_model_description_declares_first_derivatives() {
    assert!(texts().model_description.contains(r#"maxOutputDerivativeOrder="1""#));
}
