//! The glue between the FMI layer and the road: which variable is which quantity.

use crate::variables::{real_parameter, vr, GUID, VARIABLES};
use fmi2::{Causality, Model, ModelResult, Reader, ValueType, Variable, Writer};
use road::rng::Rng;
use road::{Event, EventKind, Profile, ProfileState, Road, RoadClass};

/// The Real parameters (field names are the variable names, as build.rs maps them) and the
/// Integer ones.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    pub wheelbase: f64,
    pub lr_correlation: f64,
    pub event1_position: f64,
    pub event1_length: f64,
    pub event1_height: f64,
    pub event2_position: f64,
    pub event2_length: f64,
    pub event2_height: f64,
    pub event3_position: f64,
    pub event3_length: f64,
    pub event3_height: f64,
    pub road_class: i32,
    pub seed: i32,
    pub event_kinds: [i32; 3],
    pub event_tracks: [i32; 3],
}

impl Default for Params {
    /// VehicleCargo's wheelbase (L1 + L2), an independent class-B road, no events.
    fn default() -> Self {
        Params {
            wheelbase: 6.5,
            lr_correlation: 0.0,
            event1_position: 100.0,
            event1_length: 0.5,
            event1_height: 0.05,
            event2_position: 100.0,
            event2_length: 0.5,
            event2_height: 0.05,
            event3_position: 100.0,
            event3_length: 0.5,
            event3_height: 0.05,
            road_class: 2,
            seed: 1,
            event_kinds: [0; 3],
            event_tracks: [0; 3],
        }
    }
}

const EVENT_KINDS: [u32; 3] = [vr::EVENT1_KIND, vr::EVENT2_KIND, vr::EVENT3_KIND];
const EVENT_TRACKS: [u32; 3] = [vr::EVENT1_TRACKS, vr::EVENT2_TRACKS, vr::EVENT3_TRACKS];
const OUTPUTS: [u32; 4] = [vr::Q1, vr::Q2, vr::Q3, vr::Q4];

impl Params {
    fn events(&self) -> Vec<Event> {
        let slots = [
            (self.event1_position, self.event1_length, self.event1_height),
            (self.event2_position, self.event2_length, self.event2_height),
            (self.event3_position, self.event3_length, self.event3_height),
        ];
        slots
            .into_iter()
            .zip(self.event_kinds.iter().zip(self.event_tracks))
            .filter_map(|((position, length, height), (&kind, tracks))| {
                let kind = match kind {
                    1 => EventKind::Bump,
                    2 => EventKind::Pothole,
                    3 => EventKind::Step,
                    _ => return None,
                };
                Some(Event { kind, position, length, height, left: tracks != 2, right: tracks != 1 })
            })
            .collect()
    }

    fn road(&self) -> Road {
        let class = RoadClass::from_number(self.road_class.into()).expect("the range of road_class is checked");
        Road::new(Profile::new(class, self.seed as u64, self.lr_correlation), self.events(), self.wheelbase)
    }

    fn integer(&mut self, vr: u32) -> Option<&mut i32> {
        match vr {
            vr::ROAD_CLASS => Some(&mut self.road_class),
            vr::SEED => Some(&mut self.seed),
            _ => EVENT_KINDS
                .iter()
                .position(|&v| v == vr)
                .map(|i| &mut self.event_kinds[i])
                .or_else(|| EVENT_TRACKS.iter().position(|&v| v == vr).map(|i| &mut self.event_tracks[i])),
        }
    }
}

#[derive(Clone)]
pub struct RoadProfile {
    params: Params,
    speed: f64,
    /// d speed/dt for the next step only (first-order hold).
    acceleration: f64,
    distance: f64,
    /// The rounding error of `distance` as the sum of the steps' advances (Neumaier's compensated
    /// summation): the front axle is at `distance + compensation`, so a road sampled with any
    /// communication step stays the same to an ulp of the distance, however long the run.
    compensation: f64,
    /// Built at the end of initialization, or when read before it.
    road: Option<Road>,
    running: bool,
    /// q1–q4 at the current distance.
    wheels: Option<[f64; 4]>,
}

impl RoadProfile {
    fn wheels(&mut self) -> [f64; 4] {
        if self.wheels.is_none() {
            let distance = self.position();
            let road = self.road.get_or_insert_with(|| self.params.road());
            self.wheels = Some(road.wheels(distance));
        }
        self.wheels.unwrap()
    }

