//! The glue between the FMI layer and the physics: which variable is which quantity. The
//! configuring half ([`VehicleCargo`]: parameters, inputs, the equilibrium they give) is here,
//! the running half in [`run`]; the FMI layer holds one or the other.

mod enumerations;
mod parameters;
mod run;
mod states;
pub mod variables;

use crate::fmi::{Causality, Model, ModelResult, Reader, Values, Variable, Writer};
use crate::model::{adaptive, dof};
use crate::model::{Inputs, Integrator, ModelType, Params, Suspension, Valves, OPEN};
use enumerations::{
    enumeration, integrator, integrator_item, item, levelling, levelling_item, model_type, model_type_item, suspension,
    suspension_item,
};
use parameters::real_parameter;
use run::Run;
use states::Point;
use variables::{vr, GUID, REAL_PARAMETERS, STATES, VARIABLES};

/// The road inputs, in q1–q4 order, their velocities for the tyre damping, and the two orifice
/// openings.
const INPUTS: [u32; 4] = [vr::Q1, vr::Q2, vr::Q3, vr::Q4];
pub(super) const ROAD_VELOCITIES: [u32; 4] = [vr::Q1_VEL, vr::Q2_VEL, vr::Q3_VEL, vr::Q4_VEL];
const VALVES: [u32; 2] = [vr::VALVE_RL, vr::VALVE_RR];

/// Outputs that are one coordinate's acceleration.
const ACCELERATIONS: [(u32, usize); 10] = [
    (vr::FLOOR_ACC_Z, dof::BODY_Z),
    (vr::FLOOR_ACC_PITCH, dof::BODY_PITCH),
    (vr::FLOOR_ACC_ROLL, dof::BODY_ROLL),
    (vr::CARGO1_ACC_Z, dof::CARGO1_Z),
    (vr::CARGO1_ACC_PITCH, dof::CARGO1_PITCH),
    (vr::CARGO1_ACC_ROLL, dof::CARGO1_ROLL),
    (vr::CARGO2_ACC_Z, dof::CARGO2_Z),
    (vr::CARGO2_ACC_PITCH, dof::CARGO2_PITCH),
    (vr::CARGO2_ACC_ROLL, dof::CARGO2_ROLL),
    (vr::SEAT_ACC_Z, dof::SEAT),
];

// Every acceleration output is of a sprung degree of freedom, which are all that is computed.
const _: () = {
    let mut k = 0;
    while k < ACCELERATIONS.len() {
        assert!(ACCELERATIONS[k].1 >= dof::SEAT);
        k += 1;
    }
};

/// Displacement and velocity locals of each degree of freedom, in dof order.
const DOF_LOCALS: [(u32, u32); dof::N] = [
    (vr::WHEEL_FL_Z, vr::WHEEL_FL_Z_VEL),
    (vr::WHEEL_FR_Z, vr::WHEEL_FR_Z_VEL),
    (vr::WHEEL_RL_Z, vr::WHEEL_RL_Z_VEL),
    (vr::WHEEL_RR_Z, vr::WHEEL_RR_Z_VEL),
    (vr::SEAT_Z, vr::SEAT_Z_VEL),
    (vr::BODY_Z, vr::BODY_Z_VEL),
    (vr::BODY_PITCH, vr::BODY_PITCH_VEL),
    (vr::BODY_ROLL, vr::BODY_ROLL_VEL),
    (vr::CARGO1_Z, vr::CARGO1_Z_VEL),
    (vr::CARGO1_PITCH, vr::CARGO1_PITCH_VEL),
    (vr::CARGO1_ROLL, vr::CARGO1_ROLL_VEL),
    (vr::CARGO2_Z, vr::CARGO2_Z_VEL),
    (vr::CARGO2_PITCH, vr::CARGO2_PITCH_VEL),
    (vr::CARGO2_ROLL, vr::CARGO2_ROLL_VEL),
];

/// The four-corner outputs (q1–q4 order) and calculated parameters.
const COMPRESSIONS: [u32; 4] = [vr::H_FL, vr::H_FR, vr::H_RL, vr::H_RR];
const COMPRESSION_RATES: [u32; 4] = [vr::H_FL_VEL, vr::H_FR_VEL, vr::H_RL_VEL, vr::H_RR_VEL];
const BODY_CORNER_VELOCITIES: [u32; 4] = [vr::BODY_FL_Z_VEL, vr::BODY_FR_Z_VEL, vr::BODY_RL_Z_VEL, vr::BODY_RR_Z_VEL];
const SPRING_FORCES: [u32; 4] = [vr::SPRING_FORCE_FL, vr::SPRING_FORCE_FR, vr::SPRING_FORCE_RL, vr::SPRING_FORCE_RR];
const WHEEL_LOADS: [u32; 4] = [vr::WHEEL_LOAD_FL, vr::WHEEL_LOAD_FR, vr::WHEEL_LOAD_RL, vr::WHEEL_LOAD_RR];
const STATIC_WHEEL_LOADS: [u32; 4] =
    [vr::STATIC_WHEEL_LOAD_FL, vr::STATIC_WHEEL_LOAD_FR, vr::STATIC_WHEEL_LOAD_RL, vr::STATIC_WHEEL_LOAD_RR];
