//! The random ISO 8608 profile of the two wheel tracks as a function of distance.
//!
//! Each track is spatially filtered white noise, an Ornstein–Uhlenbeck process in distance
//! with the one-sided PSD Gd(n) = Gd(n0)·n0²/(n² + nc²), sampled exactly on a fixed grid and
//! linearly interpolated in between. The grid is generated lazily as the vehicle advances
//! and forgotten behind the rear axle, so memory stays bounded on a road of any length.

use crate::class::{RoadClass, NC};
use crate::detmath;
use crate::rng::Rng;
use std::collections::VecDeque;
use std::f64::consts::PI;

/// Grid spacing, m: linear interpolation then loses under 0.3 % of the PSD below 1 cycle/m
/// (20 Hz at 20 m/s).
pub const SPACING: f64 = 0.02;
/// Where the grid starts, m: a rear axle up to 100 m behind the start has road under it.
pub const ORIGIN: f64 = -100.0;

#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    class: RoadClass,
    /// Correlation ρ of the left and right tracks (their coherence is ρ² at every wavelength).
    correlation: f64,
    state: ProfileState,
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
        assert!((0.0..=1.0).contains(&correlation), "correlation {correlation} outside [0, 1]");
        let mut rngs = [Rng::new(seed, 0), Rng::new(seed, 1)];
        let sigma = class.variance().sqrt();
        let processes = [sigma * rngs[0].normal(), sigma * rngs[1].normal()];
        let mut profile =
            Profile { class, correlation, state: ProfileState { rngs, processes, first: 0, samples: VecDeque::new() } };
        let first = profile.tracks();
        profile.state.samples.push_back(first);
        profile
    }

    /// Continues a road from a saved state.
    pub fn from_state(class: RoadClass, correlation: f64, state: ProfileState) -> Result<Profile, String> {
        if state.samples.is_empty() || !(0.0..=1.0).contains(&correlation) {
            return Err("invalid road state".into());
        }
        Ok(Profile { class, correlation, state })
    }

    pub fn state(&self) -> &ProfileState {
        &self.state
    }

    pub fn class(&self) -> RoadClass {
        self.class
    }

    /// The two tracks from the current processes: right = ρ·left + √(1 − ρ²)·independent.
    fn tracks(&self) -> [f64; 2] {
        let [a, b] = self.state.processes;
        let rho = self.correlation;
        [a, rho * a + (1.0 - rho * rho).sqrt() * b]
    }

    /// One grid step of both processes: the exact discretization of the OU process.
    fn extend(&mut self) {
        let decay = detmath::exp(-2.0 * PI * NC * SPACING);
        let innovation = self.class.variance().sqrt() * (1.0 - decay * decay).sqrt();
        for (p, rng) in self.state.processes.iter_mut().zip(self.state.rngs.iter_mut()) {
            *p = decay * *p + innovation * rng.normal();
        }
        let next = self.tracks();
        self.state.samples.push_back(next);
    }

    /// (index of the grid point at or before x, fraction of the way to the next one).
    fn locate(x: f64) -> (u64, f64) {
        let position = ((x - ORIGIN) / SPACING).max(0.0);
        (position.floor() as u64, position - position.floor())
    }

    /// Left and right elevation at distance `x` (≥ ORIGIN). A point behind the forgotten part
    /// reads the oldest retained sample.
    pub fn at(&mut self, x: f64) -> [f64; 2] {
        let (index, fraction) = Self::locate(x);
        let index = index.max(self.state.first);
        let fraction = if index == Self::locate(x).0 { fraction } else { 0.0 };
        while self.state.first + (self.state.samples.len() as u64) < index + 2 {
            self.extend();
        }
        let k = (index - self.state.first) as usize;
        let (a, b) = (self.state.samples[k], self.state.samples[k + 1]);
        [a[0] + fraction * (b[0] - a[0]), a[1] + fraction * (b[1] - a[1])]
    }

    /// Drops the grid behind distance `x`.
    pub fn forget_before(&mut self, x: f64) {
        let (index, _) = Self::locate(x);
        while self.state.first < index && self.state.samples.len() > 2 {
            self.state.samples.pop_front();
            self.state.first += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// One-sided Welch estimate at spatial frequency `n`: Hann windows, 50 % overlap.
    fn welch(x: &[f64], dx: f64, segment: usize, n: f64) -> f64 {
        let window: Vec<f64> = (0..segment).map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / segment as f64).cos()).collect();
        let power: f64 = window.iter().map(|w| w * w).sum();
        let starts: Vec<usize> = (0..=x.len() - segment).step_by(segment / 2).collect();
        let total: f64 = starts
            .iter()
            .map(|&s| {
                let (re, im) =
                    x[s..s + segment].iter().zip(&window).enumerate().fold((0.0, 0.0), |(re, im), (i, (x, w))| {
                        let (sin, cos) = (2.0 * PI * n * i as f64 * dx).sin_cos();
                        (re + w * x * cos, im - w * x * sin)
                    });
                re * re + im * im
            })
            .sum();
        2.0 * dx * total / (power * starts.len() as f64)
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
        for n in [0.05, 0.1, 0.3, 1.0, 2.0] {
            let ratio = welch(&left, dx, 4096, n) / class_b().spatial_psd(n);
            assert!((ratio - 1.0).abs() < 0.12, "PSD ratio {ratio} at {n} cycles/m");
        }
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
