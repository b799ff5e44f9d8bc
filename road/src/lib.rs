//! Road profiles for vehicle simulation: ISO 8608 random roads as a function of distance, with
//! speed bumps, potholes, steps and blocks on top, under a point of each wheel or enveloped by
//! its tyre ([`cam`]).
//!
//! The road is a function of distance, so the rear wheels see exactly what the front wheels saw
//! one wheelbase earlier, whatever the speed and the step size. Everything is computed with
//! IEEE basic arithmetic only ([`detmath`]), so the same seed gives the same road, bit for bit,
//! on every platform.

pub mod cam;
pub mod class;
pub mod detmath;
pub mod events;
pub mod isotropic;
pub mod profile;
pub mod rng;

pub use cam::TandemCam;
pub use class::RoadClass;
pub use events::{Event, EventKind, Track};
pub use profile::{Coherence, Profile, ProfileState, MAX_DISTANCE};

/// The elevations under the four wheels of a vehicle: front-left, front-right, rear-left,
/// rear-right (q1–q4), the rear wheels running one wheelbase behind the front ones.
#[derive(Clone, Debug)]
pub struct Road {
    pub profile: Profile,
    pub events: Vec<Event>,
    pub wheelbase: f64,
    /// The tyre that envelops the road; `None`: each wheel follows the road under one point.
    pub cam: Option<TandemCam>,
}

impl Road {
    pub fn new(profile: Profile, events: Vec<Event>, wheelbase: f64) -> Road {
        Road { profile, events, wheelbase, cam: None }
    }

    /// The same road under tyres that envelop it: q1–q4 are the effective road heights of `cam`.
    pub fn enveloped(self, cam: TandemCam) -> Road {
        Road { cam: Some(cam), ..self }
    }

    /// How far behind and ahead of each wheel the road is read, m.
    fn reach(&self) -> f64 {
        self.cam.as_ref().map_or(0.0, TandemCam::reach)
    }

    /// `[q1, q2, q3, q4]` with the front axle at distance `x` (on the road: finite and at most
    /// [`MAX_DISTANCE`]; anything else panics). Distances must not go back by more than the
    /// wheelbase: the profile behind the rear axle is forgotten, as it is generated, so the
    /// road holds one wheelbase of grid however far `x` jumps ahead (the time is still that of
    /// generating every grid point on the way: 50 ns each, 2.5 ms a kilometre).
    pub fn wheels(&mut self, x: f64) -> [f64; 4] {
        let rear = x - self.wheelbase;
        self.profile.reach((x + self.reach()).min(MAX_DISTANCE), rear - self.reach());
        let [front_l, front_r] = self.heights(x);
        let [rear_l, rear_r] = self.heights(rear);
        [front_l, front_r, rear_l, rear_r]
    }

    /// Whether the profile holds the grid from the rear axle to the front axle at `x`, as it
    /// does after `wheels(x)`: a restored road must, or its next read would generate the road
    /// from wherever its grid ends (up to 5e8 points) or read a forgotten part.
    pub fn holds(&self, x: f64) -> bool {
        Profile::on_road(x)
            && self.profile.holds(x - self.wheelbase - self.reach(), (x + self.reach()).min(MAX_DISTANCE))
    }

    /// d/dx of `[q1, q2, q3, q4]` with the front axle at `x` (read `wheels(x)` first): the
    /// road's slope under each wheel; times the speed it is each elevation's rate of change.
    pub fn slopes(&mut self, x: f64) -> [f64; 4] {
        let ([fl, fr], [rl, rr]) = (self.rates(x), self.rates(x - self.wheelbase));
        [fl, fr, rl, rr]
    }

    /// Left and right elevation at distance `x`, events included.
    pub fn elevations(&mut self, x: f64) -> (f64, f64) {
        elevation(&mut self.profile, &self.events, x).into()
    }

    /// What a wheel at `x` feels, left and right: the road under it, or its cam's effective height.
    fn heights(&mut self, x: f64) -> [f64; 2] {
        match self.envelopes(x) {
            None => elevation(&mut self.profile, &self.events, x),
            Some((envelopes, _)) => envelopes.map(|e| e.height),
        }
    }

    /// d/dx of [`Road::heights`].
    fn rates(&mut self, x: f64) -> [f64; 2] {
        let Some((envelopes, points)) = self.envelopes(x) else { return slope(&mut self.profile, &self.events, x) };
        let Road { profile, events, cam: Some(cam), .. } = self else { unreachable!("envelopes come from a cam") };
        let slopes: Vec<[f64; 2]> = points.iter().map(|&p| slope(profile, events, p)).collect();
        [0, 1].map(|side| cam.rate(x, &envelopes[side], |i| slopes[i][side]))
    }

    /// The cam's envelopes of both tracks for a wheel at `x` and the points it read (none
    /// without a cam). The road ends at [`MAX_DISTANCE`]: a cam reaching past it reads its
    /// last level there.
    fn envelopes(&mut self, x: f64) -> Option<([cam::Envelope; 2], Vec<f64>)> {
        let Road { profile, events, cam: Some(cam), .. } = self else { return None };
        let points: Vec<f64> = cam.points(x).map(|p| p.min(MAX_DISTANCE)).collect();
        let heights: Vec<[f64; 2]> = (profile.at_each(&points).into_iter().zip(&points))
            .map(|([left, right], &p)| {
                let event = |track| events.iter().map(|e| e.elevation(p, track)).sum::<f64>();
                [left + event(Track::Left), right + event(Track::Right)]
            })
            .collect();
        let envelopes = [Track::Left, Track::Right].map(|track| {
            let side = track as usize;
            let edges: Vec<(f64, f64)> = events
                .iter()
                .flat_map(|e| e.edges(track))
                .filter(|&(at, _)| (at - x).abs() < cam.reach())
                .map(|(at, beside)| (at, elevation(profile, events, at.min(MAX_DISTANCE))[side] + beside.max(0.0)))
                .collect();
            let heights: Vec<f64> = heights.iter().map(|h| h[side]).collect();
            cam.envelop(x, &heights, &edges)
        });
        Some((envelopes, points))
    }
}

