//! The glue between the FMI layer and the physics: which variable is which quantity. One
//! model type for the whole life, [`VehicleCargo`]: its parameters, what the host moves
//! ([`Drive`]) and the simulation ([`motion`]), which before the run is the equilibrium the run
//! would start from. The answers differ before and in the run only where the physics does:
//! before, the equilibrium follows the inputs and the parameters; in the run, the state is the
//! run's own.

mod configuration;
mod derivatives;
mod enumerations;
mod motion;
mod parameters;
mod states;
pub mod variables;

use crate::fmi::{Model, ModelResult, Outcome, Reader, Values, Variable, Writer};
use crate::model::adaptive;
use crate::model::{Inputs, Integrator, Params, Suspension, Valves, OPEN};
use enumerations::{enumeration, integrator, item, levelling, model_type, suspension};
use motion::{Group, Motion, GROUPS};
use parameters::{real_parameter, real_value};
use variables::{vr, GUID, STATES, VARIABLES};

/// The road inputs, in q1–q4 order, their velocities for the tyre damping, and the two orifice
/// openings.
const INPUTS: [u32; 4] = [vr::Q1, vr::Q2, vr::Q3, vr::Q4];
pub(super) const ROAD_VELOCITIES: [u32; 4] = [vr::Q1_VEL, vr::Q2_VEL, vr::Q3_VEL, vr::Q4_VEL];
const VALVES: [u32; 2] = [vr::VALVE_RL, vr::VALVE_RR];

/// The calculated parameters of the static wheel loads, q1–q4 order.
const STATIC_WHEEL_LOADS: [u32; 4] =
    [vr::STATIC_WHEEL_LOAD_FL, vr::STATIC_WHEEL_LOAD_FR, vr::STATIC_WHEEL_LOAD_RL, vr::STATIC_WHEEL_LOAD_RR];

/// How far P10 may be from P10_static (as a fraction of it) before initialization warns.
const P10_TOLERANCE: f64 = 0.05;

/// A stability-bounded adaptive step below this (s) is warned of at initialization: 1e5 steps
/// per simulated second, about half a second of work at the nonlinear mode's cost per step.
const STIFF_STEP: f64 = 1e-5;

/// What the host moves besides the parameters: the road inputs, their pending derivatives, the
/// road velocities and the orifice openings.
#[derive(Clone, Copy)]
pub(super) struct Drive {
    inputs: Inputs,
    /// Input derivatives set for the next step only (first-order hold).
    slopes: Inputs,
    /// The inputs `q1_vel`…`q4_vel`: with the input derivatives, the road velocity the tyre
    /// damping sees (Model Exchange has no input derivatives, so it needs these); held over a
    /// step like the elevations without a slope.
    road_velocities: Inputs,
    /// The orifice openings set for the next step: the simulation takes them on when it next
    /// needs them (a step, an output derivative), so that setting both in one call visits no
    /// setting in between.
    valves: Valves,
}

impl Default for Drive {
    /// The road level, the orifices open.
    fn default() -> Self {
        Drive { inputs: Inputs::zeros(), slopes: Inputs::zeros(), road_velocities: Inputs::zeros(), valves: OPEN }
    }
}

impl Drive {
    /// The road velocity the tyre damping sees: the inputs' own and their pending slopes.
    fn road_rate(&self) -> Inputs {
        self.road_velocities + self.slopes
    }
}

/// The truck: parameters, drive, and the simulation of its current point.
#[derive(Clone)]
pub struct VehicleCargo {
    drive: Drive,
    stage: Stage,
}

/// Where the parameters are, and what the simulation is: the FMI layer's phase, as the model
/// needs it ([`Model::start`] moves it on).
#[derive(Clone)]
enum Stage {
    /// Before the run: the parameters (boxed: the simulation holds them in the run), and the
    /// equilibrium the run would start from (built when a value of it is first read, dropped by
    /// any change of the parameters or the drive).
    Configuring { params: Box<Params>, equilibrium: Option<Motion> },
    /// From the end of initialization on: the parameters are the simulation's.
    Running(Motion),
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

/// The simulation of the current point: the run's, or before it the equilibrium (built now if
/// a change dropped it). A free function, so that the drive can be borrowed beside it.
fn motion_of<'a>(stage: &'a mut Stage, drive: &Drive) -> ModelResult<&'a mut Motion> {
    match stage {
        Stage::Running(motion) => Ok(motion),
        Stage::Configuring { params, equilibrium } => {
            if equilibrium.is_none() {
                *equilibrium = Some(Motion::at_equilibrium(params, drive)?);
            }
            Ok(equilibrium.as_mut().expect("just built"))
        }
    }
}

