//! The road crate's road as a stationary random input in the frequency domain: each track's
//! one-sided PSD at speed v is G(f) = Gd(f/v)/v (ISO 8608's class and waviness 2, with the
//! crate's low cut-off nc: `RoadClass::spatial_psd`), the rear wheels see the front ones'
//! track delayed by wheelbase/v, and left and right have the cross-spectrum γ(f)·G(f): γ = ρ
//! for correlated tracks (right = ρ·left + √(1 − ρ²)·independent), γ = x·K1(x) of the isotropic
//! surface (`road::isotropic::coherence`).

use std::f64::consts::PI;

use nalgebra::Complex;
use road::isotropic::{coherence, TRACK_WIDTH};
use road::{Coherence, RoadClass};

/// The road under the four wheels q1..q4 (front-left, front-right, rear-left, rear-right).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadInput {
    pub class: RoadClass,
    pub speed: f64,
    pub coherence: Coherence,
    pub wheelbase: f64,
}

impl RoadInput {
    /// One-sided PSD of one track's elevation, m²/Hz.
    pub fn track_psd(&self, f: f64) -> f64 {
        self.class.spatial_psd(f / self.speed) / self.speed
    }

    /// The left/right cross-spectrum over the track's PSD (real: both models are symmetric).
    pub fn cross(&self, f: f64) -> f64 {
        match self.coherence {
            Coherence::Correlation(rho) => rho,
            Coherence::Isotropic => coherence(f / self.speed, TRACK_WIDTH),
        }
    }

    /// One-sided PSD at `f` of an output whose transfer from q1..q4 is `h`:
    /// y = (h1 + h3·e^(−jωτ))·left + (h2 + h4·e^(−jωτ))·right.
    pub fn output_psd(&self, f: f64, h: &[Complex<f64>; 4]) -> f64 {
        let delay = Complex::from_polar(1.0, -2.0 * PI * f * self.wheelbase / self.speed);
        let (left, right) = (h[0] + h[2] * delay, h[1] + h[3] * delay);
        let both = left.norm_sqr() + right.norm_sqr() + 2.0 * self.cross(f) * (left * right.conj()).re;
        self.track_psd(f) * both
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(coherence: Coherence) -> RoadInput {
        RoadInput { class: "B".parse().unwrap(), speed: 20.0, coherence, wheelbase: 6.5 }
    }

    /// q1 alone is one track: its PSD; the mean of the front wheels is a track averaged with
    /// its partner, (1 + γ)/2 of it; the difference of front and rear left a delay's comb,
    /// 2·(1 − cos ωτ) of it.
    #[test]
    fn wheels_combine_as_the_tracks_and_the_delay_say() {
        let one = Complex::new(1.0, 0.0);
        let zero = Complex::new(0.0, 0.0);
        for coherence in [Coherence::Correlation(0.0), Coherence::Correlation(0.6), Coherence::Isotropic] {
            let road = input(coherence);
            for f in [0.05, 0.7, 3.0, 12.0] {
                let g = road.track_psd(f);
                let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
                assert!(close(road.output_psd(f, &[one, zero, zero, zero]), g));
                let mean = road.output_psd(f, &[one * 0.5, one * 0.5, zero, zero]);
                assert!(close(mean, g * (1.0 + road.cross(f)) / 2.0), "{coherence:?} at {f}");
                let comb = road.output_psd(f, &[one, zero, -one, zero]);
                let tau = 6.5 / 20.0;
                assert!((comb - 2.0 * g * (1.0 - (2.0 * PI * f * tau).cos())).abs() <= 1e-12 * g);
            }
        }
        // The track's variance is the class's: ∫ G(f) df = ∫ Gd(n) dn.
        let road = input(Coherence::Correlation(0.0));
        assert!((road.track_psd(0.0) * 20.0 - road.class.spatial_psd(0.0)).abs() < 1e-18);
    }
}
