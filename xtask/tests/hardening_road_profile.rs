//! RoadProfile under hostile input, through its real debug cdylib (dlopen, `xtask::host` on the
//! raw FMI table of `xtask::host::raw`): steps too long or not finite, non-finite and huge
//! speeds and speed derivatives, serialized states no run reaches; the time and memory of one
//! step; and the call sequences the `road_profile` fuzz target found (fuzz/regressions/
//! road_profile/*.calls, replayed here). NULL pointers, foreign components, unknown value
//! references and the life cycle are the generic FMI layer's, covered for both FMUs by
//! hardening/. The bugs these tests pin are R1–R6 in docs/robustness.md.

#[allow(dead_code)] // VehicleCargo's cdylib is not built here
mod common;

use common::road_profile::{library, texts, vr};

use std::ffi::c_int;

use fmi2::bytes::checksum;
use xtask::host::{Instance, Library, LogRecord, Status};

/// The default experiment's communication step.
const H: f64 = 0.0025;

/// Every Real the host may read: the speed, q1–q4 and the distance.
fn reals() -> Vec<u32> {
    ["speed", "q1", "q2", "q3", "q4", "distance"].map(vr).to_vec()
}

fn instance<'lib>(library: &'lib Library, name: &str) -> Instance<'lib> {
    Instance::instantiate(library, name, &texts().guid, true).unwrap_or_else(|rejected| panic!("{rejected}"))
}

/// Instantiated → stepComplete at t = 0, no stop time.
#[track_caller]
fn initialize(fmu: &mut Instance) {
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
}

#[track_caller]
fn read(fmu: &Instance) -> Vec<f64> {
    let vrs = reals();
    let mut values = vec![f64::NAN; vrs.len()];
    assert_eq!(fmu.get_real(&vrs, &mut values), Status::Ok, "{:#?}", fmu.log());
    assert!(values.iter().all(|v| v.is_finite()), "{values:?} read with fmi2OK");
    values
}

/// `status` is fmi2Error, and an error message of `function` names all of `mentions`.
#[track_caller]
fn assert_refused(fmu: &Instance, status: Status, function: &str, mentions: &[&str]) {
    assert_answered(fmu, (status, Status::Error), function, mentions);
}

/// `status` is Discard (a shorter step may do) and the log names the cause.
#[track_caller]
fn assert_discarded(fmu: &Instance, status: Status, function: &str, mentions: &[&str]) {
    assert_answered(fmu, (status, Status::Discard), function, mentions);
}

#[track_caller]
fn assert_answered(fmu: &Instance, (status, expected): (Status, Status), function: &str, mentions: &[&str]) {
    let log = fmu.log();
    assert_eq!(status, expected, "{function}: expected {expected:?} naming {mentions:?}: {log:#?}");
    let logged = |r: &LogRecord| {
        r.status == expected && r.message.starts_with(function) && mentions.iter().all(|m| r.message.contains(m))
    };
    assert!(log.iter().any(logged), "no message of {function} naming {mentions:?} in {log:#?}");
}

/// The FMU's current time (refused, so None, outside stepComplete).
fn now(fmu: &mut Instance) -> Option<f64> {
    match fmu.get_real_status(xtask::host::StatusKind::LastSuccessfulTime) {
        (Status::Ok, t) => Some(t),
        _ => None,
    }
}

// ---------------------------------------------------------------------------------------------
// 1. Steps.

