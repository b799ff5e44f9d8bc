//! The random ISO 8608 profile of the two wheel tracks as a function of distance.
//!
//! Each track is spatially filtered white noise, an Ornstein–Uhlenbeck process in distance
//! with the one-sided PSD Gd(n) = Gd(n0)·n0²/(n² + nc²), sampled exactly on a fixed grid and
//! linearly interpolated in between. The grid is generated lazily as the vehicle advances
//! and forgotten behind the rear axle as it is generated ([`Profile::reach`]), so memory stays
//! bounded on a road of any length and for an advance of any size.

use crate::class::{RoadClass, NC};
use crate::detmath;
use crate::isotropic::Isotropic;
use crate::rng::{Rng, MAX_NORMAL};
use std::collections::VecDeque;
use std::f64::consts::PI;

/// Grid spacing, m: linear interpolation then loses under 0.3 % of the PSD below 1 cycle/m
/// (20 Hz at 20 m/s).
pub const SPACING: f64 = 0.02;
/// Where the grid starts, m: a rear axle up to 100 m behind the start has road under it.
pub const ORIGIN: f64 = -100.0;

/// The length of the road, m: no distance beyond it is read, and a non-finite one never.
///
/// Why 1e7 m (10,000 km):
/// - No run comes near it: it is 28 hours at the speed input's top of 100 m/s, six days at
///   the default 20 m/s; VehicleCargo's longest test is an hour (72 km).
/// - f64 resolves the 2 cm grid there with room to spare: an ulp of 1e7 is 1.9e-9 m, 1e-7 of a
///   grid spacing, so the interpolation and the rear axle's offset (one wheelbase behind) are
///   exact to a nanometre. The resolution degrades in proportion to the distance (at 1e13 m an
///   ulp is 2 mm, a tenth of the grid), so a bound is needed somewhere; this one costs nothing.
/// - It is as far as the events reach: their positions are declared up to 1e7 m.
/// - Reaching it means generating 5e8 grid points (≈ 25 s at 50 ns each): the work of a run
///   is proportional to its distance, and this keeps even that finite.
pub const MAX_DISTANCE: f64 = 1e7;

/// The largest magnitude of a process value, m, that a restored state may hold (and twice
/// that for a sample). No road comes near it: the polar normals are below [`MAX_NORMAL`] in
/// magnitude, so a process that starts below a bound B stays below it whenever
/// innovation·MAX_NORMAL/(1 − decay) ≤ B, which is 284 m for class H (σ = 0.61 m); a track
/// (ρ·a + √(1 − ρ²)·b) stays below √2 of the processes' bound. From a state within these
/// bounds every later one is within them too (so every state a road reaches can be restored),
/// and the interpolation's differences stay finite (f64 overflows them from 9e307).
pub const MAX_PROCESS: f64 = 1e3;

/// How the left and right tracks are related.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Coherence {
    /// right = ρ·left + √(1 − ρ²)·independent: the coherence is ρ² at every wavelength.
    Correlation(f64),
    /// Two lines [`crate::isotropic::TRACK_WIDTH`] apart on one isotropic surface: coherence
    /// (x·K1(x))², near 1 for long waves, near 0 for waves shorter than the track width.
    Isotropic,
}

impl std::str::FromStr for Coherence {
    type Err = String;

    /// `"isotropic"` or a correlation in [0, 1].
    fn from_str(text: &str) -> Result<Coherence, String> {
        if text == "isotropic" {
            return Ok(Coherence::Isotropic);
        }
        match text.parse::<f64>() {
            Ok(rho) if (0.0..=1.0).contains(&rho) => Ok(Coherence::Correlation(rho)),
            _ => Err(format!("coherence {text:?} is neither \"isotropic\" nor a correlation in [0, 1]")),
        }
    }
}

impl std::fmt::Display for Coherence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Coherence::Correlation(rho) => write!(f, "{rho}"),
            Coherence::Isotropic => f.write_str("isotropic"),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    class: RoadClass,
    /// Correlation ρ of the left and right tracks (their coherence is ρ² at every wavelength);
    /// unused by an isotropic profile.
    correlation: f64,
    /// The look-ahead of an isotropic profile (None: the tracks are correlated by ρ). It is
    /// not part of [`ProfileState`]: an isotropic road cannot be saved and restored.
    isotropic: Option<Box<Isotropic>>,
    /// The OU step's constants, [`Steps::of`] the class: computed once, since every grid point
    /// needs them and `detmath::exp` costs as much as the rest of a grid step.
    steps: Steps,
    state: ProfileState,
}

