//! Directional derivatives through the glue: before the run the equilibrium follows the inputs
//! (the states are no knowns then); in the run they are taken about the current point, with
//! the states among the knowns (their part in `motion/state_knowns.rs`).

use super::motion::Motion;
use super::states::Point;
use super::variables::{vr, STATES, VARIABLES};
use super::{input_index, road_velocity_index, state_index, valve_index, Drive};
use crate::fmi::{Causality, ModelResult};
use crate::model::{Inputs, ModelType, Params};

/// Inputs' step of the central difference about a nonlinear point, m: the nonlinear outputs
/// are smooth in the inputs away from a contact change (the wheel loads are linear there), so
/// the difference's error is that of rounding, about 1e-16/1e-7 of the derivative.
pub(super) const NONLINEAR_PROBE: f64 = 1e-7;

/// The drive a probe moves: the inputs as they are, no pending derivatives.
fn probe(drive: &Drive) -> Drive {
    Drive { slopes: Inputs::zeros(), ..*drive }
}

/// Before the run, J·dv is the change of the unknowns when the inputs move by dv, the
/// equilibrium following them: from zero for the linear model, about the configured inputs for
/// the nonlinear one.
pub(super) fn equilibrium_response(
    params: &Params,
    drive: &Drive,
    unknowns: &[u32],
    knowns: &[u32],
    dv_known: &[f64],
) -> ModelResult<Vec<f64>> {
    let mut probe = probe(drive);
    let about = (params.model_type == ModelType::Nonlinear).then(|| Point {
        q: probe.inputs,
        q_vel: probe.road_velocities,
        ..Point::origin()
    });
    linear_response(unknowns, knowns, dv_known, about, |point| {
        if point.x.iter().any(|&v| v != 0.0) {
            return Err("the continuous states are knowns once the model runs, not before".into());
        }
        (probe.inputs, probe.road_velocities) = (point.q, point.q_vel);
        Ok(Motion::at_equilibrium(params, &probe)?.observe(&probe).to_vec())
    })
}

impl Motion {
    /// In the run, J·dv is the change of the unknowns when the inputs and the states move by
    /// dv. The linear model's from zero (the state's deviation at zero too): exact, not a
    /// difference quotient (of inputs, only the wheel loads and the accelerations of the wheels
    /// feed through). The nonlinear mode's about the current point (its current linearization:
    /// a wheel in the air has none), the states' part from its Jacobian (`state_response`).
    pub(super) fn directional_derivative(
        &mut self,
        drive: &Drive,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
    ) -> ModelResult<Vec<f64>> {
        let seeds: Vec<(usize, f64)> =
            knowns.iter().zip(dv_known).filter_map(|(&vr, &dv)| Some((state_index(vr)?, dv))).collect();
        if self.sim.nonlinear_model().is_some() && !seeds.is_empty() {
            let by_states = self.state_response(drive, unknowns, &seeds)?;
            let (others, dv): (Vec<u32>, Vec<f64>) =
                knowns.iter().zip(dv_known).filter(|(&vr, _)| state_index(vr).is_none()).unzip();
            let by_inputs = self.directional_derivative(drive, unknowns, &others, &dv)?;
            return Ok(by_states.iter().zip(by_inputs).map(|(a, b)| a + b).collect());
        }
        let (mut motion, mut probe) = (self.clone(), probe(drive));
        motion.sync_valves(&probe)?;
        let nonlinear = motion.sim.nonlinear_model().is_some();
        let about = nonlinear.then(|| Point { q: drive.inputs, q_vel: drive.road_velocities, ..Point::origin() });
        linear_response(unknowns, knowns, dv_known, about, |point: &Point| {
            (probe.inputs, probe.road_velocities) = (point.q, point.q_vel);
            if nonlinear {
                motion.invalidate();
            } else {
                let x = point.deviation(&motion.sim);
                motion.set_state(x.as_slice())?;
            }
            Ok(motion.observe(&probe).to_vec())
        })
    }
}

/// J·dv from the values `observe` gives at moved points (inputs, road velocities, state
/// deviations in the interface's units). For a linear map (`about` None): at the origin and at
/// dv, the seed scaled to unit size and the answer scaled back (linear, and a seed of any finite
/// size cannot overflow the probe). About a nonlinear point: the central difference of the unit
/// seed times NONLINEAR_PROBE. Calculated parameters do not depend on inputs.
fn linear_response(
    unknowns: &[u32],
    knowns: &[u32],
    dv_known: &[f64],
    about: Option<Point>,
    mut observe: impl FnMut(&Point) -> ModelResult<Vec<f64>>,
) -> ModelResult<Vec<f64>> {
    let scale = dv_known.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale == 0.0 {
        return Ok(vec![0.0; unknowns.len()]);
    }
    let mut seed = Point::origin();
    for (&vr, &dv) in knowns.iter().zip(dv_known) {
        // No output (nor the equilibrium, whose chambers are balanced) depends directly on
        // an orifice's opening: a valve's column of J is zero.
        if let Some(i) = input_index(vr) {
            seed.q[i] += dv / scale;
        } else if let Some(i) = road_velocity_index(vr) {
            seed.q_vel[i] += dv / scale;
        } else if let Some(k) = STATES.iter().position(|s| s.state == vr) {
            seed.x[k] += dv / scale;
        } else if valve_index(vr).is_none() {
            return Err(format!("value reference {vr} is not an input or a continuous state"));
        }
    }
    let (base, moved, step) = match about {
        None => (observe(&Point::origin())?, observe(&seed)?, 1.0),
        Some(at) => (
            observe(&at.moved(&seed, -NONLINEAR_PROBE))?,
            observe(&at.moved(&seed, NONLINEAR_PROBE))?,
            2.0 * NONLINEAR_PROBE,
        ),
    };
    let derivatives: Vec<f64> = unknowns
        .iter()
        .map(|&vr| match VARIABLES[vr as usize].causality {
            Causality::CalculatedParameter => 0.0,
            _ if vr == vr::OUT_OF_RANGE => 0.0, // piecewise constant
            _ => (moved[vr as usize] - base[vr as usize]) / step * scale,
        })
        .collect();
    match derivatives.iter().all(|d| d.is_finite()) {
        true => Ok(derivatives),
        false => Err("the directional derivative overflows for this seed".into()),
    }
}
