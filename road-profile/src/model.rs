//! The glue between the FMI layer and the road: which variable is which quantity. One type for
//! the whole life ([`RoadProfile`]: parameters, speed, the road they make and where on it the
//! vehicle is), as before the run the vehicle stands at the road's start.

use crate::params::{check_motion, Params, MAX_ADVANCE, OUTPUTS};
use crate::variables::{vr, GUID, REAL_PARAMETERS, VARIABLES};
use fmi2::{Model, ModelError, ModelResult, Outcome, Reader, ValueType, Values, Variable, Writer};
use road::profile::{ORIGIN, SPACING};
use road::rng::Rng;
use road::{Profile, ProfileState, Road};

/// The parameters, the speed, and where on its road the front axle is.
#[derive(Clone)]
pub struct RoadProfile {
    pub(crate) params: Params,
    speed: f64,
    /// d speed/dt for the next step only (first-order hold).
    acceleration: f64,
    /// The road the parameters make: built when a wheel is first read (at latest when the run
    /// starts), dropped by any change of a parameter (which the FMI layer allows before the
    /// run only).
    pub(crate) road: Option<Road>,
    /// 0 before the run.
    pub(crate) distance: f64,
    /// The rounding error of `distance` as the sum of the steps' advances (Neumaier's compensated
    /// summation): the front axle is at `distance + compensation`, so a road sampled with any
    /// communication step stays the same to an ulp of the distance, however long the run.
    pub(crate) compensation: f64,
    /// q1–q4 at the current distance.
    wheels: Option<[f64; 4]>,
}

impl RoadProfile {
    /// The road, built if a parameter changed since it last was.
    pub(crate) fn road(&mut self) -> ModelResult<&mut Road> {
        if self.road.is_none() {
            self.road = Some(self.params.road()?);
        }
        Ok(self.road.as_mut().expect("just built"))
    }

    pub(crate) fn wheels(&mut self) -> ModelResult<[f64; 4]> {
        if let Some(wheels) = self.wheels {
            return Ok(wheels);
        }
        let position = self.position();
        let wheels = self.road()?.wheels(position);
        Ok(*self.wheels.insert(wheels))
    }

    /// Where the front axle is.
    pub(crate) fn position(&self) -> f64 {
        self.distance + self.compensation
    }

    /// `(distance, compensation)` with `advance` added, the rounding error kept in the compensation.
    fn advanced(&self, advance: f64) -> (f64, f64) {
        let sum = self.distance + advance;
        let error = if self.distance.abs() >= advance.abs() {
            (self.distance - sum) + advance
        } else {
            (advance - sum) + self.distance
        };
        (sum, self.compensation + error)
    }

    /// A changed parameter: the road it made, and what was read of it, are gone.
    fn parameter_changed(&mut self) {
        (self.road, self.wheels) = (None, None);
    }

    /// d/dt of output `vr` at the current point: the road's slope under its wheel times the
    /// speed, what a master's first-order hold of VehicleCargo's inputs needs. The distance is
    /// the only output that is no elevation; its rate is the speed.
    fn output_rate(&mut self, vr: u32) -> ModelResult<f64> {
        self.wheels()?;
        if vr == vr::DISTANCE {
            return Ok(self.speed);
        }
        let i =
            OUTPUTS.iter().position(|&v| v == vr).ok_or_else(|| format!("value reference {vr} is not an output"))?;
        let (position, speed) = (self.position(), self.speed);
        Ok(self.road()?.slopes(position)[i] * speed)
    }
}

fn real_parameters() -> impl Iterator<Item = u32> {
    REAL_PARAMETERS.iter().map(|&(vr, _, _)| vr)
}

fn real_parameter(params: &mut Params, vr: u32) -> Option<&mut f64> {
    params.real(vr)
}

/// Integer and Enumeration parameters, which FMI 2.0 sets alike.
fn integer_parameters() -> impl Iterator<Item = u32> {
    VARIABLES.iter().filter(|v| matches!(v.value_type, ValueType::Integer | ValueType::Enumeration)).map(|v| v.vr)
}

/// Refuses a restored value outside its declared range.
fn checked(vr: u32, value: f64) -> ModelResult<f64> {
    let v = &VARIABLES[vr as usize];
    match value.is_finite() && v.range_violation(value).is_none() {
        true => Ok(value),
        false => Err(format!("the state holds {} = {value}, outside its range", v.name)),
    }
}

/// A parameter's value, or None for a variable that is no parameter.
fn parameter(params: &Params, vr: u32) -> Option<f64> {
    let mut params = params.clone();
    real_parameter(&mut params, vr).map(|v| *v).or_else(|| params.integer(vr).map(|v| *v as f64))
}

