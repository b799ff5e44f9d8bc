//! `cargo xtask cosim`: one run of the co-simulation master (`xtask::cosim`) on packed FMUs, as
//! fmpy's or libcosim's master runs the road_truck or semi_active system: the reference that
//! fmu-tests/test_system.py and test_semi_active.py compare those masters with, and that
//! `cargo xtask ssp` checks them against (studies/road_system.py, `rust_master`).

use std::fs;
use std::path::{Path, PathBuf};

use crate::cosim::{self, Clock, Fmu, RoadSource, Run, Start, Value};
use crate::Result;

const USAGE: &str = "\
usage: cargo xtask cosim --master fmpy|libcosim --step H --steps N --out FILE
                         --truck FMU --road FMU [--controller FMU]
                         [--start COMPONENT.NAME=KIND:VALUE]... [--record NAME,...]

Runs VehicleCargo (--truck, a packed .fmu) on RoadProfile's road (--road) and, with
--controller, ValveController closing the loop over the rear valves, exchanging values as
fmpy's simulate_ssp or as libcosim does (their start and their clock: xtask/src/cosim.rs), and
writes FILE: a row of names (time, the recorded outputs of VehicleCargo, then valve_rl,
valve_rr and q1..q4 as VehicleCargo holds them from each point), a row of their units, then
one row for each point t_0 ... t_N, every number written so that it reads back as the same f64.

  --start   a start value of VehicleCargo, RoadProfile or ValveController; KIND is real,
            integer (enumerations too) or boolean: --start RoadProfile.seed=integer:1
  --record  VehicleCargo's outputs to record (default: none)";

/// What the command line asks for.
#[derive(Debug, Default)]
struct Options {
    master: Option<(Start, Clock)>,
    step: Option<f64>,
    steps: Option<usize>,
    out: Option<PathBuf>,
    fmus: [Option<PathBuf>; 3],
    starts: [Vec<(String, Value)>; 3],
    record: Vec<String>,
}

/// The components, in the order of `Options::fmus` and `starts`.
const COMPONENTS: [&str; 3] = ["VehicleCargo", "RoadProfile", "ValveController"];

fn parse(args: &[String]) -> Result<Option<Options>> {
    let mut options = Options::default();
    let mut args = args.iter();
    while let Some(flag) = args.next() {
        if flag == "--help" || flag == "-h" {
            return Ok(None);
        }
        let value = args.next().ok_or_else(|| format!("{flag} needs a value"))?;
        let number = || value.parse::<f64>().map_err(|e| format!("{flag} {value:?}: {e}"));
        match flag.as_str() {
            "--master" => {
                options.master = Some(match value.as_str() {
                    "fmpy" => (Start::Fmpy, Clock::Sum),
                    "libcosim" => (Start::Libcosim, Clock::Nanoseconds),
                    _ => return Err(format!("--master is fmpy or libcosim, not {value:?}").into()),
                })
            }
            "--step" => {
                let h = number()?;
                if !(h > 0.0 && h.is_finite()) {
                    return Err(format!("--step must be a positive number, not {value}").into());
                }
                options.step = Some(h);
            }
            "--steps" => options.steps = Some(value.parse().map_err(|e| format!("--steps {value:?}: {e}"))?),
            "--out" => options.out = Some(PathBuf::from(value)),
            "--truck" => options.fmus[0] = Some(PathBuf::from(value)),
            "--road" => options.fmus[1] = Some(PathBuf::from(value)),
            "--controller" => options.fmus[2] = Some(PathBuf::from(value)),
            "--start" => {
                let (component, name, start) = start_value(value)?;
                options.starts[component].push((name, start));
            }
            "--record" => options.record = value.split(',').filter(|n| !n.is_empty()).map(str::to_owned).collect(),
            _ => return Err(format!("unknown option {flag:?}\n\n{USAGE}").into()),
        }
    }
    Ok(Some(options))
}

