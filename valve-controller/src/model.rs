//! The glue between the FMI layer and the control laws: which variable is which quantity.
//! One type for the whole life ([`ValveController`]: parameters, sensors and the two sides'
//! valves, dwell timers and frequency estimators), as the sides before the run are the ones the
//! parameters make.
//!
//! Outputs are computed when they are read, from the current inputs and state, so a value read
//! after fmi2SetReal of an input reflects it (the outputs depend on the inputs directly, as the
//! XML declares).

use std::collections::VecDeque;

use crate::control::{Estimator, HalfWave, Params, Sensors, Side, Strategy, Valve};
use crate::variables::{vr, ValveStrategy, GUID, REAL_PARAMETERS, VARIABLES};
use fmi2::{Model, ModelResult, Outcome, Reader, Values, Variable, Writer};

/// Each side's inputs (rear-left, rear-right): h, h_vel, body_z_vel.
pub const INPUTS: [[u32; 3]; 2] =
    [[vr::H_RL, vr::H_RL_VEL, vr::BODY_RL_Z_VEL], [vr::H_RR, vr::H_RR_VEL, vr::BODY_RR_Z_VEL]];
pub const VALVES: [u32; 2] = [vr::VALVE_RL, vr::VALVE_RR];
pub const FREQUENCIES: [u32; 2] = [vr::FREQ_RL, vr::FREQ_RR];

/// The meaning of each enumeration item and back, as exhaustive matches: an item added to the
/// XML does not compile until it means something here.
fn strategy(item: ValveStrategy) -> Strategy {
    match item {
        ValveStrategy::PassiveOpen => Strategy::PassiveOpen,
        ValveStrategy::PassiveClosed => Strategy::PassiveClosed,
        ValveStrategy::Skyhook => Strategy::Skyhook,
        ValveStrategy::StateSwitched => Strategy::StateSwitched,
        ValveStrategy::FrequencySelective => Strategy::FrequencySelective,
    }
}

fn strategy_item(strategy: Strategy) -> ValveStrategy {
    match strategy {
        Strategy::PassiveOpen => ValveStrategy::PassiveOpen,
        Strategy::PassiveClosed => ValveStrategy::PassiveClosed,
        Strategy::Skyhook => ValveStrategy::Skyhook,
        Strategy::StateSwitched => ValveStrategy::StateSwitched,
        Strategy::FrequencySelective => ValveStrategy::FrequencySelective,
    }
}

/// Parameters, the sensors' current values and each side's controller.
#[derive(Clone)]
pub struct ValveController {
    pub(crate) params: Params,
    pub(crate) sensors: [Sensors; 2],
    /// Before the run, as the parameters make them (remade when one changes: the FMI layer lets
    /// parameters change before the run only); from its start on, stepping.
    pub(crate) sides: [Side; 2],
}

/// Both sides as `params` make them, before the first step.
fn fresh_sides(params: &Params) -> [Side; 2] {
    let side = Side::new(params);
    [side.clone(), side]
}

/// The field behind each Real parameter of the XML: the one place that maps them (a test checks
/// that each has a field of its own, whose default is its start value).
fn real_parameter(params: &mut Params, vr: u32) -> Option<&mut f64> {
    Some(match vr {
        vr::VELOCITY_DEAD_BAND => &mut params.velocity_dead_band,
        vr::COMPRESSION_DEAD_BAND => &mut params.compression_dead_band,
        vr::MIN_DWELL_TIME => &mut params.min_dwell_time,
        vr::CROSSOVER_FREQUENCY => &mut params.crossover_frequency,
        vr::FREQUENCY_WINDOW => &mut params.frequency_window,
        _ => return None,
    })
}

fn real_parameters() -> impl Iterator<Item = u32> {
    REAL_PARAMETERS.iter().map(|&(vr, _, _)| vr)
}

/// The slot of input `vr`.
fn sensor(sensors: &mut [Sensors; 2], vr: u32) -> Option<&mut f64> {
    let (side, which) =
        INPUTS.iter().enumerate().find_map(|(i, side)| side.iter().position(|&v| v == vr).map(|j| (i, j)))?;
    let s = &mut sensors[side];
    Some([&mut s.h, &mut s.h_vel, &mut s.body_z_vel].into_iter().nth(which).unwrap())
}

