//! What vibration and packaging engineers read from an acceleration time series: its power
//! spectral density (Welch), Grms over a band, the truck spectra of laboratory vibration tests
//! to hold it against, and the ISO 2631-1 comfort figures of a frequency-weighted seat signal.
//! Pure arithmetic on samples: it knows neither the FMU nor the truck.

pub mod comfort;
pub mod fft;
pub mod peaks;
pub mod profile;
pub mod stats;
pub mod welch;

pub use comfort::Comfort;
pub use profile::Profile;
pub use welch::Spectrum;

/// Standard gravity, m/s² per g (ISO 80000-3): the factor between the FMU's m/s² and g.
pub const STANDARD_GRAVITY: f64 = 9.80665;
