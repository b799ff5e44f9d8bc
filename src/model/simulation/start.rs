//! How a simulation starts (at equilibrium, or resumed at a saved state), why it cannot, and
//! whom to blame when the nonlinear model does not balance.

use crate::model::dof::N;
use crate::model::nonlinear::Nonlinear;
use crate::model::params::{Integrator, ParamError, Params};
use crate::model::state_space::{Inputs, StateSpace, OPEN};
use std::fmt;

use super::Simulation;
use crate::model::refusal::Refusal;
use crate::model::rk4;
use nalgebra::DVector;
use std::sync::Arc;

impl Simulation {
    /// The state space `build` makes for a parameter set, if valid and the integrator can run it.
    pub(super) fn model(params: &Params, build: impl FnOnce() -> StateSpace) -> Result<Arc<StateSpace>, ParamError> {
        params.validate()?;
        let ss = build();
        if params.integrator == Integrator::Rk4 {
            rk4::check_stability(&ss, params.rk4_step)?;
        }
        Ok(Arc::new(ss))
    }

    /// Starts at static equilibrium for the road elevations q, with both orifices open.
    pub fn at_equilibrium(params: Params, q: &Inputs) -> Result<Self, StartError> {
        let ss = Self::model(&params, || StateSpace::new(&params, OPEN))?;
        let nonlinear = Self::nonlinear(&params)?;
        let linear = ss.equilibrium(q).ok_or_else(|| ParamError {
            name: "nu",
            value: params.nu,
            reason: format!(
                "with alpha = {} leaves the suspension without static stiffness: no equilibrium",
                params.alpha
            ),
        })?;
        let x = match &nonlinear {
            Some(model) => model
                .equilibrium(q, &linear.fixed_rows::<N>(0).into_owned())
                .map_err(|reason| no_equilibrium(&params, &ss, model, q, reason))?,
            None => linear,
        };
        Ok(Self::with(params, ss, nonlinear, x))
    }

    /// Resumes at state `x` (as [`Simulation::state`] gave it, checked as
    /// [`Simulation::set_state`] checks a host's), with both orifices open: what a saved state
    /// restores, without solving for an equilibrium it would throw away. `describe` words a
    /// refused parameter.
    pub fn resume(params: Params, x: &[f64], describe: impl Fn(ParamError) -> String) -> Result<Self, String> {
        let ss = Self::model(&params, || StateSpace::new(&params, OPEN)).map_err(&describe)?;
        let nonlinear = Self::nonlinear(&params).map_err(&describe)?;
        let n = nonlinear.as_ref().map_or(ss.states(), |model| model.states());
        let mut sim = Self::with(params, ss, nonlinear, DVector::zeros(n));
        sim.set_state(x).map_err(|e| match e {
            Refusal::OutsideDomain { states, reason } => format!("x[{}] = {}: {reason}", states[0], x[states[0]]),
            other => other.to_string(),
        })?;
        Ok(sim)
    }
}

/// Why a simulation cannot start.
#[derive(Clone, Debug, PartialEq)]
pub enum StartError {
    /// The parameter set, by the parameter at fault.
    Parameter(ParamError),
    /// The road inputs: the nonlinear model balances on a level road but not on this one.
    Inputs(String),
}

impl From<ParamError> for StartError {
    fn from(e: ParamError) -> Self {
        StartError::Parameter(e)
    }
}

impl fmt::Display for StartError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StartError::Parameter(e) => e.fmt(f),
            StartError::Inputs(reason) => f.write_str(reason),
        }
    }
}

impl std::error::Error for StartError {}

/// Whom to blame when the nonlinear model has no equilibrium for q: the inputs when it has one
/// on a level road (what P10 is set for), else P10.
pub(super) fn no_equilibrium(
    params: &Params,
    ss: &StateSpace,
    model: &Nonlinear,
    q: &Inputs,
    reason: String,
) -> StartError {
    let level =
        || model.equilibrium(&Inputs::zeros(), &ss.equilibrium(&Inputs::zeros())?.fixed_rows::<N>(0).into_owned()).ok();
    if q.iter().any(|&v| v != 0.0) && level().is_some() {
        let offsets: Vec<String> =
            q.iter().enumerate().filter(|(_, &v)| v != 0.0).map(|(i, v)| format!("q{} = {v} m", i + 1)).collect();
        return StartError::Inputs(format!(
            "the road inputs {} give the nonlinear model no static equilibrium to start from, though a level road does: {reason}",
            offsets.join(", ")
        ));
    }
    StartError::Parameter(ParamError {
        name: "p10",
        value: params.p10,
        reason: format!(
            "gives the nonlinear model no static equilibrium under gravity (P10_static = {:.0} Pa carries the load at h = 0): {reason}",
            params.p10_static()
        ),
    })
}
