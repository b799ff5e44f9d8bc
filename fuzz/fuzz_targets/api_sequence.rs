//! Random sequences of FMI calls with random arguments against one instance (and sometimes a
//! second one that receives its serialized states), through the exported C functions.
//!
//! Oracles: no panic (libFuzzer aborts on any, even one the C boundary catches), no crash or
//! hang, only defined statuses, every fmi2Error logged with the function's name, every
//! message safe for printf-like loggers, and every Real that fmi2GetReal returns with fmi2OK
//! finite; a step accepted only when the input derivatives keep q1–q4 in their declared ranges
//! over it (K23), and a step shorter than 1e-14 s never refused as fallen (K24).
#![no_main]

fuzz_harness::target!(vehicle_cargo);

use arbitrary::Arbitrary;
use fuzz_harness::{Num, Vr, When};
use libfuzzer_sys::fuzz_target;
use std::ffi::{c_char, CString};
use std::ptr;
use target::{api, observed, vr, Fmu, VARIABLES};
use vehicle_cargo::fmi::types::FmuStatePtr;

#[derive(Arbitrary, Debug)]
enum Op {
    SetupExperiment {
        start: Num,
        stop: Option<Num>,
        tolerance: Option<Num>,
    },
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    CancelStep,
    SetReal(Vec<(Vr, Num)>),
    GetReal(Vec<Vr>),
    SetInteger(Vec<(Vr, i32)>),
    GetInteger(Vec<Vr>),
    GetBoolean(Vec<Vr>),
    SetBoolean(Vec<(Vr, i32)>),
    GetString(Vec<Vr>),
    SetString(Vec<(Vr, u8)>),
    /// NULL arrays with a non-zero count, for each kind of array argument.
    NullArrays(u8, u16),
    DoStep {
        when: When,
        h: Num,
    },
    /// Many ordinary steps at once (so that runs get long).
    Steps {
        h: Num,
        count: u8,
        q: [Num; 4],
    },
    SetInputDerivatives(Vec<(Vr, i32, Num)>),
    GetOutputDerivatives(Vec<(Vr, i32)>),
    DirectionalDerivative {
        unknowns: Vec<Vr>,
        knowns: Vec<(Vr, Num)>,
    },
    GetState(u8),
    SetState(u8),
    FreeState(u8),
    /// Serialize a saved state, damage it (or not), and deserialize it in this or the other instance.
    Transfer {
        slot: u8,
        damage: Vec<(u16, u8)>,
        truncate: Option<u16>,
        other: bool,
    },
    Status {
        function: u8,
        kind: i32,
    },
    DebugLogging {
        on: bool,
        categories: Vec<u8>,
    },
    ReadEverything,
    /// modelType (1 + k % 2) and integrator (1 + k / 2 % 3): reaches the nonlinear mode and the
    /// adaptive integrator, and their refused pairing (nonlinear with exact).
    Mode(u8),
}

const CATEGORIES: [&str; 6] = ["logEvents", "logStatusWarning", "logStatusError", "logStatusFatal", "logAll", "%s%n"];

/// The road inputs, whose input derivatives ramp them over a step.
const ROAD: [&str; 4] = ["q1", "q2", "q3", "q4"];

/// The derivatives of q1–q4 pending for `fmu`'s next step, as far as the target knows them
/// (None after a restored state or a call that failed half-way: not known).
type Slopes = Option<[f64; 4]>;

fuzz_target!(|input: (String, Vec<Op>)| {
    let (name, ops) = input;
    let mut fmu = Fmu::new(&name);
    let mut other = Fmu::new("other %s%n");
    let mut slopes: Slopes = Some([0.0; 4]);
    for op in ops.into_iter().take(64) {
        run(&mut fmu, &mut other, &mut slopes, op);
    }
    fmu.assert_observations_finite("end");
    drop(fmu);
});

