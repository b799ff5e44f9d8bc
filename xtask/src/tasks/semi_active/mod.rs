//! `cargo xtask semi-active`: the semi-active study. Every ValveController strategy against
//! passive open, passive closed and the leaf suspension, on ISO 8608 class B and C roads at 10,
//! 20 and 30 m/s, through the packed FMUs' C ABI with the master of `xtask::cosim` (the SSP
//! masters' exchange, the Rust road). Writes docs/semi_active.md (`report`) and, with the harness
//! venv's matplotlib, docs/figures/semi_active_*.png (xtask/plots/semi_active.py, from the CSV
//! files this task leaves in target/semi_active/).

mod metrics;
mod report;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::archive::{FmuCrate, Standard, VALVE_CONTROLLER, VEHICLE_CARGO};
use crate::cosim::{self, Clock, Fmu, RoadSource, Run, Start, Trace, Value, SENSORS};
use crate::{paths, python, tasks, units, Result};
use metrics::{Metrics, Pool, ACCELERATIONS, MARGINS, TRAVEL};
use road::RoadClass;

const USAGE: &str = "\
usage: cargo xtask semi-active [options]

Builds VehicleCargo and ValveController (release, linux64) and packs their FMUs (linux64 only:
`cargo xtask fmu` packs the win64 DLLs and the SSPs), then runs the closed loop of
target/ssp/semi_active.ssp natively (the road crate, both FMUs through their C ABI, exchanged as
fmpy and libcosim do) for every strategy against passive open, passive closed and leaf springs,
on class B and C roads at 10, 20 and 30 m/s, and writes docs/semi_active.md and
docs/figures/semi_active_*.png (the figures need the harness venv, made when missing).

options:
  --stop-time S   simulated seconds per run (default 120)
  --step H        communication step in s (default 0.0025)
  --seeds LIST    comma-separated road seeds, pooled per case (default 1,2,3,4,5)
  --docs DIR      where semi_active.md and figures/ go (default docs/)
  --no-figures    tables only
  --trace FILE    instead of the study: one run of target/ssp/semi_active.ssp's case (class B,
                  20 m/s, seed 1, skyhook) with the FMUs as packed (nothing is built), its
                  time series to FILE as CSV: time, the recorded signals and (since
                  2026-12-24) the road q1..q4 the truck holds from each point
                  (fmu-tests/test_semi_active.py compares it with libcosim running the SSP)";

/// The road classes and speeds (m/s) of the study.
const CLASSES: [&str; 2] = ["B", "C"];
const SPEEDS: [f64; 3] = [10.0, 20.0, 30.0];

/// The time series the figure shows: class C at 20 m/s, the first seed, this window (s).
const TRACE_ROAD: (&str, f64) = ("C", 20.0);
const TRACE_WINDOW: (f64, f64) = (20.0, 21.5);

/// A case: an air suspension with one of ValveController's strategies, or the leaf springs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// The strategy's name and its value of the enumeration ValveStrategy.
    Air(&'static str, i32),
    Leaf,
}

/// Every case, in the tables' order: the passive references first, the leaf baseline last.
pub const CASES: [Case; 6] = [
    Case::Air("passive open", 1),
    Case::Air("passive closed", 2),
    Case::Air("skyhook", 3),
    Case::Air("state-switched", 4),
    Case::Air("frequency-selective", 5),
    Case::Leaf,
];

