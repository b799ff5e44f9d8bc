//! The running half of VehicleCargo: a simulation and the outputs and locals of its current
//! point. Before the run, the configuring half keeps one of these at the equilibrium it would
//! start from, so that initial values are read the same way.

use super::parameters::{describe, real_parameter, real_value};
use super::states::{Point, Slot, SLOTS};
use super::variables::{vr, STATES, VARIABLES};
use super::Configuration;
use super::{calculated, enumeration, input_index, linear_response, road_velocity_index, set_slope, valve_index};
use super::{ACCELERATIONS, BODY_CORNER_VELOCITIES, COMPRESSIONS, COMPRESSION_RATES, DOF_LOCALS, INPUTS, MARGINS};
use super::{PRESSURES, SPRING_FORCES, STATIC_WHEEL_LOADS, WHEEL_LOADS};
use crate::fmi::{Causality, ModelError, ModelResult, Outcome, Reader, Running, Values, Writer};
use crate::model::nonlinear::EVENTS;
use crate::model::range::Monitor;
use crate::model::state_space::is_zero;
use crate::model::{dof, sensors, Inputs, Refusal, Simulation, StartError, Valves};

mod state_knowns;

/// The nonlinear mode's chamber temperatures (T1, T2 per rear side: also continuous states)
/// and the end stops' forces (q1–q4 order).
pub(super) const TEMPERATURES: [u32; 4] = [vr::T1_RL, vr::T2_RL, vr::T1_RR, vr::T2_RR];
const STOP_FORCES: [u32; 4] = [vr::STOP_FORCE_FL, vr::STOP_FORCE_FR, vr::STOP_FORCE_RL, vr::STOP_FORCE_RR];

/// Which values are computed together, when one of them is first read at a point: the
/// accelerations (what a step is usually read for), the other outputs, the locals.
#[derive(Clone, Copy, PartialEq)]
enum Group {
    Accelerations,
    Sensors,
    Locals,
    /// Computed when read (inputs, parameters): no cache.
    Other,
}

/// The group of every value reference.
const GROUPS: [Group; VARIABLES.len()] = {
    let mut groups = [Group::Other; VARIABLES.len()];
    let mut vr = 0;
    while vr < VARIABLES.len() {
        groups[vr] = match VARIABLES[vr].causality {
            Causality::Output => Group::Sensors,
            Causality::Local => Group::Locals,
            _ => Group::Other,
        };
        vr += 1;
    }
    let mut k = 0;
    while k < ACCELERATIONS.len() {
        groups[ACCELERATIONS[k].0 as usize] = Group::Accelerations;
        k += 1;
    }
    groups[vr::FLOOR_CARGO_ACC_Z as usize] = Group::Accelerations;
    groups
};

#[derive(Clone)]
pub struct Run {
    sim: Simulation,
    inputs: Inputs,
    /// Input derivatives set for the next step only (first-order hold).
    slopes: Inputs,
    /// The road velocities `q1_vel`…`q4_vel`, held like the elevations without a slope.
    road_velocities: Inputs,
    /// The orifice openings set for the next step: the simulation takes them on when it next
    /// needs them (a step, an output derivative), so that setting both in one call visits no
    /// setting in between.
    valves: Valves,
    /// Every output and local, indexed by value reference, for the current point (allocated
    /// once, so that reading outputs does not allocate).
    observed: Vec<f64>,
    /// Which groups in `observed` are those of the current point, by `Group as usize`.
    valid: [bool; 3],
    /// Whether the mode holds at the current point, and what of it has been logged (once per
    /// condition per run: a restored FMU state keeps it, a serialized one starts afresh).
    monitor: Monitor,
}

impl Run {
    /// At static equilibrium for the configuration's parameters and inputs.
    pub fn at_equilibrium(c: &Configuration) -> ModelResult<Run> {
        let sim = Simulation::at_equilibrium(c.params.clone(), &c.inputs).map_err(|e| match e {
            StartError::Parameter(e) => describe(e),
            StartError::Inputs(reason) => reason,
        })?;
        Self::on(sim, c)
    }

