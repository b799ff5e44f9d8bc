//! ValveController's C ABI under hostile input, through its real debug cdylib (dlopen): NULL,
//! foreign and freed components (another model's among them), unknown and mistyped value
//! references, NaN and infinite inputs and parameters, values outside their ranges, the
//! frequency law's inconsistent parameters and steps, bad step sizes and times, hostile
//! serialized states (truncated, damaged, another FMU's, and resealed ones with every payload
//! byte changed); and every value returned with fmi2OK finite, the valves exactly 0 or 1.
//!
//! The variable table comes from the modelDescription the packer renders (xtask links no FMU
//! crate but VehicleCargo: two would clash on the exported fmi2* symbols).

mod common;
#[path = "common/raw_fmu.rs"]
mod raw_fmu;

use std::ffi::{c_char, c_int, CString};
use std::path::Path;
use std::ptr;
use std::sync::OnceLock;

use xtask::archive::{ROAD_PROFILE, VALVE_CONTROLLER};
use xtask::host::raw::{self, Api, CallbackFunctions as Callbacks, Component, FmuStatePointer as State};

use raw_fmu::{RawFmu, ERROR, OK};
use xtask::host::{log, Log, Status};

const H: f64 = 0.0025;
const STRATEGIES: [(&str, c_int); 5] =
    [("passiveOpen", 1), ("passiveClosed", 2), ("skyhook", 3), ("stateSwitched", 4), ("frequencySelective", 5)];

// ---------------------------------------------------------------------------------------------
// The variable table, from the rendered modelDescription.

#[derive(Debug, Clone)]
struct Var {
    name: String,
    vr: u32,
    causality: String,
    type_name: String,
    min: Option<f64>,
    max: Option<f64>,
    start: Option<f64>,
}

/// `name="value"` of the first tag in `tag`.
fn attribute(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let at = tag.find(&key)? + key.len();
    Some(tag[at..at + tag[at..].find('"')?].to_owned())
}

fn parse(xml: &str) -> Vec<Var> {
    xml.split("<ScalarVariable")
        .skip(1)
        .map(|chunk| {
            let chunk = &chunk[..chunk.find("</ScalarVariable>").expect("closed")];
            let head = &chunk[..chunk.find('>').unwrap()];
            let body = &chunk[chunk.find('>').unwrap()..];
            let type_at = body.find('<').unwrap() + 1;
            let type_name: String = body[type_at..].chars().take_while(|c| c.is_alphabetic()).collect();
            let type_tag = &body[type_at..type_at + body[type_at..].find('>').unwrap()];
            let number = |key| attribute(type_tag, key).map(|v| v.parse::<f64>().unwrap());
            Var {
                name: attribute(head, "name").unwrap(),
                vr: attribute(head, "valueReference").unwrap().parse().unwrap(),
                causality: attribute(head, "causality").unwrap_or_else(|| "local".into()),
                type_name,
                min: number("min"),
                max: number("max"),
                start: number("start"),
            }
        })
        .collect()
}

struct Table {
    guid: String,
    vars: Vec<Var>,
}

fn table() -> &'static Table {
    static TABLE: OnceLock<Table> = OnceLock::new();
    TABLE.get_or_init(|| {
        let texts = VALVE_CONTROLLER.texts().unwrap();
        Table { guid: texts.guid, vars: parse(&texts.model_description) }
    })
}

fn var(name: &str) -> &'static Var {
    table().vars.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}"))
}

fn vr(name: &str) -> u32 {
    var(name).vr
}

fn of(causality: &str) -> Vec<&'static Var> {
    table().vars.iter().filter(|v| v.causality == causality).collect()
}

/// Every Real the FMU computes: the valves and the frequency estimates.
fn observed() -> Vec<u32> {
    table().vars.iter().filter(|v| v.causality == "output" || v.causality == "local").map(|v| v.vr).collect()
}

const SIDES: [[&str; 3]; 2] = [["h_rl", "h_rl_vel", "body_rl_z_vel"], ["h_rr", "h_rr_vel", "body_rr_z_vel"]];

// ---------------------------------------------------------------------------------------------
// The raw C API with a logger.

fn load(path: &Path) -> Api {
    raw::open(path).unwrap_or_else(|error| panic!("{error}")).1
}

fn api() -> Api {
    static API: OnceLock<Api> = OnceLock::new();
    *API.get_or_init(|| load(common::valve_controller_cdylib()))
}

/// A ValveController instance: the shared raw one with this model's strategy and sensors.
struct Fmu(RawFmu);