/// R1: fmi2DoStep of 1e307 s returned fmi2OK with the distance NaN, and q1 from then on read
/// grid point 0 (a constant). Now discarded with a message (shorter steps may do); every value
/// reads as before, and fmi2Reset starts a run that steps normally.
#[test]
fn a_step_of_1e307_s_is_refused_with_a_message_and_changes_nothing() {
    let library = library();
    let mut fmu = instance(&library, "1e307");
    initialize(&mut fmu);
    for k in 0..40 {
        assert_eq!(fmu.do_step(k as f64 * H, H), Status::Ok);
    }
    let before = read(&fmu);
    let t = now(&mut fmu).unwrap();
    for h in [1e307, f64::MAX, 1e20] {
        let status = fmu.do_step(t, h);
        assert_discarded(&fmu, status, "fmi2DoStep", &["one step may", "take steps of at most"]);
        assert_eq!(read(&fmu), before, "a refused step of {h} s changed the values");
        assert_eq!(fmu.reset(), Status::Ok);
        initialize(&mut fmu);
        for k in 0..40 {
            assert_eq!(fmu.do_step(k as f64 * H, H), Status::Ok);
        }
        assert_eq!(read(&fmu), before, "the run after fmi2Reset is not the same road");
    }
    // A long wait at rest advances nothing, so it is no reason to refuse.
    assert_eq!(fmu.set_real(&[vr("speed")], &[0.0]), Status::Ok);
    assert_eq!(fmu.do_step(40.0 * H, 1e12), Status::Ok, "{:#?}", fmu.log());
    assert_eq!(read(&fmu)[5], before[5]);
}

/// At rest a step of any length advances nothing, but a step whose end time overflows is
/// refused by the FMI layer: the time never reads inf with fmi2OK.
#[test]
fn a_step_ending_at_an_infinite_time_is_refused() {
    let library = library();
    let mut fmu = instance(&library, "end time");
    initialize(&mut fmu);
    assert_eq!(fmu.set_real(&[vr("speed")], &[0.0]), Status::Ok);
    assert_eq!(fmu.do_step(0.0, 1e308), Status::Ok, "{:#?}", fmu.log());
    let status = fmu.do_step(1e308, 1e308);
    assert_refused(&fmu, status, "fmi2DoStep", &["not finite"]);
}

/// Peak resident memory of this process, KiB.
fn peak_rss_kib() -> usize {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmHWM:")).expect("VmHWM in /proc/self/status");
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

/// R2: a step of 5e4 s at the default 20 m/s (1000 km) took 3 s and 760 MB (the profile grew
/// 2 cm at a time and forgot old samples only afterwards); longer ones exhausted memory. Counted
/// in work, not time: it is refused before any grid point is generated (the serialized state,
/// which holds the grid the FMU keeps, is unchanged byte for byte, and the peak memory does not
/// grow past 100 MB). The longest step allowed (10 km) grows the peak memory by under 4 MB
/// (before, it held its 5e5 grid points: 8 MB) and keeps at most one wheelbase of grid.
/// Measured in a process of its own, where the peak RSS is this step's.
#[test]
fn long_steps_take_bounded_work_and_memory() {
    common::road_profile_cdylib();
    let output = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "long_steps_child", "--ignored", "--nocapture", "--test-threads=1"])
        .output()
        .unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success() && text.contains("1 passed"), "long_steps_child failed:\n{text}");
    for line in text.lines().filter(|l| l.contains("peak RSS")) {
        eprintln!("{line}");
    }
}

#[test]
#[ignore = "run by long_steps_take_bounded_work_and_memory in a process of its own"]
fn long_steps_child() {
    let library = library();
    let mut fmu = instance(&library, "long steps");
    initialize(&mut fmu);
    assert_eq!(fmu.do_step(0.0, H), Status::Ok);
    let serialized = |fmu: &mut Instance| {
        let state = fmu.get_fmu_state().unwrap();
        let bytes = fmu.serialize_fmu_state(&state).unwrap();
        assert_eq!(fmu.free_fmu_state(state), Status::Ok);
        bytes
    };
    let measure = |fmu: &mut Instance, what: &str, h: f64| {
        let t = now(fmu).unwrap();
        let rss = peak_rss_kib();
        let status = fmu.do_step(t, h);
        let grown = peak_rss_kib() - rss;
        eprintln!("{what}: a step of {h} s: {status:?}, peak RSS +{grown} KiB");
        (status, grown)
    };
    let before = serialized(&mut fmu);
    let (status, grown) = measure(&mut fmu, "R2", 5e4);
    assert_discarded(&fmu, status, "fmi2DoStep", &["50000.0 s", "1000000.0 m", "take steps of at most 500.0 s"]);
    assert!(grown < 100 * 1024, "{grown} KiB");
    // The life-cycle bytes (phase, failed) are now stepFailed's; the time, the distance and
    // the grid are as they were.
    let (before, after) = (Blob::parse(&before).payload, Blob::parse(&serialized(&mut fmu)).payload);
    assert!(after[2..] == before[2..], "the refused step changed the state the FMU holds");
    assert_eq!(fmu.reset(), Status::Ok);
    initialize(&mut fmu);
    assert_eq!(fmu.do_step(0.0, H), Status::Ok);
    let held = serialized(&mut fmu).len();
    let (status, grown) = measure(&mut fmu, "the longest step allowed", 500.0);
    assert_eq!(status, Status::Ok, "{:#?}", fmu.log());
    assert!(grown < 4 * 1024, "{grown} KiB");
    assert!((read(&fmu)[5] - 10_000.05).abs() < 1e-9);
    // One wheelbase of grid (2 cm spacing: a few hundred points) is held, as before the step.
    let after = serialized(&mut fmu).len();
    assert!(after <= held + 8 * 64, "{after} bytes held after, {held} before");
}

