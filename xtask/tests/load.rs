//! The load the truck carries, through the real cdylib: the split of the cargo between its two
//! layers, the warning when P10 does not carry the load, and the levelling valve that makes it.

mod common;

use vehicle_cargo::package::GUID;
use xtask::host::{Instance, Library, Status, StatusKind};
use xtask::model::{vr, Suspension, INPUTS, OUTPUTS};

const H: f64 = 0.005;

fn library() -> Library {
    Library::load(common::cdylib()).unwrap_or_else(|error| panic!("{error}"))
}

fn instance<'l>(library: &'l Library) -> Instance<'l> {
    Instance::instantiate(library, "load", GUID, true).unwrap_or_else(|rejected| panic!("{rejected}"))
}

fn set(fmu: &mut Instance, reals: &[(&str, f64)]) {
    for &(name, value) in reals {
        assert_eq!(fmu.set_real(&[vr(name)], &[value]), Status::Ok, "{name}: {:#?}", fmu.log());
    }
}

fn get(fmu: &Instance, name: &str) -> f64 {
    let mut value = [0.0];
    assert_eq!(fmu.get_real(&[vr(name)], &mut value), Status::Ok, "{name}");
    value[0]
}

/// Instantiated → initialization mode, where calculated parameters can be read.
fn enter(fmu: &mut Instance) {
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
}

/// Initialization mode → running: fmi2ExitInitializationMode's status and the warnings logged.
fn exit(fmu: &mut Instance) -> (Status, Vec<String>) {
    let status = fmu.exit_initialization_mode();
    let warnings = fmu.log().into_iter().filter(|r| r.status == Status::Warning);
    let warnings = warnings.map(|r| format!("{} {}", r.category, r.message)).collect();
    (status, warnings)
}

fn initialize(fmu: &mut Instance) -> (Status, Vec<String>) {
    enter(fmu);
    exit(fmu)
}

/// Outputs of 200 steps over a bumpy road from initialization mode (which must end well).
fn run(fmu: &mut Instance) -> Vec<u64> {
    let status = exit(fmu).0;
    assert!(matches!(status, Status::Ok | Status::Warning), "{status:?}: {:#?}", fmu.log());
    let mut rows = Vec::new();
    for k in 0..200 {
        let t = k as f64 * H;
        let q = [0.01 * (9.0 * t).sin(), 0.0, 0.008 * (7.0 * t).cos(), 0.004];
        assert_eq!(fmu.set_real(&INPUTS.map(vr), &q), Status::Ok);
        assert_eq!(fmu.do_step(t, H), Status::Ok);
        let mut y = [0.0; OUTPUTS.len()];
        assert_eq!(fmu.get_real(&OUTPUTS.map(vr), &mut y), Status::Ok);
        rows.extend(y.map(f64::to_bits));
    }
    rows
}

#[test]
fn the_default_truck_initializes_without_a_warning() {
    let library = library();
    let mut fmu = instance(&library);
    assert_eq!(initialize(&mut fmu), (Status::Ok, vec![]));
}

#[test]
fn p10_that_does_not_carry_the_load_is_a_warning() {
    let library = library();
    let mut fmu = instance(&library);
    set(&mut fmu, &[("Mc", 5000.0)]);
    enter(&mut fmu);
    let p10_static = get(&fmu, "P10_static");
    let (status, warnings) = exit(&mut fmu);
    assert_eq!(status, Status::Warning);
    let [warning] = &warnings[..] else { panic!("{warnings:#?}") };
    assert!(warning.starts_with("logStatusWarning fmi2ExitInitializationMode: P10 = 570000 Pa"), "{warning}");
    for part in ["25.2 % below", &format!("P10_static = {p10_static:.0} Pa"), "levelling = on"] {
        assert!(warning.contains(part), "{part:?} not in {warning}");
    }
    // The run goes on: a warning is not an error.
    assert_eq!(fmu.do_step(0.0, H), Status::Ok);
    assert_eq!(get(&fmu, "P10_used"), 0.57e6);
}

#[test]
fn the_warning_starts_beyond_five_percent_and_only_for_air_springs() {
    let library = library();
    let p10_static = {
        let mut fmu = instance(&library);
        set(&mut fmu, &[("Mc", 5000.0)]);
        enter(&mut fmu);
        get(&fmu, "P10_static")
    };
    for (p10, suspension, warns) in [
        (p10_static * 1.049, Suspension::Air, false),
        (p10_static * 0.951, Suspension::Air, false),
        (p10_static * 1.051, Suspension::Air, true),
        (p10_static * 0.5, Suspension::Leaf, false),
    ] {
        let mut fmu = instance(&library);
        set(&mut fmu, &[("Mc", 5000.0), ("P10", p10)]);
        assert_eq!(fmu.set_integer(&[vr(Suspension::VARIABLE)], &[suspension.value()]), Status::Ok);
        let (status, warnings) = initialize(&mut fmu);
        assert_eq!((status == Status::Warning, warnings.len()), (warns, warns as usize), "P10 = {p10}, {suspension:?}");
    }
}

