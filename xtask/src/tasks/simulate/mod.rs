//! `cargo xtask simulate`: the paper's comparison of air and leaf rear suspension on an ISO 8608
//! road, run on the packed FMU through its C ABI exactly as an importer would run it, with any
//! parameter set from the command line (the FMU checks it) and the figures vibration and
//! packaging engineers read. `options` is the command line, `trace` the record and its CSV,
//! `report` the printed tables (RMS, ISO 2631-1 comfort), `psd` the spectra against a test
//! profile. `--spectral` finds the same figures without time stepping, by the spectral engine
//! (`xtask::engine::spectral`). The last line says where the wall time went.

mod options;
mod psd;
mod report;
mod trace;

use std::fs;
use std::time::Instant;

use crate::archive::{Standard, VEHICLE_CARGO};
use crate::cosim::Fmu;
use crate::engine::{Analysis, Case, Engine, Inputs, Outcome, RoadCase, Value};
use crate::model::Suspension;
use crate::tasks;
use crate::Result;
use options::{Options, RMS_FROM};
use report::Figures;
use trace::Trace;

/// Where the wall time went, s.
#[derive(Default)]
struct Clock {
    build: f64,
    start: f64,
    runs: f64,
    write: f64,
}

pub fn run(args: &[String]) -> Result<()> {
    let Some(options) = options::parse(args)? else {
        println!("{}", options::usage());
        return Ok(());
    };
    fs::create_dir_all(&options.out)?;
    let mut clock = Clock::default();
    let began = Instant::now();
    let fmu = match &options.fmu {
        Some(fmu) => fmu.clone(),
        None => {
            // Only what this task runs: no win64 cross build (minutes), no RoadProfile, no SSP;
            // packed beside the CSV files, so that target/fmu/ keeps the full archive of
            // `cargo xtask fmu`.
            eprintln!("xtask simulate: building {} (release, linux64)", VEHICLE_CARGO.package);
            tasks::fmu::build_libraries(&[VEHICLE_CARGO])?;
            tasks::fmu::pack_built(&VEHICLE_CARGO, Standard::Fmi2, &[], &options.out.join("VehicleCargo.fmu"))?
        }
    };
    clock.build = began.elapsed().as_secs_f64();
    eprintln!("xtask simulate: unpacking and loading the binary of {}", fmu.display());
    let fmu = Fmu::load_packed_at(&fmu, VEHICLE_CARGO.model_identifier, &options.out)?;
    let mut engine = Engine::new(&fmu);
    clock.start = began.elapsed().as_secs_f64() - clock.build;
    if options.spectral {
        spectral(&mut engine, &options, &mut clock)?;
    } else {
        time_domain(&mut engine, &options, &mut clock)?;
    }
    let total = clock.build + clock.start + clock.runs + clock.write;
    eprintln!(
        "xtask simulate: wall time {total:.2} s: build {:.2} s, start {:.2} s, runs {:.2} s, write and report {:.2} s",
        clock.build, clock.start, clock.runs, clock.write
    );
    Ok(())
}

fn time_domain(engine: &mut Engine, options: &Options, clock: &mut Clock) -> Result<()> {
    let mut traces = Vec::new();
    for &suspension in &options.suspensions {
        eprintln!(
            "xtask simulate: running {} ({} s of class {} road at {} m/s)",
            suspension.name(),
            options.stop_time,
            options.road.class,
            options.road.speed
        );
        let ran = Instant::now();
        let trace = simulate(engine, suspension, options)?;
        clock.runs += ran.elapsed().as_secs_f64();
        let written = Instant::now();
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
        clock.write += written.elapsed().as_secs_f64();
    }
    let reported = Instant::now();
    let figures: Vec<Figures> = traces.iter().map(Figures::of_trace).collect();
    let heading = format!("over t >= {RMS_FROM} s");
    print!("{}{}{}", report::case(options), report::rms_table(&figures, &heading), report::comfort(&figures));
    print!("{}", report::out_of_range(&traces));
    if let Some(psd) = &options.psd {
        psd::run(options, psd, &traces)?;
    }
    clock.write += reported.elapsed().as_secs_f64();
    Ok(())
}

/// The same figures by the spectral engine: the stationary response's RMS, comfort (awz, the
/// expected VDV over the stop time after RMS_FROM) and, with --psd, its exact PSDs; no trace.
fn spectral(engine: &mut Engine, options: &Options, clock: &mut Clock) -> Result<()> {
    let ran = Instant::now();
    let mut outcomes: Vec<(Suspension, Outcome)> = Vec::new();
    for &suspension in &options.suspensions {
        let mut case = case(suspension, options)?;
        case.spectral = true;
        case.skip = (RMS_FROM / options.step).round() as usize;
        let all: Vec<usize> = (0..options.columns.len()).collect();
        let seat = options.columns.iter().position(|&c| c == report::WEIGHTED_SEAT);
        case.analysis =
            Analysis { psd: all, keep_psd: true, comfort: seat.into_iter().collect(), ..Analysis::default() };
        let outcome = engine.run(&case).map_err(|e| refusal(&e.to_string(), options))?;
        println!("{}: spectral, {:.3} s in the engine", suspension.name(), outcome.seconds);
        outcomes.push((suspension, outcome));
    }
    clock.runs = ran.elapsed().as_secs_f64();
    let reported = Instant::now();
    let seconds = options.stop_time - RMS_FROM;
    let figures: Vec<Figures> = outcomes
        .iter()
        .map(|(suspension, outcome)| Figures {
            suspension: *suspension,
            names: options.columns.clone(),
            rms: outcome.metrics.iter().map(|m| m.rms).collect(),
            comfort: outcome.metrics.iter().find_map(|m| m.comfort),
            seconds,
        })
        .collect();
    let heading = "of the stationary response (spectral: the linearization's transfer functions under the road's PSD)";
    print!("{}{}{}", report::case(options), report::rms_table(&figures, heading), report::comfort(&figures));
    if let Some(psd) = &options.psd {
        let top = outcomes[0].1.metrics[0].spectrum.as_ref().and_then(|s| s.frequency_hz.last().copied());
        let spectra = outcomes
            .into_iter()
            .map(|(suspension, outcome)| {
                let named = options.columns.iter().zip(outcome.metrics).filter_map(|(&n, m)| Some((n, m.spectrum?)));
                (suspension, named.collect())
            })
            .collect();
        psd::run_exact(options, psd, spectra, top.unwrap_or(f64::NAN))?;
    }
    clock.write = reported.elapsed().as_secs_f64();
    Ok(())
}

/// The case of one suspension: the road, the settings as start values the FMU checks.
fn case(suspension: Suspension, options: &Options) -> Result<Case> {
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
    Ok(case)
}

/// One run by the native run engine (`xtask::engine`, as the sweeps and the paper study run):
/// the FMU's own L1 + L2 set the road's delay, the settings are start values the FMU checks
/// (its warnings, e.g. about P10, are printed by the host), the chosen columns are recorded at
/// t_0 … t_n.
fn simulate(engine: &mut Engine, suspension: Suspension, options: &Options) -> Result<Trace> {
    let mut case = case(suspension, options)?;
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
