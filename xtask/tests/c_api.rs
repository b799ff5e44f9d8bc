//! The FMU's C ABI as importers use it: the real debug cdylib, loaded with dlopen and driven
//! through `xtask::host`. Each test checks behaviour the interface contract promises.

mod common;

use std::f64::consts::PI;
use std::path::Path;

use vehicle_cargo::package::{GUID, VARIABLES};
use xtask::host::{Callbacks, FmuType, Instance, Instantiation, Library, Status, FMI2_FUNCTIONS};
use xtask::model::{vr, Suspension, INPUTS, OUTPUTS};

/// The communication step of the default experiment.
const H: f64 = 0.0025;

type Outputs = [f64; OUTPUTS.len()];

fn library() -> Library {
    Library::load(common::cdylib()).unwrap_or_else(|error| panic!("{error}"))
}

/// A Co-Simulation instance with logging on and the right GUID.
fn instance<'l>(library: &'l Library, name: &str) -> Instance<'l> {
    Instance::instantiate(library, name, GUID, true).unwrap_or_else(|rejected| panic!("{rejected}"))
}

/// Instantiated → StepComplete at t = 0 (no stop time) with road offsets `q`.
fn initialize(fmu: &mut Instance, q: [f64; 4]) {
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &q), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
}

fn outputs(fmu: &Instance) -> Outputs {
    let mut y = [0.0; OUTPUTS.len()];
    assert_eq!(fmu.get_real(&OUTPUTS.map(vr), &mut y), Status::Ok);
    y
}

/// Step `k` (from t = k·H) with inputs `q`; the outputs at its end. fmi2Warning is a step taken
/// whose end the linear model no longer describes (it logged which condition failed).
fn step_with(fmu: &mut Instance, k: usize, q: [f64; 4]) -> Outputs {
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &q), Status::Ok);
    let status = fmu.do_step(k as f64 * H, H);
    assert!(common::stepped(fmu, status), "step {k}: {status:?} {:#?}", fmu.log());
    outputs(fmu)
}

/// A bumpy, asymmetric road that excites every output.
fn road(t: f64) -> [f64; 4] {
    let wave = |amplitude: f64, hz: f64, phase: f64| amplitude * (2.0 * PI * hz * t + phase).sin();
    [wave(0.01, 1.3, 0.0), wave(0.008, 2.1, 1.0), wave(0.01, 1.7, -2.0), wave(0.006, 2.9, -1.0) + 0.005]
}

fn advance(fmu: &mut Instance, k: usize) -> Outputs {
    step_with(fmu, k, road(k as f64 * H))
}

/// Initialization on `road` and `steps` steps over it: the reference run of several tests.
fn full_run(fmu: &mut Instance, steps: usize) -> Vec<Outputs> {
    initialize(fmu, road(0.0));
    (0..steps).map(|k| advance(fmu, k)).collect()
}

fn bits(rows: &[Outputs]) -> Vec<[u64; OUTPUTS.len()]> {
    rows.iter().map(|row| row.map(f64::to_bits)).collect()
}

fn largest(rows: &[Outputs], column: usize) -> f64 {
    rows.iter().map(|row| row[column].abs()).fold(0.0, f64::max)
}

/// Every number written in `text` (integers, decimals, exponents), for range messages.
fn numbers(text: &str) -> Vec<f64> {
    let is_part = |c: char| c.is_ascii_digit() || ".eE+-".contains(c);
    let mut found = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find(|c: char| c.is_ascii_digit()) {
        let candidate = &rest[start..];
        let end = candidate.find(|c: char| !is_part(c)).unwrap_or(candidate.len());
        let parsed = (1..=end).rev().find_map(|len| Some((len, candidate[..len].parse::<f64>().ok()?)));
        let (len, value) = parsed.expect("a digit parses");
        found.push(value);
        rest = &candidate[len..];
    }
    found
}

/// `status` is fmi2Error and an error record of the log contains every one of `mentions`.
#[track_caller]
fn assert_refused(fmu: &Instance, status: Status, mentions: &[&str]) {
    assert_eq!(status, Status::Error);
    let log = fmu.log();
    assert!(
        log.iter().any(|r| r.status == Status::Error && mentions.iter().all(|m| r.message.contains(m))),
        "no error message mentioning {mentions:?} in {log:#?}"
    );
}

/// After an error only getters (and reset/free) work: DoStep is refused.
#[track_caller]
fn assert_error_state(fmu: &mut Instance, t: f64) {
    outputs(fmu);
    assert_eq!(fmu.do_step(t, H), Status::Error, "an instance in the error state stepped");
}

#[test]
fn library_exports_all_34_functions() {
    let mut names = FMI2_FUNCTIONS.to_vec();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), 34);
    library();
}

