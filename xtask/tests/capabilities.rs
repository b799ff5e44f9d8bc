//! The FMI capabilities through the C ABI, driven as an importer drives them: FMU state (save,
//! restore, serialize into another instance), refusal of every damaged or foreign blob,
//! derivative errors, and the Co-Simulation state machine probed function by function in every
//! reachable state against the FMI 2.0 standard's table (section 4.2.4), which this file keeps
//! on its own rather than borrowing the FMU's.

mod common;

use std::f64::consts::PI;
use std::ops::Range;

use vehicle_cargo::fmi::Causality;
use vehicle_cargo::package::{GUID, VARIABLES};
use xtask::host::{FmuState, Instance, Library, LogRecord, Status, StatusKind, FMI2_FUNCTIONS};
use xtask::model::{vr, INPUTS, OUTPUTS};

/// The communication step of the default experiment.
const H: f64 = 0.0025;

/// A value reference no variable has.
const UNKNOWN_VR: u32 = 9999;

fn library() -> Library {
    Library::load(common::cdylib()).unwrap_or_else(|error| panic!("{error}"))
}

fn instance<'l>(library: &'l Library, name: &str) -> Instance<'l> {
    Instance::instantiate(library, name, GUID, true).unwrap_or_else(|rejected| panic!("{rejected}"))
}

/// A different sine under each wheel and an offset: excites heave, pitch and roll.
fn road(t: f64) -> [f64; 4] {
    let wave = |amplitude: f64, hz: f64, phase: f64| amplitude * (2.0 * PI * hz * t + phase).sin();
    [wave(0.01, 1.1, 0.0), wave(0.008, 2.7, 0.3), wave(0.006, 6.3, 1.0), wave(0.005, 11.9, 0.0) + 0.004]
}

/// Every output and local: what runs are compared on.
fn observed_vrs() -> Vec<u32> {
    VARIABLES.iter().filter(|v| matches!(v.causality, Causality::Output | Causality::Local)).map(|v| v.vr).collect()
}

fn reals(fmu: &Instance, vrs: &[u32]) -> Vec<f64> {
    let mut values = vec![0.0; vrs.len()];
    assert_eq!(fmu.get_real(vrs, &mut values), Status::Ok, "{:#?}", fmu.log());
    values
}

/// The outputs and locals as bits: runs that should be identical are compared exactly.
fn observe(fmu: &Instance) -> Vec<u64> {
    reals(fmu, &observed_vrs()).iter().map(|value| value.to_bits()).collect()
}

/// Instantiated → StepComplete at t = 0 (no stop time), at equilibrium for road(0).
fn initialize(fmu: &mut Instance) {
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &road(0.0)), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
}

/// Steps k of `steps` (each from t0 + k·H, road(k·H) held); the observations after each.
fn run_from(fmu: &mut Instance, t0: f64, steps: Range<usize>) -> Vec<Vec<u64>> {
    steps
        .map(|k| {
            assert_eq!(fmu.set_real(&INPUTS.map(vr), &road(k as f64 * H)), Status::Ok);
            let status = fmu.do_step(t0 + k as f64 * H, H);
            assert!(common::stepped(fmu, status), "step {k}: {status:?} {:#?}", fmu.log());
            observe(fmu)
        })
        .collect()
}

fn run(fmu: &mut Instance, steps: Range<usize>) -> Vec<Vec<u64>> {
    run_from(fmu, 0.0, steps)
}

/// What a saved state must carry besides states and time: RF changed mid-run, and an input
/// derivative pending for the next step.
fn tune(fmu: &mut Instance) {
    assert_eq!(fmu.set_real(&[vr("RF")], &[2e6]), Status::Ok);
    assert_eq!(fmu.set_real_input_derivatives(&[vr("q2")], &[1], &[0.4]), Status::Ok, "{:#?}", fmu.log());
}

/// A fresh instance's run: initialize, 40 steps, tune, then the observations of steps 40..80.
fn tuned_reference(library: &Library) -> Vec<Vec<u64>> {
    let mut fmu = instance(library, "reference");
    initialize(&mut fmu);
    run(&mut fmu, 0..40);
    tune(&mut fmu);
    run(&mut fmu, 40..80)
}

fn saved(fmu: &mut Instance) -> FmuState {
    fmu.get_fmu_state().unwrap_or_else(|status| panic!("fmi2GetFMUstate: {status:?} {:#?}", fmu.log()))
}

/// The log records of status Error whose message contains `text`.
fn errors_mentioning(log: &[LogRecord], text: &str) -> usize {
    log.iter().filter(|record| record.status == Status::Error && record.message.contains(text)).count()
}

/// `refused!(fmu, call, mentions)`: the call returned fmi2Error and an error record of the log
/// mentions `mentions`.
macro_rules! refused {
    ($fmu:ident, $call:expr, $mentions:expr) => {{
        let status = $call;
        assert_refused(&$fmu, status, $mentions)
    }};
}

#[track_caller]
fn assert_refused(fmu: &Instance, status: Status, mentions: &str) {
    assert_eq!(status, Status::Error);
    let log = fmu.log();
    assert!(errors_mentioning(&log, mentions) > 0, "no error record mentioning {mentions:?} in {log:#?}");
}

