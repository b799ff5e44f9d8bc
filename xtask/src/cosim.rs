//! A fixed-step co-simulation master over the FMUs' C ABI: VehicleCargo on a road (the Rust
//! `road` crate's, or the RoadProfile FMU's) and ValveController, when there is one, closing the
//! loop over its rear valves, exchanging values exactly as the SSP masters do with
//! `target/ssp/road_truck.ssp` and `semi_active.ssp` (Jacobi; fmu-tests/test_system.py and
//! test_semi_active.py show fmpy and libcosim doing so, bit for bit, against this master with
//! their `Start` and `Clock`):
//!
//! - start, libcosim's: the road is initialized first and the truck on the road under it, q(t_0),
//!   so it starts at equilibrium there; ValveController is initialized with the truck's sensors
//!   at t_0 (its inputs are the VehicleCargo outputs of the same names), and its first command is
//!   passed to the truck. fmpy's: every FMU is initialized with its start values alone, and every
//!   connection holds 0 over the first step (q = 0, closed valves, zero sensors);
//! - step k, from t_k: VehicleCargo holds q(t_k) and the command read after step k − 1 (the
//!   first command for k = 0), ValveController holds the truck's sensors at t_k; all step; then
//!   the road at t_k+1, the truck's sensors at t_k+1 and the controller's command for the
//!   sensors of t_k move along.
//!
//! ValveController's valves depend directly on its inputs, but the command VehicleCargo holds from
//! t_k+1 is the one for the sensors of t_k: the loop has one communication step of pure delay,
//! as in both SSP masters (docs/systems.md, "The closed semi-active loop").
//!
//! The crate's road is a function of distance, the front axle at speed·t_k (RoadProfile adds the
//! steps up instead: the same road to an ulp of the distance).

use std::path::Path;

use crate::archive::{self, FmuCrate, Platform};
use crate::host::{Callbacks, FmuType, Instance, Instantiation, Library};
use crate::Result;
use road::{Profile, Road, RoadClass};

/// ValveController's inputs: the VehicleCargo outputs of the same names.
pub const SENSORS: [&str; 6] = ["h_rl", "h_rr", "h_rl_vel", "h_rr_vel", "body_rl_z_vel", "body_rr_z_vel"];

/// ValveController's outputs and VehicleCargo's valve inputs.
pub const VALVES: [&str; 2] = ["valve_rl", "valve_rr"];

/// The road inputs of VehicleCargo.
pub const ROAD: [&str; 4] = ["q1", "q2", "q3", "q4"];

/// A loaded FMU binary and its variable table.
pub struct Fmu {
    library: Library,
    guid: String,
    name: String,
    variables: Vec<(String, u32)>,
    model_description: String,
}

impl Fmu {
    /// The binary at `binary`, described by `model_description` (the modelDescription.xml it
    /// was built with).
    pub fn load(binary: &Path, model_description: &str) -> Result<Fmu> {
        let guid = archive::guid(model_description).ok_or("a model description without a guid")?.to_owned();
        let identifier = " modelIdentifier=\"";
        let name = model_description
            .find(identifier)
            .map(|at| &model_description[at + identifier.len()..])
            .and_then(|rest| rest.find('"').map(|end| rest[..end].to_owned()))
            .ok_or("a model description without a modelIdentifier")?;
        let variables = archive::value_references(model_description)?;
        let model_description = model_description.to_owned();
        Ok(Fmu { library: Library::load(binary)?, guid, name, variables, model_description })
    }

    /// The linux64 binary of `fmu` as packed at its archive, written out to `dir`.
    pub fn load_packed(fmu: &FmuCrate, dir: &Path) -> Result<Fmu> {
        Fmu::load_packed_at(&fmu.fmu_path(), fmu.model_identifier, dir)
    }

    /// The linux64 binary of the FMU `model_identifier` packed at `path`, written out to `dir`.
    pub fn load_packed_at(path: &Path, model_identifier: &str, dir: &Path) -> Result<Fmu> {
        let extracted = archive::extract_binary(path, model_identifier, Platform::Linux64, dir)?;
        let model_description = String::from_utf8(archive::read_entry(path, archive::MODEL_DESCRIPTION_ENTRY)?)?;
        Fmu::load(&extracted.binary, &model_description)
    }

    /// The value references of `names`.
    pub fn vrs(&self, names: &[&str]) -> Result<Vec<u32>> {
        names
            .iter()
            .map(|&wanted| {
                self.variables
                    .iter()
                    .find(|(name, _)| name == wanted)
                    .map(|&(_, vr)| vr)
                    .ok_or_else(|| format!("{} has no variable {wanted:?}", self.name).into())
            })
            .collect()
    }
}

