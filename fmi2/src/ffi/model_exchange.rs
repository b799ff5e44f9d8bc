//! The unsafe boundary of Model Exchange's own functions: pointers and sizes checked, panics
//! caught, as for the rest of [the C boundary](super); the bodies are the core's.
#![allow(clippy::missing_safety_doc)]

use crate::instance::Instance;
use crate::types::*;
use fmi_core::ffi::with;
use fmi_core::ffi::{array, array_mut};
use fmi_core::{ContinuousStates, Model};

/// Runs `f` with the host's array `p[0..n]` (called `what`), failing the instance when it is NULL.
pub unsafe fn with_array<M, T>(
    c: Component,
    function: &'static str,
    (p, n, what): (*mut T, usize, &str),
    f: impl FnOnce(&mut Instance<M>, &mut [T]) -> Status,
) -> Status
where
    M: Model + ContinuousStates,
{
    with::<Instance<M>>(c, function, |i| match array_mut(p, n, what) {
        Ok(values) => f(i, values),
        Err(e) => i.fail(&e),
    })
}

pub unsafe fn new_discrete_states<M>(c: Component, info: *mut EventInfo) -> Status
where
    M: Model + ContinuousStates,
{
    with::<Instance<M>>(c, "fmi2NewDiscreteStates", |i| match info.as_mut() {
        Some(info) => i.new_discrete_states(info),
        None => i.fail("fmi2EventInfo is NULL"),
    })
}

pub unsafe fn completed_integrator_step<M>(c: Component, enter_event: *mut Boolean, terminate: *mut Boolean) -> Status
where
    M: Model + ContinuousStates,
{
    with::<Instance<M>>(c, "fmi2CompletedIntegratorStep", |i| match (enter_event.as_mut(), terminate.as_mut()) {
        (Some(enter_event), Some(terminate)) => {
            let status = i.completed_integrator_step();
            if status <= Status::Warning {
                (*enter_event, *terminate) = (FMI_FALSE, FMI_FALSE);
            }
            status
        }
        _ => i.fail("enterEventMode or terminateSimulation is NULL"),
    })
}

pub unsafe fn set_continuous_states<M>(c: Component, x: *const Real, n: usize) -> Status
where
    M: Model + ContinuousStates,
{
    with::<Instance<M>>(c, "fmi2SetContinuousStates", |i| match array(x, n, "x[]") {
        Ok(x) => i.set_continuous_states(x, "x"),
        Err(e) => i.fail(&e),
    })
}
