//! RoadProfile's and ValveController's FMI 3.0 Co-Simulation through their real debug cdylibs
//! (dlopen), beside the FMI 2.0 Co-Simulation of the same library: runs bit for bit equal to
//! FMI 2.0's (varying inputs and step sizes, several configurations), Model Exchange and event
//! mode refused with the reason, calls out of phase, NULL, stale and foreign instances (an
//! FMI 2.0 component of the same library, an instance of the other library) refused, and FMU
//! states saved, restored, serialized and deserialized replaying the same steps.

#[allow(dead_code)] // VehicleCargo's cdylib is not built here
mod common;
#[path = "common/raw_fmu3.rs"]
mod raw_fmu3;

use std::ffi::{c_void, CString};
use std::path::Path;
use std::ptr;
use std::sync::OnceLock;

use xtask::archive::{FmuCrate, Standard, ROAD_PROFILE, VALVE_CONTROLLER};
use xtask::host::raw::{self, Api, CallbackFunctions, Component};
use xtask::host::raw3::{Api3, FmuState};
use xtask::host::{LogRecord, Status};

use raw_fmu3::{RawFmu3, ERROR, OK};
const H: f64 = 0.0025;
/// Every third step is half as long, every third twice: both FMUs take any step.
const STEPS: [f64; 3] = [H, 0.5 * H, 2.0 * H];

/// One companion FMU: its library, the inputs a test drives and the values it compares.
struct Companion {
    fmu: FmuCrate,
    library: fn() -> &'static Path,
    /// Real inputs, each step's values from `input(k, index)`.
    inputs: &'static [&'static str],
    input: fn(usize, usize) -> f64,
    /// The Reals compared after every step.
    observed: &'static [&'static str],
    /// Parameter sets, each a run: (name, value), set before initialization.
    configurations: &'static [&'static [(&'static str, f64)]],
}

const ROAD: Companion = Companion {
    fmu: ROAD_PROFILE,
    library: common::road_profile_cdylib,
    inputs: &["speed"],
    input: |k, _| 15.0 + 10.0 * (k as f64 / 50.0).sin(),
    observed: &["q1", "q2", "q3", "q4", "distance"],
    configurations: &[
        &[],
        &[
            ("road_class", 5.0),
            ("seed", 7.0),
            ("lr_correlation", 0.5),
            ("event1_kind", 1.0),
            ("event1_position", 10.0),
            ("event2_kind", 3.0),
            ("event2_position", 20.0),
            ("event2_tracks", 1.0),
        ],
    ],
};

const VALVES: Companion = Companion {
    fmu: VALVE_CONTROLLER,
    library: common::valve_controller_cdylib,
    inputs: &["h_rl", "h_rr", "h_rl_vel", "h_rr_vel", "body_rl_z_vel", "body_rr_z_vel"],
    input: |k, i| {
        // h_rl (and its rate, the body above it) speeds up from below the crossover frequency
        // of frequencySelective to above it half-way; h_rr stays above it.
        let t = k as f64 * H;
        let faster = if i % 2 == 0 && t > 1.2 { 2.8 } else { 1.0 };
        let f = [1.1, 2.3, 1.1, 2.3, 0.9, 1.7][i] * faster * std::f64::consts::TAU;
        let amplitude = if i < 2 { 0.02 } else { 0.1 };
        amplitude * (f * t + i as f64).sin()
    },
    observed: &["valve_rl", "valve_rr", "freq_rl", "freq_rr"],
    configurations: &[&[], &[("strategy", 4.0)], &[("strategy", 5.0), ("min_dwell_time", 0.0)]],
};

const COMPANIONS: [&Companion; 2] = [&ROAD, &VALVES];

/// A companion's libraries' entry points of both standards (opened once), its FMI 3.0
/// description and its value references and types by name.
struct Loaded {
    fmi2: Api,
    fmi3: Api3,
    guid: String,
    xml: String,
}

impl Companion {
    fn loaded(&self) -> &'static Loaded {
        static LOADED: OnceLock<[Loaded; 2]> = OnceLock::new();
        let all = LOADED.get_or_init(|| {
            COMPANIONS.map(|c| {
                let path = (c.library)();
                let texts = c.fmu.texts_in(Standard::Fmi3).unwrap();
                Loaded {
                    fmi2: raw::open(path).unwrap_or_else(|e| panic!("{e}")).1,
                    fmi3: raw::open_with::<Api3>(path).unwrap_or_else(|e| panic!("{e}")).1,
                    guid: texts.guid,
                    xml: texts.model_description,
                }
            })
        });
        &all[COMPANIONS.iter().position(|c| c.fmu == self.fmu).unwrap()]
    }

    /// The value reference of `name` and its FMI 3.0 element (Float64, Int32, Enumeration).
    fn variable(&self, name: &str) -> (u32, &'static str) {
        let xml = &self.loaded().xml;
        let tag = format!(" name=\"{name}\" valueReference=\"");
        let at = xml.find(&tag).unwrap_or_else(|| panic!("{} has no {name}", self.fmu.model_identifier));
        let element = xml[..at].rsplit('<').next().unwrap();
        (xml[at + tag.len()..].split('"').next().unwrap().parse().unwrap(), element)
    }

    fn vrs(&self, names: &[&str]) -> Vec<u32> {
        names.iter().map(|n| self.variable(n).0).collect()
    }

    /// FMI 3.0's `time`, after the model's own variables.
    fn time(&self) -> u32 {
        self.variable("time").0
    }
}