/// Left and right elevation at distance `x`, events included.
fn elevation(profile: &mut Profile, events: &[Event], x: f64) -> [f64; 2] {
    let [left, right] = profile.at(x);
    let event = |track| events.iter().map(|e| e.elevation(x, track)).sum::<f64>();
    [left + event(Track::Left), right + event(Track::Right)]
}

/// Left and right slope at distance `x`, events included.
fn slope(profile: &mut Profile, events: &[Event], x: f64) -> [f64; 2] {
    let [left, right] = profile.slope_at(x);
    let event = |track| events.iter().map(|e| e.slope(x, track)).sum::<f64>();
    [left + event(Track::Left), right + event(Track::Right)]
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

    /// A jump far ahead generates every grid point on the way (so the road is the one a fine
    /// sampling sees) but holds only one wheelbase of them, at every moment: the window's
    /// allocation never grew past it. Before, the whole jump was held until the end (a 1e6 m
    /// jump took 760 MB).
    #[test]
    fn a_jump_far_ahead_holds_one_wheelbase_of_grid() {
        let mut jumped = road(Vec::new());
        jumped.wheels(0.0);
        let far = 100_000.0;
        let q = jumped.wheels(far);
        let window = (6.5 / profile::SPACING) as usize + 3;
        let state = jumped.profile.state();
        assert!(state.samples.len() <= window, "{} samples held", state.samples.len());
        assert!(state.samples.capacity() <= 4 * window, "the window grew to {} samples", state.samples.capacity());
        assert!(jumped.holds(far) && !jumped.holds(far + 1.0) && !jumped.holds(far - 0.1));
        let mut walked = road(Vec::new());
        let mut x = 0.0;
        while x < far {
            walked.wheels(x);
            x += 37.3;
        }
        assert_eq!(walked.wheels(far), q);
    }

    fn cam() -> TandemCam {
        let [a, b, c, spacing] = cam::DEFAULT;
        TandemCam::new(a, b, c, spacing).unwrap()
    }

    /// On a random road with a block, the enveloped road holds the grid its cams read (from
    /// behind the rear axle to ahead of the front one), the rear wheels feel what the front ones
    /// felt, the block reaches them rounded (they roll onto it before its edge, and
    /// are lower than a point follower's at it; all of it on its top), and the slopes are the derivatives of what they feel (off the kinks of the
    /// profile's grid, where they are one side's).
    #[test]
    fn an_enveloped_road_is_what_its_cams_feel() {
        let block =
            Event { kind: EventKind::Block, position: 20.0, length: 0.4, height: 0.12, left: true, right: false };
        let mut enveloped = road(vec![block]).enveloped(cam());
        let mut front = Vec::new();
        for k in 0..30_000 {
            let x = k as f64 * 1e-3;
            let q = enveloped.wheels(x);
            assert!(enveloped.holds(x) && !enveloped.holds(x + 1.0));
            front.push(q[..2].to_vec());
            if x >= 6.5 {
                let earlier = &front[k - 6500];
                assert!((q[2] - earlier[0]).abs() < 1e-12 && (q[3] - earlier[1]).abs() < 1e-12, "at {x}");
            }
        }
        // Each read on a road of its own: a road is read forward (it forgets what lies behind).
        let at = |x: f64| road(vec![block]).enveloped(cam()).wheels(x);
        let point = |x: f64| road(vec![block]).wheels(x);
        let (before, at_edge) = (at(19.95)[0] - point(19.95)[0], at(20.0)[0] - point(20.0)[0]);
        assert!(before > 0.03 && at_edge < -0.003, "{before}, {at_edge}");
        assert!((at(20.2)[0] - point(20.2)[0]).abs() < 2e-3, "{} on the top", at(20.2)[0]);
        // The right track has no block: each cam rests at least as high as the road under its
        // centre, and no higher than the road within its reach.
        let right = at(20.2)[1];
        let under = 0.5 * (point(20.2 - 0.09)[1] + point(20.2 + 0.09)[1]);
        let highest = (0..=140).map(|i| point(19.5 + 0.01 * i as f64)[1]).fold(f64::MIN, f64::max);
        assert!(right >= under && right <= highest + 1e-4, "{right} against {under} … {highest}");
        for x in [7.3013, 19.8013, 19.9513, 20.1013, 20.3513, 20.5013] {
            let mut enveloped = road(vec![block]).enveloped(cam());
            let (down, slopes) = (enveloped.wheels(x - 1e-7), enveloped.slopes(x - 1e-7));
            let up = enveloped.wheels(x + 1e-7);
            for i in 0..4 {
                let numeric = (up[i] - down[i]) / 2e-7;
                assert!(
                    (slopes[i] - numeric).abs() < 1e-3 * numeric.abs().max(1.0),
                    "{i} at {x}: {} against {numeric}",
                    slopes[i]
                );
            }
        }
    }

    #[test]
    #[should_panic(expected = "not on the road")]
    fn a_distance_that_is_not_finite_is_never_read() {
        road(Vec::new()).wheels(f64::NAN);
    }

    #[test]
    #[should_panic(expected = "not on the road")]
    fn a_distance_beyond_the_road_is_never_read() {
        road(Vec::new()).wheels(MAX_DISTANCE * 1.000001);
    }
}
