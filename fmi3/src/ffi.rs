//! The unsafe C boundary of FMI 3.0, and the only place of this crate that touches raw
//! pointers: every function checks its pointers and sizes, turns them into safe Rust and
//! catches every panic, so nothing unwinds into the host. [`export_fmi3!`](crate::export_fmi3)
//! instantiates these for one model as the `fmi3*` symbols.
//!
//! Instances and FMU states are looked up in fmi2's [registry of live handles](fmi2::handles)
//! by address before anything behind them is read, under tags of their own: an FMI 2.0
//! component of the same binary, a stale or a foreign pointer is refused with fmi3Error. This
//! FMU has no arrays, so every `nValues` must equal its `nValueReferences`. Safety contract of
//! every `unsafe fn` here: arrays and strings are valid for the counts given, as the standard
//! says.
#![allow(clippy::missing_safety_doc)]

use std::ffi::CStr;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use fmi2::ffi::{array, array_mut, text};
use fmi2::handles::{self, hand_out, look_up, Kind};
use fmi2::life::Snapshot;
use fmi2::logger::{to_c_string, Log, Sink};
use fmi2::{ContinuousStates, Model, ValueType};

use super::instance::Instance;
use super::state_machine::{Call, Interface};
use super::types::*;

pub const VERSION: &CStr = c"3.0";

/// Why a Co-Simulation-only FMU refuses Model Exchange's functions (and the event mode's,
/// which Co-Simulation without `hasEventMode` never enters).
pub const CO_SIMULATION_ONLY: &str = "this FMU offers Co-Simulation only, without event mode";

/// The tags of each model's FMI 3.0 handles: unlike its FMI 2.0 components and states.
trait Tags: Model {
    const INSTANCE: u64 = handles::tag(Self::GUID) ^ handles::tag("fmi3 instance");
    const STATE: u64 = handles::tag(Self::GUID) ^ handles::tag("fmi3 FMU state");
}

impl<M: Model> Tags for M {}

/// The host's fmi3LogMessageCallback (or none: FMI 3.0 lets the host pass NULL).
struct Fmi3Sink {
    callback: Option<LogMessage>,
    environment: InstanceEnvironment,
}

// SAFETY: the environment is only handed back to the host's callback, which FMI requires to be
// callable from whichever thread the host uses the instance on.
unsafe impl Send for Fmi3Sink {}

impl Sink for Fmi3Sink {
    fn emit(&self, _instance_name: &CStr, status: Status, category: &str, message: &str) {
        let Some(callback) = self.callback else { return };
        let (category, message) = (to_c_string(category), to_c_string(message));
        // SAFETY: the host's callback and environment from fmi3Instantiate*; both strings live
        // across the call.
        unsafe { callback(self.environment, status, category.as_ptr(), message.as_ptr()) };
    }
}

/// What the instantiate functions share: checks, logging of refusals, registration.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate<M: Model>(
    function: &str,
    interface: Interface,
    name: FmiString,
    token: FmiString,
    logging_on: Boolean,
    environment: InstanceEnvironment,
    log_message: Option<LogMessage>,
    refusal: Option<String>,
) -> InstancePtr {
    let name_text = text(name).unwrap_or("");
    let sink = || Box::new(Fmi3Sink { callback: log_message, environment });
    let refuse = |message: &str| {
        sink().emit(&to_c_string(name_text), Status::Error, "logStatusError", &format!("{function}: {message}"));
        ptr::null_mut()
    };
    if name.is_null() {
        return refuse("instanceName is NULL");
    }
    match text(token) {
        Some(t) if t == M::GUID => {}
        Some(t) => return refuse(&format!("instantiationToken \"{t}\" does not match this binary's {}", M::GUID)),
        None => return refuse(&format!("the instantiationToken is NULL or not UTF-8 (this binary's is {})", M::GUID)),
    }
    if let Some(message) = refusal {
        return refuse(&message);
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        let log = Log::with_sink(sink(), name_text, logging_on);
        log.log(Status::Ok, "instantiated");
        hand_out(M::INSTANCE, Instance::<M>::new(log, interface))
    }));
    match result {
        Ok(Some(instance)) => instance.cast(),
        Ok(None) => refuse("too many live instances and FMU states in this process (65,536)"),
        Err(_) => refuse("internal error"),
    }
}

