//! FMI 2.0's unsafe C boundary: its C types turned into the core's safe calls, on the core's
//! pointer, array and handle helpers ([`fmi_core::ffi`], which also catches every panic and
//! serves the FMU-state functions). [`export_fmi2!`](crate::export_fmi2) instantiates these for
//! one model as the 34 `fmi2*` symbols of Co-Simulation, and the 10 of Model Exchange
//! ([`model_exchange`]) when the model offers it. Safety contract of every `unsafe fn` here:
//! arrays and strings are valid for the counts given, as the standard says.
#![allow(clippy::missing_safety_doc)]

use super::instance::Instance;
use super::logger::{emit, log};
use super::types::*;
use fmi_core::ffi::{array, array_mut, check_token, text, with};
use fmi_core::logger::to_c_string;
use fmi_core::{Call, Interface, Model, ValueType};
use std::ffi::{c_int, CStr};
use std::ptr;

pub mod model_exchange;

pub const TYPES_PLATFORM: &CStr = c"default";
pub const VERSION: &CStr = c"2.0";

pub unsafe fn instantiate<M: Model>(
    name: FmiString,
    fmu_type: c_int,
    guid: FmiString,
    callbacks: *const CallbackFunctions,
    logging_on: Boolean,
) -> Component {
    let Some(callbacks) = callbacks.as_ref() else { return ptr::null_mut() };
    let Some(logger) = callbacks.logger else { return ptr::null_mut() };
    let name_text = text(name).unwrap_or("");
    let refuse = |message: &str| -> Component {
        let message = format!("fmi2Instantiate: {message}");
        let env = callbacks.component_environment;
        emit(logger, env, &to_c_string(name_text), Status::Error, "logStatusError", &message);
        ptr::null_mut()
    };
    if name.is_null() {
        return refuse("instanceName is NULL");
    }
    let interface = match fmu_type {
        CO_SIMULATION => Interface::CoSimulation,
        MODEL_EXCHANGE if M::MODEL_EXCHANGE => Interface::ModelExchange,
        _ if M::MODEL_EXCHANGE => {
            return refuse(&format!("fmuType {fmu_type} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"))
        }
        _ => {
            return refuse(&format!(
                "fmuType {fmu_type} is not supported: this FMU is Co-Simulation only (fmi2CoSimulation = 1)"
            ))
        }
    };
    if let Err(e) = check_token::<M>(text(guid), "GUID") {
        return refuse(&e);
    }
    let log = log(callbacks, logger, name_text, logging_on != FMI_FALSE);
    fmi_core::ffi::instantiate::<Instance<M>>(log, interface).unwrap_or_else(refuse)
}

pub unsafe fn set_debug_logging<M: Model>(c: Component, on: Boolean, n: usize, categories: *const FmiString) -> Status {
    with::<Instance<M>>(c, "fmi2SetDebugLogging", |i| {
        let names: Result<Vec<&str>, String> = array(categories, n, "categories").and_then(|cats| {
            cats.iter().map(|&s| text(s).ok_or_else(|| "a category name is NULL or not UTF-8".to_string())).collect()
        });
        match names {
            Ok(names) => i.set_debug_logging(on != FMI_FALSE, &names),
            Err(e) => i.fail(&e),
        }
    })
}

pub unsafe fn setup_experiment<M: Model>(
    c: Component,
    tolerance_defined: Boolean,
    tolerance: Real,
    start: Real,
    stop_defined: Boolean,
    stop: Real,
) -> Status {
    with::<Instance<M>>(c, "fmi2SetupExperiment", |i| {
        let tolerance = (tolerance_defined != FMI_FALSE).then_some(tolerance);
        i.setup_experiment(tolerance, start, (stop_defined != FMI_FALSE).then_some(stop))
    })
}

pub unsafe fn simple<M: Model>(c: Component, function: &'static str, f: fn(&mut Instance<M>) -> Status) -> Status {
    with::<Instance<M>>(c, function, f)
}

/// The shared shape of fmi2Get*/fmi2Set*: check both arrays, then call `f` with slices.
unsafe fn values<M: Model, V, P>(
    c: Component,
    function: &'static str,
    vr: *const ValueReference,
    n: usize,
    value: P,
    to_slice: unsafe fn(P, usize, &str) -> Result<V, String>,
    f: impl FnOnce(&mut Instance<M>, &[u32], V) -> Status,
) -> Status {
    with::<Instance<M>>(c, function, |i| match (array(vr, n, "vr[]"), to_slice(value, n, "value[]")) {
        (Ok(vrs), Ok(values)) => f(i, vrs, values),
        (Err(e), _) | (_, Err(e)) => i.fail(&e),
    })
}

pub unsafe fn get_real<M: Model>(c: Component, vr: *const ValueReference, n: usize, value: *mut Real) -> Status {
    values::<M, _, _>(c, "fmi2GetReal", vr, n, value, array_mut::<Real>, |i, vrs, v| i.get_real(vrs, v))
}

pub unsafe fn get_integer<M: Model>(c: Component, vr: *const ValueReference, n: usize, value: *mut Integer) -> Status {
    values::<M, _, _>(c, "fmi2GetInteger", vr, n, value, array_mut::<Integer>, |i, vrs, v| i.get_integer(vrs, v))
}

