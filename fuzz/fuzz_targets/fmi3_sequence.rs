//! FMI 3.0: random call sequences against a Co-Simulation and a Model Exchange instance of
//! VehicleCargo's `fmi3*` functions (and a Co-Simulation one with eventModeUsed, refused): the
//! life cycle in any order, Float64, Int32 and Int64 get/set with any value and any `nValues`,
//! steps, ME's states, derivatives, event indicators (arrays of any size, and as Float64
//! variables) and time, FMU states saved, restored and serialized (damaged or not) into the
//! instance of the other interface, directional and adjoint derivatives with seeds of any size,
//! and FMI 2.0 handles (a component, an FMU state) passed to FMI 3.0 functions.
//!
//! Oracles: no panic, crash, hang or ASAN report; no fmi3Fatal; every fmi3Error logged with
//! the function's name (unless the handle is not an FMI 3.0 instance: then there is no one to
//! log to); every Float64 value, state, derivative, sensitivity and `lastSuccessfulTime`
//! returned with fmi3OK finite; a count that does not match refused; an intact serialized
//! state accepted; foreign handles refused.
#![no_main]

fuzz_harness::target!(vehicle_cargo);

use arbitrary::Arbitrary;
use fuzz_harness::fmi2::types::Status;
use fuzz_harness::fmi2::ContinuousStates;
use fuzz_harness::fmu_host::log::record3;
use fuzz_harness::fmu_host::Log;
use fuzz_harness::{check_log, check_status, euler_step, observed, MeCalls, Num, StateCalls, StateOp, Vr, When};
use libfuzzer_sys::fuzz_target;
use std::ffi::{c_void, CString};
use std::ptr;
use target::{vr, GUID, VARIABLES};
use vehicle_cargo::fmi3_exports as api;

/// The number of continuous states.
const NX: usize = <vehicle_cargo::vehicle_cargo::VehicleCargo as ContinuousStates>::STATES.len();
/// The number of event indicators, FMI 3.0's Float64 variables after `time`.
const NZ: usize = <vehicle_cargo::vehicle_cargo::VehicleCargo as ContinuousStates>::EVENT_INDICATORS;
/// FMI 3.0's `time`, appended after the FMI 2.0 variables.
const TIME: u32 = VARIABLES.len() as u32;

type Ptr = *mut c_void;

/// One FMI 3.0 instance with its logger; freed with its saved states when dropped.
struct Fmu3 {
    c: Ptr,
    log: Box<Log>,
    states: Vec<Ptr>,
    errors_logged: bool,
    /// The time an ME host last set (or initialization's start).
    t: f64,
}

impl Fmu3 {
    /// A new instance; Co-Simulation with `event_mode_used` must be refused (hasEventMode is
    /// false), with a logged reason, and gives None.
    fn new(name: &str, model_exchange: bool, event_mode_used: bool) -> Option<Fmu3> {
        let log: Box<Log> = Box::default();
        let env = log.environment();
        // SAFETY: the host's fmi3LogMessageCallback, whose status is the C int of fmi3Status.
        let logger =
            unsafe { std::mem::transmute::<_, fmi3::types::LogMessage>(record3 as unsafe extern "C" fn(_, _, _, _)) };
        let (name, token) = (CString::new(name).unwrap(), CString::new(GUID).unwrap());
        let (n, t) = (name.as_ptr(), token.as_ptr());
        // SAFETY: valid strings, a logger and environment that outlive the instance.
        let c = unsafe {
            match model_exchange {
                true => api::fmi3InstantiateModelExchange(n, t, ptr::null(), false, false, env, Some(logger)),
                false => api::fmi3InstantiateCoSimulation(
                    n,
                    t,
                    ptr::null(),
                    false,
                    false,
                    event_mode_used,
                    false,
                    ptr::null(),
                    0,
                    env,
                    Some(logger),
                    None,
                ),
            }
        };
        if event_mode_used && !model_exchange {
            assert!(c.is_null() && check_log(&log, "fmi3", None) > 0, "eventModeUsed accepted, or refused silently");
            return None;
        }
        assert!(!c.is_null(), "fmi3Instantiate* refused a valid call");
        check_log(&log, "fmi3", None);
        Some(Fmu3 { c, log, states: Vec::new(), errors_logged: true, t: 0.0 })
    }