#[test]
fn levelling_runs_the_air_springs_at_p10_static() {
    let library = library();
    let mut levelled = instance(&library);
    set(&mut levelled, &[("Mc", 5000.0)]);
    assert_eq!(levelled.set_integer(&[vr("levelling")], &[2]), Status::Ok);
    enter(&mut levelled);
    let p10_static = get(&levelled, "P10_static");
    assert_eq!(get(&levelled, "P10_used"), p10_static);
    assert_eq!(get(&levelled, "P10"), 0.57e6, "P10 itself stays as set");
    let mut by_hand = instance(&library);
    set(&mut by_hand, &[("Mc", 5000.0), ("P10", p10_static)]);
    enter(&mut by_hand);
    let mut unlevelled = instance(&library);
    set(&mut unlevelled, &[("Mc", 5000.0)]);
    enter(&mut unlevelled);
    let rows = run(&mut levelled);
    assert!(levelled.log().iter().all(|r| r.status != Status::Warning), "levelling on: no warning");
    assert_eq!(get(&levelled, "P10_used"), p10_static);
    let mut p1 = [0.0; 2];
    assert_eq!(levelled.get_real(&[vr("p1_rl"), vr("p2_rr")], &mut p1), Status::Ok);
    assert!(p1.iter().all(|p| (p - p10_static).abs() < 0.02 * p10_static), "{p1:?}");
    assert_eq!(rows, run(&mut by_hand), "levelling is P10 = P10_static");
    assert_ne!(rows, run(&mut unlevelled));
    let mut item = [0];
    assert_eq!(levelled.get_integer(&[vr("levelling")], &mut item), Status::Ok);
    assert_eq!(item, [2]);
}

#[test]
fn the_cargo_split_moves_mass_between_the_layers() {
    let library = library();
    let default = || {
        let mut fmu = instance(&library);
        enter(&mut fmu);
        run(&mut fmu)
    };
    let mut equal = instance(&library);
    set(&mut equal, &[("cargo_split", 0.5)]);
    enter(&mut equal);
    assert_eq!(run(&mut equal), default(), "0.5 is the default, bit for bit");
    let mut heavy_below = instance(&library);
    set(&mut heavy_below, &[("cargo_split", 0.7)]);
    enter(&mut heavy_below);
    let (lower, upper) = (get(&heavy_below, "Ic_pitch"), get(&heavy_below, "Ic2_pitch"));
    assert!((lower / upper - 0.7 / 0.3).abs() < 1e-12, "{lower} {upper}");
    assert!((lower - 0.7 * 3000.0 * (16.0 + 1.0) / 12.0).abs() < 1e-9, "{lower}");
    let margin = get(&heavy_below, "cushion2_margin");
    assert!((margin - 900.0 * 9.81 / (3.9e5 * 6.4)).abs() < 1e-12, "upper cushion carries 900 kg: {margin}");
    assert_ne!(run(&mut heavy_below), default());
}

/// A layer keeps at least 0.1 % of the cargo: a share of 2e-317 once left it a subnormal
/// mass, whose inverse overflowed, and an accepted initialization read NaN.
#[test]
fn a_split_that_leaves_a_layer_empty_is_refused_with_its_name() {
    let library = library();
    for split in [1.5, 0.0, 1.0, 2.0398824e-317, 0.9995] {
        let mut fmu = instance(&library);
        assert_eq!(fmu.set_real(&[vr("cargo_split")], &[split]), Status::Error, "{split}");
        let expected = format!("cargo_split = {split} is outside its range [0.001, 0.999]");
        assert!(fmu.log().iter().any(|r| r.message.contains(&expected)), "{:#?}", fmu.log());
    }
    let mut fmu = instance(&library);
    set(&mut fmu, &[("cargo_split", 0.001)]);
    assert_eq!(initialize(&mut fmu).0, Status::Ok);
}

/// A set so stiff that the explicit adaptive integrator would crawl initializes with a warning
/// that says so (the fuzzer's 7 kg body under 1.3e7 N·s/m³ cushions; P10 is then far from the
/// load's, a warning of its own); the exact integrator, which has no such bound, not that one.
/// A step too long for it is discarded, not an error: a shorter one is taken.
#[test]
fn a_set_too_stiff_for_the_adaptive_integrator_is_warned_of() {
    let library = library();
    let stiff = [("Mb", 7.1), ("Cc", 1.294e7), ("Ctrl", 1.294e5)];
    let mut fmu = instance(&library);
    set(&mut fmu, &stiff);
    assert_eq!(fmu.set_integer(&[vr("integrator")], &[3]), Status::Ok);
    let (status, warnings) = initialize(&mut fmu);
    assert_eq!(status, Status::Warning);
    assert!(warnings.iter().any(|w| w.contains("bounds the adaptive integrator's steps near")), "{warnings:#?}");
    let mut exact = instance(&library);
    set(&mut exact, &stiff);
    let (_, warnings) = initialize(&mut exact);
    assert!(!warnings.iter().any(|w| w.contains("adaptive")), "{warnings:#?}");

    // A communication step it would need more than a million steps for is discarded (counted:
    // refused once the pace of its first thousand steps says so), the state as before it; the
    // step of a master that then shortens it is taken from a state saved before.
    assert_eq!(fmu.set_real(&[vr("q1")], &[0.01]), Status::Ok);
    let saved = fmu.get_fmu_state().expect("fmi2GetFMUstate");
    let before = get(&fmu, "cargo1_acc_z");
    assert_eq!(fmu.do_step(0.0, 100.0), Status::Discard, "{:#?}", fmu.log());
    let message = fmu.log().pop().expect("a message").message;
    assert!(message.contains("would need more than 1000000 steps") && message.contains("a shorter one"), "{message}");
    assert_eq!(fmu.get_real_status(StatusKind::LastSuccessfulTime), (Status::Ok, 0.0));
    assert_eq!(fmu.get_boolean_status(StatusKind::Terminated), (Status::Ok, false));
    assert_eq!(get(&fmu, "cargo1_acc_z").to_bits(), before.to_bits());
    assert_eq!(fmu.set_fmu_state(&saved), Status::Ok);
    assert_eq!(fmu.do_step(0.0, H), Status::Ok, "{:#?}", fmu.log());
    assert_eq!(fmu.free_fmu_state(saved), Status::Ok);
}
