//! What the study measures of a run (`cosim::Trace`), over t ≥ `FROM`: RMS of the accelerations,
//! the suspension travel (RMS and peak of h_rl, h_rr), the cushion margins (minimum and the share
//! of time below zero, where a corner has lifted off) and how often the valves switch; pooled over
//! the runs of one case on several roads (seeds) as if they were one long run. And E, as
//! docs/validation.md defines it: E = (rms_leaf − rms)/rms_leaf.

use crate::cosim::{Trace, VALVES};

/// The first second is skipped: the start on the road (as `cargo xtask simulate` does).
pub const FROM: f64 = 1.0;

/// The accelerations of the floor, both cargo layers and the seat (m/s², rad/s²).
pub const ACCELERATIONS: [&str; 9] = [
    "floor_acc_z",
    "cargo1_acc_z",
    "cargo1_acc_pitch",
    "cargo1_acc_roll",
    "cargo2_acc_z",
    "cargo2_acc_pitch",
    "cargo2_acc_roll",
    "seat_acc_z",
    "seat_acc_z_Wk",
];

/// The rear suspension compressions (m).
pub const TRAVEL: [&str; 2] = ["h_rl", "h_rr"];

/// The smallest compressions of the lower and the upper cushion (m).
pub const MARGINS: [&str; 2] = ["cushion1_margin", "cushion2_margin"];

/// What a case cost and gave, pooled over its runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    /// RMS of each of `ACCELERATIONS`.
    pub rms: Vec<f64>,
    /// RMS and largest |h| of each of `TRAVEL`.
    pub travel_rms: Vec<f64>,
    pub travel_peak: Vec<f64>,
    /// Minimum and share of samples below zero of each of `MARGINS`.
    pub margin_min: Vec<f64>,
    pub margin_below: Vec<f64>,
    /// Valve switches per second and the share of time open, each of `VALVES`.
    pub switch_rate: Vec<f64>,
    pub open_share: Vec<f64>,
}

/// Running sums over the kept samples of several runs.
#[derive(Debug, Clone, Default)]
pub struct Pool {
    samples: usize,
    seconds: f64,
    squares: Vec<f64>,
    travel_squares: Vec<f64>,
    travel_peak: Vec<f64>,
    margin_min: Vec<f64>,
    margin_below: Vec<usize>,
    switches: Vec<usize>,
    open: Vec<f64>,
}

fn kept(trace: &Trace) -> usize {
    trace.times().iter().position(|&t| t >= FROM - 1e-9).unwrap_or(trace.columns[0].len())
}

impl Pool {
    pub fn add(&mut self, trace: &Trace) {
        let from = kept(trace);
        let column = |name: &str| &trace.column(name)[from..];
        let squares = |name: &str| column(name).iter().map(|x| x * x).sum::<f64>();
        let grow = |v: &mut Vec<f64>, n: usize, fill: f64| v.resize(v.len().max(n), fill);
        grow(&mut self.squares, ACCELERATIONS.len(), 0.0);
        grow(&mut self.travel_squares, TRAVEL.len(), 0.0);
        grow(&mut self.travel_peak, TRAVEL.len(), 0.0);
        grow(&mut self.margin_min, MARGINS.len(), f64::INFINITY);
        self.margin_below.resize(MARGINS.len(), 0);
        self.switches.resize(VALVES.len(), 0);
        grow(&mut self.open, VALVES.len(), 0.0);
        for (sum, name) in self.squares.iter_mut().zip(ACCELERATIONS) {
            *sum += squares(name);
        }
        for (i, name) in TRAVEL.iter().enumerate() {
            self.travel_squares[i] += squares(name);
            self.travel_peak[i] = column(name).iter().fold(self.travel_peak[i], |peak, x| peak.max(x.abs()));
        }
        for (i, name) in MARGINS.iter().enumerate() {
            self.margin_min[i] = column(name).iter().copied().fold(self.margin_min[i], f64::min);
            self.margin_below[i] += column(name).iter().filter(|&&x| x < 0.0).count();
        }
        for (i, name) in VALVES.iter().enumerate() {
            self.switches[i] += column(name).windows(2).filter(|w| w[0] != w[1]).count();
            self.open[i] += column(name).iter().sum::<f64>();
        }
        let n = trace.columns[0].len() - from;
        self.samples += n;
        self.seconds += n.saturating_sub(1) as f64 * trace.step;
    }