// ---------------------------------------------------------------------------------------------
// 2. The speed and its derivative.

/// Initialization mode (`running` false) or a run one step in.
fn started<'lib>(library: &'lib Library, name: &str, running: bool) -> Instance<'lib> {
    let mut fmu = instance(library, name);
    if running {
        initialize(&mut fmu);
        assert_eq!(fmu.do_step(0.0, H), Status::Ok);
    } else {
        assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    }
    fmu
}

/// NaN, ±inf and out-of-range speeds, in initialization and during the run, and non-finite
/// derivatives (the FMI layer's generic checks): refused naming the speed, every value kept.
#[test]
fn non_finite_speeds_and_derivatives_are_refused_and_the_old_values_stay() {
    let library = library();
    let speed = vr("speed");
    for running in [false, true] {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0, 100.5, 1e300] {
            let mut fmu = started(&library, "speed", running);
            let before = read(&fmu);
            let status = fmu.set_real(&[speed], &[bad]);
            assert_refused(&fmu, status, "fmi2SetReal", &["speed"]);
            assert_eq!(read(&fmu), before, "speed = {bad}");
        }
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut fmu = started(&library, "derivative", running);
            let before = read(&fmu);
            let status = fmu.set_real_input_derivatives(&[speed], &[1], &[bad]);
            assert_refused(&fmu, status, "fmi2SetRealInputDerivatives", &["speed", "not finite"]);
            assert_eq!(read(&fmu), before, "derivative {bad}");
        }
    }
}