/// `COMPONENT.NAME=KIND:VALUE` as (component index, name, value).
fn start_value(text: &str) -> Result<(usize, String, Value)> {
    let bad = || format!("--start {text:?}: COMPONENT.NAME=KIND:VALUE, e.g. RoadProfile.seed=integer:1");
    let (target, typed) = text.split_once('=').ok_or_else(bad)?;
    let (component, name) = target.split_once('.').ok_or_else(bad)?;
    let component = COMPONENTS
        .iter()
        .position(|c| *c == component)
        .ok_or_else(|| format!("--start {text:?}: no component {component:?} (of {})", COMPONENTS.join(", ")))?;
    let value = match typed.split_once(':').ok_or_else(bad)? {
        ("real", x) => Value::Real(x.parse().map_err(|e| format!("--start {text:?}: {e}"))?),
        ("integer", i) => Value::Integer(i.parse().map_err(|e| format!("--start {text:?}: {e}"))?),
        ("boolean", b) => Value::Boolean(b.parse().map_err(|e| format!("--start {text:?}: {e}"))?),
        _ => return Err(bad().into()),
    };
    Ok((component, name.to_owned(), value))
}

pub fn run(args: &[String]) -> Result<()> {
    let Some(options) = parse(args)? else {
        println!("{USAGE}");
        return Ok(());
    };
    let missing = |what: &str| format!("{what} is required\n\n{USAGE}");
    let (start, clock) = options.master.ok_or_else(|| missing("--master"))?;
    let out = options.out.ok_or_else(|| missing("--out"))?;
    let [Some(truck), Some(road), controller] = &options.fmus else {
        return Err(missing("--truck and --road").into());
    };
    let [truck_starts, road_starts, controller_starts] = options.starts;
    let run = Run {
        road: RoadSource::Fmu(road_starts),
        truck: truck_starts,
        controller: controller.as_ref().map(|_| controller_starts),
        start,
        clock,
        step: options.step.ok_or_else(|| missing("--step"))?,
        steps: options.steps.ok_or_else(|| missing("--steps"))?,
    };
    // The binaries, written out where no other run writes.
    let dir = std::env::temp_dir().join(format!("xtask-cosim-{}", std::process::id()));
    let load = |path: &Path, component: &str| Fmu::load_packed_at(path, component, &dir);
    let loaded = (|| {
        let truck = load(truck, COMPONENTS[0])?;
        let road = load(road, COMPONENTS[1])?;
        let controller = controller.as_deref().map(|path| load(path, COMPONENTS[2])).transpose()?;
        let record: Vec<&str> = options.record.iter().map(String::as_str).collect();
        cosim::simulate(&truck, Some(&road), controller.as_ref(), &run, &record)
    })();
    fs::remove_dir_all(&dir).ok();
    let trace = loaded?;
    fs::write(&out, trace.csv()).map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tasks::args;

    #[test]
    fn the_command_line_names_each_components_start_values_and_the_master() {
        let options = parse(&args(
            "--master fmpy --step 0.0025 --steps 8 --out o.csv --truck t.fmu --road r.fmu \
             --start RoadProfile.seed=integer:7 --start VehicleCargo.Mc=real:3000 --record floor_acc_z,h_rl",
        ))
        .unwrap()
        .unwrap();
        assert_eq!(options.master, Some((Start::Fmpy, Clock::Sum)));
        assert_eq!(options.starts[1], [("seed".to_owned(), Value::Integer(7))]);
        assert_eq!(options.starts[0], [("Mc".to_owned(), Value::Real(3000.0))]);
        assert_eq!((options.record.len(), options.fmus[2].is_none()), (2, true));
        for bad in [
            "--master ecos",
            "--step -1",
            "--start Road.seed=integer:1",
            "--start RoadProfile.seed=1",
            "--start RoadProfile.seed=text:a",
            "--steps",
            "--bogus 1",
        ] {
            assert!(parse(&args(bad)).is_err(), "{bad}");
        }
        assert!(run(&args("--master fmpy --out o.csv")).unwrap_err().to_string().contains("--truck and --road"));
    }
}
