//! The glue between the FMI layer and the road: which variable is which quantity. The
//! configuring half ([`RoadProfile`]: parameters and speed) and the running half ([`Drive`]:
//! where on its road the vehicle is); the FMI layer holds one or the other.

use crate::params::{check_motion, Params, MAX_ADVANCE, OUTPUTS};
use crate::variables::{vr, GUID, REAL_PARAMETERS, VARIABLES};
use fmi2::{Model, ModelResult, Outcome, Reader, Running, ValueType, Values, Variable, Writer};
use road::profile::{ORIGIN, SPACING};
use road::rng::Rng;
use road::{Profile, ProfileState, Road};

/// The configuring half: the parameters and the speed; the road they make is built when a
/// wheel is first read (at distance 0) and dropped by any change.
#[derive(Clone)]
pub struct RoadProfile {
    params: Params,
    speed: f64,
    /// d speed/dt for the first step only (first-order hold).
    acceleration: f64,
    preview: Option<Road>,
}

/// The running half: the road, and where the front axle is on it.
#[derive(Clone)]
pub struct Drive {
    pub(crate) params: Params,
    speed: f64,
    /// d speed/dt for the next step only (first-order hold).
    acceleration: f64,
    pub(crate) distance: f64,
    /// The rounding error of `distance` as the sum of the steps' advances (Neumaier's compensated
    /// summation): the front axle is at `distance + compensation`, so a road sampled with any
    /// communication step stays the same to an ulp of the distance, however long the run.
    pub(crate) compensation: f64,
    pub(crate) road: Road,
    /// q1–q4 at the current distance.
    wheels: Option<[f64; 4]>,
}

