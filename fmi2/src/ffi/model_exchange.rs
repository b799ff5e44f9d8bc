//! The unsafe boundary of Model Exchange's own functions: pointers and sizes checked, panics
//! caught, as for the rest of [the C boundary](super).
#![allow(clippy::missing_safety_doc)]

use super::{array, array_mut, with};
use crate::continuous::ContinuousStates;
use crate::instance::Instance;
use crate::types::*;
use crate::Model;

/// Runs `f` with the host's array `p[0..n]` (called `what`), failing the instance when it is NULL.
unsafe fn with_array<M, T>(
    c: Component,
    function: &str,
    (p, n, what): (*mut T, usize, &str),
    f: impl FnOnce(&mut Instance<M>, &mut [T]) -> Status,
) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    with::<M>(c, function, |i| match array_mut(p, n, what) {
        Ok(values) => f(i, values),
        Err(e) => i.fail(function, &e),
    })
}

pub unsafe fn enter_event_mode<M>(c: Component) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    with::<M>(c, "fmi2EnterEventMode", |i| i.enter_event_mode())
}

pub unsafe fn enter_continuous_time_mode<M>(c: Component) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    with::<M>(c, "fmi2EnterContinuousTimeMode", |i| i.enter_continuous_time_mode())
}

pub unsafe fn new_discrete_states<M>(c: Component, info: *mut EventInfo) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    const F: &str = "fmi2NewDiscreteStates";
    with::<M>(c, F, |i| match info.as_mut() {
        Some(info) => i.new_discrete_states(info),
        None => i.fail(F, "fmi2EventInfo is NULL"),
    })
}

pub unsafe fn completed_integrator_step<M>(c: Component, enter_event: *mut Boolean, terminate: *mut Boolean) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    const F: &str = "fmi2CompletedIntegratorStep";
    with::<M>(c, F, |i| match (enter_event.as_mut(), terminate.as_mut()) {
        (Some(enter_event), Some(terminate)) => match i.completed_integrator_step() {
            Ok((event, stop, status)) => {
                (*enter_event, *terminate) = (event as Boolean, stop as Boolean);
                status
            }
            Err(status) => status,
        },
        _ => i.fail(F, "enterEventMode or terminateSimulation is NULL"),
    })
}

pub unsafe fn set_time<M>(c: Component, t: Real) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    with::<M>(c, "fmi2SetTime", |i| i.set_time(t))
}

pub unsafe fn set_continuous_states<M>(c: Component, x: *const Real, n: usize) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    const F: &str = "fmi2SetContinuousStates";
    with::<M>(c, F, |i| match array(x, n, "x[]") {
        Ok(x) => i.set_continuous_states(x),
        Err(e) => i.fail(F, &e),
    })
}

pub unsafe fn get_continuous_states<M>(c: Component, x: *mut Real, n: usize) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    with_array::<M, _>(c, "fmi2GetContinuousStates", (x, n, "x[]"), |i, x| i.get_continuous_states(x))
}

pub unsafe fn get_derivatives<M>(c: Component, dx: *mut Real, n: usize) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    with_array::<M, _>(c, "fmi2GetDerivatives", (dx, n, "derivatives[]"), |i, dx| i.get_derivatives(dx))
}

pub unsafe fn get_nominals<M>(c: Component, nominals: *mut Real, n: usize) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    with_array::<M, _>(c, "fmi2GetNominalsOfContinuousStates", (nominals, n, "x_nominal[]"), |i, x| i.get_nominals(x))
}

pub unsafe fn get_event_indicators<M>(c: Component, z: *mut Real, n: usize) -> Status
where
    M: Model + ContinuousStates,
    M::Running: ContinuousStates,
{
    with_array::<M, _>(c, "fmi2GetEventIndicators", (z, n, "eventIndicators[]"), |i, z| i.get_event_indicators(z))
}