#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    name: FmiString,
    token: FmiString,
    logging_on: Boolean,
    event_mode_used: Boolean,
    n_required_intermediate: usize,
    environment: InstanceEnvironment,
    log_message: Option<LogMessage>,
) -> InstancePtr {
    let refusal = if event_mode_used {
        Some("eventModeUsed = true, but this FMU has no event mode in Co-Simulation (hasEventMode = false)".into())
    } else if n_required_intermediate > 0 {
        Some("requiredIntermediateVariables are given, but this FMU provides no intermediate update".into())
    } else {
        None
    };
    let f = "fmi3InstantiateCoSimulation";
    instantiate::<M>(f, Interface::CoSimulation, name, token, logging_on, environment, log_message, refusal)
}

pub unsafe fn instantiate_model_exchange<M: Model>(
    name: FmiString,
    token: FmiString,
    logging_on: Boolean,
    environment: InstanceEnvironment,
    log_message: Option<LogMessage>,
) -> InstancePtr {
    let refusal = (!M::MODEL_EXCHANGE).then(|| CO_SIMULATION_ONLY.to_string());
    let f = "fmi3InstantiateModelExchange";
    instantiate::<M>(f, Interface::ModelExchange, name, token, logging_on, environment, log_message, refusal)
}

pub unsafe fn refuse_scheduled_execution(name: FmiString, environment: InstanceEnvironment, log: Option<LogMessage>) {
    let message = "fmi3InstantiateScheduledExecution: this FMU offers Co-Simulation (and Model Exchange) only";
    Fmi3Sink { callback: log, environment }.emit(
        &to_c_string(text(name).unwrap_or("")),
        Status::Error,
        "logStatusError",
        message,
    );
}

/// Runs `f` on the instance behind `c`, turning a panic into fmi3Error.
unsafe fn with<M: Model>(c: InstancePtr, function: &str, f: impl FnOnce(&mut Instance<M>) -> Status) -> Status {
    let Some(instance) = look_up::<Instance<M>>(c, M::INSTANCE, Kind::Component) else { return Status::Error };
    match catch_unwind(AssertUnwindSafe(|| f(instance))) {
        Ok(status) => status,
        Err(_) => instance.fail(function, "internal error (a panic was caught); reset the instance"),
    }
}

/// Runs `f` with the arrays `make` checks out of the raw pointers, or fails with its message.
unsafe fn with_arrays<M: Model, A>(
    c: InstancePtr,
    function: &str,
    make: impl FnOnce() -> Result<A, String>,
    f: impl FnOnce(&mut Instance<M>, A) -> Status,
) -> Status {
    with::<M>(c, function, |i| match make() {
        Ok(arrays) => f(i, arrays),
        Err(e) => i.fail(function, &e),
    })
}

/// Without arrays every variable is one value.
fn same_count(n_values: usize, n_vrs: usize) -> Result<(), String> {
    match n_values == n_vrs {
        true => Ok(()),
        false => Err(format!("nValues = {n_values} is not nValueReferences = {n_vrs} (this FMU has no arrays)")),
    }
}

pub unsafe fn free_instance<M: Model>(c: InstancePtr) {
    let _ = catch_unwind(AssertUnwindSafe(|| handles::free_instance::<Instance<M>, Snapshot<M>>(c, M::INSTANCE)));
}

pub unsafe fn set_debug_logging<M: Model>(
    c: InstancePtr,
    on: Boolean,
    n: usize,
    categories: *const FmiString,
) -> Status {
    const F: &str = "fmi3SetDebugLogging";
    let names = || {
        array(categories, n, "categories")?
            .iter()
            .map(|&s| text(s).ok_or_else(|| "a category name is NULL or not UTF-8".to_string()))
            .collect::<Result<Vec<&str>, String>>()
    };
    with_arrays::<M, _>(c, F, names, |i, names| i.set_debug_logging(on, &names))
}

pub unsafe fn simple<M: Model>(c: InstancePtr, function: &str, f: impl FnOnce(&mut Instance<M>) -> Status) -> Status {
    with::<M>(c, function, f)
}

