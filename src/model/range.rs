//! Saying when the model no longer holds (docs/validity.md, "What the FMU checks"). The linear
//! model's equations need every cushion corner compressed, every tyre loaded, every corner in
//! its free travel, small angles and pressures near P10; the nonlinear mode's need only the
//! small angles (its gas laws, tyres, cushions and end stops hold the rest). The check reads values the state already has (a few comparisons per
//! step); only a condition met for the first time is described, once per run.

use super::dof;
use super::nonlinear::stops::EndStop;
use super::params::{ModelType, Suspension};
use super::sensors::{static_cushion_compressions, Footprint};
use super::simulation::Simulation;
use super::state_space::{mechanical, tyre_force, Inputs};

/// One condition of the mode's range; its value is its bit in the `out_of_range` output, so that
/// one failing condition reads as its own number and several as their sum.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Condition {
    /// A cushion corner has lifted off (a margin ≤ 0): the linear cushion pulls.
    CushionLiftOff = 1,
    /// A tyre carries no load (total wheel load ≤ 0): the linear tyre pulls.
    TyreLiftOff = 2,
    /// |pitch| or |roll| of the body or a cargo layer reaches [`LARGE_ANGLE`].
    LargeAngle = 4,
    /// A chamber's pressure is [`PRESSURE_BAND`]·P10 or more from P10.
    PressureFar = 8,
    /// A corner's compression passes its bump or rebound clearance: a real axle is on its
    /// stop there, which the linear model does not have.
    EndStop = 16,
}

impl Condition {
    pub const ALL: [Condition; 5] = [
        Condition::CushionLiftOff,
        Condition::TyreLiftOff,
        Condition::LargeAngle,
        Condition::PressureFar,
        Condition::EndStop,
    ];

    pub fn bit(self) -> u32 {
        self as u32
    }

    /// A short name (the sweeps' and `simulate`'s column of its share of time).
    pub fn name(self) -> &'static str {
        match self {
            Condition::CushionLiftOff => "cushion_lift_off",
            Condition::TyreLiftOff => "tyre_lift_off",
            Condition::LargeAngle => "large_angle",
            Condition::PressureFar => "pressure_far_from_P10",
            Condition::EndStop => "end_stop",
        }
    }

    /// The conditions of `code` (an `out_of_range` value), in order.
    pub fn of(code: u32) -> impl Iterator<Item = Condition> {
        Condition::ALL.into_iter().filter(move |c| code & c.bit() != 0)
    }
}

/// Where sin θ ≈ θ errs by 0.17 %, rad.
pub const LARGE_ANGLE: f64 = 0.1;
/// Where the linearized chamber pressure errs by about a percent, as a share of P10.
pub const PRESSURE_BAND: f64 = 0.2;

/// The angles checked, with their interface names.
const ANGLES: [(usize, &str); 6] = [
    (dof::BODY_PITCH, "body_pitch"),
    (dof::BODY_ROLL, "body_roll"),
    (dof::CARGO1_PITCH, "cargo1_pitch"),
    (dof::CARGO1_ROLL, "cargo1_roll"),
    (dof::CARGO2_PITCH, "cargo2_pitch"),
    (dof::CARGO2_ROLL, "cargo2_roll"),
];
const CORNERS: [&str; 4] = ["fl", "fr", "rl", "rr"];
const COMPRESSIONS: [&str; 4] = ["h_fl", "h_fr", "h_rl", "h_rr"];
const CUSHIONS: [&str; 2] = ["cushion1_margin", "cushion2_margin"];

/// The checks of one run: the limits it needs (computed once) and what it has reported.
#[derive(Clone, Debug)]
pub struct Monitor {
    /// The linear model's static tyre loads (N); None in the nonlinear mode, which checks
    /// angles only.
    linear: Option<Linear>,
    /// The conditions already described (a bit set).
    reported: u32,
}