fn integer(params: &Params, vr: u32) -> ModelResult<i32> {
    params.clone().integer(vr).map(|v| *v).ok_or_else(|| format!("value reference {vr} is not an Integer"))
}

/// Parameters, then the speed and its derivative: what a state saves first.
fn write_configuration(params: &Params, speed: f64, acceleration: f64, out: &mut Writer) {
    let mut params = params.clone();
    let reals: Vec<f64> = real_parameters().map(|vr| *real_parameter(&mut params, vr).unwrap()).collect();
    let integers: Vec<f64> = integer_parameters().map(|vr| *params.integer(vr).unwrap() as f64).collect();
    out.f64s(&reals);
    out.f64s(&integers);
    out.f64s(&[speed, acceleration]);
}

fn read_configuration(input: &mut Reader) -> ModelResult<(Params, f64, f64)> {
    let mut params = Params::default();
    let reals = input.f64s()?;
    let integers = input.f64s()?;
    if reals.len() != real_parameters().count() || integers.len() != integer_parameters().count() {
        return Err("the state does not hold RoadProfile's parameters".into());
    }
    for (vr, value) in real_parameters().zip(reals) {
        *real_parameter(&mut params, vr).unwrap() = checked(vr, value)?;
    }
    for (vr, value) in integer_parameters().zip(integers) {
        *params.integer(vr).unwrap() = checked(vr, value)? as i32;
    }
    let [speed, acceleration] = input.f64s()?[..] else {
        return Err("the state's speed is malformed".into());
    };
    if !acceleration.is_finite() {
        return Err("the state's speed derivative is not finite".into());
    }
    Ok((params, checked(vr::SPEED, speed)?, acceleration))
}

impl Values for RoadProfile {
    fn get_real(&mut self, vr: u32) -> ModelResult<f64> {
        if let Some(value) = parameter(&self.params, vr) {
            return Ok(value);
        }
        match vr {
            vr::SPEED => Ok(self.speed),
            vr::DISTANCE => Ok(self.position()),
            _ => match OUTPUTS.iter().position(|&v| v == vr) {
                Some(i) => Ok(self.wheels()?[i]),
                None => Err(format!("value reference {vr} is not a Real")),
            },
        }
    }

    /// The speed, or a parameter.
    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        if vr == vr::SPEED {
            self.speed = value;
            return Ok(());
        }
        *real_parameter(&mut self.params, vr).ok_or_else(|| format!("value reference {vr} is not a parameter"))? =
            value;
        self.parameter_changed();
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> ModelResult<i32> {
        integer(&self.params, vr)
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult<()> {
        *self.params.integer(vr).ok_or_else(|| format!("value reference {vr} is not an Integer"))? = value;
        self.parameter_changed();
        Ok(())
    }

    /// The speed's derivative (its only input's), for the next step only.
    fn set_input_derivative(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        if vr != vr::SPEED {
            return Err(format!("value reference {vr} is not an input"));
        }
        self.acceleration = value;
        Ok(())
    }

    fn output_derivative(&mut self, vr: u32) -> ModelResult<f64> {
        self.output_rate(vr)
    }

    /// No output depends directly on the speed: it moves the distance, a state.
    fn directional_derivative(&mut self, unknowns: &[u32], _knowns: &[u32], _dv: &[f64]) -> ModelResult<Vec<f64>> {
        Ok(vec![0.0; unknowns.len()])
    }
}

impl Model for RoadProfile {
    const GUID: &'static str = GUID;
    const VARIABLES: &'static [Variable] = &VARIABLES;

    fn new() -> Self {
        RoadProfile {
            params: Params::default(),
            speed: 20.0,
            acceleration: 0.0,
            road: None,
            distance: 0.0,
            compensation: 0.0,
            wheels: None,
        }
    }

    /// The road the parameters make, read at its start (the parameters are checked as it is built).
    fn start(&mut self) -> ModelResult<()> {
        self.wheels().map(|_| ())
    }

