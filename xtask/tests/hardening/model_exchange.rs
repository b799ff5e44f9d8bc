//! Model Exchange's functions against hostile use: NULL and foreign components and arrays,
//! wrong sizes, NaN states and times, calls in the wrong mode or of the other interface, and
//! the FMU state of one interface handed to the other.

use super::*;
use xtask::host::raw::{EventInfo, ModelExchangeApi};

/// The numbers of continuous states and event indicators the modelDescription declares.
const NX: usize = vehicle_cargo::package::STATES.len();
const NZ: usize = vehicle_cargo::package::EVENT_INDICATORS;
const DISCARD: std::ffi::c_int = 2;

/// The library's Model Exchange table, resolved once from a handle that stays open.
fn me() -> ModelExchangeApi {
    static ME: OnceLock<ModelExchangeApi> = OnceLock::new();
    // SAFETY: a live handle, never closed.
    *ME.get_or_init(|| unsafe { raw::model_exchange(load(common::cdylib()).0) }.expect("VehicleCargo exports ME"))
}

/// Every ME function on component `c` with sane arguments: (symbol, status).
fn call_every_me_function(me: &ModelExchangeApi, c: Component) -> Vec<(&'static str, c_int)> {
    let (mut x, mut info, mut flag) = ([0.0; NX], EventInfo::default(), 0);
    let mut flag2 = 0;
    // SAFETY: arrays of NX values and valid out-pointers; `c` is checked by the FMU.
    unsafe {
        vec![
            ("fmi2EnterEventMode", (me.enter_event_mode)(c)),
            ("fmi2NewDiscreteStates", (me.new_discrete_states)(c, &mut info)),
            ("fmi2EnterContinuousTimeMode", (me.enter_continuous_time_mode)(c)),
            ("fmi2CompletedIntegratorStep", (me.completed_integrator_step)(c, 1, &mut flag, &mut flag2)),
            ("fmi2SetTime", (me.set_time)(c, 0.0)),
            ("fmi2SetContinuousStates", (me.set_continuous_states)(c, x.as_ptr(), NX)),
            ("fmi2GetDerivatives", (me.get_derivatives)(c, x.as_mut_ptr(), NX)),
            ("fmi2GetEventIndicators", (me.get_event_indicators)(c, x.as_mut_ptr(), NZ)),
            ("fmi2GetContinuousStates", (me.get_continuous_states)(c, x.as_mut_ptr(), NX)),
            ("fmi2GetNominalsOfContinuousStates", (me.get_nominals_of_continuous_states)(c, x.as_mut_ptr(), NX)),
        ]
    }
}

/// Instantiated → initialization → event mode → continuous-time mode, road level.
fn running(me: &ModelExchangeApi, name: &str) -> Fmu {
    let fmu = Fmu::model_exchange(name);
    assert_eq!(fmu.exit_initialization(), OK, "{:#?}", fmu.log());
    let mut info = EventInfo::default();
    // SAFETY: a live component and a valid fmi2EventInfo.
    unsafe {
        assert_eq!((me.new_discrete_states)(fmu.c, &mut info), OK);
        assert_eq!((me.enter_continuous_time_mode)(fmu.c), OK);
    }
    assert_eq!(info, EventInfo::default(), "no event asks for anything");
    fmu
}

fn states(me: &ModelExchangeApi, fmu: &Fmu) -> Vec<f64> {
    let mut x = vec![f64::NAN; NX];
    // SAFETY: room for NX values.
    assert_eq!(unsafe { (me.get_continuous_states)(fmu.c, x.as_mut_ptr(), NX) }, OK, "{:#?}", fmu.log());
    x
}

#[test]
fn null_and_foreign_components_are_refused_by_every_me_function() {
    let me = me();
    let mut block = vec![0u64; 4096];
    for c in [ptr::null_mut(), block.as_mut_ptr().cast()] {
        for (name, status) in call_every_me_function(&me, c) {
            assert_eq!(status, ERROR, "{name}({c:?})");
        }
    }
    assert!(block.iter().all(|&w| w == 0), "a foreign block was written to");
}