impl VehicleCargo {
    fn params(&self) -> &Params {
        match &self.stage {
            Stage::Configuring { params, .. } => params,
            Stage::Running(motion) => motion.sim.params(),
        }
    }

    /// The drive changed: before the run the equilibrium follows it, in the run the values of
    /// the point are recomputed.
    fn moved(&mut self) {
        match &mut self.stage {
            Stage::Configuring { equilibrium, .. } => *equilibrium = None,
            Stage::Running(motion) => motion.invalidate(),
        }
    }

    /// A parameter changed by `set`: before the run the equilibrium follows it; in the run the
    /// simulation is retuned (from the next step on, the state continuous), or refuses it as
    /// it was (the FMI layer lets only tunable parameters change there).
    #[inline(never)]
    fn set_parameter(&mut self, set: impl FnOnce(&mut Params) -> ModelResult<()>) -> ModelResult<()> {
        match &mut self.stage {
            Stage::Configuring { params, equilibrium } => {
                set(params)?;
                *equilibrium = None;
                Ok(())
            }
            Stage::Running(motion) => {
                let mut params = motion.sim.params().clone();
                set(&mut params)?;
                motion.invalidate();
                motion.retune(params)
            }
        }
    }

    /// Every Real but an output of a point already observed.
    #[inline(never)]
    fn read_real(&mut self, vr: u32) -> ModelResult<f64> {
        let group = GROUPS.get(vr as usize).copied().unwrap_or(Group::Other);
        if group != Group::Other {
            return Ok(motion_of(&mut self.stage, &self.drive)?.value(group, vr, &self.drive));
        }
        let drive = &self.drive;
        if let Some(i) = input_index(vr) {
            return Ok(drive.inputs[i]);
        }
        if let Some(i) = road_velocity_index(vr) {
            return Ok(drive.road_velocities[i]);
        }
        if let Some(j) = valve_index(vr) {
            return Ok(drive.valves[j]);
        }
        if let Some(value) = real_value(self.params(), vr).or_else(|| calculated(self.params(), vr)) {
            return Ok(value);
        }
        match STATIC_WHEEL_LOADS.iter().position(|&v| v == vr) {
            Some(i) => {
                let sim = &motion_of(&mut self.stage, &self.drive)?.sim;
                Ok(sim.static_wheel_loads().ok_or("the static stiffness has no static equilibrium")?[i])
            }
            None => Err(format!("value reference {vr} is not a Real")),
        }
    }
}

impl Values for VehicleCargo {
    /// The stepping path (outputs already computed for this point) is small enough to inline
    /// into the FMI layer; everything else is in `read_real`.
    #[inline]
    fn get_real(&mut self, vr: u32) -> ModelResult<f64> {
        if let Stage::Running(motion) = &self.stage {
            if motion.valid[0] && GROUPS.get(vr as usize) == Some(&Group::Accelerations) {
                return Ok(motion.observed[vr as usize]);
            }
        }
        self.read_real(vr)
    }

    /// Inputs, the stepping path, are inlined; parameters go to their own.
    #[inline]
    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        if let Some(i) = input_index(vr) {
            self.drive.inputs[i] = value;
        } else if let Some(i) = road_velocity_index(vr) {
            self.drive.road_velocities[i] = value;
        } else if let Some(j) = valve_index(vr) {
            self.drive.valves[j] = value;
        } else if real_value(self.params(), vr) == Some(value) {
            // The value it has (a controller writing its output every step): nothing changes,
            // so no copy of the parameters to retune.
            return Ok(());
        } else {
            return self.set_parameter(|params| {
                *real_parameter(params, vr).ok_or_else(|| format!("value reference {vr} is not a parameter"))? = value;
                Ok(())
            });
        }
        self.moved();
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> ModelResult<i32> {
        enumeration(self.params(), vr)
    }