    #[track_caller]
    fn check(&self, s: Status, what: &str) -> Status {
        check_status(&self.log, "fmi3", None, self.errors_logged, s, what)
    }

    /// fmi3GetFloat64 of `vrs` into exactly `nv` values; with fmi3OK all finite.
    #[track_caller]
    fn get_float64(&self, vrs: &[u32], nv: usize) -> Status {
        let mut v = vec![f64::NAN; nv];
        // SAFETY: arrays of their lengths.
        let s = unsafe { api::fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), nv) };
        let s = self.check(s, "fmi3GetFloat64");
        if s == Status::Ok {
            assert_eq!(nv, vrs.len(), "nValues {nv} accepted for {} value references", vrs.len());
            assert_finite(&v, "fmi3GetFloat64");
        }
        s
    }

    #[track_caller]
    fn assert_observations_finite(&self) {
        let mut vrs = observed(&VARIABLES);
        vrs.push(TIME);
        vrs.extend(TIME + 1..=TIME + NZ as u32);
        self.get_float64(&vrs, vrs.len());
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        // SAFETY: states and instance are ours and freed once.
        unsafe {
            for mut s in std::mem::take(&mut self.states) {
                let _ = api::fmi3FreeFMUState(self.c, &mut s);
            }
            api::fmi3FreeInstance(self.c);
        }
    }
}

#[track_caller]
fn assert_finite(values: &[f64], what: &str) {
    assert!(values.iter().all(|v| v.is_finite()), "{what} = {values:?} with fmi3OK");
}

/// The calls that take only the instance.
const CALLS: [(&str, unsafe extern "C" fn(Ptr) -> Status); 6] = [
    ("fmi3ExitInitializationMode", api::fmi3ExitInitializationMode),
    ("fmi3EnterEventMode", api::fmi3EnterEventMode),
    ("fmi3EnterStepMode", api::fmi3EnterStepMode),
    ("fmi3EnterContinuousTimeMode", api::fmi3EnterContinuousTimeMode),
    ("fmi3Terminate", api::fmi3Terminate),
    ("fmi3Reset", api::fmi3Reset),
];

const STATE_CALLS: StateCalls = StateCalls {
    get: ("fmi3GetFMUState", api::fmi3GetFMUState),
    set: ("fmi3SetFMUState", api::fmi3SetFMUState),
    free: ("fmi3FreeFMUState", api::fmi3FreeFMUState),
};

/// A count argument: the right one or off by a few.
#[derive(Arbitrary, Debug, Clone, Copy)]
struct Off(i8);

impl Off {
    fn of(self, n: usize) -> usize {
        match self.0 {
            -128..=-1 => n.saturating_sub((self.0 as i32).unsigned_abs() as usize % 4),
            0..=100 => n,
            _ => n + self.0 as usize % 4,
        }
    }
}

#[derive(Arbitrary, Debug, Clone, Copy)]
enum Array {
    States,
    Derivatives,
    Nominals,
    EventIndicators,
}

