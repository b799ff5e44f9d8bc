//! Serialized FMU states: empty, truncated, damaged, foreign and hostile blobs, refused.

use super::*;

/// A serialized state, in its layout: header (tag, format, GUID), payload, FNV-1a checksum.
pub(crate) struct Blob {
    pub(crate) header: Vec<u8>,
    pub(crate) payload: Vec<u8>,
}

impl Blob {
    pub(crate) fn parse(bytes: &[u8]) -> Blob {
        let guid = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
        let at = 8 + 4 + 8 + guid + 8;
        Blob { header: bytes[..at - 8].to_vec(), payload: bytes[at..bytes.len() - 8].to_vec() }
    }

    /// The same blob for this build's GUID (it changes with the variable table), resealed.
    pub(crate) fn for_this_build(bytes: &[u8]) -> Vec<u8> {
        if bytes.len() < 28 || &bytes[..8] != b"FMI2CSST" {
            return bytes.to_vec();
        }
        let mut blob = Blob::parse(bytes);
        blob.header.truncate(12);
        blob.header.extend_from_slice(&(GUID.len() as u64).to_le_bytes());
        blob.header.extend_from_slice(GUID.as_bytes());
        blob.build()
    }

    /// With a valid checksum: what a hostile (not a damaged) blob looks like.
    pub(crate) fn build(&self) -> Vec<u8> {
        let mut bytes = self.header.clone();
        bytes.extend_from_slice(&(self.payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&self.payload);
        let sum = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3));
        bytes.extend_from_slice(&sum.to_le_bytes());
        bytes
    }
}

/// Offsets of the payload's fields: fmi2's Snapshot (phase, error flag, time, stop time), then
/// the model's bytes (parameters, inputs, input derivatives; in the run then its state).
pub(crate) struct Layout {
    pub(crate) phase: usize,
    pub(crate) failed: usize,
    pub(crate) time: usize,
    pub(crate) stop: usize,
    pub(crate) inputs: usize,
    pub(crate) slopes: usize,
    pub(crate) valves: usize,
    /// Where the configuration ends: a running model's state begins here.
    pub(crate) configuration_end: usize,
    pub(crate) x: Option<usize>,
}

pub(crate) fn layout(payload: &[u8]) -> Layout {
    let u32_at = |at: usize| u32::from_le_bytes(payload[at..at + 4].try_into().unwrap()) as usize;
    let reals = 1 + 1 + 8 + 1 + 8;
    // The Real parameters, then one byte per enumeration parameter.
    let enumerations =
        VARIABLES.iter().filter(|v| v.value_type == ValueType::Enumeration && v.causality == Causality::Parameter);
    let inputs = reals + 4 + 8 * u32_at(reals) + enumerations.count();
    let slopes = inputs + 4 + 32;
    let road_velocities = slopes + 4 + 32;
    let valves = road_velocities + 4 + 32;
    let end = valves + 4 + 16;
    let x = (2..=3).contains(&payload[0]).then_some(end + 4);
    Layout {
        phase: 0,
        failed: 1,
        time: 2,
        stop: 11,
        inputs: inputs + 4,
        slopes: slopes + 4,
        valves: valves + 4,
        configuration_end: end,
        x,
    }
}

pub(crate) fn running_blob(rear: c_int) -> Vec<u8> {
    let fmu = Fmu::new("source");
    assert_eq!(fmu.set_integer(&[vr("rearSuspension")], &[rear]), OK);
    fmu.initialize(road(0.0));
    for k in 0..10 {
        assert_eq!(fmu.set_real(&INPUTS.map(vr), &road(k as f64 * H)), OK);
        assert_eq!(fmu.do_step(k as f64 * H, H), OK);
    }
    fmu.serialize()
}

/// Empty, truncated, damaged and foreign blobs (tests/capabilities.rs tries every byte): a
/// sample here, each refused by fmi2DeSerializeFMUstate with its name in the message.
#[test]
fn empty_truncated_corrupted_and_foreign_states_are_refused() {
    let bytes = running_blob(1);
    let fmu = Fmu::new("blobs");
    let mut foreign_guid = Blob::parse(&bytes);
    let at = foreign_guid.header.len() - GUID.len();
    foreign_guid.header[at + 1] ^= 1;
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 0x10;
    for (kind, blob) in [
        ("empty", Vec::new()),
        ("truncated", bytes[..bytes.len() - 1].to_vec()),
        ("truncated to the header", bytes[..40].to_vec()),
        ("a flipped bit", flipped),
        ("another GUID", foreign_guid.build()),
        ("zeros", vec![0; bytes.len()]),
        ("text", b"%s%n%s%n".repeat(40)),
    ] {
        fmu.clear_log();
        fmu.assert_refused(fmu.restore(&blob), &["fmi2DeSerializeFMUstate"]);
        assert_eq!(fmu.restore(&bytes), OK, "{kind}: the good blob is refused after a bad one");
    }
}