/// A start value: parameters set before initialization.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Real(f64),
    /// Integers and enumerations (their item's integer).
    Integer(i32),
    Boolean(bool),
}

impl Fmu {
    /// Sets the start value `name = value` on `instance` (one of this FMU's).
    pub fn set_start(&self, instance: &mut Instance<'_>, name: &str, value: Value) -> Result<()> {
        let vr = self.vrs(&[name])?;
        let status = match value {
            Value::Real(x) => instance.set_real(&vr, &[x]),
            Value::Integer(i) => instance.set_integer(&vr, &[i]),
            Value::Boolean(b) => instance.set_boolean(&vr, &[i32::from(b)]),
        };
        instance.check(status, format_args!("{}: setting {name} = {value:?}", self.name))
    }

    /// A new Co-Simulation instance of this FMU named `name`, logging off.
    pub fn instantiate(&self, name: &str) -> Result<Instance<'_>> {
        Ok(Instance::instantiate(&self.library, name, &self.guid, false)?)
    }

    /// A new Model Exchange instance of this FMU named `name`, logging off (the spectral
    /// engine reads the linearization from it).
    pub fn instantiate_model_exchange(&self, name: &str) -> Result<Instance<'_>> {
        let arguments = Instantiation {
            name: Some(name),
            fmu_type: FmuType::ModelExchange,
            guid: &self.guid,
            callbacks: Callbacks::Complete,
            logging_on: false,
        };
        Ok(Instance::instantiate_with(&self.library, &arguments)?)
    }

    /// The model description the FMU was loaded with.
    pub fn model_description(&self) -> &str {
        &self.model_description
    }
}

/// Where VehicleCargo's road comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum RoadSource {
    /// The `road` crate's ISO 8608 road, the front axle at speed·t_k and the rear axle the
    /// truck's L1 + L2 behind it.
    Iso { class: RoadClass, speed: f64, seed: u64 },
    /// The RoadProfile FMU with these start values (an SSP's parameter set), stepped with the
    /// others: its q1..q4 at t_k are what the truck holds over step k.
    Fmu(Vec<(String, Value)>),
}

/// What flows between the FMUs before the first step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// libcosim's: initialization passes the values along (the road at t_0 to the truck, the
    /// truck's sensors to the controller, its first command to the truck).
    Libcosim,
    /// fmpy's simulate_ssp: every FMU is initialized with its start values alone, and every
    /// connection holds 0 over the first step.
    Fmpy,
}

/// How the master counts time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    /// t_k = k·h, steps of h.
    Multiples,
    /// fmpy's: t_k+1 = t_k + h, steps of h.
    Sum,
    /// libcosim's whole nanoseconds: t_k = k·round(h·1e9)/1e9 and the step t_k+1 − t_k (its
    /// `to_double_duration`), which differs from h by an ulp or so; the FMUs step by it.
    Nanoseconds,
}

impl Clock {
    /// The communication points t_0 … t_n and the n steps from them.
    pub fn points(self, h: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        let points: Vec<f64> = match self {
            Clock::Multiples => (0..=n).map(|k| k as f64 * h).collect(),
            Clock::Sum => std::iter::successors(Some(0.0), |t| Some(t + h)).take(n + 1).collect(),
            Clock::Nanoseconds => {
                let ns = (h * 1e9).round() as i64;
                (0..=n as i64).map(|k| (k * ns) as f64 / 1e9).collect()
            }
        };
        let steps = match self {
            Clock::Nanoseconds => points.windows(2).map(|w| w[1] - w[0]).collect(),
            Clock::Multiples | Clock::Sum => vec![h; n],
        };
        (points, steps)
    }
}

/// One run: the road, the start values of each FMU, the master's start and clock, the step and
/// the number of steps.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    pub road: RoadSource,
    pub truck: Vec<(String, Value)>,
    /// ValveController's start values, or `None` for the truck alone (its valves at their start
    /// values).
    pub controller: Option<Vec<(String, Value)>>,
    pub start: Start,
    pub clock: Clock,
    pub step: f64,
    pub steps: usize,
}

/// What a run recorded at t_0 … t_n: VehicleCargo's outputs `names`, then what the truck holds
/// from each point, the valves under `VALVES` and the road under `ROAD` (for t_n, what the last
/// exchange passed it).
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    pub step: f64,
    /// t_k for every row, as the run's clock counts.
    pub times: Vec<f64>,
    pub names: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