/// R3: a finite but huge speed derivative (1e300 m/s²) is the FMI layer's to accept; the step
/// it would take the speed out of [0, 100] m/s in is discarded (a shorter one keeps the speed
/// inside), changes nothing, and a shorter step from a state saved before is taken.
#[test]
fn a_huge_speed_derivative_refuses_the_step_and_changes_nothing() {
    let library = library();
    for (derivative, mentions) in [
        (1e300, "beyond its maximum of 100 m/s"),
        (-1e300, "reversing is not supported"),
        (f64::MAX, "beyond its maximum"),
        (8001.0, "100.01"),
    ] {
        let mut fmu = instance(&library, "huge derivative");
        initialize(&mut fmu);
        assert_eq!(fmu.do_step(0.0, H), Status::Ok);
        let before = read(&fmu);
        assert_eq!(fmu.set_real_input_derivatives(&[vr("speed")], &[1], &[derivative]), Status::Ok);
        let saved = fmu.get_fmu_state().expect("fmi2GetFMUstate");
        let status = fmu.do_step(H, 0.01);
        assert_discarded(&fmu, status, "fmi2DoStep", &[mentions]);
        assert_eq!(read(&fmu), before, "derivative {derivative}");
        if derivative == 8001.0 {
            assert_eq!(fmu.set_fmu_state(&saved), Status::Ok);
            assert_eq!(fmu.do_step(H, 0.005), Status::Ok, "{:#?}", fmu.log());
        }
        assert_eq!(fmu.free_fmu_state(saved), Status::Ok);
        assert_eq!(fmu.reset(), Status::Ok);
        initialize(&mut fmu);
        assert_eq!(fmu.do_step(0.0, H), Status::Ok);
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Serialized states no run reaches (valid checksum: a hostile blob).

/// A serialized FMU state taken apart: the layer's frame and RoadProfile's fields in it.
struct Blob {
    /// Magic and format version.
    head: Vec<u8>,
    /// Phase, time, stop time: then the model's bytes.
    payload: Vec<u8>,
}

/// Where the running half's fields start in a payload (Drive::serialize's layout).
struct Layout {
    /// The distance, then its compensation.
    distance: usize,
    rngs: [usize; 2],
    first: usize,
    samples: usize,
}

impl Blob {
    fn parse(bytes: &[u8]) -> Blob {
        let length = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
        let guid = 12;
        let payload = guid + 8 + length(guid);
        Blob { head: bytes[..12].to_vec(), payload: bytes[payload + 8..payload + 8 + length(payload)].to_vec() }
    }

    /// The blob for this build: its GUID, a checksum that matches.
    fn build(&self) -> Vec<u8> {
        let mut out = self.head.clone();
        for part in [texts().guid.as_bytes(), &self.payload] {
            out.extend_from_slice(&(part.len() as u64).to_le_bytes());
            out.extend_from_slice(part);
        }
        let sum = checksum(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    fn layout(&self) -> Layout {
        let p = &self.payload;
        // A length-prefixed f64 array at `at`: where its values start, and where it ends.
        let f64s = |at: usize| (at + 4, at + 4 + 8 * u32::from_le_bytes(p[at..at + 4].try_into().unwrap()) as usize);
        let model = 1 + 1 + 8 + 1 + 8;
        assert_eq!(p[0], 2, "a state of a run (stepComplete)");
        let (_, integers) = f64s(model);
        let (_, speed) = f64s(integers);
        let (_, motion) = f64s(speed);
        let (distance, road) = f64s(motion);
        let rngs = [road, road + 41];
        let (_, first) = f64s(rngs[1] + 41);
        Layout { distance, rngs, first, samples: first + 8 + 4 }
    }

    fn put(&mut self, at: usize, value: impl Into<[u8; 8]>) {
        self.payload[at..at + 8].copy_from_slice(&value.into());
    }
}

fn f64_bytes(v: f64) -> [u8; 8] {
    v.to_le_bytes()
}

/// R4–R6 and the rest of what a restored state must satisfy: each hostile blob is refused
/// naming why; the good one still restores, and fmi2Reset recovers.
#[test]
fn serialized_states_no_run_reaches_are_refused() {
    let library = library();
    let mut fmu = instance(&library, "states");
    initialize(&mut fmu);
    for k in 0..400 {
        assert_eq!(fmu.do_step(k as f64 * H, H), Status::Ok);
    }
    let state = fmu.get_fmu_state().unwrap();
    let good = fmu.serialize_fmu_state(&state).unwrap();
    assert_eq!(fmu.free_fmu_state(state), Status::Ok);
    let blob = Blob::parse(&good);
    assert_eq!(blob.build(), good, "the blob is taken apart and put together exactly");
    let at = blob.layout();
    let mut cases: Vec<(&str, &str, Blob)> = Vec::new();
    let mut case = |what, mentions, change: &dyn Fn(&mut Blob)| {
        let mut b = Blob { head: blob.head.clone(), payload: blob.payload.clone() };
        change(&mut b);
        cases.push((what, mentions, b));
    };
    // R4: xoshiro's all-zero state draws 0 for ever, and the polar method waits for ever for a
    // point inside the unit circle: the first read that generated the road never returned.
    case("an all-zero generator", "all-zero", &|b| (0..4).for_each(|i| b.put(at.rngs[1] + 8 * i, [0; 8])));
    case("a NaN spare normal", "spare normal", &|b| {
        b.payload[at.rngs[0] + 32] = 1;
        b.put(at.rngs[0] + 33, f64_bytes(f64::NAN));
    });
    // R5: samples of ±1e308 overflow the interpolation: NaN outputs from a state accepted.
    case("huge samples", "elevation beyond", &|b| {
        b.put(at.samples, f64_bytes(1e308));
        b.put(at.samples + 16, f64_bytes(-1e308));
    });
    // R6: a window far behind the axles: the next read generated the road from there (up to
    // 5e8 grid points in one call), or one far ahead that had forgotten the axles' road.
    case("a window behind the axles", "does not hold both axles", &|b| b.put(at.first, 0u64.to_le_bytes()));
    case("a window ahead of the axles", "does not hold both axles", &|b| b.put(at.first, 400_000u64.to_le_bytes()));
    case("a window past the end of the road", "reaches beyond", &|b| b.put(at.first, (u64::MAX - 2).to_le_bytes()));
    case("a distance beyond the road", "beyond the end of the road", &|b| b.put(at.distance, f64_bytes(2e7)));
    case("a distance cancelled by its compensation", "rounding error", &|b| {
        b.put(at.distance, f64_bytes(1e300));
        b.put(at.distance + 8, f64_bytes(-1e300));
    });
    // The phase decides which half is read: a run without its road, or a configuration that
    // has travelled, cannot be written, and such bytes do not parse.
    case("a run without its road", "truncated", &|b| b.payload.truncate(at.rngs[0]));
    case("a run in initialization mode", "trailing bytes", &|b| b.payload[0] = 1);
    for (what, mentions, b) in cases {
        let bytes = b.build();
        let status = match fmu.deserialize_fmu_state(&bytes) {
            Ok(state) => {
                let _ = fmu.free_fmu_state(state);
                Status::Ok
            }
            Err(status) => status,
        };
        assert_refused(&fmu, status, "fmi2DeSerializeFMUstate", &[mentions]);
        assert!(!fmu.log().iter().any(|r| r.message.contains("internal error")), "{what}: a panic");
    }
    let state = fmu.deserialize_fmu_state(&good).unwrap();
    assert_eq!(fmu.set_fmu_state(&state), Status::Ok);
    assert_eq!(fmu.free_fmu_state(state), Status::Ok);
    assert_eq!(fmu.do_step(400.0 * H, H), Status::Ok, "{:#?}", fmu.log());
    read(&fmu);
}

// ---------------------------------------------------------------------------------------------
// 4. What the road_profile fuzz target found, replayed: fuzz/regressions/road_profile/*.calls.

/// A number as the fuzz target writes it (Rust's `{:?}`, which round-trips: `NaN`, `inf`).
fn number(text: &str) -> f64 {
    text.parse().unwrap_or_else(|_| panic!("not a number: {text:?}"))
}

/// `vr=value` pairs.
fn pairs<T>(words: &[&str], value: impl Fn(&str) -> T) -> (Vec<u32>, Vec<T>) {
    words
        .iter()
        .map(|w| {
            let (vr, v) = w.split_once('=').unwrap_or_else(|| panic!("not vr=value: {w:?}"));
            (vr.parse::<u32>().unwrap(), value(v))
        })
        .unzip()
}

/// What the fuzz target checks of every value read with fmi2OK (`reals()`' order): finite,
/// the elevations within the road's bounds (±2·MAX_PROCESS, plus 3 m of events), the distance
/// on the road.
fn check_on_road(values: &[f64]) -> Result<(), String> {
    let q_bound = 2.0 * road::profile::MAX_PROCESS + 3.0;
    match values {
        [speed, q @ .., distance]
            if speed.is_finite()
                && q.iter().all(|q| q.abs() <= q_bound)
                && (0.0..=road::MAX_DISTANCE).contains(distance) =>
        {
            Ok(())
        }
        _ => Err(format!("{values:?} read with fmi2OK")),
    }
}

fn hex(text: &str) -> Vec<u8> {
    (0..text.len()).step_by(2).map(|i| u8::from_str_radix(&text[i..i + 2], 16).unwrap()).collect()
}

/// Replays one script (fuzz/README.md, "Regressions", the format): every call must return a
/// defined status without a panic; a refused step must leave every value as it was; every
/// value read with fmi2OK must be finite; and fmi2Reset must then start a run that steps.
fn replay(name: &str, script: &str) {
    let library = library();
    let mut fmu = instance(&library, name);
    let mut states = Vec::new();
    for (n, line) in script.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#')) {
        let words: Vec<&str> = line.split_whitespace().collect();
        let (call, args) = (words[0], &words[1..]);
        let values = |fmu: &Instance| {
            let vrs = reals();
            let mut values = vec![f64::NAN; vrs.len()];
            (fmu.get_real(&vrs, &mut values), values)
        };
        let status = match call {
            "setup_experiment" => fmu.setup_experiment(None, number(args[0]), args.get(1).map(|s| number(s))),
            "enter_initialization_mode" => fmu.enter_initialization_mode(),
            "exit_initialization_mode" => fmu.exit_initialization_mode(),
            "terminate" => fmu.terminate(),
            "reset" => fmu.reset(),
            "set_real" => {
                let (vrs, values) = pairs(args, number);
                fmu.set_real(&vrs, &values)
            }
            "set_integer" => {
                let (vrs, values) = pairs(args, |v| v.parse::<c_int>().unwrap());
                fmu.set_integer(&vrs, &values)
            }
            "set_input_derivative" => {
                let (vrs, values) = pairs(args, number);
                fmu.set_real_input_derivatives(&vrs, &vec![1; vrs.len()], &values)
            }
            "do_step" => {
                let t = if args[0] == "now" { now(&mut fmu).unwrap_or(0.0) } else { number(args[0]) };
                let before = values(&fmu);
                let status = fmu.do_step(t, number(args[1]));
                let after = values(&fmu);
                if status == Status::Ok {
                    // A step taken leaves a point that can be read (R1 read NaN after fmi2OK).
                    assert_eq!(after.0, Status::Ok, "{name}:{}: unreadable after {line}: {:#?}", n + 1, fmu.log());
                } else if before.0 == Status::Ok {
                    assert_eq!(after.1, before.1, "{name}:{}: a refused step changed the values", n + 1);
                }
                status
            }
            "save" => match fmu.get_fmu_state() {
                Ok(state) => {
                    states.push(state);
                    Status::Ok
                }
                Err(status) => status,
            },
            "restore" => match states.len() {
                0 => Status::Ok,
                n => fmu.set_fmu_state(&states[number(args[0]) as usize % n]),
            },
            "deserialize" | "deserialize_raw" => {
                // Resealed for this build (its GUID, the checksum recomputed), unless raw: a
                // blob whose checksum the fuzzer left wrong stays refused for that.
                let bytes = hex(args[0]);
                let bytes = if call == "deserialize" { Blob::parse(&bytes).build() } else { bytes };
                match fmu.deserialize_fmu_state(&bytes) {
                    Ok(state) => {
                        let status = fmu.set_fmu_state(&state);
                        states.push(state);
                        status
                    }
                    Err(status) => status,
                }
            }
            "read" => values(&fmu).0,
            other => panic!("{name}:{}: unknown call {other:?}", n + 1),
        };
        assert!(
            matches!(status, Status::Ok | Status::Warning | Status::Error | Status::Discard),
            "{name}:{}: {line} returned {status:?}",
            n + 1
        );
        let (status, values) = values(&fmu);
        if status == Status::Ok {
            check_on_road(&values).unwrap_or_else(|error| panic!("{name}:{}: after {line}: {error}", n + 1));
        }
    }
    assert!(!fmu.log().iter().any(|r| r.message.contains("internal error")), "{name}: a panic: {:#?}", fmu.log());
    for state in states {
        let _ = fmu.free_fmu_state(state);
    }
    assert_eq!(fmu.reset(), Status::Ok, "{name}: fmi2Reset does not recover: {:#?}", fmu.log());
    initialize(&mut fmu);
    assert_eq!(fmu.do_step(0.0, H), Status::Ok, "{name}");
    read(&fmu);
}

#[test]
fn fuzz_regressions_replay() {
    let folder = xtask::paths::workspace_root().join("fuzz").join("regressions").join("road_profile");
    let mut scripts: Vec<_> = std::fs::read_dir(&folder)
        .unwrap_or_else(|error| panic!("{}: {error}", folder.display()))
        .flatten()
        .map(|entry| entry.path())
        .filter(|path| path.extension().is_some_and(|e| e == "calls"))
        .collect();
    scripts.sort();
    assert!(!scripts.is_empty(), "no *.calls in {}", folder.display());
    for path in &scripts {
        let name = path.file_name().unwrap().to_string_lossy();
        replay(&name, &std::fs::read_to_string(path).unwrap());
    }
    eprintln!("replayed {} road_profile fuzz regressions", scripts.len());
}
