//! FMI 3.0's unsafe C boundary: its C types turned into the core's safe calls, on the core's
//! pointer, array and handle helpers ([`fmi_core::ffi`], which also catches every panic and
//! serves the FMU-state functions). [`export_fmi3!`](crate::export_fmi3) instantiates these for
//! one model as the `fmi3*` symbols. Instances and FMU states carry FMI 3.0's own handle tags:
//! an FMI 2.0 component of the same binary, a stale or a foreign pointer is refused with
//! fmi3Error. This FMU has no arrays, so every `nValues` must equal its `nValueReferences`.
//! Safety contract of every `unsafe fn` here: arrays and strings are valid for the counts
//! given, as the standard says.
#![allow(clippy::missing_safety_doc)]

use std::ffi::CStr;
use std::ptr;

use fmi_core::ffi::{array, array_mut, check_token, text, with, with_arrays};
use fmi_core::logger::{to_c_string, Log, Sink};
use fmi_core::{Call, ContinuousStates, Interface, Model, ValueType};

use super::instance::Instance;
use super::types::*;

pub const VERSION: &CStr = c"3.0";

/// Why a Co-Simulation-only FMU refuses Model Exchange's functions (and the event mode's,
/// which Co-Simulation without `hasEventMode` never enters).
pub const CO_SIMULATION_ONLY: &str = "this FMU offers Co-Simulation only, without event mode";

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
    function: &'static str,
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
    let refuse = |message: &str| -> InstancePtr {
        sink().emit(&to_c_string(name_text), Status::Error, "logStatusError", &format!("{function}: {message}"));
        ptr::null_mut()
    };
    if name.is_null() {
        return refuse("instanceName is NULL");
    }
    if let Err(e) = check_token::<M>(text(token), "instantiationToken") {
        return refuse(&e);
    }
    if let Some(message) = refusal {
        return refuse(&message);
    }
    let log = Log::new(sink(), name_text, logging_on);
    fmi_core::ffi::instantiate::<Instance<M>>(log, interface).unwrap_or_else(refuse)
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

/// Without arrays every variable is one value.
fn same_count(n_values: usize, n_vrs: usize) -> Result<(), String> {
    match n_values == n_vrs {
        true => Ok(()),
        false => Err(format!("nValues = {n_values} is not nValueReferences = {n_vrs} (this FMU has no arrays)")),
    }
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
    with_arrays::<Instance<M>, _>(c, F, names, |i, names| i.set_debug_logging(on, &names))
}

pub unsafe fn simple<M: Model>(
    c: InstancePtr,
    function: &'static str,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    with::<Instance<M>>(c, function, f)
}

pub unsafe fn enter_initialization_mode<M: Model>(
    c: InstancePtr,
    tolerance_defined: Boolean,
    tolerance: f64,
    start: f64,
    stop_defined: Boolean,
    stop: f64,
) -> Status {
    with::<Instance<M>>(c, "fmi3EnterInitializationMode", |i| {
        i.enter_initialization_mode(tolerance_defined.then_some(tolerance), start, stop_defined.then_some(stop))
    })
}

/// The shared shape of fmi3Get*: the value references, then as many values.
pub unsafe fn get<M: Model, T>(
    c: InstancePtr,
    function: &'static str,
    vr: *const ValueReference,
    n: usize,
    values: *mut T,
    n_values: usize,
    f: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> Status,
) -> Status {
    let arrays =
        || Ok((array(vr, n, "valueReferences[]")?, array_mut(values, n_values, "values[]")?, same_count(n_values, n)?));
    with_arrays::<Instance<M>, _>(c, function, arrays, |i, (vrs, values, ())| f(i, vrs, values))
}

/// The shared shape of fmi3Set*.
pub unsafe fn set<M: Model, T>(
    c: InstancePtr,
    function: &'static str,
    vr: *const ValueReference,
    n: usize,
    values: *const T,
    n_values: usize,
    f: impl FnOnce(&mut Instance<M>, &[u32], &[T]) -> Status,
) -> Status {
    let arrays =
        || Ok((array(vr, n, "valueReferences[]")?, array(values, n_values, "values[]")?, same_count(n_values, n)?));
    with_arrays::<Instance<M>, _>(c, function, arrays, |i, (vrs, values, ())| f(i, vrs, values))
}