#[test]
fn loading_names_a_missing_function() {
    let error = Library::load(Path::new("libm.so.6")).err().expect("libm is no FMU").to_string();
    assert!(error.contains("fmi2GetTypesPlatform"), "{error}");
}

#[test]
fn types_platform_and_version() {
    let library = library();
    assert_eq!(library.types_platform(), "default");
    assert_eq!(library.version(), "2.0");
}

#[test]
fn wrong_guid_is_rejected_with_a_message_naming_it() {
    let library = library();
    let wrong = "{00000000-0000-0000-0000-000000000000}";
    let rejected = Instance::instantiate(&library, "guid", wrong, true).err().expect("wrong GUID accepted");
    let quoted = format!("GUID \"{wrong}\" does not match");
    assert!(rejected.log.iter().any(|r| r.status == Status::Error && r.message.contains(&quoted)), "{rejected}");
    assert!(Instance::instantiate(&library, "guid", "", true).is_err(), "empty GUID accepted");
}

#[test]
fn null_name_and_missing_callbacks_are_rejected_for_either_interface() {
    let library = library();
    let good = Instantiation {
        name: Some("arguments"),
        fmu_type: FmuType::CoSimulation,
        guid: GUID,
        callbacks: Callbacks::Complete,
        logging_on: true,
    };
    assert!(Instance::instantiate_with(&library, &good).is_ok());
    assert!(Instance::instantiate_with(&library, &Instantiation { fmu_type: FmuType::ModelExchange, ..good }).is_ok());
    for bad in [
        Instantiation { name: None, fmu_type: FmuType::ModelExchange, ..good },
        Instantiation { name: None, ..good },
        Instantiation { callbacks: Callbacks::WithoutLogger, ..good },
        Instantiation { callbacks: Callbacks::Null, ..good },
    ] {
        assert!(Instance::instantiate_with(&library, &bad).is_err(), "{bad:?} accepted");
    }
}

#[test]
fn constant_offsets_stay_at_equilibrium_and_a_step_excites_every_output() {
    let library = library();
    let mut fmu = instance(&library, "equilibrium");
    let offsets = [0.01, -0.02, 0.03, 0.005];
    initialize(&mut fmu, offsets);
    let mut at_rest = vec![outputs(&fmu)];
    at_rest.extend((0..400).map(|k| step_with(&mut fmu, k, offsets)));
    for (column, name) in OUTPUTS.iter().enumerate() {
        assert!(largest(&at_rest, column) <= 1e-9, "{name} moved at a constant road offset");
    }
    let mut bumped = offsets;
    bumped[0] += 0.01;
    let response: Vec<Outputs> = (400..600).map(|k| step_with(&mut fmu, k, bumped)).collect();
    for (column, name) in OUTPUTS.iter().enumerate() {
        assert!(response.iter().all(|row| row[column].is_finite()), "{name} not finite");
        assert!(largest(&response, column) > 1e-6, "{name} did not respond to a step on q1");
    }
}

#[test]
fn illegal_call_sequence_errors_until_reset_and_reset_restores_start_values() {
    let library = library();
    let mut fmu = instance(&library, "sequence");
    assert_eq!(fmu.set_integer(&[vr(Suspension::VARIABLE)], &[Suspension::Leaf.value()]), Status::Ok);
    assert_eq!(fmu.set_real(&[vr("RF")], &[2e6]), Status::Ok);
    let status = fmu.do_step(0.0, H);
    assert_refused(&fmu, status, &["illegal call sequence"]);
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Error);
    assert_eq!(fmu.enter_initialization_mode(), Status::Error);
    assert_eq!(fmu.do_step(0.0, H), Status::Error);
    assert_eq!(fmu.reset(), Status::Ok);
    let after_reset = full_run(&mut fmu, 200);
    let fresh = full_run(&mut instance(&library, "fresh"), 200);
    assert_eq!(bits(&after_reset), bits(&fresh));
}

#[test]
fn get_real_is_refused_before_initialization() {
    let library = library();
    let fmu = instance(&library, "early");
    let status = fmu.get_real(&[vr(OUTPUTS[0])], &mut [0.0]);
    assert_refused(&fmu, status, &["illegal call sequence"]);
}

#[test]
fn stepping_after_terminate_is_refused() {
    let library = library();
    let mut fmu = instance(&library, "terminated");
    initialize(&mut fmu, [0.0; 4]);
    assert_eq!(fmu.terminate(), Status::Ok);
    let status = fmu.do_step(0.0, H);
    assert_refused(&fmu, status, &["illegal call sequence"]);
}