    pub fn metrics(&self) -> Metrics {
        let n = self.samples as f64;
        let rms = |sums: &[f64]| sums.iter().map(|s| (s / n).sqrt()).collect();
        Metrics {
            rms: rms(&self.squares),
            travel_rms: rms(&self.travel_squares),
            travel_peak: self.travel_peak.clone(),
            margin_min: self.margin_min.clone(),
            margin_below: self.margin_below.iter().map(|&count| count as f64 / n).collect(),
            switch_rate: self.switches.iter().map(|&count| count as f64 / self.seconds).collect(),
            open_share: self.open.iter().map(|&open| open / n).collect(),
        }
    }
}

/// E = (rms_leaf − rms)/rms_leaf.
pub fn reduction(rms: f64, rms_leaf: f64) -> f64 {
    (rms_leaf - rms) / rms_leaf
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trace of 3 s at 0.5 s steps whose columns are `f(name, t)`.
    fn trace(f: impl Fn(&str, f64) -> f64) -> Trace {
        let names: Vec<String> =
            ACCELERATIONS.iter().chain(&TRAVEL).chain(&MARGINS).chain(&VALVES).map(|s| s.to_string()).collect();
        let columns = names.iter().map(|name| (0..7).map(|k| f(name, k as f64 * 0.5)).collect()).collect();
        Trace { step: 0.5, times: (0..7).map(|k| k as f64 * 0.5).collect(), names, columns }
    }

    #[test]
    fn the_start_is_skipped_and_runs_pool_as_one() {
        // Before 1 s every value is huge; after it, floor_acc_z is 3 then 4 (RMS √12.5).
        let first = trace(|name, t| match (name, t) {
            (_, t) if t < 1.0 => 1e9,
            ("floor_acc_z", _) => 3.0,
            ("h_rl", t) => -0.01 * t,
            ("cushion1_margin", t) => 0.005 - 0.002 * t,
            ("valve_rl", t) => (t % 1.0 == 0.0) as u8 as f64,
            _ => 0.0,
        });
        let second = trace(|name, t| {
            if t < 1.0 {
                -1e9
            } else if name == "floor_acc_z" {
                4.0
            } else {
                0.0
            }
        });
        let mut pool = Pool::default();
        pool.add(&first);
        pool.add(&second);
        let m = pool.metrics();
        assert!((m.rms[0] - 12.5f64.sqrt()).abs() < 1e-12, "{}", m.rms[0]);
        assert_eq!(m.rms[1], 0.0);
        assert_eq!(m.travel_peak, [0.03, 0.0]);
        assert!((m.travel_rms[0] - (1e-4 * (1.0 + 2.25 + 4.0 + 6.25 + 9.0) / 10.0f64).sqrt()).abs() < 1e-15);
        // The lower cushion's margin goes 3, 2, 1, 0, -1 mm: one sample in ten below zero.
        assert!((m.margin_min[0] + 0.001).abs() < 1e-15);
        assert_eq!(m.margin_below, [0.1, 0.0]);
        assert_eq!(m.margin_min[1], 0.0);
        // valve_rl alternates 1, 0, 1, 0, 1 over 2 s of each run: 4 switches in 4 s.
        assert_eq!(m.switch_rate, [1.0, 0.0]);
        assert_eq!(m.open_share, [0.3, 0.0]);
    }

    #[test]
    fn e_is_the_reduction_against_leaf() {
        assert_eq!(reduction(0.9, 1.0), 0.09999999999999998);
        assert_eq!(reduction(1.0, 1.0), 0.0);
        assert!(reduction(1.2, 1.0) < 0.0);
    }
}