fn run(fmu: &mut Fmu, other: &mut Fmu, slopes: &mut Slopes, op: Op) {
    let c = fmu.c;
    // SAFETY: every pointer passed below is valid for its count (NULL ones only with a count
    // the FMU must refuse), and states are the FMU's own.
    unsafe {
        match op {
            Op::SetupExperiment { start, stop, tolerance } => {
                let tolerance = fuzz_harness::tolerance(tolerance);
                let s = api::fmi2SetupExperiment(
                    c,
                    tolerance.0 as i32,
                    tolerance.1,
                    start.value(),
                    stop.is_some() as i32,
                    stop.map_or(0.0, Num::value),
                );
                fuzz_harness::assert_tolerance_checked(
                    tolerance,
                    fmu.check(s, "fmi2SetupExperiment"),
                    "fmi2SetupExperiment",
                );
            }
            Op::EnterInitializationMode => {
                fmu.check(api::fmi2EnterInitializationMode(c), "fmi2EnterInitializationMode");
            }
            Op::ExitInitializationMode => {
                fmu.check(api::fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode");
            }
            Op::Terminate => {
                fmu.check(api::fmi2Terminate(c), "fmi2Terminate");
            }
            Op::Reset => {
                let s = fmu.check(api::fmi2Reset(c), "fmi2Reset");
                *slopes = (s == vehicle_cargo::fmi::types::Status::Ok).then_some([0.0; 4]);
            }
            Op::CancelStep => {
                fmu.check(api::fmi2CancelStep(c), "fmi2CancelStep");
            }
            Op::SetReal(pairs) => {
                let (vrs, values): (Vec<u32>, Vec<f64>) =
                    pairs.iter().map(|(v, x)| (v.get(VARIABLES.len()), x.value())).unzip();
                fmu.set_real(&vrs, &values);
            }
            Op::GetReal(vrs) => {
                let vrs: Vec<u32> = vrs.iter().map(|v| v.get(VARIABLES.len())).collect();
                let (s, values) = fmu.get_real(&vrs);
                if s == vehicle_cargo::fmi::types::Status::Ok {
                    assert!(values.iter().all(|v| v.is_finite()), "fmi2GetReal({vrs:?}) = {values:?}");
                }
            }
            Op::Mode(k) => {
                let values = [1 + (k % 2) as i32, 1 + (k / 2 % 3) as i32];
                fmu.set_integer(&[vr("modelType"), vr("integrator")], &values);
            }
            Op::SetInteger(pairs) => {
                let (vrs, values): (Vec<u32>, Vec<i32>) =
                    pairs.iter().map(|(v, x)| (v.get(VARIABLES.len()), *x)).unzip();
                fmu.set_integer(&vrs, &values);
            }
            Op::GetInteger(vrs) => {
                let vrs: Vec<u32> = vrs.iter().map(|v| v.get(VARIABLES.len())).collect();
                fmu.get_integer(&vrs);
            }
            Op::GetBoolean(vrs) => {
                let vrs: Vec<u32> = vrs.iter().map(|v| v.get(VARIABLES.len())).collect();
                let mut values = vec![0; vrs.len()];
                fmu.check(api::fmi2GetBoolean(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()), "fmi2GetBoolean");
            }
            Op::SetBoolean(pairs) => {
                let (vrs, values): (Vec<u32>, Vec<i32>) =
                    pairs.iter().map(|(v, x)| (v.get(VARIABLES.len()), *x)).unzip();
                fmu.check(api::fmi2SetBoolean(c, vrs.as_ptr(), vrs.len(), values.as_ptr()), "fmi2SetBoolean");
            }
            Op::GetString(vrs) => {
                let vrs: Vec<u32> = vrs.iter().map(|v| v.get(VARIABLES.len())).collect();
                let mut values: Vec<*const c_char> = vec![ptr::null(); vrs.len()];
                fmu.check(api::fmi2GetString(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()), "fmi2GetString");
            }
            Op::SetString(pairs) => {
                let owned: Vec<CString> =
                    pairs.iter().map(|(_, b)| CString::new(vec![b'a' + b % 26]).unwrap()).collect();
                let vrs: Vec<u32> = pairs.iter().map(|(v, _)| v.get(VARIABLES.len())).collect();
                let values: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
                fmu.check(api::fmi2SetString(c, vrs.as_ptr(), vrs.len(), values.as_ptr()), "fmi2SetString");
            }
            Op::NullArrays(which, n) => null_arrays(fmu, which, n.max(1) as usize),
            Op::DoStep { when, h } => {
                step(fmu, when.at(fmu.time().unwrap_or(0.0)), h.value(), slopes);
            }
            Op::Steps { h, count, q } => {
                let q = q.map(Num::value);
                for _ in 0..count % 32 {
                    fmu.set_real(&[vr("q1"), vr("q2"), vr("q3"), vr("q4")], &q);
                    let now = fmu.time();
                    if step(fmu, now.unwrap_or(0.0), h.value(), slopes) != vehicle_cargo::fmi::types::Status::Ok {
                        break;
                    }
                    fmu.assert_observations_finite("after a step");
                }
            }
            Op::SetInputDerivatives(triples) => {
                let vrs: Vec<u32> = triples.iter().map(|t| t.0.get(VARIABLES.len())).collect();
                let orders: Vec<i32> = triples.iter().map(|t| t.1).collect();
                let values: Vec<f64> = triples.iter().map(|t| t.2.value()).collect();
                let s = api::fmi2SetRealInputDerivatives(c, vrs.as_ptr(), vrs.len(), orders.as_ptr(), values.as_ptr());
                if fmu.check(s, "fmi2SetRealInputDerivatives") != vehicle_cargo::fmi::types::Status::Ok {
                    *slopes = None;
                } else if let Some(pending) = slopes {
                    for (&r, value) in vrs.iter().zip(values) {
                        if let Some(i) = ROAD.iter().position(|&q| vr(q) == r) {
                            pending[i] = value;
                        }
                    }
                }
            }
            Op::GetOutputDerivatives(pairs) => {
                let vrs: Vec<u32> = pairs.iter().map(|t| t.0.get(VARIABLES.len())).collect();
                let orders: Vec<i32> = pairs.iter().map(|t| t.1).collect();
                let mut values = vec![f64::NAN; vrs.len()];
                let s =
                    api::fmi2GetRealOutputDerivatives(c, vrs.as_ptr(), vrs.len(), orders.as_ptr(), values.as_mut_ptr());
                if fmu.check(s, "fmi2GetRealOutputDerivatives") == vehicle_cargo::fmi::types::Status::Ok {
                    assert!(values.iter().all(|v| v.is_finite()), "output derivatives {values:?}");
                }
            }
            Op::DirectionalDerivative { unknowns, knowns } => {
                let unknowns: Vec<u32> = unknowns.iter().map(|v| v.get(VARIABLES.len())).collect();
                let (known, dv): (Vec<u32>, Vec<f64>) =
                    knowns.iter().map(|(v, x)| (v.get(VARIABLES.len()), x.value())).unzip();
                fmu.directional_derivative(&unknowns, &known, &dv);
            }
            Op::GetState(slot) => {
                // Reuse an existing state (FMI's overwrite) or make a new one.
                let mut state: FmuStatePtr = match fmu.states.get(slot as usize % 4) {
                    Some(&s) if slot & 0x80 != 0 => s,
                    _ => ptr::null_mut(),
                };
                let reused = !state.is_null();
                let s = api::fmi2GetFMUstate(c, &mut state);
                fmu.check(s, "fmi2GetFMUstate");
                if !reused && !state.is_null() {
                    fmu.states.push(state);
                }
            }
            Op::SetState(slot) => {
                let state = fmu.states.get(slot as usize % 4.max(fmu.states.len())).copied().unwrap_or(ptr::null_mut());
                fmu.check(api::fmi2SetFMUstate(c, state), "fmi2SetFMUstate");
                *slopes = None;
            }
            Op::FreeState(slot) => {
                if !fmu.states.is_empty() {
                    let i = slot as usize % fmu.states.len();
                    let mut state = fmu.states.remove(i);
                    let s = api::fmi2FreeFMUstate(c, &mut state);
                    if fmu.check(s, "fmi2FreeFMUstate") != vehicle_cargo::fmi::types::Status::Ok {
                        // Refused (e.g. in a state that forbids it): still ours to free later.
                        fmu.states.push(state);
                    }
                }
            }
            Op::Transfer { slot, damage, truncate, other: to_other } => {
                let Some(&state) = fmu.states.get(slot as usize % fmu.states.len().max(1)) else { return };
                let target: &Fmu = if to_other { &*other } else { &*fmu };
                if !to_other {
                    *slopes = None;
                }
                if fmu.transfer(state, &damage, truncate, target) {
                    step(target, target.time().unwrap_or(0.0), 0.0025, &mut None);
                }
            }
            Op::Status { function, kind } => {
                let s = match function % 5 {
                    0 => {
                        let mut v = vehicle_cargo::fmi::types::Status::Ok;
                        api::fmi2GetStatus(c, kind, &mut v)
                    }
                    1 => {
                        let mut v = 0.0;
                        let s = api::fmi2GetRealStatus(c, kind, &mut v);
                        if s == vehicle_cargo::fmi::types::Status::Ok {
                            assert!(v.is_finite(), "last successful time {v}");
                        }
                        s
                    }
                    2 => {
                        let mut v = 0;
                        api::fmi2GetIntegerStatus(c, kind, &mut v)
                    }
                    3 => {
                        let mut v = 0;
                        api::fmi2GetBooleanStatus(c, kind, &mut v)
                    }
                    _ => {
                        let mut v: *const c_char = ptr::null();
                        api::fmi2GetStringStatus(c, kind, &mut v)
                    }
                };
                fmu.check(s, "fmi2Get*Status");
            }
            Op::DebugLogging { on, categories } => {
                let names: Vec<CString> =
                    categories.iter().take(6).map(|&i| CString::new(CATEGORIES[i as usize % 6]).unwrap()).collect();
                let pointers: Vec<*const c_char> = names.iter().map(|s| s.as_ptr()).collect();
                let s = api::fmi2SetDebugLogging(c, on as i32, pointers.len(), pointers.as_ptr());
                if !on {
                    // Errors may now go unlogged: that is what the host asked for.
                    fmu.errors_logged = false;
                }
                fmu.check(s, "fmi2SetDebugLogging");
            }
            Op::ReadEverything => {
                fmu.assert_observations_finite("read");
                let _ = observed();
            }
        }
    }
}

/// One fmi2DoStep; after a successful one every observed value must be finite, and the input
/// ramps it took (the derivatives pending, when known) must have stayed in q1–q4's ranges. A
/// step shorter than 1e-14 s (a master's rounding remainder) may be refused for its time, not
/// as a step the integrator could not make. The pending derivatives are spent by the step.
fn step(fmu: &Fmu, t: f64, h: f64, slopes: &mut Slopes) -> vehicle_cargo::fmi::types::Status {
    use vehicle_cargo::fmi::types::Status::{Ok, Warning};
    let road = ROAD.map(vr);
    // Read only where a step may be taken (the time is known), so the read changes nothing.
    let before = match (*slopes, fmu.time()) {
        (Some(pending), Some(_)) => match fmu.get_real(&road) {
            (Ok, q) => Some((pending, q)),
            _ => None,
        },
        _ => None,
    };
    // SAFETY: a live component.
    let s = unsafe { api::fmi2DoStep(fmu.c, t, h, 1) };
    if s != Ok && h > 0.0 && h < 1e-14 {
        let log = fmu.messages();
        assert!(!log.iter().any(|m| m.contains("fell to")), "a step of {h} s at {t} s refused as fallen: {log:?}");
    }
    let s = fmu.check(s, "fmi2DoStep");
    // Taken: OK, or Warning when the model left its range (docs/validity.md): a step either way.
    let taken = s == Ok || s == Warning;
    if taken {
        for (i, (pending, q)) in before.iter().flat_map(|(p, q)| p.iter().zip(q)).enumerate() {
            let (v, end) = (&VARIABLES[road[i] as usize], q + pending * h);
            let (lo, hi) = (v.min.unwrap_or(f64::NEG_INFINITY), v.max.unwrap_or(f64::INFINITY));
            assert!((lo..=hi).contains(&end), "{} ramped from {q} to {end} over a step of {h} s, accepted", v.name);
        }
        fmu.assert_observations_finite(&format!("after fmi2DoStep({t}, {h})"));
    }
    *slopes = taken.then_some([0.0; 4]).or(*slopes);
    s
}

/// A NULL array with count `n` for one of the functions that take arrays: must be fmi2Error.
unsafe fn null_arrays(fmu: &Fmu, which: u8, n: usize) {
    let c = fmu.c;
    let vrs = [0u32; 4];
    let n_ok = n.min(4);
    let mut reals = [0.0f64; 4];
    let mut ints = [0i32; 4];
    use vehicle_cargo::fmi::types::Status::Error;
    let s = match which % 14 {
        0 => api::fmi2GetReal(c, ptr::null(), n, reals.as_mut_ptr()),
        1 => api::fmi2GetReal(c, vrs.as_ptr(), n_ok, ptr::null_mut()),
        2 => api::fmi2SetReal(c, ptr::null(), n, reals.as_ptr()),
        3 => api::fmi2SetReal(c, vrs.as_ptr(), n_ok, ptr::null()),
        4 => api::fmi2GetInteger(c, vrs.as_ptr(), n_ok, ptr::null_mut()),
        5 => api::fmi2SetInteger(c, ptr::null(), n, ints.as_ptr()),
        6 => api::fmi2GetBoolean(c, vrs.as_ptr(), n_ok, ptr::null_mut()),
        7 => api::fmi2SetString(c, vrs.as_ptr(), n_ok, ptr::null()),
        8 => api::fmi2SetDebugLogging(c, 1, n, ptr::null()),
        9 => api::fmi2SetRealInputDerivatives(c, vrs.as_ptr(), n_ok, ptr::null(), reals.as_ptr()),
        10 => api::fmi2GetRealOutputDerivatives(c, vrs.as_ptr(), n_ok, ints.as_ptr(), ptr::null_mut()),
        11 => {
            api::fmi2GetDirectionalDerivative(c, vrs.as_ptr(), n_ok, ptr::null(), n, reals.as_ptr(), reals.as_mut_ptr())
        }
        12 => api::fmi2DeSerializeFMUstate(c, ptr::null(), n, ptr::null_mut()),
        _ => api::fmi2GetFMUstate(c, ptr::null_mut()),
    };
    let _ = &mut ints;
    assert_eq!(fmu.check(s, "a call with a NULL array"), Error, "a NULL array with count {n} was accepted ({which})");
}