    /// Where the front axle is.
    fn position(&self) -> f64 {
        self.distance + self.compensation
    }

    /// Adds `advance` to the distance, keeping the rounding error in `compensation`.
    fn advance(&mut self, advance: f64) {
        let sum = self.distance + advance;
        self.compensation += if self.distance.abs() >= advance.abs() {
            (self.distance - sum) + advance
        } else {
            (advance - sum) + self.distance
        };
        self.distance = sum;
    }

    fn invalidate(&mut self) {
        self.wheels = None;
        if !self.running {
            self.road = None;
        }
    }
}

fn real_parameters() -> impl Iterator<Item = u32> {
    VARIABLES.iter().filter(|v| v.causality == Causality::Parameter && v.value_type == ValueType::Real).map(|v| v.vr)
}

fn integer_parameters() -> impl Iterator<Item = u32> {
    VARIABLES.iter().filter(|v| v.value_type == ValueType::Integer).map(|v| v.vr)
}

/// Refuses a restored value outside its declared range.
fn checked(vr: u32, value: f64) -> ModelResult<f64> {
    let v = &VARIABLES[vr as usize];
    match value.is_finite() && v.range_violation(value).is_none() {
        true => Ok(value),
        false => Err(format!("the state holds {} = {value}, outside its range", v.name)),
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
            distance: 0.0,
            compensation: 0.0,
            road: None,
            running: false,
            wheels: None,
        }
    }

    fn get_real(&mut self, vr: u32) -> ModelResult<f64> {
        if let Some(value) = real_parameter(&mut self.params, vr) {
            return Ok(*value);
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

    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        self.invalidate();
        if vr == vr::SPEED {
            self.speed = value;
            return Ok(());
        }
        *real_parameter(&mut self.params, vr).ok_or_else(|| format!("value reference {vr} is not a parameter"))? =
            value;
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> ModelResult<i32> {
        self.params.integer(vr).map(|v| *v).ok_or_else(|| format!("value reference {vr} is not an Integer"))
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult<()> {
        self.invalidate();
        *self.params.integer(vr).ok_or_else(|| format!("value reference {vr} is not an Integer"))? = value;
        Ok(())
    }

    fn is_running(&self) -> bool {
        self.running
    }

    fn exit_initialization(&mut self) -> ModelResult<()> {
        self.wheels();
        self.running = true;
        Ok(())
    }

    /// The speed is held (or linear) over the step; the distance follows exactly.
    fn do_step(&mut self, h: f64) -> ModelResult<()> {
        let end_speed = self.speed + self.acceleration * h;
        if end_speed < 0.0 {
            return Err(format!("the speed would become {end_speed} m/s during the step: reversing is not supported"));
        }
        self.advance(self.speed * h + 0.5 * self.acceleration * h * h);
        self.acceleration = 0.0;
        self.wheels = None;
        self.wheels();
        Ok(())
    }

    fn set_input_derivative(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        if vr != vr::SPEED {
            return Err(format!("value reference {vr} is not an input"));
        }
        self.acceleration = value;
        Ok(())
    }

    fn output_derivative(&mut self, _vr: u32) -> ModelResult<f64> {
        Err("RoadProfile provides no output derivatives (maxOutputDerivativeOrder = 0)".into())
    }

    /// No output depends directly on the speed: it moves the distance, a state.
    fn directional_derivative(&mut self, unknowns: &[u32], _knowns: &[u32], _dv: &[f64]) -> ModelResult<Vec<f64>> {
        Ok(vec![0.0; unknowns.len()])
    }

    fn serialize(&self, out: &mut Writer) {
        let mut params = self.params.clone();
        let reals: Vec<f64> = real_parameters().map(|vr| *real_parameter(&mut params, vr).unwrap()).collect();
        let integers: Vec<f64> = integer_parameters().map(|vr| *params.integer(vr).unwrap() as f64).collect();
        out.f64s(&reals);
        out.f64s(&integers);
        out.f64s(&[self.speed, self.acceleration, self.distance, self.compensation]);
        out.u8(self.running as u8);
        match &self.road {
            None => out.u8(0),
            Some(road) => {
                out.u8(1);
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
        }
    }

    fn deserialize(input: &mut Reader) -> ModelResult<Self> {
        let mut m = RoadProfile::new();
        let reals = input.f64s()?;
        let integers = input.f64s()?;
        if reals.len() != real_parameters().count() || integers.len() != integer_parameters().count() {
            return Err("the state does not hold RoadProfile's parameters".into());
        }
        for (vr, value) in real_parameters().zip(reals) {
            *real_parameter(&mut m.params, vr).unwrap() = checked(vr, value)?;
        }
        for (vr, value) in integer_parameters().zip(integers) {
            *m.params.integer(vr).unwrap() = checked(vr, value)? as i32;
        }
        let motion = input.f64s()?;
        let [speed, acceleration, distance, compensation] = motion[..] else {
            return Err("the state's motion is malformed".into());
        };
        m.speed = checked(vr::SPEED, speed)?;
        (m.acceleration, m.distance, m.compensation) = (acceleration, distance, compensation);
        if !(acceleration.is_finite() && distance.is_finite() && compensation.is_finite()) {
            return Err("the state's motion is not finite".into());
        }
        m.running = input.u8()? != 0;
        if input.u8()? != 0 {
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
            let mut road = m.params.road();
            road.profile = Profile::from_state(road.profile.class(), m.params.lr_correlation, state)?;
            m.road = Some(road);
        }
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_values_of_the_xml_are_the_defaults() {
        let mut m = RoadProfile::new();
        for v in VARIABLES.iter().filter(|v| v.start.is_some()) {
            let actual = match v.value_type {
                ValueType::Real => m.get_real(v.vr).unwrap(),
                _ => m.get_integer(v.vr).unwrap() as f64,
            };
            assert_eq!(actual, v.start.unwrap(), "{}", v.name);
        }
    }

    fn run(steps: &[f64], speed: f64) -> Vec<(f64, [f64; 4])> {
        let mut m = RoadProfile::new();
        m.set_integer(vr::EVENT1_KIND, 1).unwrap();
        m.set_real(vr::EVENT1_POSITION, 3.0).unwrap();
        m.set_real(vr::SPEED, speed).unwrap();
        m.exit_initialization().unwrap();
        let mut t = 0.0;
        let mut out = vec![(0.0, m.wheels())];
        for &h in steps {
            m.do_step(h).unwrap();
            t += h;
            out.push((t, m.wheels()));
        }
        out
    }

    #[test]
    fn the_road_does_not_depend_on_the_communication_step() {
        let fine = run(&[0.001; 1000], 20.0);
        let coarse = run(&[0.0025; 400], 20.0);
        for (t, q) in coarse.iter().step_by(2) {
            let (_, q_fine) = fine.iter().find(|(tf, _)| (tf - t).abs() < 1e-9).unwrap();
            // Only the rounding of the summed distances differs (~1e-14 m): a picometre bound.
            for i in 0..4 {
                assert!((q[i] - q_fine[i]).abs() < 1e-12, "t {t} wheel {i}: {} vs {}", q[i], q_fine[i]);
            }
        }
    }

    #[test]
    fn the_distance_does_not_drift_with_the_number_of_steps() {
        // 60 s at 17 m/s: 60000 steps of 1 ms and 24000 of 2.5 ms. Plain summation ends 1.5e-9 m
        // and 3e-10 m off 1020 m: on the slope of a bump (up to 0.5), q would differ by 6e-10 m.
        let distance = |h: f64, n: usize| {
            let mut m = RoadProfile::new();
            m.set_real(vr::SPEED, 17.0).unwrap();
            m.exit_initialization().unwrap();
            (0..n).for_each(|_| m.do_step(h).unwrap());
            m.get_real(vr::DISTANCE).unwrap()
        };
        let (fine, coarse) = (distance(0.001, 60_000), distance(0.0025, 24_000));
        assert!((fine - 1020.0).abs() < 1e-12 && (coarse - 1020.0).abs() < 1e-12, "{fine} {coarse}");
    }

    #[test]
    fn a_serialized_state_continues_identically() {
        let mut a = RoadProfile::new();
        a.exit_initialization().unwrap();
        for _ in 0..100 {
            a.do_step(0.01).unwrap();
        }
        let mut w = Writer::default();
        a.serialize(&mut w);
        let mut r = Reader::new(&w.0);
        let mut b = RoadProfile::deserialize(&mut r).unwrap();
        r.finish().unwrap();
        for _ in 0..100 {
            a.do_step(0.01).unwrap();
            b.do_step(0.01).unwrap();
            assert_eq!(a.wheels(), b.wheels());
        }
    }
}
