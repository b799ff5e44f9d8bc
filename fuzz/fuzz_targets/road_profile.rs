//! RoadProfile: a random parameter set (every parameter, values inside, at the ends of and
//! beyond their ranges), initialization, then up to 64 random calls: speeds and speed
//! derivatives of any size, steps of any size (1e-300 s to 1e308 s, NaN, ±inf) at the FMU's
//! time or any other, parameters during the run, FMU states saved, restored, serialized,
//! damaged (and resealed with a valid checksum: a hostile blob) and deserialized, reset and
//! re-initialization.
//!
//! Oracles, besides the harness's (no panic, crash or hang, defined statuses, every error
//! logged with its function's name, printf-safe messages):
//! - a parameter is accepted exactly when it is inside its range, and a set of accepted ones
//!   initializes, unless it turns on a tandem cam whose spacing is at least twice its half
//!   length (each size within its range, together no cam): then initialization is refused;
//! - every Real read with fmi2OK is finite, the elevations within the road's bounds
//!   (±2·MAX_PROCESS, plus 3 m of events) and the distance within [0, MAX_DISTANCE];
//! - the distance never goes back from one accepted step to the next;
//! - a refused step leaves every value as it was;
//! - what the FMU holds stays bounded: a saved state serializes to at most one wheelbase of
//!   grid (the grid being what grows with the distance).
//!
//! With `FUZZ_DUMP_CALLS=<file>` the calls are written there as a script, one line each, as
//! `xtask/tests/hardening_road_profile.rs` replays them (fuzz/README.md, "Regressions").
#![no_main]

fuzz_harness::target!(road_profile);

use arbitrary::Arbitrary;
use fmi2::bytes::checksum;
use fmi2::types::{FmuStatePtr, Status};
use fmi2::{Causality, ValueType};
use fuzz_harness::Num;
use libfuzzer_sys::fuzz_target;
use road::profile::{MAX_PROCESS, SPACING};
use road::MAX_DISTANCE;
use std::fmt::Write as _;
use std::io::Write as _;
use std::ptr;
use target::{api, observed, real_parameters, vr, Fmu, VARIABLES};

/// A value for a variable with a declared range.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Value {
    /// A fraction of the range.
    Inside(u16),
    /// At or just past one end of it.
    Edge(bool, u8),
    Any(Num),
}

impl Value {
    fn pick(self, min: f64, max: f64) -> f64 {
        match self {
            Value::Inside(k) => min + k as f64 / 65535.0 * (max - min),
            Value::Edge(upper, k) => {
                let end = if upper { max } else { min };
                let nudge = [0.0, 1e-12, -1e-12, 1e-6, -1e-6, 0.5, -0.5, 1e300][k as usize % 8];
                end + nudge * end.abs().max(1.0)
            }
            Value::Any(n) => n.value(),
        }
    }
}

#[derive(Arbitrary, Debug, Clone, Copy)]
enum Int {
    Inside(u32),
    Edge(bool, i8),
    Any(i32),
}

impl Int {
    fn pick(self, min: f64, max: f64) -> i32 {
        let (min, max) = (min as i64, max as i64);
        let v = match self {
            Int::Inside(k) => min + k as i64 % (max - min + 1),
            Int::Edge(upper, d) => (if upper { max } else { min }) + d as i64 % 3,
            Int::Any(v) => v as i64,
        };
        v.clamp(i32::MIN as i64, i32::MAX as i64) as i32
    }
}

#[derive(Arbitrary, Debug)]
enum Op {
    Speed(Value),
    Derivative(Num),
    /// A step at the FMU's time.
    Step(Num),
    /// A step at any time.
    StepAt(Num, Num),
    /// Ordinary steps at once, at a speed (so that runs get long).
    Steps {
        h: Num,
        count: u8,
        speed: Value,
    },
    Parameter(u8, Value),
    Integer(u8, Int),
    Save,
    Restore(u8),
    /// Serialize a saved state, damage it, reseal it (or not) and deserialize it.
    Transfer {
        slot: u8,
        damage: Vec<(u16, u8)>,
        reseal: bool,
    },
    Reset,
    Initialize,
    Terminate,
    Read,
}

#[derive(Arbitrary, Debug)]
struct Input {
    reals: Vec<(u8, Value)>,
    integers: Vec<(u8, Int)>,
    ops: Vec<Op>,
}

