//! Log messages verbatim through printf-like loggers, and what works after an error.

use super::*;

/// `%s%n` in the instance name, in a GUID, in a log category: every message reaches the
/// logger as a format with each `%` doubled (so printf prints it verbatim and reads no
/// argument), and the instance name is passed as it is.
#[test]
fn printf_directives_in_names_and_messages_reach_the_logger_verbatim() {
    let name = "%s%n%x%%%d";
    let fmu = Fmu::new(name);
    let api = fmu.api;
    let category = CString::new("%s%n-category").unwrap();
    // SAFETY: one category string that lives through the call.
    let status = unsafe { (api.set_debug_logging)(fmu.c, 1, 1, [category.as_ptr()].as_ptr()) };
    assert_eq!(status, WARNING);
    assert_eq!(fmu.do_step(0.0, H), ERROR);
    // An unknown reference's message, and a range message.
    let _ = fmu.set_real(&[9999], &[1.0]);
    let log = fmu.log();
    assert!(log.iter().any(|r| r.message.contains("%s%n-category")), "{log:#?}");
    for r in &log {
        assert_eq!(r.instance_name, name);
        let mut chars = r.format.chars();
        while let Some(c) = chars.next() {
            if c == '%' {
                assert_eq!(chars.next(), Some('%'), "an undoubled % in {:?}", r.format);
            }
        }
    }
    // A GUID with directives: refused, quoted verbatim.
    let log: Box<Log> = Box::default();
    let callbacks = Callbacks {
        logger: Some(log::record),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: log.environment(),
    };
    let guid = c"{%s%n%s%n}";
    // SAFETY: valid strings and callbacks.
    let c = unsafe { (api.instantiate)(c"%n".as_ptr(), 1, guid.as_ptr(), ptr::null(), &callbacks, 0, 1) };
    assert!(c.is_null());
    let log = log.records();
    assert!(log.iter().any(|r| r.message.contains("{%s%n%s%n}") && r.format.contains("{%%s%%n%%s%%n}")), "{log:#?}");
}

/// After an fmi2Error only the getters, fmi2Reset, fmi2FreeInstance and the FMU-state
/// functions work; every other call is refused (and says so), the getters give the values
/// from before the error, and fmi2Reset makes a working instance again.
#[test]
fn after_an_error_only_getters_reset_and_states_work() {
    let fmu = Fmu::new("after error");
    fmu.initialize(road(0.0));
    for k in 0..4 {
        assert_eq!(fmu.set_real(&INPUTS.map(vr), &road(k as f64 * H)), OK);
        assert_eq!(fmu.do_step(k as f64 * H, H), OK);
    }
    let before = fmu.reals(&observed());
    fmu.assert_refused(fmu.set_real(&[vr("q1")], &[f64::NAN]), &["q1"]);
    let api = fmu.api;
    // In the error state, every function but fmi2Reset, one after the other.
    let allowed = [
        "fmi2SetDebugLogging",
        "fmi2GetReal",
        "fmi2GetInteger",
        "fmi2GetBoolean",
        "fmi2GetString",
        "fmi2GetFMUstate",
        "fmi2SetFMUstate",
        "fmi2SerializedFMUstateSize",
        "fmi2SerializeFMUstate",
        "fmi2FreeFMUstate",
        "fmi2DeSerializeFMUstate",
        "fmi2GetRealOutputDerivatives",
        "fmi2GetDirectionalDerivative",
    ];
    let statuses = call_everything(api, fmu.c, &["fmi2Reset"]);
    assert_eq!(statuses.len(), 29);
    for (name, status) in statuses {
        if allowed.contains(&name) {
            assert_eq!(status, OK, "{name} refused after an error: {:#?}", fmu.log());
        } else {
            assert_eq!(status, ERROR, "{name} accepted after an error");
        }
    }
    assert_eq!(fmu.reals(&observed()), before, "the calls after the error changed what the getters read");
    let fmu = Fmu::new("after error");
    fmu.initialize(road(0.0));
    for k in 0..4 {
        assert_eq!(fmu.set_real(&INPUTS.map(vr), &road(k as f64 * H)), OK);
        assert_eq!(fmu.do_step(k as f64 * H, H), OK);
    }
    assert_eq!(fmu.reals(&observed()), before, "the same run is not the same");
    assert_eq!(fmu.do_step(4.0 * H, -1.0), ERROR);
    for _ in 0..3 {
        assert_eq!(fmu.do_step(4.0 * H, H), ERROR);
        assert_eq!(fmu.set_real(&[vr("q1")], &[0.0]), ERROR);
        assert_eq!(fmu.call(api.terminate), ERROR);
        assert_eq!(fmu.call(api.enter_initialization_mode), ERROR);
        assert_eq!(fmu.reals(&observed()), before, "a refused call changed what the getters read");
    }
    assert_eq!(fmu.call(api.reset), OK);
    fmu.initialize(road(0.0));
    assert_eq!(fmu.do_step(0.0, H), OK);
}

/// A call that sets several values is all or nothing (K6b): when one is refused, none is applied.
#[test]
fn a_refused_tunable_value_leaves_the_other_values_of_the_call_unapplied() {
    let fmu = Fmu::new("all or nothing");
    assert_eq!(fmu.set_integer(&[vr("integrator")], &[2]), OK);
    fmu.initialize([0.0; 4]);
    // RF = 1e4 is inside its range, but rk4 cannot run it at rk4_step = 2.5 ms: refused
    // during the run (by the stability check), after q1 of the same call was applied.
    let status = fmu.set_real(&[vr("q1"), vr("RF")], &[0.02, 1e4]);
    fmu.assert_refused(status, &["rk4_step"]);
    assert_eq!(fmu.reals(&[vr("RF")]), [0.5e6]);
    assert_eq!(fmu.reals(&[vr("q1")]), [0.0], "q1 was applied by a refused fmi2SetReal");
}
