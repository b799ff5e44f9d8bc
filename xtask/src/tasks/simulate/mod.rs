//! `cargo xtask simulate`: the paper's comparison of air and leaf rear suspension on an ISO 8608
//! road, run on the packed FMU through its C ABI exactly as an importer would run it, with any
//! parameter set from the command line (the FMU checks it) and the figures vibration and
//! packaging engineers read. `options` is the command line, `trace` the record and its CSV,
//! `report` the printed tables (RMS, ISO 2631-1 comfort), `psd` the spectra against a test
//! profile.

mod options;
mod psd;
mod report;
mod trace;

use std::fs;

use crate::archive::{Standard, VEHICLE_CARGO};
use crate::cosim::Fmu;
use crate::engine::{Case, Engine, Inputs, RoadCase, Value};
use crate::model::Suspension;
use crate::tasks;
use crate::Result;
use options::Options;
use trace::Trace;

pub fn run(args: &[String]) -> Result<()> {
    let Some(options) = options::parse(args)? else {
        println!("{}", options::usage());
        return Ok(());
    };
    fs::create_dir_all(&options.out)?;
    let fmu = match &options.fmu {
        Some(fmu) => fmu.clone(),
        None => {
            // Only what this task runs: no win64 cross build (minutes), no RoadProfile, no SSP;
            // packed beside the CSV files, so that target/fmu/ keeps the full archive of
            // `cargo xtask fmu`.
            eprintln!("xtask simulate: building {} (release, linux64)", VEHICLE_CARGO.package);
            tasks::fmu::build_libraries(&[VEHICLE_CARGO])?;
            tasks::fmu::pack_built(&VEHICLE_CARGO, Standard::Fmi2, None, &options.out.join("VehicleCargo.fmu"))?
        }
    };
    eprintln!("xtask simulate: unpacking and loading the binary of {}", fmu.display());
    let fmu = Fmu::load_packed_at(&fmu, VEHICLE_CARGO.model_identifier, &options.out)?;
    let mut engine = Engine::new(&fmu);
    let mut traces = Vec::new();
    for &suspension in &options.suspensions {
        eprintln!(
            "xtask simulate: running {} ({} s of class {} road at {} m/s)",
            suspension.name(),
            options.stop_time,
            options.road.class,
            options.road.speed
        );
        let trace = simulate(&mut engine, suspension, &options)?;
        let csv = options.out.join(format!("{}.csv", suspension.name()));
        eprintln!("xtask simulate: writing {}", csv.display());
        trace.write_csv(&csv, options.decimate)?;
        println!(
            "{}: {} steps, {:.3} s in the FMU, {}",
            suspension.name(),
            trace.points() - 1,
            trace.fmu_seconds,
            csv.display()
        );
        traces.push(trace);
    }
    print!("{}{}{}", report::case(&options), report::rms_table(&traces), report::comfort(&traces));
    print!("{}", report::out_of_range(&traces));
    match &options.psd {
        Some(psd) => psd::run(&options, psd, &traces),
        None => Ok(()),
    }
}

/// One run by the native run engine (`xtask::engine`, as the sweeps and the paper study run):
/// the FMU's own L1 + L2 set the road's delay, the settings are start values the FMU checks
/// (its warnings, e.g. about P10, are printed by the host), the chosen columns are recorded at
/// t_0 … t_n.
fn simulate(engine: &mut Engine, suspension: Suspension, options: &Options) -> Result<Trace> {
    let steps = options.steps()?;
    let spec = options.road;
    let road = RoadCase {
        class: spec.class,
        seed: spec.seed,
        speed: spec.speed,
        coherence: spec.coherence,
        wheelbase: None,
        surface: options.surface.clone(),
    };
    let mut case = Case::new(suspension.name(), options.step, steps, &options.columns, Inputs::Road(road));
    case.starts.push((Suspension::VARIABLE.into(), Value::Integer(suspension.value())));
    case.starts.extend(options.settings.iter().map(|setting| (setting.name.into(), setting.value)));
    case.keep_series = true;
    let outcome = engine.run(&case).map_err(|e| refusal(&e.to_string(), options))?;
    let mut trace = Trace::new(suspension, options.step, &options.columns);
    for (k, q) in outcome.inputs.iter().enumerate() {
        let recorded: Vec<f64> = (0..options.columns.len())
            .map(|o| if k == 0 { outcome.initial[o] } else { outcome.columns[o][k - 1] })
            .collect();
        trace.push(k as f64 * options.step, q, &recorded);
    }
    trace.fmu_seconds = outcome.seconds;
    trace.out_of_range = outcome.out_of_range;
    Ok(trace)
}

/// The engine's error, led by the `--set` it comes from when the FMU refused a setting (the
/// engine names the start value it was setting), else by every setting.
fn refusal(error: &str, options: &Options) -> String {
    let refused = options.settings.iter().find(|s| error.contains(&format!("setting {} = ", s.name)));
    match refused {
        Some(setting) => format!("--set {setting}: {error}"),
        None if options.settings.is_empty() => error.to_string(),
        None => {
            let all: Vec<String> = options.settings.iter().map(ToString::to_string).collect();
            format!("{error} (settings: {})", all.join(", "))
        }
    }
}