#[derive(Arbitrary, Debug)]
enum Op {
    EnterInitializationMode {
        start: Num,
        stop: Option<Num>,
        tolerance: Option<Num>,
    },
    /// One of [`CALLS`].
    Call(u8),
    UpdateDiscreteStates,
    CompletedIntegratorStep,
    SetTime(When),
    SetFloat64(Vec<(Vr, Num)>, Off),
    GetFloat64(Vec<Vr>, Off),
    SetInt64(Vec<(Vr, i64)>, Off),
    GetInt64(Vec<Vr>, Off),
    SetInt32(Vec<(Vr, i32)>, Off),
    /// modelType (1 + k % 2) and integrator (1 + k / 2 % 3), as Int64 (they are enumerations).
    Mode(u8),
    DoStep {
        when: When,
        h: Num,
    },
    Steps {
        h: Num,
        count: u8,
        q: [Num; 4],
    },
    /// Explicit Euler steps of h through ME's calls.
    Euler {
        h: Num,
        count: u8,
    },
    Get(Array, Off),
    SetStates {
        values: Vec<Num>,
        perturb: Option<(u8, Num)>,
        n: Off,
    },
    Derivative {
        adjoint: bool,
        unknowns: Vec<Vr>,
        knowns: Vec<Vr>,
        seed: Vec<Num>,
        n_seed: Off,
        n_out: Off,
    },
    OutputDerivatives(Vec<(Vr, i32)>, Off),
    /// FMU states; a transfer goes to this instance (`to` even) or the other interface's.
    State(StateOp),
    /// An FMI 2.0 component or FMU state, or a freed FMI 3.0 state, where FMI 3.0 wants its own.
    Foreign(u8),
    DebugLogging(bool),
    ReadEverything,
    /// The next operations go to the other instance.
    Switch,
}

#[derive(Arbitrary, Debug)]
struct Input {
    event_mode_used: bool,
    ops: Vec<Op>,
}

/// The two FMI 3.0 instances (Co-Simulation, Model Exchange), which one is driven, and an FMI
/// 2.0 instance whose handles are passed where FMI 3.0 wants its own.
struct Run {
    fmus: [Fmu3; 2],
    me: usize,
    fmi2: target::Fmu,
}

fuzz_target!(|input: Input| {
    if input.event_mode_used {
        assert!(Fmu3::new("event mode", false, true).is_none());
    }
    let fmus = [Fmu3::new("cs %s%n", false, false).unwrap(), Fmu3::new("me", true, false).unwrap()];
    let mut run = Run { fmus, me: 0, fmi2: target::Fmu::new("fmi2") };
    for op in input.ops.into_iter().take(64) {
        run.op(op);
    }
    run.fmus.iter().for_each(Fmu3::assert_observations_finite);
});

