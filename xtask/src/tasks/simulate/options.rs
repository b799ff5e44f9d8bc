//! The command line of `cargo xtask simulate`: what to run (road, suspensions, parameters, step),
//! what to keep (columns, decimation) and what to report (spectra against a test profile).

use std::path::PathBuf;

use fmi2::{Causality, ValueType, Variable};
use vehicle_cargo::package::VARIABLES;

use crate::cosim::Value;
use crate::engine::{surface, Surface};
use crate::model::{Suspension, OUTPUTS};
use crate::{paths, Result};
use road::{Coherence, RoadClass};
use signal::Profile;

const USAGE: &str = "\
usage: cargo xtask simulate [options]

Builds VehicleCargo's linux64 library and packs it into DIR/VehicleCargo.fmu (DIR: --out;
linux64 only: target/fmu/, where `cargo xtask fmu` packs every FMU with its win64 DLL, is left
alone), loads the packed binary and runs it over an ISO 8608 road by the native run engine, then
prints the RMS of every recorded output per rear suspension (accelerations in g),
E = (rms_leaf - rms_air) / rms_leaf, and the ISO 2631-1 comfort figures of the seat. Writes
<suspension>.csv: a row of column names, a row of their units, then one row per kept
communication point.

options:
  --stop-time S           simulated seconds (default 60)
  --speed V               vehicle speed in m/s (default 20)
  --road-class C          ISO 8608 class A...H (default B)
  --seed N                road seed (default 1)
  --coherence C           left/right tracks: a correlation in [0, 1] or isotropic (default 0)
  --event KIND:POSITION:LENGTH:HEIGHT[:TRACKS]
                          an event on the road (repeatable), as RoadProfile's: KIND bump,
                          pothole, step or block (vertical edges), m, TRACKS both (default),
                          left or right; e.g. --event block:5:0.3:0.12
  --enveloping none|tandem-cam[:A:B:C:SPACING]
                          what the wheels feel: the road under a point (default), or the tandem
                          elliptical cam's effective height (sizes in m, m, 1, m; default
                          0.6:0.54:1.8:0.18, RoadProfile's cam_a ... cam_spacing)
  --suspension air|leaf|both   (default both)
  --set NAME=VALUE        set the parameter NAME before initialization (repeatable; any
                          parameter but rearSuspension, which --suspension sets; enumerations
                          take an item name or its number); the FMU checks the value
  --rf RF                 the same as --set RF=RF (orifice resistance, Pa.s/kg)
  --step H                communication step in s (default 0.0025)
  --columns A,B,...       the outputs (or locals) to record, after time and q1..q4 (default:
                          the ten accelerations of docs/interface.md, seat_acc_z, seat_acc_z_Wk)
  --decimate N            write every N-th communication point to the CSV (default 1; no
                          filtering: the reports always use every point)
  --fmu FILE              run this packed FMU as it is (nothing is built or packed)
  --out DIR               where the CSV files go (default target/simulate)

  --spectral              no time stepping: the spectral engine finds the same figures from
                          the FMU's linearization (read through Model Exchange's directional
                          derivatives) under the road's PSD: exact RMS of the stationary
                          response, awz, the expected VDV over the stop time; with --psd the
                          exact PSDs (psd_<suspension>.csv on the engine's frequency grid, to
                          100 Hz). Only the linear model (modelType = linear); no CSV of a trace

spectra (any of these turns them on):
  --psd                   write psd_<suspension>.csv (Welch PSD of every acceleration: g2/Hz,
                          angular ones (rad/s2)2/Hz), print their Grms over the band and how the
                          floor under the cargo (floor_cargo_acc_z) lies against the test
                          profile per octave band, and draw psd.png (xtask/plots/psd.py)
  --band LO:HI            the Grms band in Hz (default 1:100; at most the Nyquist frequency)
  --segment S             the longest Welch segment in s: the largest power of two of steps in
                          it (default 10, or all of a shorter run: 2048 steps of 2.5 ms, 5.12 s)
  --profile NAME|FILE     the test profile: a built-in one (below) or a CSV of
                          frequency_Hz,g2_per_Hz breakpoints (log-log interpolated; '#' comments)
                          (default astm-d4169-truck-2)";

