//! Value references, arrays, values and steps: refused with a message naming function and variable, the old values kept.

use super::*;

/// The review's overflow: within range, tyre damping of 1000 N.s/m and an input derivative of
/// 1e308 m/s make the jerk infinite. Never with fmi2OK: an error naming the output.
#[test]
fn an_output_derivative_that_overflows_is_an_error_not_inf() {
    let api = api();
    let fmu = Fmu::new("overflow");
    assert_eq!(fmu.set_real(&[vr("Ctfl")], &[1000.0]), OK);
    fmu.initialize([0.0; 4]);
    let outputs = OUTPUTS.map(vr);
    let mut values = vec![0.0; outputs.len()];
    let orders = vec![1; outputs.len()];
    // SAFETY: arrays valid for their counts.
    unsafe {
        assert_eq!((api.set_real_input_derivatives)(fmu.c, &vr("q1"), 1, &1, &1e308), OK);
        let status = (api.get_real_output_derivatives)(
            fmu.c,
            outputs.as_ptr(),
            outputs.len(),
            orders.as_ptr(),
            values.as_mut_ptr(),
        );
        fmu.assert_refused(status, &["fmi2GetRealOutputDerivatives", "not a finite number"]);
        // A modest derivative after a reset: finite, fmi2OK.
        assert_eq!((api.reset)(fmu.c), OK);
    }
    assert_eq!(fmu.set_real(&[vr("Ctfl")], &[1000.0]), OK);
    fmu.initialize([0.0; 4]);
    // SAFETY: as above.
    unsafe {
        assert_eq!((api.set_real_input_derivatives)(fmu.c, &vr("q1"), 1, &1, &0.5), OK);
        let status = (api.get_real_output_derivatives)(
            fmu.c,
            outputs.as_ptr(),
            outputs.len(),
            orders.as_ptr(),
            values.as_mut_ptr(),
        );
        assert_eq!(status, OK);
    }
    assert!(values.iter().all(|v| v.is_finite()) && values.iter().any(|v| *v != 0.0), "{values:?}");
}