pub unsafe fn enter_initialization_mode<M: Model>(
    c: InstancePtr,
    start: f64,
    stop_defined: Boolean,
    stop: f64,
) -> Status {
    with::<M>(c, "fmi3EnterInitializationMode", |i| i.enter_initialization_mode(start, stop_defined.then_some(stop)))
}

/// The shared shape of fmi3Get*: the value references, then as many values.
pub unsafe fn get<M: Model, T>(
    c: InstancePtr,
    function: &str,
    vr: *const ValueReference,
    n: usize,
    values: *mut T,
    n_values: usize,
    f: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> Status,
) -> Status {
    let arrays =
        || Ok((array(vr, n, "valueReferences[]")?, array_mut(values, n_values, "values[]")?, same_count(n_values, n)?));
    with_arrays::<M, _>(c, function, arrays, |i, (vrs, values, ())| f(i, vrs, values))
}

/// The shared shape of fmi3Set*.
pub unsafe fn set<M: Model, T>(
    c: InstancePtr,
    function: &str,
    vr: *const ValueReference,
    n: usize,
    values: *const T,
    n_values: usize,
    f: impl FnOnce(&mut Instance<M>, &[u32], &[T]) -> Status,
) -> Status {
    let arrays =
        || Ok((array(vr, n, "valueReferences[]")?, array(values, n_values, "values[]")?, same_count(n_values, n)?));
    with_arrays::<M, _>(c, function, arrays, |i, (vrs, values, ())| f(i, vrs, values))
}

/// fmi3Get*/fmi3Set* of a type the model has none of (Float32, Int8, …, Boolean, String,
/// Binary, Clock): the value references are checked (and refused); the values are not read.
/// `n_values` is None for the clock functions, which have no such count.
pub unsafe fn none<M: Model>(
    c: InstancePtr,
    function: &str,
    call: Call,
    type_name: &str,
    vr: *const ValueReference,
    n: usize,
    n_values: Option<usize>,
) -> Status {
    let arrays = || {
        same_count(n_values.unwrap_or(n), n)?;
        array(vr, n, "valueReferences[]")
    };
    with_arrays::<M, _>(c, function, arrays, |i, vrs| i.no_variables(function, call, type_name, vrs))
}

pub unsafe fn get_integers<M: Model, T: From<i32>>(
    c: InstancePtr,
    function: &str,
    ty: ValueType,
    vr: *const ValueReference,
    n: usize,
    values: *mut T,
    n_values: usize,
) -> Status {
    get::<M, T>(c, function, vr, n, values, n_values, |i, vrs, values| i.get_integers(function, vrs, values, ty))
}

pub unsafe fn set_integers<M: Model, T: Copy + TryInto<i32> + std::fmt::Display>(
    c: InstancePtr,
    function: &str,
    ty: ValueType,
    vr: *const ValueReference,
    n: usize,
    values: *const T,
    n_values: usize,
) -> Status {
    set::<M, T>(c, function, vr, n, values, n_values, |i, vrs, values| i.set_integers(function, vrs, values, ty))
}

#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: InstancePtr,
    t: f64,
    h: f64,
    event_handling_needed: *mut Boolean,
    terminate_simulation: *mut Boolean,
    early_return: *mut Boolean,
    last_successful_time: *mut f64,
) -> Status {
    const F: &str = "fmi3DoStep";
    with::<M>(c, F, |i| {
        let outs = [event_handling_needed, terminate_simulation, early_return];
        if outs.iter().any(|p| p.is_null()) || last_successful_time.is_null() {
            return i.fail(
                F,
                "eventHandlingNeeded, terminateSimulation, earlyReturn and lastSuccessfulTime must not be NULL",
            );
        }
        let (status, result) = i.do_step(t, h);
        outs.iter().for_each(|&p| *p = false);
        *last_successful_time = result.last_successful_time;
        status
    })
}