const PRESSURES: [(u32, u32); 2] = [(vr::P1_RL, vr::P2_RL), (vr::P1_RR, vr::P2_RR)];
const MARGINS: [u32; 2] = [vr::CUSHION1_MARGIN, vr::CUSHION2_MARGIN];

/// How far P10 may be from P10_static (as a fraction of it) before initialization warns.
const P10_TOLERANCE: f64 = 0.05;

/// A stability-bounded adaptive step below this (s) is warned of at initialization: 1e5 steps
/// per simulated second, about half a second of work at the nonlinear mode's cost per step.
const STIFF_STEP: f64 = 1e-5;

/// What a run is started from: the parameters, the road inputs, their pending derivatives, the
/// road velocities and the orifice openings.
#[derive(Clone)]
pub struct Configuration {
    params: Params,
    inputs: Inputs,
    slopes: Inputs,
    /// The inputs `q1_vel`…`q4_vel`: with the input derivatives, the road velocity the tyre
    /// damping sees (Model Exchange has no input derivatives, so it needs these).
    road_velocities: Inputs,
    valves: Valves,
}

/// The configuring half: a configuration, and the equilibrium it gives (built when a value of
/// it is first read, dropped by any change).
#[derive(Clone)]
pub struct VehicleCargo {
    configuration: Configuration,
    equilibrium: Option<Run>,
}

impl Default for Configuration {
    /// Every parameter at its default, the road level, the orifices open.
    fn default() -> Self {
        Configuration {
            params: Params::default(),
            inputs: Inputs::zeros(),
            slopes: Inputs::zeros(),
            road_velocities: Inputs::zeros(),
            valves: OPEN,
        }
    }
}

/// The calculated parameter `vr`, if it is one that follows from the parameters alone.
fn calculated(params: &Params, vr: u32) -> Option<f64> {
    match vr {
        vr::P10_STATIC => Some(params.p10_static()),
        vr::P10_USED => Some(params.p10_used()),
        vr::IC_PITCH => Some(params.ic_pitch(0)),
        vr::IC_ROLL => Some(params.ic_roll(0)),
        vr::IC2_PITCH => Some(params.ic_pitch(1)),
        vr::IC2_ROLL => Some(params.ic_roll(1)),
        _ => None,
    }
}

impl Configuration {
    /// Parameters (Reals, then the enumerations in value-reference order), inputs, input
    /// derivatives, road velocities, valves.
    fn write(&self, out: &mut Writer) {
        let mut params = self.params.clone();
        let reals: Vec<f64> = real_parameters().map(|vr| *real_parameter(&mut params, vr).unwrap()).collect();
        out.f64s(&reals);
        out.u8(suspension_item(self.params.rear_suspension) as u8);
        out.u8(integrator_item(self.params.integrator) as u8);
        out.u8(levelling_item(self.params.levelling) as u8);
        out.u8(model_type_item(self.params.model_type) as u8);
        out.f64s(self.inputs.as_slice());
        out.f64s(self.slopes.as_slice());
        out.f64s(self.road_velocities.as_slice());
        out.f64s(&self.valves);
    }

    /// What `write` wrote, each value checked as fmi2Set* would check it.
    fn read(input: &mut Reader) -> ModelResult<Configuration> {
        let mut c = Configuration::default();
        let reals = input.f64s()?;
        if reals.len() != real_parameters().count() {
            return Err(format!(
                "the state holds {} parameters, this FMU has {}",
                reals.len(),
                real_parameters().count()
            ));
        }
        for (vr, value) in real_parameters().zip(reals) {
            let v = &VARIABLES[vr as usize];
            if !value.is_finite() || v.range_violation(value).is_some() {
                return Err(format!("the state holds {} = {value}, outside its range", v.name));
            }
            *real_parameter(&mut c.params, vr).unwrap() = value;
        }
        let rear = input.u8()? as i32;
        c.params.rear_suspension = suspension(item(rear, variables::SuspensionType::from_value)?);
        let scheme = input.u8()? as i32;
        c.params.integrator = integrator(item(scheme, variables::Integrator::from_value)?);
        let valve = input.u8()? as i32;
        c.params.levelling = levelling(item(valve, variables::Levelling::from_value)?);
        let model = input.u8()? as i32;
        c.params.model_type = model_type(item(model, variables::ModelType::from_value)?);
        c.inputs = four(&input.f64s()?)?;
        c.slopes = four(&input.f64s()?)?;
        c.road_velocities = four(&input.f64s()?)?;
        let valves = input.f64s()?;
        c.valves = valves.try_into().map_err(|v: Vec<f64>| format!("expected 2 valve openings, found {}", v.len()))?;
        let values = c.inputs.iter().chain(&c.road_velocities).chain(&c.valves);
        for (&vr, &value) in INPUTS.iter().chain(&ROAD_VELOCITIES).chain(&VALVES).zip(values) {
            let v = &VARIABLES[vr as usize];
            if !value.is_finite() || v.range_violation(value).is_some() {
                return Err(format!("the serialized state holds {} = {value}, outside {}", v.name, v.expected()));
            }
        }
        Ok(c)
    }
}