impl Trace {
    pub fn column(&self, name: &str) -> &[f64] {
        let at = self.names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name:?}"));
        &self.columns[at]
    }

    /// t_k for every row.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The trace as CSV: a row of names (time, then the columns), a row of their units (as
    /// VehicleCargo's model description gives them), then a row per point, every number written
    /// so that it reads back as the same f64.
    pub fn csv(&self) -> String {
        let units: Vec<&str> = self.names.iter().map(|name| crate::units::of(name).unwrap_or("")).collect();
        let mut text = format!("time,{}\ns,{}\n", self.names.join(","), units.join(","));
        for (k, t) in self.times.iter().enumerate() {
            let row: Vec<String> = self.columns.iter().map(|column| format!("{:e}", column[k])).collect();
            text += &format!("{t:e},{}\n", row.join(","));
        }
        text
    }
}

/// One instance with its start values set and initialized; `inputs` are set in initialization
/// mode.
fn initialized<'lib>(
    fmu: &'lib Fmu,
    starts: &[(String, Value)],
    stop: f64,
    inputs: impl FnOnce(&mut Instance<'lib>) -> Result<()>,
) -> Result<Instance<'lib>> {
    let mut instance = fmu.instantiate(&fmu.name)?;
    for (name, value) in starts {
        fmu.set_start(&mut instance, name, *value)?;
    }
    let status = instance.setup_experiment(None, 0.0, Some(stop));
    instance.check(status, "fmi2SetupExperiment")?;
    let status = instance.enter_initialization_mode();
    instance.check(status, "fmi2EnterInitializationMode")?;
    inputs(&mut instance)?;
    let status = instance.exit_initialization_mode();
    instance.check(status, "fmi2ExitInitializationMode")?;
    Ok(instance)
}

/// The road under the truck during a run.
enum Wheels<'lib> {
    Iso { road: Road, speed: f64 },
    Fmu { instance: Instance<'lib>, outputs: Vec<u32> },
}

impl Wheels<'_> {
    /// q1..q4 at t, the point the road has reached.
    fn at(&mut self, t: f64) -> Result<[f64; 4]> {
        match self {
            Wheels::Iso { road, speed } => Ok(road.wheels(*speed * t)),
            Wheels::Fmu { instance, outputs } => {
                let mut q = [0.0; ROAD.len()];
                let status = instance.get_real(outputs, &mut q);
                instance.check(status, "RoadProfile: fmi2GetReal(q1..q4)")?;
                Ok(q)
            }
        }
    }

    fn step(&mut self, t: f64, h: f64) -> Result<()> {
        if let Wheels::Fmu { instance, .. } = self {
            let status = instance.do_step(t, h);
            instance.check(status, format_args!("RoadProfile: fmi2DoStep at t = {t}"))?;
        }
        Ok(())
    }
}