impl Case {
    pub fn name(self) -> &'static str {
        match self {
            Case::Air(name, _) => name,
            Case::Leaf => "leaf",
        }
    }

    /// The truck and the controller as the case sets them up (everything else at the FMUs'
    /// defaults: the paper's truck, ValveController's dead bands, dwell and crossover). The leaf
    /// truck keeps the controller in the loop, passive open: its valves do nothing.
    fn run(self, class: RoadClass, speed: f64, seed: u64, options: &Options) -> Run {
        let (truck, strategy) = match self {
            Case::Air(_, strategy) => (vec![], strategy),
            Case::Leaf => (vec![("rearSuspension".into(), Value::Integer(2))], 1),
        };
        Run {
            road: RoadSource::Iso { class, speed, seed },
            truck,
            controller: Some(vec![("strategy".into(), Value::Integer(strategy))]),
            start: Start::Libcosim,
            clock: Clock::Multiples,
            step: options.step,
            steps: options.steps,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Options {
    stop_time: f64,
    step: f64,
    steps: usize,
    seeds: Vec<u64>,
    docs: PathBuf,
    figures: bool,
    trace: Option<PathBuf>,
}

fn parse(args: &[String]) -> Result<Option<Options>> {
    let (mut stop_time, mut step, mut seeds) = (120.0, 0.0025, vec![1, 2, 3, 4, 5]);
    let (mut docs, mut figures, mut trace) = (paths::workspace_root().join("docs"), true, None);
    let mut args = args.iter();
    while let Some(arg) = args.next() {
        let mut value = || args.next().ok_or_else(|| format!("{arg} needs a value\n\n{USAGE}"));
        let number = |text: &String| text.parse::<f64>().map_err(|e| format!("{arg} {text}: {e}"));
        match arg.as_str() {
            "--help" | "-h" => return Ok(None),
            "--stop-time" => stop_time = number(value()?)?,
            "--step" => step = number(value()?)?,
            "--seeds" => {
                let text = value()?;
                seeds = text.split(',').map(|s| s.trim().parse()).collect::<std::result::Result<_, _>>()?;
            }
            "--docs" => docs = PathBuf::from(value()?),
            "--no-figures" => figures = false,
            "--trace" => trace = Some(PathBuf::from(value()?)),
            other => return Err(format!("unknown option {other}\n\n{USAGE}").into()),
        }
    }
    if !(step.is_finite() && step > 0.0) {
        return Err("--step must be positive".into());
    }
    if !(stop_time.is_finite() && stop_time > metrics::FROM + step) {
        return Err(format!("--stop-time must exceed {} s (the metrics skip the first second)", metrics::FROM).into());
    }
    let steps = (stop_time / step).round() as usize;
    if (steps as f64 * step - stop_time).abs() > 1e-9 * stop_time {
        return Err(format!("--stop-time {stop_time} is no multiple of --step {step}").into());
    }
    if seeds.is_empty() {
        return Err("--seeds needs at least one seed".into());
    }
    Ok(Some(Options { stop_time, step, steps, seeds, docs, figures, trace }))
}

/// One road and speed: the metrics of every case, in `CASES`' order.
pub struct Cell {
    pub class: &'static str,
    pub speed: f64,
    pub metrics: Vec<Metrics>,
}

/// Everything the report needs.
pub struct Study {
    pub cells: Vec<Cell>,
    pub stop_time: f64,
    pub step: f64,
    pub seeds: Vec<u64>,
    pub runs: usize,
    pub seconds: f64,
}

/// What a run records: the metrics' signals and the sensors the figure shows.
fn recorded() -> Vec<&'static str> {
    let mut names: Vec<&str> = ACCELERATIONS.iter().chain(&TRAVEL).chain(&MARGINS).copied().collect();
    for sensor in SENSORS {
        if !names.contains(&sensor) {
            names.push(sensor);
        }
    }
    names
}

pub fn run(args: &[String]) -> Result<()> {
    let Some(options) = parse(args)? else {
        println!("{USAGE}");
        return Ok(());
    };
    if let Some(path) = &options.trace {
        return ssp_case(&options, path);
    }
    // Packed into the study's own folder, so that target/fmu/ keeps the full archives of
    // `cargo xtask fmu`.
    eprintln!("xtask semi-active: building and packing VehicleCargo and ValveController (release, linux64 only)");
    tasks::fmu::build_libraries(&[VEHICLE_CARGO, VALVE_CONTROLLER])?;
    let out = paths::target_dir().join("semi_active");
    let pack_and_load = |fmu: &FmuCrate| -> Result<Fmu> {
        let path = out.join(format!("{}.fmu", fmu.model_identifier));
        tasks::fmu::pack_built(fmu, Standard::Fmi2, &[], &path)?;
        Fmu::load_packed_at(&path, fmu.model_identifier, &out)
    };
    let (truck, controller) = (pack_and_load(&VEHICLE_CARGO)?, pack_and_load(&VALVE_CONTROLLER)?);
    let started = Instant::now();
    let record = recorded();
    let (mut cells, mut traces, mut runs) = (Vec::new(), Vec::new(), 0);
    for class in CLASSES {
        for speed in SPEEDS {
            let mut metrics = Vec::new();
            for case in CASES {
                let mut pool = Pool::default();
                for &seed in &options.seeds {
                    let run = case.run(class.parse()?, speed, seed, &options);
                    let trace = cosim::simulate(&truck, None, Some(&controller), &run, &record)?;
                    runs += 1;
                    pool.add(&trace);
                    if (class, speed) == TRACE_ROAD && seed == options.seeds[0] {
                        traces.push((case, trace));
                    }
                }
                metrics.push(pool.metrics());
            }
            eprintln!("xtask semi-active: class {class}, {speed} m/s done ({:.1} s)", started.elapsed().as_secs_f64());
            cells.push(Cell { class, speed, metrics });
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    let study =
        Study { cells, stop_time: options.stop_time, step: options.step, seeds: options.seeds.clone(), runs, seconds };
    fs::create_dir_all(&out)?;
    let (summary, series) = (out.join("summary.csv"), out.join("trace.csv"));
    fs::write(&summary, report::summary_csv(&study))?;
    fs::write(&series, trace_csv(&traces))?;
    let markdown = options.docs.join("semi_active.md");
    fs::create_dir_all(&options.docs)?;
    fs::write(&markdown, report::document(&study, options.figures))?;
    print!("{}", report::headline(&study));
    println!("xtask semi-active: {runs} runs in {seconds:.1} s; wrote {}", markdown.display());
    if options.figures {
        figures(&summary, &series, &options.docs.join("figures"))?;
    }
    Ok(())
}

/// `--trace`: the SSP's case (its parameter sets: the paper's road and truck, skyhook) with the
/// packed FMUs, every recorded signal and the valves at t_0 … t_n.
fn ssp_case(options: &Options, path: &Path) -> Result<()> {
    let dir = paths::target_dir().join("semi_active").join("trace");
    let truck = Fmu::load_packed(&VEHICLE_CARGO, &dir)?;
    let controller = Fmu::load_packed(&VALVE_CONTROLLER, &dir)?;
    let run = CASES[2].run("B".parse()?, 20.0, 1, options);
    let trace = cosim::simulate(&truck, None, Some(&controller), &run, &recorded())?;
    fs::write(path, trace.csv())?;
    println!("xtask semi-active: {} steps of the SSP's case written to {}", options.steps, path.display());
    Ok(())
}

/// The figure's window of each case's trace: time, then per case its valve_rl, the rear-left
/// sensors and the upper layer's acceleration.
fn trace_csv(traces: &[(Case, Trace)]) -> String {
    const SHOWN: [&str; 4] = ["valve_rl", "h_rl_vel", "body_rl_z_vel", "cargo2_acc_z"];
    let (mut text, mut units) = (String::from("time"), String::from("s"));
    for (case, _) in traces {
        for name in SHOWN {
            text += &format!(",{}:{name}", case.name());
            units += &format!(",{}", units::of(name).unwrap_or(""));
        }
    }
    text += &format!("\n{units}\n");
    let Some((_, first)) = traces.first() else { return text };
    for (k, &t) in first.times().iter().enumerate() {
        if !(TRACE_WINDOW.0..=TRACE_WINDOW.1).contains(&t) {
            continue;
        }
        text += &format!("{t}");
        for (_, trace) in traces {
            for name in SHOWN {
                text += &format!(",{}", trace.column(name)[k]);
            }
        }
        text.push('\n');
    }
    text
}

/// xtask/plots/semi_active.py in the harness venv: docs/figures/semi_active_*.png.
fn figures(summary: &Path, series: &Path, dir: &Path) -> Result<()> {
    let python = python::environment()?;
    let script = paths::workspace_root().join("xtask").join("plots").join("semi_active.py");
    let status = python::status(Command::new(python).arg(script).arg(summary).arg(series).arg(dir))?;
    if !status.success() {
        return Err(format!("xtask/plots/semi_active.py failed ({status})").into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tasks::args;

    #[test]
    fn defaults_are_two_minutes_per_run_on_five_roads() {
        let options = parse(&[]).unwrap().unwrap();
        assert_eq!((options.stop_time, options.step, options.steps), (120.0, 0.0025, 48000));
        assert_eq!(options.seeds, [1, 2, 3, 4, 5]);
        assert!(options.figures && options.docs.ends_with("docs") && options.trace.is_none());
        let options =
            parse(&args("--stop-time 5 --step 0.005 --seeds 4,5 --no-figures --docs /tmp/d")).unwrap().unwrap();
        assert_eq!((options.steps, options.seeds.as_slice(), options.figures), (1000, &[4, 5][..], false));
        assert!(parse(&args("--help")).unwrap().is_none());
        assert_eq!(parse(&args("--trace /tmp/t.csv")).unwrap().unwrap().trace, Some(PathBuf::from("/tmp/t.csv")));
        for bad in ["--stop-time 1", "--step 0", "--stop-time 10.001", "--seeds x", "--seeds", "--bogus", "--trace"] {
            assert!(parse(&args(bad)).is_err(), "{bad} accepted");
        }
    }

    #[test]
    fn the_cases_are_every_strategy_and_the_leaf_baseline() {
        // ValveStrategy's items, 1 to 5, each once, in the XML's order; leaf last, as the tables
        // compute E against it.
        let codes: Vec<i32> =
            CASES.iter().filter_map(|case| if let Case::Air(_, c) = case { Some(*c) } else { None }).collect();
        assert_eq!(codes, [1, 2, 3, 4, 5]);
        assert_eq!(CASES.last(), Some(&Case::Leaf));
        let options = parse(&[]).unwrap().unwrap();
        let leaf = Case::Leaf.run("B".parse().unwrap(), 10.0, 1, &options);
        assert_eq!(leaf.truck, [("rearSuspension".to_owned(), Value::Integer(2))]);
        assert_eq!(CASES[2], Case::Air("skyhook", 3), "--trace runs skyhook, the SSP's strategy");
        let skyhook = CASES[2].run("C".parse().unwrap(), 30.0, 2, &options);
        assert_eq!((skyhook.truck.len(), skyhook.steps), (0, 48000));
        assert_eq!(skyhook.road, RoadSource::Iso { class: "C".parse().unwrap(), speed: 30.0, seed: 2 });
        assert_eq!(skyhook.controller, Some(vec![("strategy".to_owned(), Value::Integer(3))]));
        // Every signal the metrics read is recorded, once.
        let names = recorded();
        for name in ACCELERATIONS.iter().chain(&TRAVEL).chain(&MARGINS).chain(&SENSORS) {
            assert_eq!(names.iter().filter(|n| *n == name).count(), 1, "{name}");
        }
    }
}
