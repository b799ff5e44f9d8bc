//! ISO 8608 road profiles for the four wheels (MODEL.md, "Road input").
//!
//! Each track is the filtered white noise of MODEL.md with the one-sided temporal PSD
//! `Sq(f) = Gd(n0)·n0²·v / (f² + (nc·v)²)`, i.e. an Ornstein–Uhlenbeck process, sampled
//! exactly at the simulation step so no integration error enters the road itself.

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

/// ISO 8608 reference spatial frequency, cycles/m.
const N0: f64 = 0.1;
/// Low cut-off spatial frequency that keeps the variance finite, cycles/m.
const NC: f64 = 0.011;

/// ISO 8608 road class A–H; each class has 4 times the PSD of the one before.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RoadClass(u8);

impl RoadClass {
    /// Displacement PSD at n0, m³: the class's geometric mean (A = 16e-6, B = 64e-6, …).
    pub fn gd_n0(self) -> f64 {
        16e-6 * 4f64.powi(i32::from(self.0))
    }

    /// Stationary variance of the elevation, m²: ∫₀^∞ Sq(f) df, the same at every speed.
    pub fn variance(self) -> f64 {
        PI * self.gd_n0() * N0 * N0 / (2.0 * NC)
    }
}

impl FromStr for RoadClass {
    type Err = String;

    fn from_str(text: &str) -> Result<RoadClass, String> {
        match text.as_bytes() {
            [letter @ b'A'..=b'H'] | [letter @ b'a'..=b'h'] => Ok(RoadClass(letter.to_ascii_uppercase() - b'A')),
            _ => Err(format!("road class must be one of A…H, not {text:?}")),
        }
    }
}

impl fmt::Display for RoadClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", char::from(b'A' + self.0))
    }
}

/// xoshiro256** seeded through splitmix64, with Box–Muller normals: small, fast and fully
/// deterministic, so the same seed gives the same road on every machine.
#[derive(Debug, Clone)]
struct Rng {
    state: [u64; 4],
    spare_normal: Option<f64>,
}

impl Rng {
    /// Stream `stream` of `seed`: distinct streams start from unrelated states.
    fn new(seed: u64, stream: u64) -> Rng {
        let mut splitmix = mix(seed) ^ mix(stream.wrapping_add(0x5EED));
        let state = [(); 4].map(|()| {
            splitmix = splitmix.wrapping_add(0x9E37_79B9_7F4A_7C15);
            mix(splitmix)
        });
        Rng { state, spare_normal: None }
    }

    fn next_u64(&mut self) -> u64 {
        let s = &mut self.state;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// A standard normal deviate.
    fn normal(&mut self) -> f64 {
        if let Some(spare) = self.spare_normal.take() {
            return spare;
        }
        // u1 in (0, 1] keeps the logarithm finite.
        let u1 = ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64;
        let u2 = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let radius = (-2.0 * u1.ln()).sqrt();
        let (sin, cos) = (2.0 * PI * u2).sin_cos();
        self.spare_normal = Some(radius * sin);
        radius * cos
    }
}

/// splitmix64's output function: a bijective 64-bit mixer.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// What a road is made of: its class, the vehicle speed (m/s) and the random seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadSpec {
    pub class: RoadClass,
    pub speed: f64,
    pub seed: u64,
}

/// One wheel track sampled every `dt` from time `start`, linearly interpolated in between.
#[derive(Debug, Clone)]
struct Track {
    start: f64,
    dt: f64,
    samples: Vec<f64>,
}

impl Track {
    /// The exact discretization of dq = −a·q·dt + noise: q[k+1] = e^(−a·dt)·q[k] + σ·√(1 − e^(−2a·dt))·ξ[k],
    /// with q[0] drawn from the stationary distribution N(0, σ²).
    fn ornstein_uhlenbeck(spec: &RoadSpec, stream: u64, start: f64, dt: f64, len: usize) -> Track {
        let mut rng = Rng::new(spec.seed, stream);
        let sigma = spec.class.variance().sqrt();
        let decay = (-2.0 * PI * NC * spec.speed * dt).exp();
        let innovation = sigma * (1.0 - decay * decay).sqrt();
        let mut q = sigma * rng.normal();
        let samples = (0..len)
            .map(|_| {
                let current = q;
                q = decay * q + innovation * rng.normal();
                current
            })
            .collect();
        Track { start, dt, samples }
    }

    fn at(&self, t: f64) -> f64 {
        let position = ((t - self.start) / self.dt).max(0.0);
        let last = self.samples.len() - 1;
        let index = (position.floor() as usize).min(last - 1);
        let fraction = (position - index as f64).min(1.0);
        self.samples[index] + fraction * (self.samples[index + 1] - self.samples[index])
    }
}

/// The elevations under the four wheels: independent left and right tracks, each rear wheel
/// running over its front wheel's track `wheelbase / speed` later.
#[derive(Debug, Clone)]
pub struct Road {
    left: Track,
    right: Track,
    delay: f64,
}

impl Road {
    /// A road for times 0…`duration`, sampled at `dt`; the tracks start at −delay so the rear
    /// wheels have road from the first step on.
    pub fn generate(spec: &RoadSpec, wheelbase: f64, dt: f64, duration: f64) -> Road {
        let delay = wheelbase / spec.speed;
        let len = ((duration + delay) / dt).ceil() as usize + 2;
        let track = |stream| Track::ornstein_uhlenbeck(spec, stream, -delay, dt, len);
        Road { left: track(0), right: track(1), delay }
    }