/// The usage text with the built-in profiles.
pub fn usage() -> String {
    let mut text = format!("{USAGE}\n\nbuilt-in profiles:");
    for name in Profile::builtin_names() {
        let profile = Profile::builtin(name).expect("a built-in name");
        let (lo, hi) = profile.range_hz();
        let grms = profile.stated_grms.map(|g| format!(", {g} Grms")).unwrap_or_default();
        text += &format!("\n  {name:<32} {lo}-{hi} Hz{grms}\n      {}", profile.source);
    }
    text
}

/// RMS values skip the first second: a safety margin for the start of the road.
pub const RMS_FROM: f64 = 1.0;

/// Recorded unless `--columns` says otherwise: the accelerations docs/interface.md promises and
/// the seat's, raw and ISO 2631-1 Wk-weighted (for the comfort figures).
const SEAT: [&str; 2] = ["seat_acc_z", "seat_acc_z_Wk"];

/// The profile --psd compares with unless --profile says otherwise: ASTM D4169's truck
/// spectrum at assurance level II, the level most shipping tests use.
const DEFAULT_PROFILE: &str = "astm-d4169-truck-2";

/// The Welch segment unless --segment says otherwise (or the whole analysed time if shorter), s.
const DEFAULT_SEGMENT: f64 = 10.0;

/// What a road is made of: its class, the vehicle speed (m/s), the random seed and how its
/// left and right tracks are related.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadSpec {
    pub class: RoadClass,
    pub speed: f64,
    pub seed: u64,
    pub coherence: Coherence,
}

/// A parameter's start value from `--set` (or `--rf`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setting {
    pub name: &'static str,
    pub value: Value,
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self.value {
            Value::Real(x) => write!(f, "{}={x}", self.name),
            Value::Integer(i) => write!(f, "{}={i}", self.name),
            Value::Boolean(b) => write!(f, "{}={b}", self.name),
        }
    }
}

#[derive(Debug)]
pub struct Options {
    pub stop_time: f64,
    pub road: RoadSpec,
    pub suspensions: Vec<Suspension>,
    /// In command-line order: a later setting of the same parameter wins, as in the FMU.
    pub settings: Vec<Setting>,
    pub step: f64,
    /// Recorded after time and q1..q4.
    pub columns: Vec<&'static str>,
    /// Every `decimate`-th communication point goes to the CSV.
    pub decimate: usize,
    /// A packed FMU to run as it is, instead of building and packing one.
    pub fmu: Option<PathBuf>,
    pub out: PathBuf,
    pub psd: Option<Psd>,
    /// `--event` and `--enveloping`.
    pub surface: Surface,
    /// By the spectral engine instead of time stepping (`--spectral`).
    pub spectral: bool,
}

/// What `--psd` computes: the Grms band, the Welch segment and the profile to compare with.
#[derive(Debug)]
pub struct Psd {
    /// Hz.
    pub band: (f64, f64),
    /// Seconds (signal::welch rounds the samples down to a power of two).
    pub segment: f64,
    pub profile: Profile,
}