#[test]
fn fmu_state_round_trip_continues_bit_identically() {
    let library = library();
    let expected = tuned_reference(&library);
    let mut fmu = instance(&library, "saved");
    initialize(&mut fmu);
    run(&mut fmu, 0..40);
    tune(&mut fmu);
    let mut state = saved(&mut fmu);
    assert_eq!(run(&mut fmu, 40..80), expected, "fmi2GetFMUstate changed the run");

    // Move everything the state holds away from it: inputs, the tunable parameter, time.
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &[0.05; 4]), Status::Ok);
    assert_eq!(fmu.set_real(&[vr("RF")], &[8e6]), Status::Ok);
    assert_eq!(fmu.set_fmu_state(&state), Status::Ok, "{:#?}", fmu.log());
    assert_eq!(reals(&fmu, &INPUTS.map(vr)), road(39.0 * H), "inputs not restored");
    assert_eq!(reals(&fmu, &[vr("RF")]), [2e6], "RF not restored");
    assert_eq!(fmu.get_real_status(StatusKind::LastSuccessfulTime), (Status::Ok, 40.0 * H), "time not restored");
    // The first step after restoring uses the pending input derivative: a lost one shows here.
    assert_eq!(run(&mut fmu, 40..80), expected, "the restored state continued differently");

    // fmi2GetFMUstate into the existing state overwrites it in place.
    assert_eq!(fmu.update_fmu_state(&mut state), Status::Ok);
    let later = run(&mut fmu, 80..100);
    assert_eq!(fmu.set_fmu_state(&state), Status::Ok);
    assert_eq!(run(&mut fmu, 80..100), later);
    assert_eq!(fmu.free_fmu_state(state), Status::Ok);
}

#[test]
fn set_fmu_state_leaves_the_error_state_and_restores_a_saved_one() {
    let library = library();
    let mut reference = instance(&library, "reference");
    initialize(&mut reference);
    let expected = run(&mut reference, 0..20);

    let mut fmu = instance(&library, "errors");
    initialize(&mut fmu);
    run(&mut fmu, 0..10);
    let good = saved(&mut fmu);
    refused!(fmu, fmu.do_step(1.0, H), "currentCommunicationPoint");
    assert_eq!(fmu.do_step(10.0 * H, H), Status::Error, "stepped in the error state");
    let bad = fmu.get_fmu_state().expect("fmi2GetFMUstate is allowed in the error state");
    assert_eq!(fmu.set_fmu_state(&good), Status::Ok, "{:#?}", fmu.log());
    assert_eq!(run(&mut fmu, 10..20), expected[10..], "the run after leaving the error state differs");

    // The state machine's state is part of the FMU state: restoring `bad` restores the error.
    assert_eq!(fmu.set_fmu_state(&bad), Status::Ok);
    assert_eq!(fmu.do_step(10.0 * H, H), Status::Error, "a state saved in the error state stepped");
    assert_eq!(fmu.set_fmu_state(&good), Status::Ok);
    assert_eq!(run(&mut fmu, 10..20), expected[10..]);
    assert_eq!(fmu.free_fmu_state(good), Status::Ok);
    assert_eq!(fmu.free_fmu_state(bad), Status::Ok);
}

/// Serialized from a run tuned at step 40; the bytes.
fn serialized_tuned_state(library: &Library) -> Vec<u8> {
    let mut fmu = instance(library, "source");
    initialize(&mut fmu);
    run(&mut fmu, 0..40);
    tune(&mut fmu);
    let state = saved(&mut fmu);
    let bytes = fmu.serialize_fmu_state(&state).unwrap_or_else(|status| panic!("{status:?} {:#?}", fmu.log()));
    assert_eq!(fmu.free_fmu_state(state), Status::Ok);
    bytes
}

/// Deserializes `bytes` into `fmu` and makes it the current state.
fn restore(fmu: &mut Instance, bytes: &[u8]) {
    let state = fmu.deserialize_fmu_state(bytes).unwrap_or_else(|status| panic!("{status:?} {:#?}", fmu.log()));
    assert_eq!(fmu.set_fmu_state(&state), Status::Ok, "{:#?}", fmu.log());
    assert_eq!(fmu.free_fmu_state(state), Status::Ok);
}

#[test]
fn a_serialized_state_continues_identically_in_other_instances() {
    let library = library();
    let expected = tuned_reference(&library);
    let bytes = serialized_tuned_state(&library);

    // Into an instance that was only instantiated.
    let mut fresh = instance(&library, "fresh");
    restore(&mut fresh, &bytes);
    let again = saved(&mut fresh);
    assert_eq!(fresh.serialize_fmu_state(&again), Ok(bytes.clone()), "the restored state serializes differently");
    assert_eq!(fresh.free_fmu_state(again), Status::Ok);
    assert_eq!(run(&mut fresh, 40..80), expected, "continued differently in a fresh instance");

    // Into one running with leaf springs (another state layout) on other inputs.
    let mut leaf = instance(&library, "leaf");
    assert_eq!(leaf.set_integer(&[vr("rearSuspension")], &[2]), Status::Ok);
    initialize(&mut leaf);
    run(&mut leaf, 0..5);
    restore(&mut leaf, &bytes);
    assert_eq!(leaf.get_integer(&[vr("rearSuspension")], &mut [0]), Status::Ok);
    assert_eq!(run(&mut leaf, 40..80), expected, "continued differently in a running leaf-spring instance");
}

/// FNV-1a over 64 bits, which the serialized states end with (pinned by `Blob::parse`).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &byte| (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3))
}

