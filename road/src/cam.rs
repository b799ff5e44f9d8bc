//! The tandem elliptical cam (Schmeitz 2004; Pacejka, Tire and Vehicle Dynamics, 2012, ch. 10):
//! the road a tyre feels, rather than the road under one point of it.
//!
//! A point follower passes every wavelength of the road to its wheel, and a vertical edge as an
//! instantaneous step; a real tyre meets a 12 cm block over its contact length and rolls onto it.
//! Two cams of the shape `(x/a)^c + (z/b)^c = 1`, `spacing` apart, slide over the road; each rests
//! on the highest point of the road beneath it, and the wheel's effective road height is the mean
//! of their heights. Everything is computed with IEEE basic arithmetic ([`crate::detmath`]), so
//! the enveloped road is as bit-identical across platforms as the point road.

use crate::detmath;

/// The spacing of the points where a cam reads the road, m (about): fine enough that the
/// sampled maximum errs by under 0.1 mm for the default cam, coarse enough that a wheel reads
/// 277 points a step with it (at most 803, for the longest cam and the shortest spacing).
const SAMPLE: f64 = 0.005;

/// How close to a read point's height an edge's is taken to be that point, m: the rounding of
/// the two lifts, far below anything the road resolves.
const TIE: f64 = 1e-12;

/// The cam's size for a 315/80R22.5 truck tyre (MODEL.md: estimates from its nominal size):
/// half length `a`, half height `b`, exponent `c`, spacing of the two cams, m, m, 1, m.
pub const DEFAULT: [f64; 4] = [0.6, 0.54, 1.8, 0.18];

/// The bounds a cam's size must keep (as RoadProfile's parameters declare them): beyond them it
/// is no tyre's cam, or it reads a road so long (a 1e9 m cam) that a step never ends.
pub const HALF_LENGTH: (f64, f64) = (0.05, 2.0);
pub const HALF_HEIGHT: (f64, f64) = (0.05, 2.0);
pub const EXPONENT: (f64, f64) = (1.0, 10.0);
pub const SPACING: (f64, f64) = (0.01, 1.0);

#[derive(Clone, Debug, PartialEq)]
pub struct TandemCam {
    a: f64,
    b: f64,
    c: f64,
    spacing: f64,
    /// The spacing of the read points: `spacing / lead`, so both cams read the same points.
    step: f64,
    /// The front cam's centre is `lead` read points ahead of the rear cam's.
    lead: usize,
    /// The cam's lift above its lowest point at 0, 1, 2 … read points from its centre (to `a`).
    lifts: Vec<f64>,
}

/// Where a cam rests on the road: on a read point (its index) or on the top of a vertical edge.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rest {
    Point(usize),
    Edge(f64),
}

/// A wheel's effective road height, and where each cam (rear, front) rests for its rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Envelope {
    pub height: f64,
    rests: [Rest; 2],
}

impl TandemCam {
    /// A cam of half length `a`, half height `b`, exponent `c` and spacing `spacing` (m, m, 1,
    /// m), or why it is none, naming RoadProfile's parameter: each within its bounds (NaN in
    /// none), and the two cams overlapping (`spacing < 2a`), as a tyre's contact is one.
    pub fn new(a: f64, b: f64, c: f64, spacing: f64) -> Result<TandemCam, String> {
        for (name, value, (lo, hi)) in [
            ("cam_a", a, HALF_LENGTH),
            ("cam_b", b, HALF_HEIGHT),
            ("cam_c", c, EXPONENT),
            ("cam_spacing", spacing, SPACING),
        ] {
            if !(lo..=hi).contains(&value) {
                return Err(format!("{name} = {value} makes no cam: it must lie in [{lo}, {hi}]"));
            }
        }
        if spacing >= 2.0 * a {
            return Err(format!(
                "cam_spacing = {spacing} m is not below twice cam_a = {a} m: the two cams would not overlap in one contact"
            ));
        }
        let lead = (spacing / SAMPLE).round().max(1.0) as usize;
        let step = spacing / lead as f64;
        let lifts = (0..=(a / step).floor() as usize).map(|k| lift(a, b, c, k as f64 * step)).collect();
        Ok(TandemCam { a, b, c, spacing, step, lead, lifts })
    }

    /// How far behind and ahead of a wheel the road is read, m, with one read point more
    /// against the rounding of the points' positions.
    pub fn reach(&self) -> f64 {
        0.5 * self.spacing + self.step * self.lifts.len() as f64
    }

