//! Road profiles for vehicle simulation: ISO 8608 random roads as a function of distance, with
//! speed bumps, potholes and steps on top.
//!
//! The road is a function of distance, so the rear wheels see exactly what the front wheels saw
//! one wheelbase earlier, whatever the speed and the step size. Everything is computed with
//! IEEE basic arithmetic only ([`detmath`]), so the same seed gives the same road, bit for bit,
//! on every platform.

pub mod class;
pub mod detmath;
pub mod events;
pub mod profile;
pub mod rng;

pub use class::RoadClass;
pub use events::{Event, EventKind, Track};
pub use profile::{Profile, ProfileState};

/// The elevations under the four wheels of a vehicle: front-left, front-right, rear-left,
/// rear-right (q1–q4), the rear wheels running one wheelbase behind the front ones.
#[derive(Clone, Debug)]
pub struct Road {
    pub profile: Profile,
    pub events: Vec<Event>,
    pub wheelbase: f64,
}

impl Road {
    pub fn new(profile: Profile, events: Vec<Event>, wheelbase: f64) -> Road {
        Road { profile, events, wheelbase }
    }

    /// `[q1, q2, q3, q4]` with the front axle at distance `x`. Distances must not go back by
    /// more than the wheelbase: the profile behind the rear axle is forgotten.
    pub fn wheels(&mut self, x: f64) -> [f64; 4] {
        let rear = x - self.wheelbase;
        let (front_l, front_r) = self.elevations(x);
        let (rear_l, rear_r) = self.elevations(rear);
        self.profile.forget_before(rear);
        [front_l, front_r, rear_l, rear_r]
    }

    /// Left and right elevation at distance `x`, events included.
    pub fn elevations(&mut self, x: f64) -> (f64, f64) {
        let [left, right] = self.profile.at(x);
        let event = |track| self.events.iter().map(|e| e.elevation(x, track)).sum::<f64>();
        (left + event(Track::Left), right + event(Track::Right))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn road(events: Vec<Event>) -> Road {
        Road::new(Profile::new("B".parse().unwrap(), 11, 0.0), events, 6.5)
    }

    #[test]
    fn rear_wheels_see_what_the_front_wheels_saw_a_wheelbase_earlier() {
        let bump = Event { kind: EventKind::Bump, position: 20.0, length: 0.5, height: 0.08, left: true, right: true };
        let mut r = road(vec![bump]);
        let mut history = Vec::new();
        let mut x = 0.0;
        for k in 0..20_000 {
            // An irregular advance, as with a varying speed.
            x += 0.001 + 0.004 * ((k % 7) as f64 / 7.0);
            let q = r.wheels(x);
            history.push((x, q));
        }
        let mut reference = road(vec![bump]);
        for &(x, q) in history.iter().step_by(97) {
            let (l, r) = reference.elevations(x - 6.5);
            assert_eq!((q[2], q[3]), (l, r), "at {x}");
        }
        let over_bump = history.iter().find(|(x, _)| (*x - 20.25).abs() < 0.003).unwrap();
        assert!(over_bump.1[0] > 0.07);
    }
}
