//! RoadProfile's glue: start values, the road independent of the step, hostile steps and
//! states.

use super::*;
use road::MAX_DISTANCE;

#[test]
fn start_values_of_the_xml_are_the_defaults() {
    let mut m = RoadProfile::new();
    for v in VARIABLES.iter().filter(|v| v.start.is_some()) {
        let actual = match v.value_type {
            ValueType::Real => m.get_real(v.vr).unwrap(),
            _ => m.get_integer(v.vr).unwrap() as f64,
        };
        assert_eq!(actual, v.start.unwrap(), "{}", v.name);
    }
}

fn run(steps: &[f64], speed: f64) -> Vec<(f64, [f64; 4])> {
    let mut m = RoadProfile::new();
    m.set_integer(vr::EVENT1_KIND, 1).unwrap();
    m.set_real(vr::EVENT1_POSITION, 3.0).unwrap();
    m.set_real(vr::SPEED, speed).unwrap();
    m.start().unwrap();
    let mut t = 0.0;
    let mut out = vec![(0.0, m.wheels().unwrap())];
    for &h in steps {
        m.do_step(h).unwrap();
        t += h;
        out.push((t, m.wheels().unwrap()));
    }
    out
}

#[test]
fn the_road_does_not_depend_on_the_communication_step() {
    let fine = run(&[0.001; 1000], 20.0);
    let coarse = run(&[0.0025; 400], 20.0);
    for (t, q) in coarse.iter().step_by(2) {
        let (_, q_fine) = fine.iter().find(|(tf, _)| (tf - t).abs() < 1e-9).unwrap();
        // Only the rounding of the summed distances differs (~1e-14 m): a picometre bound.
        for i in 0..4 {
            assert!((q[i] - q_fine[i]).abs() < 1e-12, "t {t} wheel {i}: {} vs {}", q[i], q_fine[i]);
        }
    }
}

#[test]
fn the_distance_does_not_drift_with_the_number_of_steps() {
    // 60 s at 17 m/s: 60000 steps of 1 ms and 24000 of 2.5 ms. Plain summation ends 1.5e-9 m
    // and 3e-10 m off 1020 m: on the slope of a bump (up to 0.5), q would differ by 6e-10 m.
    let distance = |h: f64, n: usize| {
        let mut m = RoadProfile::new();
        m.set_real(vr::SPEED, 17.0).unwrap();
        m.start().unwrap();
        (0..n).for_each(|_| m.do_step(h).unwrap());
        m.get_real(vr::DISTANCE).unwrap()
    };
    let (fine, coarse) = (distance(0.001, 60_000), distance(0.0025, 24_000));
    assert!((fine - 1020.0).abs() < 1e-12 && (coarse - 1020.0).abs() < 1e-12, "{fine} {coarse}");
}

fn bytes(m: &RoadProfile) -> Vec<u8> {
    let mut w = Writer::default();
    m.serialize(&mut w, true);
    w.0
}

fn restored(bytes: &[u8]) -> ModelResult<RoadProfile> {
    let mut r = Reader::new(bytes);
    let m = RoadProfile::deserialize(&mut r, true)?;
    r.finish()?;
    Ok(m)
}

/// A model whose run has started.
fn started() -> RoadProfile {
    let mut m = RoadProfile::new();
    m.start().unwrap();
    m
}

fn running() -> RoadProfile {
    let mut m = started();
    m.do_step(0.5).unwrap();
    m
}

/// `m.do_step(h)` is refused (an error) with a message containing `mentions`, and changes nothing.
#[track_caller]
fn refused(m: &mut RoadProfile, h: f64, mentions: &str) -> String {
    answered(m, h, fmi2::Failure::Error, mentions)
}

/// As [`refused`], for a step a shorter one may complete: discarded.
#[track_caller]
fn discarded(m: &mut RoadProfile, h: f64, mentions: &str) -> String {
    answered(m, h, fmi2::Failure::Discard, mentions)
}

#[track_caller]
fn answered(m: &mut RoadProfile, h: f64, kind: fmi2::Failure, mentions: &str) -> String {
    let before = bytes(m);
    let q = m.wheels().unwrap();
    let error = m.do_step(h).expect_err("the step was taken");
    assert_eq!(error.kind, kind, "{}", error.message);
    let message = error.message;
    assert!(message.contains(mentions), "{message:?} does not mention {mentions:?}");
    assert_eq!(bytes(m), before, "a refused step of {h} s changed the state");
    assert_eq!(m.wheels().unwrap(), q);
    message
}