/// The exact discretization of the OU process over one grid spacing: x' = decay·x + innovation·ξ.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Steps {
    decay: f64,
    innovation: f64,
}

impl Steps {
    fn of(class: RoadClass) -> Steps {
        let decay = detmath::exp(-2.0 * PI * NC * SPACING);
        Steps { decay, innovation: class.variance().sqrt() * (1.0 - decay * decay).sqrt() }
    }
}

/// Everything that evolves as the road is generated: with the class and correlation it
/// reproduces the rest of the road exactly (an FMU state holds it).
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileState {
    pub rngs: [Rng; 2],
    /// The last values of the two independent processes.
    pub processes: [f64; 2],
    /// Grid index of `samples[0]`.
    pub first: u64,
    /// Left and right elevation at consecutive grid points.
    pub samples: VecDeque<[f64; 2]>,
}

impl Profile {
    /// The road of `seed`: independent tracks for correlation 0, identical ones for 1.
    pub fn new(class: RoadClass, seed: u64, correlation: f64) -> Profile {
        Profile::with(class, seed, Coherence::Correlation(correlation))
    }

    /// The road of `seed` whose tracks have the given coherence. The left track of an
    /// isotropic road is the first process [`crate::isotropic::HALF_TAPS`] points later than
    /// that of a correlated one of the same seed (the filters reach that far back).
    pub fn with(class: RoadClass, seed: u64, coherence: Coherence) -> Profile {
        let (correlation, isotropic) = match coherence {
            Coherence::Correlation(rho) => (rho, None),
            Coherence::Isotropic => (0.0, Some(Box::default())),
        };
        assert!((0.0..=1.0).contains(&correlation), "correlation {correlation} outside [0, 1]");
        let mut rngs = [Rng::new(seed, 0), Rng::new(seed, 1)];
        let sigma = class.variance().sqrt();
        let processes = [sigma * rngs[0].normal(), sigma * rngs[1].normal()];
        let state = ProfileState { rngs, processes, first: 0, samples: VecDeque::new() };
        let mut profile = Profile { class, correlation, isotropic, steps: Steps::of(class), state };
        let first = profile.tracks();
        profile.state.samples.push_back(first);
        profile
    }

    pub fn coherence(&self) -> Coherence {
        match self.isotropic {
            Some(_) => Coherence::Isotropic,
            None => Coherence::Correlation(self.correlation),
        }
    }

    /// Continues a road from a saved state, which must be one a road can reach: a generator
    /// that can still draw (xoshiro's all-zero state only ever gives zeros, and the polar
    /// method would wait forever for a point inside the unit circle), a spare normal, processes
    /// and samples within their bounds ([`MAX_NORMAL`], [`MAX_PROCESS`]), and a window of the
    /// grid that lies on the road.
    pub fn from_state(class: RoadClass, correlation: f64, state: ProfileState) -> Result<Profile, String> {
        if !(0.0..=1.0).contains(&correlation) {
            return Err(format!("invalid road state: correlation {correlation} outside [0, 1]"));
        }
        if state.rngs.iter().any(|rng| rng.state == [0; 4]) {
            return Err("invalid road state: a random generator in its all-zero state, which cannot draw".into());
        }
        if state.rngs.iter().any(|rng| !rng.spare.is_none_or(|spare| spare.abs() <= MAX_NORMAL)) {
            return Err(format!("invalid road state: a spare normal beyond ±{MAX_NORMAL} (or not finite)"));
        }
        if !state.processes.iter().all(|p| p.abs() <= MAX_PROCESS) {
            return Err(format!("invalid road state: a process value beyond ±{MAX_PROCESS} m (or not finite)"));
        }
        if !state.samples.iter().flatten().all(|q| q.abs() <= 2.0 * MAX_PROCESS) {
            return Err(format!("invalid road state: an elevation beyond ±{} m (or not finite)", 2.0 * MAX_PROCESS));
        }
        let end = state.first.checked_add(state.samples.len() as u64);
        if state.samples.is_empty() || end.is_none_or(|end| end > Self::locate(MAX_DISTANCE).0 + 2) {
            return Err(format!("invalid road state: its grid window is empty or reaches beyond {MAX_DISTANCE} m"));
        }
        Ok(Profile { class, correlation, isotropic: None, steps: Steps::of(class), state })
    }

