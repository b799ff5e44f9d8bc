//! The unsafe C boundary, and the only place that touches raw pointers: every function checks
//! its pointers, turns them into safe Rust and catches every panic, so nothing unwinds into the
//! host. [`export_fmi2!`](crate::export_fmi2) instantiates these for one model as the 34
//! `fmi2*` symbols.
//!
//! Safety contract of every `unsafe fn` here: the pointers are those of the FMI 2.0 standard —
//! a component returned by [`instantiate`] and not yet freed (or NULL, which is refused), and
//! arrays valid for the counts given.
#![allow(clippy::missing_safety_doc)]

use super::instance::Instance;
use super::logger::{emit, to_c_string, Log};
use super::state_machine::Call;
use super::types::*;
use super::variables::ValueType;
use super::Model;
use std::ffi::{c_int, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

pub const TYPES_PLATFORM: &CStr = c"default";
pub const VERSION: &CStr = c"2.0";

/// Marks a live instance, so that a NULL, stale or foreign component is refused, not used.
const MAGIC: u64 = 0x5645_4843_4152_474f; // "VEHCARGO"

struct Slot<M: Model> {
    magic: u64,
    instance: Instance<M>,
}

fn text<'a>(s: FmiString) -> Option<&'a str> {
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
    if fmu_type != CO_SIMULATION {
        return refuse(&format!("fmi2Instantiate: fmuType {fmu_type} is not supported: this FMU is Co-Simulation only (fmi2CoSimulation = 1)"));
    }
    match text(guid) {
        Some(g) if g == M::GUID => {}
        g => return refuse(&format!("fmi2Instantiate: GUID {g:?} does not match this binary's {}", M::GUID)),
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        let log = Log::new(callbacks, logger, name_text, logging_on != FMI_FALSE);
        log.log(Status::Ok, "instantiated");
        Box::into_raw(Box::new(Slot { magic: MAGIC, instance: Instance::<M>::new(log) }))
    }));
    match result {
        Ok(slot) => slot.cast(),
        Err(_) => refuse("fmi2Instantiate: internal error"),
    }
}

unsafe fn slot<'a, M: Model>(c: Component) -> Option<&'a mut Slot<M>> {
    let slot = c.cast::<Slot<M>>();
    if slot.is_null() || !slot.is_aligned() || (*slot).magic != MAGIC {
        return None;
    }
    Some(&mut *slot)
}

/// Runs `f` on the instance behind `c`, turning a panic into fmi2Error.
unsafe fn with<M: Model>(c: Component, function: &str, f: impl FnOnce(&mut Instance<M>) -> Status) -> Status {
    let Some(slot) = slot::<M>(c) else { return Status::Error };
    let instance = &mut slot.instance;
    match catch_unwind(AssertUnwindSafe(|| f(instance))) {
        Ok(status) => status,
        Err(_) => instance.fail(function, "internal error (a panic was caught); reset the instance"),
    }
}

/// The array `p[0..n]`, or an error message when it is NULL with a non-zero count.
unsafe fn array<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    match (n, p.is_null()) {
        (0, _) => Ok(&[]),
        (_, true) => Err(format!("{what} is NULL but its length is {n}")),
        _ => Ok(std::slice::from_raw_parts(p, n)),
    }
}

unsafe fn array_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    match (n, p.is_null()) {
        (0, _) => Ok(&mut []),
        (_, true) => Err(format!("{what} is NULL but its length is {n}")),
        _ => Ok(std::slice::from_raw_parts_mut(p, n)),
    }
}

pub unsafe fn free_instance<M: Model>(c: Component) {
    if let Some(slot) = slot::<M>(c) {
        slot.magic = 0;
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(slot as *mut Slot<M>))));
    }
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

