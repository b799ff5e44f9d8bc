//! The model says when it leaves its range, through the real cdylib: the README's packaging
//! case (class C at 25 m/s, the default linear model) warns once per condition, with the
//! condition, the element and the time, and sets `out_of_range`; a smooth road (class A at
//! 10 m/s) does neither. FMI 3.0's fmi3DoStep and Model Exchange's completed integrator step
//! say it the same way. The engine's shares of time agree with the output.

#[path = "common/mod.rs"]
mod common;
#[path = "common/raw_fmu3.rs"]
mod raw_fmu3;

use road::{Coherence, Profile, Road};
use vehicle_cargo::model::range::Condition;
use vehicle_cargo::package::GUID;
use xtask::engine::{Case, Engine, Inputs, RoadCase};
use xtask::host::raw;
use xtask::host::raw3::Api3;
use xtask::host::{Callbacks, FmuType, Instance, Instantiation, Library, Status};
use xtask::model::{vr, INPUTS};

const H: f64 = 0.0025;
const SECONDS: f64 = 60.0;

struct Run {
    /// out_of_range after every step.
    codes: Vec<f64>,
    /// The steps that returned fmi2Warning, and the warnings logged.
    warned_steps: usize,
    warnings: Vec<String>,
}

/// The default truck (linear, air springs) over `SECONDS` of the road crate's road of seed 1,
/// independent tracks, as `cargo xtask simulate --road-class CLASS --speed SPEED` drives it.
fn run(class: &str, speed: f64) -> Run {
    let library = Library::load(common::cdylib()).unwrap_or_else(|error| panic!("{error}"));
    let mut fmu = Instance::instantiate(&library, "range", GUID, false).unwrap_or_else(|rejected| panic!("{rejected}"));
    let mut road = Road::new(Profile::with(class.parse().unwrap(), 1, Coherence::Correlation(0.0)), Vec::new(), 6.5);
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &road.wheels(0.0)), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
    let (mut codes, mut warned_steps) = (Vec::new(), 0);
    for k in 0..(SECONDS / H).round() as usize {
        let t = k as f64 * H;
        assert_eq!(fmu.set_real(&INPUTS.map(vr), &road.wheels(speed * t)), Status::Ok);
        match fmu.do_step(t, H) {
            Status::Ok => {}
            Status::Warning => warned_steps += 1,
            status => panic!("{status:?} at t = {t}: {:#?}", fmu.log()),
        }
        let mut code = [f64::NAN];
        assert_eq!(fmu.get_real(&[vr("out_of_range")], &mut code), Status::Ok);
        codes.push(code[0]);
    }
    let warnings = fmu.log().into_iter().filter(|r| r.status == Status::Warning).map(|r| r.message).collect();
    Run { codes, warned_steps, warnings }
}

#[test]
fn the_packaging_case_warns_and_sets_out_of_range() {
    let run = run("C", 25.0);
    let failing = run.codes.iter().fold(0, |all, &code| all | code as u32);
    assert_ne!(failing & Condition::CushionLiftOff.bit(), 0, "the upper layer lifts off");
    assert_ne!(failing & Condition::TyreLiftOff.bit(), 0, "a rear tyre lifts off");
    assert!(run.codes.iter().all(|&code| code == (code as u32) as f64 && (code as u32) & !failing == 0));
    // One warning per condition that failed, each on its own first step, naming it.
    let conditions: Vec<Condition> = Condition::of(failing).collect();
    assert_eq!(run.warnings.len(), conditions.len(), "{:#?}", run.warnings);
    assert!(run.warned_steps <= conditions.len());
    for condition in &conditions {
        let tag = format!("out_of_range += {}", condition.bit());
        let of_it: Vec<&String> = run.warnings.iter().filter(|w| w.contains(&tag)).collect();
        assert_eq!(of_it.len(), 1, "{condition:?}: {:#?}", run.warnings);
        assert!(of_it[0].starts_with("fmi2DoStep at t = "), "{}", of_it[0]);
        assert!(of_it[0].contains("the linear model leaves its range"), "{}", of_it[0]);
    }
    assert!(run.warnings.iter().any(|w| w.contains("cushion2_margin = -")), "{:#?}", run.warnings);
    assert!(run.warnings.iter().any(|w| w.contains("wheel_load_r")), "{:#?}", run.warnings);
    // The warning's time is the first step at which its condition fails.
    let first = run.codes.iter().position(|&code| code as u32 & Condition::CushionLiftOff.bit() != 0).unwrap();
    let at = format!("fmi2DoStep at t = {} s: ", ((first + 1) as f64 * H * 1e6).round() / 1e6);
    assert!(run.warnings.iter().any(|w| w.starts_with(&at) && w.contains("cushion")), "{at} {:#?}", run.warnings);
}