#[test]
fn null_arrays_and_out_pointers_are_refused_with_a_message() {
    let me = me();
    let fmu = running(&me, "null arrays");
    let mut flag = 0;
    // SAFETY: NULL where the FMU must check; every other pointer valid.
    unsafe {
        fmu.assert_refused((me.get_continuous_states)(fmu.c, ptr::null_mut(), NX), &["x[]", "NULL"]);
        let fmu = running(&me, "derivatives");
        fmu.assert_refused((me.get_derivatives)(fmu.c, ptr::null_mut(), NX), &["derivatives[]", "NULL"]);
        let fmu = running(&me, "nominals");
        fmu.assert_refused((me.get_nominals_of_continuous_states)(fmu.c, ptr::null_mut(), NX), &["x_nominal[]"]);
        let fmu = running(&me, "set");
        fmu.assert_refused((me.set_continuous_states)(fmu.c, ptr::null(), NX), &["x[]", "NULL"]);
        let fmu = running(&me, "indicators");
        fmu.assert_refused((me.get_event_indicators)(fmu.c, ptr::null_mut(), NZ), &["eventIndicators[]", "NULL"]);
        let fmu = running(&me, "step");
        fmu.assert_refused((me.completed_integrator_step)(fmu.c, 1, ptr::null_mut(), &mut flag), &["NULL"]);
        let fmu = Fmu::model_exchange("info");
        assert_eq!(fmu.exit_initialization(), OK);
        fmu.assert_refused((me.new_discrete_states)(fmu.c, ptr::null_mut()), &["fmi2EventInfo is NULL"]);
    }
}

#[test]
fn arrays_of_the_wrong_size_are_refused_naming_both_sizes() {
    let me = me();
    for n in [0, NX - 1, NX + 1] {
        let fmu = running(&me, "sizes");
        let mut x = vec![0.0; NX + 1];
        // SAFETY: room for NX + 1 ≥ n values.
        unsafe {
            fmu.assert_refused((me.get_derivatives)(fmu.c, x.as_mut_ptr(), n), &[&n.to_string(), &NX.to_string()]);
        }
        let fmu = running(&me, "set sizes");
        // SAFETY: as above.
        unsafe {
            fmu.assert_refused((me.set_continuous_states)(fmu.c, x.as_ptr(), n), &[&format!("{n} elements")]);
        }
    }
    for n in [0, NZ - 1, NZ + 1] {
        let fmu = running(&me, "indicators");
        let mut z = [0.0; NZ + 1];
        // SAFETY: room for NZ + 1 ≥ n values.
        unsafe {
            fmu.assert_refused(
                (me.get_event_indicators)(fmu.c, z.as_mut_ptr(), n),
                &[&format!("{n} elements"), &format!("{NZ} event indicators")],
            )
        };
    }
}

/// Non-finite states are errors of the host; an absurd finite one is outside the model's domain
/// (Discard: the instance goes on). Neither changes anything.
#[test]
fn non_finite_states_and_times_are_refused_and_change_nothing() {
    let me = me();
    for (bad, expected) in [(f64::NAN, ERROR), (f64::INFINITY, ERROR), (1e300, DISCARD)] {
        let fmu = running(&me, "NaN state");
        let before = states(&me, &fmu);
        let mut x = before.clone();
        x[5] = bad;
        // SAFETY: NX values.
        let status = unsafe { (me.set_continuous_states)(fmu.c, x.as_ptr(), NX) };
        assert_eq!(status, expected, "state {bad}");
        assert_eq!(states(&me, &fmu), before, "a refused state changed the model");
    }
    let fmu = running(&me, "NaN time");
    // SAFETY: a live component.
    fmu.assert_refused(unsafe { (me.set_time)(fmu.c, f64::NAN) }, &["time", "not finite"]);
}

