//! The unsafe C boundary, and the only place that touches raw pointers: every function checks
//! its pointers, turns them into safe Rust and catches every panic, so nothing unwinds into the
//! host. [`export_fmi2!`](crate::export_fmi2) instantiates these for one model as the 34
//! `fmi2*` symbols of Co-Simulation, and the 10 of Model Exchange ([`model_exchange`]) when
//! the model offers it.
//!
//! Components and FMU states are looked up in the [registry of live handles](crate::handles)
//! by address before anything behind them is read, so NULL, stale, foreign and other models'
//! handles are refused with fmi2Error whatever memory they point to. Safety contract of every
//! `unsafe fn` here: arrays and strings are valid for the counts given, as the standard says.
#![allow(clippy::missing_safety_doc)]

use super::handles::{self, Kind};
use super::instance::Instance;
use super::life::Snapshot;
use super::logger::{emit, to_c_string, Log};
use super::state_machine::Interface;
use super::types::*;
use super::variables::ValueType;
use super::Model;
use std::ffi::{c_int, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

pub mod model_exchange;

pub const TYPES_PLATFORM: &CStr = c"default";
pub const VERSION: &CStr = c"2.0";

/// The tag of each model's FMI 2.0 handles (components and FMU states, a `handles::Tagged`
/// each), derived from its GUID at compile time.
trait Tagged: Model {
    const TAG: u64 = handles::tag(Self::GUID);
}

impl<M: Model> Tagged for M {}

/// A host string as UTF-8, or None when it is NULL or not UTF-8.
/// Safety: `s` is NULL or a NUL-terminated string that outlives the call.
pub unsafe fn text<'a>(s: FmiString) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: FMI strings are NUL-terminated; the caller keeps them alive during the call.
    unsafe { CStr::from_ptr(s) }.to_str().ok()
}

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
    let refuse = |message: &str| {
        emit(
            logger,
            callbacks.component_environment,
            &to_c_string(name_text),
            Status::Error,
            "logStatusError",
            message,
        );
        ptr::null_mut()
    };
    if name.is_null() {
        return refuse("fmi2Instantiate: instanceName is NULL");
    }
    let interface = match fmu_type {
        CO_SIMULATION => Interface::CoSimulation,
        MODEL_EXCHANGE if M::MODEL_EXCHANGE => Interface::ModelExchange,
        _ if M::MODEL_EXCHANGE => {
            return refuse(&format!("fmi2Instantiate: fmuType {fmu_type} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"))
        }
        _ => return refuse(&format!("fmi2Instantiate: fmuType {fmu_type} is not supported: this FMU is Co-Simulation only (fmi2CoSimulation = 1)")),
    };
    match text(guid) {
        Some(g) if g == M::GUID => {}
        Some(g) => return refuse(&format!("fmi2Instantiate: GUID \"{g}\" does not match this binary's {}", M::GUID)),
        None => {
            return refuse(&format!("fmi2Instantiate: the GUID is NULL or not UTF-8 (this binary's is {})", M::GUID))
        }
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        let log = Log::new(callbacks, logger, name_text, logging_on != FMI_FALSE);
        log.log(Status::Ok, "instantiated");
        handles::hand_out(M::TAG, Instance::<M>::new(log, interface))
    }));
    match result {
        Ok(Some(instance)) => instance.cast(),
        Ok(None) => refuse("fmi2Instantiate: too many live instances and FMU states in this process (65,536)"),
        Err(_) => refuse("fmi2Instantiate: internal error"),
    }
}

/// Runs `f` on the instance behind `c` (if it is a live component of this model: nothing is
/// read otherwise), turning a panic into fmi2Error.
unsafe fn with<M: Model>(c: Component, function: &str, f: impl FnOnce(&mut Instance<M>) -> Status) -> Status {
    let Some(instance) = handles::look_up::<Instance<M>>(c, M::TAG, Kind::Component) else { return Status::Error };
    match catch_unwind(AssertUnwindSafe(|| f(instance))) {
        Ok(status) => status,
        Err(_) => instance.fail(function, "internal error (a panic was caught); reset the instance"),
    }
}

/// The array `p[0..n]`, or an error message when it is NULL with a non-zero count.
pub unsafe fn array<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    match (n, p.is_null()) {
        (0, _) => Ok(&[]),
        (_, true) => Err(format!("{what} is NULL but its length is {n}")),
        _ => Ok(std::slice::from_raw_parts(p, n)),
    }
}

/// The mutable array `p[0..n]`, or an error message when it is NULL with a non-zero count.
pub unsafe fn array_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    match (n, p.is_null()) {
        (0, _) => Ok(&mut []),
        (_, true) => Err(format!("{what} is NULL but its length is {n}")),
        _ => Ok(std::slice::from_raw_parts_mut(p, n)),
    }
}