/// An FMI 3.0 Co-Simulation instance of a companion: the shared raw one with its parameters.
struct Fmu3(RawFmu3);

impl std::ops::Deref for Fmu3 {
    type Target = RawFmu3;
    fn deref(&self) -> &RawFmu3 {
        &self.0
    }
}

impl Fmu3 {
    /// fmi3InstantiateCoSimulation (with `event_mode`), or the log of the refusal.
    fn try_new(c: &Companion, event_mode: bool) -> Result<Fmu3, Vec<LogRecord>> {
        let token = CString::new(c.loaded().guid.as_str()).unwrap();
        RawFmu3::co_simulation(c.loaded().fmi3, c"fmi3-companion", &token, event_mode).map(Fmu3)
    }

    /// Instantiated with `parameters` set, initialized at t = 0, in Step Mode.
    fn running(c: &Companion, parameters: &[(&str, f64)]) -> Fmu3 {
        let fmu = Fmu3::try_new(c, false).unwrap_or_else(|log| panic!("refused: {log:?}"));
        for &(name, value) in parameters {
            assert_eq!(fmu.set_parameter(c, name, value), OK, "{name} = {value}: {:?}", fmu.log());
        }
        fmu.initialize();
        fmu
    }

    /// fmi3SetFloat64, fmi3SetInt32 or fmi3SetInt64 of `name`, as its type says.
    fn set_parameter(&self, c: &Companion, name: &str, value: f64) -> i32 {
        let (vr, element) = c.variable(name);
        // SAFETY: one value reference and one value.
        unsafe {
            match element {
                "Float64" => (self.api.set_float64)(self.i, &vr, 1, &value, 1),
                "Int32" => (self.api.set_int32)(self.i, &vr, 1, &(value as i32), 1),
                _ => (self.api.set_int64)(self.i, &vr, 1, &(value as i64), 1),
            }
        }
    }
}

