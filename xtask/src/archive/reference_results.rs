//! Reference results inside every FMU, laid out as the layered standard FMI-LS-REF
//! (1.0.0-rc.1) says: `extra/org.fmi-standard.fmi-ls-ref/fmi-ls-manifest.xml` names one
//! experiment (start, stop, step), its stimuli CSV where the FMU has inputs to drive and the CSV
//! of the results, `<modelIdentifier>_in.csv` and `_out.csv` as the Reference FMUs name them.
//!
//! The results are what the packed archive gives through its own standard's API. The runs
//! chain, so that every input is defined and itself a reference: RoadProfile on its default road
//! at its default speed; VehicleCargo on that road (RoadProfile's q1..q4 as its stimuli, valves
//! at their start value, open); ValveController on VehicleCargo's sensors (its outputs of the same
//! names). Each is stepped as `fmpy.simulate_fmu` steps a Co-Simulation FMU: inputs at t_k set
//! in initialization mode and before each step, steps from t_k = start + k·h to t_k+1, so that
//! fmpy, given the manifest's experiment and stimuli, sees the same values at the same times.

use std::fs::{self, OpenOptions};
use std::io::Write;

use zip::ZipWriter;

use super::{
    extract_binary, read_entry, value_references, write, Extracted, FmuCrate, Platform, Standard,
    MODEL_DESCRIPTION_ENTRY, ROAD_PROFILE, VALVE_CONTROLLER, VEHICLE_CARGO,
};
use crate::cosim::{ROAD, SENSORS, VALVES};
use crate::host::fmi3::{Instance3, Library3};
use crate::host::{Instance, Library};
use crate::{paths, Result};

/// Where FMI-LS-REF's files sit inside an archive.
pub const FOLDER: &str = "extra/org.fmi-standard.fmi-ls-ref";

/// The experiment: 3 s at the FMUs' DefaultExperiment step (the step they are meant for).
const START: f64 = 0.0;
const STOP: f64 = 3.0;
const STEP: f64 = 0.0025;

/// RoadProfile's recorded outputs: the road under the wheels and how far it went.
const ROAD_OUTPUTS: [&str; 5] = ["q1", "q2", "q3", "q4", "distance"];

/// VehicleCargo's recorded accelerations; its `SENSORS` follow them (ValveController's stimuli).
const TRUCK_ACCELERATIONS: [&str; 5] = ["floor_acc_z", "floor_acc_pitch", "cargo1_acc_z", "cargo2_acc_z", "seat_acc_z"];

/// t_k as fmpy computes it: start + k·h, not a running sum.
fn time(k: usize) -> f64 {
    START + k as f64 * STEP
}

fn steps() -> usize {
    ((STOP - START) / STEP).round() as usize
}

/// Values at t_0 … t_n of the experiment: column names (time apart) and one row per point.
#[derive(Debug, Clone, PartialEq)]
struct Series {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Series {
    /// The columns `names` of this series.
    fn select(&self, names: &[&str]) -> Result<Series> {
        let at: Vec<usize> = names
            .iter()
            .map(|name| self.names.iter().position(|n| n == name).ok_or_else(|| format!("no column {name}")))
            .collect::<std::result::Result<_, _>>()?;
        let rows = self.rows.iter().map(|row| at.iter().map(|&i| row[i]).collect()).collect();
        Ok(Series { names: names.iter().map(|&n| n.to_owned()).collect(), rows })
    }

    /// `time,<names>` and a row per point, each number in the shortest form that reads back to
    /// the same double (`number`), so fmpy sets bit for bit what the run set.
    fn csv(&self) -> String {
        let mut text = format!("time,{}\n", self.names.join(","));
        for (k, row) in self.rows.iter().enumerate() {
            let values: Vec<String> = std::iter::once(time(k)).chain(row.iter().copied()).map(number).collect();
            text += &values.join(",");
            text.push('\n');
        }
        text
    }
}

/// The shortest digits that read back to `x` (Rust's float formatting), in exponent form only
/// where plain digits would run long.
fn number(x: f64) -> String {
    match x != 0.0 && !(1e-4..1e16).contains(&x.abs()) {
        true => format!("{x:e}"),
        false => x.to_string(),
    }
}

/// What a reference run does with an instance, through either standard.
trait Stepping {
    /// Setup (no tolerance, the stop time), then initialization mode.
    fn enter_initialization(&mut self) -> Result<()>;
    fn exit_initialization(&mut self) -> Result<()>;
    fn set(&mut self, vrs: &[u32], values: &[f64]) -> Result<()>;
    fn get(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<()>;
    fn step(&mut self, t: f64, h: f64) -> Result<()>;
}

impl Stepping for Instance<'_> {
    fn enter_initialization(&mut self) -> Result<()> {
        let status = self.setup_experiment(None, START, Some(STOP));
        self.check(status, "fmi2SetupExperiment")?;
        let status = self.enter_initialization_mode();
        self.check(status, "fmi2EnterInitializationMode")
    }