impl std::ops::Deref for Fmu {
    type Target = RawFmu;
    fn deref(&self) -> &RawFmu {
        &self.0
    }
}

impl Fmu {
    fn new(name: &str) -> Fmu {
        Fmu::with(api(), name, &table().guid)
    }

    fn with(api: Api, name: &str, guid: &str) -> Fmu {
        Fmu(RawFmu::of_type(api, name, guid, 1))
    }

    /// Reads `vrs` with fmi2OK; every value finite, every valve exactly 0 or 1.
    #[track_caller]
    fn reals(&self, vrs: &[u32]) -> Vec<f64> {
        let (s, values) = self.get_real(vrs);
        assert_eq!(s, OK, "fmi2GetReal: {:#?}", self.log());
        assert_sane(vrs, &values);
        values
    }

    fn reset(&self) {
        assert_eq!(self.call(self.api.reset), OK);
    }

    /// Instantiated → StepComplete at t = 0 with `strategy`.
    #[track_caller]
    fn initialize(&self, strategy: c_int) {
        assert_eq!(self.set_integer(&[vr("strategy")], &[strategy]), OK);
        self.enter_initialization();
        assert_eq!(self.call(self.api.exit_initialization_mode), OK, "{:#?}", self.log());
    }

    /// Sets both sides' sensors at time t (sines of different frequencies per side).
    fn drive(&self, t: f64) {
        let vrs: Vec<u32> = SIDES.iter().flatten().map(|name| vr(name)).collect();
        assert_eq!(self.set_real(&vrs, &sensors(t)), OK, "{:#?}", self.log());
    }
}

/// The valves are exactly 0 or 1, everything is finite.
#[track_caller]
fn assert_sane(vrs: &[u32], values: &[f64]) {
    for (&r, &v) in vrs.iter().zip(values) {
        let name = &table().vars[r as usize].name;
        assert!(v.is_finite(), "{name} = {v} with fmi2OK");
        if name.starts_with("valve_") {
            assert!(v == 0.0 || v == 1.0, "{name} = {v}");
        }
    }
}

/// h, h_vel, body_z_vel of the rear-left and rear-right sides at t.
fn sensors(t: f64) -> Vec<f64> {
    let mut out = Vec::new();
    for (hz, phase) in [(1.1, 0.4), (2.9, -1.0)] {
        let w = 2.0 * std::f64::consts::PI * hz;
        out.extend([0.01 * (w * t).sin(), 0.01 * w * (w * t).cos(), 0.05 * (w * t + phase).sin()]);
    }
    out
}

fn numbers(text: &str) -> Vec<f64> {
    text.split(|c: char| !(c.is_ascii_digit() || ".eE+-".contains(c)))
        .filter_map(|word| word.trim_matches(|c: char| ".eE+".contains(c)).parse::<f64>().ok())
        .collect()
}

fn mentions_number(text: &str, value: f64) -> bool {
    numbers(text).iter().any(|n| (n - value).abs() <= 1e-9 * value.abs().max(1e-300))
}

// ---------------------------------------------------------------------------------------------
// Components that are not instances of this library.