    pub fn state(&self) -> &ProfileState {
        &self.state
    }

    pub fn class(&self) -> RoadClass {
        self.class
    }

    /// The two tracks at the next grid point: from the current processes, right =
    /// ρ·left + √(1 − ρ²)·independent, or the isotropic filters' (which step the processes
    /// ahead as far as they need).
    fn tracks(&mut self) -> [f64; 2] {
        let [a, b] = self.state.processes;
        let Some(isotropic) = self.isotropic.as_mut() else {
            let rho = self.correlation;
            return [a, rho * a + (1.0 - rho * rho).sqrt() * b];
        };
        let (steps, state) = (self.steps, &mut self.state);
        isotropic.next([a, b], || Self::step(steps, state))
    }

    /// One grid step of both processes, the exact discretization of the OU process: their
    /// new values.
    fn step(Steps { decay, innovation }: Steps, state: &mut ProfileState) -> [f64; 2] {
        for (p, rng) in state.processes.iter_mut().zip(state.rngs.iter_mut()) {
            *p = decay * *p + innovation * rng.normal();
        }
        state.processes
    }

    /// The next grid point.
    fn extend(&mut self) {
        if self.isotropic.is_none() {
            Self::step(self.steps, &mut self.state);
        }
        let next = self.tracks();
        self.state.samples.push_back(next);
    }

    /// (index of the grid point at or before x, fraction of the way to the next one). Points
    /// before ORIGIN are at its grid point.
    ///
    /// Panics for a distance that is not on the road (not finite, or beyond [`MAX_DISTANCE`]):
    /// reading one is a bug of the caller, never a value (NaN would read grid point 0).
    fn locate(x: f64) -> (u64, f64) {
        assert!(x <= MAX_DISTANCE && x.is_finite(), "distance {x} m is not on the road (at most {MAX_DISTANCE} m)");
        let position = ((x - ORIGIN) / SPACING).max(0.0);
        (position.floor() as u64, position - position.floor())
    }

    /// Whether distance `x` is on the road: finite and at most [`MAX_DISTANCE`].
    pub fn on_road(x: f64) -> bool {
        x <= MAX_DISTANCE && x.is_finite()
    }

    /// Left and right elevation at distance `x` (≥ ORIGIN, on the road). A point behind the
    /// forgotten part reads the oldest retained sample. The grid up to `x` is generated and
    /// kept: for reading far ahead with bounded memory, [`Profile::reach`] first.
    pub fn at(&mut self, x: f64) -> [f64; 2] {
        let (index, fraction) = Self::locate(x);
        let index = index.max(self.state.first);
        let fraction = if index == Self::locate(x).0 { fraction } else { 0.0 };
        self.generate_to(index, 0);
        let k = (index - self.state.first) as usize;
        let (a, b) = (self.state.samples[k], self.state.samples[k + 1]);
        [a[0] + fraction * (b[0] - a[0]), a[1] + fraction * (b[1] - a[1])]
    }

    /// [`Profile::at`] of each of `xs`, the grid generated once for all (a tyre that envelops
    /// the road reads a few hundred points a wheel, four times as fast so).
    pub fn at_each(&mut self, xs: &[f64]) -> Vec<[f64; 2]> {
        let furthest = Self::locate(xs.iter().fold(f64::MIN, |a, &b| a.max(b))).0;
        self.generate_to(furthest.max(self.state.first), 0);
        let first = self.state.first;
        let samples = self.state.samples.make_contiguous();
        let read = |x: f64| {
            let (index, fraction) = Self::locate(x);
            let (index, fraction) = if index < first { (first, 0.0) } else { (index, fraction) };
            let k = (index - first) as usize;
            let (a, b) = (samples[k], samples[k + 1]);
            [a[0] + fraction * (b[0] - a[0]), a[1] + fraction * (b[1] - a[1])]
        };
        xs.iter().map(|&x| read(x)).collect()
    }

