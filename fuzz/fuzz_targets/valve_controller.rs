//! ValveController through its exported C functions (the `valve_controller` rlib, the same code
//! as its cdylib): a fuzzed parameter set (every Real parameter inside, at or past the ends of
//! its range, or anything; every strategy and codes that are none), then up to 64 calls: inputs
//! (inside their ranges, or anything), sine drives that make the laws switch, steps of any size
//! at any time, reads of known and unknown value references, FMU states saved, restored, freed,
//! serialized, damaged and deserialized into this or a second instance, the life-cycle calls,
//! input and directional derivatives, debug logging.
//!
//! Oracles: as `api_sequence` (no panic, crash or hang; only defined statuses; every fmi2Error
//! logged with the function's name; printf-safe log formats; every Real read with fmi2OK
//! finite), and: a parameter value inside its range is accepted before initialization and one
//! outside refused; a refused initialization names a parameter; the valves are exactly 0 or 1
//! and reading them changes nothing; a passive strategy's valves are its constant; with no
//! dwell, skyhook and stateSwitched decide as their sign laws say outside the dead bands; an
//! undamaged state moved to the other instance reads there as it read when it was saved.
#![no_main]

use std::ptr;

use arbitrary::Arbitrary;
use fmi2::types::{FmuStatePtr, Status};
use fmi2::{Causality, ValueType, Variable};
use fuzz_harness::fmu_host::{FmuType, RawInstance};
use fuzz_harness::{check_status, messages, Num, Target};
use libfuzzer_sys::fuzz_target;
use valve_controller::fmi2_exports as api;
use valve_controller::package::{GUID, VARIABLES};

fuzz_harness::target!(valve_controller);

fn vr(name: &str) -> u32 {
    VARIABLES.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

fn of(causality: Causality) -> Vec<&'static Variable> {
    VARIABLES.iter().filter(|v| v.causality == causality && v.value_type == ValueType::Real).collect()
}

/// Where the instance is, as far as the calls that succeeded say (reads are illegal only in
/// Instantiated; a restored state may be in any phase).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initializing,
    Running,
    Terminated,
    Failed,
    Restored,
}

/// The host's instance (logging off) of ValveController, with what the target knows of it.
struct Fmu {
    raw: RawInstance,
    c: fuzz_harness::fmu_host::raw::Component,
    name: String,
    /// Saved states, with what the instance read when each was saved.
    states: Vec<(FmuStatePtr, Option<Vec<f64>>)>,
    errors_logged: bool,
    phase: Phase,
}

impl Fmu {
    fn new(name: &str) -> Fmu {
        let name = name.replace('\0', "");
        let raw = RawInstance::instantiate(target::Model::api(), &name, FmuType::CoSimulation, GUID, false)
            .unwrap_or_else(|log| panic!("fmi2Instantiate refused a valid call: {log:?}"));
        let c = raw.c;
        Fmu { raw, c, name, states: Vec::new(), errors_logged: true, phase: Phase::Instantiated }
    }

    /// A defined status, an fmi2Error with a logged reason (which puts the instance in the
    /// error state); `then` is the phase a success leads to.
    #[track_caller]
    fn check(&mut self, status: Status, what: &str, then: Option<Phase>) -> Status {
        check_status(self.raw.log_capture(), "fmi2", Some(&self.name), self.errors_logged, status, what);
        match status {
            Status::Error => self.phase = Phase::Failed,
            Status::Ok => self.phase = then.unwrap_or(self.phase),
            _ => {}
        }
        status
    }

    fn readable(&self) -> bool {
        self.phase != Phase::Instantiated
    }