/// Every function that takes a component, with arguments valid for ValveController; statuses.
fn call_everything(api: Api, c: Component) -> Vec<(&'static str, c_int)> {
    let (reals_vrs, ints_vrs) = ([vr("h_rl"), vr("valve_rl")], [vr("strategy")]);
    let mut reals = [0.0; 2];
    let mut ints = [3];
    let mut strings = [ptr::null::<c_char>(); 1];
    let category = c"logAll";
    let mut state: State = ptr::null_mut();
    let mut size = 0usize;
    let bytes = [0u8; 64];
    let mut status = 0;
    let mut real = 0.0;
    // SAFETY: every pointer is valid for its count; `c` is whatever the test passes.
    unsafe {
        let mut made: State = ptr::null_mut();
        vec![
            ("fmi2SetDebugLogging", (api.set_debug_logging)(c, 1, 1, [category.as_ptr()].as_ptr())),
            ("fmi2SetupExperiment", (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0)),
            ("fmi2EnterInitializationMode", (api.enter_initialization_mode)(c)),
            ("fmi2ExitInitializationMode", (api.exit_initialization_mode)(c)),
            ("fmi2Terminate", (api.terminate)(c)),
            ("fmi2Reset", (api.reset)(c)),
            ("fmi2GetReal", (api.get_real)(c, reals_vrs.as_ptr(), 2, reals.as_mut_ptr())),
            ("fmi2GetInteger", (api.get_integer)(c, ints_vrs.as_ptr(), 1, ints.as_mut_ptr())),
            ("fmi2GetBoolean", (api.get_boolean)(c, ints_vrs.as_ptr(), 0, ints.as_mut_ptr())),
            ("fmi2GetString", (api.get_string)(c, ints_vrs.as_ptr(), 0, strings.as_mut_ptr())),
            ("fmi2SetReal", (api.set_real)(c, reals_vrs.as_ptr(), 1, [0.0].as_ptr())),
            ("fmi2SetInteger", (api.set_integer)(c, ints_vrs.as_ptr(), 1, [3].as_ptr())),
            ("fmi2GetFMUstate", (api.get_fmu_state)(c, &mut state)),
            ("fmi2SetFMUstate", (api.set_fmu_state)(c, state)),
            ("fmi2SerializedFMUstateSize", (api.serialized_fmu_state_size)(c, state, &mut size)),
            ("fmi2FreeFMUstate", (api.free_fmu_state)(c, &mut state)),
            ("fmi2DeSerializeFMUstate", (api.deserialize_fmu_state)(c, bytes.as_ptr().cast(), 64, &mut made)),
            (
                "fmi2GetDirectionalDerivative",
                (api.get_directional_derivative)(
                    c,
                    [vr("valve_rl")].as_ptr(),
                    1,
                    [vr("h_rl")].as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    reals.as_mut_ptr(),
                ),
            ),
            ("fmi2DoStep", (api.do_step)(c, 0.0, H, 1)),
            ("fmi2CancelStep", (api.cancel_step)(c)),
            ("fmi2GetStatus", (api.get_status)(c, 0, &mut status)),
            ("fmi2GetRealStatus", (api.get_real_status)(c, 2, &mut real)),
            ("fmi2GetIntegerStatus", (api.get_integer_status)(c, 1, &mut status)),
            ("fmi2GetBooleanStatus", (api.get_boolean_status)(c, 3, &mut status)),
            ("fmi2GetStringStatus", (api.get_string_status)(c, 1, &mut strings[0])),
        ]
    }
}

#[test]
fn null_foreign_freed_and_other_models_components_are_refused_by_every_function() {
    let api = api();
    for (name, status) in call_everything(api, ptr::null_mut()) {
        assert_eq!(status, ERROR, "{name}(NULL)");
    }
    for fill in [0u8, 0xa5, 0xff] {
        let block = vec![fill; 4096].into_boxed_slice();
        let before = block.clone();
        for (name, status) in call_everything(api, block.as_ptr() as Component) {
            assert_eq!(status, ERROR, "{name} on a block of {fill:#x}");
        }
        // SAFETY: a block that is no instance: fmi2FreeInstance must recognise and ignore it.
        unsafe { (api.free_instance)(block.as_ptr() as Component) };
        assert!(block == before, "the FMU wrote into a foreign block");
    }
    let gone = Fmu::new("gone");
    let freed = gone.c;
    drop(gone);
    for (name, status) in call_everything(api, freed) {
        assert_eq!(status, ERROR, "{name} on a freed component");
    }
    // Live, well-formed instances of VehicleCargo and RoadProfile on the same FMI layer.
    let truck = load(common::cdylib());
    let truck_guid = xtask::archive::VEHICLE_CARGO.texts().unwrap().guid;
    let road = load(common::road_profile_cdylib());
    let road_guid = ROAD_PROFILE.texts().unwrap().guid;
    for (other, guid, who) in [(truck, truck_guid, "VehicleCargo"), (road, road_guid, "RoadProfile")] {
        let theirs = Fmu::with(other, who, &guid);
        for (name, status) in call_everything(api, theirs.c) {
            assert_eq!(status, ERROR, "{name}: {who}'s component in ValveController");
        }
        // And ours in theirs.
        let ours = Fmu::new("ours");
        for (name, status) in call_everything(other, ours.c) {
            assert_eq!(status, ERROR, "{name}: ValveController's component in {who}");
        }
        // Their serialized state is no state of ours.
        assert_eq!(theirs.call(other.enter_initialization_mode), OK);
        assert_eq!(theirs.call(other.exit_initialization_mode), OK);
        let blob = theirs.serialize();
        ours.assert_refused(ours.restore(&blob), &["fmi2DeSerializeFMUstate", "GUID"]);
    }
    // fmi2Instantiate with another FMU's GUID is refused.
    let name = c"wrong guid";
    let guid = CString::new(ROAD_PROFILE.texts().unwrap().guid).unwrap();
    let log: Box<Log> = Box::default();
    let callbacks = Callbacks {
        logger: Some(log::record),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: log.environment(),
    };
    // SAFETY: valid strings and callbacks.
    let c = unsafe { (api.instantiate)(name.as_ptr(), 1, guid.as_ptr(), ptr::null(), &callbacks, 0, 0) };
    assert!(c.is_null(), "an instance for RoadProfile's GUID");
}