    /// d/dx of both tracks at distance `x`: the slope of the grid segment that starts at or
    /// before `x` (the right derivative of the linear interpolation: at a grid point, the
    /// segment ahead, which is where a vehicle moving forward goes next).
    pub fn slope_at(&mut self, x: f64) -> [f64; 2] {
        let index = Self::locate(x).0.max(self.state.first);
        self.generate_to(index, 0);
        let k = (index - self.state.first) as usize;
        let (a, b) = (self.state.samples[k], self.state.samples[k + 1]);
        [(b[0] - a[0]) / SPACING, (b[1] - a[1]) / SPACING]
    }

    /// Generates the grid up to the point after `front`, dropping the grid behind `keep`
    /// (≤ `front`) as it goes: however far ahead `front` is, the profile never holds more than
    /// the grid from `keep` to `front` and two points, and reads between them need no more.
    /// The road is the same as generated by any other sequence of calls.
    pub fn reach(&mut self, front: f64, keep: f64) {
        let (index, _) = Self::locate(front);
        let (keep, _) = Self::locate(keep);
        self.drop_before(keep);
        self.generate_to(index, keep);
    }

    /// Whether the grid from distance `from` to `to` (≤ `to`) is still held, as a profile that
    /// read `to` after [`Profile::reach`]`(to, from)` holds it: nothing between them needs to be
    /// generated again or has been forgotten.
    pub fn holds(&self, from: f64, to: f64) -> bool {
        let (from, to) = (Self::locate(from).0, Self::locate(to).0);
        self.state.first <= from && to + 2 <= self.state.first + self.state.samples.len() as u64
    }

    /// Extends the grid until it holds grid point `index + 1`, dropping the points before
    /// `keep` on the way.
    fn generate_to(&mut self, index: u64, keep: u64) {
        while self.state.first + (self.state.samples.len() as u64) < index + 2 {
            self.extend();
            self.drop_before(keep);
        }
    }

    /// Drops the grid points before `index`, always keeping the last two.
    fn drop_before(&mut self, index: u64) {
        while self.state.first < index && self.state.samples.len() > 2 {
            self.state.samples.pop_front();
            self.state.first += 1;
        }
    }