impl VehicleCargo {
    fn equilibrium(&mut self) -> ModelResult<&mut Run> {
        if self.equilibrium.is_none() {
            self.equilibrium = Some(Run::at_equilibrium(&self.configuration)?);
        }
        Ok(self.equilibrium.as_mut().unwrap())
    }

    /// A parameter, checked by the physics with the rest of the set when the run starts.
    fn set_parameter(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        let slot = real_parameter(&mut self.configuration.params, vr)
            .ok_or_else(|| format!("value reference {vr} is not a parameter"))?;
        *slot = value;
        Ok(())
    }
}

impl Values for VehicleCargo {
    fn get_real(&mut self, vr: u32) -> ModelResult<f64> {
        let c = &mut self.configuration;
        if let Some(i) = input_index(vr) {
            return Ok(c.inputs[i]);
        }
        if let Some(i) = road_velocity_index(vr) {
            return Ok(c.road_velocities[i]);
        }
        if let Some(j) = valve_index(vr) {
            return Ok(c.valves[j]);
        }
        if let Some(value) = real_parameter(&mut c.params, vr) {
            return Ok(*value);
        }
        match calculated(&c.params, vr) {
            Some(value) => Ok(value),
            None => self.equilibrium()?.get_real(vr),
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        self.equilibrium = None;
        if let Some(i) = input_index(vr) {
            self.configuration.inputs[i] = value;
            return Ok(());
        }
        if let Some(i) = road_velocity_index(vr) {
            self.configuration.road_velocities[i] = value;
            return Ok(());
        }
        if let Some(j) = valve_index(vr) {
            self.configuration.valves[j] = value;
            return Ok(());
        }
        self.set_parameter(vr, value)
    }

    fn get_integer(&mut self, vr: u32) -> ModelResult<i32> {
        enumeration(&self.configuration.params, vr)
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult<()> {
        self.equilibrium = None;
        let params = &mut self.configuration.params;
        match vr {
            vr::REARSUSPENSION => {
                params.rear_suspension = suspension(item(value, variables::SuspensionType::from_value)?)
            }
            vr::INTEGRATOR => params.integrator = integrator(item(value, variables::Integrator::from_value)?),
            vr::LEVELLING => params.levelling = levelling(item(value, variables::Levelling::from_value)?),
            vr::MODELTYPE => params.model_type = model_type(item(value, variables::ModelType::from_value)?),
            _ => return Err(format!("value reference {vr} is not an Integer")),
        }
        Ok(())
    }

    fn set_input_derivative(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        self.equilibrium = None;
        set_slope(&mut self.configuration.slopes, vr, value)
    }

    fn output_derivative(&mut self, vr: u32) -> ModelResult<f64> {
        self.equilibrium()?.output_rate(vr)
    }

    /// J·dv is the change of the unknowns when the inputs move by dv, the equilibrium following
    /// them: from zero for the linear model, about the configured inputs for the nonlinear one
    /// (the states are no knowns before the run).
    fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], dv_known: &[f64]) -> ModelResult<Vec<f64>> {
        let mut probe = self.configuration.clone();
        probe.slopes = Inputs::zeros();
        let about = (probe.params.model_type == ModelType::Nonlinear).then(|| Point {
            q: probe.inputs,
            q_vel: probe.road_velocities,
            ..Point::origin()
        });
        linear_response(unknowns, knowns, dv_known, about, |point| {
            if point.x.iter().any(|&v| v != 0.0) {
                return Err("the continuous states are knowns once the model runs, not before".into());
            }
            (probe.inputs, probe.road_velocities) = (point.q, point.q_vel);
            Ok(Run::at_equilibrium(&probe)?.observe().to_vec())
        })
    }