#[test]
fn cancel_step_is_an_error() {
    let library = library();
    let mut fmu = instance(&library, "cancel");
    initialize(&mut fmu, [0.0; 4]);
    assert_eq!(fmu.cancel_step(), Status::Error);
}

#[test]
fn set_real_refuses_outputs_locals_and_calculated_parameters_by_name() {
    let library = library();
    for name in [OUTPUTS[0], "P10_static", "p1_rl"] {
        let mut fmu = instance(&library, name);
        initialize(&mut fmu, [0.0; 4]);
        let status = fmu.set_real(&[vr(name)], &[1.0]);
        assert_refused(&fmu, status, &[name]);
        assert_error_state(&mut fmu, 0.0);
    }
}

#[test]
fn set_real_refuses_an_unknown_value_reference() {
    let library = library();
    let unknown = VARIABLES.iter().map(|variable| variable.vr).max().unwrap() + 1000;
    let mut fmu = instance(&library, "unknown");
    initialize(&mut fmu, [0.0; 4]);
    let status = fmu.set_real(&[unknown], &[1.0]);
    assert_refused(&fmu, status, &[&unknown.to_string()]);
    assert_error_state(&mut fmu, 0.0);
}

#[test]
fn set_real_refuses_non_finite_inputs() {
    let library = library();
    for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut fmu = instance(&library, "non-finite");
        initialize(&mut fmu, [0.0; 4]);
        let status = fmu.set_real(&[vr("q1")], &[value]);
        assert_refused(&fmu, status, &["q1"]);
        assert_error_state(&mut fmu, 0.0);
    }
}

#[test]
fn rf_outside_its_range_is_refused_naming_rf_and_the_range() {
    let library = library();
    let mut fmu = instance(&library, "range");
    let status = fmu.set_real(&[vr("RF")], &[1.0]);
    assert_refused(&fmu, status, &["RF"]);
    let log = fmu.log();
    let mentions =
        |value: f64| log.iter().any(|r| numbers(&r.message).iter().any(|n| (n - value).abs() <= 1e-9 * value));
    assert!(mentions(1e4) && mentions(1e9), "range 1e4..1e9 not in {log:#?}");
}

#[test]
fn fixed_parameter_is_refused_after_initialization() {
    let library = library();
    let mut fmu = instance(&library, "fixed");
    assert_eq!(fmu.set_real(&[vr("Kc")], &[3.0e5]), Status::Ok);
    initialize(&mut fmu, [0.0; 4]);
    let status = fmu.set_real(&[vr("Kc")], &[4.0e5]);
    assert_refused(&fmu, status, &["Kc"]);
    assert_error_state(&mut fmu, 0.0);
}

#[test]
fn rf_is_tunable_between_steps_and_keeps_the_state() {
    let library = library();
    let (mut kept, mut tuned) = (instance(&library, "kept"), instance(&library, "tuned"));
    let bump = [0.0, 0.0, 0.02, 0.0];
    initialize(&mut kept, [0.0; 4]);
    initialize(&mut tuned, [0.0; 4]);
    for k in 0..40 {
        assert_eq!(step_with(&mut kept, k, bump).map(f64::to_bits), step_with(&mut tuned, k, bump).map(f64::to_bits));
    }
    let before = outputs(&tuned);
    assert_eq!(tuned.set_real(&[vr("RF")], &[8e6]), Status::Ok, "{:#?}", tuned.log());
    let after = outputs(&tuned);
    for (column, name) in OUTPUTS.iter().enumerate() {
        let scale = before[column].abs().max(1e-300);
        assert!((after[column] - before[column]).abs() <= 1e-12 * scale, "{name} jumped when RF changed");
    }
    let (mut rows_kept, mut rows_tuned) = (Vec::new(), Vec::new());
    for k in 40..400 {
        rows_kept.push(step_with(&mut kept, k, bump));
        rows_tuned.push(step_with(&mut tuned, k, bump));
    }
    let difference: Vec<Outputs> =
        rows_kept.iter().zip(&rows_tuned).map(|(a, b)| std::array::from_fn(|i| a[i] - b[i])).collect();
    assert!(largest(&difference, 0) > 1e-3 * largest(&rows_kept, 0), "RF had no effect on floor_acc_z");
}

