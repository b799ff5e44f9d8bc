//! Transient road events on top of the random profile (the paper's roads were stationary
//! Gaussian only; real roads have impacts).

use crate::detmath;
use std::f64::consts::TAU;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// A raised cosine of `height` over `length`.
    Bump,
    /// A sunk cosine of depth `height` over `length`.
    Pothole,
    /// A lasting change of level by `height` (negative: a step down).
    Step,
    /// A rectangular cleat of `height` over `length` with vertical edges (negative: a trench).
    Block,
}

/// Which wheel track an event lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Track {
    Left = 0,
    Right = 1,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event {
    pub kind: EventKind,
    /// Where it starts, m along the road.
    pub position: f64,
    /// Along the road, m (not used by a step).
    pub length: f64,
    /// Height of a bump or step, depth of a pothole, m.
    pub height: f64,
    pub left: bool,
    pub right: bool,
}

impl Event {
    /// Whether the event lies on `track`.
    pub fn lies_on(&self, track: Track) -> bool {
        match track {
            Track::Left => self.left,
            Track::Right => self.right,
        }
    }

    /// The elevation the event adds at distance `x` on `track`.
    pub fn elevation(&self, x: f64, track: Track) -> f64 {
        let s = x - self.position;
        if !self.lies_on(track) || s < 0.0 {
            return 0.0;
        }
        let raised_cosine = || if s <= self.length { 0.5 * (1.0 - detmath::cos(TAU * s / self.length)) } else { 0.0 };
        match self.kind {
            EventKind::Bump => self.height * raised_cosine(),
            EventKind::Pothole => -self.height * raised_cosine(),
            EventKind::Step => self.height,
            // Against the end as `edges` places it (s ≤ length may round the other way there).
            EventKind::Block if x <= self.position + self.length => self.height,
            EventKind::Block => 0.0,
        }
    }

    /// The vertical edges on `track`: where each is, and how much higher the road is just
    /// beside it than [`Event::elevation`] there (which is the level from the edge on: a step's
    /// new level, a block's top). A tyre that envelops the road rests on the higher side.
    pub fn edges(&self, track: Track) -> Vec<(f64, f64)> {
        match self.kind {
            _ if !self.lies_on(track) => Vec::new(),
            EventKind::Step => vec![(self.position, -self.height)],
            EventKind::Block => vec![(self.position, -self.height), (self.position + self.length, -self.height)],
            EventKind::Bump | EventKind::Pothole => Vec::new(),
        }
    }

    /// d/dx of [`Event::elevation`] (its right derivative): a vertical edge has no slope, and a
    /// master holding or extrapolating the road sees it at the next sample.
    pub fn slope(&self, x: f64, track: Track) -> f64 {
        let s = x - self.position;
        if !self.lies_on(track) || !(0.0..self.length).contains(&s) {
            return 0.0;
        }
        // d/ds ½(1 − cos(2πs/L)) = (π/L)·sin(2πs/L), with sin a = cos(a − π/2).
        let rate = std::f64::consts::PI / self.length * detmath::cos(TAU * s / self.length - TAU / 4.0);
        match self.kind {
            EventKind::Bump => self.height * rate,
            EventKind::Pothole => -self.height * rate,
            EventKind::Step | EventKind::Block => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn event(kind: EventKind) -> Event {
        Event { kind, position: 10.0, length: 2.0, height: 0.05, left: true, right: false }
    }

    #[test]
    fn shapes() {
        let bump = event(EventKind::Bump);
        assert_eq!(bump.elevation(9.99, Track::Left), 0.0);
        assert!((bump.elevation(11.0, Track::Left) - 0.05).abs() < 1e-15);
        assert!((bump.elevation(10.5, Track::Left) - 0.025).abs() < 1e-15);
        assert!(bump.elevation(12.0, Track::Left).abs() < 1e-15);
        assert_eq!(bump.elevation(12.5, Track::Left), 0.0);
        assert_eq!(bump.elevation(11.0, Track::Right), 0.0);
        assert!((event(EventKind::Pothole).elevation(11.0, Track::Left) + 0.05).abs() < 1e-15);
        let step = event(EventKind::Step);
        assert_eq!((step.elevation(9.0, Track::Left), step.elevation(10.0, Track::Left)), (0.0, 0.05));
        assert_eq!(step.elevation(1e4, Track::Left), 0.05);
    }

    /// A block is its height from its start to its end, both edges included, and nothing
    /// beside it; its edges are where it rises and falls, with the road beside them lower.
    #[test]
    fn a_block_has_vertical_edges() {
        let block = event(EventKind::Block);
        let at = |x| block.elevation(x, Track::Left);
        assert_eq!([at(9.999), at(10.0), at(11.0), at(12.0), at(12.001)], [0.0, 0.05, 0.05, 0.05, 0.0]);
        assert_eq!(block.elevation(11.0, Track::Right), 0.0);
        assert_eq!(block.edges(Track::Left), [(10.0, -0.05), (12.0, -0.05)]);
        assert_eq!(block.edges(Track::Right), []);
        assert_eq!(event(EventKind::Step).edges(Track::Left), [(10.0, -0.05)]);
        assert_eq!(event(EventKind::Bump).edges(Track::Left), []);
        // Where the end lies however the sum rounds: 0.1 + 0.2 > 0.3 in f64.
        let odd = Event { position: 0.1, length: 0.2, ..block };
        assert_eq!(odd.elevation(odd.edges(Track::Left)[1].0, Track::Left), 0.05);
    }

    #[test]
    fn slopes_are_the_derivatives_of_the_shapes() {
        for kind in [EventKind::Bump, EventKind::Pothole, EventKind::Step, EventKind::Block] {
            let e = event(kind);
            for x in [9.0, 10.0, 10.3, 11.0, 11.7, 12.0, 12.5] {
                let numeric = (e.elevation(x + 1e-6, Track::Left) - e.elevation(x - 1e-6, Track::Left)) / 2e-6;
                let edge = matches!(kind, EventKind::Step | EventKind::Block) && (x == 10.0 || x == 12.0);
                let numeric = if edge { 0.0 } else { numeric };
                assert!((e.slope(x, Track::Left) - numeric).abs() < 1e-6, "{kind:?} at {x}: {numeric}");
            }
            assert_eq!(e.slope(11.0, Track::Right), 0.0);
        }
        assert!((event(EventKind::Bump).slope(10.5, Track::Left) - 0.05 * std::f64::consts::PI / 2.0).abs() < 1e-12);
    }
}