/// Writes each call as a script line when FUZZ_DUMP_CALLS names a file (truncated first).
struct Script(Option<std::fs::File>);

impl Script {
    fn new() -> Script {
        Script(std::env::var_os("FUZZ_DUMP_CALLS").map(|path| std::fs::File::create(path).unwrap()))
    }

    fn line(&mut self, line: impl FnOnce() -> String) {
        if let Some(file) = &mut self.0 {
            writeln!(file, "{}", line()).unwrap();
        }
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().fold(String::with_capacity(2 * bytes.len()), |mut s, b| {
        write!(s, "{b:02x}").unwrap();
        s
    })
}

/// The largest serialized state: the frame, parameters and motion (under 2 KB), and at most
/// one wheelbase (100 m at most) of grid points, the road a tandem cam reads behind the rear
/// axle and ahead of the front one (under its largest half length plus spacing each), and the
/// two points after it, 16 bytes each.
const MAX_STATE_BYTES: usize = 2048 + 16 * ((100.0 + 2.0 * CAM_REACH) / SPACING) as usize + 16 * 3;
const CAM_REACH: f64 = road::cam::HALF_LENGTH.1 + road::cam::SPACING.1;

struct Run {
    fmu: Fmu,
    script: Script,
    /// The distance after the last accepted step (None after anything that may move it back).
    distance: Option<f64>,
}

impl Run {
    /// Every Real that can be read: the speed and the observed ones.
    fn values(&self) -> (Status, Vec<f64>) {
        let mut vrs = vec![vr("speed")];
        vrs.extend(observed());
        self.fmu.get_real(&vrs)
    }

    /// The values read with fmi2OK are finite and on the road.
    fn check_values(&self, context: &str) -> Option<Vec<f64>> {
        let (s, values) = self.values();
        if s != Status::Ok {
            return None;
        }
        let mut vrs = vec![vr("speed")];
        vrs.extend(observed());
        for (&vr_, &v) in vrs.iter().zip(&values) {
            let name = VARIABLES[vr_ as usize].name;
            assert!(v.is_finite(), "{context}: {name} = {v} read with fmi2OK");
            if name.starts_with('q') {
                assert!(v.abs() <= 2.0 * MAX_PROCESS + 3.0, "{context}: {name} = {v}");
            }
            if name == "distance" {
                assert!((0.0..=MAX_DISTANCE).contains(&v), "{context}: distance {v}");
            }
        }
        Some(values)
    }