// ---------------------------------------------------------------------------------------------
// Values.

#[test]
fn the_table_is_the_interface_the_brief_fixes() {
    let inputs: Vec<&str> = of("input").iter().map(|v| v.name.as_str()).collect();
    assert_eq!(inputs, ["h_rl", "h_rr", "h_rl_vel", "h_rr_vel", "body_rl_z_vel", "body_rr_z_vel"]);
    let outputs: Vec<&str> = of("output").iter().map(|v| v.name.as_str()).collect();
    assert_eq!(outputs, ["valve_rl", "valve_rr"]);
    assert!(of("output").iter().all(|v| v.type_name == "Real" && v.min == Some(0.0) && v.max == Some(1.0)));
    assert_eq!(var("strategy").type_name, "Enumeration");
}

#[test]
fn start_values_are_read_back_and_the_valves_start_open() {
    let fmu = Fmu::new("start");
    fmu.enter_initialization();
    for v in table().vars.iter().filter(|v| v.type_name == "Real" && v.start.is_some()) {
        assert_eq!(fmu.reals(&[v.vr]), [v.start.unwrap()], "{}", v.name);
    }
    assert_eq!(fmu.get_integer(&[vr("strategy")]), (OK, vec![3]));
    // Skyhook with everything at rest: inside the dead bands, the valves keep their start, open.
    assert_eq!(fmu.reals(&[vr("valve_rl"), vr("valve_rr"), vr("freq_rl")]), [1.0, 1.0, 0.0]);
}

/// An output read after fmi2SetReal of an input reflects it, with no step in between, before
/// and during the run; the other side's valve does not move.
#[test]
fn a_valve_follows_its_own_sides_inputs_at_once() {
    let fmu = Fmu::new("feedthrough");
    assert_eq!(fmu.set_real(&[vr("min_dwell_time")], &[0.0]), OK);
    fmu.enter_initialization();
    let (valves, rl) = ([vr("valve_rl"), vr("valve_rr")], [vr("h_rl_vel"), vr("body_rl_z_vel")]);
    for running in [false, true] {
        if running {
            assert_eq!(fmu.call(fmu.api.exit_initialization_mode), OK);
            assert_eq!(fmu.do_step(0.0, H), OK);
        }
        assert_eq!(fmu.set_real(&rl, &[0.1, -0.2]), OK);
        assert_eq!(fmu.reals(&valves), [0.0, 1.0], "running: {running}");
        assert_eq!(fmu.set_real(&rl, &[0.1, 0.2]), OK);
        assert_eq!(fmu.reals(&valves), [1.0, 1.0], "running: {running}");
        let rr = [vr("h_rr_vel"), vr("body_rr_z_vel")];
        assert_eq!(fmu.set_real(&rr, &[-0.3, 0.2]), OK);
        assert_eq!(fmu.reals(&valves), [1.0, 0.0], "running: {running}");
        assert_eq!(fmu.set_real(&rr, &[0.0, 0.0]), OK);
    }
}

#[test]
fn non_finite_inputs_and_parameters_are_refused_and_the_old_value_stays() {
    let settable: Vec<&Var> = table()
        .vars
        .iter()
        .filter(|v| v.type_name == "Real" && (v.causality == "input" || v.causality == "parameter"))
        .collect();
    assert_eq!(settable.len(), 11);
    let fmu = Fmu::new("non-finite");
    for v in settable {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for running in [false, true] {
                if running && v.causality != "input" {
                    continue;
                }
                fmu.reset();
                if running {
                    fmu.initialize(3);
                }
                fmu.clear_log();
                fmu.assert_refused(fmu.set_real(&[v.vr], &[bad]), &["fmi2SetReal", &v.name]);
                assert_eq!(fmu.reals(&[v.vr]), [v.start.unwrap()], "{} after refusing {bad}", v.name);
            }
        }
    }
}

