//! VehicleCargo's simulation and the outputs and locals of its current point: the run's, and
//! before the run the equilibrium it would start from, so that initial values are read the
//! same way. What the host moves (inputs, their derivatives, the orifices) is the model's
//! [`Drive`], handed in.

use super::parameters::describe;
use super::states::{Slot, DOF_LOCALS, PRESSURES, SLOTS};
use super::variables::{vr, STATES, VARIABLES};
use super::{Drive, INPUTS};
use crate::fmi::{Causality, ModelError, ModelResult, Outcome, Reader, Writer};
use crate::model::nonlinear::EVENTS;
use crate::model::range::Monitor;
use crate::model::state_space::is_zero;
use crate::model::{dof, sensors, Inputs, Params, Refusal, Simulation, StartError};

mod state_knowns;

/// Outputs that are one coordinate's acceleration.
pub(super) const ACCELERATIONS: [(u32, usize); 10] = [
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

/// The four-corner outputs (q1–q4 order), and the cushions' margins.
const COMPRESSIONS: [u32; 4] = [vr::H_FL, vr::H_FR, vr::H_RL, vr::H_RR];
const COMPRESSION_RATES: [u32; 4] = [vr::H_FL_VEL, vr::H_FR_VEL, vr::H_RL_VEL, vr::H_RR_VEL];
const BODY_CORNER_VELOCITIES: [u32; 4] = [vr::BODY_FL_Z_VEL, vr::BODY_FR_Z_VEL, vr::BODY_RL_Z_VEL, vr::BODY_RR_Z_VEL];
const SPRING_FORCES: [u32; 4] = [vr::SPRING_FORCE_FL, vr::SPRING_FORCE_FR, vr::SPRING_FORCE_RL, vr::SPRING_FORCE_RR];
const WHEEL_LOADS: [u32; 4] = [vr::WHEEL_LOAD_FL, vr::WHEEL_LOAD_FR, vr::WHEEL_LOAD_RL, vr::WHEEL_LOAD_RR];
const MARGINS: [u32; 2] = [vr::CUSHION1_MARGIN, vr::CUSHION2_MARGIN];

/// The nonlinear mode's chamber temperatures (T1, T2 per rear side: also continuous states)
/// and the end stops' forces (q1–q4 order).
pub(super) const TEMPERATURES: [u32; 4] = [vr::T1_RL, vr::T2_RL, vr::T1_RR, vr::T2_RR];
const STOP_FORCES: [u32; 4] = [vr::STOP_FORCE_FL, vr::STOP_FORCE_FR, vr::STOP_FORCE_RL, vr::STOP_FORCE_RR];

/// Which values are computed together, when one of them is first read at a point: the
/// accelerations (what a step is usually read for: a step computes them), the other outputs,
/// the locals, and `out_of_range` (which the step's own range check leaves current: a master
/// that reads it with the accelerations pays for neither the check again nor the other outputs).
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Group {
    Accelerations,
    Sensors,
    Locals,
    Range,
    /// Computed when read (inputs, parameters): no cache.
    Other,
}

/// The group of every value reference.
pub(super) const GROUPS: [Group; VARIABLES.len()] = {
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
    groups[vr::OUT_OF_RANGE as usize] = Group::Range;
    groups
};

#[derive(Clone)]
pub(super) struct Motion {
    pub(super) sim: Simulation,
    /// Every output and local, indexed by value reference, for the current point (allocated
    /// once, so that reading outputs does not allocate).
    pub(super) observed: Vec<f64>,
    /// Which groups in `observed` are those of the current point, by `Group as usize`.
    pub(super) valid: [bool; 4],
    /// Whether the mode holds at the current point, and what of it has been logged (once per
    /// condition per run: a restored FMU state keeps it, a serialized one starts afresh).
    monitor: Monitor,
}

impl Motion {
    /// At static equilibrium for the parameters and the drive's inputs.
    pub(super) fn at_equilibrium(params: &Params, drive: &Drive) -> ModelResult<Motion> {
        let sim = Simulation::at_equilibrium(params.clone(), &drive.inputs).map_err(|e| match e {
            StartError::Parameter(e) => describe(e),
            StartError::Inputs(reason) => reason,
        })?;
        Self::on(sim, drive)
    }

    /// `sim` run with the drive's orifice openings.
    fn on(mut sim: Simulation, drive: &Drive) -> ModelResult<Motion> {
        sim.set_valves(drive.valves).map_err(describe)?;
        let monitor = Monitor::new(&sim);
        Ok(Motion { monitor, sim, observed: vec![f64::NAN; VARIABLES.len()], valid: [false; 4] })
    }

    /// A saved run as [`Motion::write`] wrote it, restored as it was: the state is read, not
    /// solved for.
    pub(super) fn read(input: &mut Reader, params: Params, drive: &Drive) -> ModelResult<Motion> {
        let x = input.f64s()?;
        let sim = Simulation::resume(params, &x, describe).map_err(|e| format!("the serialized state: {e}"))?;
        let mut motion = Motion::on(sim, drive)?;
        motion.sim.set_next_step_size(input.f64()?).map_err(|e| format!("the serialized state: {e}"))?;
        Ok(motion)
    }

    /// The state and the adaptive integrator's next step size.
    pub(super) fn write(&self, out: &mut Writer) {
        out.f64s(self.sim.state().as_slice());
        out.f64(self.sim.next_step_size());
    }

    pub(super) fn invalidate(&mut self) {
        self.valid = [false; 4];
    }

    /// Replaces the simulation's state; the values of the point are then recomputed.
    pub(super) fn set_state(&mut self, x: &[f64]) -> Result<(), Refusal> {
        self.sim.set_state(x)?;
        self.invalidate();
        Ok(())
    }

    /// ẋ of the simulation at the current point, with the orifices set since.
    pub(super) fn state_rate(&mut self, drive: &Drive) -> ModelResult<nalgebra::DVector<f64>> {
        self.sync_valves(drive)?;
        Ok(self.sim.state_rate(&drive.inputs, &drive.road_rate()))
    }

    /// The contacts' event functions at the current point.
    pub(super) fn events(&self, drive: &Drive, out: &mut [f64; EVENTS]) {
        self.sim.events(&drive.inputs, &drive.road_rate(), out);
    }

    /// `observed` with every output and local of the current point.
    pub(super) fn observe(&mut self, drive: &Drive) -> &[f64] {
        for group in [Group::Accelerations, Group::Sensors, Group::Locals, Group::Range] {
            self.compute(group, drive);
        }
        &self.observed
    }

    /// Value `vr` of group `group` (not `Other`) at the current point.
    pub(super) fn value(&mut self, group: Group, vr: u32, drive: &Drive) -> f64 {
        self.compute(group, drive);
        self.observed[vr as usize]
    }

    /// Computes `group` into `observed` unless it is current.
    fn compute(&mut self, group: Group, drive: &Drive) {
        if group == Group::Other || self.valid[group as usize] {
            return;
        }
        match group {
            Group::Accelerations => self.accelerations(drive),
            Group::Sensors => self.sensors(drive),
            Group::Range => {
                let code = self.monitor.code(&self.sim, &drive.inputs, &drive.road_rate());
                self.observed[vr::OUT_OF_RANGE as usize] = code as f64;
            }
            _ => self.locals(drive),
        }
        self.valid[group as usize] = true;
    }

    fn accelerations(&mut self, drive: &Drive) {
        let values = &mut self.observed;
        let zdd = self.sim.sprung_accelerations(&drive.inputs, &Inputs::zeros());
        for (vr, i) in ACCELERATIONS {
            values[vr as usize] = zdd[i - dof::SEAT];
        }
        values[vr::FLOOR_CARGO_ACC_Z as usize] =
            self.sim.floor_acc_under_cargo(zdd[dof::BODY_Z - dof::SEAT], zdd[dof::BODY_PITCH - dof::SEAT]);
    }

    /// The outputs a vehicle subsystem reads besides accelerations (docs/model.md, "Ports").
    fn sensors(&mut self, drive: &Drive) {
        let sim = &self.sim;
        let values = &mut self.observed;
        let corners = [
            (COMPRESSIONS, sim.compressions()),
            (COMPRESSION_RATES, sim.compression_rates()),
            (BODY_CORNER_VELOCITIES, sim.body_corner_velocities()),
            (SPRING_FORCES, sim.spring_forces()),
            (WHEEL_LOADS, sim.wheel_loads(&drive.inputs, &drive.road_rate())),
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
    }

    /// The displacements and velocities, and the other states and derivatives that are locals
    /// (wheel accelerations, pressure rates, the weighting's states and their rates).
    fn locals(&mut self, drive: &Drive) {
        let x = self.sim.state();
        for (i, (z, v)) in DOF_LOCALS.into_iter().enumerate() {
            self.observed[z as usize] = x[i];
            self.observed[v as usize] = x[dof::N + i];
        }
        let xdot = self.sim.state_rate(&drive.inputs, &drive.road_rate());
        for (s, slot) in STATES.iter().zip(SLOTS) {
            for (vr, value) in [(s.state, slot.value(&self.sim, x)), (s.derivative, slot.rate(&self.sim, &xdot))] {
                if GROUPS[vr as usize] == Group::Locals {
                    self.observed[vr as usize] = value;
                }
            }
        }
    }

    /// A tunable parameter set: takes effect from the next step, the state stays continuous;
    /// the parameters it already has change nothing.
    #[inline(never)]
    pub(super) fn retune(&mut self, params: Params) -> ModelResult<()> {
        self.sim.retune(params).map_err(describe)
    }

    /// Gives the simulation the openings set since: the ones it has change nothing, a setting
    /// seen before reuses its model and discretizations.
    pub(super) fn sync_valves(&mut self, drive: &Drive) -> ModelResult<()> {
        self.sim.set_valves(drive.valves).map_err(describe)
    }

    /// The first time derivative of output `vr` with the pending input derivatives: every
    /// output is linear in the state and the road (the margins piecewise: at their lowest
    /// corner), so its derivative is the same map applied to (ẋ, q̇).
    pub(super) fn output_rate(&mut self, drive: &Drive, vr: u32) -> ModelResult<f64> {
        self.sync_valves(drive)?;
        let (inputs, slopes, rate) = (&drive.inputs, &drive.slopes, drive.road_rate());
        if let Some(&(_, i)) = ACCELERATIONS.iter().find(|(v, _)| *v == vr) {
            return Ok(self.sim.jerks(inputs, &rate, slopes)[i]);
        }
        if vr == vr::FLOOR_CARGO_ACC_Z {
            let jerks = self.sim.jerks(inputs, &rate, slopes);
            return Ok(self.sim.floor_acc_under_cargo(jerks[dof::BODY_Z], jerks[dof::BODY_PITCH]));
        }
        let (ss, xdot) = (self.sim.state_space(), self.sim.state_rate(inputs, &rate));
        let corner = |vrs: [u32; 4], values: Inputs| vrs.iter().position(|&v| v == vr).map(|i| values[i]);
        let rate = corner(COMPRESSIONS, ss.compressions(&xdot))
            .or_else(|| corner(COMPRESSION_RATES, ss.compression_rates(&xdot)))
            .or_else(|| {
                let wheels = Inputs::from_fn(|i, _| xdot[dof::N + dof::WHEELS[i]]);
                corner(BODY_CORNER_VELOCITIES, wheels - ss.compression_rates(&xdot))
            })
            .or_else(|| corner(SPRING_FORCES, self.sim.spring_force_rates(inputs, &rate)))
            .or_else(|| corner(WHEEL_LOADS, self.sim.wheel_load_rates(inputs, &rate, slopes)))
            .or_else(|| corner(STOP_FORCES, self.sim.stop_force_rates(inputs, &rate)))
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

    /// A step of the run. The road velocities, held over the step, act as their elevation
    /// equivalents (exact). An input extrapolated by its derivative is linear over the step, so
    /// it stays in its declared range when its end does; a step that would take it out, leave
    /// the model's domain or outrun the adaptive integrator's limits is discarded with the run
    /// as it was (a shorter one may do). The input derivatives hold for this step only.
    pub(super) fn step(&mut self, drive: &mut Drive, h: f64) -> Outcome<()> {
        // Without derivatives an input ends where it is, which its set (or a restored state)
        // already held to its range.
        let extrapolated = if is_zero(&drive.slopes) { &[][..] } else { &INPUTS[..] };
        for (i, &vr) in extrapolated.iter().enumerate() {
            let (v, end) = (&VARIABLES[vr as usize], drive.inputs[i] + drive.slopes[i] * h);
            if v.range_violation(end).is_some() {
                return Err(ModelError::discard(format!(
                    "{} would reach {end:?} m at the end of the step of {h:?} s (its derivative is {:?} m/s), outside {}; the run is as before the step (a shorter one keeps it inside)",
                    v.name,
                    drive.slopes[i],
                    v.expected()
                )));
            }
        }
        self.sync_valves(drive)?;
        let q = match is_zero(&drive.road_velocities) {
            true => drive.inputs,
            false => drive.inputs + self.sim.state_space().elevation_equivalent(&drive.road_velocities),
        };
        let slopes = drive.slopes;
        self.invalidate();
        drive.slopes = Inputs::zeros();
        self.sim.step(h, &q, &slopes).map_err(|refusal| {
            drive.slopes = slopes;
            match refusal {
                Refusal::OutsideDomain { reason, .. } => ModelError::discard(format!(
                    "{reason}; the state is as before the step (a shorter one may stay inside the model's domain)"
                )),
                Refusal::Unfinished(reason) => ModelError::discard(format!(
                    "{reason}; the state is as before the step (a shorter one may be finished)"
                )),
                Refusal::Other(reason) => reason.into(),
            }
        })?;
        // What a step is read for, computed with it: the same values a read would compute,
        // next to the product they follow. Measured through the C ABI: a step read for its
        // accelerations takes 6 % less time so, one read for nothing 16 % more.
        self.compute(Group::Accelerations, drive);
        Ok(())
    }

    /// The conditions of the mode's range that fail here for the first time in the run.
    /// The point's `out_of_range` is then current.
    pub(super) fn news(&mut self, drive: &Drive) -> Vec<String> {
        let code = self.value(Group::Range, vr::OUT_OF_RANGE, drive) as u32;
        self.monitor.news(code, &self.sim, &drive.inputs, &drive.road_rate())
    }
}