/// Every array argument of every function, NULL with a non-zero count: fmi2Error with a
/// message naming the function and the argument.
#[test]
fn null_arrays_with_a_nonzero_count_are_refused_naming_function_and_argument() {
    let fmu = Fmu::new("null arrays");
    let api = fmu.api;
    let vrs = [vr("q1"), vr("q2")];
    let mut reals = [0.0; 2];
    let mut ints = [0; 2];
    let orders = [1, 1];
    type Case<'a> = (&'a str, &'a str, Box<dyn Fn(Component) -> c_int + 'a>);
    // SAFETY (all closures): the non-NULL arrays hold at least the count passed.
    let cases: Vec<Case> = unsafe {
        let r = reals.as_mut_ptr();
        let i = ints.as_mut_ptr();
        let v = vrs.as_ptr();
        let o = orders.as_ptr();
        vec![
            ("fmi2GetReal", "vr[]", Box::new(move |c| (api.get_real)(c, ptr::null(), 2, r))),
            ("fmi2GetReal", "value[]", Box::new(move |c| (api.get_real)(c, v, 2, ptr::null_mut()))),
            ("fmi2SetReal", "vr[]", Box::new(move |c| (api.set_real)(c, ptr::null(), 2, r))),
            ("fmi2SetReal", "value[]", Box::new(move |c| (api.set_real)(c, v, 2, ptr::null()))),
            ("fmi2GetInteger", "vr[]", Box::new(move |c| (api.get_integer)(c, ptr::null(), 2, i))),
            ("fmi2GetInteger", "value[]", Box::new(move |c| (api.get_integer)(c, v, 2, ptr::null_mut()))),
            ("fmi2SetInteger", "vr[]", Box::new(move |c| (api.set_integer)(c, ptr::null(), 2, i))),
            ("fmi2SetInteger", "value[]", Box::new(move |c| (api.set_integer)(c, v, 2, ptr::null()))),
            ("fmi2GetBoolean", "value[]", Box::new(move |c| (api.get_boolean)(c, v, 2, ptr::null_mut()))),
            ("fmi2SetBoolean", "vr[]", Box::new(move |c| (api.set_boolean)(c, ptr::null(), 2, i))),
            ("fmi2GetString", "value[]", Box::new(move |c| (api.get_string)(c, v, 2, ptr::null_mut()))),
            ("fmi2SetString", "value[]", Box::new(move |c| (api.set_string)(c, v, 2, ptr::null()))),
            ("fmi2SetDebugLogging", "categories", Box::new(move |c| (api.set_debug_logging)(c, 1, 3, ptr::null()))),
            (
                "fmi2SetRealInputDerivatives",
                "order[]",
                Box::new(move |c| (api.set_real_input_derivatives)(c, v, 2, ptr::null(), r)),
            ),
            (
                "fmi2SetRealInputDerivatives",
                "value[]",
                Box::new(move |c| (api.set_real_input_derivatives)(c, v, 2, o, ptr::null())),
            ),
            (
                "fmi2GetRealOutputDerivatives",
                "value[]",
                Box::new(move |c| (api.get_real_output_derivatives)(c, v, 2, o, ptr::null_mut())),
            ),
            (
                "fmi2GetDirectionalDerivative",
                "vKnown_ref[]",
                Box::new(move |c| (api.get_directional_derivative)(c, v, 1, ptr::null(), 2, r, r)),
            ),
            (
                "fmi2GetDirectionalDerivative",
                "dvUnknown[]",
                Box::new(move |c| (api.get_directional_derivative)(c, v, 1, v, 1, r, ptr::null_mut())),
            ),
            (
                "fmi2DeSerializeFMUstate",
                "serializedState",
                Box::new(move |c| (api.deserialize_fmu_state)(c, ptr::null(), 100, &mut ptr::null_mut())),
            ),
            ("fmi2GetFMUstate", "FMUstate", Box::new(move |c| (api.get_fmu_state)(c, ptr::null_mut()))),
            ("fmi2GetStatus", "value", Box::new(move |c| (api.get_status)(c, 0, ptr::null_mut()))),
            ("fmi2GetRealStatus", "value", Box::new(move |c| (api.get_real_status)(c, 2, ptr::null_mut()))),
        ]
    };
    for (function, argument, call) in &cases {
        // SAFETY: a live component.
        unsafe { assert_eq!((api.reset)(fmu.c), OK) };
        fmu.initialize([0.0; 4]);
        fmu.clear_log();
        fmu.assert_refused(call(fmu.c), &[function, argument]);
    }
    // A NULL array with a zero count is no error.
    // SAFETY: nothing is read through NULL with a zero count.
    unsafe {
        assert_eq!((api.reset)(fmu.c), OK);
        fmu.initialize([0.0; 4]);
        assert_eq!((api.get_real)(fmu.c, ptr::null(), 0, ptr::null_mut()), OK);
        assert_eq!((api.set_real)(fmu.c, ptr::null(), 0, ptr::null()), OK);
        assert_eq!((api.set_debug_logging)(fmu.c, 1, 0, ptr::null()), OK);
    }
}