    /// `sim` run with the configuration's inputs and orifice openings.
    fn on(mut sim: Simulation, c: &Configuration) -> ModelResult<Run> {
        sim.set_valves(c.valves).map_err(describe)?;
        let monitor = Monitor::new(&sim);
        Ok(Run {
            monitor,
            sim,
            inputs: c.inputs,
            slopes: c.slopes,
            road_velocities: c.road_velocities,
            valves: c.valves,
            observed: vec![f64::NAN; VARIABLES.len()],
            valid: [false; 3],
        })
    }

    fn invalidate(&mut self) {
        self.valid = [false; 3];
    }

    /// The road velocity the tyre damping sees: the inputs' own and their pending slopes.
    fn road_rate(&self) -> Inputs {
        self.road_velocities + self.slopes
    }

    pub(super) fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// Replaces the simulation's state; the values of the point are then recomputed.
    pub(super) fn set_state(&mut self, x: &[f64]) -> Result<(), Refusal> {
        self.sim.set_state(x)?;
        self.invalidate();
        Ok(())
    }

    /// ẋ of the simulation at the current point, with the orifices set since.
    pub(super) fn state_rate(&mut self) -> ModelResult<nalgebra::DVector<f64>> {
        self.sync_valves()?;
        Ok(self.sim.state_rate(&self.inputs, &self.road_rate()))
    }

    /// The contacts' event functions at the current point.
    pub(super) fn events(&self, out: &mut [f64; EVENTS]) {
        self.sim.events(&self.inputs, &self.road_rate(), out);
    }

    /// `observed` with every output and local of the current point.
    pub fn observe(&mut self) -> &[f64] {
        for group in [Group::Accelerations, Group::Sensors, Group::Locals] {
            self.compute(group);
        }
        &self.observed
    }

    /// Computes `group` into `observed` unless it is current.
    fn compute(&mut self, group: Group) {
        if group == Group::Other || self.valid[group as usize] {
            return;
        }
        match group {
            Group::Accelerations => self.accelerations(),
            Group::Sensors => self.sensors(),
            _ => self.locals(),
        }
        self.valid[group as usize] = true;
    }

    fn accelerations(&mut self) {
        let values = &mut self.observed;
        let zdd = self.sim.sprung_accelerations(&self.inputs, &Inputs::zeros());
        for (vr, i) in ACCELERATIONS {
            values[vr as usize] = zdd[i - dof::SEAT];
        }
        values[vr::FLOOR_CARGO_ACC_Z as usize] =
            self.sim.floor_acc_under_cargo(zdd[dof::BODY_Z - dof::SEAT], zdd[dof::BODY_PITCH - dof::SEAT]);
    }

    /// The outputs a vehicle subsystem reads besides accelerations (docs/model.md, "Ports").
    fn sensors(&mut self) {
        let sim = &self.sim;
        let out_of_range = self.monitor.code(sim, &self.inputs, &self.road_rate());
        let values = &mut self.observed;
        let corners = [
            (COMPRESSIONS, sim.compressions()),
            (COMPRESSION_RATES, sim.compression_rates()),
            (BODY_CORNER_VELOCITIES, sim.body_corner_velocities()),
            (SPRING_FORCES, sim.spring_forces()),
            (WHEEL_LOADS, sim.wheel_loads(&self.inputs, &(self.road_velocities + self.slopes))),
            (STOP_FORCES, sim.stop_forces()),
        ];
        for (vrs, quantity) in corners {
            for (vr, value) in vrs.into_iter().zip(quantity.iter()) {
                values[vr as usize] = *value;
            }
        }
        for ((v1, v2), (p1, p2)) in PRESSURES.into_iter().zip(sim.pressures()) {
            values[v1 as usize] = p1;
            values[v2 as usize] = p2;
        }
        let [(t1_rl, t2_rl), (t1_rr, t2_rr)] = sim.temperatures();
        for (vr, t) in TEMPERATURES.into_iter().zip([t1_rl, t2_rl, t1_rr, t2_rr]) {
            values[vr as usize] = t;
        }
        for (vr, margin) in MARGINS.into_iter().zip(sim.cushion_margins()) {
            values[vr as usize] = margin;
        }
        values[vr::SEAT_ACC_Z_WK as usize] = sim.weighted_seat_acceleration();
        values[vr::OUT_OF_RANGE as usize] = out_of_range as f64;
    }