/// Runs `run`: VehicleCargo (`truck`) on its road (`road`, RoadProfile, for a run on an FMU's
/// road) and, when `run.controller` says so, `controller` (ValveController), recording the
/// truck's outputs `record`.
pub fn simulate(
    truck: &Fmu,
    road: Option<&Fmu>,
    controller: Option<&Fmu>,
    run: &Run,
    record: &[&str],
) -> Result<Trace> {
    let n = run.steps;
    let (times, steps) = run.clock.points(run.step, n);
    let stop = times[n];
    let passes = run.start == Start::Libcosim;
    let (road_vrs, valve_vrs, sensor_vrs, record_vrs) =
        (truck.vrs(&ROAD)?, truck.vrs(&VALVES)?, truck.vrs(&SENSORS)?, truck.vrs(record)?);
    let mut wheels = match (&run.road, road) {
        (RoadSource::Fmu(starts), Some(fmu)) => {
            Some(Wheels::Fmu { instance: initialized(fmu, starts, stop, |_| Ok(()))?, outputs: fmu.vrs(&ROAD)? })
        }
        (RoadSource::Iso { .. }, None) => None,
        (RoadSource::Fmu(_), None) => return Err("the run's road is a RoadProfile's, but there is no road FMU".into()),
        (RoadSource::Iso { .. }, Some(_)) => return Err("a road FMU for a run on the road crate's road".into()),
    };
    // Every connection holds 0 until something is passed along.
    let mut q = [0.0; ROAD.len()];
    let mut car = initialized(truck, &run.truck, stop, |car| {
        if let RoadSource::Iso { class, speed, seed } = &run.road {
            let mut axles = [0.0; 2];
            let status = car.get_real(&truck.vrs(&["L1", "L2"])?, &mut axles);
            car.check(status, "fmi2GetReal(L1, L2)")?;
            let road = Road::new(Profile::new(*class, *seed, 0.0), Vec::new(), axles.iter().sum());
            wheels = Some(Wheels::Iso { road, speed: *speed });
        }
        if !passes {
            return Ok(());
        }
        q = wheels.as_mut().expect("an FMU's or made just now").at(times[0])?;
        let status = car.set_real(&road_vrs, &q);
        car.check(status, "fmi2SetReal(q1..q4)")
    })?;
    let mut wheels = wheels.expect("made before or in the truck's initialization");
    let mut sensors = [0.0; SENSORS.len()];
    if passes {
        let status = car.get_real(&sensor_vrs, &mut sensors);
        car.check(status, "fmi2GetReal(sensors)")?;
    }

    // The controller, started on the truck's sensors at t_0 when they are passed, and its first
    // command.
    let mut valves = [0.0; VALVES.len()];
    let mut control = match (controller, &run.controller) {
        (Some(fmu), Some(starts)) => {
            let (inputs, outputs) = (fmu.vrs(&SENSORS)?, fmu.vrs(&VALVES)?);
            let instance = initialized(fmu, starts, stop, |c| {
                if !passes {
                    return Ok(());
                }
                let status = c.set_real(&inputs, &sensors);
                c.check(status, "fmi2SetReal(sensors)")
            })?;
            if passes {
                let status = instance.get_real(&outputs, &mut valves);
                instance.check(status, "fmi2GetReal(valves)")?;
            }
            Some((instance, inputs, outputs))
        }
        (None, Some(_)) => return Err("the run has a controller's start values but no controller".into()),
        (_, None) => {
            let status = car.get_real(&valve_vrs, &mut valves);
            car.check(status, "fmi2GetReal(valves)")?;
            None
        }
    };

    let mut columns = vec![Vec::with_capacity(n + 1); record.len() + VALVES.len() + ROAD.len()];
    let mut outputs = vec![0.0; record.len()];
    let mut keep = |outputs: &[f64], valves: &[f64], q: &[f64]| {
        columns.iter_mut().zip(outputs.iter().chain(valves).chain(q)).for_each(|(column, &x)| column.push(x));
    };
    let status = car.get_real(&record_vrs, &mut outputs);
    car.check(status, "fmi2GetReal(outputs)")?;
    for (k, (&t, &h)) in times.iter().zip(&steps).enumerate() {
        keep(&outputs, &valves, &q);
        let status = car.set_real(&road_vrs, &q);
        car.check(status, "fmi2SetReal(q1..q4)")?;
        if let Some((c, inputs, _)) = control.as_mut() {
            let status = car.set_real(&valve_vrs, &valves);
            car.check(status, "fmi2SetReal(valves)")?;
            let status = c.set_real(inputs, &sensors);
            c.check(status, "fmi2SetReal(sensors)")?;
        }
        let status = car.do_step(t, h);
        car.check(status, format_args!("VehicleCargo: fmi2DoStep at t = {t}"))?;
        wheels.step(t, h)?;
        if let Some((c, _, valve_outputs)) = control.as_mut() {
            let status = c.do_step(t, h);
            c.check(status, format_args!("ValveController: fmi2DoStep at t = {t}"))?;
            let status = c.get_real(valve_outputs, &mut valves);
            c.check(status, "fmi2GetReal(valves)")?;
        }
        let status = car.get_real(&sensor_vrs, &mut sensors);
        car.check(status, "fmi2GetReal(sensors)")?;
        let status = car.get_real(&record_vrs, &mut outputs);
        car.check(status, "fmi2GetReal(outputs)")?;
        q = wheels.at(times[k + 1])?;
    }
    keep(&outputs, &valves, &q);
    let names = record.iter().chain(&VALVES).chain(&ROAD).map(|name| name.to_string()).collect();
    Ok(Trace { step: run.step, times, names, columns })
}

#[cfg(test)]
mod tests {
    use super::Clock;

    #[test]
    fn each_clock_counts_as_its_master_does() {
        let (h, n) = (0.0025, 4000);
        let (multiples, steps) = Clock::Multiples.points(h, n);
        assert_eq!((multiples[3], multiples[n], steps[n - 1]), (3.0 * h, 10.0, h));
        // fmpy adds the steps up: the sum drifts from k·h by rounding, never by a step.
        let (sum, steps) = Clock::Sum.points(h, n);
        assert_eq!((sum[1], sum[2], steps.len()), (h, h + h, n));
        assert!(sum[n] != 10.0 && (sum[n] - 10.0).abs() < 1e-11, "{}", sum[n]);
        // libcosim: whole nanoseconds, so t_n is 10 s exactly and a step is h only to an ulp of t.
        let (ns, steps) = Clock::Nanoseconds.points(h, n);
        assert_eq!((ns[n], ns[400], steps.len()), (10.0, 1.0, n));
        assert!(steps.iter().all(|&s| (s - h).abs() < 2e-15) && steps.iter().filter(|&&s| s != h).count() > n / 2);
    }
}