/// A serialized FMU state in its documented layout: tag, format version, GUID, payload and a
/// checksum of all of that (u32 and u64 little-endian, byte strings with a u64 length).
#[derive(Clone)]
struct Blob {
    tag: [u8; 8],
    format: u32,
    guid: Vec<u8>,
    payload: Vec<u8>,
}

impl Blob {
    fn parse(bytes: &[u8]) -> Blob {
        let u64_at = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
        let length_at = |at: usize| usize::try_from(u64_at(at)).expect("a length");
        let payload_at = 20 + length_at(12);
        let end = payload_at + 8 + length_at(payload_at);
        assert_eq!(end + 8, bytes.len(), "the blob is not tag, version, GUID, payload, checksum");
        assert_eq!(u64_at(end), fnv1a(&bytes[..end]), "the checksum is not FNV-1a of the rest");
        let blob = Blob {
            tag: bytes[..8].try_into().unwrap(),
            format: u32::from_le_bytes(bytes[8..12].try_into().unwrap()),
            guid: bytes[20..payload_at].to_vec(),
            payload: bytes[payload_at + 8..end].to_vec(),
        };
        assert_eq!(blob.guid, GUID.as_bytes());
        assert_eq!(blob.build(), bytes, "the layout does not round-trip");
        blob
    }

    fn build(&self) -> Vec<u8> {
        let mut bytes = self.tag.to_vec();
        bytes.extend_from_slice(&self.format.to_le_bytes());
        for part in [&self.guid, &self.payload] {
            bytes.extend_from_slice(&(part.len() as u64).to_le_bytes());
            bytes.extend_from_slice(part);
        }
        let sum = fnv1a(&bytes);
        bytes.extend_from_slice(&sum.to_le_bytes());
        bytes
    }
}

/// Deterministic pseudo-random bytes (a 64-bit LCG).
fn noise(len: usize, seed: u64) -> Vec<u8> {
    let mut state = seed;
    (0..len)
        .map(|_| {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 56) as u8
        })
        .collect()
}

/// Every way a blob can be damaged or foreign, by kind.
fn bad_blobs(bytes: &[u8]) -> Vec<(&'static str, Vec<Vec<u8>>)> {
    let blob = Blob::parse(bytes);
    let flipped = (0..bytes.len())
        .flat_map(|at| {
            [0x01u8, 0x80, 0xff].map(|mask| {
                let mut damaged = bytes.to_vec();
                damaged[at] ^= mask;
                damaged
            })
        })
        .collect();
    let with = |change: &dyn Fn(&mut Blob)| {
        let mut other = blob.clone();
        change(&mut other);
        other.build()
    };
    let appended = |tail: &[u8]| [bytes, tail].concat();
    vec![
        ("empty", vec![Vec::new()]),
        ("truncated", (1..bytes.len()).map(|len| bytes[..len].to_vec()).collect()),
        ("one byte flipped", flipped),
        ("trailing bytes", vec![appended(&[0]), appended(&[0; 8]), appended(bytes)]),
        (
            "another FMU's GUID, valid checksum",
            vec![
                with(&|b| b.guid = b"{00000000-0000-0000-0000-000000000000}".to_vec()),
                with(&|b| b.guid.clear()),
                with(&|b| b.guid.truncate(b.guid.len() - 1)),
            ],
        ),
        ("another format version, valid checksum", vec![with(&|b| b.format += 1), with(&|b| b.format = 0)]),
        (
            "payload of another layout, valid checksum",
            vec![
                with(&|b| b.payload.truncate(b.payload.len() - 8)),
                with(&|b| b.payload.extend_from_slice(&[0; 8])),
                with(&|b| b.payload.clear()),
            ],
        ),
        ("another tag, valid checksum", vec![with(&|b| b.tag = *b"FMI2CSXX")]),
        ("not a state at all", vec![noise(bytes.len(), 1), noise(17, 2), [&blob.tag[..], &[0; 64]].concat()]),
    ]
}

#[test]
fn damaged_truncated_empty_and_foreign_blobs_are_refused_and_the_instance_recovers() {
    let library = library();
    let bytes = serialized_tuned_state(&library);
    let mut reference = instance(&library, "reference");
    initialize(&mut reference);
    let expected = run(&mut reference, 0..10);
    for (kind, blobs) in bad_blobs(&bytes) {
        let mut fmu = instance(&library, kind);
        initialize(&mut fmu);
        run(&mut fmu, 0..3);
        for (index, blob) in blobs.iter().enumerate() {
            let result = fmu.deserialize_fmu_state(blob);
            assert!(matches!(result, Err(Status::Error)), "{kind} #{index} ({} bytes): {result:?}", blob.len());
        }
        let log = fmu.log();
        let messages = errors_mentioning(&log, "fmi2DeSerializeFMUstate");
        assert_eq!(messages, blobs.len(), "{kind}: {} blobs refused, {messages} error messages", blobs.len());
        assert_eq!(fmu.do_step(3.0 * H, H), Status::Error, "{kind}: a refused blob did not move to the error state");
        // The good blob is still accepted, and after fmi2Reset the instance runs like a new one.
        restore(&mut fmu, &bytes);
        assert_eq!(fmu.reset(), Status::Ok);
        initialize(&mut fmu);
        assert_eq!(run(&mut fmu, 0..10), expected, "{kind}: the run after reset differs from a fresh one");
    }
}