impl Drive {
    pub(crate) fn wheels(&mut self) -> [f64; 4] {
        let position = self.position();
        *self.wheels.get_or_insert_with(|| self.road.wheels(position))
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

/// The speed's derivative (its only input's), for the next step only.
fn set_acceleration(acceleration: &mut f64, vr: u32, value: f64) -> ModelResult<()> {
    if vr != vr::SPEED {
        return Err(format!("value reference {vr} is not an input"));
    }
    *acceleration = value;
    Ok(())
}

/// d/dt of output `vr` with the front axle at `x`: the road's slope under its wheel times the
/// speed, what a master's first-order hold of VehicleCargo's inputs needs. The distance is the
/// only output that is no elevation; its rate is the speed.
fn output_rate(road: &mut Road, x: f64, speed: f64, vr: u32) -> ModelResult<f64> {
    if vr == vr::DISTANCE {
        return Ok(speed);
    }
    match OUTPUTS.iter().position(|&v| v == vr) {
        Some(i) => Ok(road.slopes(x)[i] * speed),
        None => Err(format!("value reference {vr} is not an output")),
    }
}

/// No output depends directly on the speed: it moves the distance, a state.
fn no_feedthrough(unknowns: &[u32]) -> Vec<f64> {
    vec![0.0; unknowns.len()]
}

/// Parameters, then the speed and its derivative: what both halves save first.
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

impl RoadProfile {
    /// The road the parameters make, read before the run (built once, dropped by any change).
    fn preview(&mut self) -> ModelResult<&mut Road> {
        if self.preview.is_none() {
            self.preview = Some(self.params.road()?);
        }
        Ok(self.preview.as_mut().expect("just built"))
    }
}

impl Values for RoadProfile {
    fn get_real(&mut self, vr: u32) -> ModelResult<f64> {
        if let Some(value) = parameter(&self.params, vr) {
            return Ok(value);
        }
        match vr {
            vr::SPEED => Ok(self.speed),
            vr::DISTANCE => Ok(0.0),
            _ => match OUTPUTS.iter().position(|&v| v == vr) {
                Some(i) => Ok(self.preview()?.wheels(0.0)[i]),
                None => Err(format!("value reference {vr} is not a Real")),
            },
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        self.preview = None;
        if vr == vr::SPEED {
            self.speed = value;
            return Ok(());
        }
        *real_parameter(&mut self.params, vr).ok_or_else(|| format!("value reference {vr} is not a parameter"))? =
            value;
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> ModelResult<i32> {
        integer(&self.params, vr)
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult<()> {
        self.preview = None;
        *self.params.integer(vr).ok_or_else(|| format!("value reference {vr} is not an Integer"))? = value;
        Ok(())
    }

    fn set_input_derivative(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        set_acceleration(&mut self.acceleration, vr, value)
    }

    fn output_derivative(&mut self, vr: u32) -> ModelResult<f64> {
        let speed = self.speed;
        let road = self.preview()?;
        road.wheels(0.0);
        output_rate(road, 0.0, speed, vr)
    }

    fn directional_derivative(&mut self, unknowns: &[u32], _knowns: &[u32], _dv: &[f64]) -> ModelResult<Vec<f64>> {
        Ok(no_feedthrough(unknowns))
    }

    fn serialize(&self, out: &mut Writer) {
        write_configuration(&self.params, self.speed, self.acceleration, out);
    }

    fn deserialize(input: &mut Reader) -> ModelResult<Self> {
        let (params, speed, acceleration) = read_configuration(input)?;
        Ok(RoadProfile { params, speed, acceleration, preview: None })
    }
}

impl Model for RoadProfile {
    const GUID: &'static str = GUID;
    const VARIABLES: &'static [Variable] = &VARIABLES;
    type Running = Drive;

    fn new() -> Self {
        RoadProfile { params: Params::default(), speed: 20.0, acceleration: 0.0, preview: None }
    }

    fn start(&mut self) -> ModelResult<Drive> {
        let road = match self.preview.take() {
            Some(road) => road,
            None => self.params.road()?,
        };
        let mut drive = Drive {
            params: self.params.clone(),
            speed: self.speed,
            acceleration: self.acceleration,
            distance: 0.0,
            compensation: 0.0,
            road,
            wheels: None,
        };
        drive.wheels();
        Ok(drive)
    }
}

impl Values for Drive {
    fn get_real(&mut self, vr: u32) -> ModelResult<f64> {
        if let Some(value) = parameter(&self.params, vr) {
            return Ok(value);
        }
        match vr {
            vr::SPEED => Ok(self.speed),
            vr::DISTANCE => Ok(self.position()),
            _ => match OUTPUTS.iter().position(|&v| v == vr) {
                Some(i) => Ok(self.wheels()[i]),
                None => Err(format!("value reference {vr} is not a Real")),
            },
        }
    }

    /// Only the speed moves during the run (every parameter is fixed).
    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        match vr {
            vr::SPEED => {
                self.speed = value;
                Ok(())
            }
            _ => Err(format!("value reference {vr} is fixed during the run")),
        }
    }

    fn get_integer(&mut self, vr: u32) -> ModelResult<i32> {
        integer(&self.params, vr)
    }

    fn set_integer(&mut self, vr: u32, _: i32) -> ModelResult<()> {
        Err(format!("value reference {vr} is fixed during the run"))
    }

    fn set_input_derivative(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        set_acceleration(&mut self.acceleration, vr, value)
    }

    fn output_derivative(&mut self, vr: u32) -> ModelResult<f64> {
        self.wheels();
        let position = self.position();
        output_rate(&mut self.road, position, self.speed, vr)
    }

    fn directional_derivative(&mut self, unknowns: &[u32], _knowns: &[u32], _dv: &[f64]) -> ModelResult<Vec<f64>> {
        Ok(no_feedthrough(unknowns))
    }

    fn serialize(&self, out: &mut Writer) {
        write_configuration(&self.params, self.speed, self.acceleration, out);
        out.f64s(&[self.distance, self.compensation]);
        let state = self.road.profile.state();
        for rng in &state.rngs {
            rng.state.iter().for_each(|&w| out.u64(w));
            out.u8(rng.spare.is_some() as u8);
            out.f64(rng.spare.unwrap_or(0.0));
        }
        out.f64s(&state.processes);
        out.u64(state.first);
        out.f64s(&state.samples.iter().flatten().copied().collect::<Vec<_>>());
    }

    fn deserialize(input: &mut Reader) -> ModelResult<Self> {
        let (params, speed, acceleration) = read_configuration(input)?;
        let [distance, compensation] = input.f64s()?[..] else {
            return Err("the state's motion is malformed".into());
        };
        if !(distance.is_finite() && compensation.is_finite()) {
            return Err("the state's motion is not finite".into());
        }
        check_motion(distance, compensation, params.wheelbase).map_err(|e| format!("the state's motion: {e}"))?;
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
        let mut road = params.road()?;
        road.profile = Profile::from_state(road.profile.class(), params.lr_correlation, state)?;
        let drive = Drive { params, speed, acceleration, distance, compensation, road, wheels: None };
        // Every road the FMU keeps has read both axles at the current position: a window
        // elsewhere would have the next read generate the road from where it ends (up to
        // 5e8 grid points in one call) or read a part already forgotten.
        if !drive.road.holds(drive.position()) {
            return Err(format!(
                "the state's road window (grid points from {}) does not hold both axles at {} m",
                ORIGIN + drive.road.profile.state().first as f64 * SPACING,
                drive.position()
            ));
        }
        Ok(drive)
    }
}

impl Running for Drive {
    /// The speed is held (or linear) over the step; the distance follows exactly. A step is
    /// refused, with the state as it was, when the speed would leave its range during it, when
    /// it would advance the road by more than [`MAX_ADVANCE`], or when the front axle would pass
    /// the end of the road (`road::MAX_DISTANCE`).
    fn do_step(&mut self, h: f64) -> Outcome<()> {
        let end_speed = self.speed + self.acceleration * h;
        if end_speed < 0.0 {
            return Err(
                format!("the speed would become {end_speed} m/s during the step: reversing is not supported").into()
            );
        }
        let top = VARIABLES[vr::SPEED as usize].max.unwrap_or(f64::MAX);
        if !(..=top).contains(&end_speed) {
            return Err(format!(
                "the speed would become {end_speed:?} m/s during the step of {h:?} s (its derivative is {:?} m/s²), beyond its maximum of {top} m/s",
                self.acceleration
            ).into());
        }
        let advance = self.speed * h + 0.5 * self.acceleration * h * h;
        if !(..=MAX_ADVANCE).contains(&advance) {
            let mean = 0.5 * (self.speed + end_speed);
            return Err(format!(
                "a step of {h:?} s at a mean speed of {mean:?} m/s would advance the road by {:?} m, more than the {MAX_ADVANCE} m one step may: take steps of at most {:?} s",
                mean * h,
                MAX_ADVANCE / mean
            ).into());
        }
        let (distance, compensation) = self.advanced(advance);
        check_motion(distance, compensation, self.params.wheelbase)?;
        (self.distance, self.compensation) = (distance, compensation);
        self.acceleration = 0.0;
        self.wheels = None;
        self.wheels();
        Ok(())
    }
}

#[cfg(test)]
mod tests;