#[test]
fn values_outside_their_ranges_are_refused_naming_variable_and_range() {
    let fmu = Fmu::new("range");
    let mut cases = 0;
    for v in table().vars.iter().filter(|v| v.type_name == "Real" && v.min.is_some()) {
        if v.causality == "output" {
            continue;
        }
        let (min, max) = (v.min.unwrap(), v.max.unwrap());
        for bad in [min - 1e-6 * min.abs().max(1.0), max + 1e-6 * max.abs().max(1.0), -1e300, 1e300, f64::MAX] {
            fmu.reset();
            fmu.clear_log();
            let status = fmu.set_real(&[v.vr], &[bad]);
            let log = fmu.log();
            fmu.assert_refused(status, &["fmi2SetReal", &v.name]);
            let message = &log.iter().find(|r| r.status == Status::Error).unwrap().message;
            assert!(mentions_number(message, min) && mentions_number(message, max), "{}: {message:?}", v.name);
            assert_eq!(fmu.reals(&[v.vr]), [v.start.unwrap()], "{}", v.name);
            cases += 1;
        }
    }
    assert_eq!(cases, 55);
    for bad in [0, 6, -1, i32::MIN, i32::MAX] {
        fmu.reset();
        fmu.clear_log();
        let status = fmu.set_integer(&[vr("strategy")], &[bad]);
        fmu.assert_refused(status, &["fmi2SetInteger", "strategy", "passiveOpen = 1", "frequencySelective = 5"]);
        assert_eq!(fmu.get_integer(&[vr("strategy")]), (OK, vec![3]));
    }
    // The outputs and locals cannot be set at all, and parameters not during the run.
    fmu.reset();
    fmu.assert_refused(fmu.set_real(&[vr("valve_rl")], &[0.0]), &["fmi2SetReal", "valve_rl"]);
    fmu.reset();
    fmu.initialize(3);
    fmu.assert_refused(fmu.set_real(&[vr("min_dwell_time")], &[0.1]), &["fmi2SetReal", "min_dwell_time"]);
    fmu.reset();
    fmu.initialize(3);
    fmu.assert_refused(fmu.set_integer(&[vr("strategy")], &[1]), &["fmi2SetInteger", "strategy"]);
}

#[test]
fn unknown_and_mistyped_value_references_are_refused() {
    let fmu = Fmu::new("vrs");
    fmu.initialize(3);
    let unknown = table().vars.len() as u32;
    for bad in [unknown, u32::MAX] {
        let (s, _) = fmu.get_real(&[vr("valve_rl"), bad]);
        fmu.assert_refused(s, &["fmi2GetReal", &bad.to_string()]);
        fmu.reset();
        fmu.initialize(3);
    }
    let (s, _) = fmu.get_integer(&[vr("valve_rl")]);
    fmu.assert_refused(s, &["fmi2GetInteger", "valve_rl"]);
    fmu.reset();
    fmu.enter_initialization();
    let (s, _) = fmu.get_real(&[vr("strategy")]);
    fmu.assert_refused(s, &["fmi2GetReal", "strategy"]);
}

/// No input derivatives (canInterpolateInputs = false), no output derivatives; directional
/// derivatives are zero.
#[test]
fn derivatives_are_refused_or_zero() {
    let fmu = Fmu::new("derivatives");
    fmu.initialize(4);
    let mut value = [f64::NAN];
    // SAFETY: arrays of one.
    unsafe {
        let s = (fmu.api.set_real_input_derivatives)(fmu.c, [vr("h_rl")].as_ptr(), 1, [1].as_ptr(), [1.0].as_ptr());
        fmu.assert_refused(s, &["fmi2SetRealInputDerivatives", "canInterpolateInputs"]);
        fmu.reset();
        fmu.initialize(4);
        let s = (fmu.api.get_real_output_derivatives)(
            fmu.c,
            [vr("valve_rl")].as_ptr(),
            1,
            [1].as_ptr(),
            value.as_mut_ptr(),
        );
        fmu.assert_refused(s, &["fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder"]);
        fmu.reset();
        fmu.initialize(4);
        let s = (fmu.api.get_directional_derivative)(
            fmu.c,
            [vr("valve_rr")].as_ptr(),
            1,
            [vr("h_rr")].as_ptr(),
            1,
            [1e300].as_ptr(),
            value.as_mut_ptr(),
        );
        assert_eq!((s, value), (OK, [0.0]));
    }
}