    /// Where the road is read for a wheel at `x`, rearmost first: the heights handed to
    /// [`TandemCam::envelop`] are the road's at these points.
    pub fn points(&self, x: f64) -> impl Iterator<Item = f64> + '_ {
        let (rear, k) = (x - 0.5 * self.spacing, self.lifts.len() - 1);
        (0..2 * k + self.lead + 1).map(move |i| rear + (i as f64 - k as f64) * self.step)
    }

    /// The effective road height of a wheel at `x`, from the road's `heights` at
    /// [`TandemCam::points`]`(x)` and the tops of its vertical edges `(position, height)`, on
    /// which a cam may rest between read points.
    pub fn envelop(&self, x: f64, heights: &[f64], edges: &[(f64, f64)]) -> Envelope {
        let k = self.lifts.len() - 1;
        let cam = |first: usize, centre: f64| {
            let mut best = (f64::NEG_INFINITY, Rest::Point(first + k));
            for (j, lift) in self.lifts.iter().enumerate() {
                for i in [first + k - j, first + k + j] {
                    if heights[i] - lift > best.0 {
                        best = (heights[i] - lift, Rest::Point(i));
                    }
                }
            }
            // An edge wins a tie with a read point on it: the point's rate would be the road's
            // slope there (none, on a block's top), where the edge stands still as the cam slides.
            for &(position, top) in edges {
                let u = position - centre;
                let height = top - lift(self.a, self.b, self.c, u.abs());
                if u.abs() < self.a && height >= best.0 - TIE {
                    best = (height.max(best.0), Rest::Edge(position));
                }
            }
            best
        };
        let (rear, front) = (cam(0, x - 0.5 * self.spacing), cam(self.lead, x + 0.5 * self.spacing));
        Envelope { height: 0.5 * (rear.0 + front.0), rests: [rear.1, front.1] }
    }

    /// d/dx of the effective height at `x`, where `envelope` is [`TandemCam::envelop`]`(x, …)`
    /// and `slope` the road's slope at a read point (by its index): a cam on a read point rises
    /// with the road there, one on an edge's top as its profile slides under the edge.
    pub fn rate(&self, x: f64, envelope: &Envelope, mut slope: impl FnMut(usize) -> f64) -> f64 {
        let centres = [x - 0.5 * self.spacing, x + 0.5 * self.spacing];
        let mut rate = |rest, centre: f64| match rest {
            Rest::Point(i) => slope(i),
            Rest::Edge(position) => self.lift_slope(position - centre),
        };
        0.5 * (rate(envelope.rests[0], centres[0]) + rate(envelope.rests[1], centres[1]))
    }

    /// d lift/du at `u` from the centre (|u| < a): the lift's derivative, with the sign of `u`.
    fn lift_slope(&self, u: f64) -> f64 {
        let (a, b, c) = (self.a, self.b, self.c);
        let s = power(u.abs() / a, c);
        u.signum() * b / a * power(u.abs() / a, c - 1.0) * power(1.0 - s, 1.0 / c - 1.0)
    }
}

/// How far the cam's lower edge lies above its lowest point at distance `u` (≤ a) from its
/// centre: `b·(1 − (1 − (u/a)^c)^(1/c))`, 0 at the centre and `b` at the ends.
fn lift(a: f64, b: f64, c: f64, u: f64) -> f64 {
    b * (1.0 - power(1.0 - power(u / a, c), 1.0 / c))
}