pub unsafe fn free_instance<M: Model>(c: Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| handles::free_instance::<Instance<M>, Snapshot<M>>(c, M::TAG)));
}

pub unsafe fn set_debug_logging<M: Model>(c: Component, on: Boolean, n: usize, categories: *const FmiString) -> Status {
    with::<M>(c, "fmi2SetDebugLogging", |i| {
        let names: Result<Vec<&str>, String> = array(categories, n, "categories").and_then(|cats| {
            cats.iter().map(|&s| text(s).ok_or_else(|| "a category name is NULL or not UTF-8".to_string())).collect()
        });
        match names {
            Ok(names) => i.set_debug_logging(on != FMI_FALSE, &names),
            Err(e) => i.fail("fmi2SetDebugLogging", &e),
        }
    })
}

pub unsafe fn setup_experiment<M: Model>(c: Component, start: Real, stop_defined: Boolean, stop: Real) -> Status {
    with::<M>(c, "fmi2SetupExperiment", |i| i.setup_experiment(start, (stop_defined != FMI_FALSE).then_some(stop)))
}

pub unsafe fn simple<M: Model>(c: Component, function: &str, f: fn(&mut Instance<M>) -> Status) -> Status {
    with::<M>(c, function, f)
}

/// The shared shape of fmi2Get*/fmi2Set*: check both arrays, then call `f` with slices.
unsafe fn values<M: Model, V, P>(
    c: Component,
    function: &str,
    vr: *const ValueReference,
    n: usize,
    value: P,
    to_slice: unsafe fn(P, usize, &str) -> Result<V, String>,
    f: impl FnOnce(&mut Instance<M>, &[u32], V) -> Status,
) -> Status {
    with::<M>(c, function, |i| match (array(vr, n, "vr[]"), to_slice(value, n, "value[]")) {
        (Ok(vrs), Ok(values)) => f(i, vrs, values),
        (Err(e), _) | (_, Err(e)) => i.fail(function, &e),
    })
}

pub unsafe fn get_real<M: Model>(c: Component, vr: *const ValueReference, n: usize, value: *mut Real) -> Status {
    values::<M, _, _>(c, "fmi2GetReal", vr, n, value, array_mut::<Real>, |i, vrs, v| i.get_real(vrs, v))
}

pub unsafe fn get_integer<M: Model>(c: Component, vr: *const ValueReference, n: usize, value: *mut Integer) -> Status {
    values::<M, _, _>(c, "fmi2GetInteger", vr, n, value, array_mut::<Integer>, |i, vrs, v| i.get_integer(vrs, v))
}

pub unsafe fn get_none<M: Model, T>(
    c: Component,
    function: &str,
    ty: ValueType,
    vr: *const ValueReference,
    n: usize,
    value: *mut T,
) -> Status {
    values::<M, _, _>(c, function, vr, n, value, array_mut::<T>, |i, vrs, _| i.get_none(function, vrs, ty))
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
    function: &str,
    ty: ValueType,
    vr: *const ValueReference,
    n: usize,
    value: *const T,
) -> Status {
    values::<M, _, _>(c, function, vr, n, value, array::<T>, |i, vrs, _| i.set_none(function, vrs, ty))
}

pub unsafe fn do_step<M: Model>(c: Component, t: Real, h: Real) -> Status {
    with::<M>(c, "fmi2DoStep", |i| i.do_step(t, h))
}

/// The state behind `s` if it is a live FMU state of this model; nothing is read otherwise.
unsafe fn saved<'a, M: Model>(s: FmuStatePtr) -> Result<&'a mut Snapshot<M>, String> {
    handles::look_up::<Snapshot<M>>(s, M::TAG, Kind::FmuState)
        .ok_or_else(|| "FMUstate is not a live state of this FMU".to_string())
}

/// Stores `snapshot` in `*out`: in `c`'s state already there (FMI's reuse), else in a new one.
unsafe fn store_state<M: Model>(c: Component, out: *mut FmuStatePtr, snapshot: Snapshot<M>) -> Result<(), String> {
    handles::store(out, c, M::TAG, snapshot, "FMUstate")
}

pub unsafe fn get_fmu_state<M: Model>(c: Component, out: *mut FmuStatePtr) -> Status {
    with::<M>(c, "fmi2GetFMUstate", |i| match i.get_fmu_state() {
        Ok(snapshot) => match store_state(c, out, snapshot) {
            Ok(()) => Status::Ok,
            Err(e) => i.fail("fmi2GetFMUstate", &e),
        },
        Err(status) => status,
    })
}

pub unsafe fn set_fmu_state<M: Model>(c: Component, state: FmuStatePtr) -> Status {
    with::<M>(c, "fmi2SetFMUstate", |i| match saved::<M>(state) {
        Ok(snapshot) => i.set_fmu_state(snapshot),
        Err(e) => i.fail("fmi2SetFMUstate", &e),
    })
}