    fn serialize(&self, out: &mut Writer) {
        self.configuration.write(out);
    }

    fn deserialize(input: &mut Reader) -> ModelResult<Self> {
        Ok(VehicleCargo { configuration: Configuration::read(input)?, equilibrium: None })
    }
}

impl Model for VehicleCargo {
    const GUID: &'static str = GUID;
    const VARIABLES: &'static [Variable] = &VARIABLES;
    const MODEL_EXCHANGE: bool = variables::MODEL_EXCHANGE;
    type Running = Run;

    fn new() -> Self {
        VehicleCargo { configuration: Configuration::default(), equilibrium: None }
    }

    fn start(&mut self) -> ModelResult<Run> {
        match self.equilibrium.take() {
            Some(run) => Ok(run),
            None => Run::at_equilibrium(&self.configuration),
        }
    }

    /// Air springs whose P10 does not carry the load are stiffer or softer than the truck's
    /// (the paper sets P10 per load case, so it is not an error); and a parameter set so stiff
    /// that the explicit adaptive integrator will crawl (legal, but a host should hear it).
    fn warnings(&self) -> Vec<String> {
        let p = &self.configuration.params;
        let mut warnings = Vec::new();
        let mismatch = p.p10_mismatch();
        if p.rear_suspension == Suspension::Air && !p.levelling && mismatch.abs() > P10_TOLERANCE {
            warnings.push(format!(
                "P10 = {} Pa is {:.1} % {} P10_static = {:.0} Pa, the pressure that carries the static rear load \
                 (Mc = {} kg): the air springs run as for another load; set P10 to P10_static or levelling = on",
                p.p10,
                100.0 * mismatch.abs(),
                if mismatch < 0.0 { "below" } else { "above" },
                p.p10_static(),
                p.mc,
            ));
        }
        if p.integrator == Integrator::Adaptive {
            if let Some(step) = adaptive::stability_step(p).filter(|&step| step < STIFF_STEP) {
                warnings.push(format!(
                    "the fastest mode of this parameter set bounds the adaptive integrator's steps near {step:.1e} s \
                     (about {:.0e} steps per simulated second: it is explicit), so each step will be slow; \
                     a very light mass on a stiff spring or damper, or a very small RF, does that",
                    1.0 / step
                ));
            }
        }
        // VEHICLECARGO_KERNEL set to a path this CPU cannot run (the widest it can runs instead).
        warnings.extend(crate::model::kernels::complaint().map(str::to_owned));
        warnings
    }
}

/// Inputs' step of the central difference about a nonlinear point, m: the nonlinear outputs
/// are smooth in the inputs away from a contact change (the wheel loads are linear there), so
/// the difference's error is that of rounding, about 1e-16/1e-7 of the derivative.
const NONLINEAR_PROBE: f64 = 1e-7;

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

/// The Real parameters, in value-reference order (the layout of a serialized state).
fn real_parameters() -> impl Iterator<Item = u32> {
    REAL_PARAMETERS.iter().map(|&(vr, _, _)| vr)
}

/// The road input `vr` is, in q1–q4 order.
fn input_index(vr: u32) -> Option<usize> {
    INPUTS.iter().position(|&v| v == vr)
}

/// The road velocity `vr` is, in q1–q4 order.
fn road_velocity_index(vr: u32) -> Option<usize> {
    ROAD_VELOCITIES.iter().position(|&v| v == vr)
}

/// The orifice `vr` opens (0 rear-left, 1 rear-right).
fn valve_index(vr: u32) -> Option<usize> {
    VALVES.iter().position(|&v| v == vr)
}

/// An input derivative: first-order hold for a road input. The orifices and the road
/// velocities are held over each step, so their derivatives are accepted and have no effect.
fn set_slope(slopes: &mut Inputs, vr: u32, value: f64) -> ModelResult<()> {
    match input_index(vr) {
        Some(i) => slopes[i] = value,
        None if valve_index(vr).is_some() || road_velocity_index(vr).is_some() => {}
        None => return Err(format!("value reference {vr} is not an input")),
    }
    Ok(())
}

fn four(values: &[f64]) -> ModelResult<Inputs> {
    match values.len() {
        4 => Ok(Inputs::from_column_slice(finite(values)?)),
        n => Err(format!("expected 4 input values in the state, found {n}")),
    }
}

/// Refuses restored numbers that are not finite (a hostile or corrupted blob with a valid
/// checksum must not make the model run on NaN).
fn finite(values: &[f64]) -> ModelResult<&[f64]> {
    match values.iter().all(|v| v.is_finite()) {
        true => Ok(values),
        false => Err("the serialized state holds numbers that are not finite".into()),
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_nonlinear;