#[test]
fn do_step_refuses_wrong_time_and_bad_step_sizes() {
    let library = library();
    let cases = [
        (3.0 * H, H),
        (0.0, H),
        (2.0 * H, 0.0),
        (2.0 * H, -H),
        (2.0 * H, f64::NAN),
        (2.0 * H, f64::INFINITY),
        (f64::NAN, H),
    ];
    for (t, h) in cases {
        let mut fmu = instance(&library, "arguments");
        initialize(&mut fmu, [0.0; 4]);
        step_with(&mut fmu, 0, [0.0; 4]);
        step_with(&mut fmu, 1, [0.0; 4]);
        let status = fmu.do_step(t, h);
        assert_refused(&fmu, status, &[]);
        assert_error_state(&mut fmu, 2.0 * H);
    }
    let mut fmu = instance(&library, "rounding");
    initialize(&mut fmu, [0.0; 4]);
    assert_eq!(fmu.do_step(0.0, H), Status::Ok);
    assert_eq!(fmu.do_step(H + 1e-15, H), Status::Ok, "a rounding-level time difference was refused");
}

#[test]
fn stepping_past_the_stop_time_is_refused() {
    let library = library();
    let start = |name| {
        let mut fmu = instance(&library, name);
        assert_eq!(fmu.setup_experiment(None, 0.0, Some(4.0 * H)), Status::Ok);
        assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
        assert_eq!(fmu.exit_initialization_mode(), Status::Ok);
        fmu
    };
    let mut fmu = start("to the stop time");
    for k in 0..4 {
        step_with(&mut fmu, k, [0.0; 4]);
    }
    let status = fmu.do_step(4.0 * H, H);
    assert_refused(&fmu, status, &[]);
    let mut fmu = start("over the stop time");
    for k in 0..3 {
        step_with(&mut fmu, k, [0.0; 4]);
    }
    let status = fmu.do_step(3.0 * H, 2.0 * H);
    assert_refused(&fmu, status, &[]);
}

#[test]
fn percent_signs_reach_the_logger_verbatim() {
    let library = library();
    let name = "%s%n%d";
    let mut fmu = instance(&library, name);
    let status = fmu.do_step(0.0, H);
    assert_refused(&fmu, status, &["illegal call sequence"]);
    assert!(fmu.log().iter().all(|r| r.instance_name == name), "{:#?}", fmu.log());
    let guid = "%s%n%d-%%-not-the-guid";
    let rejected = Instance::instantiate(&library, name, guid, true).err().expect("wrong GUID accepted");
    assert!(rejected.log.iter().all(|r| r.instance_name == name), "{rejected}");
    assert!(rejected.log.iter().any(|r| r.message.contains(guid)), "{rejected}");
}

#[test]
fn leaf_and_air_suspension_differ() {
    let library = library();
    let air = full_run(&mut instance(&library, "air"), 400);
    let mut fmu = instance(&library, "leaf");
    assert_eq!(fmu.set_integer(&[vr(Suspension::VARIABLE)], &[Suspension::Leaf.value()]), Status::Ok);
    let leaf = full_run(&mut fmu, 400);
    let mut suspension = [0];
    assert_eq!(fmu.get_integer(&[vr(Suspension::VARIABLE)], &mut suspension), Status::Ok);
    assert_eq!(suspension, [Suspension::Leaf.value()]);
    for (column, name) in OUTPUTS.iter().enumerate() {
        let difference = air.iter().zip(&leaf).map(|(a, l)| (a[column] - l[column]).abs()).fold(0.0, f64::max);
        assert!(difference > 1e-3 * largest(&leaf, column), "{name}: air and leaf agree");
    }
}

#[test]
fn thousand_instantiate_free_cycles() {
    let library = library();
    for _ in 0..1000 {
        drop(instance(&library, "cycle"));
    }
}

#[test]
fn interleaved_instances_equal_separate_runs() {
    let library = library();
    let leaf = |name| {
        let mut fmu = instance(&library, name);
        assert_eq!(fmu.set_integer(&[vr(Suspension::VARIABLE)], &[Suspension::Leaf.value()]), Status::Ok);
        fmu
    };
    let separate_air = full_run(&mut instance(&library, "air"), 300);
    let separate_leaf = full_run(&mut leaf("leaf"), 300);
    let (mut air, mut leaf) = (instance(&library, "air"), leaf("leaf"));
    initialize(&mut air, road(0.0));
    initialize(&mut leaf, road(0.0));
    let (mut rows_air, mut rows_leaf) = (Vec::new(), Vec::new());
    for k in 0..300 {
        rows_air.push(advance(&mut air, k));
        rows_leaf.push(advance(&mut leaf, k));
    }
    assert_eq!(bits(&rows_air), bits(&separate_air));
    assert_eq!(bits(&rows_leaf), bits(&separate_leaf));
}

#[test]
fn numbers_are_found_in_messages() {
    assert_eq!(numbers("RF = 1 outside [1e4, 1.0E+09]"), [1.0, 1e4, 1e9]);
    assert_eq!(numbers("range 10000..1000000000 Pa.s/kg"), [1e4, 1e9]);
}