/// An FMI 2.0 Co-Simulation component of the same library with `parameters`, initialized at
/// t = 0; free it with `fmi2.free_instance`.
fn fmi2_component(c: &Companion, parameters: &[(&str, f64)]) -> (Component, Box<CallbackFunctions>) {
    let fmi2 = c.loaded().fmi2;
    let callbacks = Box::new(CallbackFunctions::quiet());
    let guid = CString::new(c.loaded().guid.as_str()).unwrap();
    // SAFETY: valid strings, arrays and callbacks that outlive the component.
    unsafe {
        let component = (fmi2.instantiate)(c"fmi2".as_ptr(), 1, guid.as_ptr(), ptr::null(), &*callbacks, 0, 0);
        assert!(!component.is_null());
        for &(name, value) in parameters {
            let (vr, element) = c.variable(name);
            let status = match element {
                "Float64" => (fmi2.set_real)(component, &vr, 1, &value),
                _ => (fmi2.set_integer)(component, &vr, 1, &(value as i32)),
            };
            assert_eq!(status, OK, "{name} = {value}");
        }
        assert_eq!((fmi2.setup_experiment)(component, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((fmi2.enter_initialization_mode)(component), OK);
        assert_eq!((fmi2.exit_initialization_mode)(component), OK);
        (component, callbacks)
    }
}

/// The inputs of step `k`, set on both, then the step, from `t`; returns the next time.
fn step_both(c: &Companion, fmu: &Fmu3, component: Component, k: usize, t: f64) -> f64 {
    let fmi2 = c.loaded().fmi2;
    let ins = c.vrs(c.inputs);
    let u: Vec<f64> = (0..ins.len()).map(|i| (c.input)(k, i)).collect();
    let h = STEPS[k % 3];
    assert_eq!(fmu.set(&ins, &u), OK);
    assert_eq!(fmu.step(t, h), (OK, t + h), "{:?}", fmu.log());
    // SAFETY: arrays valid for their counts.
    unsafe {
        assert_eq!((fmi2.set_real)(component, ins.as_ptr(), ins.len(), u.as_ptr()), OK);
        assert_eq!((fmi2.do_step)(component, t, h, 1), OK);
    }
    t + h
}

fn fmi2_get(c: &Companion, component: Component, vrs: &[u32]) -> Vec<f64> {
    let mut out = vec![f64::NAN; vrs.len()];
    // SAFETY: arrays valid for their counts.
    unsafe { assert_eq!((c.loaded().fmi2.get_real)(component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()), OK) };
    out
}

#[test]
fn co_simulation_runs_equal_fmi2_of_the_same_library_bit_for_bit() {
    for c in COMPANIONS {
        let fmi2 = c.loaded().fmi2;
        let outs = c.vrs(c.observed);
        for parameters in c.configurations {
            let fmu = Fmu3::running(c, parameters);
            let (component, _callbacks) = fmi2_component(c, parameters);
            let (mut t, mut seen) = (0.0, Vec::new());
            for k in 0..900 {
                t = step_both(c, &fmu, component, k, t);
                let (status, y3) = fmu.get(&outs);
                assert_eq!(status, OK);
                let y2 = fmi2_get(c, component, &outs);
                assert_eq!(y3.map_bits(), y2.map_bits(), "{} {parameters:?}, step {k}", c.fmu.model_identifier);
                seen.push(y3);
            }
            assert_eq!(fmu.get(&[c.time()]), (OK, vec![t]));
            // Not a constant run: every compared value takes at least two values.
            for (j, name) in c.observed.iter().enumerate() {
                let first = seen[0][j];
                assert!(seen.iter().any(|y| y[j] != first), "{name} never changes with {parameters:?}");
            }
            // SAFETY: made above, freed once.
            unsafe { (fmi2.free_instance)(component) };
        }
    }
}

/// Bit patterns: equal numbers with equal signs of zero.
trait MapBits {
    fn map_bits(&self) -> Vec<u64>;
}

impl MapBits for Vec<f64> {
    fn map_bits(&self) -> Vec<u64> {
        self.iter().map(|x| x.to_bits()).collect()
    }
}

/// FMI 3.0 has no input derivatives in Co-Simulation: the speed set before a step is the
/// speed of the whole step, and the road's first-order output derivatives are FMI 2.0's.
#[test]
fn road_profile_holds_its_speed_over_a_step_and_gives_fmi2_output_derivatives() {
    let c = &ROAD;
    let fmu = Fmu3::running(c, &[]);
    let (component, _callbacks) = fmi2_component(c, &[]);
    let (speed, distance) = (c.vrs(&["speed"]), c.vrs(&["distance"]));
    let wheels = c.vrs(&["q1", "q2", "q3", "q4"]);
    let mut t = 0.0;
    for k in 0..200 {
        let before = fmu.get(&distance).1[0];
        t = step_both(c, &fmu, component, k, t);
        let advance = fmu.get(&distance).1[0] - before;
        let held = (c.input)(k, 0) * STEPS[k % 3];
        assert!((advance - held).abs() <= 1e-12 * held, "step {k}: {advance} m, not {held} m");
        let orders = [1; 4];
        let (mut d3, mut d2) = ([f64::NAN; 4], [f64::NAN; 4]);
        // SAFETY: four of each.
        unsafe {
            let api = fmu.api;
            assert_eq!(
                (api.get_output_derivatives)(fmu.i, wheels.as_ptr(), 4, orders.as_ptr(), d3.as_mut_ptr(), 4),
                OK
            );
            let f = c.loaded().fmi2.get_real_output_derivatives;
            assert_eq!(f(component, wheels.as_ptr(), 4, orders.as_ptr(), d2.as_mut_ptr()), OK);
        }
        assert_eq!(d3.map(f64::to_bits), d2.map(f64::to_bits), "step {k}");
        assert!(d3.iter().all(|d| d.is_finite()));
    }
    assert_eq!(fmu.get(&speed).1, vec![(c.input)(199, 0)]);
    // SAFETY: made above, freed once.
    unsafe { (c.loaded().fmi2.free_instance)(component) };
}

#[test]
fn model_exchange_and_event_mode_are_refused_with_the_reason() {
    for c in COMPANIONS {
        let api = c.loaded().fmi3;
        let token = CString::new(c.loaded().guid.as_str()).unwrap();
        let log = RawFmu3::model_exchange(api, c"me", &token).err().expect("Model Exchange refused");
        let refused = |log: &[LogRecord], mention: &str| {
            log.iter().any(|r| r.status == Status::Error && r.message.contains(mention))
        };
        assert!(refused(&log, "Co-Simulation only"), "{log:?}");
        let log = Fmu3::try_new(c, true).err().expect("eventModeUsed refused");
        assert!(refused(&log, "eventModeUsed"), "{log:?}");

        // Model Exchange's functions and the event mode's on a running Co-Simulation instance.
        let fmu = Fmu3::running(c, &[]);
        let i = fmu.i;
        // SAFETY (each call): valid pointers and counts; each call is refused before it reads them.
        let calls: [&dyn Fn() -> i32; 11] = unsafe {
            [
                &|| (api.enter_event_mode)(i),
                &|| {
                    let (mut flags, mut next) = ([false; 5], 0.0);
                    let [a, b, c, d, e] = flags.each_mut();
                    (api.update_discrete_states)(i, a, b, c, d, e, &mut next)
                },
                &|| (api.enter_continuous_time_mode)(i),
                &|| (api.completed_integrator_step)(i, true, &mut false, &mut false),
                &|| (api.set_time)(i, 1.0),
                &|| (api.set_continuous_states)(i, [0.0].as_ptr(), 0),
                &|| (api.get_continuous_states)(i, [0.0].as_mut_ptr(), 0),
                &|| (api.get_continuous_state_derivatives)(i, [0.0].as_mut_ptr(), 1),
                &|| (api.get_nominals_of_continuous_states)(i, [0.0].as_mut_ptr(), 0),
                &|| (api.get_event_indicators)(i, [0.0].as_mut_ptr(), 0),
                &|| (api.get_number_of_continuous_states)(i, &mut 0),
            ]
        };
        for (k, call) in calls.iter().enumerate() {
            fmu.assert_refused(call(), &["not supported", "Co-Simulation only"]);
            assert_eq!(fmu.step(0.0, H).0, ERROR, "call {k} left the error state");
            fmu.reset();
            // SAFETY: a live instance.
            unsafe {
                assert_eq!((api.enter_initialization_mode)(i, false, 0.0, 0.0, false, 0.0), OK);
                assert_eq!((api.exit_initialization_mode)(i), OK);
            }
        }
        assert_eq!(fmu.step(0.0, H), (OK, H));
    }
}

#[test]
fn calls_out_of_phase_are_refused_and_only_reset_recovers() {
    for c in COMPANIONS {
        let fmu = Fmu3::try_new(c, false).unwrap();
        let outs = c.vrs(c.observed);
        let status = fmu.step(0.0, H).0;
        fmu.assert_refused(status, &["fmi3DoStep", "illegal call sequence", "Instantiated"]);
        fmu.reset();
        // FMI 3.0 lets values be read in Instantiated (unlike 2.0).
        let (status, values) = fmu.get(&outs);
        assert_eq!((status, values.len()), (OK, outs.len()), "{:?}", c.observed);
        assert!(values.iter().all(|v| v.is_finite()), "{:?}: {values:?}", c.observed);
        fmu.reset();
        // SAFETY: a live instance.
        unsafe {
            assert_eq!((fmu.api.enter_initialization_mode)(fmu.i, false, 0.0, 0.0, false, 0.0), OK);
            fmu.assert_refused((fmu.api.enter_initialization_mode)(fmu.i, false, 0.0, 0.0, false, 0.0), &["illegal"]);
            fmu.reset();
            assert_eq!((fmu.api.enter_initialization_mode)(fmu.i, false, 0.0, 0.0, false, 0.0), OK);
            assert_eq!((fmu.api.exit_initialization_mode)(fmu.i), OK);
        }
        // Running: a fixed parameter can no longer be set, an output never, time is not settable.
        let &(parameter, value) = c.configurations.iter().flat_map(|p| p.iter()).next().unwrap();
        fmu.assert_refused(fmu.set_parameter(c, parameter, value), &["fmi3Set", parameter]);
        let fmu = Fmu3::running(c, &[]);
        fmu.assert_refused(fmu.set(&outs[..1], &[0.5]), &["fmi3SetFloat64", c.observed[0]]);
        fmu.reset();
        let fmu = Fmu3::running(c, &[]);
        fmu.assert_refused(fmu.set(&[c.time()], &[1.0]), &["time", "independent"]);
        let fmu = Fmu3::running(c, &[]);
        // A step from a time that is not the instance's, a negative or NaN step.
        for (t, h) in [(1.0, H), (0.0, -H), (0.0, f64::NAN)] {
            let status = fmu.step(t, h).0;
            fmu.assert_refused(status, &["fmi3DoStep"]);
            assert_eq!(fmu.get(&[c.time()]), (OK, vec![0.0]), "a refused step moved time");
            fmu.reset();
            // SAFETY: a live instance.
            unsafe {
                assert_eq!((fmu.api.enter_initialization_mode)(fmu.i, false, 0.0, 0.0, false, 0.0), OK);
                assert_eq!((fmu.api.exit_initialization_mode)(fmu.i), OK);
            }
        }
        // NULL out-pointers of fmi3DoStep.
        // SAFETY: NULL where the test says.
        let status = unsafe {
            let mut last = 0.0;
            (fmu.api.do_step)(fmu.i, 0.0, H, true, ptr::null_mut(), ptr::null_mut(), ptr::null_mut(), &mut last)
        };
        fmu.assert_refused(status, &["must not be NULL"]);
        fmu.reset();
        // SAFETY: valid arrays, NULL values with a non-zero count.
        let status = unsafe { (fmu.api.get_float64)(fmu.i, outs.as_ptr(), 1, ptr::null_mut(), 1) };
        fmu.assert_refused(status, &["values[]"]);
    }
}

#[test]
fn null_stale_and_foreign_instances_are_refused() {
    let other = |c: &Companion| COMPANIONS.into_iter().find(|o| o.fmu != c.fmu).unwrap();
    for c in COMPANIONS {
        let (fmi2, api) = (c.loaded().fmi2, c.loaded().fmi3);
        let (component, _callbacks) = fmi2_component(c, &[]);
        let freed = Fmu3::try_new(c, false).unwrap().i;
        let foreign_library = Fmu3::running(other(c), &[]);
        let mut block = [0u64; 64];
        let garbage = block.as_mut_ptr().cast::<c_void>();
        for i in [ptr::null_mut(), component, freed, foreign_library.i, garbage] {
            let (mut out, mut b, mut last, mut state) = ([0.0], false, 0.0, ptr::null_mut());
            // SAFETY: the instance pointers are what the test is about; the arrays are valid.
            unsafe {
                assert_eq!((api.do_step)(i, 0.0, H, true, &mut b, &mut b, &mut b, &mut last), ERROR);
                assert_eq!((api.get_float64)(i, [0].as_ptr(), 1, out.as_mut_ptr(), 1), ERROR);
                assert_eq!((api.get_fmu_state)(i, &mut state), ERROR);
                assert_eq!((api.set_time)(i, 0.0), ERROR);
                assert_eq!((api.reset)(i), ERROR);
                (api.free_instance)(i);
            }
        }
        // What was handed in untouched still works: the FMI 2.0 component and the other library's.
        // SAFETY: a live component.
        unsafe { assert_eq!((fmi2.do_step)(component, 0.0, H, 1), OK) };
        assert_eq!(foreign_library.step(0.0, H), (OK, H));
        // The other way round: an FMI 3.0 instance is no FMI 2.0 component.
        let fmu = Fmu3::running(c, &[]);
        // SAFETY: as above.
        unsafe {
            assert_eq!((fmi2.do_step)(fmu.i, 0.0, H, 1), ERROR);
            (fmi2.free_instance)(fmu.i);
        }
        assert_eq!(fmu.step(0.0, H), (OK, H), "fmi2FreeInstance left the FMI 3.0 instance alone");
        // SAFETY: made above, freed once.
        unsafe { (fmi2.free_instance)(component) };
    }
}

/// fmi3GetFMUState, fmi3SerializedFMUStateSize, fmi3SerializeFMUState and fmi3FreeFMUState:
/// the bytes of the current state.
fn serialized(fmu: &Fmu3) -> Vec<u8> {
    let api = fmu.api;
    let (mut state, mut size): (FmuState, usize) = (ptr::null_mut(), 0);
    // SAFETY: valid pointers and counts.
    unsafe {
        assert_eq!((api.get_fmu_state)(fmu.i, &mut state), OK);
        assert_eq!((api.serialized_fmu_state_size)(fmu.i, state, &mut size), OK);
        let mut bytes = vec![0; size];
        assert_eq!((api.serialize_fmu_state)(fmu.i, state, bytes.as_mut_ptr(), size), OK);
        assert_eq!((api.free_fmu_state)(fmu.i, &mut state), OK);
        bytes
    }
}

#[test]
fn fmu_states_saved_restored_and_serialized_replay_the_same_steps() {
    for c in COMPANIONS {
        let api = c.loaded().fmi3;
        let parameters = c.configurations.last().unwrap();
        let fmu = Fmu3::running(c, parameters);
        let (component, _callbacks) = fmi2_component(c, parameters);
        let outs = c.vrs(c.observed);
        let mut t = 0.0;
        for k in 0..300 {
            t = step_both(c, &fmu, component, k, t);
        }
        let mut state: FmuState = ptr::null_mut();
        // SAFETY: a valid out-pointer.
        unsafe { assert_eq!((api.get_fmu_state)(fmu.i, &mut state), OK) };
        let bytes = serialized(&fmu);
        let replay = |fmu: &Fmu3| {
            let (mut t, mut rows) = (t, Vec::new());
            for k in 300..450 {
                let u: Vec<f64> = (0..c.inputs.len()).map(|i| (c.input)(k, i)).collect();
                assert_eq!(fmu.set(&c.vrs(c.inputs), &u), OK);
                let (status, next) = fmu.step(t, STEPS[k % 3]);
                assert_eq!(status, OK);
                t = next;
                rows.push(fmu.get(&outs).1.map_bits());
            }
            rows
        };
        let first = replay(&fmu);
        // SAFETY: the state saved above.
        unsafe { assert_eq!((api.set_fmu_state)(fmu.i, state), OK) };
        assert_eq!(fmu.get(&[c.time()]), (OK, vec![t]));
        assert_eq!(replay(&fmu), first, "{}: restored state", c.fmu.model_identifier);
        // Into a fresh instance, from the bytes.
        let fresh = Fmu3::try_new(c, false).unwrap();
        let mut restored: FmuState = ptr::null_mut();
        // SAFETY: valid bytes and pointers.
        unsafe {
            assert_eq!((api.deserialize_fmu_state)(fresh.i, bytes.as_ptr(), bytes.len(), &mut restored), OK);
            assert_eq!((api.set_fmu_state)(fresh.i, restored), OK);
            assert_eq!((api.free_fmu_state)(fresh.i, &mut restored), OK);
            assert!(restored.is_null());
        }
        assert_eq!(serialized(&fresh), bytes, "the state serializes as it was deserialized");
        assert_eq!(replay(&fresh), first, "{}: deserialized state", c.fmu.model_identifier);
        // An FMI 2.0 state of the same library is no FMI 3.0 state, and a damaged blob is refused.
        let mut fmi2_state = ptr::null_mut();
        // SAFETY: valid pointers.
        unsafe {
            let fmi2 = c.loaded().fmi2;
            assert_eq!((fmi2.get_fmu_state)(component, &mut fmi2_state), OK);
            fmu.assert_refused((api.set_fmu_state)(fmu.i, fmi2_state), &["fmi3SetFMUState", "not a live state"]);
            fmu.reset();
            assert_eq!((fmi2.free_fmu_state)(component, &mut fmi2_state), OK);
            assert_eq!((fmi2.set_fmu_state)(component, state), ERROR, "an FMI 3.0 state in fmi2SetFMUstate");
            assert_eq!((api.free_fmu_state)(fmu.i, &mut state), OK);
            let mut damaged = bytes.clone();
            damaged[bytes.len() / 2] ^= 1;
            let status = (api.deserialize_fmu_state)(fmu.i, damaged.as_ptr(), damaged.len(), &mut restored);
            fmu.assert_refused(status, &["checksum"]);
            (fmi2.free_instance)(component);
        }
    }
}
