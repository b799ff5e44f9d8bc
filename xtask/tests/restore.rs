//! A serialized FMU state restores exactly what was saved: mid-run nonlinear states saved over
//! a large and twisted road (each side's wheels out of phase, tens of centimetres) are read
//! back into a fresh instance, serialize to the same bytes, and the run goes on bit for bit as
//! the uninterrupted one. (Restoring once solved the equilibrium for the inputs of the moment
//! again, which such a road can make fail.)

mod common;

use vehicle_cargo::package::GUID;
use xtask::host::{Callbacks, FmuType, Instance, Instantiation, Library, Status};
use xtask::model::{vr, INPUTS, OUTPUTS};

const H: f64 = 1e-3;
const STEPS: usize = 240;
/// Where states are saved.
const SAVES: [usize; 3] = [60, 130, 200];

fn library() -> Library {
    Library::load(common::cdylib()).unwrap_or_else(|error| panic!("{error}"))
}

fn instance(library: &Library) -> Instance<'_> {
    let arguments = Instantiation {
        name: Some("restore"),
        fmu_type: FmuType::CoSimulation,
        guid: GUID,
        callbacks: Callbacks::Complete,
        logging_on: false,
    };
    Instance::instantiate_with(library, &arguments).unwrap_or_else(|rejected| panic!("{rejected}"))
}

/// Large and twisted: the left and right wheels of each axle move against each other, the
/// rear behind the front, up to 12 cm.
fn road(k: usize) -> [f64; 4] {
    let t = k as f64 * H;
    let wave = |phase: f64| 0.12 * (2.0 * std::f64::consts::PI * 2.5 * t + phase).sin();
    [wave(0.0), -wave(0.0), wave(-1.2), -wave(-1.2)]
}

/// The nonlinear mode with the adaptive integrator, initialized on the level road.
fn nonlinear_run(library: &Library) -> Instance<'_> {
    let mut fmu = instance(library);
    assert_eq!(fmu.set_integer(&[vr("modelType"), vr("integrator")], &[2, 3]), Status::Ok);
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    assert_eq!(fmu.exit_initialization_mode(), Status::Ok, "{:#?}", fmu.log());
    fmu
}

/// Step k → k + 1 on the road, and the outputs' bits after it.
fn step(fmu: &mut Instance, k: usize) -> Vec<u64> {
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &road(k + 1)), Status::Ok);
    let status = fmu.do_step(k as f64 * H, H);
    assert!(common::stepped(fmu, status), "step {k}: {status:?} {:#?}", fmu.log());
    let mut y = [0.0; OUTPUTS.len()];
    assert_eq!(fmu.get_real(&OUTPUTS.map(vr), &mut y), Status::Ok);
    y.map(f64::to_bits).to_vec()
}

#[test]
fn nonlinear_states_saved_on_a_large_twisted_road_restore_and_go_on_bit_for_bit() {
    let library = library();
    let mut fmu = nonlinear_run(&library);
    let mut saved = Vec::new();
    let mut rows = Vec::new();
    for k in 0..STEPS {
        if SAVES.contains(&k) {
            let state = fmu.get_fmu_state().expect("fmi2GetFMUstate");
            saved.push((k, fmu.serialize_fmu_state(&state).expect("fmi2SerializeFMUstate")));
            assert_eq!(fmu.free_fmu_state(state), Status::Ok);
        }
        rows.push(step(&mut fmu, k));
    }
    let largest = (0..STEPS).map(|k| road(k)[0].abs()).fold(0.0, f64::max);
    assert!(largest > 0.11, "the road reaches {largest} m only");
    for (at, bytes) in saved {
        let mut fresh = nonlinear_run(&library);
        let state = fresh.deserialize_fmu_state(&bytes).expect("fmi2DeSerializeFMUstate");
        assert_eq!(fresh.serialize_fmu_state(&state).expect("fmi2SerializeFMUstate"), bytes, "saved at {at}");
        assert_eq!(fresh.set_fmu_state(&state), Status::Ok, "{:#?}", fresh.log());
        assert_eq!(fresh.free_fmu_state(state), Status::Ok);
        for (k, row) in rows.iter().enumerate().skip(at) {
            assert_eq!(&step(&mut fresh, k), row, "restored at step {at}, step {k}");
        }
    }
}