#[test]
fn unknown_value_references_are_refused_by_every_getter_and_setter_naming_the_reference() {
    let unknown = VARIABLES.len() as u32 + 77;
    for function in [
        "fmi2GetReal",
        "fmi2GetInteger",
        "fmi2GetBoolean",
        "fmi2GetString",
        "fmi2SetReal",
        "fmi2SetInteger",
        "fmi2SetBoolean",
        "fmi2SetString",
        "fmi2SetRealInputDerivatives",
        "fmi2GetRealOutputDerivatives",
        "fmi2GetDirectionalDerivative",
    ] {
        for bad in [unknown, u32::MAX] {
            let fmu = Fmu::new(function);
            fmu.initialize([0.0; 4]);
            let api = fmu.api;
            let vrs = [vr("q1"), bad];
            let mut reals = [0.0; 2];
            let mut ints = [0; 2];
            let mut strings = [ptr::null::<c_char>(); 2];
            let s = c"x".as_ptr();
            // SAFETY: arrays of two.
            let status = unsafe {
                match function {
                    "fmi2GetReal" => (api.get_real)(fmu.c, vrs.as_ptr(), 2, reals.as_mut_ptr()),
                    "fmi2GetInteger" => (api.get_integer)(fmu.c, [bad].as_ptr(), 1, ints.as_mut_ptr()),
                    "fmi2GetBoolean" => (api.get_boolean)(fmu.c, [bad].as_ptr(), 1, ints.as_mut_ptr()),
                    "fmi2GetString" => (api.get_string)(fmu.c, [bad].as_ptr(), 1, strings.as_mut_ptr()),
                    "fmi2SetReal" => (api.set_real)(fmu.c, vrs.as_ptr(), 2, reals.as_ptr()),
                    "fmi2SetInteger" => (api.set_integer)(fmu.c, [bad].as_ptr(), 1, ints.as_ptr()),
                    "fmi2SetBoolean" => (api.set_boolean)(fmu.c, [bad].as_ptr(), 1, ints.as_ptr()),
                    "fmi2SetString" => (api.set_string)(fmu.c, [bad].as_ptr(), 1, [s].as_ptr()),
                    "fmi2SetRealInputDerivatives" => {
                        (api.set_real_input_derivatives)(fmu.c, vrs.as_ptr(), 2, [1, 1].as_ptr(), reals.as_ptr())
                    }
                    "fmi2GetRealOutputDerivatives" => {
                        (api.get_real_output_derivatives)(fmu.c, [bad].as_ptr(), 1, [1].as_ptr(), reals.as_mut_ptr())
                    }
                    _ => (api.get_directional_derivative)(
                        fmu.c,
                        [bad].as_ptr(),
                        1,
                        [vr("q1")].as_ptr(),
                        1,
                        reals.as_ptr(),
                        reals.as_mut_ptr(),
                    ),
                }
            };
            fmu.assert_refused(status, &[function, &bad.to_string()]);
            // The good reference of the same call was not applied (all or nothing).
            assert_eq!(fmu.reals(&[vr("q1")]), [0.0], "{function}");
        }
    }
}

#[test]
fn a_value_reference_of_another_type_is_refused_naming_the_variable() {
    let fmu = Fmu::new("types");
    fmu.initialize([0.0; 4]);
    let api = fmu.api;
    let (rf, suspension) = (vr("RF"), vr("rearSuspension"));
    let mut int = [0];
    let mut real = [0.0];
    let mut string = [ptr::null::<c_char>()];
    // SAFETY: arrays of one.
    unsafe {
        fmu.assert_refused((api.get_integer)(fmu.c, &rf, 1, int.as_mut_ptr()), &["fmi2GetInteger", "RF", "Real"]);
        fmu.assert_refused(
            (api.get_real)(fmu.c, &suspension, 1, real.as_mut_ptr()),
            &["fmi2GetReal", "rearSuspension"],
        );
        fmu.assert_refused((api.get_boolean)(fmu.c, &rf, 1, int.as_mut_ptr()), &["fmi2GetBoolean", "RF"]);
        fmu.assert_refused((api.get_string)(fmu.c, &rf, 1, string.as_mut_ptr()), &["fmi2GetString", "RF"]);
        assert_eq!((api.reset)(fmu.c), OK);
        fmu.assert_refused((api.set_real)(fmu.c, &suspension, 1, [2.0].as_ptr()), &["fmi2SetReal", "rearSuspension"]);
        assert_eq!((api.reset)(fmu.c), OK);
        fmu.assert_refused((api.set_integer)(fmu.c, &rf, 1, [7].as_ptr()), &["fmi2SetInteger", "RF"]);
        // Read back (getters work after an error): nothing changed.
        assert_eq!(fmu.reals(&[rf]), [0.5e6]);
        assert_eq!(fmu.get_integer(&[suspension]), (OK, vec![1]));
        assert_eq!((api.reset)(fmu.c), OK);
        fmu.assert_refused((api.set_boolean)(fmu.c, &rf, 1, [1].as_ptr()), &["fmi2SetBoolean", "RF"]);
        assert_eq!((api.reset)(fmu.c), OK);
        fmu.assert_refused((api.set_string)(fmu.c, &rf, 1, [c"1".as_ptr()].as_ptr()), &["fmi2SetString", "RF"]);
    }
}

