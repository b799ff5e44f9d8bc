//! `--psd`: the Welch PSD of every recorded acceleration per suspension (linear ones in g²/Hz,
//! angular ones in (rad/s²)²/Hz), written to psd_<suspension>.csv; their Grms over a band; the
//! floor under the cargo against a laboratory test profile, octave band by octave band; and
//! the figure psd.png, drawn by xtask/plots/psd.py in the harness venv.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

use super::options::{Options, Psd, RMS_FROM};
use super::trace::{csv_number, Trace};
use crate::model::Suspension;
use crate::{command, paths, python, units, Result};
use signal::{profile, welch, Profile, Spectrum};

/// Where a packaging engineer mounts the accelerometer: the floor under the cargo's centre.
const FLOOR_UNDER_CARGO: &str = "floor_cargo_acc_z";

/// The top of the band the model is meant for (docs/validity.md), Hz: above it the outputs are
/// the rigid modes' tails, and the frame's modes and the tyres' enveloping, which the model does
/// not have, decide the real truck's response.
const MODEL_RANGE_HZ: f64 = 20.0;

/// One recorded acceleration's spectrum in its display unit (g for m/s²).
struct Density {
    name: &'static str,
    /// The display unit of the signal ("g", "rad/s2").
    unit: &'static str,
    spectrum: Spectrum,
}

impl Density {
    /// The unit of the density: g2/Hz, (rad/s2)2/Hz.
    fn density_unit(&self) -> String {
        if self.unit.contains('/') {
            format!("({})2/Hz", self.unit)
        } else {
            format!("{}2/Hz", self.unit)
        }
    }
}

/// The spectrum of `name` in its display unit, if it is an acceleration (`spectrum` gives it
/// in SI units).
fn density(name: &'static str, spectrum: impl FnOnce() -> Spectrum) -> Option<Density> {
    let unit = units::of(name).filter(|u| [units::ACCELERATION, units::ANGULAR_ACCELERATION].contains(u))?;
    let (unit, factor) = units::shown(unit);
    Some(Density { name, unit, spectrum: spectrum().scaled(factor) })
}

/// The spectra of a trace's accelerations over t >= RMS_FROM.
fn spectra(trace: &Trace, segment: f64) -> Vec<Density> {
    let samples = (segment / trace.step).round() as usize;
    trace.recorded().filter_map(|(name, x)| density(name, || welch::psd(x, trace.step, samples))).collect()
}

/// Writes the Welch spectra of the traces, prints their Grms and the profile comparison, and
/// draws the figure.
pub fn run(options: &Options, psd: &Psd, traces: &[Trace]) -> Result<()> {
    let runs: Vec<(Suspension, Vec<Density>)> =
        traces.iter().map(|trace| (trace.suspension, spectra(trace, psd.segment))).collect();
    let df = runs.first().and_then(|(_, d)| d.first()).map_or(f64::NAN, |d| d.spectrum.frequency_hz[1]);
    let estimate =
        format!("Welch: Hann window, {:.4} s segments = {df:.4} Hz bins, 50 % overlap, t >= {RMS_FROM} s", 1.0 / df);
    report(options, psd, runs, &estimate, 0.5 / options.step)
}