    /// Drops the grid behind distance `x`.
    pub fn forget_before(&mut self, x: f64) {
        let (index, _) = Self::locate(x);
        self.drop_before(index);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::class::N0;
    use crate::isotropic::{BLOCK, TRACK_WIDTH};

    /// Reading many points at once reads what reading each does, bit for bit: in any order,
    /// on grid points, behind the retained grid (its oldest sample) and ahead of it.
    #[test]
    fn at_each_reads_what_at_reads() {
        let mut p = Profile::new(RoadClass::from_number(3).unwrap(), 5, 0.3);
        p.reach(20.0, 10.0);
        let xs = [12.345, 10.0, 30.0, 5.0, 19.99, 12.34, 40.0 + 1e-9];
        let mut each = p.clone();
        let read: Vec<[f64; 2]> = xs.iter().map(|&x| each.at(x)).collect();
        assert_eq!(p.at_each(&xs), read);
        assert_eq!(p.state(), each.state());
    }

    #[test]
    fn the_slope_is_the_interpolation_s_right_derivative() {
        let mut p = Profile::new("C".parse().unwrap(), 3, 0.3);
        for x in [0.0, 0.013, 0.02, 7.77, 100.0 - 1e-9] {
            let (ahead, here) = (p.at(x + 1e-4), p.at(x));
            let slope = p.slope_at(x);
            for track in 0..2 {
                let difference = (ahead[track] - here[track]) / 1e-4;
                // Within one segment the interpolation is linear: a difference quotient is its slope.
                if ((x - ORIGIN) / SPACING).fract() < 0.99 {
                    assert!(
                        (difference - slope[track]).abs() < 1e-6 * slope[track].abs().max(1e-3),
                        "{x}: {difference} vs {slope:?}"
                    );
                }
            }
        }
    }

    fn class_b() -> RoadClass {
        "B".parse().unwrap()
    }

    /// The elevations of both tracks every `dx` over `n` points from 0.
    fn sampled(correlation: f64, dx: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        let mut p = Profile::new(class_b(), 7, correlation);
        (0..n)
            .map(|k| {
                let x = k as f64 * dx;
                let q = p.at(x);
                p.forget_before(x);
                (q[0], q[1])
            })
            .unzip()
    }

    #[test]
    fn welch_psd_and_variance_match_iso_8608() {
        let dx = 0.05;
        let (left, right) = sampled(0.0, dx, 1 << 19);
        for track in [&left, &right] {
            let variance = track.iter().map(|q| q * q).sum::<f64>() / track.len() as f64;
            let ratio = variance / class_b().variance();
            assert!((ratio - 1.0).abs() < 0.1, "variance ratio {ratio}");
        }
        // The signal crate's Welch estimate (the one the sweeps and simulate report), in
        // spatial frequency (dx for dt), integrated over ±10 % bands against the exact integral
        // of Gd(n) = Gd(n0)·n0²/(n² + nc²) over the same band.
        let spectrum = signal::welch::psd(&left, dx, 4096);
        let class = class_b();
        let exact = |lo: f64, hi: f64| class.gd_n0() * N0 * N0 / NC * ((hi / NC).atan() - (lo / NC).atan());
        for n in [0.05, 0.1, 0.3, 1.0, 2.0] {
            let (lo, hi) = (0.9 * n, 1.1 * n);
            let ratio = spectrum.band_power(lo, hi) / exact(lo, hi);
            assert!((ratio - 1.0).abs() < 0.12, "PSD ratio {ratio} at {n} cycles/m");
        }
    }

    /// Both tracks of an isotropic road: the Welch coherence (signal's csd) is ρ² = (x·K1(x))²
    /// within 0.03 over octave bands (42 km of road: the estimate's own scatter is about 0.01) from 0.025 to 1 cycle/m (0.5–20 Hz at 20 m/s), and each
    /// track keeps the ISO 8608 PSD within 12 %.
    #[test]
    fn an_isotropic_road_has_the_isotropic_coherence_and_iso_8608_tracks() {
        let dx = 0.04;
        let mut p = Profile::with(class_b(), 7, Coherence::Isotropic);
        let (left, right): (Vec<f64>, Vec<f64>) = (0..1 << 20)
            .map(|k| {
                let x = k as f64 * dx;
                let q = p.at(x);
                p.forget_before(x);
                (q[0], q[1])
            })
            .unzip();
        let estimate = signal::welch::coherence(&left, &right, dx, 4096);
        let band_mean = |values: &dyn Fn(usize) -> f64, lo: f64, hi: f64| {
            let bins: Vec<usize> =
                (0..estimate.frequency_hz.len()).filter(|&k| (lo..hi).contains(&estimate.frequency_hz[k])).collect();
            bins.iter().map(|&k| values(k)).sum::<f64>() / bins.len() as f64
        };
        for (lo, hi) in [(0.025, 0.05), (0.05, 0.1), (0.1, 0.2), (0.2, 0.4), (0.4, 1.0)] {
            let got = band_mean(&|k| estimate.density[k], lo, hi);
            let want =
                band_mean(&|k| crate::isotropic::coherence(estimate.frequency_hz[k], TRACK_WIDTH).powi(2), lo, hi);
            assert!((got - want).abs() < 0.03, "coherence {got} against {want} over {lo}–{hi} cycles/m");
        }
        let class = class_b();
        let exact = |lo: f64, hi: f64| class.gd_n0() * N0 * N0 / NC * ((hi / NC).atan() - (lo / NC).atan());
        for track in [&left, &right] {
            let spectrum = signal::welch::psd(track, dx, 4096);
            for (lo, hi) in [(0.025, 0.05), (0.05, 0.1), (0.1, 0.2), (0.2, 0.4), (0.4, 1.0)] {
                let ratio = spectrum.band_power(lo, hi) / exact(lo, hi);
                assert!((ratio - 1.0).abs() < 0.12, "PSD ratio {ratio} over {lo}–{hi} cycles/m");
            }
        }
    }

    /// An isotropic road is the same however it is read: in steps that straddle its blocks, or
    /// read far ahead at once.
    #[test]
    fn an_isotropic_road_does_not_depend_on_how_it_is_sampled() {
        let mut stepped = Profile::with(class_b(), 8, Coherence::Isotropic);
        let mut jumped = Profile::with(class_b(), 8, Coherence::Isotropic);
        let far = 1.3 * BLOCK as f64 * SPACING;
        let mut x = 0.0;
        while x < far {
            stepped.reach(x, x - 7.0);
            x += 0.37;
        }
        jumped.reach(far, far - 7.0);
        for y in [far - 6.0, far - 0.01, far] {
            assert_eq!(stepped.at(y), jumped.at(y), "at {y}");
        }
        assert!(stepped.at(far)[0] != stepped.at(far)[1]);
    }

    #[test]
    fn correlation_of_the_tracks() {
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
        for rho in [0.0, 0.6, 1.0] {
            let (l, r) = sampled(rho, 0.1, 1 << 18);
            let c = dot(&l, &r) / (dot(&l, &l) * dot(&r, &r)).sqrt();
            assert!((c - rho).abs() < 0.1, "correlation {c} for ρ = {rho}");
        }
    }

    #[test]
    fn the_road_does_not_depend_on_how_it_is_sampled() {
        let mut coarse = Profile::new(class_b(), 3, 0.0);
        let mut fine = Profile::new(class_b(), 3, 0.0);
        for k in 0..1000 {
            fine.at(k as f64 * 0.013);
        }
        for x in [0.0, 1.234, 7.0, 12.9] {
            assert_eq!(coarse.at(x), fine.at(x));
        }
    }

    /// MAX_PROCESS's argument, for the roughest class: the bound a process stays below from
    /// any start within it (innovation·MAX_NORMAL/(1 − decay)), and the tracks' √2 of it.
    #[test]
    fn processes_stay_far_below_max_process() {
        let class_h = RoadClass::from_number(8).unwrap();
        let sigma = class_h.variance().sqrt();
        let decay = detmath::exp(-2.0 * PI * NC * SPACING);
        let innovation = sigma * (1.0 - decay * decay).sqrt();
        let bound = innovation * MAX_NORMAL / (1.0 - decay);
        assert!(bound > 250.0 && bound < 290.0, "{bound}");
        assert!(bound < MAX_PROCESS && sigma * MAX_NORMAL < bound);
        // And a generated road of class H (ρ = 0.5) over 10 km is a restorable state at every step.
        let mut p = Profile::new(class_h, 9, 0.5);
        for k in 0..500 {
            p.reach(k as f64 * 20.0, k as f64 * 20.0 - 7.0);
            let state = p.state().clone();
            assert!(Profile::from_state(class_h, 0.5, state).is_ok(), "at {} m", k * 20);
        }
    }

    #[test]
    fn states_no_road_reaches_are_refused() {
        let mut p = Profile::new(class_b(), 4, 0.3);
        p.reach(50.0, 40.0);
        let good = p.state().clone();
        let mut hostile: Vec<(&str, ProfileState)> = Vec::new();
        let mut with = |what, change: &dyn Fn(&mut ProfileState)| {
            let mut s = good.clone();
            change(&mut s);
            hostile.push((what, s));
        };
        // An all-zero xoshiro state draws 0 forever: the polar method never finds a point.
        with("all-zero generator", &|s| s.rngs[1].state = [0; 4]);
        with("NaN spare", &|s| s.rngs[0].spare = Some(f64::NAN));
        with("huge spare", &|s| s.rngs[0].spare = Some(1e300));
        with("spare just past MAX_NORMAL", &|s| s.rngs[0].spare = Some(-MAX_NORMAL * 1.01));
        with("inf process", &|s| s.processes[0] = f64::INFINITY);
        with("huge process", &|s| s.processes[1] = -1.5 * MAX_PROCESS);
        with("huge sample", &|s| s.samples[3] = [0.0, 1e308]);
        with("NaN sample", &|s| s.samples[0] = [f64::NAN, 0.0]);
        with("no samples", &|s| s.samples.clear());
        with("first index overflows", &|s| s.first = u64::MAX - 1);
        with("window beyond the road", &|s| s.first = Profile::locate(MAX_DISTANCE).0);
        for (what, state) in hostile {
            assert!(Profile::from_state(class_b(), 0.3, state).is_err(), "{what} accepted");
        }
        assert!(Profile::from_state(class_b(), 1.5, good.clone()).is_err());
        let mut restored = Profile::from_state(class_b(), 0.3, good).unwrap();
        assert_eq!(restored.at(49.0), p.at(49.0));
    }

    #[test]
    fn memory_stays_bounded() {
        let mut p = Profile::new(class_b(), 1, 0.0);
        for k in 0..100_000 {
            let x = k as f64 * 0.5;
            p.at(x);
            p.forget_before(x - 10.0);
        }
        assert!(p.state().samples.len() < 1000, "{}", p.state().samples.len());
    }
}
