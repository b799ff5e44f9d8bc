//! The glue between the FMI layer and the physics: which variable is which quantity.

pub mod variables;

use crate::fmi::{Model, ModelResult, Variable};
use crate::model::dof;
use crate::model::{Inputs, Integrator, Params, Simulation, Suspension};
use variables::{real_parameter, vr, GUID, VARIABLES};

const INPUTS: [u32; 4] = [vr::Q1, vr::Q2, vr::Q3, vr::Q4];

/// Outputs that are one coordinate's acceleration.
const ACCELERATIONS: [(u32, usize); 9] = [
    (vr::FLOOR_ACC_Z, dof::BODY_Z),
    (vr::FLOOR_ACC_PITCH, dof::BODY_PITCH),
    (vr::FLOOR_ACC_ROLL, dof::BODY_ROLL),
    (vr::CARGO1_ACC_Z, dof::CARGO1_Z),
    (vr::CARGO1_ACC_PITCH, dof::CARGO1_PITCH),
    (vr::CARGO1_ACC_ROLL, dof::CARGO1_ROLL),
    (vr::CARGO2_ACC_Z, dof::CARGO2_Z),
    (vr::CARGO2_ACC_PITCH, dof::CARGO2_PITCH),
    (vr::CARGO2_ACC_ROLL, dof::CARGO2_ROLL),
];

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

const COMPRESSIONS: [u32; 4] = [vr::H_FL, vr::H_FR, vr::H_RL, vr::H_RR];
const PRESSURES: [(u32, u32); 2] = [(vr::P1_RL, vr::P2_RL), (vr::P1_RR, vr::P2_RR)];

#[derive(Clone)]
pub struct VehicleCargo {
    params: Params,
    inputs: Inputs,
    /// Built at the end of initialization (or earlier, when a value is read in initialization
    /// mode); dropped while parameters or inputs may still move the equilibrium.
    sim: Option<Simulation>,
    running: bool,
    /// Every output and local, indexed by value reference, for the current point.
    observed: Option<Vec<f64>>,
}

fn enum_value<T: PartialEq>(value: T, items: [T; 2]) -> i32 {
    items.iter().position(|i| *i == value).unwrap() as i32 + 1
}

impl VehicleCargo {
    fn simulation(&mut self) -> ModelResult<&mut Simulation> {
        if self.sim.is_none() {
            let sim = Simulation::at_equilibrium(self.params.clone(), &self.inputs).map_err(|e| e.to_string())?;
            self.sim = Some(sim);
        }
        Ok(self.sim.as_mut().unwrap())
    }

    /// Something changed the current point: before the run it also moves the equilibrium.
    fn invalidate(&mut self) {
        self.observed = None;
        if !self.running {
            self.sim = None;
        }
    }

    fn observe(&mut self) -> ModelResult<&[f64]> {
        if self.observed.is_none() {
            let q = self.inputs;
            let sim = self.simulation()?;
            let mut values = vec![f64::NAN; VARIABLES.len()];
            let zdd = sim.accelerations(&q, &Inputs::zeros());
            for (vr, i) in ACCELERATIONS {
                values[vr as usize] = zdd[i];
            }
            values[vr::FLOOR_CARGO_ACC_Z as usize] = sim.floor_acc_under_cargo(&zdd);
            let x = sim.state();
            for (i, (z, v)) in DOF_LOCALS.into_iter().enumerate() {
                values[z as usize] = x[i];
                values[v as usize] = x[dof::N + i];
            }
            for (vr, h) in COMPRESSIONS.into_iter().zip(sim.compressions().iter()) {
                values[vr as usize] = *h;
            }
            for ((v1, v2), (p1, p2)) in PRESSURES.into_iter().zip(sim.pressures()) {
                values[v1 as usize] = p1;
                values[v2 as usize] = p2;
            }
            self.observed = Some(values);
        }
        Ok(self.observed.as_deref().unwrap())
    }
}

impl Model for VehicleCargo {
    const GUID: &'static str = GUID;
    const VARIABLES: &'static [Variable] = &VARIABLES;

    fn new() -> Self {
        VehicleCargo { params: Params::default(), inputs: Inputs::zeros(), sim: None, running: false, observed: None }
    }

