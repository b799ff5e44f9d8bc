//! The roads an engine has generated, kept for the next runs on them: a sweep runs a dozen
//! parameter sets on every road, and generating the road crate's road (two normals and an OU
//! step per 2 cm) costs about a third of an FMU step at 20 m/s, an isotropic one (its FFT filters
//! on top) nearly three times that.

use std::collections::VecDeque;
use std::rc::Rc;

use road::{Coherence, Profile, Road};

use super::{RoadCase, Surface};

/// How many bytes of road inputs an engine keeps (the oldest roads go first): 64 roads of
/// 120,000 steps, or a 2,000-run grid's worth at a few roads per worker.
const BUDGET_BYTES: usize = 256 << 20;

/// What decides a road's inputs, exactly (the speed, correlation and wheelbase by their bits;
/// an isotropic road's correlation is `None`; the surface's events and cam as they are).
#[derive(Debug, Clone, PartialEq)]
struct Key {
    class: i64,
    seed: u64,
    speed: u64,
    correlation: Option<u64>,
    wheelbase: u64,
    step: u64,
    surface: Surface,
}

#[derive(Default)]
pub struct Roads {
    kept: VecDeque<(Key, Rc<Vec<[f64; 4]>>)>,
}

impl Roads {
    /// q(t_k) for k = 0 ..= steps of the road `spec` with the given wheelbase, the front axle at
    /// speed·k·step (every later point of a longer road is the same: the road is a function of
    /// distance, generated in order).
    pub fn inputs(&mut self, spec: &RoadCase, wheelbase: f64, step: f64, steps: usize) -> Rc<Vec<[f64; 4]>> {
        let key = Key {
            class: spec.class.number(),
            seed: spec.seed,
            speed: spec.speed.to_bits(),
            correlation: match spec.coherence {
                Coherence::Correlation(rho) => Some(rho.to_bits()),
                Coherence::Isotropic => None,
            },
            wheelbase: wheelbase.to_bits(),
            step: step.to_bits(),
            surface: spec.surface.clone(),
        };
        if let Some((_, rows)) = self.kept.iter().find(|(k, rows)| *k == key && rows.len() > steps) {
            return Rc::clone(rows);
        }
        let profile = Profile::with(spec.class, spec.seed, spec.coherence);
        let mut road = Road::new(profile, spec.surface.events.clone(), wheelbase);
        road.cam = spec.surface.cam.clone();
        let rows: Rc<Vec<[f64; 4]>> =
            Rc::new((0..=steps).map(|k| road.wheels(spec.speed * (k as f64 * step))).collect());
        self.kept.retain(|(k, _)| *k != key);
        self.kept.push_back((key.clone(), Rc::clone(&rows)));
        while self.kept.iter().map(|(_, rows)| rows.len() * 32).sum::<usize>() > BUDGET_BYTES && self.kept.len() > 1 {
            self.kept.pop_front();
        }
        rows
    }
}
