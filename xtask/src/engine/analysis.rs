//! What a run's outputs are reduced to on the engine's side, so that only numbers travel:
//! mean square, RMS, peak and the fraction of samples below zero of every output (a cushion
//! margin below zero is a cargo layer lifting off), and on request a Welch PSD, its band RMS
//! (and Grms, in g) and the ISO 2631-1 comfort figures of a Wk-weighted output.

/// The optional reductions of a case (the per-output basics are always computed).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Analysis {
    /// Welch PSD of these outputs (indices into the case's outputs), `segment` samples a
    /// segment.
    pub psd: Vec<usize>,
    pub segment: usize,
    /// Keep the PSD's density in the outcome (else only its band figures and peaks).
    pub keep_psd: bool,
    /// The prominent peaks of every PSD output in a band (signal::peaks): what the sweeps'
    /// `psd_peaks` reads, answered without shipping the curve.
    pub peaks: Option<PeakSearch>,
    /// `(lo, hi)` Hz: the band RMS of every PSD output over each.
    pub bands: Vec<(f64, f64)>,
    /// Outputs that are Wk-weighted accelerations (e.g. seat_acc_z_Wk): awz, VDV, crest factor.
    pub comfort: Vec<usize>,
}

/// Where and how prominent a PSD's peaks must be: `band` (lo, hi) Hz, `share` of the band's
/// maximum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakSearch {
    pub band: (f64, f64),
    pub share: f64,
}

/// The reductions of one output over the samples after the warm-up.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OutputMetrics {
    pub mean_square: f64,
    pub rms: f64,
    pub peak: f64,
    /// The fraction of samples below zero.
    pub below_zero: f64,
    /// The Welch PSD (when asked for and kept).
    pub spectrum: Option<signal::welch::Spectrum>,
    /// `(lo, hi, band RMS in the output's unit)` per asked band (with a PSD).
    pub bands: Vec<(f64, f64, f64)>,
    /// `(frequency, density)` of the PSD's prominent peaks, lowest first (when asked for).
    pub peaks: Option<Vec<(f64, f64)>>,
    pub comfort: Option<signal::comfort::Comfort>,
}

/// An output's mean square, peak and share below zero, summed sample by sample in the order a
/// column is read (so the same bits): a run keeps the series only of the outputs something
/// needs whole (a PSD, comfort, the series asked for), and writes no memory for the others.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Basics {
    squares: f64,
    peak: f64,
    below: usize,
    count: usize,
}

impl Basics {
    pub fn add(&mut self, v: f64) {
        self.squares += v * v;
        self.peak = self.peak.max(v.abs());
        self.below += usize::from(v < 0.0);
        self.count += 1;
    }

    fn metrics(&self) -> OutputMetrics {
        let mean_square = if self.count == 0 { 0.0 } else { self.squares / self.count as f64 };
        OutputMetrics {
            mean_square,
            rms: mean_square.sqrt(),
            peak: self.peak,
            below_zero: if self.count == 0 { f64::NAN } else { self.below as f64 / self.count as f64 },
            ..OutputMetrics::default()
        }
    }
}

impl Analysis {
    /// Whether output `o`'s series is needed whole (a PSD or comfort figures of it).
    pub fn needs_series(&self, o: usize) -> bool {
        self.psd.contains(&o) || self.comfort.contains(&o)
    }

    /// The metrics of every output from its `basics` after the warm-up and, for those that
    /// [need it](Self::needs_series), `columns[o]`: its samples after the warm-up, `dt` apart.
    pub fn reduce(&self, basics: &[Basics], columns: &[&[f64]], dt: f64) -> Vec<OutputMetrics> {
        basics
            .iter()
            .zip(columns)
            .enumerate()
            .map(|(o, (basics, &x))| {
                let mut metrics = basics.metrics();
                if self.psd.contains(&o) && !x.is_empty() {
                    self.read_spectrum(signal::welch::psd(x, dt, self.segment.min(x.len())), &mut metrics);
                }
                if self.comfort.contains(&o) && !x.is_empty() {
                    metrics.comfort = Some(signal::comfort::Comfort::of_weighted(x, dt));
                }
                metrics
            })
            .collect()
    }

    /// The figures asked of an output's PSD, `spectrum`, into `metrics`: its band RMS, its
    /// peaks, and the curve itself if it is to be kept.
    pub fn read_spectrum(&self, spectrum: signal::Spectrum, metrics: &mut OutputMetrics) {
        metrics.bands = self.bands.iter().map(|&(lo, hi)| (lo, hi, spectrum.band_rms(lo, hi))).collect();
        metrics.peaks = self.peaks.map(|search| {
            signal::peaks::prominent(&spectrum.frequency_hz, &spectrum.density, search.band, search.share)
        });
        metrics.spectrum = self.keep_psd.then_some(spectrum);
    }
}