#[test]
fn serialize_fmu_state_refuses_every_size_but_its_own() {
    let library = library();
    let mut fmu = instance(&library, "sizes");
    initialize(&mut fmu);
    run(&mut fmu, 0..3);
    let state = saved(&mut fmu);
    let size = fmu.serialized_fmu_state_size(&state).expect("fmi2SerializedFMUstateSize");
    let bytes = fmu.serialize_fmu_state(&state).expect("fmi2SerializeFMUstate");
    assert_eq!(bytes.len(), size);
    for wrong in [0, 1, size - 1, size + 1, 2 * size] {
        let mut buffer = vec![0u8; wrong];
        refused!(fmu, fmu.serialize_fmu_state_into(&state, &mut buffer), "size");
    }
    assert_eq!(errors_mentioning(&fmu.log(), "fmi2SerializeFMUstate"), 5);
    let mut buffer = vec![0u8; size];
    assert_eq!(fmu.serialize_fmu_state_into(&state, &mut buffer), Status::Ok, "serializing in the error state");
    assert_eq!(buffer, bytes);
    assert_eq!(fmu.free_fmu_state(state), Status::Ok);
}

/// A fresh instance three steps into the run.
fn running<'l>(library: &'l Library, name: &str) -> Instance<'l> {
    let mut fmu = instance(library, name);
    initialize(&mut fmu);
    run(&mut fmu, 0..3);
    fmu
}

#[test]
fn input_derivatives_of_order_other_than_one_or_of_non_inputs_are_refused() {
    let library = library();
    for order in [0, 2, 3, -1] {
        let mut fmu = running(&library, "order");
        let status = fmu.set_real_input_derivatives(&[vr("q1")], &[order], &[0.1]);
        refused!(fmu, status, &format!("order {order}"));
    }
    for name in ["floor_acc_z", "body_z", "RF", "Mc", "P10_static"] {
        let mut fmu = running(&library, name);
        let status = fmu.set_real_input_derivatives(&[vr(name)], &[1], &[0.1]);
        refused!(fmu, status, &format!("{name} is not an input"));
    }
    let mut fmu = running(&library, "unknown");
    refused!(fmu, fmu.set_real_input_derivatives(&[UNKNOWN_VR], &[1], &[0.1]), "fmi2SetRealInputDerivatives");
    let mut fmu = running(&library, "not finite");
    refused!(fmu, fmu.set_real_input_derivatives(&[vr("q3")], &[1], &[f64::NAN]), "q3");
    let mut fmu = running(&library, "good");
    assert_eq!(fmu.set_real_input_derivatives(&INPUTS.map(vr), &[1; 4], &[0.1, -0.2, 0.3, 0.0]), Status::Ok);
    assert_eq!(fmu.do_step(3.0 * H, H), Status::Ok);
}

#[test]
fn output_derivatives_of_order_other_than_one_or_of_non_outputs_are_refused() {
    let library = library();
    let outputs = OUTPUTS.map(vr);
    let mut fmu = running(&library, "good");
    let mut jerks = [0.0; OUTPUTS.len()];
    assert_eq!(fmu.get_real_output_derivatives(&outputs, &[1; OUTPUTS.len()], &mut jerks), Status::Ok);
    assert!(jerks.iter().all(|jerk| jerk.is_finite()) && jerks.iter().any(|&jerk| jerk != 0.0), "{jerks:?}");
    for order in [0, 2, 3, -1] {
        let mut fmu = running(&library, "order");
        let status = fmu.get_real_output_derivatives(&[vr("cargo2_acc_z")], &[order], &mut [0.0]);
        refused!(fmu, status, &format!("order {order}"));
    }
    for name in ["q1", "body_z", "RF", "P10_static"] {
        let mut fmu = running(&library, name);
        let status = fmu.get_real_output_derivatives(&[vr(name)], &[1], &mut [0.0]);
        refused!(fmu, status, &format!("{name} is not an output"));
    }
    let mut fmu = running(&library, "unknown");
    let status = fmu.get_real_output_derivatives(&[UNKNOWN_VR], &[1], &mut [0.0]);
    refused!(fmu, status, "fmi2GetRealOutputDerivatives");
}

#[test]
fn directional_derivatives_refuse_knowns_that_are_no_inputs_and_unknowns_that_are_no_results() {
    let library = library();
    let good_unknowns = [vr("floor_acc_z"), vr("body_z"), vr("P10_static")];
    for known in ["floor_acc_z", "wheel_fl_z_acc", "RF", "P10_static", "Ic_pitch"] {
        let mut fmu = running(&library, known);
        let status = fmu.get_directional_derivative(&good_unknowns, &[vr(known)], &[1.0], &mut [0.0; 3]);
        refused!(fmu, status, &format!("known {known} is not an input or a continuous state"));
    }
    for unknown in ["q1", "q4", "RF", "Mc"] {
        let mut fmu = running(&library, unknown);
        let status = fmu.get_directional_derivative(&[vr(unknown)], &[vr("q1")], &[1.0], &mut [0.0]);
        refused!(fmu, status, &format!("unknown {unknown} is not an output"));
    }
    for (unknowns, knowns) in [([UNKNOWN_VR], [vr("q1")]), ([vr("floor_acc_z")], [UNKNOWN_VR])] {
        let mut fmu = running(&library, "unknown vr");
        let status = fmu.get_directional_derivative(&unknowns, &knowns, &[1.0], &mut [0.0]);
        refused!(fmu, status, "unknown value reference");
    }
    let mut fmu = running(&library, "not finite");
    let status = fmu.get_directional_derivative(&good_unknowns, &[vr("q1")], &[f64::INFINITY], &mut [0.0; 3]);
    refused!(fmu, status, "dvKnown");
}

