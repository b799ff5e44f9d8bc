//! RoadProfile's parameters, the road they make, and where on it a vehicle may be.

use crate::variables::{vr, Enveloping};
use fmi2::ModelResult;
use road::profile::ORIGIN;
use road::{Event, EventKind, Profile, Road, RoadClass, TandemCam, MAX_DISTANCE};

/// The most one step may advance the road, m (10 km). A step's work is generating the grid it
/// passes over, 50 ns a point every 2 cm, so this bounds a step to 5e5 points (about 25 ms);
/// its memory is one wheelbase of grid whatever the advance (`Road::wheels`). Longer steps are
/// refused rather than taken slowly: a 5e4 s step at 20 m/s (1000 km) took 3 s and 760 MB,
/// and one of 1e307 s made the distance NaN. 10 km is 100 s at the speed's top of 100 m/s
/// (500 s at the default 20 m/s): a vehicle that gets one road input per 10 km sees nothing of
/// a road whose shortest wavelength is 4 cm, so no meaningful co-simulation steps further;
/// a master that must cover the distance takes several steps, and the work is the same.
pub const MAX_ADVANCE: f64 = 1e4;

/// The largest rounding error the distance may carry, m. `compensation` sums the rounding of
/// every step's advance, each below half an ulp of the distance (9.3e-10 m at the end of the
/// road): a metre is a billion steps all rounding the same way. A restored state beyond it is
/// refused (and so, to keep every state a step reaches restorable, is a step beyond it).
pub const MAX_COMPENSATION: f64 = 1.0;

/// Whether the front axle may be at `distance + compensation`: on the road, with the rear axle
/// on its grid, and carrying no more than a rounding error.
pub fn check_motion(distance: f64, compensation: f64, wheelbase: f64) -> ModelResult<()> {
    let position = distance + compensation;
    if !(compensation.abs() <= MAX_COMPENSATION && position.is_finite()) {
        return Err(format!(
            "a distance of {distance:?} m with a rounding error of {compensation:?} m (at most {MAX_COMPENSATION} m) is no position on the road"
        ));
    }
    if position > MAX_DISTANCE {
        return Err(format!(
            "the front axle would be at {position:?} m, beyond the end of the road at {MAX_DISTANCE} m"
        ));
    }
    if position - wheelbase < ORIGIN {
        return Err(format!(
            "the rear axle would be at {:?} m, before the road's start at {ORIGIN} m",
            position - wheelbase
        ));
    }
    Ok(())
}

/// The Real parameters and the Integer ones.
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
    pub cam_a: f64,
    pub cam_b: f64,
    pub cam_c: f64,
    pub cam_spacing: f64,
    pub road_class: i32,
    pub seed: i32,
    pub event_kinds: [i32; 3],
    pub event_tracks: [i32; 3],
    pub enveloping: i32,
}

impl Default for Params {
    /// VehicleCargo's wheelbase (L1 + L2), an independent class-B road, no events, point tyres
    /// (the cam's size that of a 315/80R22.5 truck tyre).
    fn default() -> Self {
        let [cam_a, cam_b, cam_c, cam_spacing] = road::cam::DEFAULT;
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
            cam_a,
            cam_b,
            cam_c,
            cam_spacing,
            road_class: 2,
            seed: 1,
            event_kinds: [0; 3],
            event_tracks: [0; 3],
            enveloping: Enveloping::None as i32,
        }
    }
}

pub const EVENT_KINDS: [u32; 3] = [vr::EVENT1_KIND, vr::EVENT2_KIND, vr::EVENT3_KIND];
pub const EVENT_TRACKS: [u32; 3] = [vr::EVENT1_TRACKS, vr::EVENT2_TRACKS, vr::EVENT3_TRACKS];
pub const OUTPUTS: [u32; 4] = [vr::Q1, vr::Q2, vr::Q3, vr::Q4];

impl Params {
    /// The field behind each Real parameter of the XML: the one place that maps them (a
    /// parameter of the XML without a field here is refused by `real_parameter`, and a test
    /// checks that each has one).
    pub fn real(&mut self, vr: u32) -> Option<&mut f64> {
        Some(match vr {
            vr::WHEELBASE => &mut self.wheelbase,
            vr::LR_CORRELATION => &mut self.lr_correlation,
            vr::EVENT1_POSITION => &mut self.event1_position,
            vr::EVENT1_LENGTH => &mut self.event1_length,
            vr::EVENT1_HEIGHT => &mut self.event1_height,
            vr::EVENT2_POSITION => &mut self.event2_position,
            vr::EVENT2_LENGTH => &mut self.event2_length,
            vr::EVENT2_HEIGHT => &mut self.event2_height,
            vr::EVENT3_POSITION => &mut self.event3_position,
            vr::EVENT3_LENGTH => &mut self.event3_length,
            vr::EVENT3_HEIGHT => &mut self.event3_height,
            vr::CAM_A => &mut self.cam_a,
            vr::CAM_B => &mut self.cam_b,
            vr::CAM_C => &mut self.cam_c,
            vr::CAM_SPACING => &mut self.cam_spacing,
            _ => return None,
        })
    }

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
                    4 => EventKind::Block,
                    _ => return None,
                };
                Some(Event { kind, position, length, height, left: tracks != 2, right: tracks != 1 })
            })
            .collect()
    }

    /// The road the parameters make, or why the cam's size makes none (each size is within its
    /// range, checked as it is set, but two of them may not fit: a spacing of at least twice
    /// the half length).
    pub fn road(&self) -> ModelResult<Road> {
        let class = RoadClass::from_number(self.road_class.into()).expect("the range of road_class is checked");
        let road = Road::new(Profile::new(class, self.seed as u64, self.lr_correlation), self.events(), self.wheelbase);
        match Enveloping::from_value(self.enveloping).expect("the range of enveloping is checked") {
            Enveloping::None => Ok(road),
            Enveloping::TandemCam => {
                Ok(road.enveloped(TandemCam::new(self.cam_a, self.cam_b, self.cam_c, self.cam_spacing)?))
            }
        }
    }

    pub fn integer(&mut self, vr: u32) -> Option<&mut i32> {
        match vr {
            vr::ROAD_CLASS => Some(&mut self.road_class),
            vr::SEED => Some(&mut self.seed),
            vr::ENVELOPING => Some(&mut self.enveloping),
            _ => EVENT_KINDS
                .iter()
                .position(|&v| v == vr)
                .map(|i| &mut self.event_kinds[i])
                .or_else(|| EVENT_TRACKS.iter().position(|&v| v == vr).map(|i| &mut self.event_tracks[i])),
        }
    }
}