#[derive(Clone, Debug)]
struct Linear {
    static_loads: Inputs,
    /// Each tyre's (stiffness, damping), q1–q4 order.
    tyres: [(f64, f64); 4],
    /// The cushions' static compressions (their margins at rest), and their footprint.
    static_margins: [f64; 2],
    footprint: Footprint,
    /// P10 the chambers run at, and whether there are any (air springs).
    p10: Option<f64>,
    /// The free travel of each corner (q1–q4 order) the parameters give the real truck.
    stops: [EndStop; 4],
    /// Each corner's compression as the sum over the nonzero entries of its geometry row: the
    /// compression the outputs give (to rounding) in a third of the dependent additions, as the
    /// check runs every step.
    compressions: [Taps; 4],
}

/// The nonzero entries (displacement, coefficient) of a suspension's geometry row, in order:
/// its wheel and the body's heave, pitch and roll at the corner (a zero arm leaves a zero
/// coefficient, which adds nothing). A fixed count, so that the sum unrolls.
#[derive(Clone, Copy, Debug)]
struct Taps([(usize, f64); Taps::MAX]);

impl Taps {
    const MAX: usize = 4;

    fn of(row: &[f64]) -> Self {
        let nonzero = || row.iter().enumerate().filter(|(_, c)| **c != 0.0);
        assert!(nonzero().count() <= Taps::MAX, "a corner's geometry has four terms");
        let mut taps = [(0, 0.0); Taps::MAX];
        for (tap, (i, &c)) in taps.iter_mut().zip(nonzero()) {
            *tap = (i, c);
        }
        Taps(taps)
    }

    fn apply(&self, z: &[f64; dof::N]) -> f64 {
        self.0.iter().map(|&(i, c)| c * z[i]).sum()
    }
}

impl Monitor {
    pub fn new(sim: &Simulation) -> Self {
        let p = sim.params();
        let front = EndStop { bump: p.bump_clearance_front, rebound: p.rebound_clearance_front };
        let rear = EndStop { bump: p.bump_clearance_rear, rebound: p.rebound_clearance_rear };
        let linear = (p.model_type == ModelType::Linear).then(|| Linear {
            static_loads: sim.static_wheel_loads().unwrap_or_else(Inputs::zeros),
            tyres: sim.state_space().tyres(),
            p10: (p.rear_suspension == Suspension::Air).then(|| p.p10_used()),
            stops: [front, front, rear, rear],
            static_margins: static_cushion_compressions(p),
            footprint: Footprint::of(p),
            compressions: sim.state_space().geometry.map(|row| Taps::of(row.as_slice())),
        });
        Monitor { linear, reported: 0 }
    }

    /// The failing conditions at the current point (inputs q moving at q_rate), as a bit set: 0
    /// while the mode holds. Every step asks, so each condition is a branch-free fold over
    /// values computed once in [`Monitor::new`].
    pub fn code(&self, sim: &Simulation, q: &Inputs, q_rate: &Inputs) -> u32 {
        let (z, v) = mechanical(sim.state().as_slice());
        let large = ANGLES.iter().fold(false, |any, &(i, _)| any | (z[i].abs() >= LARGE_ANGLE));
        let code = bit(large, Condition::LargeAngle);
        match &self.linear {
            Some(linear) => code | linear.code(sim, z, v, q, q_rate),
            None => code,
        }
    }

    /// What to tell the user at the current point: each failing condition not reported before,
    /// with the element and the value that fail it (then it is reported).
    pub fn news(&mut self, code: u32, sim: &Simulation, q: &Inputs, q_rate: &Inputs) -> Vec<String> {
        let new = code & !self.reported;
        if new == 0 {
            return Vec::new();
        }
        self.reported |= new;
        Condition::of(new).map(|c| self.describe(c, sim, q, q_rate)).collect()
    }

