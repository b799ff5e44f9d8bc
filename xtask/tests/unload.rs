//! Load/unload cycles in a test binary of their own, so that no other test keeps the library
//! mapped and every dlclose really unloads it (fmpy unloads the library on freeInstance).

mod common;

use vehicle_cargo::package::GUID;
use xtask::host::raw::is_loaded;
use xtask::host::{Instance, Library, Status};
use xtask::model::{vr, INPUTS, OUTPUTS};

#[test]
fn hundred_load_instantiate_step_unload_cycles() {
    let path = common::cdylib();
    for cycle in 0..100 {
        let library = Library::load(path).unwrap();
        let mut fmu = Instance::instantiate(&library, "cycle", GUID, false).unwrap();
        assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
        assert_eq!(fmu.set_real(&[vr(INPUTS[0])], &[0.01]), Status::Ok);
        assert_eq!(fmu.exit_initialization_mode(), Status::Ok);
        assert_eq!(fmu.set_real(&[vr(INPUTS[0])], &[0.02]), Status::Ok);
        assert_eq!(fmu.do_step(0.0, 0.0025), Status::Ok);
        let mut y = [0.0];
        assert_eq!(fmu.get_real(&[vr(OUTPUTS[0])], &mut y), Status::Ok);
        assert!(y[0].is_finite());
        assert!(is_loaded(path), "the loader probe does not see a loaded library");
        drop(fmu);
        drop(library);
        assert!(!is_loaded(path), "cycle {cycle}: dlclose left the library loaded (thread-locals or global state?)");
    }
}
