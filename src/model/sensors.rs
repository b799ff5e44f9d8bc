//! What a vehicle subsystem reads of the truck besides accelerations (docs/model.md, "Ports"):
//! here the cushions' margins to lift-off, which need the footprint.

use super::dof;
use super::params::Params;
use super::state_space::mechanical;
use nalgebra::DVector;

/// Static compression of the cushion under the lower layer (carrying both layers) and of the
/// one between the layers (carrying the upper), m.
pub fn static_cushion_compressions(p: &Params) -> [f64; 2] {
    let area = p.cargo_length * p.cargo_width;
    let upper = p.layer_mass(1);
    [(p.layer_mass(0) + upper) * Params::G / (p.kc * area), upper * Params::G / (p.kc * area)]
}

/// The smallest total compression of each cushion over its footprint's four corners: the
/// static compression plus the dynamic one, lower surface minus upper surface at (ξ, η) ∈
/// {±a}×{±b} about the cargo's centre of mass. Below zero a corner has lifted off.
pub fn cushion_margins(p: &Params, x: &DVector<f64>) -> [f64; 2] {
    Footprint::of(p).margins(static_cushion_compressions(p), displacements(x))
}

/// The margins' rates for the state moving at ẋ: the rate of each cushion's lowest corner
/// (their right derivative where two corners tie).
pub fn cushion_margin_rates(p: &Params, x: &DVector<f64>, xdot: &DVector<f64>) -> [f64; 2] {
    let footprint = Footprint::of(p);
    let lowest = footprint.lowest_corners(displacements(x));
    std::array::from_fn(|k| footprint.compression(displacements(xdot), k, lowest[k]))
}

fn displacements(x: &DVector<f64>) -> &[f64; dof::N] {
    mechanical(x.as_slice()).0
}

/// What the margins need of the parameters: the footprint's half sizes and where the floor's
/// origin (the body's centre) lies, ahead of the cargo's by L9. Taken once by a caller that
/// checks the margins every step (model::range).
#[derive(Clone, Copy, Debug)]
pub struct Footprint {
    a: f64,
    b: f64,
    l9: f64,
}

impl Footprint {
    pub fn of(p: &Params) -> Self {
        Footprint { a: p.cargo_length / 2.0, b: p.cargo_width / 2.0, l9: p.l9 }
    }

    /// The margins over the static compressions `statics` at displacements `z`.
    pub fn margins(&self, statics: [f64; 2], z: &[f64; dof::N]) -> [f64; 2] {
        let lowest = self.lowest_corners(z);
        std::array::from_fn(|k| statics[k] + self.compression(z, k, lowest[k]))
    }

    /// The dynamic compression of cushion `k` (0 lower, 1 upper) at a corner: the surface
    /// below minus the surface above, each at (ξ, η) from its heave, pitch and roll.
    fn compression(&self, z: &[f64; dof::N], k: usize, (xi, eta): (f64, f64)) -> f64 {
        let surface = |i: usize, x0: f64| z[i] - (x0 + xi) * z[i + 1] + eta * z[i + 2];
        match k {
            0 => surface(dof::BODY_Z, -self.l9) - surface(dof::CARGO1_Z, 0.0),
            _ => surface(dof::CARGO1_Z, 0.0) - surface(dof::CARGO2_Z, 0.0),
        }
    }

    /// Each cushion's corner of least compression among (±a, ±b) about the cargo's centre of
    /// mass. The compression is linear in (ξ, η), so that corner lies against its slopes (the
    /// pitch and roll differences across the cushion), at +a or +b where a slope is zero;
    /// found without comparing four corners, since every step checks it.
    fn lowest_corners(&self, z: &[f64; dof::N]) -> [(f64, f64); 2] {
        let layers = [(dof::BODY_Z, dof::CARGO1_Z), (dof::CARGO1_Z, dof::CARGO2_Z)];
        layers.map(|(below, above)| {
            // ∂compression/∂ξ and ∂/∂η of `compression` (pitch follows heave, roll follows pitch).
            let (d_xi, d_eta) = (z[above + 1] - z[below + 1], z[below + 2] - z[above + 2]);
            (if d_xi > 0.0 { -self.a } else { self.a }, if d_eta > 0.0 { -self.b } else { self.b })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The footprint's corners (ξ, η) about the cargo's centre of mass.
    fn corners(p: &Params) -> [(f64, f64); 4] {
        let (a, b) = (p.cargo_length / 2.0, p.cargo_width / 2.0);
        [(a, b), (a, -b), (-a, b), (-a, -b)]
    }

    #[test]
    fn at_rest_the_margins_are_the_static_compressions_of_docs_model() {
        let p = Params::default();
        let margins = cushion_margins(&p, &DVector::zeros(40));
        assert!((margins[0] - 0.01179).abs() < 1e-5 && (margins[1] - 0.005895).abs() < 1e-6, "{margins:?}");
    }

    /// Pitching the lower layer nose-down by θ lifts its rear edge off the floor and its front
    /// edge from under the upper layer: each cushion's margin is its static compression − a·θ.
    #[test]
    fn a_pitched_layer_loses_margin_at_one_edge() {
        let p = Params::default();
        let mut x = DVector::zeros(40);
        let theta = 1e-3;
        x[dof::CARGO1_PITCH] = theta;
        let margins = cushion_margins(&p, &x);
        let statics = static_cushion_compressions(&p);
        let a = p.cargo_length / 2.0;
        assert!((margins[0] - (statics[0] - a * theta)).abs() < 1e-15, "{margins:?}");
        assert!((margins[1] - (statics[1] - a * theta)).abs() < 1e-15, "{margins:?}");
    }

    /// The corner found from the slopes is the least compressed of the four, in every sign
    /// pattern of the pitch and roll differences (where one vanishes, two corners tie up to
    /// the rounding of their sums).
    #[test]
    fn the_lowest_corner_is_the_least_of_the_four() {
        let p = Params::default();
        let angles = [-2e-3, 0.0, 1e-3];
        for (i, j, k, l) in (0..81).map(|n| (n % 3, n / 3 % 3, n / 9 % 3, n / 27)) {
            let mut x = DVector::zeros(40);
            (x[dof::BODY_Z], x[dof::CARGO1_Z], x[dof::CARGO2_Z]) = (1e-3, -2e-3, 5e-4);
            (x[dof::BODY_PITCH], x[dof::CARGO1_PITCH]) = (angles[i], angles[j]);
            (x[dof::CARGO1_ROLL], x[dof::CARGO2_ROLL]) = (angles[k], angles[l]);
            x[dof::CARGO2_PITCH] = 0.5 * angles[i];
            let statics = static_cushion_compressions(&p);
            let margins = cushion_margins(&p, &x);
            let (footprint, z) = (Footprint::of(&p), displacements(&x));
            for (c, margin) in margins.iter().enumerate() {
                let least =
                    corners(&p).iter().map(|&corner| footprint.compression(z, c, corner)).fold(f64::INFINITY, f64::min);
                let error = (margin - (statics[c] + least)).abs();
                assert!(
                    error <= 16.0 * f64::EPSILON * statics[c],
                    "cushion {c}, pattern {i}{j}{k}{l}: {margin} is {error} off"
                );
            }
        }
    }
}