/// fmi3Get*/fmi3Set* of a type the model has none of (Float32, Int8, …, Boolean, String,
/// Binary, Clock): the value references are checked (and refused); the values are not read.
/// `n_values` is None for the clock functions, which have no such count.
pub unsafe fn none<M: Model>(
    c: InstancePtr,
    function: &'static str,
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
    with_arrays::<Instance<M>, _>(c, function, arrays, |i, vrs| i.no_variables_of(call, type_name, vrs))
}

pub unsafe fn get_integers<M: Model, T: From<i32>>(
    c: InstancePtr,
    function: &'static str,
    ty: ValueType,
    vr: *const ValueReference,
    n: usize,
    values: *mut T,
    n_values: usize,
) -> Status {
    get::<M, T>(c, function, vr, n, values, n_values, |i, vrs, values| i.get_integers(vrs, values, ty))
}

pub unsafe fn set_integers<M: Model, T: Copy + TryInto<i32> + std::fmt::Display>(
    c: InstancePtr,
    function: &'static str,
    ty: ValueType,
    vr: *const ValueReference,
    n: usize,
    values: *const T,
    n_values: usize,
) -> Status {
    set::<M, T>(c, function, vr, n, values, n_values, |i, vrs, values| i.set_integers(vrs, values, ty))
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
    with::<Instance<M>>(c, F, |i| {
        let outs = [event_handling_needed, terminate_simulation, early_return];
        if outs.iter().any(|p| p.is_null()) || last_successful_time.is_null() {
            return i
                .fail("eventHandlingNeeded, terminateSimulation, earlyReturn and lastSuccessfulTime must not be NULL");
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
    with_arrays::<Instance<M>, _>(c, F, arrays, |i, (v, o, x)| i.get_output_derivatives(v, o, x))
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
    with_arrays::<Instance<M>, _>(c, function, arrays, |i, (u, k, s, out)| match adjoint {
        true => i.get_adjoint_derivative(u, k, s, out),
        false => i.get_directional_derivative(u, k, s, out),
    })
}

/// A function this FMU does not offer, as its modelDescription says: fmi3Error with the reason.
pub unsafe fn unsupported<M: Model>(c: InstancePtr, function: &'static str, why: &str) -> Status {
    with::<Instance<M>>(c, function, |i| i.unsupported(why))
}

/// Model Exchange's functions on the host's array `p[0..n]` of states (or derivatives, or
/// nominals): NULL with a non-zero count is refused.
pub unsafe fn with_states<M, T>(
    c: InstancePtr,
    function: &'static str,
    (p, n): (*mut T, usize),
    f: impl FnOnce(&mut Instance<M>, &mut [T]) -> Status,
) -> Status
where
    M: Model + ContinuousStates,
{
    with_arrays::<Instance<M>, _>(c, function, || array_mut(p, n, "the array"), f)
}

pub unsafe fn set_continuous_states<M>(c: InstancePtr, x: *const f64, n: usize) -> Status
where
    M: Model + ContinuousStates,
{
    let f = "fmi3SetContinuousStates";
    let x = || array(x, n, "continuousStates[]");
    with_arrays::<Instance<M>, _>(c, f, x, |i, x| i.set_continuous_states(x, "continuousStates"))
}

/// fmi3UpdateDiscreteStates: every flag false (nothing discrete inside), no next event time.
pub unsafe fn update_discrete_states<M>(c: InstancePtr, flags: [*mut Boolean; 5], next_event_time: *mut f64) -> Status
where
    M: Model + ContinuousStates,
{
    const F: &str = "fmi3UpdateDiscreteStates";
    with::<Instance<M>>(c, F, |i| {
        if flags.iter().any(|p| p.is_null()) || next_event_time.is_null() {
            return i.fail("none of the six result pointers may be NULL");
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
{
    const F: &str = "fmi3CompletedIntegratorStep";
    with::<Instance<M>>(c, F, |i| {
        if enter_event.is_null() || terminate.is_null() {
            return i.fail("enterEventMode or terminateSimulation is NULL");
        }
        let status = i.completed_integrator_step();
        (*enter_event, *terminate) = (false, false);
        status
    })
}

/// fmi3GetNumberOf*: `count` through `out`.
pub unsafe fn number_of<M: Model>(c: InstancePtr, function: &'static str, out: *mut usize, count: usize) -> Status {
    with::<Instance<M>>(c, function, |i| match (out.as_mut(), i.count(count)) {
        (None, _) => i.fail("the result pointer is NULL"),
        (Some(out), Ok(n)) => {
            *out = n;
            Status::Ok
        }
        (Some(_), Err(status)) => status,
    })
}
