//! The spectral engine of the linear mode: a linear model under a stationary random road needs
//! no time stepping, its outputs' PSDs follow from the transfer functions and the road's PSD,
//! Gy(f) = h(f)·Gq(f)·h(f)ᴴ, and their mean squares are ∫ Gy df, exactly (the paper's own
//! frequency-domain solution). The linearization is read through FMI (`linearize`), the
//! transfers are evaluated on a grid fitted to the model's modes (`transfer`), the road's
//! spectra are the road crate's (`road`).
//!
//! What it cannot do is refused, naming the case: the nonlinear mode (no transfer function),
//! a table of inputs or a time series asked for (non-stationary inputs, series it has not).
//! Events on the road (discrete obstacles) and the tyres' cam are refused too; the sweep refuses
//! a road FMU's system before a case is written.

pub mod linearize;
mod road;
mod transfer;

use std::rc::Rc;
use std::time::Instant;

use nalgebra::Complex;
use signal::comfort::Comfort;
use signal::welch::Spectrum;

use super::{Case, Inputs, Outcome, OutputMetrics};
use crate::cosim::{Fmu, Value};
use crate::Result;
pub use road::RoadInput;

/// How many linearizations an engine keeps (a sweep's grid has a few per parameter set, and
/// every road class, speed and seed of a set reuses its transfers).
const KEPT: usize = 64;

/// What decides a case's transfers: its start values, copies and outputs.
type Key = (Vec<(String, Value)>, Vec<(String, String)>, Vec<String>);

/// A linearization's transfers on its grid, with what its initialization gave.
struct Response {
    frequency_hz: Vec<f64>,
    /// Per frequency, per output: H from q1..q4.
    h: Vec<Vec<[Complex<f64>; 4]>>,
    copied: Vec<(String, f64)>,
    initial: Vec<f64>,
    wheelbase: f64,
}

/// The responses computed so far, the oldest first.
#[derive(Default)]
pub struct Spectral {
    kept: Vec<(Key, Rc<Response>)>,
}

impl Spectral {
    /// `case` in the frequency domain: per output the mean square and RMS of the stationary
    /// response (its value at the operating point and its fluctuation), its PSD (when asked for)
    /// and band RMS, and for a Wk-weighted output awz and the expected VDV of a Gaussian signal
    /// over the case's duration after the warm-up.
    pub fn run(&mut self, fmu: &Fmu, case: &Case) -> Result<Outcome> {
        let started = Instant::now();
        let Inputs::Road(spec) = &case.inputs else {
            return Err(format!(
                "case {}: the spectral method takes the road crate's stationary random road, not a table of \
                 inputs (a non-stationary input: run it in the time domain)",
                case.id
            )
            .into());
        };
        if case.keep_series || case.write_inputs.is_some() || case.write_series.is_some() {
            return Err(format!("case {}: the spectral method has no time series to keep or write", case.id).into());
        }
        if !(spec.speed.is_finite() && spec.speed > 0.0) {
            return Err(format!("road speed {} is not positive", spec.speed).into());
        }
        if !spec.surface.events.is_empty() || spec.surface.cam.is_some() {
            return Err(format!(
                "case {}: the spectral method takes the stationary random road alone, not its events (discrete \
                 obstacles) or the tyres' cam (a nonlinear filter of the road): run it in the time domain",
                case.id
            )
            .into());
        }
        let response = self.response(fmu, case)?;
        let wheelbase = spec.wheelbase.unwrap_or(response.wheelbase);
        let road = RoadInput { class: spec.class, speed: spec.speed, coherence: spec.coherence, wheelbase };
        let duration = case.steps.saturating_sub(case.skip) as f64 * case.step;
        let metrics = (0..case.outputs.len())
            .map(|o| {
                let density: Vec<f64> =
                    response.frequency_hz.iter().zip(&response.h).map(|(&f, h)| road.output_psd(f, &h[o])).collect();
                let spectrum = Spectrum { frequency_hz: response.frequency_hz.clone(), density };
                // The road's mean is zero: the output's mean is its value at the operating point.
                let mean = response.initial[o];
                let mean_square = mean * mean + spectrum.band_power(0.0, f64::INFINITY);
                let rms = mean_square.sqrt();
                let mut metrics = OutputMetrics {
                    mean_square,
                    rms,
                    peak: f64::NAN,
                    below_zero: f64::NAN,
                    comfort: case.analysis.comfort.contains(&o).then(|| Comfort {
                        awz: rms,
                        // E[a⁴] = 3σ⁴ of a Gaussian signal: VDV⁴ = 3·σ⁴·T.
                        vdv: (3.0 * mean_square * mean_square * duration).powf(0.25),
                        crest_factor: f64::NAN,
                    }),
                    ..OutputMetrics::default()
                };
                if case.analysis.psd.contains(&o) {
                    case.analysis.read_spectrum(spectrum, &mut metrics);
                }
                metrics
            })
            .collect();
        Ok(Outcome {
            copied: response.copied.clone(),
            initial: response.initial.clone(),
            metrics,
            columns: Vec::new(),
            inputs: Vec::new(),
            seconds: started.elapsed().as_secs_f64(),
            // No road and no series: all of it is the transfer functions and their figures.
            road_seconds: 0.0,
            metrics_seconds: 0.0,
            instance_run: 1,
            // No steps, so no point to check against the model's range.
            out_of_range: None,
        })
    }

    fn response(&mut self, fmu: &Fmu, case: &Case) -> Result<Rc<Response>> {
        let key: Key = (case.starts.clone(), case.copies.clone(), case.outputs.clone());
        if let Some((_, response)) = self.kept.iter().find(|(k, _)| *k == key) {
            return Ok(Rc::clone(response));
        }
        let point = linearize::linearize(fmu, case)?;
        let frequency_hz = transfer::grid(&point.linear.a)?;
        let transfer = transfer::Transfer::new(&point.linear);
        let h = frequency_hz.iter().map(|&f| transfer.at(f)).collect();
        let response = Rc::new(Response {
            frequency_hz,
            h,
            copied: point.copied,
            initial: point.initial,
            wheelbase: point.wheelbase,
        });
        if self.kept.len() == KEPT {
            self.kept.remove(0);
        }
        self.kept.push((key, Rc::clone(&response)));
        Ok(response)
    }
}