/// Refuses a restored value outside its declared range.
fn checked(vr: u32, value: f64) -> ModelResult<f64> {
    let v: &Variable = &VARIABLES[vr as usize];
    match value.is_finite() && v.range_violation(value).is_none() {
        true => Ok(value),
        false => Err(format!("the state holds {} = {value:?}, outside {}", v.name, v.expected())),
    }
}

/// Parameters (the Reals, then the strategy) and sensors: what a state saves first.
fn write_configuration(params: &Params, sensors: &[Sensors; 2], out: &mut Writer) {
    let mut params = params.clone();
    let reals: Vec<f64> = real_parameters().map(|vr| *real_parameter(&mut params, vr).unwrap()).collect();
    out.f64s(&reals);
    out.u8(strategy_item(params.strategy) as u8);
    let mut sensors = *sensors;
    let inputs: Vec<f64> = INPUTS.iter().flatten().map(|&vr| *sensor(&mut sensors, vr).unwrap()).collect();
    out.f64s(&inputs);
}

/// What `write_configuration` wrote, each value checked as fmi2Set* would (the consistency of
/// the parameters is the run's: before initialization any values in range may be set).
fn read_configuration(input: &mut Reader) -> ModelResult<(Params, [Sensors; 2])> {
    let mut params = Params::default();
    let reals = input.f64s()?;
    if reals.len() != real_parameters().count() {
        return Err("the state does not hold ValveController's parameters".into());
    }
    for (vr, value) in real_parameters().zip(reals) {
        *real_parameter(&mut params, vr).unwrap() = checked(vr, value)?;
    }
    let item = input.u8()?;
    params.strategy = ValveStrategy::from_value(item.into())
        .map(strategy)
        .ok_or_else(|| format!("the state holds strategy {item}, which is no item of ValveStrategy"))?;
    let inputs = input.f64s()?;
    if inputs.len() != 6 {
        return Err("the state does not hold ValveController's inputs".into());
    }
    let mut sensors = [Sensors::default(); 2];
    for (&vr, value) in INPUTS.iter().flatten().zip(inputs) {
        *sensor(&mut sensors, vr).unwrap() = checked(vr, value)?;
    }
    Ok((params, sensors))
}

fn flag(input: &mut Reader, what: &str) -> ModelResult<bool> {
    match input.u8()? {
        0 => Ok(false),
        1 => Ok(true),
        other => Err(format!("the state's {what} flag is {other}, neither 0 nor 1")),
    }
}

fn write_side(side: &Side, out: &mut Writer) {
    out.u8((side.valve == Valve::Open) as u8);
    out.f64(side.held);
    let e = &side.estimator;
    out.u8(match e.half_wave {
        None => 0,
        Some(HalfWave::Below) => 1,
        Some(HalfWave::Above) => 2,
    });
    out.u8(e.last.is_some() as u8);
    let (age, h) = e.last.unwrap_or((0.0, 0.0));
    out.f64s(&[age, h]);
    out.u8(e.candidate.is_some() as u8);
    out.f64(e.candidate.unwrap_or(0.0));
    out.f64s(&e.crossings.iter().copied().collect::<Vec<_>>());
}

/// One side as `write_side` wrote it; `h` is the variable its compression comes from.
fn read_side(input: &mut Reader, params: &Params, h: u32) -> ModelResult<Side> {
    let valve = if flag(input, "valve")? { Valve::Open } else { Valve::Closed };
    let held = input.f64()?;
    let half_wave = match input.u8()? {
        0 => None,
        1 => Some(HalfWave::Below),
        2 => Some(HalfWave::Above),
        other => return Err(format!("the state's half-wave code is {other}, none of 0, 1, 2")),
    };
    let has_last = flag(input, "last sample")?;
    let [age, last_h] = input.f64s()?[..] else {
        return Err("the state's last sample is malformed".into());
    };
    let last = if has_last { Some((age, checked(h, last_h)?)) } else { None };
    let has_candidate = flag(input, "zero crossing")?;
    let candidate = input.f64()?;
    let crossings: VecDeque<f64> = input.f64s()?.into();
    let side = Side {
        valve,
        held,
        estimator: Estimator { half_wave, last, candidate: has_candidate.then_some(candidate), crossings },
    };
    side.check(params)?;
    Ok(side)
}