#[test]
fn a_smooth_road_stays_in_range_silently() {
    let run = run("A", 10.0);
    assert!(run.codes.iter().all(|&code| code == 0.0));
    assert!(run.warnings.is_empty() && run.warned_steps == 0, "{:#?}", run.warnings);
}

/// The engine's shares are those of the output it reads after every step.
#[test]
fn the_engine_reports_the_share_of_time_per_condition() {
    let fmu = xtask::cosim::Fmu::load(common::cdylib(), vehicle_cargo::package::MODEL_DESCRIPTION_XML).unwrap();
    let mut engine = Engine::new(&fmu);
    let road = RoadCase {
        class: "C".parse().unwrap(),
        seed: 1,
        speed: 25.0,
        coherence: Coherence::Correlation(0.0),
        wheelbase: None,
        surface: Default::default(),
    };
    let steps = (SECONDS / H).round() as usize;
    let mut case = Case::new("c", H, steps, &["out_of_range"], Inputs::Road(road));
    case.keep_series = true;
    let outcome = engine.run(&case).unwrap();
    let shares = outcome.out_of_range.expect("VehicleCargo has out_of_range");
    let codes = &outcome.columns[0];
    let share = |bit: u32| codes.iter().filter(|&&c| c as u32 & bit != 0).count() as f64 / codes.len() as f64;
    assert_eq!(shares.any, share(u32::MAX));
    for (condition, (name, value)) in Condition::ALL.iter().zip(&shares.conditions) {
        assert_eq!((*name, *value), (condition.name(), share(condition.bit())));
    }
    assert!(shares.conditions[0].1 > 0.05 && shares.conditions[1].1 > 0.01, "{shares:?}");
}

/// A road 0.1 m below the front-left wheel: the linear tyre pulls it down with about 100 kN,
/// three times its static load.
const DROP: [f64; 4] = [-0.1, 0.0, 0.0, 0.0];

/// FMI 3.0 Co-Simulation: the step onto the drop returns fmi3Warning (1) with the warning, the
/// next one fmi3OK without another; `out_of_range` says 2 after both.
#[test]
fn fmi3_do_step_warns_once_with_fmi3_warning() {
    let (_, api) = raw::open_with::<Api3>(common::cdylib()).unwrap_or_else(|e| panic!("{e}"));
    let name = std::ffi::CString::new("range3").unwrap();
    let token = std::ffi::CString::new(GUID).unwrap();
    let fmu = raw_fmu3::RawFmu3::co_simulation(api, &name, &token, false).unwrap_or_else(|log| panic!("{log:?}"));
    fmu.initialize();
    assert_eq!(fmu.set(&INPUTS.map(vr), &DROP), raw_fmu3::OK);
    let range_warnings = || {
        let log = fmu.log().into_iter();
        log.filter(|r| r.status == Status::Warning && r.message.contains("leaves its range")).collect::<Vec<_>>()
    };
    assert_eq!(fmu.step(0.0, H).0, 1, "fmi3Warning expected: {:?}", fmu.log());
    let warnings = range_warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].message.starts_with("fmi3DoStep at t = 0.0025 s: "), "{warnings:?}");
    assert!(warnings[0].message.contains("wheel_load_fl + static_wheel_load_fl = -"), "{warnings:?}");
    assert_eq!(fmu.get(&[vr("out_of_range")]), (raw_fmu3::OK, vec![2.0]));
    assert_eq!(fmu.step(H, H).0, raw_fmu3::OK, "said once per run");
    assert_eq!(range_warnings().len(), 1);
    assert_eq!(fmu.get(&[vr("out_of_range")]), (raw_fmu3::OK, vec![2.0]));
}