/// `d` (one column per known) against a central difference of the readings, per unknown.
#[track_caller]
fn assert_matches_central_difference(fmu: &mut Instance, unknowns: &[u32], base: [f64; 4]) -> Vec<Vec<f64>> {
    let delta = 1e-3;
    (0..4)
        .map(|j| {
            let mut d = vec![0.0; unknowns.len()];
            let status = fmu.get_directional_derivative(unknowns, &[INPUTS.map(vr)[j]], &[1.0], &mut d);
            assert_eq!(status, Status::Ok, "{:#?}", fmu.log());
            let mut read_at = |offset: f64| {
                let mut q = base;
                q[j] += offset;
                assert_eq!(fmu.set_real(&INPUTS.map(vr), &q), Status::Ok);
                reals(fmu, unknowns)
            };
            let (plus, minus) = (read_at(delta), read_at(-delta));
            assert_eq!(fmu.set_real(&INPUTS.map(vr), &base), Status::Ok);
            for (k, &unknown) in unknowns.iter().enumerate() {
                let fd = (plus[k] - minus[k]) / (2.0 * delta);
                // Linear: the difference is exact but for rounding (accelerations at an
                // equilibrium are zero up to it).
                let tolerance = 1e-8 * d[k].abs().max(fd.abs()) + 1e-6;
                assert!((fd - d[k]).abs() <= tolerance, "∂{}/∂q{}: {} vs difference {fd}", name(unknown), j + 1, d[k]);
            }
            d
        })
        .collect()
}

fn name(vr: u32) -> &'static str {
    VARIABLES.iter().find(|v| v.vr == vr).map_or("?", |v| v.name)
}

#[test]
fn directional_derivatives_follow_the_equilibrium_before_the_run_and_only_the_wheel_loads_feed_through() {
    let library = library();
    let unknowns = observed_vrs();
    let mut fmu = instance(&library, "derivatives");
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    let q = road(0.0);
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &q), Status::Ok);
    let columns = assert_matches_central_difference(&mut fmu, &unknowns, q);
    let body_z = unknowns.iter().position(|&u| u == vr("body_z")).unwrap();
    assert!(columns[0][body_z] > 0.05, "∂body_z/∂q1 = {} before the run", columns[0][body_z]);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok);

    run(&mut fmu, 0..20);
    let before = observe(&fmu);
    // Only the wheel loads and the wheels' accelerations feed through (∂wheel_load_i/∂q_i =
    // Kt_i, ∂wheel_i_z_acc/∂q_i = Kt_i/M_i): moving the inputs without stepping moves nothing
    // else, and the derivative says so exactly.
    let columns = assert_matches_central_difference(&mut fmu, &unknowns, road(19.0 * H));
    let corners = ["fl", "fr", "rl", "rr"];
    let start = |name: String| VARIABLES[vr(&name) as usize].start.unwrap();
    let feedthrough = |unknown: u32, j: usize| {
        let corner = corners[j];
        match name(unknown) {
            n if n == format!("wheel_load_{corner}") => start(format!("Kt{corner}")),
            n if n == format!("wheel_{corner}_z_acc") => start(format!("Kt{corner}")) / start(format!("M{corner}")),
            _ => 0.0,
        }
    };
    for (j, column) in columns.iter().enumerate() {
        for (&unknown, &d) in unknowns.iter().zip(column) {
            assert_eq!(d, feedthrough(unknown, j), "∂{}/∂q{} during the run", name(unknown), j + 1);
        }
    }
    let mut seeded = vec![1.0; unknowns.len()];
    let seed = [1.0, -0.5, 0.25, 2.0];
    let status = fmu.get_directional_derivative(&unknowns, &INPUTS.map(vr), &seed, &mut seeded);
    assert_eq!(status, Status::Ok);
    for (&unknown, &d) in unknowns.iter().zip(&seeded) {
        let expected: f64 = (0..4).map(|j| seed[j] * feedthrough(unknown, j)).sum();
        assert!((d - expected).abs() <= 1e-9 * expected.abs(), "{}: {d} vs {expected}", name(unknown));
    }
    assert_eq!(observe(&fmu), before, "fmi2GetDirectionalDerivative changed the outputs");

    // Asking does not disturb the run.
    let mut reference = instance(&library, "reference");
    initialize(&mut reference);
    let expected = run(&mut reference, 0..40);
    assert_eq!(run(&mut fmu, 20..40), expected[20..]);
}

// ---------------------------------------------------------------------------------------------
// The state machine.

/// The states of the FMI 2.0 Co-Simulation state machine an instance can be brought into (a
/// step never pends and never fails softly, so stepInProgress, stepFailed and stepCanceled are
/// unreachable; fatal too).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
}

/// How a probe reaches its state: the error state two ways.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Setup {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    ErrorWhileRunning,
    ErrorBeforeInitialization,
}

impl Setup {
    const ALL: [Setup; 6] = [
        Setup::Instantiated,
        Setup::InitializationMode,
        Setup::StepComplete,
        Setup::Terminated,
        Setup::ErrorWhileRunning,
        Setup::ErrorBeforeInitialization,
    ];