/// The options, or `None` when help was asked for.
pub fn parse(args: &[String]) -> Result<Option<Options>> {
    let mut options = Options {
        stop_time: 60.0,
        road: RoadSpec { class: "B".parse()?, speed: 20.0, seed: 1, coherence: Coherence::Correlation(0.0) },
        suspensions: vec![Suspension::Air, Suspension::Leaf],
        settings: Vec::new(),
        step: 0.0025,
        columns: OUTPUTS.iter().chain(&SEAT).copied().collect(),
        decimate: 1,
        fmu: None,
        out: paths::target_dir().join("simulate"),
        psd: None,
        surface: Surface::default(),
        spectral: false,
    };
    let (mut psd, mut band, mut segment, mut profile) = (false, (1.0, 100.0), None, None);
    let mut args = args.iter();
    while let Some(arg) = args.next() {
        if arg == "--help" || arg == "-h" {
            return Ok(None);
        }
        if arg == "--psd" {
            psd = true;
            continue;
        }
        if arg == "--spectral" {
            options.spectral = true;
            continue;
        }
        let (name, inline) = match arg.split_once('=') {
            Some((name, value)) => (name, Some(value.to_owned())),
            None => (arg.as_str(), None),
        };
        let value = match inline.or_else(|| args.next().cloned()) {
            Some(value) => value,
            None => return Err(format!("{name} needs a value\n\n{}", usage()).into()),
        };
        let invalid = |error: &dyn std::fmt::Display| format!("{name} {value}: {error}");
        let number = || value.parse::<f64>().map_err(|e| invalid(&e));
        match name {
            "--stop-time" => options.stop_time = number()?,
            "--speed" => options.road.speed = number()?,
            "--road-class" => options.road.class = value.parse().map_err(|e| invalid(&e))?,
            "--seed" => options.road.seed = value.parse().map_err(|e| invalid(&e))?,
            "--coherence" => options.road.coherence = value.parse().map_err(|e| invalid(&e))?,
            "--set" => options.settings.push(setting(&value).map_err(|e| invalid(&e))?),
            "--rf" => options.settings.push(Setting { name: "RF", value: Value::Real(number()?) }),
            "--step" => options.step = number()?,
            "--columns" => options.columns = columns(&value).map_err(|e| invalid(&e))?,
            "--decimate" => options.decimate = value.parse().map_err(|e| invalid(&e))?,
            "--fmu" => options.fmu = Some(PathBuf::from(&value)),
            "--out" => options.out = PathBuf::from(&value),
            "--event" => options.surface.events.push(surface::event(&split(&value)).map_err(|e| invalid(&e))?),
            "--enveloping" => options.surface.cam = surface::enveloping(&split(&value)).map_err(|e| invalid(&e))?,
            "--band" => (psd, band) = (true, self::band(&value).map_err(|e| invalid(&e))?),
            "--segment" => (psd, segment) = (true, Some(number()?)),
            "--profile" => (psd, profile) = (true, Some(self::profile(&value).map_err(|e| invalid(&e))?)),
            "--suspension" => {
                options.suspensions = match value.as_str() {
                    "air" => vec![Suspension::Air],
                    "leaf" => vec![Suspension::Leaf],
                    "both" => vec![Suspension::Air, Suspension::Leaf],
                    _ => return Err(invalid(&"expected air, leaf or both").into()),
                }
            }
            _ => return Err(format!("unknown option {name}\n\n{}", usage()).into()),
        }
    }
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !(positive(options.step) && positive(options.road.speed)) {
        return Err("--step and --speed must be positive".into());
    }
    if !options.stop_time.is_finite() || options.stop_time <= RMS_FROM {
        return Err(format!("--stop-time must exceed {RMS_FROM} s (RMS skips the first second)").into());
    }
    if options.decimate == 0 {
        return Err("--decimate must be at least 1".into());
    }
    if psd {
        let nyquist = 0.5 / options.step;
        if band.1 > nyquist {
            return Err(format!(
                "--band: {} Hz lies above the Nyquist frequency of --step {} ({nyquist} Hz)",
                band.1, options.step
            )
            .into());
        }
        let analysed = options.stop_time - RMS_FROM;
        let segment = segment.unwrap_or(DEFAULT_SEGMENT.min(analysed));
        if !(segment >= 8.0 * options.step && segment <= analysed) {
            return Err(
                format!("--segment {segment}: from 8 steps to the {analysed} s analysed (t >= {RMS_FROM} s)").into()
            );
        }
        let profile = match profile {
            Some(profile) => profile,
            None => Profile::builtin(DEFAULT_PROFILE).expect("the default profile is built in"),
        };
        options.psd = Some(Psd { band, segment, profile });
    }
    Ok(Some(options))
}

impl Options {
    /// The number of steps; the stop time must be a whole number of them.
    pub fn steps(&self) -> Result<usize> {
        let steps = (self.stop_time / self.step).round();
        if (steps * self.step - self.stop_time).abs() > 1e-9 * self.stop_time {
            return Err(format!("--stop-time {} is no multiple of --step {}", self.stop_time, self.step).into());
        }
        Ok(steps as usize)
    }
}

