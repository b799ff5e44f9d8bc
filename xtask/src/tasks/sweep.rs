//! `cargo xtask sweep CONFIG`: a parameter sweep of the packed FMU, on this machine or on Dask.
//!
//! Sets up the harness venv (the one `cargo xtask test` uses: fmu-tests/requirements.txt, with
//! dask[distributed], pandas and pyarrow), builds and packs only what the sweep runs (`Needs`:
//! one linux64 FMU, or every archive for an SSP system; cargo rebuilds only what changed), then
//! runs `python -m studies.sweep CONFIG ...`, which checks the config against the FMU's
//! modelDescription, runs it (see its `--help`) and writes target/sweeps/<name>/results.parquet.
//! The build's wall time is handed on, so that the sweep's summary says where all of it went.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use crate::archive::{FmuCrate, Standard, FMUS};
use crate::tasks;
use crate::{paths, python, Result};

const USAGE: &str = "\
usage: cargo xtask sweep CONFIG [--scheduler tcp://HOST:PORT] [--resume] [--workers N] [--serial] [--check]
                          [--no-progress] [--fmpy] [--floor]

Runs the parameter sweep of the TOML file CONFIG (e.g. sweeps/paper-fig9.toml; the format is
described in docs/sweeps.md) through the packed FMU, each run in the native run engine (the
release xtask, built by this task, `xtask engine serve`), and writes
target/sweeps/<name>/results.parquet (one row per run) and summary.csv (mean and std over the
road seeds). Without --scheduler it starts one engine per core on this machine, no Dask.

Only what the sweep runs is built: for `fmu = \"VehicleCargo\"` (or RoadProfile, ValveController,
or no `fmu`) that FMU's linux64 library, packed into target/sweeps/fmu/ (target/fmu/, where
`cargo xtask fmu` packs every FMU with its win64 DLL, is left alone); for a path to a .fmu
nothing; for an SSP `system` every archive and SSP, as `cargo xtask fmu` packs them.

options:
  --scheduler ADDR  submit to the existing Dask scheduler at ADDR (`dask scheduler` and
                    `dask worker ADDR` on the machines; the sweep ships its code and the FMU
                    to the workers, which need the packages of fmu-tests/requirements.txt)
  --resume          keep the results of an earlier (interrupted) sweep of CONFIG and run only
                    the runs without one; without it the sweep starts afresh
  --workers N       engines at once on this machine (default: every core); with --scheduler,
                    how many workers to wait for before submitting (default 1)
  --serial          every run on one engine, one after the other
  --check           check CONFIG and count its runs; run nothing
  --no-progress     no progress bar
  --fmpy            step the FMU from Python through fmpy instead of the native run engine (the
                    cross-check: same road, same rows; slower, and without the engine-only
                    metrics grms, band_rms, psd, awz, vdv)
  --floor           after the runs, measure the native floor in this same run (one engine
                    stepping alone, then one per worker at once) and print the sweep against it";

/// The command line, checked before anything is built.
#[derive(Debug, PartialEq)]
struct Args {
    config: PathBuf,
    /// Passed on to `python -m studies.sweep` as they are.
    forward: Vec<String>,
}

fn parse(args: &[String]) -> std::result::Result<Option<Args>, String> {
    let mut config = None;
    let mut forward = Vec::new();
    let mut iter = args.iter();
    while let Some(arg) = iter.next() {
        match arg.as_str() {
            "--help" | "-h" => return Ok(None),
            "--resume" | "--serial" | "--check" | "--no-progress" | "--fmpy" | "--floor" => forward.push(arg.clone()),
            "--scheduler" | "--workers" => {
                let value = iter.next().ok_or_else(|| format!("{arg} needs a value"))?;
                if arg == "--workers" && !value.parse::<u32>().is_ok_and(|n| n >= 1) {
                    return Err(format!("--workers {value}: give a whole number of at least 1"));
                }
                forward.extend([arg.clone(), value.clone()]);
            }
            flag if flag.starts_with('-') => return Err(format!("unknown option {flag}")),
            path if config.is_none() => config = Some(PathBuf::from(path)),
            extra => return Err(format!("one CONFIG only, not also {extra:?}")),
        }
    }
    let config = config.ok_or("no CONFIG given")?;
    Ok(Some(Args { config, forward }))
}