    fn get_real(&mut self, vrs: &[u32]) -> (Status, Vec<f64>) {
        let mut values = vec![f64::NAN; vrs.len()];
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe { api::fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        let s = self.check(s, "fmi2GetReal", None);
        if s == Status::Ok {
            for (&r, v) in vrs.iter().zip(&values) {
                assert!(v.is_finite(), "{} = {v} read with fmi2OK", VARIABLES[r as usize].name);
            }
        }
        (s, values)
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe { api::fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check(s, "fmi2SetReal", None)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Status {
        // SAFETY: a live component.
        let s = unsafe { api::fmi2DoStep(self.c, t, h, 1) };
        self.check(s, "fmi2DoStep", Some(Phase::Running))
    }

    /// The FMU's time while it runs (asked of a restored state too, which may refuse).
    fn time(&mut self) -> f64 {
        if !matches!(self.phase, Phase::Running | Phase::Restored) {
            return 0.0;
        }
        let mut t = f64::NAN;
        // SAFETY: a live component and a valid out-pointer.
        let s = unsafe { api::fmi2GetRealStatus(self.c, 2, &mut t) };
        let running = self.phase == Phase::Running;
        if self.check(s, "fmi2GetRealStatus", None) != Status::Ok {
            assert!(!running, "fmi2GetRealStatus refused while running");
            return 0.0;
        }
        assert!(t.is_finite());
        t
    }

    /// The valves and frequencies, when they can be read: sane, unchanged by reading them, and
    /// as the strategy says. Returns what was read.
    fn observe(&mut self) -> Option<Vec<f64>> {
        if !self.readable() {
            return None;
        }
        let outputs = [vr("valve_rl"), vr("valve_rr"), vr("freq_rl"), vr("freq_rr")];
        let (s, values) = self.get_real(&outputs);
        if s != Status::Ok {
            return None;
        }
        for valve in &values[..2] {
            assert!(*valve == 0.0 || *valve == 1.0, "a valve at {valve}");
        }
        assert!(values[2..].iter().all(|f| *f >= 0.0 && *f <= 1e6), "frequencies {values:?}");
        let (_, again) = self.get_real(&outputs);
        assert_eq!(values, again, "reading the outputs changed them");
        let mut strategy = 0;
        // SAFETY: arrays of one.
        let s = unsafe { api::fmi2GetInteger(self.c, [vr("strategy")].as_ptr(), 1, &mut strategy) };
        assert_eq!(self.check(s, "fmi2GetInteger", None), Status::Ok);
        match strategy {
            1 => assert_eq!(values[..2], [1.0, 1.0], "passiveOpen"),
            2 => assert_eq!(values[..2], [0.0, 0.0], "passiveClosed"),
            3 | 4 => self.check_sign_law(strategy, &values[..2]),
            5 => {}
            other => panic!("strategy {other} read back"),
        }
        Some(values)
    }

    /// With min_dwell_time = 0 a valve is free at every point: outside the dead bands it is
    /// what the law's signs say.
    fn check_sign_law(&mut self, strategy: i32, valves: &[f64]) {
        let names = ["min_dwell_time", "velocity_dead_band", "compression_dead_band"];
        let (_, p) = self.get_real(&names.map(vr));
        let inputs = [["h_rl", "h_rl_vel", "body_rl_z_vel"], ["h_rr", "h_rr_vel", "body_rr_z_vel"]];
        if p[0] != 0.0 {
            return;
        }
        for (side, names) in inputs.iter().enumerate() {
            let (_, s) = self.get_real(&names.map(vr));
            let (h, h_vel, body) = (s[0], s[1], s[2]);
            let decided = |x: f64, band: f64| x.abs() > band;
            let closed = match strategy {
                3 if decided(body, p[1]) && decided(h_vel, p[1]) => (body > 0.0) != (h_vel > 0.0),
                4 if decided(h, p[2]) && decided(h_vel, p[1]) => (h > 0.0) == (h_vel > 0.0),
                _ => continue,
            };
            assert_eq!(valves[side], if closed { 0.0 } else { 1.0 }, "strategy {strategy} side {side}: {s:?}, {p:?}");
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: the states are ours and freed once; the host frees the instance after.
        unsafe {
            for (mut s, _) in std::mem::take(&mut self.states) {
                let _ = api::fmi2FreeFMUstate(self.c, &mut s);
            }
        }
    }
}

/// A value for a variable with a declared range.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Value {
    /// A fraction of the range.
    Inside(u16),
    /// At or just past an end.
    Edge(bool, u8),
    Any(Num),
}

impl Value {
    fn of(self, v: &Variable) -> f64 {
        let (min, max) = (v.min.unwrap_or(-1e300), v.max.unwrap_or(1e300));
        match self {
            Value::Inside(k) => min + (k as f64 / 65535.0) * (max - min),
            Value::Edge(upper, k) => {
                let end = if upper { max } else { min };
                end + [0.0, 1e-12, -1e-12, 1e-6, -1e-6, 0.5, -0.5][k as usize % 7] * end.abs().max(1.0)
            }
            Value::Any(n) => n.value(),
        }
    }
}

#[derive(Arbitrary, Debug, Clone, Copy)]
enum When {
    Now,
    NowPlus(Num),
    Absolute(Num),
}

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
    SetParameter(u8, Value),
    SetStrategy(i32),
    SetInputs(Vec<(u8, Value)>),
    /// `count` steps of 10^(−6 + 5·step/255) s with both sides on sines (0.05…51 Hz, up to
    /// 25 mm), their exact rates, and a body velocity out of phase.
    Drive {
        hz: [u8; 2],
        amplitude: u8,
        phase: u8,
        step: u8,
        count: u8,
    },
    DoStep {
        when: When,
        h: Num,
    },
    Read(Vec<u8>),
    GetState(u8),
    SetState(u8),
    FreeState(u8),
    Transfer {
        slot: u8,
        damage: Vec<(u16, u8)>,
        truncate: Option<u16>,
        other: bool,
    },
    InputDerivative(u8, Num),
    DirectionalDerivative {
        unknowns: Vec<u8>,
        knowns: Vec<(u8, Num)>,
    },
    DebugLogging(bool),
}

#[derive(Arbitrary, Debug)]
struct Input {
    parameters: Vec<(u8, Value)>,
    strategy: u8,
    ops: Vec<Op>,
}

fuzz_target!(|input: Input| {
    let mut fmu = Fmu::new("valves %s%n");
    let mut other = Fmu::new("other");
    let parameters = of(Causality::Parameter);
    for &(i, value) in input.parameters.iter().take(16) {
        let v = parameters[i as usize % parameters.len()];
        let x = value.of(v);
        let s = fmu.set_real(&[v.vr], &[x]);
        let inside = x.is_finite() && v.range_violation(x).is_none();
        assert_eq!(s == Status::Ok, inside, "{} = {x:?}: inside its range {inside}, status {s:?}", v.name);
        if s != Status::Ok {
            return;
        }
    }
    let strategy = input.strategy as i32 % 7;
    // SAFETY: arrays of one.
    let s = unsafe { api::fmi2SetInteger(fmu.c, [vr("strategy")].as_ptr(), 1, [strategy].as_ptr()) };
    assert_eq!(fmu.check(s, "fmi2SetInteger", None) == Status::Ok, (1..=5).contains(&strategy), "strategy {strategy}");
    for op in input.ops.into_iter().take(64) {
        run(&mut fmu, &mut other, op);
    }
    fmu.observe();
    other.observe();
});

fn run(fmu: &mut Fmu, other: &mut Fmu, op: Op) {
    let c = fmu.c;
    // SAFETY: every pointer passed below is valid for its count, and states are the FMU's own.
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
                let s = fmu.check(s, "fmi2SetupExperiment", None);
                fuzz_harness::assert_tolerance_checked(tolerance, s, "fmi2SetupExperiment");
            }
            Op::EnterInitializationMode => {
                let s = api::fmi2EnterInitializationMode(c);
                fmu.check(s, "fmi2EnterInitializationMode", Some(Phase::Initializing));
            }
            Op::ExitInitializationMode => {
                let s = api::fmi2ExitInitializationMode(c);
                if s == Status::Error && fmu.phase == Phase::Initializing && fmu.errors_logged {
                    let messages: Vec<String> = messages(&fmu.raw.log());
                    let named =
                        messages.iter().any(|m| VARIABLES.iter().any(|v| m.contains(&format!("parameter {}", v.name))));
                    assert!(named, "initialization refused without naming a parameter: {messages:?}");
                }
                fmu.check(s, "fmi2ExitInitializationMode", Some(Phase::Running));
                fmu.observe();
            }
            Op::Terminate => {
                fmu.check(api::fmi2Terminate(c), "fmi2Terminate", Some(Phase::Terminated));
            }
            Op::Reset => {
                fmu.check(api::fmi2Reset(c), "fmi2Reset", Some(Phase::Instantiated));
            }
            Op::SetParameter(i, value) => {
                let parameters = of(Causality::Parameter);
                let v = parameters[i as usize % parameters.len()];
                fmu.set_real(&[v.vr], &[value.of(v)]);
            }
            Op::SetStrategy(value) => {
                let s = api::fmi2SetInteger(c, [vr("strategy")].as_ptr(), 1, [value].as_ptr());
                fmu.check(s, "fmi2SetInteger", None);
            }
            Op::SetInputs(pairs) => {
                let inputs = of(Causality::Input);
                let (vrs, values): (Vec<u32>, Vec<f64>) = pairs
                    .iter()
                    .take(12)
                    .map(|&(i, value)| {
                        let v = inputs[i as usize % inputs.len()];
                        (v.vr, value.of(v))
                    })
                    .unzip();
                fmu.set_real(&vrs, &values);
                fmu.observe();
            }
            Op::Drive { hz, amplitude, phase, step, count } => {
                let h = 10f64.powf(-6.0 + 5.0 * step as f64 / 255.0);
                let a = 0.025 * amplitude as f64 / 255.0;
                let w = hz.map(|k| 2.0 * std::f64::consts::PI * 0.05 * 1.03f64.powi(k as i32 % 233));
                let names = ["h_rl", "h_rr", "h_rl_vel", "h_rr_vel", "body_rl_z_vel", "body_rr_z_vel"];
                let vrs = names.map(vr);
                for _ in 0..count % 128 {
                    let t = fmu.time();
                    let x = [w[0] * t, w[1] * t + phase as f64];
                    let values = [
                        a * x[0].sin(),
                        a * x[1].sin(),
                        a * w[0] * x[0].cos(),
                        a * w[1] * x[1].cos(),
                        0.1 * (x[0] + 1.0).sin(),
                        0.1 * (x[1] - 0.5).sin(),
                    ];
                    if fmu.set_real(&vrs, &values) != Status::Ok {
                        break;
                    }
                    fmu.observe();
                    if fmu.do_step(t, h) != Status::Ok {
                        break;
                    }
                }
                fmu.observe();
            }
            Op::DoStep { when, h } => {
                let now = fmu.time();
                let t = match when {
                    When::Now => now,
                    When::NowPlus(d) => now + d.value(),
                    When::Absolute(t) => t.value(),
                };
                if fmu.do_step(t, h.value()) == Status::Ok {
                    fmu.observe();
                }
            }
            Op::Read(vrs) => {
                let vrs: Vec<u32> = vrs.iter().map(|&i| i as u32 % (VARIABLES.len() as u32 + 2)).collect();
                fmu.get_real(&vrs);
            }
            Op::GetState(slot) => {
                let reuse = slot & 0x80 != 0 && !fmu.states.is_empty();
                let i = slot as usize % fmu.states.len().max(1);
                let mut state: FmuStatePtr = if reuse { fmu.states[i].0 } else { ptr::null_mut() };
                let s = api::fmi2GetFMUstate(c, &mut state);
                if fmu.check(s, "fmi2GetFMUstate", None) == Status::Ok {
                    // What a restore of it must read (reading is no change, so this is its state).
                    let read = fmu.observe();
                    if reuse {
                        fmu.states[i].1 = read;
                    } else {
                        fmu.states.push((state, read));
                    }
                }
            }
            Op::SetState(slot) => {
                let Some(&(state, _)) = fmu.states.get(slot as usize % fmu.states.len().max(1)) else { return };
                if fmu.check(api::fmi2SetFMUstate(c, state), "fmi2SetFMUstate", Some(Phase::Restored)) == Status::Ok {
                    fmu.observe();
                }
            }
            Op::FreeState(slot) => {
                if !fmu.states.is_empty() {
                    let i = slot as usize % fmu.states.len();
                    let (mut state, read) = fmu.states.remove(i);
                    if fmu.check(api::fmi2FreeFMUstate(c, &mut state), "fmi2FreeFMUstate", None) != Status::Ok {
                        fmu.states.push((state, read));
                    }
                }
            }
            Op::Transfer { slot, damage, truncate, other: to_other } => {
                let Some((state, read)) = fmu.states.get(slot as usize % fmu.states.len().max(1)).cloned() else {
                    return;
                };
                let mut size = 0usize;
                if fmu.check(api::fmi2SerializedFMUstateSize(c, state, &mut size), "size", None) != Status::Ok {
                    return;
                }
                let mut bytes = vec![0u8; size];
                let s = api::fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size);
                if fmu.check(s, "fmi2SerializeFMUstate", None) != Status::Ok {
                    return;
                }
                let intact = bytes.clone();
                for (at, xor) in damage.iter().take(8) {
                    let i = *at as usize % bytes.len();
                    bytes[i] ^= xor;
                }
                if let Some(n) = truncate {
                    bytes.truncate(n as usize);
                }
                let undamaged = bytes == intact;
                let target: &mut Fmu = if to_other { other } else { fmu };
                let mut restored: FmuStatePtr = ptr::null_mut();
                let s = api::fmi2DeSerializeFMUstate(target.c, bytes.as_ptr().cast(), bytes.len(), &mut restored);
                let messages: Vec<String> = messages(&target.raw.log());
                target.check(s, "fmi2DeSerializeFMUstate", None);
                assert!(!undamaged || s == Status::Ok, "an intact state of this FMU was refused: {messages:?}");
                if !restored.is_null() {
                    let s = api::fmi2SetFMUstate(target.c, restored);
                    assert_eq!(target.check(s, "fmi2SetFMUstate", Some(Phase::Restored)), Status::Ok);
                    let now = target.observe();
                    if undamaged && read.is_some() {
                        assert_eq!(now, read, "an intact state reads otherwise where it is restored");
                    }
                    let t = target.time();
                    target.do_step(t, 0.0025);
                    target.observe();
                    let mut restored = restored;
                    let s = api::fmi2FreeFMUstate(target.c, &mut restored);
                    target.check(s, "fmi2FreeFMUstate", None);
                }
            }
            Op::InputDerivative(i, value) => {
                let inputs = of(Causality::Input);
                let v = inputs[i as usize % inputs.len()];
                let s = api::fmi2SetRealInputDerivatives(c, &v.vr, 1, &1, &value.value());
                // No input derivatives: never accepted.
                assert_eq!(fmu.check(s, "fmi2SetRealInputDerivatives", None), Status::Error);
            }
            Op::DirectionalDerivative { unknowns, knowns } => {
                let n = VARIABLES.len() as u32;
                let unknowns: Vec<u32> = unknowns.iter().take(8).map(|&i| i as u32 % n).collect();
                let (known, dv): (Vec<u32>, Vec<f64>) =
                    knowns.iter().take(8).map(|&(i, x)| (i as u32 % n, x.value())).unzip();
                let mut out = vec![f64::NAN; unknowns.len()];
                let s = api::fmi2GetDirectionalDerivative(
                    c,
                    unknowns.as_ptr(),
                    unknowns.len(),
                    known.as_ptr(),
                    known.len(),
                    dv.as_ptr(),
                    out.as_mut_ptr(),
                );
                if fmu.check(s, "fmi2GetDirectionalDerivative", None) == Status::Ok {
                    assert!(out.iter().all(|v| *v == 0.0), "directional derivative {out:?}");
                }
            }
            Op::DebugLogging(on) => {
                let all = c"logAll";
                let s = api::fmi2SetDebugLogging(c, on as i32, 1, [all.as_ptr()].as_ptr());
                if !on {
                    // Errors may now go unlogged: that is what the host asked for.
                    fmu.errors_logged = false;
                }
                fmu.check(s, "fmi2SetDebugLogging", None);
            }
        }
    }
}