    /// The displacements and velocities, and the other states and derivatives that are locals
    /// (wheel accelerations, pressure rates, the weighting's states and their rates).
    fn locals(&mut self) {
        let x = self.sim.state();
        for (i, (z, v)) in DOF_LOCALS.into_iter().enumerate() {
            self.observed[z as usize] = x[i];
            self.observed[v as usize] = x[dof::N + i];
        }
        let xdot = self.sim.state_rate(&self.inputs, &self.road_rate());
        for (s, slot) in STATES.iter().zip(SLOTS) {
            for (vr, value) in [(s.state, slot.value(&self.sim, x)), (s.derivative, slot.rate(&self.sim, &xdot))] {
                if GROUPS[vr as usize] == Group::Locals {
                    self.observed[vr as usize] = value;
                }
            }
        }
    }

    /// Every Real but an output of a point already observed.
    #[inline(never)]
    fn read_real(&mut self, vr: u32) -> ModelResult<f64> {
        let group = GROUPS.get(vr as usize).copied().unwrap_or(Group::Other);
        if group != Group::Other {
            self.compute(group);
            return Ok(self.observed[vr as usize]);
        }
        if let Some(i) = input_index(vr) {
            return Ok(self.inputs[i]);
        }
        if let Some(i) = road_velocity_index(vr) {
            return Ok(self.road_velocities[i]);
        }
        if let Some(j) = valve_index(vr) {
            return Ok(self.valves[j]);
        }
        if let Some(i) = STATIC_WHEEL_LOADS.iter().position(|&v| v == vr) {
            let loads = self.sim.static_wheel_loads().ok_or("the static stiffness has no static equilibrium")?;
            return Ok(loads[i]);
        }
        let params = self.sim.params();
        calculated(params, vr)
            .or_else(|| real_value(params, vr))
            .ok_or_else(|| format!("value reference {vr} is not a Real"))
    }

    /// A tunable parameter: takes effect from the next step, the state stays continuous; the
    /// value it already has changes nothing.
    #[inline(never)]
    fn retune(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        // The value it has (a controller writing its output every step): no copy to compare.
        if real_value(self.sim.params(), vr) == Some(value) {
            return Ok(());
        }
        let mut params = self.sim.params().clone();
        let slot = real_parameter(&mut params, vr).ok_or_else(|| format!("value reference {vr} is not a parameter"))?;
        *slot = value;
        self.sim.retune(params).map_err(describe)
    }

    /// Gives the simulation the openings set since: the ones it has change nothing, a setting
    /// seen before reuses its model and discretizations.
    fn sync_valves(&mut self) -> ModelResult<()> {
        self.sim.set_valves(self.valves).map_err(describe)
    }

    /// The configuration this run was started from, and runs with now.
    pub fn configuration(&self) -> Configuration {
        Configuration {
            params: self.sim.params().clone(),
            inputs: self.inputs,
            slopes: self.slopes,
            road_velocities: self.road_velocities,
            valves: self.valves,
        }
    }