    fn initialize(&mut self) -> Status {
        self.script.line(|| "setup_experiment 0.0\nenter_initialization_mode\nexit_initialization_mode".into());
        self.distance = None;
        // SAFETY: a live component.
        unsafe {
            self.fmu.check(api::fmi2SetupExperiment(self.fmu.c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
            self.fmu.check(api::fmi2EnterInitializationMode(self.fmu.c), "fmi2EnterInitializationMode");
            self.fmu.check(api::fmi2ExitInitializationMode(self.fmu.c), "fmi2ExitInitializationMode")
        }
    }

    /// One fmi2DoStep (`t` None: at the FMU's time): a refused one changes no value; an
    /// accepted one moves the distance forward.
    fn step(&mut self, t: Option<f64>, h: f64) -> Status {
        self.script.line(|| format!("do_step {} {h:?}", t.map_or("now".into(), |t| format!("{t:?}"))));
        let t = t.unwrap_or_else(|| self.fmu.time().unwrap_or(0.0));
        let before = self.values();
        let s = self.fmu.do_step(t, h);
        let after = self.values();
        if s == Status::Ok {
            let values = self.check_values(&format!("after fmi2DoStep({t}, {h})")).expect("readable after a step");
            let distance = values[1 + observed().iter().position(|&v| v == vr("distance")).unwrap()];
            if let Some(last) = self.distance {
                assert!(distance >= last, "the distance went back from {last} to {distance} in a step of {h} s");
            }
            self.distance = Some(distance);
        } else if before.0 == Status::Ok {
            let same = before.1.iter().zip(&after.1).all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(after.0 == Status::Ok && same, "a refused step of {h} s changed {:?} to {:?}", before.1, after.1);
        }
        s
    }

    fn set_real(&mut self, vr_: u32, value: f64) -> Status {
        self.script.line(|| format!("set_real {vr_}={value:?}"));
        let s = self.fmu.set_real(&[vr_], &[value]);
        let v = &VARIABLES[vr_ as usize];
        if s == Status::Ok {
            assert!(v.range_violation(value).is_none() && value.is_finite(), "{} = {value} accepted", v.name);
        }
        s
    }

    fn set_integer(&mut self, vr_: u32, value: i32) -> Status {
        self.script.line(|| format!("set_integer {vr_}={value}"));
        let s = self.fmu.set_integer(&[vr_], &[value]);
        let v = &VARIABLES[vr_ as usize];
        if s == Status::Ok {
            assert!(v.range_violation(value as f64).is_none(), "{} = {value} accepted", v.name);
        }
        s
    }

    fn serialize(&self, state: FmuStatePtr) -> Option<Vec<u8>> {
        let mut size = 0usize;
        // SAFETY: a state of this instance; the buffer holds `size` bytes.
        unsafe {
            let s = api::fmi2SerializedFMUstateSize(self.fmu.c, state, &mut size);
            if self.fmu.check(s, "fmi2SerializedFMUstateSize") != Status::Ok {
                return None;
            }
            assert!(
                size <= MAX_STATE_BYTES,
                "a saved state of {size} bytes: the FMU holds more than one wheelbase of road"
            );
            let mut bytes = vec![0u8; size];
            let s = api::fmi2SerializeFMUstate(self.fmu.c, state, bytes.as_mut_ptr().cast(), size);
            (self.fmu.check(s, "fmi2SerializeFMUstate") == Status::Ok).then_some(bytes)
        }
    }

    fn save(&mut self) {
        self.script.line(|| "save".into());
        let mut state: FmuStatePtr = ptr::null_mut();
        // SAFETY: a live component and a NULL state pointer: a new state.
        let s = unsafe { api::fmi2GetFMUstate(self.fmu.c, &mut state) };
        if self.fmu.check(s, "fmi2GetFMUstate") == Status::Ok && !state.is_null() {
            self.fmu.states.push(state);
            let _ = self.serialize(state);
        }
    }

    fn run(&mut self, op: Op) {
        match op {
            Op::Speed(v) => {
                self.set_real(vr("speed"), v.pick(0.0, 100.0));
            }
            Op::Derivative(n) => {
                let (speed, value) = (vr("speed"), n.value());
                self.script.line(|| format!("set_input_derivative {speed}={value:?}"));
                // SAFETY: arrays of one.
                let s = unsafe { api::fmi2SetRealInputDerivatives(self.fmu.c, &speed, 1, &1, &value) };
                if self.fmu.check(s, "fmi2SetRealInputDerivatives") == Status::Ok {
                    assert!(value.is_finite(), "a derivative of {value} accepted");
                }
            }
            Op::Step(h) => {
                self.step(None, h.value());
            }
            Op::StepAt(t, h) => {
                self.step(Some(t.value()), h.value());
            }
            Op::Steps { h, count, speed } => {
                let speed = speed.pick(0.0, 100.0);
                for _ in 0..count % 32 {
                    if self.set_real(vr("speed"), speed) != Status::Ok || self.step(None, h.value()) != Status::Ok {
                        break;
                    }
                }
            }
            Op::Parameter(i, v) => {
                let parameters = real_parameters();
                let (vr_, min, max) = parameters[i as usize % parameters.len()];
                self.set_real(vr_, v.pick(min, max));
            }
            Op::Integer(i, v) => {
                let integers = integers();
                let (vr_, min, max) = integers[i as usize % integers.len()];
                self.set_integer(vr_, v.pick(min, max));
            }
            Op::Save => self.save(),
            Op::Restore(slot) => {
                if !self.fmu.states.is_empty() {
                    let i = slot as usize % self.fmu.states.len();
                    self.script.line(|| format!("restore {i}"));
                    self.distance = None;
                    // SAFETY: a state of this instance.
                    let s = unsafe { api::fmi2SetFMUstate(self.fmu.c, self.fmu.states[i]) };
                    if self.fmu.check(s, "fmi2SetFMUstate") == Status::Ok {
                        self.check_values("a restored state");
                    }
                }
            }
            Op::Transfer { slot, damage, reseal } => {
                let Some(&state) = self.fmu.states.get(slot as usize % self.fmu.states.len().max(1)) else { return };
                let Some(mut bytes) = self.serialize(state) else { return };
                for &(at, xor) in damage.iter().take(8) {
                    let i = at as usize % bytes.len();
                    bytes[i] ^= xor;
                }
                if reseal {
                    let n = bytes.len() - 8;
                    let sum = checksum(&bytes[..n]);
                    bytes[n..].copy_from_slice(&sum.to_le_bytes());
                }
                self.script
                    .line(|| format!("{} {}", if reseal { "deserialize" } else { "deserialize_raw" }, hex(&bytes)));
                self.distance = None;
                let mut restored: FmuStatePtr = ptr::null_mut();
                // SAFETY: the buffer holds bytes.len() bytes; the new state is ours to free.
                unsafe {
                    let s = api::fmi2DeSerializeFMUstate(self.fmu.c, bytes.as_ptr().cast(), bytes.len(), &mut restored);
                    self.fmu.check(s, "fmi2DeSerializeFMUstate");
                    if !restored.is_null() {
                        self.fmu.states.push(restored);
                        if self.fmu.check(api::fmi2SetFMUstate(self.fmu.c, restored), "fmi2SetFMUstate") == Status::Ok {
                            self.check_values("a deserialized state");
                            let _ = self.serialize(restored);
                        }
                    }
                }
            }
            Op::Reset => {
                self.script.line(|| "reset".into());
                self.distance = None;
                // SAFETY: a live component.
                self.fmu.check(unsafe { api::fmi2Reset(self.fmu.c) }, "fmi2Reset");
            }
            Op::Initialize => {
                self.initialize();
            }
            Op::Terminate => {
                self.script.line(|| "terminate".into());
                // SAFETY: a live component.
                self.fmu.check(unsafe { api::fmi2Terminate(self.fmu.c) }, "fmi2Terminate");
            }
            Op::Read => {
                self.script.line(|| "read".into());
                self.check_values("read");
            }
        }
    }
}

/// The Integer and Enumeration parameters with their declared ranges.
fn integers() -> Vec<(u32, f64, f64)> {
    VARIABLES
        .iter()
        .filter(|v| {
            v.causality == Causality::Parameter && matches!(v.value_type, ValueType::Integer | ValueType::Enumeration)
        })
        .map(|v| (v.vr, v.min.unwrap(), v.max.unwrap()))
        .collect()
}

fuzz_target!(|input: Input| {
    let mut run = Run { fmu: Fmu::new("road_profile %s%n"), script: Script::new(), distance: None };
    run.script.line(|| format!("# {input:?}").replace('\n', " "));
    // The parameter set: each value accepted exactly when inside its range; a refusal ends it.
    let reals = real_parameters();
    let integers = integers();
    let mut accepted = true;
    let mut set: Vec<(u32, f64)> = Vec::new();
    for (i, v) in input.reals.iter().take(32) {
        let (vr_, min, max) = reals[*i as usize % reals.len()];
        let value = v.pick(min, max);
        let inside = value.is_finite() && VARIABLES[vr_ as usize].range_violation(value).is_none();
        let s = run.set_real(vr_, value);
        assert_eq!(s == Status::Ok, inside, "{} = {value}: {s:?}", VARIABLES[vr_ as usize].name);
        if s != Status::Ok {
            accepted = false;
            break;
        }
        set.push((vr_, value));
    }
    for (i, v) in input.integers.iter().take(16).filter(|_| accepted) {
        let (vr_, min, max) = integers[*i as usize % integers.len()];
        let value = v.pick(min, max);
        let s = run.set_integer(vr_, value);
        assert_eq!(s == Status::Ok, (min..=max).contains(&(value as f64)), "{vr_} = {value}: {s:?}");
        if s != Status::Ok {
            accepted = false;
            break;
        }
        set.push((vr_, value as f64));
    }
    let value = |name: &str| {
        let vr_ = vr(name);
        set.iter().rev().find(|(v, _)| *v == vr_).map_or_else(|| VARIABLES[vr_ as usize].start.unwrap(), |&(_, x)| x)
    };
    let cam_fits = value("enveloping") != 2.0 || value("cam_spacing") < 2.0 * value("cam_a");
    let s = run.initialize();
    if accepted && cam_fits {
        assert_eq!(s, Status::Ok, "initialization refused an accepted parameter set");
        run.check_values("initialized");
    } else if accepted {
        assert_eq!(s, Status::Error, "a cam_spacing of at least twice cam_a initialized");
    }
    for op in input.ops.into_iter().take(64) {
        run.run(op);
    }
    run.check_values("end");
});