impl Run {
    fn op(&mut self, op: Op) {
        let n = VARIABLES.len() + 1;
        let fmu = &mut self.fmus[self.me];
        let c = fmu.c;
        // SAFETY: every array passed below holds the count passed with it (NULL only with a
        // count of 0), and states are the FMU's own unless the operation says otherwise.
        unsafe {
            match op {
                Op::EnterInitializationMode { start, stop, tolerance } => {
                    let (defined, stop) = (stop.is_some(), stop.map_or(0.0, Num::value));
                    let tolerance = fuzz_harness::tolerance(tolerance);
                    let s = api::fmi3EnterInitializationMode(c, tolerance.0, tolerance.1, start.value(), defined, stop);
                    let s = fmu.check(s, "fmi3EnterInitializationMode");
                    fuzz_harness::assert_tolerance_checked(tolerance, s, "fmi3EnterInitializationMode");
                    if s == Status::Ok {
                        fmu.t = start.value();
                    }
                }
                Op::Call(k) => {
                    let (name, call) = CALLS[k as usize % CALLS.len()];
                    fmu.check(call(c), name);
                }
                Op::UpdateDiscreteStates => {
                    let mut flags = [true; 5];
                    let mut next = f64::NAN;
                    let [a, b, d, e, g] = flags.each_mut().map(|f| f as *mut bool);
                    let s = api::fmi3UpdateDiscreteStates(c, a, b, d, e, g, &mut next);
                    if fmu.check(s, "fmi3UpdateDiscreteStates") == Status::Ok && flags[4] {
                        assert!(next.is_finite(), "next event time {next}");
                    }
                }
                Op::CompletedIntegratorStep => {
                    let (mut event, mut terminate) = (true, true);
                    let s = api::fmi3CompletedIntegratorStep(c, true, &mut event, &mut terminate);
                    fmu.check(s, "fmi3CompletedIntegratorStep");
                }
                Op::SetTime(when) => {
                    let t = when.at(fmu.t);
                    if fmu.check(api::fmi3SetTime(c, t), "fmi3SetTime") == Status::Ok {
                        assert!(t.is_finite(), "fmi3SetTime({t}) accepted");
                        fmu.t = t;
                    }
                }
                Op::SetFloat64(pairs, off) => {
                    let (vrs, mut values): (Vec<u32>, Vec<f64>) =
                        pairs.iter().map(|(v, x)| (v.get(n), x.value())).unzip();
                    let nv = off.of(vrs.len());
                    values.resize(nv, 0.0);
                    let s = fmu
                        .check(api::fmi3SetFloat64(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), nv), "fmi3SetFloat64");
                    if s == Status::Ok {
                        assert_eq!(nv, vrs.len(), "nValues {nv} accepted for {} value references", vrs.len());
                        assert!(!vrs.contains(&TIME), "time set");
                        fmu.assert_observations_finite();
                    }
                }
                Op::GetFloat64(vrs, off) => {
                    let vrs: Vec<u32> = vrs.iter().map(|v| v.get(n)).collect();
                    fmu.get_float64(&vrs, off.of(vrs.len()));
                }
                Op::SetInt64(pairs, off) => {
                    let (vrs, mut values): (Vec<u32>, Vec<i64>) = pairs.iter().map(|(v, x)| (v.get(n), *x)).unzip();
                    let nv = off.of(vrs.len());
                    values.resize(nv, 1);
                    fmu.check(api::fmi3SetInt64(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), nv), "fmi3SetInt64");
                }
                Op::GetInt64(vrs, off) => {
                    let vrs: Vec<u32> = vrs.iter().map(|v| v.get(n)).collect();
                    let mut values = vec![0i64; off.of(vrs.len())];
                    let s = api::fmi3GetInt64(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), values.len());
                    fmu.check(s, "fmi3GetInt64");
                }
                Op::SetInt32(pairs, off) => {
                    let (vrs, mut values): (Vec<u32>, Vec<i32>) = pairs.iter().map(|(v, x)| (v.get(n), *x)).unzip();
                    let nv = off.of(vrs.len());
                    values.resize(nv, 1);
                    fmu.check(api::fmi3SetInt32(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), nv), "fmi3SetInt32");
                }
                Op::Mode(k) => {
                    let vrs = [vr("modelType"), vr("integrator")];
                    let values = [1 + (k % 2) as i64, 1 + (k / 2 % 3) as i64];
                    fmu.check(api::fmi3SetInt64(c, vrs.as_ptr(), 2, values.as_ptr(), 2), "fmi3SetInt64");
                }
                Op::DoStep { when, h } => {
                    step(fmu, when.at(fmu.t), h.value());
                }
                Op::Steps { h, count, q } => {
                    let (vrs, q) = ([vr("q1"), vr("q2"), vr("q3"), vr("q4")], q.map(Num::value));
                    for _ in 0..count % 32 {
                        fmu.check(api::fmi3SetFloat64(c, vrs.as_ptr(), 4, q.as_ptr(), 4), "fmi3SetFloat64");
                        if step(fmu, fmu.t, h.value()) != Status::Ok {
                            break;
                        }
                    }
                }
                Op::Euler { h, count } => euler(fmu, h.value(), count % 64),
                Op::Get(array, off) => {
                    let (mut count, what) = (0usize, "fmi3GetNumberOf*");
                    let number = match array {
                        Array::EventIndicators => api::fmi3GetNumberOfEventIndicators(c, &mut count),
                        _ => api::fmi3GetNumberOfContinuousStates(c, &mut count),
                    };
                    if fmu.check(number, what) == Status::Ok {
                        assert_eq!(count, if matches!(array, Array::EventIndicators) { NZ } else { NX });
                    }
                    let nx = off.of(count);
                    let mut out = vec![f64::NAN; nx];
                    let p = out.as_mut_ptr();
                    let (s, what) = match array {
                        Array::States => (api::fmi3GetContinuousStates(c, p, nx), "fmi3GetContinuousStates"),
                        Array::Derivatives => (api::fmi3GetContinuousStateDerivatives(c, p, nx), "fmi3GetDerivatives"),
                        Array::Nominals => (api::fmi3GetNominalsOfContinuousStates(c, p, nx), "fmi3GetNominals"),
                        Array::EventIndicators => (api::fmi3GetEventIndicators(c, p, nx), "fmi3GetEventIndicators"),
                    };
                    if fmu.check(s, what) == Status::Ok {
                        assert_eq!(nx, count, "{what} accepted {nx} values of {count}");
                        assert_finite(&out, what);
                    }
                }
                Op::SetStates { values, perturb, n } => {
                    let mut x = vec![0.0; NX + 4];
                    fmu.check(api::fmi3GetContinuousStates(c, x.as_mut_ptr(), NX), "fmi3GetContinuousStates");
                    if !values.is_empty() {
                        x.iter_mut().zip(values.iter().cycle()).for_each(|(x, v)| *x = v.value());
                    }
                    if let Some((i, v)) = perturb {
                        x[i as usize % NX] = v.value();
                    }
                    let nx = n.of(NX);
                    let s = fmu.check(api::fmi3SetContinuousStates(c, x.as_ptr(), nx), "fmi3SetContinuousStates");
                    if s == Status::Ok {
                        assert_eq!(nx, NX, "{nx} states accepted");
                        assert_finite(&x[..NX], "states accepted");
                        fmu.assert_observations_finite();
                    }
                }
                Op::Derivative { adjoint, unknowns, knowns, seed, n_seed, n_out } => {
                    let unknowns: Vec<u32> = unknowns.iter().take(16).map(|v| v.get(n)).collect();
                    let knowns: Vec<u32> = knowns.iter().take(16).map(|v| v.get(n)).collect();
                    let (seeds, outs) = match adjoint {
                        true => (unknowns.len(), knowns.len()),
                        false => (knowns.len(), unknowns.len()),
                    };
                    let mut seed: Vec<f64> = seed.iter().map(|x| x.value()).collect();
                    seed.resize(n_seed.of(seeds), 1.0);
                    let mut out = vec![f64::NAN; n_out.of(outs)];
                    let f = if adjoint { api::fmi3GetAdjointDerivative } else { api::fmi3GetDirectionalDerivative };
                    let (u, k) = (unknowns.as_ptr(), knowns.as_ptr());
                    let s = f(
                        c,
                        u,
                        unknowns.len(),
                        k,
                        knowns.len(),
                        seed.as_ptr(),
                        seed.len(),
                        out.as_mut_ptr(),
                        out.len(),
                    );
                    if fmu.check(s, "fmi3Get*Derivative") == Status::Ok {
                        assert_eq!((seed.len(), out.len()), (seeds, outs), "wrong sizes accepted");
                        assert_finite(&out, "sensitivity");
                    }
                }
                Op::OutputDerivatives(pairs, off) => {
                    let (vrs, orders): (Vec<u32>, Vec<i32>) = pairs.iter().map(|(v, o)| (v.get(n), *o)).unzip();
                    let mut out = vec![f64::NAN; off.of(vrs.len())];
                    let s = api::fmi3GetOutputDerivatives(
                        c,
                        vrs.as_ptr(),
                        vrs.len(),
                        orders.as_ptr(),
                        out.as_mut_ptr(),
                        out.len(),
                    );
                    if fmu.check(s, "fmi3GetOutputDerivatives") == Status::Ok {
                        assert_finite(&out, "output derivatives");
                    }
                }
                Op::State(StateOp::Transfer { slot, flips, truncate, to }) => {
                    self.transfer(slot, &flips, truncate, to % 2 == 1)
                }
                Op::State(op) => {
                    let mut states = std::mem::take(&mut fmu.states);
                    if op.run(&STATE_CALLS, c, &mut states, |s, what| fmu.check(s, what)) {
                        fmu.assert_observations_finite();
                    }
                    fmu.states = states;
                }
                Op::Foreign(k) => self.foreign(k),
                Op::DebugLogging(on) => {
                    let all = c"logAll";
                    let s = api::fmi3SetDebugLogging(c, on, 1, [all.as_ptr()].as_ptr());
                    fmu.errors_logged &= on;
                    fmu.check(s, "fmi3SetDebugLogging");
                }
                Op::ReadEverything => fmu.assert_observations_finite(),
                Op::Switch => self.me = 1 - self.me,
            }
        }
    }

    /// Serializes a saved state of the driven instance, damages it and deserializes it here or
    /// in the other instance; an intact one must be accepted, a restored one read finite.
    fn transfer(&self, slot: u8, damage: &[(u16, u8)], truncate: Option<u16>, other: bool) {
        let fmu = &self.fmus[self.me];
        let Some(&state) = fmu.states.get(slot as usize % fmu.states.len().max(1)) else { return };
        let target = &self.fmus[self.me ^ other as usize];
        let mut size = 0;
        // SAFETY: our instance and state, buffers of the sizes passed.
        unsafe {
            if fmu.check(api::fmi3SerializedFMUStateSize(fmu.c, state, &mut size), "fmi3SerializedFMUStateSize")
                != Status::Ok
            {
                return;
            }
            let mut bytes = vec![0u8; size];
            let s = api::fmi3SerializeFMUState(fmu.c, state, bytes.as_mut_ptr(), size);
            if fmu.check(s, "fmi3SerializeFMUState") != Status::Ok {
                return;
            }
            let intact = bytes.clone();
            for &(at, xor) in damage.iter().take(8) {
                let i = at as usize % bytes.len().max(1);
                if let Some(b) = bytes.get_mut(i) {
                    *b ^= xor;
                }
            }
            if let Some(n) = truncate {
                bytes.truncate(n as usize);
            }
            let mut restored: Ptr = ptr::null_mut();
            let s = api::fmi3DeserializeFMUState(target.c, bytes.as_ptr(), bytes.len(), &mut restored);
            let s = target.check(s, "fmi3DeserializeFMUState");
            if bytes == intact {
                assert_eq!(s, Status::Ok, "an intact serialized state was refused");
            }
            if restored.is_null() {
                return;
            }
            if target.check(api::fmi3SetFMUState(target.c, restored), "fmi3SetFMUState") == Status::Ok {
                target.assert_observations_finite();
                let mut dx = [f64::NAN; NX];
                let s = api::fmi3GetContinuousStateDerivatives(target.c, dx.as_mut_ptr(), NX);
                if target.check(s, "fmi3GetContinuousStateDerivatives") == Status::Ok {
                    assert_finite(&dx, "derivatives of a deserialized state");
                }
            }
            target.check(api::fmi3FreeFMUState(target.c, &mut restored), "fmi3FreeFMUState");
        }
    }

    /// Handles that are not this instance's: an FMI 2.0 component or FMU state, or a freed
    /// FMI 3.0 state. Refused; only a live FMI 3.0 instance logs why.
    fn foreign(&mut self, k: u8) {
        let fmu = &self.fmus[self.me];
        let fmi2 = self.fmi2.c;
        let mut x = [0.0; 1];
        let mut fmi2_state: *mut c_void = ptr::null_mut();
        // SAFETY: live handles of the wrong kind (never dereferenced by a correct FMU), arrays of one.
        unsafe {
            let s = match k % 5 {
                0 => api::fmi3GetFloat64(fmi2, [0].as_ptr(), 1, x.as_mut_ptr(), 1),
                1 => api::fmi3ExitInitializationMode(fmi2),
                2 => api::fmi3DoStep(
                    fmi2,
                    0.0,
                    0.001,
                    true,
                    ptr::null_mut(),
                    ptr::null_mut(),
                    ptr::null_mut(),
                    ptr::null_mut(),
                ),
                3 => {
                    let s = vehicle_cargo::fmi2_exports::fmi2GetFMUstate(fmi2, &mut fmi2_state);
                    if self.fmi2.check(s, "fmi2GetFMUstate") != Status::Ok {
                        return;
                    }
                    let s = api::fmi3SetFMUState(fmu.c, fmi2_state);
                    let s = fmu.check(s, "fmi3SetFMUState of an FMI 2.0 state");
                    let freed = vehicle_cargo::fmi2_exports::fmi2FreeFMUstate(fmi2, &mut fmi2_state);
                    self.fmi2.check(freed, "fmi2FreeFMUstate");
                    s
                }
                _ => {
                    let mut state: Ptr = ptr::null_mut();
                    if fmu.check(api::fmi3GetFMUState(fmu.c, &mut state), "fmi3GetFMUState") != Status::Ok {
                        return;
                    }
                    let mut copy = state;
                    fmu.check(api::fmi3FreeFMUState(fmu.c, &mut copy), "fmi3FreeFMUState");
                    fmu.check(api::fmi3SetFMUState(fmu.c, state), "fmi3SetFMUState of a freed state")
                }
            };
            assert_eq!(s, Status::Error, "a foreign handle ({}) accepted", k % 5);
            check_log(&fmu.log, "fmi3", None);
        }
    }
}

