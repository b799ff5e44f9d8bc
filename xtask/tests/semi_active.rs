//! The co-simulation master of the semi-active study (`xtask::cosim`), through the debug cdylibs
//! of VehicleCargo and ValveController: the bugs that would make the study wrong.

mod common;

use xtask::archive::VALVE_CONTROLLER;
use xtask::cosim::{self, Clock, Fmu, RoadSource, Run, Start, Trace, Value, SENSORS, VALVES};
use xtask::host::{Instance, Library, Status};

const H: f64 = 0.0025;
const STEPS: usize = 2000; // 5 s
const RECORD: [&str; 10] = [
    "floor_acc_z",
    "cargo2_acc_z",
    "cargo2_acc_pitch",
    "seat_acc_z_Wk",
    "h_rl",
    "h_rr",
    "h_rl_vel",
    "h_rr_vel",
    "body_rl_z_vel",
    "body_rr_z_vel",
];

fn truck() -> Fmu {
    Fmu::load(common::cdylib(), vehicle_cargo::package::MODEL_DESCRIPTION_XML).unwrap()
}

fn controller() -> Fmu {
    let texts = VALVE_CONTROLLER.texts().unwrap();
    Fmu::load(common::valve_controller_cdylib(), &texts.model_description).unwrap()
}

fn run(truck: Vec<(&'static str, Value)>, strategy: Option<i32>) -> Run {
    Run {
        road: RoadSource::Iso { class: "C".parse().unwrap(), speed: 20.0, seed: 3 },
        truck: truck.into_iter().map(|(name, value)| (name.to_owned(), value)).collect(),
        controller: strategy.map(|s| vec![("strategy".into(), Value::Integer(s))]),
        start: Start::Libcosim,
        clock: Clock::Multiples,
        step: H,
        steps: STEPS,
    }
}

const LEAF: (&str, Value) = ("rearSuspension", Value::Integer(2));

fn switches(valve: &[f64]) -> usize {
    valve.windows(2).filter(|w| w[0] != w[1]).count()
}

fn assert_same_truck(a: &Trace, b: &Trace) {
    for name in RECORD {
        assert_eq!(a.column(name), b.column(name), "{name}");
    }
}

#[test]
fn passive_open_is_the_truck_alone_with_open_valves() {
    let (truck, controller) = (truck(), controller());
    let alone = cosim::simulate(&truck, None, None, &run(vec![], None), &RECORD).unwrap();
    let open = cosim::simulate(&truck, None, Some(&controller), &run(vec![], Some(1)), &RECORD).unwrap();
    assert_same_truck(&open, &alone);
    assert!(open.column("valve_rl").iter().chain(open.column("valve_rr")).all(|&v| v == 1.0));
    // Closed valves do change the truck: the comparison above can see a valve.
    let closed = cosim::simulate(&truck, None, Some(&controller), &run(vec![], Some(2)), &RECORD).unwrap();
    assert!(closed.column("valve_rl").iter().all(|&v| v == 0.0));
    let gap = closed.column("cargo2_acc_z").iter().zip(alone.column("cargo2_acc_z")).map(|(a, b)| (a - b).abs());
    assert!(gap.fold(0.0, f64::max) > 0.05);
}

#[test]
fn the_truck_alone_is_the_plain_stepping_loop() {
    // VehicleCargo driven by hand on the same road: initialized on q(0), q(t_k) held over step k.
    let truck = truck();
    let alone = cosim::simulate(&truck, None, None, &run(vec![], None), &RECORD).unwrap();
    let library = Library::load(common::cdylib()).unwrap();
    let mut car = Instance::instantiate(&library, "plain", vehicle_cargo::package::GUID, false).unwrap();
    let vrs = |names: &[&str]| truck.vrs(names).unwrap();
    assert_eq!(car.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(car.enter_initialization_mode(), Status::Ok);
    let mut axles = [0.0; 2];
    assert_eq!(car.get_real(&vrs(&["L1", "L2"]), &mut axles), Status::Ok);
    let wheelbase = axles[0] + axles[1];
    let mut road = road::Road::new(road::Profile::new("C".parse().unwrap(), 3, 0.0), Vec::new(), wheelbase);
    let q = vrs(&["q1", "q2", "q3", "q4"]);
    assert_eq!(car.set_real(&q, &road.wheels(0.0)), Status::Ok);
    assert_eq!(car.exit_initialization_mode(), Status::Ok);
    let out = vrs(&RECORD);
    let mut y = vec![0.0; RECORD.len()];
    for k in 0..STEPS {
        let t = k as f64 * H;
        assert_eq!(car.get_real(&out, &mut y), Status::Ok);
        for (i, name) in RECORD.iter().enumerate() {
            assert_eq!(alone.column(name)[k], y[i], "{name} at step {k}");
        }
        assert_eq!(car.set_real(&q, &road.wheels(20.0 * t)), Status::Ok);
        let status = car.do_step(t, H);
        assert!(common::stepped(&car, status), "step {k}: {status:?} {:#?}", car.log());
    }
}

#[test]
fn with_leaf_springs_the_valves_change_nothing() {
    let (truck, controller) = (truck(), controller());
    let skyhook = cosim::simulate(&truck, None, Some(&controller), &run(vec![LEAF], Some(3)), &RECORD).unwrap();
    let closed = cosim::simulate(&truck, None, Some(&controller), &run(vec![LEAF], Some(2)), &RECORD).unwrap();
    assert_same_truck(&skyhook, &closed);
    assert!(switches(skyhook.column("valve_rl")) > 20, "skyhook switches on the leaf truck's sensors too");
    // And the leaf truck is not the air truck.
    let air = cosim::simulate(&truck, None, Some(&controller), &run(vec![], Some(2)), &RECORD).unwrap();
    assert_ne!(air.column("cargo2_acc_z"), closed.column("cargo2_acc_z"));
}

#[test]
fn the_truck_holds_the_command_for_the_sensors_one_step_before() {
    // The controller alone, fed the sensors the loop recorded at t_0, t_1, …: its command after
    // the step from t_k is what the truck held from t_k+1 (one step of delay), and its first
    // command, for the sensors of t_0, what it held from t_0.
    let (truck, controller) = (truck(), controller());
    let skyhook = cosim::simulate(&truck, None, Some(&controller), &run(vec![], Some(3)), &RECORD).unwrap();
    for valve in VALVES {
        assert!(switches(skyhook.column(valve)) > 50, "{valve} hardly switches");
    }
    let library = Library::load(common::valve_controller_cdylib()).unwrap();
    let guid = VALVE_CONTROLLER.texts().unwrap().guid;
    let mut c = Instance::instantiate(&library, "alone", &guid, false).unwrap();
    let (inputs, outputs) = (controller.vrs(&SENSORS).unwrap(), controller.vrs(&VALVES).unwrap());
    let sensors = |k: usize| SENSORS.map(|name| skyhook.column(name)[k]);
    assert_eq!(c.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(c.enter_initialization_mode(), Status::Ok);
    assert_eq!(c.set_real(&inputs, &sensors(0)), Status::Ok);
    assert_eq!(c.exit_initialization_mode(), Status::Ok);
    let mut command = [0.0; 2];
    assert_eq!(c.get_real(&outputs, &mut command), Status::Ok);
    for k in 0..STEPS {
        let held = VALVES.map(|name| skyhook.column(name)[k]);
        assert_eq!(held, command, "valves held from step {k}");
        assert_eq!(c.set_real(&inputs, &sensors(k)), Status::Ok);
        assert_eq!(c.do_step(k as f64 * H, H), Status::Ok);
        assert_eq!(c.get_real(&outputs, &mut command), Status::Ok);
    }
}

fn road_profile() -> Fmu {
    Fmu::load(common::road_profile_cdylib(), &common::road_profile::texts().model_description).unwrap()
}

/// The run of `run(vec![], Some(3))` (skyhook, class C, seed 3, 20 m/s) on RoadProfile's road.
fn on_road_profile(start: Start, clock: Clock) -> Run {
    let road = [
        ("road_class", Value::Integer(3)),
        ("seed", Value::Integer(3)),
        ("speed", Value::Real(20.0)),
        ("wheelbase", Value::Real(6.5)),
    ];
    Run {
        road: RoadSource::Fmu(road.into_iter().map(|(name, value)| (name.to_owned(), value)).collect()),
        start,
        clock,
        ..run(vec![], Some(3))
    }
}

fn largest_gap(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn on_roadprofiles_road_the_truck_holds_the_crates_road_of_each_point() {
    // RoadProfile is the road crate's road behind an FMU (it adds its steps up where the crate
    // takes speed·t): the truck must hold its q(t_k) over step k, as it holds the crate's. A
    // shifted exchange (q(t_k+1), or q(t_k-1)) would differ by a step's travel of the road.
    let (truck, road, controller) = (truck(), road_profile(), controller());
    let crate_road = cosim::simulate(&truck, None, Some(&controller), &run(vec![], Some(3)), &RECORD).unwrap();
    let fmu_road = on_road_profile(Start::Libcosim, Clock::Multiples);
    let fmu_road = cosim::simulate(&truck, Some(&road), Some(&controller), &fmu_road, &RECORD).unwrap();
    let scale = cosim::ROAD
        .iter()
        .map(|q| crate_road.column(q).iter().fold(0.0, |m: f64, x| m.max(x.abs())))
        .fold(0.0, f64::max);
    assert!(scale > 0.005, "a class C road: {scale}");
    for q in cosim::ROAD {
        let gap = largest_gap(crate_road.column(q), fmu_road.column(q));
        assert!(gap <= 1e-12 * scale, "{q}: {gap:e}");
        let shifted = largest_gap(&crate_road.column(q)[1..], &fmu_road.column(q)[..STEPS]);
        assert!(shifted > 1e-5, "{q}: a step of travel shows ({shifted:e})");
    }
    for name in RECORD {
        let gap = largest_gap(crate_road.column(name), fmu_road.column(name));
        assert!(gap <= 1e-9, "{name}: {gap:e}");
    }
}

#[test]
fn fmpys_start_holds_zero_over_the_first_step_then_exchanges_as_libcosims() {
    let (truck, road, controller) = (truck(), road_profile(), controller());
    let fmpy =
        cosim::simulate(&truck, Some(&road), Some(&controller), &on_road_profile(Start::Fmpy, Clock::Sum), &RECORD);
    let fmpy = fmpy.unwrap();
    let libcosim = on_road_profile(Start::Libcosim, Clock::Sum);
    let libcosim = cosim::simulate(&truck, Some(&road), Some(&controller), &libcosim, &RECORD).unwrap();
    // Over the first step every connection holds 0: no road, closed valves, and the truck, at
    // equilibrium for q = 0, stays there (its accelerations, travel and sensors are 0 after it).
    for name in cosim::ROAD.iter().chain(&VALVES) {
        assert_eq!(fmpy.column(name)[0], 0.0, "{name} held over the first step");
    }
    for name in RECORD {
        assert_eq!(fmpy.column(name)[1], 0.0, "{name} after the first step");
    }
    assert!(cosim::ROAD.iter().any(|q| libcosim.column(q)[0] != 0.0), "libcosim holds q(t_0)");
    // From then on the same road arrives (it does not depend on the truck), and the starts'
    // difference decays.
    for q in cosim::ROAD {
        assert_eq!(fmpy.column(q)[1..], libcosim.column(q)[1..], "{q}");
    }
    assert_eq!(fmpy.times, libcosim.times);
    let gap = |range: std::ops::Range<usize>| {
        RECORD
            .iter()
            .map(|name| largest_gap(&fmpy.column(name)[range.clone()], &libcosim.column(name)[range.clone()]))
            .fold(0.0, f64::max)
    };
    let (early, late) = (gap(1..200), gap(STEPS - 200..STEPS + 1));
    assert!(early > 0.1 && late < 0.05 * early, "early {early:e}, late {late:e}");
}