    /// The first time derivative of output `vr` with the pending input derivatives: every
    /// output is linear in the state and the road (the margins piecewise: at their lowest
    /// corner), so its derivative is the same map applied to (ẋ, q̇).
    pub fn output_rate(&mut self, vr: u32) -> ModelResult<f64> {
        self.sync_valves()?;
        let rate = self.road_rate();
        if let Some(&(_, i)) = ACCELERATIONS.iter().find(|(v, _)| *v == vr) {
            return Ok(self.sim.jerks(&self.inputs, &rate, &self.slopes)[i]);
        }
        if vr == vr::FLOOR_CARGO_ACC_Z {
            let jerks = self.sim.jerks(&self.inputs, &rate, &self.slopes);
            return Ok(self.sim.floor_acc_under_cargo(jerks[dof::BODY_Z], jerks[dof::BODY_PITCH]));
        }
        let (ss, xdot) = (self.sim.state_space(), self.sim.state_rate(&self.inputs, &rate));
        let corner = |vrs: [u32; 4], values: Inputs| vrs.iter().position(|&v| v == vr).map(|i| values[i]);
        let rate = corner(COMPRESSIONS, ss.compressions(&xdot))
            .or_else(|| corner(COMPRESSION_RATES, ss.compression_rates(&xdot)))
            .or_else(|| {
                let wheels = Inputs::from_fn(|i, _| xdot[dof::N + dof::WHEELS[i]]);
                corner(BODY_CORNER_VELOCITIES, wheels - ss.compression_rates(&xdot))
            })
            .or_else(|| corner(SPRING_FORCES, self.sim.spring_force_rates(&self.inputs, &rate)))
            .or_else(|| corner(WHEEL_LOADS, self.sim.wheel_load_rates(&self.inputs, &rate, &self.slopes)))
            .or_else(|| corner(STOP_FORCES, self.sim.stop_force_rates(&self.inputs, &rate)))
            .or_else(|| {
                let t = TEMPERATURES.iter().position(|&v| v == vr);
                t.map(|t| Slot::Temperature(t).rate(&self.sim, &xdot))
            })
            .or_else(|| {
                let pressures = ss.pressure_deviations(&xdot);
                let flat = [pressures[0].0, pressures[0].1, pressures[1].0, pressures[1].1];
                let vrs = [PRESSURES[0].0, PRESSURES[0].1, PRESSURES[1].0, PRESSURES[1].1];
                vrs.iter().position(|&v| v == vr).map(|i| flat[i])
            })
            .or_else(|| {
                let margins = sensors::cushion_margin_rates(self.sim.params(), self.sim.state(), &xdot);
                MARGINS.iter().position(|&v| v == vr).map(|i| margins[i])
            })
            .or_else(|| (vr == vr::SEAT_ACC_Z_WK).then(|| ss.weighted_seat_acceleration(&xdot)))
            .or_else(|| (vr == vr::OUT_OF_RANGE).then_some(0.0));
        rate.ok_or_else(|| format!("value reference {vr} is not an output"))
    }
}

impl Values for Run {
    /// The stepping path (outputs already computed for this point) is small enough to inline
    /// into the FMI layer; everything else is in `read_real`.
    #[inline]
    fn get_real(&mut self, vr: u32) -> ModelResult<f64> {
        if self.valid[0] && GROUPS.get(vr as usize) == Some(&Group::Accelerations) {
            return Ok(self.observed[vr as usize]);
        }
        self.read_real(vr)
    }