fn variable(name: &str) -> Option<&'static Variable> {
    VARIABLES.iter().find(|variable| variable.name == name)
}

/// `NAME=VALUE` for a parameter. Only the name and the value's type are checked here: the
/// range and the physics are the FMU's to judge, with its own messages.
fn setting(text: &str) -> std::result::Result<Setting, String> {
    let (name, value) = text.split_once('=').ok_or("expected NAME=VALUE")?;
    let Some(variable) = variable(name) else {
        let names: Vec<_> = VARIABLES.iter().filter(|v| v.causality == Causality::Parameter).map(|v| v.name).collect();
        return Err(format!("VehicleCargo has no parameter {name:?}; its parameters: {}", names.join(", ")));
    };
    match variable.causality {
        Causality::Parameter if name == Suspension::VARIABLE => {
            return Err(format!("{name} is set by --suspension air|leaf|both"))
        }
        Causality::Parameter => {}
        Causality::CalculatedParameter => return Err(format!("{name} is calculated by the FMU from the others")),
        other => return Err(format!("{name} is no parameter (its causality is {other:?})")),
    }
    let value = match variable.value_type {
        ValueType::Real => Value::Real(value.parse().map_err(|e| format!("{value:?}: {e}"))?),
        ValueType::Integer => Value::Integer(value.parse().map_err(|e| format!("{value:?}: {e}"))?),
        ValueType::Enumeration => Value::Integer(item(variable, value)?),
        other => return Err(format!("{name} is of type {other:?}, which --set does not take")),
    };
    Ok(Setting { name: variable.name, value })
}

/// An enumeration's value from an item name or a number (the FMU checks the number's range).
fn item(variable: &Variable, value: &str) -> std::result::Result<i32, String> {
    let first = variable.min.unwrap_or(1.0) as i32;
    match variable.items.iter().position(|item| *item == value) {
        Some(index) => Ok(first + index as i32),
        None => value.parse().map_err(|_| format!("{value:?} is none of {}", variable.expected())),
    }
}

/// The words of `A:B:…`.
fn split(text: &str) -> Vec<&str> {
    text.split(':').collect()
}

/// `LO:HI` in Hz, 0 < LO < HI.
fn band(text: &str) -> std::result::Result<(f64, f64), String> {
    let (lo, hi) = text.split_once(':').ok_or("expected LO:HI in Hz")?;
    let hz = |x: &str| x.trim().parse::<f64>().map_err(|e| format!("{x:?}: {e}"));
    let (lo, hi) = (hz(lo)?, hz(hi)?);
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Err("expected 0 < LO < HI".into());
    }
    Ok((lo, hi))
}

/// A built-in profile by name, else the breakpoint table in the file of that name.
fn profile(name: &str) -> std::result::Result<Profile, String> {
    if let Some(profile) = Profile::builtin(name) {
        return Ok(profile);
    }
    let text = std::fs::read_to_string(name).map_err(|error| {
        let builtin = Profile::builtin_names().join(", ");
        format!("neither a built-in profile ({builtin}) nor a readable file: {error}")
    })?;
    Profile::from_csv(&text, name)
}