pub unsafe fn get_output_derivatives<M: Model>(
    c: InstancePtr,
    vr: *const ValueReference,
    n: usize,
    orders: *const i32,
    values: *mut f64,
    n_values: usize,
) -> Status {
    const F: &str = "fmi3GetOutputDerivatives";
    let arrays = || {
        same_count(n_values, n)?;
        Ok((
            array(vr, n, "valueReferences[]")?,
            array(orders, n, "orders[]")?,
            array_mut(values, n_values, "values[]")?,
        ))
    };
    with_arrays::<M, _>(c, F, arrays, |i, (v, o, x)| i.get_output_derivatives(v, o, x))
}

/// fmi3GetDirectionalDerivative (`adjoint` false: nSeed = nKnowns, nSensitivity = nUnknowns)
/// and fmi3GetAdjointDerivative (`adjoint` true: the other way round).
#[allow(clippy::too_many_arguments)]
pub unsafe fn derivative<M: Model>(
    c: InstancePtr,
    adjoint: bool,
    unknowns: *const ValueReference,
    n_unknowns: usize,
    knowns: *const ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> Status {
    let function = if adjoint { "fmi3GetAdjointDerivative" } else { "fmi3GetDirectionalDerivative" };
    let (seeds, sensitivities) = if adjoint { (n_unknowns, n_knowns) } else { (n_knowns, n_unknowns) };
    let arrays = || {
        if (n_seed, n_sensitivity) != (seeds, sensitivities) {
            return Err(format!(
                "nSeed = {n_seed} and nSensitivity = {n_sensitivity} must be {seeds} and {sensitivities} for {n_unknowns} unknowns and {n_knowns} knowns (this FMU has no arrays)"
            ));
        }
        Ok((
            array(unknowns, n_unknowns, "unknowns[]")?,
            array(knowns, n_knowns, "knowns[]")?,
            array(seed, n_seed, "seed[]")?,
            array_mut(sensitivity, n_sensitivity, "sensitivity[]")?,
        ))
    };
    with_arrays::<M, _>(c, function, arrays, |i, (u, k, s, out)| match adjoint {
        true => i.get_adjoint_derivative(u, k, s, out),
        false => i.get_directional_derivative(u, k, s, out),
    })
}

/// The saved state behind `s` if it is a live FMI 3.0 FMU state of this model.
unsafe fn state<'a, M: Model>(s: FmuStatePtr) -> Result<&'a mut Snapshot<M>, String> {
    look_up::<Snapshot<M>>(s, M::STATE, Kind::FmuState).ok_or_else(|| "FMUState is not a live state of this FMU".into())
}

/// Stores `snapshot` in `*out`: in `c`'s state already there (FMI's reuse), else in a new one.
unsafe fn store_state<M: Model>(c: InstancePtr, out: *mut FmuStatePtr, snapshot: Snapshot<M>) -> Result<(), String> {
    handles::store(out, c, M::STATE, snapshot, "FMUState")
}

pub unsafe fn get_fmu_state<M: Model>(c: InstancePtr, out: *mut FmuStatePtr) -> Status {
    with::<M>(c, "fmi3GetFMUState", |i| match i.get_fmu_state() {
        Ok(snapshot) => match store_state(c, out, snapshot) {
            Ok(()) => Status::Ok,
            Err(e) => i.fail("fmi3GetFMUState", &e),
        },
        Err(status) => status,
    })
}

pub unsafe fn set_fmu_state<M: Model>(c: InstancePtr, s: FmuStatePtr) -> Status {
    with::<M>(c, "fmi3SetFMUState", |i| match state::<M>(s) {
        Ok(snapshot) => i.set_fmu_state(snapshot),
        Err(e) => i.fail("fmi3SetFMUState", &e),
    })
}

pub unsafe fn free_fmu_state<M: Model>(c: InstancePtr, s: *mut FmuStatePtr) -> Status {
    with::<M>(c, "fmi3FreeFMUState", |i| {
        i.fmu_state_call("fmi3FreeFMUState", || {
            let s = s.as_mut().ok_or("FMUState is NULL")?;
            if !s.is_null() {
                if !handles::free_state::<Snapshot<M>>(c, *s, M::STATE) {
                    return Err("FMUState is not a live state of this instance".into());
                }
                *s = ptr::null_mut();
            }
            Ok(())
        })
    })
}

pub unsafe fn serialized_size<M: Model>(c: InstancePtr, s: FmuStatePtr, size: *mut usize) -> Status {
    with::<M>(c, "fmi3SerializedFMUStateSize", |i| {
        i.fmu_state_call("fmi3SerializedFMUStateSize", || {
            let bytes = state::<M>(s)?.serialize();
            *size.as_mut().ok_or("size is NULL")? = bytes.len();
            Ok(())
        })
    })
}

pub unsafe fn serialize<M: Model>(c: InstancePtr, s: FmuStatePtr, out: *mut u8, size: usize) -> Status {
    with::<M>(c, "fmi3SerializeFMUState", |i| {
        i.fmu_state_call("fmi3SerializeFMUState", || {
            let bytes = state::<M>(s)?.serialize();
            if size != bytes.len() {
                return Err(format!(
                    "size {size} is not the {} bytes that fmi3SerializedFMUStateSize gives",
                    bytes.len()
                ));
            }
            array_mut(out, size, "serializedState")?.copy_from_slice(&bytes);
            Ok(())
        })
    })
}

pub unsafe fn deserialize<M: Model>(c: InstancePtr, bytes: *const u8, size: usize, out: *mut FmuStatePtr) -> Status {
    with::<M>(c, "fmi3DeserializeFMUState", |i| {
        i.fmu_state_call("fmi3DeserializeFMUState", || {
            let bytes = array(bytes, size, "serializedState")?;
            store_state(c, out, Snapshot::<M>::deserialize(bytes)?)
        })
    })
}

/// A function this FMU does not offer, as its modelDescription says: fmi3Error with the reason.
pub unsafe fn unsupported<M: Model>(c: InstancePtr, function: &str, why: &str) -> Status {
    with::<M>(c, function, |i| i.unsupported(function, why))
}

/// Model Exchange's functions on the host's array `p[0..n]` of states (or derivatives, or
/// nominals): NULL with a non-zero count is refused.
pub unsafe fn with_states<M, T>(
    c: InstancePtr,
    function: &str,
    (p, n): (*mut T, usize),
    f: impl FnOnce(&mut Instance<M>, &mut [T]) -> Status,
) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    with_arrays::<M, _>(c, function, || array_mut(p, n, "the array"), f)
}