/// NaN and ±inf for every input and Real parameter, before and during the run (tunable and
/// inputs): refused naming the variable; reading it back after the error gives the old value.
#[test]
fn non_finite_inputs_and_parameters_are_refused_and_the_old_value_stays() {
    let settable: Vec<_> = VARIABLES.iter().filter(|v| v.value_type == ValueType::Real && v.is_settable()).collect();
    assert!(settable.len() > 50);
    let fmu = Fmu::new("non-finite");
    for v in &settable {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for running in [false, true] {
                if running && !v.is_settable_while_running() {
                    continue;
                }
                // SAFETY: a live component.
                unsafe { assert_eq!((fmu.api.reset)(fmu.c), OK) };
                if running {
                    fmu.initialize([0.0; 4]);
                }
                let before = v.start.unwrap_or(0.0);
                fmu.clear_log();
                fmu.assert_refused(fmu.set_real(&[v.vr], &[bad]), &["fmi2SetReal", v.name]);
                assert_eq!(fmu.reals(&[v.vr]), [before], "{} after refusing {bad}", v.name);
            }
        }
    }
}

/// Every Real parameter just outside either end of its range, and the enumerations: refused
/// naming the parameter and both ends of the range; the old value stays.
#[test]
fn out_of_range_parameters_are_refused_naming_parameter_and_range() {
    let fmu = Fmu::new("range");
    let mut cases = 0;
    for v in real_parameters() {
        let (min, max) = (v.min.expect("every parameter has a min"), v.max.expect("and a max"));
        let outside = [min - 1e-6 * min.abs().max(1.0), max + 1e-6 * max.abs().max(1.0), -1e300, 1e300];
        for bad in outside.into_iter().filter(|&x| x < min || x > max) {
            // SAFETY: a live component.
            unsafe { assert_eq!((fmu.api.reset)(fmu.c), OK) };
            fmu.clear_log();
            let status = fmu.set_real(&[v.vr], &[bad]);
            let log = fmu.log();
            fmu.assert_refused(status, &["fmi2SetReal", v.name]);
            let message = &log.iter().find(|r| r.status == Status::Error).unwrap().message;
            assert!(
                mentions_number(message, min) && mentions_number(message, max),
                "{}: no range in {message:?}",
                v.name
            );
            assert_eq!(fmu.reals(&[v.vr]), [v.start.unwrap()], "{}", v.name);
            cases += 1;
        }
    }
    let enumerations = [
        ("rearSuspension", [0, 3, -1, i32::MAX], "(air = 1, leaf = 2)"),
        ("integrator", [0, 4, i32::MIN, 100], "(exact = 1, rk4 = 2, adaptive = 3)"),
        ("modelType", [0, 3, -1, i32::MAX], "(linear = 1, nonlinear = 2)"),
    ];
    for (name, values, items) in enumerations {
        for bad in values {
            // SAFETY: a live component.
            unsafe { assert_eq!((fmu.api.reset)(fmu.c), OK) };
            fmu.clear_log();
            fmu.assert_refused(fmu.set_integer(&[vr(name)], &[bad]), &["fmi2SetInteger", name, items]);
            assert_eq!(fmu.get_integer(&[vr(name)]), (OK, vec![1]));
            cases += 1;
        }
    }
    assert!(cases > 150, "{cases}");
    // During the run: RF (the tunable parameter) out of range is refused and RF stays.
    // SAFETY: a live component.
    unsafe { assert_eq!((fmu.api.reset)(fmu.c), OK) };
    fmu.initialize([0.0; 4]);
    assert_eq!(fmu.set_real(&[vr("RF")], &[2e6]), OK);
    fmu.assert_refused(fmu.set_real(&[vr("RF")], &[1e10]), &["RF", "1000000000"]);
    assert_eq!(fmu.reals(&[vr("RF")]), [2e6]);
}

