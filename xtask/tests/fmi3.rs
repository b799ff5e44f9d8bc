//! The FMI 3.0 functions of the real debug cdylib (dlopen), beside its FMI 2.0 ones: a
//! Co-Simulation run bit for bit equal to FMI 2.0's, and hostile use: NULL and foreign
//! instances (FMI 2.0 components of the same library included), NULL arrays, wrong counts,
//! wrong phase, a wrong instantiation token, NaN and out-of-range values; every refusal is
//! fmi3Error with a message naming its reason, and nothing crashes.

#[path = "common/mod.rs"]
mod common;
#[path = "common/raw_fmu3.rs"]
mod raw_fmu3;

use std::ffi::{c_void, CString};
use std::ptr;
use std::sync::OnceLock;

use vehicle_cargo::package::{EVENT_INDICATORS, GUID, STATES, VARIABLES};
use xtask::host::raw::{self, Api, CallbackFunctions};
use xtask::host::raw3::{Api3, FmuState, Instance};
use xtask::host::{LogRecord, Status};
use xtask::model::{vr, INPUTS, OUTPUTS};

use raw_fmu3::{RawFmu3, ERROR, OK};

const H: f64 = 0.0025;
/// FMI 3.0's independent variable, after the model's own.
const TIME: u32 = VARIABLES.len() as u32;

fn apis() -> (Api, Api3) {
    static APIS: OnceLock<(Api, Api3)> = OnceLock::new();
    *APIS.get_or_init(|| {
        let path = common::cdylib();
        let fmi2 = raw::open(path).unwrap_or_else(|e| panic!("{e}")).1;
        (fmi2, raw::open_with::<Api3>(path).unwrap_or_else(|e| panic!("{e}")).1)
    })
}

fn api() -> Api3 {
    apis().1
}

/// A VehicleCargo instance: the shared raw one with this model's modes.
struct Fmu(RawFmu3);

impl std::ops::Deref for Fmu {
    type Target = RawFmu3;
    fn deref(&self) -> &RawFmu3 {
        &self.0
    }
}

/// fmi3InstantiateModelExchange, or the log of its refusal.
fn instantiate_model_exchange(token: &str) -> Result<RawFmu3, Vec<LogRecord>> {
    RawFmu3::model_exchange(api(), c"fmi3-me", &CString::new(token).unwrap())
}

/// fmi3InstantiateCoSimulation with `token` and `event_mode`, or the log of its refusal.
fn instantiate(token: &str, event_mode: bool) -> Result<RawFmu3, Vec<LogRecord>> {
    RawFmu3::co_simulation(api(), c"fmi3-test", &CString::new(token).unwrap(), event_mode)
}

impl Fmu {
    fn new() -> Fmu {
        Fmu(instantiate(GUID, false).unwrap_or_else(|log| panic!("refused: {log:?}")))
    }

    /// A Model Exchange instance, initialized, in Continuous-Time Mode.
    fn continuous_time() -> Fmu {
        Fmu::continuous_time_with(&[])
    }

    /// The same, with the enumerations `enums` (value reference, item) set before initialization.
    fn continuous_time_with(enums: &[(u32, i64)]) -> Fmu {
        let fmu = Fmu(instantiate_model_exchange(GUID).unwrap_or_else(|log| panic!("refused: {log:?}")));
        let mut flags = [true; 5];
        let mut next = f64::NAN;
        let [a, b, c, d, e] = flags.each_mut();
        // SAFETY: a live instance and valid out-pointers.
        unsafe {
            for &(vr, item) in enums {
                assert_eq!((api().set_int64)(fmu.i, &vr, 1, &item, 1), OK);
            }
            assert_eq!((api().enter_initialization_mode)(fmu.i, true, 1e-6, 0.0, false, 0.0), OK);
            assert_eq!((api().exit_initialization_mode)(fmu.i), OK);
            assert_eq!((api().update_discrete_states)(fmu.i, a, b, c, d, e, &mut next), OK);
            assert_eq!((api().enter_continuous_time_mode)(fmu.i), OK);
        }
        assert_eq!((flags, next), ([false; 5], 0.0), "nothing discrete inside");
        fmu
    }

    /// fmi3GetContinuousStates (`states`), …StateDerivatives or …Nominals… into NX values.
    fn states(&self, f: unsafe extern "C" fn(Instance, *mut f64, usize) -> i32) -> (i32, Vec<f64>) {
        let mut x = vec![f64::NAN; STATES.len()];
        // SAFETY: room for every state.
        let status = unsafe { f(self.i, x.as_mut_ptr(), x.len()) };
        (status, x)
    }

    /// Instantiated, initialized at t = 0 with the given inputs, in Step Mode.
    fn running() -> Fmu {
        let fmu = Fmu::new();
        fmu.initialize();
        fmu
    }
}