impl Values for ValveController {
    /// Any Real: a parameter, an input, or what the sides say for the current inputs.
    fn get_real(&mut self, vr: u32) -> ModelResult<f64> {
        if let Some(value) = real_parameter(&mut self.params, vr) {
            return Ok(*value);
        }
        if let Some(value) = sensor(&mut self.sensors, vr) {
            return Ok(*value);
        }
        if let Some(i) = VALVES.iter().position(|&v| v == vr) {
            return Ok(self.sides[i].command(&self.params, self.sensors[i]).value());
        }
        if let Some(i) = FREQUENCIES.iter().position(|&v| v == vr) {
            return Ok(self.sides[i].next(&self.params, self.sensors[i]).1.frequency());
        }
        Err(format!("value reference {vr} is not a Real"))
    }

    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        if let Some(slot) = sensor(&mut self.sensors, vr) {
            *slot = value;
            return Ok(());
        }
        *real_parameter(&mut self.params, vr).ok_or_else(|| format!("value reference {vr} is not a parameter"))? =
            value;
        self.sides = fresh_sides(&self.params);
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> ModelResult<i32> {
        match vr {
            vr::STRATEGY => Ok(strategy_item(self.params.strategy) as i32),
            _ => Err(format!("value reference {vr} is not an Integer")),
        }
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult<()> {
        if vr != vr::STRATEGY {
            return Err(format!("value reference {vr} is not an Integer"));
        }
        let item =
            ValveStrategy::from_value(value).ok_or_else(|| format!("{value} is not an item of ValveStrategy"))?;
        self.params.strategy = strategy(item);
        self.sides = fresh_sides(&self.params);
        Ok(())
    }

    fn set_input_derivative(&mut self, _vr: u32, _value: f64) -> ModelResult<()> {
        Err("ValveController samples its inputs at the communication points and does not use their derivatives (canInterpolateInputs = false)".into())
    }

    fn output_derivative(&mut self, _vr: u32) -> ModelResult<f64> {
        Err("ValveController provides no output derivatives (maxOutputDerivativeOrder = 0): its outputs are switched, 0 or 1".into())
    }

    /// The valves are piecewise constant in the inputs: zero wherever the derivative exists
    /// (everywhere but on the switching surfaces, where it does not).
    fn directional_derivative(&mut self, unknowns: &[u32], _knowns: &[u32], _dv: &[f64]) -> ModelResult<Vec<f64>> {
        Ok(vec![0.0; unknowns.len()])
    }
}

impl Model for ValveController {
    const GUID: &'static str = GUID;
    const VARIABLES: &'static [Variable] = &VARIABLES;

    fn new() -> Self {
        let params = Params::default();
        ValveController { sides: fresh_sides(&params), params, sensors: [Sensors::default(); 2] }
    }

    /// Refuses a parameter set the laws cannot work with (the declared ranges are checked by
    /// the FMI layer when they are set); the sides are those the parameters make.
    fn start(&mut self) -> ModelResult<()> {
        self.params.check()
    }

    /// Commits each side's command and sample at the current point, then advances by `dt`. A
    /// step the strategy cannot work with is refused with the state as it was.
    fn do_step(&mut self, dt: f64) -> Outcome<()> {
        self.params.check_step(dt)?;
        for (side, sensors) in self.sides.iter_mut().zip(self.sensors) {
            side.step(&self.params, sensors, dt);
        }
        Ok(())
    }

    /// The configuration, then in the run the sides.
    fn serialize(&self, out: &mut Writer, running: bool) {
        write_configuration(&self.params, &self.sensors, out);
        if running {
            self.sides.iter().for_each(|side| write_side(side, out));
        }
    }

    /// Before the run any values in range may have been set, consistent or not; a run was
    /// started from consistent parameters (`start`), so a restored one must hold them.
    fn deserialize(input: &mut Reader, running: bool) -> ModelResult<Self> {
        let (params, sensors) = read_configuration(input)?;
        let sides = match running {
            false => fresh_sides(&params),
            true => {
                params.check().map_err(|e| format!("the state's parameters: {e}"))?;
                [read_side(input, &params, vr::H_RL)?, read_side(input, &params, vr::H_RR)?]
            }
        };
        Ok(ValveController { params, sensors, sides })
    }
}

#[cfg(test)]
mod tests;