    fn get_real(&mut self, vr: u32) -> ModelResult<f64> {
        if let Some(i) = INPUTS.iter().position(|&v| v == vr) {
            return Ok(self.inputs[i]);
        }
        if let Some(value) = real_parameter(&mut self.params, vr) {
            return Ok(*value);
        }
        match vr {
            vr::P10_STATIC => Ok(self.params.p10_static()),
            vr::IC_PITCH => Ok(self.params.ic_pitch()),
            vr::IC_ROLL => Ok(self.params.ic_roll()),
            _ => Ok(self.observe()?[vr as usize]),
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        self.invalidate();
        if let Some(i) = INPUTS.iter().position(|&v| v == vr) {
            self.inputs[i] = value;
            return Ok(());
        }
        let mut params = self.params.clone();
        let slot = real_parameter(&mut params, vr).ok_or_else(|| format!("value reference {vr} is not a parameter"))?;
        *slot = value;
        if let Some(sim) = self.sim.as_mut() {
            // A tunable parameter during the run: takes effect from the next step.
            sim.retune(params.clone()).map_err(|e| e.to_string())?;
        }
        self.params = params;
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> ModelResult<i32> {
        match vr {
            vr::REARSUSPENSION => Ok(enum_value(self.params.rear_suspension, [Suspension::Air, Suspension::Leaf])),
            vr::INTEGRATOR => Ok(enum_value(self.params.integrator, [Integrator::Exact, Integrator::Rk4])),
            _ => Err(format!("value reference {vr} is not an Integer")),
        }
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult<()> {
        self.invalidate();
        match (vr, value) {
            (vr::REARSUSPENSION, 1) => self.params.rear_suspension = Suspension::Air,
            (vr::REARSUSPENSION, 2) => self.params.rear_suspension = Suspension::Leaf,
            (vr::INTEGRATOR, 1) => self.params.integrator = Integrator::Exact,
            (vr::INTEGRATOR, 2) => self.params.integrator = Integrator::Rk4,
            _ => return Err(format!("value {value} is not valid for value reference {vr}")),
        }
        Ok(())
    }

    fn exit_initialization(&mut self) -> ModelResult<()> {
        self.simulation()?;
        self.running = true;
        Ok(())
    }

    fn do_step(&mut self, h: f64) -> ModelResult<()> {
        let q = self.inputs;
        self.observed = None;
        self.simulation()?.step(h, &q, &Inputs::zeros());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::{Causality, ValueType};

    /// The XML's start values are the physics defaults, so the FMU starts where it says.
    #[test]
    fn start_values_of_the_xml_are_the_models_defaults() {
        let mut m = VehicleCargo::new();
        for v in VARIABLES.iter().filter(|v| v.start.is_some()) {
            let actual = match v.value_type {
                ValueType::Real => m.get_real(v.vr).unwrap(),
                _ => m.get_integer(v.vr).unwrap() as f64,
            };
            assert_eq!(actual, v.start.unwrap(), "{}", v.name);
        }
    }

    #[test]
    fn every_variable_can_be_read() {
        let mut m = VehicleCargo::new();
        m.exit_initialization().unwrap();
        for v in VARIABLES.iter() {
            let value = match v.value_type {
                ValueType::Real => m.get_real(v.vr).unwrap(),
                _ => m.get_integer(v.vr).unwrap() as f64,
            };
            assert!(value.is_finite(), "{} = {value}", v.name);
        }
    }

    #[test]
    fn every_parameter_maps_to_its_own_field() {
        let mut m = VehicleCargo::new();
        let reals: Vec<_> = VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Parameter && v.value_type == ValueType::Real)
            .collect();
        for (k, v) in reals.iter().enumerate() {
            let value = v.min.unwrap() + (v.max.unwrap() - v.min.unwrap()) * (k as f64 + 1.0) / 1000.0;
            m.set_real(v.vr, value).unwrap();
        }
        for (k, v) in reals.iter().enumerate() {
            let value = v.min.unwrap() + (v.max.unwrap() - v.min.unwrap()) * (k as f64 + 1.0) / 1000.0;
            assert_eq!(m.get_real(v.vr).unwrap(), value, "{}", v.name);
        }
    }

    #[test]
    fn constant_road_offsets_keep_the_outputs_at_zero() {
        let mut m = VehicleCargo::new();
        for (i, vr) in INPUTS.into_iter().enumerate() {
            m.set_real(vr, 0.01 * (i as f64 + 1.0)).unwrap();
        }
        m.exit_initialization().unwrap();
        for _ in 0..100 {
            m.do_step(0.0025).unwrap();
        }
        for (vr, _) in ACCELERATIONS {
            assert!(m.get_real(vr).unwrap().abs() < 1e-9);
        }
    }
}