#[test]
fn calls_in_the_wrong_mode_or_of_the_other_interface_are_errors() {
    let me = me();
    let mut x = [0.0; NX];
    // Instantiated: no derivatives, no states to set, no time.
    let fmu = Fmu::model_exchange("phases");
    // SAFETY: live components and arrays of NX values throughout.
    unsafe {
        fmu.assert_refused((me.get_derivatives)(fmu.c, x.as_mut_ptr(), NX), &["illegal call sequence", "Instantiated"]);
        let fmu = Fmu::model_exchange("nominals before initialization");
        assert_eq!((me.get_nominals_of_continuous_states)(fmu.c, x.as_mut_ptr(), NX), OK);
        assert!(x.iter().all(|&n| n > 0.0), "{x:?}");
        // Event mode: states cannot be set; continuous-time mode: valves cannot.
        let fmu = Fmu::model_exchange("event mode");
        assert_eq!(fmu.exit_initialization(), OK);
        fmu.assert_refused((me.set_continuous_states)(fmu.c, x.as_ptr(), NX), &["EventMode"]);
        let fmu = running(&me, "valve in continuous time");
        fmu.assert_refused(fmu.set_real(&[vr("valve_rl")], &[0.0]), &["valve_rl", "event mode"]);
        let fmu = running(&me, "parameter in continuous time");
        fmu.assert_refused(fmu.set_real(&[vr("RF")], &[1e6]), &["RF", "continuous-time mode"]);
        let fmu = running(&me, "road in continuous time");
        assert_eq!(fmu.set_real(&[vr("q1"), vr("q1_vel")], &[0.01, 0.1]), OK);
        // Co-Simulation's functions on a Model Exchange instance, and the reverse.
        let fmu = running(&me, "do step");
        fmu.assert_refused(fmu.do_step(0.0, H), &["not a function of ModelExchange"]);
        let cs = Fmu::new("cs");
        assert_eq!(cs.exit_initialization(), OK);
        cs.assert_refused((me.set_time)(cs.c, 0.0), &["not a function of CoSimulation"]);
        cs.assert_refused((me.get_derivatives)(cs.c, x.as_mut_ptr(), NX), &["not a function of CoSimulation"]);
    }
}

#[test]
fn after_an_error_getters_work_and_reset_starts_over() {
    let me = me();
    let fmu = running(&me, "error");
    let x = states(&me, &fmu);
    let bad = vec![f64::NAN; NX];
    // SAFETY: NX values.
    assert_eq!(unsafe { (me.set_continuous_states)(fmu.c, bad.as_ptr(), NX) }, ERROR);
    assert_eq!(states(&me, &fmu), x, "the states are readable in the error state");
    let mut dx = [0.0; NX];
    // SAFETY: room for NX values.
    unsafe {
        assert_eq!((me.get_derivatives)(fmu.c, dx.as_mut_ptr(), NX), OK);
        assert_eq!((me.enter_continuous_time_mode)(fmu.c), ERROR, "left the error state");
    }
    assert_eq!(fmu.call(fmu.api.reset), OK);
    assert_eq!(fmu.exit_initialization(), OK, "{:#?}", fmu.log());
}

/// FMU states of ME keep the mode and the states; serialized ones continue in another instance;
/// one interface's state is refused by the other.
#[test]
fn fmu_states_keep_the_mode_and_states_and_stay_with_their_interface() {
    let me = me();
    let fmu = running(&me, "saved");
    let blob = fmu.serialize();
    let x = states(&me, &fmu);
    let moved: Vec<f64> = x.iter().map(|v| v * 1.01 + 1e-3).collect();
    // SAFETY: NX values.
    assert_eq!(unsafe { (me.set_continuous_states)(fmu.c, moved.as_ptr(), NX) }, OK);
    assert_ne!(states(&me, &fmu), x);
    assert_eq!(fmu.restore(&blob), OK, "{:#?}", fmu.log());
    assert_eq!(states(&me, &fmu), x);
    // Still in continuous-time mode: states can be set.
    // SAFETY: NX values.
    assert_eq!(unsafe { (me.set_continuous_states)(fmu.c, x.as_ptr(), NX) }, OK, "{:#?}", fmu.log());
    let other = Fmu::model_exchange("restored");
    assert_eq!(other.restore(&blob), OK, "{:#?}", other.log());
    assert_eq!(states(&me, &other), x);
    let cs = Fmu::new("cs");
    let mut state: State = ptr::null_mut();
    // SAFETY: a buffer of the length given; a NULL state to fill.
    unsafe {
        assert_eq!((cs.api.deserialize_fmu_state)(cs.c, blob.as_ptr().cast(), blob.len(), &mut state), OK);
        cs.assert_refused((cs.api.set_fmu_state)(cs.c, state), &["ModelExchange"]);
        assert_eq!((cs.api.free_fmu_state)(cs.c, &mut state), OK);
    }
}