/// A step of 1e307 s: the distance became inf (and the position NaN), fmi2OK, and every
/// later q1 read grid point 0.
#[test]
fn a_step_of_1e307_s_is_refused_and_changes_nothing() {
    let mut m = running();
    discarded(&mut m, 1e307, "more than the 10000 m one step may");
    discarded(&mut m, f64::MAX, "10000 m");
    m.do_step(0.0025).unwrap();
    assert!(m.position() > 10.0 && m.position().is_finite());
}

/// A step of 5e4 s at 20 m/s (1000 km): 3 s and 760 MB. Now refused at once: `refused` finds
/// the serialized state, grid included, as it was (no grid point generated, where a wall clock
/// would only have guessed); the longest step that is allowed holds one wheelbase of grid.
#[test]
fn a_long_step_is_refused_at_once_and_the_longest_allowed_holds_one_wheelbase() {
    let mut m = running();
    let message = discarded(&mut m, 5e4, "take steps of at most 500.0 s");
    assert!(message.contains("a step of 50000.0 s at a mean speed of 20.0 m/s would advance the road by 1000000.0 m"));
    let h = MAX_ADVANCE / 20.0;
    m.do_step(h).unwrap();
    let samples = m.road().unwrap().profile.state().samples.len();
    assert!(samples <= (6.5 / SPACING) as usize + 3, "{samples} grid points held");
    // Just past the bound: refused.
    discarded(&mut m, h * (1.0 + 1e-9), "one step may");
}

/// A run near the end of the road: a state holding the window there (building it by
/// driving would take 1000 steps of 10 km).
fn near_the_end(position: f64) -> RoadProfile {
    let mut m = started();
    let mut road = m.params.road().unwrap();
    let first = ((position - m.params.wheelbase - ORIGIN) / SPACING).floor() as u64;
    let state = ProfileState {
        rngs: [Rng::new(1, 0), Rng::new(1, 1)],
        processes: [0.0, 0.0],
        first,
        samples: vec![[0.0; 2]; 400].into(),
    };
    road.profile = Profile::from_state(road.profile.class(), 0.0, state).unwrap();
    (m.road, m.distance) = (Some(road), position);
    restored(&bytes(&m)).expect("a state at the end of the road is one the FMU can be in")
}

#[test]
fn the_front_axle_stops_at_the_end_of_the_road() {
    let mut m = near_the_end(MAX_DISTANCE - 30.0);
    m.do_step(1.0).unwrap();
    assert_eq!(m.get_real(vr::DISTANCE).unwrap(), MAX_DISTANCE - 10.0);
    refused(&mut m, 1.0, "beyond the end of the road at 10000000 m");
    m.do_step(0.5).unwrap();
    assert_eq!(m.get_real(vr::DISTANCE).unwrap(), MAX_DISTANCE);
    assert!(m.wheels().unwrap().iter().all(|q| q.is_finite()));
    refused(&mut m, 1e-3, "beyond the end of the road");
    m.set_real(vr::SPEED, 0.0).unwrap();
    m.do_step(1e6).unwrap();
}

/// The derivative of the speed is finite (the FMI layer checks that) but may be huge: the
/// speed it would reach during the step must stay in its range.
#[test]
fn a_speed_derivative_that_leaves_the_speed_range_is_refused() {
    let mut m = running();
    m.set_input_derivative(vr::SPEED, 1e300).unwrap();
    discarded(&mut m, 0.01, "beyond its maximum of 100 m/s");
    m.set_input_derivative(vr::SPEED, 8001.0).unwrap();
    discarded(&mut m, 0.01, "the speed would become 100.01 m/s");
    m.set_input_derivative(vr::SPEED, -1e300).unwrap();
    discarded(&mut m, 0.01, "reversing is not supported");
    m.set_input_derivative(vr::SPEED, 8000.0).unwrap();
    let before = m.position();
    m.do_step(0.01).unwrap();
    assert!((m.position() - before - 0.6).abs() < 1e-12, "{}", m.position() - before);
}