/// The comma-separated outputs or locals to record, each once.
fn columns(list: &str) -> std::result::Result<Vec<&'static str>, String> {
    let mut columns: Vec<&'static str> = Vec::new();
    for name in list.split(',').map(str::trim) {
        let recordable = |v: &&Variable| {
            v.value_type == ValueType::Real && matches!(v.causality, Causality::Output | Causality::Local)
        };
        let variable = variable(name).filter(recordable).ok_or_else(|| {
            let names: Vec<_> = VARIABLES.iter().filter(recordable).map(|v| v.name).collect();
            format!("VehicleCargo has no output or local {name:?}; they are: {}", names.join(", "))
        })?;
        if columns.contains(&variable.name) {
            return Err(format!("{name} is named twice"));
        }
        columns.push(variable.name);
    }
    Ok(columns)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tasks::args;
    use std::path::Path;

    #[test]
    fn defaults_are_the_papers_case() {
        let options = parse(&[]).unwrap().unwrap();
        assert_eq!(options.stop_time, 60.0);
        assert_eq!(options.road.speed, 20.0);
        assert_eq!(options.road.class.to_string(), "B");
        assert_eq!(options.suspensions, [Suspension::Air, Suspension::Leaf]);
        assert_eq!(options.steps().unwrap(), 24000);
        assert!(options.settings.is_empty());
        assert_eq!(options.columns.len(), 12);
        assert_eq!(options.columns[..10], OUTPUTS);
        assert_eq!(options.columns[11], "seat_acc_z_Wk");
        assert_eq!(options.decimate, 1);
    }

    #[test]
    fn options_take_separate_or_inline_values() {
        let options = parse(&args(
            "--stop-time 10 --speed=15 --road-class C --seed 3 --coherence isotropic --suspension leaf --rf 2e6 --out /tmp/x \
             --columns h_rl,floor_acc_z,body_z --decimate=4 --fmu /tmp/V.fmu",
        ))
        .unwrap()
        .unwrap();
        assert_eq!(options.stop_time, 10.0);
        assert_eq!(options.road.speed, 15.0);
        assert_eq!(options.road.class.to_string(), "C");
        assert_eq!(options.road.seed, 3);
        assert_eq!(options.road.coherence, Coherence::Isotropic);
        assert_eq!(options.suspensions, [Suspension::Leaf]);
        assert_eq!(options.settings, [Setting { name: "RF", value: Value::Real(2e6) }]);
        assert_eq!(options.out, Path::new("/tmp/x"));
        assert_eq!(options.columns, ["h_rl", "floor_acc_z", "body_z"]);
        assert_eq!(options.decimate, 4);
        assert_eq!(options.fmu.as_deref(), Some(Path::new("/tmp/V.fmu")));
    }

    #[test]
    fn events_and_enveloping_go_to_the_road() {
        let options = parse(&args("--event block:5:0.3:0.12 --event=step:40:0.5:-0.05:right --enveloping tandem-cam"))
            .unwrap()
            .unwrap();
        let kinds: Vec<_> = options.surface.events.iter().map(|e| (e.kind, e.position, e.left, e.right)).collect();
        assert_eq!(kinds, [(road::EventKind::Block, 5.0, true, true), (road::EventKind::Step, 40.0, false, true)]);
        assert!(options.surface.cam.is_some());
        assert_eq!(parse(&[]).unwrap().unwrap().surface, Surface::default());
        for (bad, says) in [
            ("--event block:5:0.3", "--event block:5:0.3: an event is KIND"),
            ("--event wall:5:0.3:0.1", "no event"),
            ("--enveloping tandem-cam:0.1:0.5:2:0.2", "cam_spacing = 0.2 m is not below twice cam_a"),
            ("--enveloping tandem-cam:nan:0.5:2:0.2", "cam_a = NaN"),
            ("--enveloping round", "none or tandem-cam"),
        ] {
            let error = parse(&args(bad)).unwrap_err().to_string();
            assert!(error.contains(says), "{bad}: {error}");
        }
    }

    #[test]
    fn set_takes_any_parameter_in_order() {
        let options = parse(&args("--set Mc=5000 --set=Kc=2.6e5 --set integrator=rk4 --set integrator=1 --set Mc=nan"))
            .unwrap()
            .unwrap();
        let set = |name, value| Setting { name, value };
        assert_eq!(
            options.settings[..4],
            [
                set("Mc", Value::Real(5000.0)),
                set("Kc", Value::Real(2.6e5)),
                set("integrator", Value::Integer(2)),
                set("integrator", Value::Integer(1)),
            ]
        );
        // Not a number, but a Real: the FMU refuses it with its own message.
        assert!(matches!(options.settings[4].value, Value::Real(x) if x.is_nan()));
    }

    #[test]
    fn set_refuses_what_is_no_parameter() {
        for (bad, says) in [
            ("Mc", "NAME=VALUE"),
            ("Bogus=1", "no parameter \"Bogus\"; its parameters: RF, P10"),
            ("mc=1", "no parameter"),
            ("Mc=heavy", "\"heavy\""),
            ("P10_static=1", "calculated"),
            ("q1=0.1", "no parameter"),
            ("floor_acc_z=1", "no parameter"),
            ("rearSuspension=leaf", "--suspension"),
            ("integrator=euler", "none of its items (exact = 1, rk4 = 2, adaptive = 3)"),
        ] {
            let error = parse(&args(&format!("--set {bad}"))).unwrap_err().to_string();
            assert!(error.starts_with(&format!("--set {bad}: ")) && error.contains(says), "{bad}: {error}");
        }
    }

    #[test]
    fn columns_are_outputs_or_locals_named_once() {
        for (bad, says) in [
            ("floor_acc_z,Mc", "no output or local \"Mc\"; they are: floor_acc_z"),
            ("q1", "no output or local"),
            ("floor_acc_z,floor_acc_z", "named twice"),
            ("", "no output or local \"\""),
        ] {
            let error = parse(&["--columns".to_owned(), bad.to_owned()]).unwrap_err().to_string();
            assert!(error.contains(says), "{bad}: {error}");
        }
    }

    #[test]
    fn any_spectrum_option_turns_the_spectra_on() {
        assert!(parse(&[]).unwrap().unwrap().psd.is_none());
        let psd = parse(&args("--psd")).unwrap().unwrap().psd.unwrap();
        assert_eq!((psd.band, psd.segment, psd.profile.name.as_str()), ((1.0, 100.0), 10.0, DEFAULT_PROFILE));
        let psd = parse(&args("--band 0.5:80 --segment 4")).unwrap().unwrap().psd.unwrap();
        assert_eq!((psd.band, psd.segment), ((0.5, 80.0), 4.0));
        let psd = parse(&args("--psd --stop-time 5")).unwrap().unwrap().psd.unwrap();
        assert_eq!(psd.segment, 4.0);
        let psd = parse(&args("--profile mil-std-810-514-truck-vertical")).unwrap().unwrap().psd.unwrap();
        assert_eq!(psd.profile.stated_grms, Some(1.04));
        let file = std::env::temp_dir().join(format!("xtask-simulate-profile-{}.csv", std::process::id()));
        std::fs::write(&file, "frequency_Hz,g2_per_Hz\n1,0.01\n100,0.01\n").unwrap();
        let psd = parse(&["--profile".to_owned(), file.display().to_string()]).unwrap().unwrap().psd.unwrap();
        std::fs::remove_file(&file).unwrap();
        assert_eq!(psd.profile.points, [(1.0, 0.01), (100.0, 0.01)]);
    }

    #[test]
    fn bad_spectrum_options_say_why() {
        for (bad, says) in [
            ("--band 100", "LO:HI"),
            ("--band 10:5", "0 < LO < HI"),
            ("--band 0:5", "0 < LO < HI"),
            ("--band 1:x", "\"x\""),
            ("--band 1:250", "above the Nyquist frequency of --step 0.0025 (200 Hz)"),
            ("--step 0.01 --band 1:60", "(50 Hz)"),
            ("--segment 0.01", "from 8 steps to the 59 s analysed"),
            ("--segment 60", "from 8 steps"),
            ("--profile astm-d4169-truck-9", "neither a built-in profile (astm-d4169-truck-1, "),
        ] {
            let error = parse(&args(bad)).unwrap_err().to_string();
            assert!(error.contains(says), "{bad}: {error}");
        }
        assert!(usage().contains("mil-std-810-514-truck-vertical   10-500 Hz, 1.04 Grms\n      MIL-STD-810G"));
    }

    #[test]
    fn bad_options_are_refused() {
        assert!(parse(&args("--help")).unwrap().is_none());
        for bad in [
            "--speed",
            "--speed fast",
            "--bogus 1",
            "--suspension coil",
            "--step 0",
            "--stop-time 0.5",
            "--decimate 0",
            "--coherence 1.5",
            "--coherence anisotropic",
            "--decimate -1",
        ] {
            assert!(parse(&args(bad)).is_err(), "{bad} accepted");
        }
        let options = parse(&args("--stop-time 10.001")).unwrap().unwrap();
        assert!(options.steps().is_err());
    }
}
