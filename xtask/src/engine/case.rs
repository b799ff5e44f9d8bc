//! What a run is made of, independent of how it was asked for (the line protocol, `simulate`).

use std::path::PathBuf;

use road::{Coherence, RoadClass};

use super::{Analysis, Surface};
pub use crate::cosim::Value;

/// The road of the `road` crate under the four wheels, the front axle at speed·t_k.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadCase {
    pub class: RoadClass,
    pub seed: u64,
    pub speed: f64,
    /// Left/right: a correlation in [0, 1] (the FMU RoadProfile's `lr_correlation`), or the
    /// isotropic surface's coherence (which RoadProfile does not have).
    pub coherence: Coherence,
    /// Front to rear axle, m; `None`: the FMU's own L1 + L2, read in initialization mode.
    pub wheelbase: Option<f64>,
    /// Events on the road, and the tyres' cam.
    pub surface: Surface,
}

/// What the inputs `q1..q4` hold over each step.
#[derive(Debug, Clone, PartialEq)]
pub enum Inputs {
    /// An FMU without the road inputs (RoadProfile, a source): none are set.
    None,
    Road(RoadCase),
    /// Row k is held over step k (row 0 also at initialization); one row per step.
    Table(Vec<[f64; 4]>),
}

/// How the inputs move between the communication points t_k and t_k+1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Hold {
    /// q(t_k) held over step k, as the SSP masters hold a connection.
    #[default]
    Zero,
    /// q(t_k) and the slope (q(t_k+1) − q(t_k))/h through fmi2SetRealInputDerivatives: the
    /// road linear over the step (a first-order hold), so that a bump crossed within a few
    /// steps is no staircase. Needs the inputs at t_n too: a road, or a table of steps + 1 rows.
    Linear,
}

impl std::str::FromStr for Hold {
    type Err = String;

    fn from_str(word: &str) -> Result<Hold, String> {
        match word {
            "zero" => Ok(Hold::Zero),
            "linear" => Ok(Hold::Linear),
            other => Err(format!("{other:?} is no hold: zero or linear")),
        }
    }
}

/// One run.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub id: String,
    pub step: f64,
    pub steps: usize,
    /// Steps at the start left out of the metrics (a warm-up).
    pub skip: usize,
    /// The outputs read after every step, in this order.
    pub outputs: Vec<String>,
    pub starts: Vec<(String, Value)>,
    /// `(parameter, calculated parameter)`: in initialization mode the parameter is set to
    /// the calculated one's value (e.g. P10 to P10_static), reported in `Outcome::copied`.
    pub copies: Vec<(String, String)>,
    pub inputs: Inputs,
    pub hold: Hold,
    pub analysis: Analysis,
    /// Keep every row of outputs (and the inputs) in the outcome.
    pub keep_series: bool,
    /// Write the inputs the run held, row k over step k, as little-endian f64 (k × 4).
    pub write_inputs: Option<PathBuf>,
    /// Write the outputs, row k after step k, as little-endian f64 (k × outputs).
    pub write_series: Option<PathBuf>,
    /// In the frequency domain (`spectral`): no steps, the stationary response's exact
    /// figures; `steps − skip` is then only the duration a VDV is of.
    pub spectral: bool,
}

impl Case {
    /// A case of `steps` steps of `step` with no start values, reading `outputs`.
    pub fn new(id: &str, step: f64, steps: usize, outputs: &[&str], inputs: Inputs) -> Case {
        Case {
            id: id.to_owned(),
            step,
            steps,
            skip: 0,
            outputs: outputs.iter().map(|name| name.to_string()).collect(),
            starts: Vec::new(),
            copies: Vec::new(),
            inputs,
            hold: Hold::Zero,
            analysis: Analysis::default(),
            keep_series: false,
            write_inputs: None,
            write_series: None,
            spectral: false,
        }
    }
}
