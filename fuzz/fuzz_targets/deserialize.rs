//! Random bytes into fmi2DeSerializeFMUstate: raw, wrapped in a valid header and checksum (a
//! hostile rather than a corrupted blob: the checksum only detects accidents), or a valid state
//! of a real run with fuzzed bytes written into it and its checksum recomputed. A state that is
//! accepted is restored and continued: every call may fail, but none may panic or hang, and
//! every Real read with fmi2OK must be finite.
#![no_main]

fuzz_harness::target!(vehicle_cargo);

use libfuzzer_sys::fuzz_target;
use std::ptr;
use std::sync::OnceLock;
use target::{api, vr, Fmu};
use vehicle_cargo::fmi::bytes::checksum;
use vehicle_cargo::fmi::types::{FmuStatePtr, Status};

const H: f64 = 0.0025;

/// Valid serialized states from every phase of a run (both suspensions, every integrator, both
/// model types: the nonlinear mode's state carries the adaptive integrator's next step).
fn bases() -> &'static [Vec<u8>] {
    static BASES: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    BASES.get_or_init(|| {
        let mut out = Vec::new();
        for (suspension, integrator, model) in [(1, 1, 1), (2, 1, 1), (1, 2, 1), (2, 2, 1), (1, 3, 2), (2, 3, 2)] {
            for phase in 0..5 {
                let fmu = Fmu::new("base");
                fmu.set_integer(
                    &[vr("rearSuspension"), vr("integrator"), vr("modelType")],
                    &[suspension, integrator, model],
                );
                if phase >= 1 {
                    // SAFETY: a live component.
                    unsafe {
                        api::fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 1, 10.0);
                        api::fmi2EnterInitializationMode(fmu.c);
                    }
                }
                if phase >= 2 {
                    fmu.set_real(&[vr("q1"), vr("q3")], &[0.01, -0.02]);
                    // SAFETY: a live component.
                    unsafe { api::fmi2ExitInitializationMode(fmu.c) };
                    for k in 0..8 {
                        fmu.do_step(k as f64 * H, H);
                    }
                    let (vrs, slopes) = ([vr("q2")], [0.5]);
                    // SAFETY: arrays of one element.
                    unsafe { api::fmi2SetRealInputDerivatives(fmu.c, vrs.as_ptr(), 1, [1].as_ptr(), slopes.as_ptr()) };
                }
                match phase {
                    3 => unsafe {
                        api::fmi2Terminate(fmu.c);
                    },
                    4 => {
                        fmu.do_step(1.0, H);
                    }
                    _ => {}
                }
                out.push(serialized(&fmu));
            }
        }
        out
    })
}

fn serialized(fmu: &Fmu) -> Vec<u8> {
    let mut state: FmuStatePtr = ptr::null_mut();
    let mut size = 0;
    // SAFETY: a live component, its own state, a buffer of the size it gives.
    unsafe {
        assert_eq!(api::fmi2GetFMUstate(fmu.c, &mut state), Status::Ok);
        assert_eq!(api::fmi2SerializedFMUstateSize(fmu.c, state, &mut size), Status::Ok);
        let mut bytes = vec![0u8; size];
        assert_eq!(api::fmi2SerializeFMUstate(fmu.c, state, bytes.as_mut_ptr().cast(), size), Status::Ok);
        assert_eq!(api::fmi2FreeFMUstate(fmu.c, &mut state), Status::Ok);
        bytes
    }
}

/// The blob's checksum made right again.
fn reseal(mut bytes: Vec<u8>) -> Vec<u8> {
    if bytes.len() >= 16 {
        let body = bytes.len() - 8;
        let sum = checksum(&bytes[..body]);
        bytes[body..].copy_from_slice(&sum.to_le_bytes());
    }
    bytes
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else { return };
    let blob = match mode % 4 {
        0 => rest.to_vec(),
        1 => {
            // Tag, format, GUID as the FMU writes them; the payload is the fuzz input.
            let base = &bases()[0];
            let guid_end = 8 + 4 + 8 + vehicle_cargo::package::GUID.len();
            let mut b = base[..guid_end].to_vec();
            b.extend_from_slice(&(rest.len() as u64).to_le_bytes());
            b.extend_from_slice(rest);
            b.extend_from_slice(&[0; 8]);
            reseal(b)
        }
        _ => {
            // A real state with fuzzed bytes written in: (base, then (offset, byte) pairs).
            let Some((&which, edits)) = rest.split_first() else { return };
            let mut b = bases()[which as usize % bases().len()].clone();
            let guid_end = 8 + 4 + 8 + vehicle_cargo::package::GUID.len() + 8;
            let payload = b.len() - 8 - guid_end;
            for pair in edits.chunks(3) {
                if let [hi, lo, value] = *pair {
                    let at = guid_end + (u16::from_le_bytes([lo, hi]) as usize) % payload;
                    b[at] = if mode % 4 == 2 { value } else { b[at] ^ value };
                }
            }
            reseal(b)
        }
    };
    if let Some(path) = std::env::var_os("FUZZ_DUMP_BLOB") {
        // For fuzz/regressions/deserialize/*.state, which xtask/tests/hardening/ replays.
        std::fs::write(path, &blob).unwrap();
    }
    continue_from(&blob);
});

fn continue_from(blob: &[u8]) {
    let fmu = Fmu::new("deserialize %s%n");
    let mut state: FmuStatePtr = ptr::null_mut();
    // SAFETY: a live component, a buffer of the length given, a NULL state to fill.
    let s = unsafe { api::fmi2DeSerializeFMUstate(fmu.c, blob.as_ptr().cast(), blob.len(), &mut state) };
    if fmu.check(s, "fmi2DeSerializeFMUstate") != Status::Ok {
        assert!(state.is_null(), "a refused blob produced a state");
        return;
    }
    assert!(!state.is_null());
    // SAFETY: the state this instance just made.
    let s = unsafe { api::fmi2SetFMUstate(fmu.c, state) };
    fmu.check(s, "fmi2SetFMUstate");
    fmu.assert_observations_finite("restored");
    if let Some(t) = fmu.time() {
        assert!(t.is_finite(), "restored time {t}");
        for k in 0..4 {
            // fmi2Warning is a step taken out of the model's range: its outputs count too.
            if !matches!(fmu.do_step(t + k as f64 * H, H), Status::Ok | Status::Warning) {
                break;
            }
            fmu.assert_observations_finite("stepped from a restored state");
        }
    }
    // What a host may do next: tune, switch, re-initialize, step. Errors are fine; panics not.
    fmu.set_real(&[vr("RF")], &[2e6]);
    fmu.set_integer(&[vr("rearSuspension")], &[2]);
    fmu.set_real(&[vr("Mc")], &[4000.0]);
    // SAFETY: a live component.
    unsafe {
        fmu.check(api::fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
        fmu.check(api::fmi2EnterInitializationMode(fmu.c), "fmi2EnterInitializationMode");
        fmu.check(api::fmi2ExitInitializationMode(fmu.c), "fmi2ExitInitializationMode");
    }
    if let Some(t) = fmu.time() {
        fmu.do_step(t, H);
    }
    fmu.assert_observations_finite("re-initialized");
    // SAFETY: the state this instance made, freed once.
    unsafe {
        fmu.check(api::fmi2SetFMUstate(fmu.c, state), "fmi2SetFMUstate");
        fmu.check(api::fmi2Reset(fmu.c), "fmi2Reset");
        let mut state = state;
        assert_eq!(api::fmi2FreeFMUstate(fmu.c, &mut state), Status::Ok);
    }
}