/// The same from the spectral engine's exact PSDs (per suspension, every output's, in SI
/// units), which reach `top_hz`.
pub fn run_exact(
    options: &Options,
    psd: &Psd,
    spectra: Vec<(Suspension, Vec<(&'static str, Spectrum)>)>,
    top_hz: f64,
) -> Result<()> {
    let runs = spectra
        .into_iter()
        .map(|(suspension, named)| {
            (suspension, named.into_iter().filter_map(|(name, spectrum)| density(name, || spectrum)).collect())
        })
        .collect();
    let estimate = "exact: the linearization's transfer functions under the road's PSD, stationary response";
    report(options, psd, runs, estimate, top_hz)
}

fn report(
    options: &Options,
    psd: &Psd,
    runs: Vec<(Suspension, Vec<Density>)>,
    estimate: &str,
    top_hz: f64,
) -> Result<()> {
    let mut files = Vec::new();
    for (suspension, densities) in &runs {
        if densities.is_empty() {
            return Err("--psd: none of the recorded columns is an acceleration (see --columns)".into());
        }
        let path = options.out.join(format!("psd_{}.csv", suspension.name()));
        write_csv(&path, densities)?;
        eprintln!("xtask simulate: wrote {}", path.display());
        files.push(path);
    }
    print!("{}", grms_table(psd, &runs, estimate));
    print!("{}", comparison(psd, &runs, top_hz));
    draw(&options.out, psd, &files)
}

/// `frequency_Hz`, then one column per acceleration named as the output; a row of units.
fn write_csv(path: &Path, densities: &[Density]) -> Result<()> {
    let mut csv = BufWriter::new(File::create(path)?);
    let names: Vec<&str> = densities.iter().map(|d| d.name).collect();
    let units: Vec<String> = densities.iter().map(Density::density_unit).collect();
    writeln!(csv, "frequency_Hz,{}", names.join(","))?;
    writeln!(csv, "Hz,{}", units.join(","))?;
    for (k, f) in densities[0].spectrum.frequency_hz.iter().enumerate() {
        let row: Vec<String> = densities.iter().map(|d| csv_number(d.spectrum.density[k])).collect();
        writeln!(csv, "{},{}", csv_number(*f), row.join(","))?;
    }
    Ok(csv.flush()?)
}

/// How the spectra were estimated, then per output the RMS over the band (Grms for the ones in
/// g) and the frequency of the spectrum's peak, per suspension.
fn grms_table(psd: &Psd, runs: &[(Suspension, Vec<Density>)], estimate: &str) -> String {
    let (lo, hi) = psd.band;
    let mut text = format!(
        "\nPSD ({estimate})\n\
         RMS over {lo}-{hi} Hz from the PSD (Grms for the accelerations in g), and the PSD's peak\n{:<18} {:<8}",
        "output", "unit"
    );
    let beyond = hi > MODEL_RANGE_HZ;
    for (suspension, _) in runs {
        text += &format!(" {:>11} {:>8}", format!("RMS {}", suspension.name()), "peak Hz");
        if beyond {
            text += &format!(" {:>13}", format!("{lo}-{MODEL_RANGE_HZ} Hz"));
        }
    }
    text += "\n";
    for (i, density) in runs[0].1.iter().enumerate() {
        text += &format!("{:<18} {:<8}", density.name, density.unit);
        for (_, densities) in runs {
            let spectrum = &densities[i].spectrum;
            let peak = spectrum.peak_hz().unwrap_or(f64::NAN);
            text += &format!(" {:>11.6} {peak:>8.2}", spectrum.band_rms(lo, hi));
            if beyond {
                text += &format!(" {:>13.6}", spectrum.band_rms(lo, MODEL_RANGE_HZ.max(lo)));
            }
        }
        text += "\n";
    }
    if beyond {
        text += &format!(
            "(the band reaches above {MODEL_RANGE_HZ} Hz, beyond the model's range (docs/validity.md): the rigid floor and \
             point tyres carry almost nothing there, so its RMS is the in-range column's plus the modes' tails)\n"
        );
    }
    text
}

/// The floor under the cargo against the profile, per octave band: Grms of each and their
/// ratio, with where the simulated road is harsher ("above") or gentler ("below") than the
/// test. Bands from the spectra's top (the Nyquist frequency, or the spectral engine's grid's
/// end) up were not simulated, and bands above the model's range are not compared: both say so;
/// the totals follow over all bands and over the model's.
fn comparison(psd: &Psd, runs: &[(Suspension, Vec<Density>)], top_hz: f64) -> String {
    let profile = &psd.profile;
    let floors: Vec<(Suspension, &Spectrum)> = runs
        .iter()
        .filter_map(|(suspension, d)| {
            d.iter().find(|d| d.name == FLOOR_UNDER_CARGO).map(|d| (*suspension, &d.spectrum))
        })
        .collect();
    if floors.is_empty() {
        return format!("\n{FLOOR_UNDER_CARGO} not recorded: no comparison with {}\n", profile.name);
    }
    let (lo, hi) = profile.range_hz();
    let stated = profile.stated_grms.map(|g| format!(" (the standard states {g})")).unwrap_or_default();
    let mut text = format!(
        "\n{FLOOR_UNDER_CARGO} against the test profile {}: {:.3} Grms over {lo}-{hi} Hz{stated}\n({})\n{:<14} {:>12}",
        profile.name,
        profile.grms(),
        profile.source,
        "band Hz",
        "profile Grms"
    );
    for (suspension, _) in &floors {
        text += &format!(" {:>10} {:>14}", format!("{} Grms", suspension.name()), "ratio");
    }
    text += "\n";
    let bands: Vec<_> = floors.iter().map(|(_, spectrum)| profile::compare(spectrum, profile)).collect();
    for (b, band) in bands[0].iter().enumerate() {
        text += &format!("{:<14} {:>12.4}", format!("{}-{}", band.lo_hz, band.hi_hz), band.profile_grms);
        for per_run in &bands {
            let band = &per_run[b];
            text += &format!(" {:>10.4} {:>14}", band.simulated_grms, verdict(band, top_hz));
        }
        text += "\n";
    }
    let top = MODEL_RANGE_HZ.clamp(lo, hi);
    for (name, hi) in [(format!("all {lo}-{hi}"), hi), (format!("model {lo}-{top}"), top)] {
        if hi <= lo {
            continue;
        }
        let profile_grms = profile.band_grms(lo, hi);
        text += &format!("{name:<14} {profile_grms:>12.4}");
        for (_, spectrum) in &floors {
            let simulated = spectrum.band_rms(lo, hi);
            let overall = profile::BandComparison { lo_hz: lo, hi_hz: hi, simulated_grms: simulated, profile_grms };
            text += &format!(" {simulated:>10.4} {:>14}", verdict(&overall, top_hz));
        }
        text += "\n";
    }
    text + &format!(
        "(ratio: simulated / profile Grms; * the band reaches above the spectra's top, {top_hz} Hz; + it reaches above \
         {MODEL_RANGE_HZ} Hz, the top of the model's range (docs/validity.md); \"beyond the model\": it lies wholly \
         above, where the rigid floor and point tyres carry almost nothing, so no ratio is given)\n"
    )
}

/// "0.52 below", "3.1 above", or why there is no ratio (not simulated, or beyond the model's
/// range).
fn verdict(band: &profile::BandComparison, top_hz: f64) -> String {
    if band.lo_hz >= top_hz {
        return "not simulated".to_owned();
    }
    if band.lo_hz >= MODEL_RANGE_HZ {
        return "beyond the model".to_owned();
    }
    let ratio = band.simulated_grms / band.profile_grms;
    let side = if ratio > 1.0 { "above" } else { "below" };
    let partly = if band.hi_hz > top_hz { "*" } else { "" };
    let beyond = if band.hi_hz > MODEL_RANGE_HZ { "+" } else { "" };
    format!("{ratio:.3} {side}{partly}{beyond}")
}

/// psd.png beside the spectra, with the profile's breakpoints (written as profile.csv, a table
/// `--profile` reads back) overlaid.
fn draw(out: &Path, psd: &Psd, spectra: &[PathBuf]) -> Result<()> {
    let absolute = |path: &Path| std::path::absolute(path).unwrap_or_else(|_| path.to_owned());
    let table = absolute(&out.join("profile.csv"));
    fs::write(&table, profile_csv(&psd.profile))?;
    let figure = absolute(&out.join("psd.png"));
    let mut plot = Command::new(python::environment()?);
    plot.arg(paths::workspace_root().join("xtask").join("plots").join("psd.py"));
    plot.arg("--out").arg(&figure).arg("--profile").arg(&table).args(["--profile-name", &psd.profile.name]);
    plot.args(["--band".to_owned(), psd.band.0.to_string(), psd.band.1.to_string()]);
    command::run(plot.args(spectra.iter().map(|path| absolute(path))))
}

/// A profile as the breakpoint table `Profile::from_csv` reads.
fn profile_csv(profile: &Profile) -> String {
    let mut text = format!("# {}\n# {}\nfrequency_Hz,g2_per_Hz\n", profile.name, profile.source);
    for &(f, density) in &profile.points {
        text += &format!("{},{}\n", csv_number(f), csv_number(density));
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_profile_reads_back_from_its_table() {
        for name in Profile::builtin_names() {
            let profile = Profile::builtin(name).unwrap();
            let again = Profile::from_csv(&profile_csv(&profile), name).unwrap();
            assert_eq!(again.points, profile.points);
        }
    }

    #[test]
    fn the_verdict_says_above_below_or_not_simulated() {
        let band =
            |lo_hz, hi_hz, simulated_grms| profile::BandComparison { lo_hz, hi_hz, simulated_grms, profile_grms: 0.2 };
        assert_eq!(verdict(&band(4.0, 8.0, 0.5), 200.0), "2.500 above");
        assert_eq!(verdict(&band(4.0, 8.0, 0.05), 200.0), "0.250 below");
        assert_eq!(verdict(&band(8.0, 16.0, 0.05), 10.0), "0.250 below*");
        assert_eq!(verdict(&band(16.0, 32.0, 0.05), 200.0), "0.250 below+");
        assert_eq!(verdict(&band(32.0, 64.0, 0.05), 200.0), "beyond the model");
        assert_eq!(verdict(&band(320.0, 500.0, 0.0), 200.0), "not simulated");
    }

    #[test]
    fn spectra_are_in_g2_per_hz_and_rad_per_s2_squared() {
        let mut trace = Trace::new(Suspension::Air, 0.01, &["floor_acc_z", "floor_acc_pitch", "h_rl"]);
        for k in 0..=2000 {
            let t = k as f64 * 0.01;
            let wave = (2.0 * std::f64::consts::PI * 5.0 * t).sin();
            trace.push(t, &[0.0; 4], &[9.80665 * wave, wave, wave]);
        }
        let densities = spectra(&trace, 5.0);
        let names: Vec<_> = densities.iter().map(|d| (d.name, d.density_unit())).collect();
        assert_eq!(names, [("floor_acc_z", "g2/Hz".to_owned()), ("floor_acc_pitch", "(rad/s2)2/Hz".to_owned())]);
        // A unit sine in g has 1/√2 Grms, all of it near 5 Hz; 5 s hold 256 samples of a power of two.
        for density in &densities {
            assert_eq!(density.spectrum.frequency_hz[1], 1.0 / 2.56);
            assert!((density.spectrum.band_rms(3.0, 7.0) - 0.5f64.sqrt()).abs() < 0.01);
            assert!((density.spectrum.peak_hz().unwrap() - 5.0).abs() < 0.2);
        }
    }
}