    fn exit_initialization(&mut self) -> Result<()> {
        let status = self.exit_initialization_mode();
        self.check(status, "fmi2ExitInitializationMode")
    }

    fn set(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        let status = self.set_real(vrs, values);
        self.check(status, format_args!("fmi2SetReal({vrs:?})"))
    }

    fn get(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<()> {
        let status = self.get_real(vrs, values);
        self.check(status, format_args!("fmi2GetReal({vrs:?})"))
    }

    fn step(&mut self, t: f64, h: f64) -> Result<()> {
        let status = self.do_step(t, h);
        self.check(status, format_args!("fmi2DoStep at t = {t}"))
    }
}

impl Stepping for Instance3<'_> {
    fn enter_initialization(&mut self) -> Result<()> {
        self.enter_initialization_mode(START, Some(STOP))
    }

    fn exit_initialization(&mut self) -> Result<()> {
        self.exit_initialization_mode()
    }

    fn set(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        self.set_float64(vrs, values)
    }

    fn get(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<()> {
        self.get_float64(vrs, values)
    }

    fn step(&mut self, t: f64, h: f64) -> Result<()> {
        self.do_step(t, h)
    }
}

/// Steps `instance` through the experiment on `stimuli` (set at `inputs`: in initialization
/// mode and before each step), recording `outputs` (named `names`) at t_0 … t_n; every recorded
/// value must be finite.
fn record(
    instance: &mut dyn Stepping,
    inputs: &[u32],
    stimuli: Option<&Series>,
    outputs: &[u32],
    names: &[&str],
) -> Result<Series> {
    let set_inputs = |instance: &mut dyn Stepping, k: usize| match stimuli {
        Some(series) => instance.set(inputs, &series.rows[k]),
        None => Ok(()),
    };
    let sample = |instance: &mut dyn Stepping, k: usize| -> Result<Vec<f64>> {
        let mut row = vec![0.0; outputs.len()];
        instance.get(outputs, &mut row)?;
        match row.iter().position(|x| !x.is_finite()) {
            Some(i) => Err(format!("{} = {} at t = {}", names[i], row[i], time(k)).into()),
            None => Ok(row),
        }
    };
    instance.enter_initialization()?;
    set_inputs(instance, 0)?;
    instance.exit_initialization()?;
    let mut rows = vec![sample(instance, 0)?];
    for k in 0..steps() {
        set_inputs(instance, k)?;
        instance.step(time(k), time(k + 1) - time(k))?;
        rows.push(sample(instance, k + 1)?);
    }
    Ok(Series { names: names.iter().map(|&n| n.to_owned()).collect(), rows })
}

/// Runs the archive of `fmu` packed for `standard` (its linux64 binary, through that standard's
/// API) on `stimuli`, recording `outputs`.
fn run(fmu: &FmuCrate, standard: Standard, stimuli: Option<&Series>, outputs: &[&str]) -> Result<Series> {
    let path = fmu.fmu_path_of(standard);
    let table = value_references(&String::from_utf8(read_entry(&path, MODEL_DESCRIPTION_ENTRY)?)?)?;
    let vrs = |names: &[String]| -> Result<Vec<u32>> {
        let find = |name: &String| table.iter().find(|(n, _)| n == name).map(|&(_, vr)| vr);
        names
            .iter()
            .map(|name| find(name).ok_or_else(|| format!("{}: no variable {name}", path.display()).into()))
            .collect()
    };
    let inputs = vrs(stimuli.map_or(&[][..], |series| &series.names))?;
    let recorded = vrs(&outputs.iter().map(|&n| n.to_owned()).collect::<Vec<_>>())?;
    let dir = paths::target_dir().join("reference-results").join(format!("fmi{}", &standard.version()[..1]));
    let Extracted { binary, guid } = extract_binary(&path, fmu.model_identifier, Platform::Linux64, &dir)?;
    let id = fmu.model_identifier;
    match standard {
        Standard::Fmi2 => {
            let library = Library::load(&binary)?;
            let mut instance = Instance::instantiate(&library, id, &guid, false)?;
            record(&mut instance, &inputs, stimuli, &recorded, outputs)
        }
        Standard::Fmi3 => {
            let library = Library3::load(&binary)?;
            let mut instance = Instance3::co_simulation(&library, id, &guid)?;
            record(&mut instance, &inputs, stimuli, &recorded, outputs)
        }
    }
}

/// The manifest of one experiment named "reference", described by `description` (plain text),
/// with stimuli when `has_stimuli`.
fn manifest(id: &str, description: &str, has_stimuli: bool) -> String {
    assert!(!description.contains(['<', '&', '"']), "a description without markup");
    let stimuli = match has_stimuli {
        true => format!("\n    <Stimuli source=\"{id}_in.csv\"/>"),
        false => String::new(),
    };
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiReferences
  xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest"
  fmi-ls:fmi-ls-name="org.fmi-standard.fmi-ls-ref"
  fmi-ls:fmi-ls-version="1.0.0-rc.1"
  fmi-ls:fmi-ls-description="Layered Standard providing reference stimuli and results for an FMU.">
  <Experiment name="reference" description="{description}"
      startTime="{START}" stopTime="{STOP}" stepSize="{STEP}">{stimuli}
    <References source="{id}_out.csv"/>
  </Experiment>
</fmiReferences>
"#
    )
}

/// Adds the manifest, the stimuli (if any) and the results to the archive of `fmu` for
/// `standard`: appended to a copy that then replaces it, so the archive is never half written.
fn attach(
    fmu: &FmuCrate,
    standard: Standard,
    description: &str,
    stimuli: Option<&Series>,
    results: &Series,
) -> Result<()> {
    let id = fmu.model_identifier;
    let mut entries = vec![("fmi-ls-manifest.xml".to_owned(), manifest(id, description, stimuli.is_some()))];
    entries.extend(stimuli.map(|series| (format!("{id}_in.csv"), series.csv())));
    entries.push((format!("{id}_out.csv"), results.csv()));
    let path = fmu.fmu_path_of(standard);
    let partial = path.with_extension(format!("fmu.{}.references", std::process::id()));
    fs::copy(&path, &partial)?;
    let mut archive = ZipWriter::new_append(OpenOptions::new().read(true).write(true).open(&partial)?)?;
    for (name, text) in entries {
        archive.start_file(format!("{FOLDER}/{name}"), write::entry_options().unix_permissions(0o644))?;
        archive.write_all(text.as_bytes())?;
    }
    archive.finish()?.sync_all()?;
    fs::rename(&partial, &path)?;
    Ok(())
}

/// Runs the reference experiments on the archives of `standard` that `cargo xtask fmu` packed
/// (RoadProfile, then VehicleCargo on its road, then ValveController on VehicleCargo's sensors)
/// and adds each one's results to it.
pub fn add(standard: Standard) -> Result<()> {
    let road = run(&ROAD_PROFILE, standard, None, &ROAD_OUTPUTS)?;
    let truck_road = road.select(&ROAD)?;
    let truck_outputs: Vec<&str> = TRUCK_ACCELERATIONS.iter().chain(&SENSORS).copied().collect();
    let truck = run(&VEHICLE_CARGO, standard, Some(&truck_road), &truck_outputs)?;
    let sensors = truck.select(&SENSORS)?;
    let valves = run(&VALVE_CONTROLLER, standard, Some(&sensors), &VALVES)?;
    attach(&ROAD_PROFILE, standard, "Its default road at its default speed (no stimuli)", None, &road)?;
    attach(
        &VEHICLE_CARGO,
        standard,
        "On RoadProfile's reference road (its q1..q4), valves open",
        Some(&truck_road),
        &truck,
    )?;
    attach(
        &VALVE_CONTROLLER,
        standard,
        "On VehicleCargo's reference outputs of the same names",
        Some(&sensors),
        &valves,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series() -> Series {
        Series { names: vec!["a".into(), "b".into()], rows: vec![vec![0.1 + 0.2, -0.0], vec![-4.0e-16 / 3.0, 2.5]] }
    }

    #[test]
    fn csv_numbers_read_back_to_the_same_doubles() {
        let text = series().csv();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("time,a,b"));
        let rows: Vec<Vec<f64>> = lines.map(|line| line.split(',').map(|x| x.parse().unwrap()).collect()).collect();
        assert_eq!(rows[0][1..], series().rows[0][..]);
        assert_eq!(rows[1], [time(1), -4.0e-16 / 3.0, 2.5]);
        assert!(text.ends_with("\n0.0025,-1.3333333333333334e-16,2.5\n"), "exponents only for the tiny: {text}");
        assert!(rows[0][2].is_sign_negative(), "-0 stays -0");
    }

    #[test]
    fn select_keeps_the_named_columns_in_the_order_asked() {
        let picked = series().select(&["b", "a"]).unwrap();
        assert_eq!(picked.rows[1], [2.5, -4.0e-16 / 3.0]);
        assert!(series().select(&["c"]).is_err());
    }

    #[test]
    fn the_manifest_names_the_experiment_and_its_files() {
        let with = manifest("VehicleCargo", "on a road", true);
        assert!(with.contains(r#"startTime="0" stopTime="3" stepSize="0.0025""#), "{with}");
        assert!(with.contains(r#"<Stimuli source="VehicleCargo_in.csv"/>"#));
        assert!(with.contains(r#"<References source="VehicleCargo_out.csv"/>"#));
        assert!(!manifest("RoadProfile", "its road", false).contains("Stimuli"));
        assert_eq!(steps(), 1200);
    }
}