/// One fmi3DoStep; with fmi3OK the last successful time and every observation finite.
fn step(fmu: &mut Fmu3, t: f64, h: f64) -> Status {
    let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
    // SAFETY: our instance, four out-pointers.
    let s = unsafe { api::fmi3DoStep(fmu.c, t, h, true, &mut event, &mut terminate, &mut early, &mut last) };
    let s = fmu.check(s, "fmi3DoStep");
    if s == Status::Ok {
        assert!(last.is_finite(), "lastSuccessfulTime {last}");
        fmu.t = last;
        fmu.assert_observations_finite();
    }
    s
}

/// What an ME integrator does: derivatives, a step in time and states, the step completed.
fn euler(fmu: &mut Fmu3, h: f64, count: u8) {
    let c = fmu.c;
    for _ in 0..count {
        let mut t = fmu.t;
        let f = &*fmu;
        // SAFETY: our live instance; each array is passed with its length.
        let done = unsafe {
            let calls = MeCalls {
                states: &|x| {
                    f.check(api::fmi3GetContinuousStates(c, x.as_mut_ptr(), x.len()), "fmi3GetContinuousStates")
                },
                derivatives: &|dx| {
                    f.check(api::fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), dx.len()), "fmi3GetDerivatives")
                },
                set_time: &|t| f.check(api::fmi3SetTime(c, t), "fmi3SetTime"),
                set_states: &|x| {
                    f.check(api::fmi3SetContinuousStates(c, x.as_ptr(), x.len()), "fmi3SetContinuousStates")
                },
                completed: &|| {
                    let (mut event, mut terminate) = (true, true);
                    let s = api::fmi3CompletedIntegratorStep(c, true, &mut event, &mut terminate);
                    f.check(s, "fmi3CompletedIntegratorStep")
                },
            };
            euler_step(&calls, NX, &mut t, h)
        };
        fmu.t = t;
        if !done {
            return;
        }
        fmu.assert_observations_finite();
    }
}