/// fmi2GetBoolean and fmi2GetString: the model has none, so any value reference is refused.
pub unsafe fn get_none<M: Model, T>(
    c: Component,
    function: &'static str,
    ty: ValueType,
    vr: *const ValueReference,
    n: usize,
    value: *mut T,
) -> Status {
    values::<M, _, _>(c, function, vr, n, value, array_mut::<T>, |i, vrs, _| i.no_variables(Call::Get, vrs, ty))
}

pub unsafe fn set_real<M: Model>(c: Component, vr: *const ValueReference, n: usize, value: *const Real) -> Status {
    values::<M, _, _>(c, "fmi2SetReal", vr, n, value, array::<Real>, |i, vrs, v| i.set_real(vrs, v))
}

pub unsafe fn set_integer<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    value: *const Integer,
) -> Status {
    values::<M, _, _>(c, "fmi2SetInteger", vr, n, value, array::<Integer>, |i, vrs, v| i.set_integer(vrs, v))
}

pub unsafe fn set_none<M: Model, T>(
    c: Component,
    function: &'static str,
    ty: ValueType,
    vr: *const ValueReference,
    n: usize,
    value: *const T,
) -> Status {
    values::<M, _, _>(c, function, vr, n, value, array::<T>, |i, vrs, _| i.no_variables(Call::Set, vrs, ty))
}

pub unsafe fn do_step<M: Model>(c: Component, t: Real, h: Real) -> Status {
    with::<Instance<M>>(c, "fmi2DoStep", |i| i.do_step(t, h))
}

pub unsafe fn get_directional_derivative<M: Model>(
    c: Component,
    unknown: *const ValueReference,
    n_unknown: usize,
    known: *const ValueReference,
    n_known: usize,
    dv_known: *const Real,
    dv_unknown: *mut Real,
) -> Status {
    with::<Instance<M>>(c, "fmi2GetDirectionalDerivative", |i| {
        let arrays = (|| {
            Ok::<_, String>((
                array(unknown, n_unknown, "vUnknown_ref[]")?,
                array(known, n_known, "vKnown_ref[]")?,
                array(dv_known, n_known, "dvKnown[]")?,
                array_mut(dv_unknown, n_unknown, "dvUnknown[]")?,
            ))
        })();
        match arrays {
            Ok((u, k, dk, du)) => i.get_directional_derivative(u, k, dk, du),
            Err(e) => i.fail(&e),
        }
    })
}

pub unsafe fn set_real_input_derivatives<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    order: *const Integer,
    value: *const Real,
) -> Status {
    with::<Instance<M>>(c, "fmi2SetRealInputDerivatives", |i| {
        match (array(vr, n, "vr[]"), array(order, n, "order[]"), array(value, n, "value[]")) {
            (Ok(v), Ok(o), Ok(x)) => i.set_real_input_derivatives(v, o, x),
            (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => i.fail(&e),
        }
    })
}

pub unsafe fn get_real_output_derivatives<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    order: *const Integer,
    value: *mut Real,
) -> Status {
    with::<Instance<M>>(c, "fmi2GetRealOutputDerivatives", |i| {
        match (array(vr, n, "vr[]"), array(order, n, "order[]"), array_mut(value, n, "value[]")) {
            (Ok(v), Ok(o), Ok(x)) => i.get_output_derivatives(v, o, x),
            (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => i.fail(&e),
        }
    })
}

/// fmi2Get*Status: write the answer through `out` when there is one.
pub unsafe fn status<M: Model, T>(
    c: Component,
    function: &'static str,
    out: *mut T,
    query: impl FnOnce(&mut Instance<M>) -> Result<T, Status>,
) -> Status {
    with::<Instance<M>>(c, function, |i| {
        if out.is_null() {
            return i.fail("value is NULL");
        }
        match query(i) {
            Ok(v) => {
                *out = v;
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

pub unsafe fn get_status<M: Model>(c: Component, kind: c_int, out: *mut Status) -> Status {
    status::<M, _>(c, "fmi2GetStatus", out, |i| match kind {
        DO_STEP_STATUS => i.do_step_status(),
        k => Err(i.no_status(k)),
    })
}

pub unsafe fn get_real_status<M: Model>(c: Component, kind: c_int, out: *mut Real) -> Status {
    status::<M, _>(c, "fmi2GetRealStatus", out, |i| match kind {
        LAST_SUCCESSFUL_TIME => i.last_successful_time(),
        k => Err(i.no_status(k)),
    })
}

pub unsafe fn get_boolean_status<M: Model>(c: Component, kind: c_int, out: *mut Boolean) -> Status {
    status::<M, _>(c, "fmi2GetBooleanStatus", out, |i| match kind {
        TERMINATED => i.terminated_status(),
        k => Err(i.no_status(k)),
    })
}

pub unsafe fn get_no_status<M: Model, T>(c: Component, function: &'static str, kind: c_int, out: *mut T) -> Status {
    status::<M, T>(c, function, out, |i| Err(i.no_status(kind)))
}