    /// The enumerations are fixed parameters: the FMI layer sets them before the run only.
    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult<()> {
        self.set_parameter(|params| {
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
        })
    }

    /// The derivative moves what the point reads of the road's rate (the wheel loads, the
    /// state derivatives): those values are recomputed.
    fn set_input_derivative(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        set_slope(&mut self.drive.slopes, vr, value)?;
        self.moved();
        Ok(())
    }

    fn output_derivative(&mut self, vr: u32) -> ModelResult<f64> {
        motion_of(&mut self.stage, &self.drive)?.output_rate(&self.drive, vr)
    }

    /// Before the run the equilibrium follows the inputs; in the run, about the current point
    /// with the states among the knowns ([`derivatives`]).
    fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], dv_known: &[f64]) -> ModelResult<Vec<f64>> {
        match &mut self.stage {
            Stage::Configuring { params, .. } => {
                derivatives::equilibrium_response(params, &self.drive, unknowns, knowns, dv_known)
            }
            Stage::Running(motion) => motion.directional_derivative(&self.drive, unknowns, knowns, dv_known),
        }
    }
}

impl Model for VehicleCargo {
    const GUID: &'static str = GUID;
    const VARIABLES: &'static [Variable] = &VARIABLES;
    const MODEL_EXCHANGE: bool = variables::MODEL_EXCHANGE;

    fn new() -> Self {
        VehicleCargo {
            drive: Drive::default(),
            stage: Stage::Configuring { params: Box::default(), equilibrium: None },
        }
    }

    /// The run starts at the equilibrium (the one already read, if any).
    fn start(&mut self) -> ModelResult<()> {
        motion_of(&mut self.stage, &self.drive)?;
        if let Stage::Configuring { equilibrium, .. } = &mut self.stage {
            let motion = equilibrium.take().expect("built above");
            self.stage = Stage::Running(motion);
        }
        Ok(())
    }

    /// Air springs whose P10 does not carry the load are stiffer or softer than the truck's
    /// (the paper sets P10 per load case, so it is not an error); and a parameter set so stiff
    /// that the explicit adaptive integrator will crawl (legal, but a host should hear it).
    fn warnings(&self) -> Vec<String> {
        let p = self.params();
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

    /// The FMI layer steps a running model only.
    fn do_step(&mut self, h: f64) -> Outcome<()> {
        let Stage::Running(motion) = &mut self.stage else {
            return Err("the run has not started".into());
        };
        motion.step(&mut self.drive, h)
    }

    /// The conditions of the mode's range that fail here for the first time in the run.
    fn news(&mut self) -> Vec<String> {
        match &mut self.stage {
            Stage::Running(motion) => motion.news(&self.drive),
            Stage::Configuring { .. } => Vec::new(),
        }
    }

    /// The parameters and the drive, then in the run its state.
    fn serialize(&self, out: &mut Writer, running: bool) {
        configuration::write(self.params(), &self.drive, out);
        if let (true, Stage::Running(motion)) = (running, &self.stage) {
            motion.write(out);
        }
    }

    fn deserialize(input: &mut Reader, running: bool) -> ModelResult<Self> {
        let (params, drive) = configuration::read(input)?;
        let stage = match running {
            true => Stage::Running(Motion::read(input, params, &drive)?),
            false => Stage::Configuring { params: Box::new(params), equilibrium: None },
        };
        Ok(VehicleCargo { drive, stage })
    }
}

/// The road input `vr` is, in q1–q4 order.
fn input_index(vr: u32) -> Option<usize> {
    INPUTS.iter().position(|&v| v == vr)
}

/// The road velocity `vr` is, in q1–q4 order.
fn road_velocity_index(vr: u32) -> Option<usize> {
    ROAD_VELOCITIES.iter().position(|&v| v == vr)
}

/// The index among the continuous states of the state `vr`, if it is one.
fn state_index(vr: u32) -> Option<usize> {
    STATES.iter().position(|s| s.state == vr)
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

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_nonlinear;