pub unsafe fn set_continuous_states<M>(c: InstancePtr, x: *const f64, n: usize) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    let f = "fmi3SetContinuousStates";
    with_arrays::<M, _>(c, f, || array(x, n, "continuousStates[]"), |i, x| i.set_continuous_states(x))
}

/// fmi3UpdateDiscreteStates: every flag false (nothing discrete inside), no next event time.
pub unsafe fn update_discrete_states<M>(c: InstancePtr, flags: [*mut Boolean; 5], next_event_time: *mut f64) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    const F: &str = "fmi3UpdateDiscreteStates";
    with::<M>(c, F, |i| {
        if flags.iter().any(|p| p.is_null()) || next_event_time.is_null() {
            return i.fail(F, "none of the six result pointers may be NULL");
        }
        let status = i.update_discrete_states();
        flags.iter().for_each(|&p| *p = false);
        *next_event_time = 0.0;
        status
    })
}

pub unsafe fn completed_integrator_step<M>(c: InstancePtr, enter_event: *mut Boolean, terminate: *mut Boolean) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    const F: &str = "fmi3CompletedIntegratorStep";
    with::<M>(c, F, |i| {
        if enter_event.is_null() || terminate.is_null() {
            return i.fail(F, "enterEventMode or terminateSimulation is NULL");
        }
        let status = i.completed_integrator_step();
        (*enter_event, *terminate) = (false, false);
        status
    })
}

/// fmi3GetNumberOf*: `count` through `out`.
pub unsafe fn number_of<M: Model>(c: InstancePtr, function: &str, out: *mut usize, count: usize) -> Status {
    with::<M>(c, function, |i| match (out.as_mut(), i.count(function, count)) {
        (None, _) => i.fail(function, "the result pointer is NULL"),
        (Some(out), Ok(n)) => {
            *out = n;
            Status::Ok
        }
        (Some(_), Err(status)) => status,
    })
}