    /// Inputs, the stepping path, are inlined; valves and tunable parameters go to their own.
    #[inline]
    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        if let Some(i) = input_index(vr) {
            self.invalidate();
            self.inputs[i] = value;
            return Ok(());
        }
        self.invalidate();
        if let Some(i) = road_velocity_index(vr) {
            self.road_velocities[i] = value;
            return Ok(());
        }
        match valve_index(vr) {
            Some(j) => {
                self.valves[j] = value;
                Ok(())
            }
            None => self.retune(vr, value),
        }
    }

    fn get_integer(&mut self, vr: u32) -> ModelResult<i32> {
        enumeration(self.sim.params(), vr)
    }

    /// Enumerations are fixed parameters: the FMI layer refuses them during the run.
    fn set_integer(&mut self, vr: u32, _: i32) -> ModelResult<()> {
        Err(format!("value reference {vr} is fixed during the run"))
    }

    fn set_input_derivative(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        self.valid[1] = false;
        set_slope(&mut self.slopes, vr, value)
    }

    fn output_derivative(&mut self, vr: u32) -> ModelResult<f64> {
        self.output_rate(vr)
    }

    /// J·dv is the change of the unknowns when the inputs and the states move by dv. The linear
    /// model's from zero (the state's deviation at zero too): exact, not a difference quotient (of
    /// inputs, only the wheel loads and the accelerations of the wheels feed through). The
    /// nonlinear mode's about the current point (its current linearization: a wheel in the air
    /// has none), the states' part from its Jacobian ([`state_knowns`]).
    fn directional_derivative(&mut self, unknowns: &[u32], knowns: &[u32], dv_known: &[f64]) -> ModelResult<Vec<f64>> {
        let seeds: Vec<(usize, f64)> =
            knowns.iter().zip(dv_known).filter_map(|(&vr, &dv)| Some((state_knowns::state_index(vr)?, dv))).collect();
        if self.sim.nonlinear_model().is_some() && !seeds.is_empty() {
            let by_states = self.state_response(unknowns, &seeds)?;
            let (others, dv): (Vec<u32>, Vec<f64>) =
                knowns.iter().zip(dv_known).filter(|(&vr, _)| state_knowns::state_index(vr).is_none()).unzip();
            let by_inputs = self.directional_derivative(unknowns, &others, &dv)?;
            return Ok(by_states.iter().zip(by_inputs).map(|(a, b)| a + b).collect());
        }
        let mut probe = self.clone();
        probe.sync_valves()?;
        probe.slopes = Inputs::zeros();
        let nonlinear = probe.sim.nonlinear_model().is_some();
        let about = nonlinear.then(|| Point { q: self.inputs, q_vel: self.road_velocities, ..Point::origin() });
        linear_response(unknowns, knowns, dv_known, about, |point: &Point| {
            (probe.inputs, probe.road_velocities) = (point.q, point.q_vel);
            if nonlinear {
                probe.invalidate();
            } else {
                let x = point.deviation(probe.simulation());
                probe.set_state(x.as_slice())?;
            }
            Ok(probe.observe().to_vec())
        })
    }

    fn serialize(&self, out: &mut Writer) {
        self.configuration().write(out);
        out.f64s(self.sim.state().as_slice());
        out.f64(self.sim.next_step_size());
    }

    /// What `serialize` wrote, restored as it was: the state is read, not solved for.
    fn deserialize(input: &mut Reader) -> ModelResult<Self> {
        let configuration = Configuration::read(input)?;
        let x = input.f64s()?;
        let sim = Simulation::resume(configuration.params.clone(), &x, describe)
            .map_err(|e| format!("the serialized state: {e}"))?;
        let mut run = Run::on(sim, &configuration)?;
        run.sim.set_next_step_size(input.f64()?).map_err(|e| format!("the serialized state: {e}"))?;
        Ok(run)
    }
}

impl Running for Run {
    /// The road velocities, held over the step, act as their elevation equivalents (exact).
    /// An input extrapolated by its derivative is linear over the step, so it stays in its
    /// declared range when its end does; a step that would take it out is refused unchanged.
    /// A step that would leave the model's domain is discarded with the run as it was.
    fn do_step(&mut self, h: f64) -> Outcome<()> {
        for (i, &vr) in INPUTS.iter().enumerate() {
            let (v, end) = (&VARIABLES[vr as usize], self.inputs[i] + self.slopes[i] * h);
            if v.range_violation(end).is_some() {
                return Err(format!(
                    "{} would reach {end:?} m at the end of the step of {h:?} s (its derivative is {:?} m/s), outside {}",
                    v.name,
                    self.slopes[i],
                    v.expected()
                )
                .into());
            }
        }
        self.sync_valves()?;
        let q = match is_zero(&self.road_velocities) {
            true => self.inputs,
            false => self.inputs + self.sim.state_space().elevation_equivalent(&self.road_velocities),
        };
        let slopes = self.slopes;
        self.invalidate();
        self.slopes = Inputs::zeros();
        self.sim.step(h, &q, &slopes).map_err(|refusal| {
            self.slopes = slopes;
            match refusal {
                Refusal::OutsideDomain { reason, .. } => ModelError::discard(format!(
                    "{reason}; the state is as before the step (a shorter one may stay inside the model's domain)"
                )),
                Refusal::Other(reason) => reason.into(),
            }
        })
    }

    /// The conditions of the mode's range that fail here for the first time in the run.
    fn news(&mut self) -> Vec<String> {
        let rate = self.road_rate();
        self.monitor.news(&self.sim, &self.inputs, &rate)
    }
}