#[test]
fn initialization_refuses_a_window_shorter_than_a_crossover_period() {
    let fmu = Fmu::new("window");
    assert_eq!(fmu.set_real(&[vr("frequency_window"), vr("crossover_frequency")], &[0.3, 2.0]), OK);
    assert_eq!(fmu.set_integer(&[vr("strategy")], &[5]), OK);
    fmu.enter_initialization();
    let status = fmu.call(fmu.api.exit_initialization_mode);
    fmu.assert_refused(status, &["fmi2ExitInitializationMode", "parameter frequency_window", "crossover_frequency"]);
    assert_eq!(fmu.do_step(0.0, H), ERROR);
    // With another strategy the window is not used, and the same values are accepted.
    fmu.reset();
    assert_eq!(fmu.set_real(&[vr("frequency_window"), vr("crossover_frequency")], &[0.3, 2.0]), OK);
    fmu.initialize(4);
}

/// Before initialization any values in range may be set, consistent or not, and an FMU state
/// saved then restores (the valve_controller fuzzer found such a state refused:
/// fuzz/regressions/valve_controller/inconsistent-configuration.input); the refusal comes at
/// initialization, in the instance it was restored into.
#[test]
fn an_inconsistent_configuration_is_saved_and_restored_then_refused_at_initialization() {
    let source = Fmu::new("source");
    assert_eq!(source.set_real(&[vr("frequency_window")], &[0.01]), OK);
    assert_eq!(source.set_integer(&[vr("strategy")], &[5]), OK);
    let blob = source.serialize();
    let target = Fmu::new("target");
    assert_eq!(target.restore(&blob), OK, "{:#?}", target.log());
    target.enter_initialization();
    assert_eq!(target.get_integer(&[vr("strategy")]), (OK, vec![5]));
    assert_eq!(target.reals(&[vr("frequency_window")]), [0.01]);
    let status = target.call(target.api.exit_initialization_mode);
    target.assert_refused(status, &["fmi2ExitInitializationMode", "parameter frequency_window = 0.01 s"]);
}