    /// `[q1, q2, q3, q4]` = front-left, front-right, rear-left, rear-right at time `t`.
    pub fn at(&self, t: f64) -> [f64; 4] {
        let rear = t - self.delay;
        [self.left.at(t), self.right.at(t), self.left.at(rear), self.right.at(rear)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.0025;
    const SPEED: f64 = 20.0;

    fn class_b() -> RoadSpec {
        RoadSpec { class: "B".parse().unwrap(), speed: SPEED, seed: 7 }
    }

    /// 2^20 samples of the front-left and front-right elevations (about 44 minutes).
    fn long_run(spec: &RoadSpec) -> (Vec<f64>, Vec<f64>) {
        let road = Road::generate(spec, 6.5, DT, (1 << 20) as f64 * DT);
        (0..1 << 20).map(|k| road.at(k as f64 * DT)).map(|q| (q[0], q[1])).unzip()
    }

    /// The target one-sided PSD of MODEL.md, m²/Hz.
    fn target_psd(spec: &RoadSpec, f: f64) -> f64 {
        let corner = NC * spec.speed;
        spec.class.gd_n0() * N0 * N0 * spec.speed / (f * f + corner * corner)
    }

    /// One-sided Welch estimate at frequency `f`: Hann windows of `segment` samples, 50 %
    /// overlap, each periodogram evaluated directly at `f`.
    fn welch_psd(x: &[f64], dt: f64, segment: usize, f: f64) -> f64 {
        let window: Vec<f64> = (0..segment).map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / segment as f64).cos()).collect();
        let window_power: f64 = window.iter().map(|w| w * w).sum();
        let starts: Vec<usize> = (0..=x.len() - segment).step_by(segment / 2).collect();
        let total: f64 = starts
            .iter()
            .map(|&start| {
                let (re, im) = x[start..start + segment].iter().zip(&window).enumerate().fold(
                    (0.0, 0.0),
                    |(re, im), (i, (x, w))| {
                        let (sin, cos) = (2.0 * PI * f * i as f64 * dt).sin_cos();
                        (re + w * x * cos, im - w * x * sin)
                    },
                );
                re * re + im * im
            })
            .sum();
        2.0 * dt * total / (window_power * starts.len() as f64)
    }

    #[test]
    fn classes_follow_iso_8608() {
        let gd = |class: &str| class.parse::<RoadClass>().unwrap().gd_n0();
        assert_eq!(gd("A"), 16e-6);
        assert_eq!(gd("B"), 64e-6);
        assert_eq!(gd("c"), 256e-6);
        assert!((gd("H") - 262144e-6).abs() < 1e-12);
        assert_eq!("B".parse::<RoadClass>().unwrap().to_string(), "B");
        for bad in ["I", "", "BB", "1"] {
            assert!(bad.parse::<RoadClass>().is_err(), "{bad:?} accepted");
        }
    }

    #[test]
    fn normals_are_standard() {
        let mut rng = Rng::new(1, 0);
        let draws: Vec<f64> = (0..200_000).map(|_| rng.normal()).collect();
        let mean = draws.iter().sum::<f64>() / draws.len() as f64;
        let variance = draws.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / draws.len() as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((variance - 1.0).abs() < 0.01, "variance {variance}");
    }

    #[test]
    fn same_seed_same_road_other_seed_other_road() {
        let spec = class_b();
        let sample = |spec: &RoadSpec| Road::generate(spec, 6.5, DT, 1.0).at(0.5);
        assert_eq!(sample(&spec), sample(&spec));
        assert_ne!(sample(&spec), sample(&RoadSpec { seed: 8, ..spec }));
    }

    #[test]
    fn rear_wheels_follow_the_front_track() {
        let road = Road::generate(&class_b(), 6.5, DT, 5.0);
        let delay = 6.5 / SPEED;
        for t in [0.0, 0.1, 1.234_567, 4.9] {
            let (now, earlier) = (road.at(t), road.at(t - delay));
            assert!((now[2] - earlier[0]).abs() < 1e-12, "left at {t}");
            assert!((now[3] - earlier[1]).abs() < 1e-12, "right at {t}");
        }
    }

    #[test]
    fn variance_is_the_integral_of_the_psd() {
        let spec = class_b();
        let (left, right) = long_run(&spec);
        for track in [&left, &right] {
            let variance = track.iter().map(|q| q * q).sum::<f64>() / track.len() as f64;
            let ratio = variance / spec.class.variance();
            assert!((ratio - 1.0).abs() < 0.08, "variance ratio {ratio}");
        }
    }

    #[test]
    fn left_and_right_are_uncorrelated() {
        let (left, right) = long_run(&class_b());
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
        let correlation = dot(&left, &right) / (dot(&left, &left) * dot(&right, &right)).sqrt();
        assert!(correlation.abs() < 0.1, "correlation {correlation}");
    }

    #[test]
    fn welch_psd_matches_iso_8608() {
        let spec = class_b();
        let (left, _) = long_run(&spec);
        for f in [1.0, 2.0, 5.0, 10.0, 20.0] {
            let ratio = welch_psd(&left, DT, 4096, f) / target_psd(&spec, f);
            assert!((ratio - 1.0).abs() < 0.15, "PSD ratio {ratio} at {f} Hz");
        }
    }
}