/// fmi2DoStep with zero, negative, NaN, infinite steps and times off the current one: refused
/// naming the argument; the state did not move (the outputs read back are the old ones).
#[test]
fn bad_step_sizes_and_times_are_refused_and_the_state_does_not_move() {
    let cases: [(f64, f64, &str); 11] = [
        (2.0 * H, 0.0, "communicationStepSize"),
        (2.0 * H, -0.0, "communicationStepSize"),
        (2.0 * H, -H, "communicationStepSize"),
        (2.0 * H, f64::NAN, "communicationStepSize"),
        (2.0 * H, f64::INFINITY, "communicationStepSize"),
        (2.0 * H, f64::NEG_INFINITY, "communicationStepSize"),
        (2.0 * H, -f64::MIN_POSITIVE, "communicationStepSize"),
        (3.0 * H, H, "currentCommunicationPoint"),
        (H, H, "currentCommunicationPoint"),
        (f64::NAN, H, "currentCommunicationPoint"),
        (f64::INFINITY, H, "currentCommunicationPoint"),
    ];
    for (t, h, argument) in cases {
        let fmu = Fmu::new("steps");
        fmu.initialize([0.0; 4]);
        for k in 0..2 {
            assert_eq!(fmu.set_real(&INPUTS.map(vr), &road(k as f64 * H)), OK);
            assert_eq!(fmu.do_step(k as f64 * H, H), OK);
        }
        let before = fmu.reals(&observed());
        fmu.assert_refused(fmu.do_step(t, h), &["fmi2DoStep", argument]);
        assert_eq!(fmu.reals(&observed()), before, "({t}, {h}) moved the state");
        // Getters work, stepping does not until fmi2Reset.
        assert_eq!(fmu.do_step(2.0 * H, H), ERROR);
        // SAFETY: a live component.
        unsafe { assert_eq!((fmu.api.reset)(fmu.c), OK) };
        fmu.initialize([0.0; 4]);
        assert_eq!(fmu.do_step(0.0, H), OK);
    }
}

/// The orifice openings are inputs of [0, 1]: outside it (before and during the run) refused
/// naming the valve and its range, and the opening stays; a blob with an opening of 1.5 too.
#[test]
fn valve_openings_outside_zero_to_one_are_refused() {
    let fmu = Fmu::new("valves");
    for running in [false, true] {
        for (name, bad) in [("valve_rl", 1.5), ("valve_rr", -0.01), ("valve_rl", 1e300)] {
            // SAFETY: a live component.
            unsafe { assert_eq!((fmu.api.reset)(fmu.c), OK) };
            if running {
                fmu.initialize([0.0; 4]);
                assert_eq!(fmu.set_real(&[vr(name)], &[0.25]), OK);
            } else {
                // SAFETY: a live component, just reset.
                unsafe {
                    assert_eq!((fmu.api.setup_experiment)(fmu.c, 0, 0.0, 0.0, 0, 0.0), OK);
                    assert_eq!((fmu.api.enter_initialization_mode)(fmu.c), OK);
                }
            }
            let before = fmu.reals(&[vr(name)]);
            fmu.clear_log();
            fmu.assert_refused(fmu.set_real(&[vr(name)], &[bad]), &["fmi2SetReal", name, "[0, 1]"]);
            assert_eq!(fmu.reals(&[vr(name)]), before, "{name} after refusing {bad}");
        }
    }
    let bytes = running_blob(1);
    let mut blob = Blob::parse(&bytes);
    let at = layout(&blob.payload).valves;
    blob.payload[at..at + 8].copy_from_slice(&1.5f64.to_le_bytes());
    let fmu = Fmu::new("hostile valve");
    assert_ne!(fmu.restore(&blob.build()), OK, "a serialized opening of 1.5 was accepted");
}

/// The hostile pass's finding: fmi2SetupExperiment took a tolerance of NaN, −1 or inf without a
/// word. The model keeps its own accuracy parameters, but a tolerance that is no positive finite
/// number is the host's mistake: refused naming it, and after a reset a sound one is taken.
#[test]
fn a_tolerance_that_is_no_positive_finite_number_is_refused_naming_it() {
    let fmu = Fmu::new("tolerance");
    for bad in [f64::NAN, -1.0, 0.0, f64::INFINITY] {
        // SAFETY: a live component; plain values.
        unsafe {
            assert_eq!((fmu.api.reset)(fmu.c), OK);
            fmu.clear_log();
            let status = (fmu.api.setup_experiment)(fmu.c, 1, bad, 0.0, 0, 0.0);
            fmu.assert_refused(status, &["fmi2SetupExperiment", "tolerance", &format!("{bad}")]);
        }
    }
    // SAFETY: as above.
    unsafe {
        assert_eq!((fmu.api.reset)(fmu.c), OK);
        assert_eq!((fmu.api.setup_experiment)(fmu.c, 1, 1e-6, 0.0, 0, 0.0), OK, "{:#?}", fmu.log());
    }
}