/// Zero, negative, NaN, infinite steps, times off the current one, and a step too long for the
/// frequency law: refused naming the reason; nothing moved (outputs and state read back equal).
#[test]
fn bad_steps_are_refused_and_the_state_does_not_move() {
    let cases: [(c_int, f64, f64, &str); 10] = [
        (3, 2.0 * H, 0.0, "communicationStepSize"),
        (3, 2.0 * H, -H, "communicationStepSize"),
        (3, 2.0 * H, f64::NAN, "communicationStepSize"),
        (3, 2.0 * H, f64::INFINITY, "communicationStepSize"),
        (3, 2.0 * H, -f64::MIN_POSITIVE, "communicationStepSize"),
        (3, 3.0 * H, H, "currentCommunicationPoint"),
        (3, f64::NAN, H, "currentCommunicationPoint"),
        (5, 2.0 * H, 0.2, "take steps of at most 0.14705882352941177 s"),
        (5, 2.0 * H, 1e300, "at most"),
        (5, 2.0 * H, f64::MAX, "at most"),
    ];
    for (strategy, t, h, reason) in cases {
        let fmu = Fmu::new("steps");
        fmu.initialize(strategy);
        for k in 0..2 {
            fmu.drive(k as f64 * H);
            assert_eq!(fmu.do_step(k as f64 * H, H), OK);
        }
        let (before, blob) = (fmu.reals(&observed()), fmu.serialize());
        fmu.assert_refused(fmu.do_step(t, h), &["fmi2DoStep", reason]);
        assert_eq!(fmu.reals(&observed()), before, "({t}, {h}) moved the outputs");
        // The phase and the error flag lead the payload: the rest is the time and the model.
        assert_eq!(payload(&fmu.serialize())[2..], payload(&blob)[2..], "({t}, {h}) moved the state");
        assert_eq!(fmu.time(), None, "the error state answers no status");
        assert_eq!(fmu.do_step(2.0 * H, H), ERROR, "a step after an error");
        fmu.reset();
        fmu.initialize(strategy);
        assert_eq!(fmu.do_step(0.0, H), OK);
    }
    // Huge steps are fine for the other laws, and what follows stays sane.
    for (_, strategy) in STRATEGIES.iter().filter(|(name, _)| *name != "frequencySelective") {
        let fmu = Fmu::new("huge");
        fmu.initialize(*strategy);
        let mut t = 0.0;
        for h in [1e-300, 5e-324, 1e300, 1e-3, f64::MAX / 4.0] {
            fmu.drive(0.3);
            assert_eq!(fmu.do_step(t, h), OK, "{h}: {:#?}", fmu.log());
            t += h;
            fmu.reals(&observed());
            fmu.serialize();
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Runs and FMU states.

/// A run of `strategy` over `n` steps from t = 0: the observed values at every point.
fn run(fmu: &Fmu, n: usize, from: usize) -> Vec<Vec<f64>> {
    (from..from + n)
        .map(|k| {
            let t = k as f64 * H;
            fmu.drive(t);
            let row = fmu.reals(&observed());
            assert_eq!(fmu.do_step(t, H), OK, "{:#?}", fmu.log());
            row
        })
        .collect()
}

#[test]
fn a_state_saved_restored_or_moved_to_another_instance_continues_identically() {
    for (name, strategy) in STRATEGIES {
        let a = Fmu::new("a");
        a.initialize(strategy);
        let first = run(&a, 1200, 0);
        if matches!(name, "skyhook" | "stateSwitched" | "frequencySelective") {
            let switched = first.windows(2).any(|w| w[0][..2] != w[1][..2]);
            assert!(switched, "{name}: no valve ever switched");
        }
        let blob = a.serialize();
        let mut state: State = ptr::null_mut();
        // SAFETY: a live component and a NULL state to fill.
        unsafe { assert_eq!((a.api.get_fmu_state)(a.c, &mut state), OK) };
        let continued = run(&a, 400, 1200);
        // Back to the saved state in the same instance.
        // SAFETY: the state this instance made.
        unsafe {
            assert_eq!((a.api.set_fmu_state)(a.c, state), OK);
            assert_eq!((a.api.free_fmu_state)(a.c, &mut state), OK);
        }
        assert_eq!(run(&a, 400, 1200), continued, "{name}: fmi2SetFMUstate");
        // Into a fresh instance (serialized).
        let b = Fmu::new("b");
        assert_eq!(b.restore(&blob), OK, "{:#?}", b.log());
        assert!((b.time().unwrap() - 1200.0 * H).abs() < 1e-12, "{:?}", b.time());
        assert_eq!(run(&b, 400, 1200), continued, "{name}: fmi2DeSerializeFMUstate");
        // fmi2Reset goes back to the start values.
        a.reset();
        a.enter_initialization();
        assert_eq!(a.get_integer(&[vr("strategy")]), (OK, vec![3]));
    }
}

/// A serialized state: header (tag, format, GUID), payload, FNV-1a checksum.
fn reseal(bytes: &[u8], payload: &[u8]) -> Vec<u8> {
    let guid = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
    let mut out = bytes[..20 + guid].to_vec();
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let sum = out.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3));
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

fn payload(bytes: &[u8]) -> &[u8] {
    let guid = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
    &bytes[28 + guid..bytes.len() - 8]
}

/// A blob of each strategy in the middle of a run of the frequency law's signals.
fn running_blob(strategy: c_int) -> Vec<u8> {
    let fmu = Fmu::new("source");
    assert_eq!(fmu.set_real(&[vr("frequency_window")], &[0.7]), OK);
    fmu.initialize(strategy);
    run(&fmu, 800, 0);
    fmu.serialize()
}

#[test]
fn damaged_truncated_and_foreign_blobs_are_refused() {
    let bytes = running_blob(5);
    let fmu = Fmu::new("blobs");
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 0x10;
    let mut other_guid = bytes.clone();
    other_guid[21] ^= 1;
    for (kind, blob) in [
        ("empty", Vec::new()),
        ("truncated by one", bytes[..bytes.len() - 1].to_vec()),
        ("truncated to the header", bytes[..40].to_vec()),
        ("a flipped bit", flipped),
        ("another GUID", reseal(&other_guid, payload(&bytes))),
        ("zeros", vec![0; bytes.len()]),
        ("text", b"%s%n%s%n".repeat(40)),
        ("a payload with a trailing byte", reseal(&bytes, &[payload(&bytes), &[0]].concat())),
    ] {
        fmu.clear_log();
        fmu.assert_refused(fmu.restore(&blob), &["fmi2DeSerializeFMUstate"]);
        assert_eq!(fmu.restore(&bytes), OK, "{kind}: the good blob is refused after a bad one");
    }
}

/// Every byte of a valid payload changed (several ways) and the checksum recomputed: each blob
/// is refused with a message, or accepted and then everything read is sane and the run goes on
/// (or its next step is refused with a message). Never a crash, never a NaN with fmi2OK.
#[test]
fn resealed_blobs_with_any_byte_changed_are_refused_or_sane() {
    let (mut refused, mut accepted) = (0, 0);
    for (_, strategy) in STRATEGIES {
        let bytes = running_blob(strategy);
        let good = payload(&bytes).to_vec();
        let fmu = Fmu::new("hostile %s%n");
        let changes: [fn(u8) -> u8; 4] = [|b| b ^ 0x01, |b| b ^ 0x80, |b| !b, |_| 0x7f];
        for at in 0..good.len() {
            for change in changes {
                let mut bad = good.clone();
                bad[at] = change(bad[at]);
                fmu.clear_log();
                if fmu.restore(&reseal(&bytes, &bad)) != OK {
                    let log = fmu.log();
                    assert!(
                        log.iter()
                            .any(|r| r.status == Status::Error && r.message.starts_with("fmi2DeSerializeFMUstate: ")),
                        "byte {at} changed: refused without a reason: {log:#?}"
                    );
                    assert!(
                        log.iter().all(|r| !r.format.replace("%%", "").contains('%')),
                        "an undoubled % in {log:#?}"
                    );
                    refused += 1;
                    continue;
                }
                accepted += 1;
                let (s, values) = fmu.get_real(&observed());
                if s == OK {
                    assert_sane(&observed(), &values);
                }
                if let Some(t) = fmu.time() {
                    // Refused in a restored Terminated phase, like the step.
                    let inputs: Vec<u32> = SIDES.iter().flatten().map(|name| vr(name)).collect();
                    fmu.set_real(&inputs, &sensors(0.1));
                    if fmu.do_step(t, H) == OK {
                        fmu.reals(&observed());
                    } else {
                        assert!(fmu.log().iter().any(|r| r.status == Status::Error), "a refused step without a reason");
                    }
                }
                fmu.reset();
            }
        }
    }
    eprintln!("{refused} hostile blobs refused, {accepted} accepted and sane");
    assert!(refused > 1000 && accepted > 100, "{refused} refused, {accepted} accepted");
}

/// Long runs of every strategy over inputs at and near the ends of their ranges, with steps
/// from a microsecond to the longest allowed: every value read with fmi2OK finite, the valves
/// exactly 0 or 1, and every state restorable.
#[test]
fn every_value_returned_with_ok_is_finite_over_extreme_runs() {
    let extremes: [f64; 10] = [-10.0, -1000.0, 1000.0, 10.0, 0.0, -0.0, 5e-324, -5e-324, 1e-300, 9.999999999999998];
    for (name, strategy) in STRATEGIES {
        // No dead band or dwell with the shortest window; the widest ones with the longest
        // window; the defaults (each consistent: window·crossover ≥ 1).
        for parameters in [[0.0, 0.0, 0.0, 100.0, 0.01], [10.0, 1.0, 10.0, 0.02, 60.0], [0.005, 0.0005, 0.02, 1.7, 2.0]]
        {
            let fmu = Fmu::new("extreme");
            let names = [
                "velocity_dead_band",
                "compression_dead_band",
                "min_dwell_time",
                "crossover_frequency",
                "frequency_window",
            ];
            let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
            assert_eq!(fmu.set_real(&vrs, &parameters), OK);
            fmu.initialize(strategy);
            let max_step = if name == "frequencySelective" { 1.0 / (4.0 * parameters[3]) } else { 10.0 };
            let mut t = 0.0;
            for k in 0..600 {
                let values: Vec<f64> = (0..6)
                    .map(|i| {
                        let x = extremes[(k * 7 + i * 3) % extremes.len()];
                        // h is bounded by ±10 m, the velocities by ±1000 m/s.
                        if i < 2 {
                            x.clamp(-10.0, 10.0)
                        } else {
                            x
                        }
                    })
                    .collect();
                let inputs: Vec<u32> = of("input").iter().map(|v| v.vr).collect();
                assert_eq!(fmu.set_real(&inputs, &values), OK, "{:#?}", fmu.log());
                fmu.reals(&observed());
                let h = [1e-6f64, 0.0025, 0.1, 10.0][k % 4].min(max_step);
                assert_eq!(fmu.do_step(t, h), OK, "{name} {parameters:?} step {k} of {h}: {:#?}", fmu.log());
                t += h;
                if k % 50 == 0 {
                    let blob = fmu.serialize();
                    let copy = Fmu::new("copy");
                    assert_eq!(copy.restore(&blob), OK, "{name}: a reached state is refused: {:#?}", copy.log());
                    assert_eq!(copy.reals(&observed()), fmu.reals(&observed()));
                }
            }
        }
    }
}