pub unsafe fn free_fmu_state<M: Model>(c: Component, state: *mut FmuStatePtr) -> Status {
    with::<M>(c, "fmi2FreeFMUstate", |i| {
        i.fmu_state_call("fmi2FreeFMUstate", || {
            if state.is_null() {
                return Err("FMUstate is NULL".into());
            }
            if !(*state).is_null() {
                if !handles::free_state::<Snapshot<M>>(c, *state, M::TAG) {
                    return Err("FMUstate is not a live state of this instance".into());
                }
                *state = ptr::null_mut();
            }
            Ok(())
        })
    })
}

pub unsafe fn serialized_size<M: Model>(c: Component, state: FmuStatePtr, size: *mut usize) -> Status {
    with::<M>(c, "fmi2SerializedFMUstateSize", |i| {
        i.fmu_state_call("fmi2SerializedFMUstateSize", || {
            let bytes = saved::<M>(state)?.serialize();
            *size.as_mut().ok_or("size is NULL")? = bytes.len();
            Ok(())
        })
    })
}

pub unsafe fn serialize<M: Model>(c: Component, state: FmuStatePtr, out: *mut Byte, size: usize) -> Status {
    with::<M>(c, "fmi2SerializeFMUstate", |i| {
        i.fmu_state_call("fmi2SerializeFMUstate", || {
            let bytes = saved::<M>(state)?.serialize();
            if size != bytes.len() {
                return Err(format!(
                    "size {size} is not the {} bytes that fmi2SerializedFMUstateSize gives",
                    bytes.len()
                ));
            }
            array_mut(out.cast::<u8>(), size, "serializedState")?.copy_from_slice(&bytes);
            Ok(())
        })
    })
}

pub unsafe fn deserialize<M: Model>(c: Component, bytes: *const Byte, size: usize, out: *mut FmuStatePtr) -> Status {
    with::<M>(c, "fmi2DeSerializeFMUstate", |i| {
        i.fmu_state_call("fmi2DeSerializeFMUstate", || {
            let bytes = array(bytes.cast::<u8>(), size, "serializedState")?;
            store_state(c, out, Snapshot::<M>::deserialize(bytes)?)
        })
    })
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
    const F: &str = "fmi2GetDirectionalDerivative";
    with::<M>(c, F, |i| {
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
            Err(e) => i.fail(F, &e),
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
    const F: &str = "fmi2SetRealInputDerivatives";
    with::<M>(c, F, |i| match (array(vr, n, "vr[]"), array(order, n, "order[]"), array(value, n, "value[]")) {
        (Ok(v), Ok(o), Ok(x)) => i.set_real_input_derivatives(v, o, x),
        (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => i.fail(F, &e),
    })
}

pub unsafe fn get_real_output_derivatives<M: Model>(
    c: Component,
    vr: *const ValueReference,
    n: usize,
    order: *const Integer,
    value: *mut Real,
) -> Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    with::<M>(c, F, |i| match (array(vr, n, "vr[]"), array(order, n, "order[]"), array_mut(value, n, "value[]")) {
        (Ok(v), Ok(o), Ok(x)) => i.get_real_output_derivatives(v, o, x),
        (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => i.fail(F, &e),
    })
}

/// fmi2Get*Status: write the answer through `out` when there is one.
pub unsafe fn status<M: Model, T>(
    c: Component,
    function: &str,
    out: *mut T,
    query: impl FnOnce(&mut Instance<M>) -> Result<T, Status>,
) -> Status {
    with::<M>(c, function, |i| {
        if out.is_null() {
            return i.fail(function, "value is NULL");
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
        k => Err(i.no_status("fmi2GetStatus", k)),
    })
}

pub unsafe fn get_real_status<M: Model>(c: Component, kind: c_int, out: *mut Real) -> Status {
    status::<M, _>(c, "fmi2GetRealStatus", out, |i| match kind {
        LAST_SUCCESSFUL_TIME => i.last_successful_time(),
        k => Err(i.no_status("fmi2GetRealStatus", k)),
    })
}

pub unsafe fn get_boolean_status<M: Model>(c: Component, kind: c_int, out: *mut Boolean) -> Status {
    status::<M, _>(c, "fmi2GetBooleanStatus", out, |i| match kind {
        TERMINATED => i.terminated_status(),
        k => Err(i.no_status("fmi2GetBooleanStatus", k)),
    })
}

pub unsafe fn get_no_status<M: Model, T>(c: Component, function: &str, kind: c_int, out: *mut T) -> Status {
    status::<M, T>(c, function, out, |i| Err(i.no_status(function, kind)))
}