    fn state(self) -> State {
        match self {
            Setup::Instantiated => State::Instantiated,
            Setup::InitializationMode => State::InitializationMode,
            Setup::StepComplete => State::StepComplete,
            Setup::Terminated => State::Terminated,
            Setup::ErrorWhileRunning | Setup::ErrorBeforeInitialization => State::Error,
        }
    }

    /// Brings a fresh instance here; the FMU's current time.
    fn enter(self, fmu: &mut Instance) -> f64 {
        match self {
            Setup::Instantiated => return 0.0,
            Setup::ErrorBeforeInitialization => {
                assert_eq!(fmu.exit_initialization_mode(), Status::Error);
                return 0.0;
            }
            _ => {}
        }
        assert_eq!(fmu.setup_experiment(None, 0.0, Some(1.0)), Status::Ok);
        assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
        if self == Setup::InitializationMode {
            return 0.0;
        }
        assert_eq!(fmu.set_real(&INPUTS.map(vr), &road(0.0)), Status::Ok);
        assert_eq!(fmu.exit_initialization_mode(), Status::Ok);
        assert_eq!(fmu.do_step(0.0, H), Status::Ok);
        match self {
            Setup::Terminated => assert_eq!(fmu.terminate(), Status::Ok),
            Setup::ErrorWhileRunning => assert_eq!(fmu.do_step(0.5, H), Status::Error),
            _ => {}
        }
        H
    }

    /// A call allowed here that the error state refuses: after an fmi2Error it must fail.
    fn refused_in_error(self, fmu: &mut Instance, t: f64) -> Option<Status> {
        match self {
            Setup::Instantiated => Some(fmu.setup_experiment(None, 0.0, None)),
            Setup::InitializationMode => Some(fmu.exit_initialization_mode()),
            Setup::StepComplete => Some(fmu.do_step(t, H)),
            Setup::Terminated => Some(fmu.get_status(StatusKind::DoStepStatus).0),
            Setup::ErrorWhileRunning | Setup::ErrorBeforeInitialization => None,
        }
    }
}

/// Declares the `Function` enum and its `ALL` list from one list of names.
macro_rules! functions {
    ($($name:ident),* $(,)?) => {
        /// Every function of the API that takes an instance (fmi2Instantiate creates one;
        /// fmi2GetTypesPlatform and fmi2GetVersion take none and are checked separately).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        enum Function {
            $($name),*
        }

        impl Function {
            const ALL: [Function; [$(Function::$name),*].len()] = [$(Function::$name),*];
        }
    };
}

functions!(
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
);

impl Function {
    fn symbol(self) -> String {
        format!("fmi2{self:?}")
    }

    /// The FMI 2.0 standard's Co-Simulation table (section 4.2.4) for the reachable states;
    /// the Modelica Reference FMUs use the same masks. Where the footnotes restrict which
    /// variables may be set, the probes set only ones allowed everywhere the function is.
    fn allowed_in(self, state: State) -> bool {
        use Function::*;
        use State::*;
        let states: &[State] = match self {
            SetDebugLogging | FreeInstance | Reset => {
                &[Instantiated, InitializationMode, StepComplete, Terminated, Error]
            }
            GetFMUstate
            | SetFMUstate
            | FreeFMUstate
            | SerializedFMUstateSize
            | SerializeFMUstate
            | DeSerializeFMUstate => &[Instantiated, InitializationMode, StepComplete, Terminated, Error],
            SetupExperiment | EnterInitializationMode => &[Instantiated],
            ExitInitializationMode => &[InitializationMode],
            Terminate | DoStep => &[StepComplete],
            GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => {
                &[InitializationMode, StepComplete, Terminated, Error]
            }
            SetReal | SetInteger | SetBoolean | SetString | SetRealInputDerivatives => {
                &[Instantiated, InitializationMode, StepComplete]
            }
            GetRealOutputDerivatives => &[StepComplete, Terminated, Error],
            CancelStep => &[],
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
                &[StepComplete, Terminated]
            }
        };
        states.contains(&state)
    }

    /// Calls the function once on `fmu` (whose time is `t`). FMU-state functions that need a
    /// state first take one with fmi2GetFMUstate, which every state allows.
    fn call(self, fmu: &mut Instance, t: f64) -> Status {
        use Function::*;
        let q1 = vr("q1");
        let acc = vr("floor_acc_z");
        match self {
            SetDebugLogging => fmu.set_debug_logging(true, &["logEvents", "logStatusError"]),
            FreeInstance => unreachable!("probed by dropping the instance"),
            SetupExperiment => fmu.setup_experiment(None, 0.0, Some(1.0)),
            EnterInitializationMode => fmu.enter_initialization_mode(),
            ExitInitializationMode => fmu.exit_initialization_mode(),
            Terminate => fmu.terminate(),
            Reset => fmu.reset(),
            GetReal => fmu.get_real(&[acc, vr("RF")], &mut [0.0; 2]),
            GetInteger => fmu.get_integer(&[vr("rearSuspension")], &mut [0]),
            // The model has no Boolean or String variables: empty calls probe the state alone.
            GetBoolean => fmu.get_boolean(&[], &mut []),
            GetString => fmu.get_string(&[], &mut []),
            SetReal => fmu.set_real(&[q1], &[0.001]),
            SetInteger => fmu.set_integer(&[], &[]),
            SetBoolean => fmu.set_boolean(&[], &[]),
            SetString => fmu.set_string(&[], &[]),
            GetFMUstate => match fmu.get_fmu_state() {
                Ok(state) => {
                    assert_eq!(fmu.free_fmu_state(state), Status::Ok);
                    Status::Ok
                }
                Err(status) => status,
            },
            SetFMUstate => {
                let state = saved(fmu);
                let status = fmu.set_fmu_state(&state);
                let _ = fmu.free_fmu_state(state);
                status
            }
            FreeFMUstate => {
                let state = saved(fmu);
                fmu.free_fmu_state(state)
            }
            SerializedFMUstateSize => {
                let state = saved(fmu);
                let status = fmu.serialized_fmu_state_size(&state).err().unwrap_or(Status::Ok);
                let _ = fmu.free_fmu_state(state);
                status
            }
            SerializeFMUstate => {
                let state = saved(fmu);
                let size = fmu.serialized_fmu_state_size(&state).expect("fmi2SerializedFMUstateSize");
                let status = fmu.serialize_fmu_state_into(&state, &mut vec![0; size]);
                let _ = fmu.free_fmu_state(state);
                status
            }
            DeSerializeFMUstate => {
                let state = saved(fmu);
                let bytes = fmu.serialize_fmu_state(&state).expect("fmi2SerializeFMUstate");
                let _ = fmu.free_fmu_state(state);
                match fmu.deserialize_fmu_state(&bytes) {
                    Ok(state) => {
                        assert_eq!(fmu.free_fmu_state(state), Status::Ok);
                        Status::Ok
                    }
                    Err(status) => status,
                }
            }
            GetDirectionalDerivative => fmu.get_directional_derivative(&[acc], &[q1], &[1.0], &mut [0.0]),
            SetRealInputDerivatives => fmu.set_real_input_derivatives(&[q1], &[1], &[0.1]),
            GetRealOutputDerivatives => fmu.get_real_output_derivatives(&[acc], &[1], &mut [0.0]),
            DoStep => fmu.do_step(t, H),
            CancelStep => fmu.cancel_step(),
            GetStatus => fmu.get_status(StatusKind::DoStepStatus).0,
            GetRealStatus => fmu.get_real_status(StatusKind::LastSuccessfulTime).0,
            GetIntegerStatus => fmu.get_integer_status(StatusKind::PendingStatus).0,
            GetBooleanStatus => fmu.get_boolean_status(StatusKind::Terminated).0,
            GetStringStatus => fmu.get_string_status(StatusKind::PendingStatus).0,
        }
    }
}