    fn describe(&self, condition: Condition, sim: &Simulation, q: &Inputs, q_rate: &Inputs) -> String {
        let x = sim.state();
        let mode = if self.linear.is_some() { "linear" } else { "nonlinear" };
        let linear = self.linear.as_ref();
        let what = match condition {
            Condition::LargeAngle => {
                let &(i, name) = ANGLES.iter().max_by(|a, b| x[a.0].abs().total_cmp(&x[b.0].abs())).expect("six");
                format!(
                    "a large angle: {name} = {:.3} rad (|angle| >= {LARGE_ANGLE} rad: the small-angle kinematics err)",
                    x[i]
                )
            }
            Condition::CushionLiftOff => {
                let margins = sim.cushion_margins();
                let k = if margins[0] <= margins[1] { 0 } else { 1 };
                format!(
                    "a cushion lifts off: {} = {:.2} mm (a corner of the {} cargo layer is off its cushion, which the linear cushion holds by pulling)",
                    CUSHIONS[k],
                    1e3 * margins[k],
                    ["lower", "upper"][k]
                )
            }
            Condition::TyreLiftOff => {
                let statics = linear.map_or(Inputs::zeros(), |l| l.static_loads);
                let total = statics + sim.wheel_loads(q, q_rate);
                let w = (0..4).min_by(|&a, &b| total[a].total_cmp(&total[b])).expect("four");
                format!(
                    "a tyre lifts off: wheel_load_{c} + static_wheel_load_{c} = {:.0} N (the linear tyre pulls the wheel down)",
                    total[w],
                    c = CORNERS[w]
                )
            }
            Condition::PressureFar => {
                let p10 = linear.and_then(|l| l.p10).unwrap_or(f64::NAN);
                let pressures = sim.pressures();
                let all = [
                    ("p1_rl", pressures[0].0),
                    ("p2_rl", pressures[0].1),
                    ("p1_rr", pressures[1].0),
                    ("p2_rr", pressures[1].1),
                ];
                let (name, p) =
                    all.into_iter().max_by(|a, b| (a.1 - p10).abs().total_cmp(&(b.1 - p10).abs())).expect("four");
                format!(
                    "a pressure far from P10: {name} = {:.0} kPa, {:+.0} % of P10 = {:.0} kPa (beyond ±{:.0} % the linearized gas law errs)",
                    p / 1e3,
                    100.0 * (p - p10) / p10,
                    p10 / 1e3,
                    100.0 * PRESSURE_BAND
                )
            }
            Condition::EndStop => {
                let stops = linear.map_or([EndStop { bump: f64::INFINITY, rebound: f64::INFINITY }; 4], |l| l.stops);
                let h = sim.compressions();
                let depth = |w: usize| stops[w].penetration(h[w]).abs();
                let w = (0..4).max_by(|&a, &b| depth(a).total_cmp(&depth(b))).expect("four");
                let (side, clearance) = match h[w] > 0.0 {
                    true => ("bump", stops[w].bump),
                    false => ("rebound", stops[w].rebound),
                };
                format!(
                    "a corner reaches its end stop: {} = {:+.1} mm, past its {side} clearance of {:.0} mm (a real axle is on its stop there; the linear model has none)",
                    COMPRESSIONS[w],
                    1e3 * h[w],
                    1e3 * clearance
                )
            }
        };
        format!(
            "the {mode} model leaves its range (out_of_range += {}): {what}; reported once per run, out_of_range says when at every step",
            condition.bit()
        )
    }
}

/// `condition`'s bit if it failed.
fn bit(failed: bool, condition: Condition) -> u32 {
    if failed {
        condition.bit()
    } else {
        0
    }
}

impl Linear {
    /// The linear model's own conditions at displacements z and velocities v of `sim`'s state.
    fn code(&self, sim: &Simulation, z: &[f64; dof::N], v: &[f64; dof::N], q: &Inputs, q_rate: &Inputs) -> u32 {
        let margins = self.footprint.margins(self.static_margins, z);
        let mut code = bit((margins[0] <= 0.0) | (margins[1] <= 0.0), Condition::CushionLiftOff);
        let unloaded = (0..4).fold(false, |any, w| {
            let i = dof::WHEELS[w];
            any | (self.static_loads[w] + tyre_force(self.tyres[w], q[w], q_rate[w], z[i], v[i]) <= 0.0)
        });
        code |= bit(unloaded, Condition::TyreLiftOff);
        if let Some(p10) = self.p10 {
            let far = |p: f64| (p - p10).abs() >= PRESSURE_BAND * p10;
            let pressures = sim.pressures();
            code |= bit(pressures.iter().fold(false, |any, &(p1, p2)| any | far(p1) | far(p2)), Condition::PressureFar);
        }
        let past = |w: usize| self.stops[w].penetration(self.compressions[w].apply(z)) != 0.0;
        code | bit(past(0) | past(1) | past(2) | past(3), Condition::EndStop)
    }
}

#[cfg(test)]
mod tests;