/// `out_of_range` after a step is the step's own range check, kept for the point: inputs set
/// after the step make it the check of the new point (the tyre's load follows its road input),
/// which agrees with the wheel load read there.
#[test]
fn out_of_range_follows_inputs_set_after_the_step() {
    let (_, api) = raw::open_with::<Api3>(common::cdylib()).unwrap_or_else(|e| panic!("{e}"));
    let name = std::ffi::CString::new("range-inputs").unwrap();
    let token = std::ffi::CString::new(GUID).unwrap();
    let fmu = raw_fmu3::RawFmu3::co_simulation(api, &name, &token, false).unwrap_or_else(|log| panic!("{log:?}"));
    fmu.initialize();
    let tyre = Condition::TyreLiftOff.bit() as f64;
    let lifted = || {
        let (status, v) = fmu.get(&[vr("out_of_range"), vr("wheel_load_fl"), vr("static_wheel_load_fl")]);
        assert_eq!(status, raw_fmu3::OK);
        let lifted = v[0] == tyre;
        assert_eq!(lifted, v[1] + v[2] <= 0.0, "out_of_range {} against the load {} + {}", v[0], v[1], v[2]);
        lifted
    };
    assert_eq!(fmu.set(&INPUTS.map(vr), &DROP), raw_fmu3::OK);
    assert_eq!(fmu.step(0.0, H).0, 1, "fmi3Warning expected: {:?}", fmu.log());
    assert!(lifted(), "on the drop");
    assert_eq!(fmu.set(&INPUTS.map(vr), &[0.0; 4]), raw_fmu3::OK);
    assert!(!lifted(), "back on the level road, the wheel barely moved");
    assert_eq!(fmu.set(&INPUTS.map(vr), &DROP), raw_fmu3::OK);
    assert!(lifted(), "on the drop again");
}

/// FMI 2.0 Model Exchange: the completed integrator step at the point over the drop returns
/// fmi2Warning, asks for no event, and names fmi2CompletedIntegratorStep and the time.
#[test]
fn model_exchange_warns_at_the_completed_integrator_step() {
    let library = Library::load(common::cdylib()).unwrap_or_else(|error| panic!("{error}"));
    let arguments = Instantiation {
        name: Some("range-me"),
        fmu_type: FmuType::ModelExchange,
        guid: GUID,
        callbacks: Callbacks::Complete,
        logging_on: false,
    };
    let mut fmu = Instance::instantiate_with(&library, &arguments).unwrap_or_else(|rejected| panic!("{rejected}"));
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
    assert_eq!(fmu.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(fmu.completed_integrator_step(), (Status::Ok, false, false), "in range at rest");
    assert_eq!(fmu.set_time(0.001), Status::Ok);
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &DROP), Status::Ok);
    assert_eq!(fmu.completed_integrator_step(), (Status::Warning, false, false), "{:#?}", fmu.log());
    let last = fmu.log().pop().expect("a warning");
    assert_eq!(last.status, Status::Warning);
    assert!(
        last.message.starts_with(
            "fmi2CompletedIntegratorStep at t = 0.001 s: the linear model leaves its range (out_of_range += 2)"
        ),
        "{last:?}"
    );
    assert_eq!(fmu.completed_integrator_step(), (Status::Ok, false, false), "said once per run");
}
