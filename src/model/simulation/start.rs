//! Why a simulation cannot start, and whom to blame when the nonlinear model does not balance.

use crate::model::dof::N;
use crate::model::nonlinear::Nonlinear;
use crate::model::params::{ParamError, Params};
use crate::model::state_space::{Inputs, StateSpace};
use std::fmt;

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