    /// The speed is held (or linear) over the step; the distance follows exactly. A step is
    /// discarded, with the state as it was, when a shorter one would do: the speed would leave
    /// its range during it, or it would advance the road by more than [`MAX_ADVANCE`]; refused
    /// when the front axle would pass the end of the road (`road::MAX_DISTANCE`).
    fn do_step(&mut self, h: f64) -> Outcome<()> {
        let end_speed = self.speed + self.acceleration * h;
        if end_speed < 0.0 {
            return Err(ModelError::discard(format!(
                "the speed would become {end_speed} m/s during the step: reversing is not supported (a shorter step keeps it at or above 0)"
            )));
        }
        let top = VARIABLES[vr::SPEED as usize].max.unwrap_or(f64::MAX);
        if !(..=top).contains(&end_speed) {
            return Err(ModelError::discard(format!(
                "the speed would become {end_speed:?} m/s during the step of {h:?} s (its derivative is {:?} m/s²), beyond its maximum of {top} m/s",
                self.acceleration
            )));
        }
        let advance = self.speed * h + 0.5 * self.acceleration * h * h;
        if !(..=MAX_ADVANCE).contains(&advance) {
            let mean = 0.5 * (self.speed + end_speed);
            return Err(ModelError::discard(format!(
                "a step of {h:?} s at a mean speed of {mean:?} m/s would advance the road by {:?} m, more than the {MAX_ADVANCE} m one step may: take steps of at most {:?} s",
                mean * h,
                MAX_ADVANCE / mean
            )));
        }
        let (distance, compensation) = self.advanced(advance);
        check_motion(distance, compensation, self.params.wheelbase)?;
        (self.distance, self.compensation) = (distance, compensation);
        self.acceleration = 0.0;
        self.wheels = None;
        self.wheels()?;
        Ok(())
    }

    /// The configuration, then in the run the motion and the road's generator.
    fn serialize(&self, out: &mut Writer, running: bool) {
        write_configuration(&self.params, self.speed, self.acceleration, out);
        // A running model has its road: built as the run started, its parameters fixed since.
        let Some(road) = self.road.as_ref().filter(|_| running) else {
            return;
        };
        out.f64s(&[self.distance, self.compensation]);
        let state = road.profile.state();
        for rng in &state.rngs {
            rng.state.iter().for_each(|&w| out.u64(w));
            out.u8(rng.spare.is_some() as u8);
            out.f64(rng.spare.unwrap_or(0.0));
        }
        out.f64s(&state.processes);
        out.u64(state.first);
        out.f64s(&state.samples.iter().flatten().copied().collect::<Vec<_>>());
    }

    fn deserialize(input: &mut Reader, running: bool) -> ModelResult<Self> {
        let (params, speed, acceleration) = read_configuration(input)?;
        let mut m = RoadProfile { params, speed, acceleration, ..RoadProfile::new() };
        if running {
            m.read_motion(input)?;
        }
        Ok(m)
    }
}

impl RoadProfile {
    /// What a running state adds to the configuration: the motion, and the road's generator.
    fn read_motion(&mut self, input: &mut Reader) -> ModelResult<()> {
        let [distance, compensation] = input.f64s()?[..] else {
            return Err("the state's motion is malformed".into());
        };
        if !(distance.is_finite() && compensation.is_finite()) {
            return Err("the state's motion is not finite".into());
        }
        check_motion(distance, compensation, self.params.wheelbase).map_err(|e| format!("the state's motion: {e}"))?;
        let mut rngs = Vec::with_capacity(2);
        for _ in 0..2 {
            let state = [input.u64()?, input.u64()?, input.u64()?, input.u64()?];
            let has_spare = input.u8()? != 0;
            let spare = input.f64()?;
            rngs.push(Rng { state, spare: has_spare.then_some(spare) });
        }
        let processes: [f64; 2] = input.f64s()?.try_into().map_err(|_| "malformed road state".to_string())?;
        let first = input.u64()?;
        let flat = input.f64s()?;
        if flat.len() % 2 != 0 || flat.iter().any(|x| !x.is_finite()) {
            return Err("malformed road state".into());
        }
        let samples = flat.chunks(2).map(|p| [p[0], p[1]]).collect();
        let rngs: [Rng; 2] = rngs.try_into().unwrap();
        let state = ProfileState { rngs, processes, first, samples };
        let mut road = self.params.road()?;
        road.profile = Profile::from_state(road.profile.class(), self.params.lr_correlation, state)?;
        (self.distance, self.compensation) = (distance, compensation);
        // Every road the FMU keeps has read both axles at the current position: a window
        // elsewhere would have the next read generate the road from where it ends (up to
        // 5e8 grid points in one call) or read a part already forgotten.
        if !road.holds(self.position()) {
            return Err(format!(
                "the state's road window (grid points from {}) does not hold both axles at {} m",
                ORIGIN + road.profile.state().first as f64 * SPACING,
                self.position()
            ));
        }
        self.road = Some(road);
        Ok(())
    }
}

#[cfg(test)]
mod tests;