#[test]
fn every_function_in_every_state_errs_exactly_where_the_standard_forbids_it() {
    let library = library();
    let symbols: Vec<String> = Function::ALL.iter().map(|f| f.symbol()).collect();
    for symbol in &symbols {
        assert!(FMI2_FUNCTIONS.contains(&symbol.as_str()), "{symbol} is no FMI 2.0 function");
    }
    let mut mismatches = Vec::new();
    for setup in Setup::ALL {
        for function in Function::ALL {
            let mut fmu = instance(&library, &format!("{function:?} in {setup:?}"));
            let t = setup.enter(&mut fmu);
            assert_eq!(library.types_platform(), "default");
            assert_eq!(library.version(), "2.0");
            if function == Function::FreeInstance {
                drop(fmu); // must not crash in any state
                continue;
            }
            let illegal_before = errors_mentioning(&fmu.log(), "illegal call sequence");
            let status = function.call(&mut fmu, t);
            let log = fmu.log();
            let illegal = errors_mentioning(&log, "illegal call sequence") - illegal_before;
            let allowed = function.allowed_in(setup.state());
            let what = format!("{} in {setup:?}: {status:?}", function.symbol());
            if allowed {
                if !matches!(status, Status::Ok | Status::Warning | Status::Discard) || illegal > 0 {
                    mismatches.push(format!("{what}, but the standard allows it; log {log:#?}"));
                }
            } else if status != Status::Error || illegal != 1 {
                mismatches.push(format!("{what}, {illegal} 'illegal call sequence' messages; expected fmi2Error"));
            } else if errors_mentioning(&log, &format!("{}: illegal call sequence", function.symbol())) == 0 {
                mismatches.push(format!("{what}: the message does not name the function: {log:#?}"));
            } else if let Some(after) = setup.refused_in_error(&mut fmu, t) {
                if after != Status::Error {
                    mismatches.push(format!("{what}, then the instance was not in the error state ({after:?})"));
                }
            }
        }
    }
    assert!(mismatches.is_empty(), "{} mismatches:\n{}", mismatches.len(), mismatches.join("\n"));
}

#[test]
fn status_queries_answer_where_allowed() {
    let library = library();
    for setup in [Setup::StepComplete, Setup::Terminated] {
        let mut fmu = instance(&library, "status");
        let t = setup.enter(&mut fmu);
        assert_eq!(fmu.get_status(StatusKind::DoStepStatus), (Status::Ok, Status::Ok), "{setup:?}");
        assert_eq!(fmu.get_real_status(StatusKind::LastSuccessfulTime), (Status::Ok, t), "{setup:?}");
        assert_eq!(fmu.get_boolean_status(StatusKind::Terminated), (Status::Ok, false), "{setup:?}");
        // Nothing pends, so the pending-status kinds have no answer: fmi2Discard, not an error.
        assert_eq!(fmu.get_integer_status(StatusKind::PendingStatus).0, Status::Discard, "{setup:?}");
        assert_eq!(fmu.get_string_status(StatusKind::PendingStatus).0, Status::Discard, "{setup:?}");
        assert_eq!(fmu.get_status(StatusKind::PendingStatus).0, Status::Discard, "{setup:?}");
        assert_eq!(fmu.do_step(t, H) == Status::Ok, setup == Setup::StepComplete, "{:#?}", fmu.log());
    }
}