pub fn run(args: &[String]) -> Result<()> {
    let args = match parse(args) {
        Ok(Some(args)) => args,
        Ok(None) => {
            println!("{USAGE}");
            return Ok(());
        }
        Err(error) => return Err(format!("{error}\n\n{USAGE}").into()),
    };
    // Relative to where `cargo xtask` was started (python runs in the workspace root).
    let config = std::path::absolute(&args.config)?;
    if !config.is_file() {
        return Err(format!("{}: no such config file", config.display()).into());
    }
    let interpreter = python::environment()?;
    let began = Instant::now();
    let needs = Needs::of(&fs::read_to_string(&config)?);
    let fmu = match needs {
        Needs::Nothing => None,
        Needs::Linux64(fmu) => {
            tasks::fmu::build_libraries(&[fmu])?;
            let packed = paths::target_dir().join("sweeps").join("fmu").join(format!("{}.fmu", fmu.model_identifier));
            Some(tasks::fmu::pack_built(&fmu, Standard::Fmi2, &[], &packed)?)
        }
        Needs::Everything => {
            tasks::fmu::build()?;
            None
        }
    };
    let engine = tasks::engine::build()?;
    let built = began.elapsed().as_secs_f64();
    let mut sweep = python::module(&interpreter, "studies.sweep");
    sweep.arg(&config).arg("--target-dir").arg(paths::target_dir()).args(&args.forward);
    if let Some(fmu) = &fmu {
        sweep.arg("--fmu").arg(fmu).env("VEHICLECARGO_FMU", fmu);
    }
    let launched = SystemTime::now().duration_since(UNIX_EPOCH)?.as_secs_f64();
    sweep.arg("--build-seconds").arg(built.to_string()).arg("--launched").arg(launched.to_string());
    let status = python::status(sweep.env(python::ENGINE_ENV, &engine))?;
    match status.code() {
        Some(0) => Ok(()),
        Some(2) => Err("the sweep config was refused (see above); nothing was run".into()),
        Some(130) => Err("the sweep was interrupted; `--resume` continues it".into()),
        _ => Err(format!("python -m studies.sweep failed ({status})").into()),
    }
}

/// What a config needs built, from its top-level `fmu` or `system` (the keys before its first
/// table; a value that is not a plain string, or a name that is none of the workspace's FMUs,
/// is left to the sweep's own check, with every archive built).
#[derive(Debug, PartialEq)]
enum Needs {
    /// A path to a .fmu: it runs as it is.
    Nothing,
    /// One of the workspace's FMUs by name (VehicleCargo without `fmu`): its linux64 library.
    Linux64(FmuCrate),
    /// An SSP system: its FMUs and the SSPs as `cargo xtask fmu` packs them.
    Everything,
}

impl Needs {
    fn of(config: &str) -> Needs {
        let top = config.lines().map(|line| line.trim()).take_while(|line| !line.starts_with('['));
        let mut fmu = None;
        for line in top {
            let Some((key, value)) = line.split_once('=') else { continue };
            let value = value.trim();
            let quoted = value.strip_prefix('"').and_then(|v| v.split_once('"')).map(|(v, _)| v);
            match (key.trim(), quoted) {
                ("system", _) | ("fmu", None) => return Needs::Everything,
                ("fmu", Some(name)) => fmu = Some(name.to_owned()),
                _ => {}
            }
        }
        let Some(name) = fmu else { return Needs::Linux64(crate::archive::VEHICLE_CARGO) };
        if name.ends_with(".fmu") || Path::new(&name).components().count() > 1 {
            return Needs::Nothing;
        }
        FMUS.into_iter().find(|fmu| fmu.model_identifier == name).map_or(Needs::Everything, Needs::Linux64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(args: &[&str]) -> Vec<String> {
        args.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn config_and_options_are_parsed_and_forwarded() {
        let parsed = parse(&strings(&[
            "sweeps/a.toml",
            "--scheduler",
            "tcp://127.0.0.1:8786",
            "--resume",
            "--workers",
            "4",
            "--fmpy",
        ]))
        .unwrap()
        .unwrap();
        assert_eq!(parsed.config, PathBuf::from("sweeps/a.toml"));
        let forwarded = ["--scheduler", "tcp://127.0.0.1:8786", "--resume", "--workers", "4", "--fmpy"];
        assert_eq!(parsed.forward, strings(&forwarded));
        assert_eq!(parse(&strings(&["--help"])).unwrap(), None);
    }

    #[test]
    fn bad_command_lines_are_refused_before_building() {
        assert!(parse(&[]).unwrap_err().contains("no CONFIG"));
        assert!(parse(&strings(&["a.toml", "--workers", "0"])).unwrap_err().contains("--workers"));
        assert!(parse(&strings(&["a.toml", "--workers"])).unwrap_err().contains("needs a value"));
        assert!(parse(&strings(&["a.toml", "--fast"])).unwrap_err().contains("unknown option"));
        assert!(parse(&strings(&["a.toml", "b.toml"])).unwrap_err().contains("one CONFIG"));
    }

    #[test]
    fn a_sweep_builds_only_the_fmu_it_names() {
        use crate::archive::{ROAD_PROFILE, VEHICLE_CARGO};
        let vehicle = "name = \"a\"\nfmu = \"VehicleCargo\"   # the packed one\n[road]\nsystem = \"x\"\n";
        assert_eq!(Needs::of(vehicle), Needs::Linux64(VEHICLE_CARGO));
        assert_eq!(Needs::of("name = \"a\"\n[road]\nclass = \"B\"\n"), Needs::Linux64(VEHICLE_CARGO));
        assert_eq!(Needs::of("fmu = \"RoadProfile\"\n"), Needs::Linux64(ROAD_PROFILE));
        assert_eq!(Needs::of("fmu = \"../my/Truck.fmu\"\n"), Needs::Nothing);
        assert_eq!(Needs::of("fmu = \"Truck.fmu\"\n"), Needs::Nothing);
        assert_eq!(Needs::of("system = \"road_truck\"\n"), Needs::Everything);
        assert_eq!(Needs::of("fmu = \"Nowhere\"\n"), Needs::Everything);
    }
}