pub unsafe fn unsupported<M: Model>(c: Component, call: Call, function: &str) -> Status {
    with::<M>(c, function, |i| i.unsupported(call, function))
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

/// Exports the 34 functions of the FMI 2.0 Co-Simulation API for one model type.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        mod fmi2_exports {
            #![allow(non_snake_case)]
            use super::*;
            use std::ffi::{c_char, c_int};
            use $crate::fmi::ffi;
            use $crate::fmi::state_machine::Call;
            use $crate::fmi::types::*;
            use $crate::fmi::ValueType;
            type M = $model;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                ffi::TYPES_PLATFORM.as_ptr()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                ffi::VERSION.as_ptr()
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetDebugLogging(
                c: Component,
                on: Boolean,
                n: usize,
                cats: *const FmiString,
            ) -> Status {
                unsafe { ffi::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2Instantiate(
                name: FmiString,
                fmu_type: c_int,
                guid: FmiString,
                _resource_location: FmiString,
                callbacks: *const CallbackFunctions,
                _visible: Boolean,
                logging_on: Boolean,
            ) -> Component {
                unsafe { ffi::instantiate::<M>(name, fmu_type, guid, callbacks, logging_on) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2FreeInstance(c: Component) {
                unsafe { ffi::free_instance::<M>(c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetupExperiment(
                c: Component,
                _tol_defined: Boolean,
                _tol: Real,
                start: Real,
                stop_defined: Boolean,
                stop: Real,
            ) -> Status {
                unsafe { ffi::setup_experiment::<M>(c, start, stop_defined, stop) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
                unsafe { ffi::simple::<M>(c, "fmi2EnterInitializationMode", |i| i.enter_initialization_mode()) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
                unsafe { ffi::simple::<M>(c, "fmi2ExitInitializationMode", |i| i.exit_initialization_mode()) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2Terminate(c: Component) -> Status {
                unsafe { ffi::simple::<M>(c, "fmi2Terminate", |i| i.terminate()) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2Reset(c: Component) -> Status {
                unsafe { ffi::simple::<M>(c, "fmi2Reset", |i| i.reset()) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetReal(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                value: *mut Real,
            ) -> Status {
                unsafe { ffi::get_real::<M>(c, vr, n, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetInteger(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                value: *mut Integer,
            ) -> Status {
                unsafe { ffi::get_integer::<M>(c, vr, n, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetBoolean(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                value: *mut Boolean,
            ) -> Status {
                unsafe { ffi::get_none::<M, _>(c, "fmi2GetBoolean", ValueType::Boolean, vr, n, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetString(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                value: *mut FmiString,
            ) -> Status {
                unsafe { ffi::get_none::<M, _>(c, "fmi2GetString", ValueType::String, vr, n, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetReal(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                value: *const Real,
            ) -> Status {
                unsafe { ffi::set_real::<M>(c, vr, n, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetInteger(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                value: *const Integer,
            ) -> Status {
                unsafe { ffi::set_integer::<M>(c, vr, n, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetBoolean(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                value: *const Boolean,
            ) -> Status {
                unsafe { ffi::set_none::<M, _>(c, "fmi2SetBoolean", ValueType::Boolean, vr, n, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetString(
                c: Component,
                vr: *const ValueReference,
                n: usize,
                value: *const FmiString,
            ) -> Status {
                unsafe { ffi::set_none::<M, _>(c, "fmi2SetString", ValueType::String, vr, n, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetFMUstate(c: Component, _state: *mut FmuStatePtr) -> Status {
                unsafe { ffi::unsupported::<M>(c, Call::FmuState, "fmi2GetFMUstate") }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetFMUstate(c: Component, _state: FmuStatePtr) -> Status {
                unsafe { ffi::unsupported::<M>(c, Call::FmuState, "fmi2SetFMUstate") }
            }
            #[no_mangle]
            pub extern "C" fn fmi2FreeFMUstate(c: Component, _state: *mut FmuStatePtr) -> Status {
                unsafe { ffi::unsupported::<M>(c, Call::FmuState, "fmi2FreeFMUstate") }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SerializedFMUstateSize(
                c: Component,
                _state: FmuStatePtr,
                _size: *mut usize,
            ) -> Status {
                unsafe { ffi::unsupported::<M>(c, Call::FmuState, "fmi2SerializedFMUstateSize") }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SerializeFMUstate(
                c: Component,
                _state: FmuStatePtr,
                _bytes: *mut Byte,
                _size: usize,
            ) -> Status {
                unsafe { ffi::unsupported::<M>(c, Call::FmuState, "fmi2SerializeFMUstate") }
            }
            #[no_mangle]
            pub extern "C" fn fmi2DeSerializeFMUstate(
                c: Component,
                _bytes: *const Byte,
                _size: usize,
                _state: *mut FmuStatePtr,
            ) -> Status {
                unsafe { ffi::unsupported::<M>(c, Call::FmuState, "fmi2DeSerializeFMUstate") }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetDirectionalDerivative(
                c: Component,
                _unknown: *const ValueReference,
                _n_unknown: usize,
                _known: *const ValueReference,
                _n_known: usize,
                _dv_known: *const Real,
                _dv_unknown: *mut Real,
            ) -> Status {
                unsafe { ffi::unsupported::<M>(c, Call::GetDirectionalDerivative, "fmi2GetDirectionalDerivative") }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetRealInputDerivatives(
                c: Component,
                _vr: *const ValueReference,
                _n: usize,
                _order: *const Integer,
                _value: *const Real,
            ) -> Status {
                unsafe { ffi::unsupported::<M>(c, Call::SetRealInputDerivatives, "fmi2SetRealInputDerivatives") }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetRealOutputDerivatives(
                c: Component,
                _vr: *const ValueReference,
                _n: usize,
                _order: *const Integer,
                _value: *mut Real,
            ) -> Status {
                unsafe { ffi::unsupported::<M>(c, Call::GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives") }
            }
            #[no_mangle]
            pub extern "C" fn fmi2DoStep(c: Component, t: Real, h: Real, _no_set_prior: Boolean) -> Status {
                unsafe { ffi::do_step::<M>(c, t, h) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2CancelStep(c: Component) -> Status {
                unsafe { ffi::simple::<M>(c, "fmi2CancelStep", |i| i.cancel_step()) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetStatus(c: Component, kind: c_int, value: *mut Status) -> Status {
                unsafe { ffi::get_status::<M>(c, kind, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut Real) -> Status {
                unsafe { ffi::get_real_status::<M>(c, kind, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetIntegerStatus(c: Component, kind: c_int, value: *mut Integer) -> Status {
                unsafe { ffi::get_no_status::<M, _>(c, "fmi2GetIntegerStatus", kind, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut Boolean) -> Status {
                unsafe { ffi::get_boolean_status::<M>(c, kind, value) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetStringStatus(c: Component, kind: c_int, value: *mut FmiString) -> Status {
                unsafe { ffi::get_no_status::<M, _>(c, "fmi2GetStringStatus", kind, value) }
            }
        }
    };
}