/// An FMI 2.0 component of the same library, initialized, with a logger that drops messages.
fn fmi2_component(fmi2: Api) -> (raw::Component, Box<CallbackFunctions>) {
    let callbacks = Box::new(CallbackFunctions::quiet());
    let (name, guid) = (c"fmi2", CString::new(GUID).unwrap());
    // SAFETY: valid strings and callbacks that outlive the component.
    unsafe {
        let c = (fmi2.instantiate)(name.as_ptr(), 1, guid.as_ptr(), ptr::null(), &*callbacks, 0, 0);
        assert!(!c.is_null());
        assert_eq!((fmi2.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((fmi2.enter_initialization_mode)(c), OK);
        assert_eq!((fmi2.exit_initialization_mode)(c), OK);
        (c, callbacks)
    }
}

#[test]
fn a_co_simulation_run_equals_fmi2_bit_for_bit() {
    let (fmi2, _) = apis();
    let (c, _callbacks) = fmi2_component(fmi2);
    let fmu = Fmu::running();
    let (ins, outs): (Vec<u32>, Vec<u32>) = (INPUTS.map(vr).to_vec(), OUTPUTS.map(vr).to_vec());
    let mut y2 = vec![0.0; outs.len()];
    for k in 0..400 {
        let t = k as f64 * H;
        let u: Vec<f64> = (0..4).map(|w| 0.01 * (t * (3.0 + w as f64)).sin() + 0.002 * w as f64).collect();
        assert_eq!(fmu.set(&ins, &u), OK);
        assert_eq!(fmu.step(t, H), (OK, t + H));
        // SAFETY: arrays valid for their counts.
        unsafe {
            assert_eq!((fmi2.set_real)(c, ins.as_ptr(), 4, u.as_ptr()), OK);
            assert_eq!((fmi2.do_step)(c, t, H, 1), OK);
            assert_eq!((fmi2.get_real)(c, outs.as_ptr(), outs.len(), y2.as_mut_ptr()), OK);
        }
        let (status, y3) = fmu.get(&outs);
        assert_eq!(status, OK);
        assert_eq!(y3, y2, "step {k}");
    }
    assert!(y2.iter().all(|y| y.abs() > 0.0));
    assert_eq!(fmu.get(&[TIME]), (OK, vec![400.0 * H]));
    // SAFETY: made above, freed once.
    unsafe { (fmi2.free_instance)(c) };
}

#[test]
fn a_wrong_token_or_event_mode_is_refused_with_a_message() {
    for (token, event_mode, mention) in
        [("{00000000-0000-0000-0000-000000000000}", false, "instantiationToken"), (GUID, true, "eventModeUsed")]
    {
        let log = instantiate(token, event_mode).err().expect("refused");
        assert!(log.iter().any(|r| r.status == Status::Error && r.message.contains(mention)), "{log:?}");
    }
    // Neither name nor token may be NULL; a NULL logger is allowed (no messages then).
    let token = CString::new(GUID).unwrap();
    // SAFETY: NULL where the test says, valid strings elsewhere.
    unsafe {
        let f = api().instantiate_co_simulation;
        let null = ptr::null_mut();
        assert!(f(
            ptr::null(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            null,
            None,
            ptr::null()
        )
        .is_null());
        assert!(f(
            c"x".as_ptr(),
            ptr::null(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            null,
            None,
            ptr::null()
        )
        .is_null());
        // Required intermediate variables: this FMU provides no intermediate update.
        let required = [vr("q1")];
        let refused = f(
            c"x".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            required.as_ptr(),
            1,
            null,
            None,
            ptr::null(),
        );
        assert!(refused.is_null());
        let i = f(
            c"x".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            true,
            false,
            false,
            ptr::null(),
            0,
            null,
            None,
            ptr::null(),
        );
        assert!(!i.is_null());
        assert_eq!((api().enter_initialization_mode)(i, false, 0.0, f64::NAN, false, 0.0), ERROR);
        (api().free_instance)(i);
    }
}

#[test]
fn null_stale_and_foreign_instances_are_refused() {
    let (fmi2, _) = apis();
    let (c, _callbacks) = fmi2_component(fmi2);
    let freed = Fmu::new().i;
    let mut block = [0u64; 64];
    let foreign = block.as_mut_ptr().cast::<c_void>();
    for i in [ptr::null_mut(), c, freed, foreign] {
        let mut out = [0.0];
        let (mut b, mut last) = (false, 0.0);
        // SAFETY: the pointers are what the test is about; the arrays are valid.
        unsafe {
            assert_eq!((api().do_step)(i, 0.0, H, true, &mut b, &mut b, &mut b, &mut last), ERROR);
            assert_eq!((api().get_float64)(i, [0].as_ptr(), 1, out.as_mut_ptr(), 1), ERROR);
            assert_eq!((api().reset)(i), ERROR);
            (api().free_instance)(i);
        }
    }
    // The other way round: an FMI 3.0 instance is no FMI 2.0 component.
    let fmu = Fmu::running();
    // SAFETY: as above.
    unsafe {
        assert_eq!((fmi2.do_step)(fmu.i, 0.0, H, 1), ERROR);
        (fmi2.free_instance)(fmu.i);
    }
    assert_eq!(fmu.step(0.0, H), (OK, H), "fmi2FreeInstance left the FMI 3.0 instance alone");
    // SAFETY: made above, freed once.
    unsafe { (fmi2.free_instance)(c) };
}

#[test]
fn null_arrays_and_wrong_counts_are_refused() {
    let fmu = Fmu::running();
    let mut out = [0.0; 2];
    let vrs = [vr("q1"), vr("floor_acc_z")];
    // SAFETY: NULL or short counts where the test says; every buffer is valid for its count.
    unsafe {
        let a = api();
        fmu.assert_refused((a.get_float64)(fmu.i, ptr::null(), 2, out.as_mut_ptr(), 2), &["valueReferences", "NULL"]);
        fmu.reset();
        fmu.assert_refused((a.get_float64)(fmu.i, vrs.as_ptr(), 2, ptr::null_mut(), 2), &["values", "NULL"]);
        fmu.reset();
        fmu.assert_refused((a.get_float64)(fmu.i, vrs.as_ptr(), 2, out.as_mut_ptr(), 1), &["nValues = 1", "no arrays"]);
        fmu.reset();
        fmu.assert_refused((a.set_float64)(fmu.i, vrs.as_ptr(), 1, out.as_ptr(), 2), &["nValues = 2"]);
        fmu.reset();
        let (u, k) = ([vr("floor_acc_z")], [vr("q1"), vr("q2")]);
        let mut sensitivity = [0.0; 2];
        let status = (a.get_directional_derivative)(
            fmu.i,
            u.as_ptr(),
            1,
            k.as_ptr(),
            2,
            [1.0, 0.0].as_ptr(),
            1,
            sensitivity.as_mut_ptr(),
            1,
        );
        fmu.assert_refused(status, &["nSeed = 1"]);
        fmu.reset();
        // The adjoint takes one seed per unknown and gives one sensitivity per known.
        let status = (a.get_adjoint_derivative)(
            fmu.i,
            u.as_ptr(),
            1,
            k.as_ptr(),
            2,
            [1.0].as_ptr(),
            1,
            sensitivity.as_mut_ptr(),
            1,
        );
        fmu.assert_refused(status, &["nSensitivity = 1"]);
        fmu.reset();
        let mut b = false;
        let status = (a.do_step)(fmu.i, 0.0, H, true, &mut b, ptr::null_mut(), &mut b, &mut 0.0);
        fmu.assert_refused(status, &["must not be NULL"]);
        fmu.reset();
        let mut state: FmuState = ptr::null_mut();
        assert_eq!((a.enter_initialization_mode)(fmu.i, false, 0.0, 0.0, false, 0.0), OK);
        assert_eq!((a.exit_initialization_mode)(fmu.i), OK);
        assert_eq!((a.get_fmu_state)(fmu.i, &mut state), OK);
        let mut size = 0;
        assert_eq!((a.serialized_fmu_state_size)(fmu.i, state, &mut size), OK);
        let mut bytes = vec![0u8; size + 1];
        fmu.assert_refused((a.serialize_fmu_state)(fmu.i, state, bytes.as_mut_ptr(), size + 1), &["size"]);
        fmu.reset();
        fmu.assert_refused((a.get_fmu_state)(fmu.i, ptr::null_mut()), &["FMUState is NULL"]);
        assert_eq!((a.free_fmu_state)(fmu.i, &mut state), OK);
        assert!(state.is_null());
    }
}

#[test]
fn calls_out_of_phase_fail_and_only_reset_recovers() {
    let fmu = Fmu::new();
    let (status, _) = fmu.step(0.0, H);
    fmu.assert_refused(status, &["fmi3DoStep", "Instantiated"]);
    let (status, _) = fmu.step(0.0, H);
    fmu.assert_refused(status, &["Error"]);
    fmu.reset();
    // FMI 3.0 lets values be read in Instantiated (unlike 2.0): at rest, before any setting.
    let (status, values) = fmu.get(&[vr("floor_acc_z")]);
    assert_eq!((status, values.len()), (OK, 1));
    assert!(values[0].is_finite(), "{values:?}");
    fmu.reset();
    // SAFETY: a live instance.
    unsafe {
        fmu.assert_refused((api().enter_step_mode)(fmu.i), &["fmi3EnterStepMode"]);
        fmu.reset();
        fmu.assert_refused((api().enter_configuration_mode)(fmu.i), &["structural parameters"]);
        fmu.reset();
        assert_eq!((api().enter_initialization_mode)(fmu.i, false, 0.0, 0.0, true, 0.01), OK);
        assert_eq!((api().exit_initialization_mode)(fmu.i), OK);
    }
    assert_eq!(fmu.step(0.0, 0.01).0, OK);
    let (status, last) = fmu.step(0.01, H);
    fmu.assert_refused(status, &["stop time"]);
    assert_eq!(last, 0.01, "lastSuccessfulTime is where the FMU stands");
    // SAFETY: a live instance.
    unsafe { fmu.assert_refused((api().terminate)(fmu.i), &["fmi3Terminate", "Error"]) };
}

#[test]
fn nan_out_of_range_and_mistyped_values_are_refused() {
    let fmu = Fmu::running();
    fmu.assert_refused(fmu.set(&[vr("q1")], &[f64::NAN]), &["q1", "NaN"]);
    let fmu = Fmu::running();
    fmu.assert_refused(fmu.set(&[vr("q1")], &[11.0]), &["q1", "outside"]);
    let fmu = Fmu::running();
    fmu.assert_refused(fmu.step(0.0, f64::NAN).0, &["communicationStepSize"]);
    let fmu = Fmu::running();
    fmu.assert_refused(fmu.set(&[vr("Mb")], &[4000.0]), &["Mb", "fixed"]);
    let fmu = Fmu::running();
    fmu.assert_refused(fmu.set(&[TIME], &[1.0]), &["time", "independent"]);
    let fmu = Fmu::running();
    let mut out = [0.0];
    // SAFETY: arrays valid for their counts.
    unsafe {
        let (u, k) = ([vr("floor_acc_z")], [vr("q1")]);
        let status = (api().get_directional_derivative)(
            fmu.i,
            u.as_ptr(),
            1,
            k.as_ptr(),
            1,
            [f64::INFINITY].as_ptr(),
            1,
            out.as_mut_ptr(),
            1,
        );
        fmu.assert_refused(status, &["seed contains inf"]);
        let fmu = Fmu::running();
        let mut b = [false];
        fmu.assert_refused((api().get_boolean)(fmu.i, [vr("q1")].as_ptr(), 1, b.as_mut_ptr(), 1), &["q1", "Boolean"]);
    }
}

#[test]
fn enumerations_are_int64_and_checked() {
    let fmu = Fmu::new();
    let e = [vr("rearSuspension")];
    let mut out = [0i64];
    // SAFETY: arrays valid for their counts.
    unsafe {
        let a = api();
        assert_eq!((a.set_int64)(fmu.i, e.as_ptr(), 1, [2i64].as_ptr(), 1), OK);
        fmu.assert_refused((a.set_int64)(fmu.i, e.as_ptr(), 1, [1i64 << 40].as_ptr(), 1), &["rearSuspension", "items"]);
        fmu.reset();
        fmu.assert_refused((a.set_int64)(fmu.i, e.as_ptr(), 1, [3i64].as_ptr(), 1), &["rearSuspension", "leaf = 2"]);
        fmu.reset();
        assert_eq!((a.set_int64)(fmu.i, e.as_ptr(), 1, [2i64].as_ptr(), 1), OK);
        assert_eq!((a.enter_initialization_mode)(fmu.i, false, 0.0, 0.0, false, 0.0), OK);
        assert_eq!((a.get_int64)(fmu.i, e.as_ptr(), 1, out.as_mut_ptr(), 1), OK);
        assert_eq!(out, [2]);
        let mut int32 = [0i32];
        fmu.assert_refused((a.get_int32)(fmu.i, e.as_ptr(), 1, int32.as_mut_ptr(), 1), &["Enumeration"]);
    }
}

#[test]
fn fmu_states_move_between_instances_and_not_between_standards() {
    let (fmi2, _) = apis();
    let a = api();
    let first = Fmu::running();
    let ins = INPUTS.map(vr);
    assert_eq!(first.set(&ins, &[0.01, 0.0, -0.01, 0.005]), OK);
    assert_eq!(first.step(0.0, H).0, OK);
    let mut state: FmuState = ptr::null_mut();
    let (mut size, mut bytes) = (0, Vec::new());
    // SAFETY: valid pointers and counts.
    unsafe {
        assert_eq!((a.get_fmu_state)(first.i, &mut state), OK);
        assert_eq!((a.serialized_fmu_state_size)(first.i, state, &mut size), OK);
        bytes.resize(size, 0);
        assert_eq!((a.serialize_fmu_state)(first.i, state, bytes.as_mut_ptr(), size), OK);
        assert_eq!((a.free_fmu_state)(first.i, &mut state), OK);
    }
    let second = Fmu::new();
    // SAFETY: as above.
    unsafe {
        assert_eq!((a.deserialize_fmu_state)(second.i, bytes.as_ptr(), size, &mut state), OK);
        assert_eq!((a.set_fmu_state)(second.i, state), OK);
        // An FMI 3.0 state is no FMI 2.0 state, even of the same binary and model.
        let (c, _callbacks) = fmi2_component(fmi2);
        assert_eq!((fmi2.set_fmu_state)(c, state), ERROR);
        (fmi2.free_instance)(c);
        assert_eq!((a.free_fmu_state)(second.i, &mut state), OK);
        bytes[size / 2] ^= 1;
        second.assert_refused((a.deserialize_fmu_state)(second.i, bytes.as_ptr(), size, &mut state), &["checksum"]);
        second.reset();
        assert_eq!((a.deserialize_fmu_state)(second.i, bytes.as_ptr(), size, &mut state), ERROR, "{bytes:?}");
    }
    let second = Fmu::new();
    let mut state: FmuState = ptr::null_mut();
    bytes[size / 2] ^= 1;
    // SAFETY: as above.
    unsafe {
        assert_eq!((a.deserialize_fmu_state)(second.i, bytes.as_ptr(), size, &mut state), OK);
        assert_eq!((a.set_fmu_state)(second.i, state), OK);
        assert_eq!((a.free_fmu_state)(second.i, &mut state), OK);
    }
    let outs = OUTPUTS.map(vr);
    for fmu in [&first, &second] {
        assert_eq!(fmu.set(&ins, &[0.0, 0.01, 0.0, 0.0]), OK);
        assert_eq!(fmu.step(H, H), (OK, 2.0 * H));
    }
    assert_eq!(first.get(&outs), second.get(&outs));
}

#[test]
fn adjoint_derivatives_are_the_transposed_directional_ones() {
    let fmu = Fmu::running();
    let a = api();
    let unknowns = [vr("wheel_load_fl"), vr("wheel_load_rr"), vr("floor_acc_z")];
    let knowns = INPUTS.map(vr);
    let mut jacobian = [[0.0; 4]; 3];
    for (j, &k) in knowns.iter().enumerate() {
        let mut column = [0.0; 3];
        // SAFETY: arrays valid for their counts.
        unsafe {
            let status = (a.get_directional_derivative)(
                fmu.i,
                unknowns.as_ptr(),
                3,
                [k].as_ptr(),
                1,
                [1.0].as_ptr(),
                1,
                column.as_mut_ptr(),
                3,
            );
            assert_eq!(status, OK);
        }
        (0..3).for_each(|i| jacobian[i][j] = column[i]);
    }
    let seed = [1.0, -2.0, 0.25];
    let mut adjoint = [0.0; 4];
    // SAFETY: as above.
    unsafe {
        let status = (a.get_adjoint_derivative)(
            fmu.i,
            unknowns.as_ptr(),
            3,
            knowns.as_ptr(),
            4,
            seed.as_ptr(),
            3,
            adjoint.as_mut_ptr(),
            4,
        );
        assert_eq!(status, OK);
    }
    for j in 0..4 {
        let expected: f64 = (0..3).map(|i| jacobian[i][j] * seed[i]).sum();
        assert!((adjoint[j] - expected).abs() <= 1e-12 * expected.abs().max(1.0), "{j}: {adjoint:?}");
    }
    assert!(jacobian[0][0] > 1e5 && jacobian[0][1] == 0.0, "the tyre's stiffness, and no cross term: {jacobian:?}");
}

/// The index of the state `name` in `<Derivatives>` order.
fn state(name: &str) -> usize {
    STATES.iter().position(|s| VARIABLES[s.state as usize].name == name).unwrap()
}

#[test]
fn model_exchange_derivatives_equal_fmi2_model_exchange_bit_for_bit() {
    let (fmi2, _) = apis();
    // SAFETY: the library stays loaded (apis() never closes it).
    let me2 = unsafe { raw::model_exchange(raw::open(common::cdylib()).unwrap().0) }.unwrap();
    let fmu = Fmu::continuous_time();
    let a = api();
    let n = STATES.len();
    let (status, mut x) = fmu.states(a.get_continuous_states);
    assert_eq!((status, x[state("p1_rl")]), (OK, 0.57e6));
    let mut count = 0;
    // SAFETY: valid out-pointer.
    assert_eq!(unsafe { (a.get_number_of_continuous_states)(fmu.i, &mut count) }, OK);
    assert_eq!(count, n);
    let (status, nominals) = fmu.states(a.get_nominals_of_continuous_states);
    assert_eq!((status, nominals[state("p1_rl")], nominals[state("body_z")]), (OK, 1e5, 1e-3));
    // Move the states and inputs off equilibrium, the same way in an FMI 2.0 ME component.
    x[state("body_z_vel")] = 0.1;
    x[state("p2_rr")] += 2e3;
    x[state("wheel_fl_z")] = 0.004;
    let ins: Vec<u32> = INPUTS.map(vr).to_vec();
    let u = [0.01, -0.004, 0.002, 0.0];
    let callbacks = CallbackFunctions::quiet();
    let guid = CString::new(GUID).unwrap();
    let mut dx2 = vec![0.0; n];
    // SAFETY: valid strings, callbacks, arrays of n values.
    unsafe {
        let c = (fmi2.instantiate)(c"me2".as_ptr(), 0, guid.as_ptr(), ptr::null(), &callbacks, 0, 0);
        assert!(!c.is_null());
        assert_eq!((fmi2.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((fmi2.enter_initialization_mode)(c), OK);
        assert_eq!((fmi2.exit_initialization_mode)(c), OK);
        let mut info = raw::EventInfo::default();
        assert_eq!((me2.new_discrete_states)(c, &mut info), OK);
        assert_eq!((me2.enter_continuous_time_mode)(c), OK);
        assert_eq!((me2.set_time)(c, 0.25), OK);
        assert_eq!((fmi2.set_real)(c, ins.as_ptr(), 4, u.as_ptr()), OK);
        assert_eq!((me2.set_continuous_states)(c, x.as_ptr(), n), OK);
        assert_eq!((me2.get_derivatives)(c, dx2.as_mut_ptr(), n), OK);
        (fmi2.free_instance)(c);
        assert_eq!((a.set_time)(fmu.i, 0.25), OK);
        assert_eq!((a.set_continuous_states)(fmu.i, x.as_ptr(), n), OK);
    }
    assert_eq!(fmu.set(&ins, &u), OK);
    let (status, dx3) = fmu.states(a.get_continuous_state_derivatives);
    assert_eq!(status, OK);
    assert_eq!(dx3, dx2);
    assert_eq!(dx3[state("body_z")], 0.1, "a displacement's derivative is its velocity");
    assert!(dx3[state("p1_rl")] != 0.0 && dx3[state("wheel_fl_z_vel")] > 0.0, "{dx3:?}");
    assert_eq!(fmu.get(&[TIME]), (OK, vec![0.25]));
    // A state is a known of the directional derivatives: d(der(body_z))/d(body_z_vel) = 1.
    let (unknown, known) = ([STATES[state("body_z")].derivative], [STATES[state("body_z_vel")].state]);
    let mut out = [0.0];
    // SAFETY: arrays valid for their counts.
    let status = unsafe {
        (a.get_directional_derivative)(
            fmu.i,
            unknown.as_ptr(),
            1,
            known.as_ptr(),
            1,
            [1.0].as_ptr(),
            1,
            out.as_mut_ptr(),
            1,
        )
    };
    assert_eq!((status, out), (OK, [1.0]));
}

#[test]
fn model_exchange_refuses_what_its_modes_and_sizes_do_not_allow() {
    let a = api();
    let n = STATES.len();
    let fmu = Fmu::continuous_time();
    let (_, x) = fmu.states(a.get_continuous_states);
    // SAFETY: every array is valid for the count passed, or NULL where the test says.
    unsafe {
        fmu.assert_refused(
            (a.set_continuous_states)(fmu.i, x.as_ptr(), n - 1),
            &["has 43 elements", "44 continuous states"],
        );
        let fmu = Fmu::continuous_time();
        let mut bad = x.clone();
        bad[state("p2_rl")] = f64::NAN;
        fmu.assert_refused((a.set_continuous_states)(fmu.i, bad.as_ptr(), n), &["p2_rl", "NaN"]);
        let fmu = Fmu::continuous_time();
        fmu.assert_refused((a.set_continuous_states)(fmu.i, ptr::null(), n), &["NULL"]);
        let fmu = Fmu::continuous_time();
        fmu.assert_refused(fmu.set(&[vr("RF")], &[1e6]), &["RF", "continuous-time mode"]);
        let fmu = Fmu::continuous_time();
        fmu.assert_refused(fmu.set(&[vr("valve_rl")], &[0.0]), &["valve_rl", "continuous-time mode"]);
        let fmu = Fmu::continuous_time();
        fmu.assert_refused(fmu.step(0.0, H).0, &["fmi3DoStep", "ModelExchange"]);
        let fmu = Fmu::continuous_time();
        fmu.assert_refused((a.set_time)(fmu.i, f64::INFINITY), &["time = inf"]);
        // Event mode: tunables and discrete inputs may change, states may not be set.
        let fmu = Fmu::continuous_time();
        assert_eq!((a.enter_event_mode)(fmu.i), OK);
        assert_eq!(fmu.set(&[vr("RF"), vr("valve_rl")], &[1e6, 0.0]), OK);
        fmu.assert_refused((a.set_continuous_states)(fmu.i, x.as_ptr(), n), &["EventMode"]);
        let fmu = Fmu::continuous_time();
        let (mut e, mut t) = (true, true);
        assert_eq!((a.completed_integrator_step)(fmu.i, true, &mut e, &mut t), OK);
        assert!(!e && !t);
        fmu.assert_refused((a.completed_integrator_step)(fmu.i, true, ptr::null_mut(), &mut t), &["NULL"]);
        // The Co-Simulation instance has none of these; and an ME FMU state is not its.
        let cs = Fmu::running();
        cs.assert_refused((a.set_time)(cs.i, 1.0), &["fmi3SetTime", "CoSimulation"]);
        let me = Fmu::continuous_time();
        let mut saved: FmuState = ptr::null_mut();
        assert_eq!((a.get_fmu_state)(me.i, &mut saved), OK);
        let cs = Fmu::running();
        cs.assert_refused((a.set_fmu_state)(cs.i, saved), &["ModelExchange instance"]);
        assert_eq!((a.free_fmu_state)(me.i, &mut saved), OK);
    }
}

/// The event indicators as FMI 3.0 declares them, after `time`.
const INDICATORS: std::ops::Range<u32> = TIME + 1..TIME + 1 + EVENT_INDICATORS as u32;

/// The nonlinear mode (2) with the adaptive integrator (3), the host's in Model Exchange.
fn nonlinear() -> [(u32, i64); 2] {
    [(vr("modelType"), 2), (vr("integrator"), 3)]
}

#[test]
fn model_exchange_event_indicators_equal_fmi2_model_exchange_bit_for_bit() {
    let (fmi2, _) = apis();
    // SAFETY: the library stays loaded (apis() never closes it).
    let me2 = unsafe { raw::model_exchange(raw::open(common::cdylib()).unwrap().0) }.unwrap();
    let a = api();
    let fmu = Fmu::continuous_time_with(&nonlinear());
    let mut count = 0;
    // SAFETY: valid out-pointer.
    assert_eq!(unsafe { (a.get_number_of_event_indicators)(fmu.i, &mut count) }, OK);
    assert_eq!(count, 20);
    // Off equilibrium: the upper layer lifted off its cushion, the front-left wheel pressed in,
    // the body rolling, the road under the rear-right wheel dropped away.
    let (_, mut x) = fmu.states(a.get_continuous_states);
    x[state("cargo2_z")] += 0.2;
    x[state("wheel_fl_z")] -= 0.01;
    x[state("body_roll_vel")] = 0.3;
    let ins: Vec<u32> = INPUTS.map(vr).to_vec();
    let u = [0.0, 0.002, 0.0, -0.2];
    let mut z2 = vec![f64::NAN; count];
    let callbacks = CallbackFunctions::quiet();
    let guid = CString::new(GUID).unwrap();
    // SAFETY: valid strings, callbacks and arrays of their counts.
    unsafe {
        let c = (fmi2.instantiate)(c"me2".as_ptr(), 0, guid.as_ptr(), ptr::null(), &callbacks, 0, 0);
        assert!(!c.is_null());
        let (enums, items) = (nonlinear().map(|(vr, _)| vr), nonlinear().map(|(_, item)| item as i32));
        assert_eq!((fmi2.set_integer)(c, enums.as_ptr(), 2, items.as_ptr()), OK);
        assert_eq!((fmi2.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((fmi2.enter_initialization_mode)(c), OK);
        assert_eq!((fmi2.exit_initialization_mode)(c), OK);
        let mut info = raw::EventInfo::default();
        assert_eq!((me2.new_discrete_states)(c, &mut info), OK);
        assert_eq!((me2.enter_continuous_time_mode)(c), OK);
        assert_eq!((fmi2.set_real)(c, ins.as_ptr(), 4, u.as_ptr()), OK);
        assert_eq!((me2.set_continuous_states)(c, x.as_ptr(), x.len()), OK);
        assert_eq!((me2.get_event_indicators)(c, z2.as_mut_ptr(), count), OK);
        (fmi2.free_instance)(c);
        assert_eq!((a.set_continuous_states)(fmu.i, x.as_ptr(), x.len()), OK);
    }
    assert_eq!(fmu.set(&ins, &u), OK);
    let mut z3 = vec![f64::NAN; count];
    // SAFETY: room for every indicator.
    assert_eq!(unsafe { (a.get_event_indicators)(fmu.i, z3.as_mut_ptr(), count) }, OK);
    assert_eq!(z3.iter().map(|z| z.to_bits()).collect::<Vec<_>>(), z2.iter().map(|z| z.to_bits()).collect::<Vec<_>>());
    // The contacts did move: the upper cushion open, the rear-right tyre off the road, the
    // front-left one loaded more, its suspension extended (further from its bump stop, nearer
    // its rebound limit).
    assert!(z3[8..12].iter().all(|&z| z < -1.0), "{z3:?}");
    assert!(z3[3] < 0.0 && z3[0] > 1.0, "{z3:?}");
    assert!(z3[12] > 1.0 && z3[16] < 1.0, "{z3:?}");
    // Each is also its Float64 variable.
    assert_eq!(fmu.get(&INDICATORS.collect::<Vec<_>>()), (OK, z3));
}

#[test]
fn event_indicators_of_a_wrong_size_null_or_out_of_phase_are_refused() {
    let a = api();
    let n = EVENT_INDICATORS;
    let mut z = vec![0.0; n + 1];
    // SAFETY: every array is valid for the count passed, or NULL where the test says.
    unsafe {
        for wrong in [n - 1, n + 1, 0] {
            let fmu = Fmu::continuous_time();
            let status = (a.get_event_indicators)(fmu.i, z.as_mut_ptr(), wrong);
            fmu.assert_refused(status, &[&format!("has {wrong} elements"), "20 event indicators"]);
        }
        let fmu = Fmu::continuous_time();
        fmu.assert_refused((a.get_event_indicators)(fmu.i, ptr::null_mut(), n), &["NULL"]);
        let fmu = Fmu::continuous_time();
        fmu.assert_refused((a.get_number_of_event_indicators)(fmu.i, ptr::null_mut()), &["NULL"]);
        // Indicators are locals: never set.
        let fmu = Fmu::continuous_time();
        fmu.assert_refused(fmu.set(&[INDICATORS.start], &[0.5]), &["event indicator 0", "cannot be set"]);
        // Before initialization (FMI 3.0 asks for them from Initialization Mode on) and in
        // Co-Simulation (without event mode there are none to locate).
        let fmu = Fmu(instantiate_model_exchange(GUID).unwrap_or_else(|log| panic!("refused: {log:?}")));
        fmu.assert_refused((a.get_event_indicators)(fmu.i, z.as_mut_ptr(), n), &["Instantiated"]);
        let cs = Fmu::running();
        cs.assert_refused(
            (a.get_event_indicators)(cs.i, z.as_mut_ptr(), n),
            &["fmi3GetEventIndicators", "CoSimulation"],
        );
    }
    // In the linear mode no contact opens: every indicator is 1, also as a Float64 variable,
    // in Co-Simulation too; all finite with fmi3OK from Initialization Mode on.
    let fmu = Fmu::running();
    assert_eq!(fmu.get(&INDICATORS.collect::<Vec<_>>()), (OK, vec![1.0; n]));
    let fmu = Fmu::continuous_time_with(&nonlinear());
    let (status, z) = fmu.get(&INDICATORS.collect::<Vec<_>>());
    assert!(status == OK && z.iter().all(|z| (z - 1.0).abs() < 0.1), "{z:?}");
}

#[test]
fn model_exchange_states_restore_the_mode_with_them() {
    let a = api();
    let fmu = Fmu::continuous_time();
    let mut saved: FmuState = ptr::null_mut();
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!((a.get_fmu_state)(fmu.i, &mut saved), OK);
        assert_eq!((a.enter_event_mode)(fmu.i), OK);
        assert_eq!((a.set_fmu_state)(fmu.i, saved), OK);
        assert_eq!((a.free_fmu_state)(fmu.i, &mut saved), OK);
        // Back in Continuous-Time Mode: the states may be set again.
        let (_, x) = fmu.states(a.get_continuous_states);
        assert_eq!((a.set_continuous_states)(fmu.i, x.as_ptr(), x.len()), OK);
    }
}

/// Eight instances on eight threads give what one thread gives, run after run (no shared state).
#[test]
fn instances_on_threads_are_independent() {
    fn run(amplitude: f64) -> Vec<f64> {
        let fmu = Fmu::running();
        let ins = INPUTS.map(vr);
        let mut outputs = Vec::new();
        for k in 0..200 {
            let t = k as f64 * H;
            assert_eq!(fmu.set(&ins, &[amplitude * (7.0 * t).sin(), 0.0, amplitude, 0.0]), OK);
            assert_eq!(fmu.step(t, H).0, OK);
            outputs.extend(fmu.get(&OUTPUTS.map(vr)).1);
        }
        outputs
    }
    let amplitudes: Vec<f64> = (1..=8).map(|k| 0.002 * k as f64).collect();
    let sequential: Vec<Vec<f64>> = amplitudes.iter().map(|&a| run(a)).collect();
    let threads: Vec<_> = amplitudes.iter().map(|&a| std::thread::spawn(move || run(a))).collect();
    for (thread, expected) in threads.into_iter().zip(&sequential) {
        assert_eq!(&thread.join().unwrap(), expected);
    }
    assert_ne!(sequential[0], sequential[1]);
}

/// fmi3EnterInitializationMode refuses a tolerance that is no positive finite number, naming it
/// (it took NaN, −1 and inf without a word), and takes a sound one.
#[test]
fn a_tolerance_that_is_no_positive_finite_number_is_refused_naming_it() {
    for (tolerance, expected) in [(f64::NAN, ERROR), (-1.0, ERROR), (f64::INFINITY, ERROR), (1e-6, OK)] {
        let fmu = instantiate(GUID, false).unwrap_or_else(|log| panic!("refused: {log:?}"));
        // SAFETY: a live instance.
        unsafe { assert_eq!((api().enter_initialization_mode)(fmu.i, true, tolerance, 0.0, false, 0.0), expected) };
        let log = fmu.log();
        let named = log.iter().any(|r| {
            r.status == Status::Error
                && r.message.contains("fmi3EnterInitializationMode")
                && r.message.contains("tolerance")
        });
        assert_eq!(named, expected == ERROR, "{tolerance}: {log:?}");
    }
}