/// `x^y` for `x ≥ 0` (0 for 0, as the lift needs), from [`detmath`]'s exp and ln.
fn power(x: f64, y: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    detmath::exp((y * detmath::ln(x)).max(-699.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Event, EventKind, Track};

    fn cam() -> TandemCam {
        let [a, b, c, spacing] = DEFAULT;
        TandemCam::new(a, b, c, spacing).unwrap()
    }

    /// The effective height and its rate at `x` over the single-track road `events` on `base`.
    fn over(cam: &TandemCam, x: f64, base: &dyn Fn(f64) -> f64, events: &[Event]) -> (f64, f64) {
        let z = |p: f64| base(p) + events.iter().map(|e| e.elevation(p, Track::Left)).sum::<f64>();
        let points: Vec<f64> = cam.points(x).collect();
        let heights: Vec<f64> = points.iter().map(|&p| z(p)).collect();
        let edges: Vec<(f64, f64)> = events
            .iter()
            .flat_map(|e| e.edges(Track::Left))
            .map(|(at, beside)| (at, z(at) + beside.max(0.0)))
            .collect();
        let envelope = cam.envelop(x, &heights, &edges);
        let events_slope = |p: f64| events.iter().map(|e| e.slope(p, Track::Left)).sum::<f64>();
        let slope = |p: f64| (base(p + 1e-7) - base(p - 1e-7)) / 2e-7 + events_slope(p);
        (envelope.height, cam.rate(x, &envelope, |i| slope(points[i])))
    }

    fn block(length: f64, height: f64) -> Event {
        Event { kind: EventKind::Block, position: 10.0, length, height, left: true, right: false }
    }

    #[test]
    fn a_flat_road_gives_zero() {
        let cam = cam();
        for x in [-3.0, 0.0, 0.123, 17.5] {
            assert_eq!(over(&cam, x, &|_| 0.0, &[]), (0.0, 0.0));
        }
    }

    /// A wave much longer than the contact reaches the wheel as it is: the cam rests on the road
    /// right under it, and its rate is the road's.
    #[test]
    fn over_a_long_wave_the_height_follows_the_road() {
        let cam = cam();
        let (amplitude, k) = (0.05, std::f64::consts::TAU / 20.0);
        let wave = move |p: f64| amplitude * (k * p).sin();
        for i in 0..200 {
            let x = 0.1 * i as f64;
            let (w, rate) = over(&cam, x, &wave, &[]);
            assert!((w - wave(x)).abs() < 1e-3 * amplitude, "at {x}: {w} against {}", wave(x));
            assert!((rate - amplitude * k * (k * x).cos()).abs() < 0.02 * amplitude * k, "at {x}: rate {rate}");
        }
    }

    /// The rate integrates to the step's height: the cam rolls onto the step, from 0 a little
    /// before it to H a little after it, continuously.
    #[test]
    fn the_slope_of_a_step_integrates_to_its_height() {
        let cam = cam();
        for height in [0.05, 0.12, -0.08] {
            let step = Event { kind: EventKind::Step, position: 10.0, length: 0.5, height, left: true, right: false };
            let dx = 1e-4;
            let (mut integral, mut last) = (0.0, over(&cam, 9.0, &|_| 0.0, &[step]));
            assert_eq!(last.0, 0.0);
            for i in 1..=20_000 {
                let now = over(&cam, 9.0 + i as f64 * dx, &|_| 0.0, &[step]);
                assert!((now.0 - last.0).abs() < 0.002 * height.abs(), "a jump at {}", 9.0 + i as f64 * dx);
                integral += 0.5 * (now.1 + last.1) * dx;
                last = now;
            }
            assert_eq!(last.0, height);
            assert!((integral - height).abs() < 1e-3 * height.abs(), "{integral} for a step of {height}");
        }
    }

    /// A cleat shorter than the contact never lifts the wheel by its height: one cam at most
    /// rests on it. A point follower would take all of it.
    #[test]
    fn a_cleat_shorter_than_the_contact_is_lower_than_it_is_tall() {
        let cam = cam();
        let cleat = block(0.05, 0.02);
        let highest = (0..4000).map(|i| over(&cam, 9.0 + 5e-4 * i as f64, &|_| 0.0, &[cleat]).0).fold(0.0, f64::max);
        assert!(highest < 0.8 * 0.02 && highest > 0.5 * 0.02, "{highest}");
        // A block longer than the contact carries both cams: the wheel rides on its top.
        let long = block(1.0, 0.12);
        assert_eq!(over(&cam, 10.5, &|_| 0.0, &[long]).0, 0.12);
        assert!(over(&cam, 10.0, &|_| 0.0, &[long]).0 < 0.12);
    }

    #[test]
    fn the_rate_is_the_height_s_derivative() {
        let cam = cam();
        let road = [
            block(0.3, 0.1),
            Event { kind: EventKind::Bump, position: 12.0, length: 0.8, height: 0.04, left: true, right: false },
        ];
        for x in [9.5, 9.8, 9.95, 10.02, 10.2, 10.35, 10.45, 11.7, 12.1, 12.4] {
            let (_, rate) = over(&cam, x, &|_| 0.0, &road);
            let numeric = (over(&cam, x + 1e-6, &|_| 0.0, &road).0 - over(&cam, x - 1e-6, &|_| 0.0, &road).0) / 2e-6;
            assert!((rate - numeric).abs() < 1e-3 * numeric.abs().max(0.01), "at {x}: {rate} against {numeric}");
        }
    }

    #[test]
    fn sizes_that_make_no_cam_are_refused_by_name() {
        let [a, b, c, spacing] = DEFAULT;
        for (size, says) in [
            ([f64::NAN, b, c, spacing], "cam_a = NaN"),
            ([-0.6, b, c, spacing], "cam_a = -0.6"),
            ([1e9, b, c, spacing], "cam_a = 1000000000"),
            ([a, 0.0, c, spacing], "cam_b = 0"),
            ([a, b, 0.0, spacing], "cam_c = 0"),
            ([a, b, -1.8, spacing], "cam_c = -1.8"),
            ([a, b, c, f64::INFINITY], "cam_spacing = inf"),
            ([0.1, b, c, 0.2], "cam_spacing = 0.2 m is not below twice cam_a = 0.1 m"),
        ] {
            let error = TandemCam::new(size[0], size[1], size[2], size[3]).unwrap_err();
            assert!(error.starts_with(says), "{size:?}: {error}");
        }
    }
}