/// A foreign GUID that is not text (the fuzzer's find) is quoted byte for byte, escaped: the
/// message stays ASCII and says which byte it was, where lossy text put a replacement character.
#[test]
fn a_foreign_guid_that_is_not_text_is_quoted_escaped() {
    let mut blob = Blob::parse(&running_blob(1));
    let at = blob.header.len() - GUID.len();
    blob.header[at + 1] = 0xf0;
    let fmu = Fmu::new("blobs");
    let quoted = format!("belongs to GUID \"{{\\xf0{}\"", &GUID[2..]);
    fmu.assert_refused(fmu.restore(&blob.build()), &["fmi2DeSerializeFMUstate", &quoted]);
}

/// A blob with a valid checksum (hostile, or written by a buggy host) whose numbers are not
/// finite (K5): the FMU must refuse it, not run on NaN.
#[test]
fn a_hostile_state_with_non_finite_numbers_is_refused() {
    let bytes = running_blob(1);
    let blob = Blob::parse(&bytes);
    let l = layout(&blob.payload);
    let mut accepted = Vec::new();
    let fields = [
        ("time", l.time),
        ("stop time", l.stop),
        ("input q1", l.inputs),
        ("slope of q2", l.slopes + 8),
        ("valve_rr", l.valves + 8),
        ("state x[3]", l.x.unwrap() + 24),
    ];
    for (field, at) in fields {
        for bad in [f64::NAN, f64::INFINITY] {
            let mut hostile = Blob { header: blob.header.clone(), payload: blob.payload.clone() };
            hostile.payload[at..at + 8].copy_from_slice(&bad.to_le_bytes());
            let fmu = Fmu::new("hostile");
            if fmu.restore(&hostile.build()) == OK {
                let t = fmu.time().unwrap_or(0.0);
                let step = fmu.do_step(t, H);
                let (read, values) = fmu.get_real(&observed());
                let finite = values.iter().all(|v| v.is_finite());
                accepted.push(format!(
                    "{field} = {bad}: then fmi2DoStep {step}, fmi2GetReal {read} with all values finite: {finite}"
                ));
            }
        }
    }
    assert!(accepted.is_empty(), "hostile states accepted and run on: {accepted:#?}");
}

/// A blob whose phase is one fmi2GetFMUstate can never have saved (fatal, or stepFailed which
/// this FMU never enters: K4; the layer's phase codes stop at terminated), an error flag that is
/// neither 0 nor 1, or a phase that contradicts the model's bytes that follow it (K6: the phase
/// decides what of the model is read, so a running model's bytes after a configuring phase, or
/// the converse, do not parse): refused.
#[test]
fn a_hostile_state_with_an_impossible_phase_is_refused() {
    let bytes = running_blob(1);
    let blob = Blob::parse(&bytes);
    let l = layout(&blob.payload);
    let mut problems = Vec::new();
    let mut refused = |what: &str, payload: Vec<u8>| {
        let fmu = Fmu::new("phase");
        if fmu.restore(&Blob { header: blob.header.clone(), payload }.build()) == OK {
            // SAFETY: a live component.
            let reset = unsafe { (fmu.api.reset)(fmu.c) };
            problems.push(format!("{what} accepted (fmi2Reset then returns {reset})"));
        }
    };
    // (4 is FMI 2.0's stepFailed, a Co-Simulation instance's after a discarded step: legal.)
    for phase in [5u8, 6, 255] {
        let mut hostile = blob.payload.clone();
        hostile[l.phase] = phase;
        refused(&format!("phase {phase}"), hostile);
    }
    let mut hostile = blob.payload.clone();
    hostile[l.failed] = 2;
    refused("error flag 2", hostile);
    // A running model (with its states) in the phases before initialization.
    for phase in [0u8, 1] {
        let mut hostile = blob.payload.clone();
        hostile[l.phase] = phase;
        refused(&format!("a running model after phase {phase}"), hostile);
    }
    // And the converse: stepComplete with only a configuration.
    let mut hostile = blob.payload.clone();
    hostile.truncate(l.configuration_end);
    refused("stepComplete with a configuration alone", hostile);
    assert!(problems.is_empty(), "{problems:#?}");
}