#[test]
fn reset_from_every_state_then_a_new_run_equals_a_fresh_instance() {
    let library = library();
    let mut reference = instance(&library, "reference");
    initialize(&mut reference);
    let expected = run(&mut reference, 0..20);
    for setup in Setup::ALL {
        let mut fmu = instance(&library, &format!("{setup:?}"));
        // Start values that reset must undo.
        assert_eq!(fmu.set_real(&[vr("Mc"), vr("RF"), vr("P10")], &[5000.0, 2e6, 0.7e6]), Status::Ok);
        assert_eq!(fmu.set_integer(&[vr("rearSuspension")], &[2]), Status::Ok);
        let t = setup.enter(&mut fmu);
        assert_eq!(fmu.reset(), Status::Ok, "{setup:?}: {:#?}", fmu.log());
        assert_eq!(fmu.do_step(t, H), Status::Error, "{setup:?}: stepped right after reset");
        assert_eq!(fmu.reset(), Status::Ok);
        initialize(&mut fmu);
        assert_eq!(reals(&fmu, &[vr("Mc"), vr("RF"), vr("P10")]), [3000.0, 0.5e6, 0.57e6], "{setup:?}");
        assert_eq!(run(&mut fmu, 0..20), expected, "{setup:?}: the run after reset differs");
    }
}

#[test]
fn a_start_time_of_five_is_honoured_and_the_stop_time_is_not_passed() {
    let library = library();
    let mut reference = instance(&library, "reference");
    initialize(&mut reference);
    let expected = run(&mut reference, 0..20);

    let (start, stop) = (5.0, 5.0 + 20.0 * H);
    let mut fmu = instance(&library, "late");
    assert_eq!(fmu.setup_experiment(Some(1e-6), start, Some(stop)), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &road(0.0)), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok);
    let state = saved(&mut fmu);
    refused!(fmu, fmu.do_step(0.0, H), "currentCommunicationPoint");
    assert_eq!(fmu.set_fmu_state(&state), Status::Ok);
    assert_eq!(run_from(&mut fmu, start, 0..20), expected, "the model is time-invariant");
    let (status, last) = fmu.get_real_status(StatusKind::LastSuccessfulTime);
    assert_eq!(status, Status::Ok);
    assert!((last - stop).abs() < 1e-12, "{last}");
    refused!(fmu, fmu.do_step(last, H), "stop time");

    // A step that would end half a step past the stop time is refused too.
    assert_eq!(fmu.set_fmu_state(&state), Status::Ok);
    run_from(&mut fmu, start, 0..19);
    refused!(fmu, fmu.do_step(start + 19.0 * H, 1.5 * H), "stop time");
    assert_eq!(fmu.free_fmu_state(state), Status::Ok);

    let mut backwards = instance(&library, "backwards");
    refused!(backwards, backwards.setup_experiment(None, start, Some(start - 1.0)), "stopTime");
}

#[test]
fn fixed_parameters_are_refused_after_initialization_and_rf_is_tunable() {
    let library = library();
    for (name, setup) in [("Mc", Setup::StepComplete), ("P10", Setup::StepComplete), ("Mc", Setup::Terminated)] {
        let mut fmu = instance(&library, name);
        let t = setup.enter(&mut fmu);
        let mentions = if setup == Setup::Terminated { "illegal call sequence" } else { name };
        refused!(fmu, fmu.set_real(&[vr(name)], &[4000.0]), mentions);
        assert_eq!(fmu.do_step(t, H), Status::Error, "{name}: stepped after the refusal");
    }
    for integer in ["rearSuspension", "integrator"] {
        let mut fmu = instance(&library, integer);
        Setup::StepComplete.enter(&mut fmu);
        refused!(fmu, fmu.set_integer(&[vr(integer)], &[1]), integer);
    }
    // In initialization mode a fixed parameter still takes effect.
    let mut fmu = instance(&library, "init");
    Setup::InitializationMode.enter(&mut fmu);
    let light = reals(&fmu, &[vr("P10_static")])[0];
    assert_eq!(fmu.set_real(&[vr("Mc")], &[5000.0]), Status::Ok);
    assert!(reals(&fmu, &[vr("P10_static")])[0] > light, "Mc set in initialization mode had no effect");

    // RF between steps: accepted, read back, and it changes the response from the next step on.
    let mut fixed = running(&library, "fixed RF");
    let mut tuned = running(&library, "tuned RF");
    assert_eq!(tuned.set_real(&[vr("RF")], &[8e6]), Status::Ok);
    assert_eq!(reals(&tuned, &[vr("RF")]), [8e6]);
    // The state is continuous (the pressure rates, derivatives of the states, follow RF at once).
    let states: Vec<u32> = vehicle_cargo::package::STATES.iter().map(|s| s.state).collect();
    assert_eq!(reals(&tuned, &states), reals(&fixed, &states), "RF changed the state itself");
    let (a, b) = (run(&mut fixed, 3..60), run(&mut tuned, 3..60));
    assert_ne!(a.last(), b.last(), "RF = 8e6 did not change the response");
}