#[test]
fn states_the_fmu_cannot_be_in_are_refused() {
    let good = running();
    assert!(restored(&bytes(&good)).is_ok());
    // A configuration that has travelled cannot be written at all: a state before the run holds
    // no distance (and a run has its road from its start on).
    let mut hostile: Vec<(&str, RoadProfile)> = Vec::new();
    let mut with = |what, change: &dyn Fn(&mut RoadProfile)| {
        let mut m = good.clone();
        change(&mut m);
        hostile.push((what, m));
    };
    with("a window behind the axles", &|m| m.distance += 20.0);
    with("a window ahead of the axles", &|m| m.distance -= 5.0);
    with("beyond the end of the road", &|m| m.distance = 2.0 * MAX_DISTANCE);
    with("a huge distance cancelled by its compensation", &|m| (m.distance, m.compensation) = (1e300, -1e300));
    with("a compensation that is no rounding error", &|m| m.compensation = 2.0);
    with("a rear axle before the road's start", &|m| m.distance = -99.0);
    for (what, m) in hostile {
        let message = restored(&bytes(&m)).err().unwrap_or_else(|| panic!("{what}: accepted"));
        assert!(message.starts_with("the state"), "{what}: {message}");
    }
}

/// One bound for steps and restored states: every state a run reaches restores, and the
/// restored run goes on identically.
#[test]
fn every_state_a_run_reaches_is_restorable() {
    let mut m = RoadProfile::new();
    m.set_real(vr::WHEELBASE, 100.0).unwrap();
    m.start().unwrap();
    for k in 0..300 {
        // Ramps between speeds from 0 to 90 m/s over steps from 1 ms to 100 s.
        let (speed, next, h) = ((k % 11) as f64 * 9.0, ((k + 5) % 11) as f64 * 9.0, [0.001, 0.37, 2.0, 100.0][k % 4]);
        m.set_real(vr::SPEED, speed).unwrap();
        m.set_input_derivative(vr::SPEED, (next - speed) / h).unwrap();
        m.do_step(h).unwrap();
        let mut copy = restored(&bytes(&m)).unwrap_or_else(|e| panic!("step {k}: {e}"));
        assert_eq!(copy.wheels().unwrap(), m.wheels().unwrap());
    }
}

#[test]
fn a_serialized_state_continues_identically() {
    let mut a = started();
    for _ in 0..100 {
        a.do_step(0.01).unwrap();
    }
    let mut w = Writer::default();
    a.serialize(&mut w, true);
    let mut r = Reader::new(&w.0);
    let mut b = RoadProfile::deserialize(&mut r, true).unwrap();
    r.finish().unwrap();
    for _ in 0..100 {
        a.do_step(0.01).unwrap();
        b.do_step(0.01).unwrap();
        assert_eq!(a.wheels().unwrap(), b.wheels().unwrap());
    }
}

/// Each Real parameter of the XML has a field of its own, whose default is its start value.
#[test]
fn every_real_parameter_has_its_own_field_with_the_start_value() {
    let mut params = Params::default();
    for (k, &(vr, name, start)) in REAL_PARAMETERS.iter().enumerate() {
        let field = params.real(vr).unwrap_or_else(|| panic!("{name} has no field"));
        assert_eq!(*field, start, "{name}");
        *field = 1000.0 + k as f64;
    }
    for (k, &(vr, name, _)) in REAL_PARAMETERS.iter().enumerate() {
        assert_eq!(*params.real(vr).unwrap(), 1000.0 + k as f64, "{name} shares a field");
    }
}

/// The cam's ranges in the XML are the road crate's bounds of a cam: what the FMU takes as it
/// is set is what the crate builds a cam of (only the spacing against the half length is left
/// to initialization).
#[test]
fn the_cam_s_ranges_are_the_road_crate_s() {
    use road::cam::{EXPONENT, HALF_HEIGHT, HALF_LENGTH, SPACING};
    for (vr, bounds) in
        [(vr::CAM_A, HALF_LENGTH), (vr::CAM_B, HALF_HEIGHT), (vr::CAM_C, EXPONENT), (vr::CAM_SPACING, SPACING)]
    {
        let v = &VARIABLES[vr as usize];
        assert_eq!((v.min.unwrap(), v.max.unwrap()), bounds, "{}", v.name);
    }
}

/// With the cam, a run to the end of the road reads the cams' road up to its end and no
/// further: the last level stands beyond it.
#[test]
fn the_cam_reads_no_road_past_its_end() {
    let mut m = near_the_end(MAX_DISTANCE - 10.0);
    m.params.enveloping = crate::variables::Enveloping::TandemCam as i32;
    let mut road = m.params.road().unwrap();
    road.profile = m.road().unwrap().profile.clone();
    m.road = Some(road);
    m.do_step(10.0 / m.speed).unwrap();
    assert_eq!(m.position(), MAX_DISTANCE);
    assert!(m.wheels().unwrap().iter().all(|q| q.is_finite()));
    assert!(m.output_derivative(vr::Q1).unwrap().is_finite());
}
