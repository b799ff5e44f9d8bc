//! A fixed-step co-simulation master over the FMUs' C ABI: the Rust `road` crate drives
//! VehicleCargo, and ValveController, when there is one, closes the loop over its rear valves,
//! exchanging values exactly as the SSP masters do with `target/ssp/semi_active.ssp` (Jacobi;
//! studies/loop_system.py shows fmpy and libcosim doing so, bit for bit):
//!
//! - start (libcosim's): VehicleCargo is initialized on the road under it, q(t_0), so it starts at
//!   equilibrium there; ValveController is initialized with the truck's sensors at t_0 (its inputs
//!   are the VehicleCargo outputs of the same names), and its first command is passed to the truck;
//! - step k, from t_k = k·h: VehicleCargo holds q(t_k) and the command read after step k − 1 (the
//!   first command for k = 0), ValveController holds the truck's sensors at t_k; both step; then the
//!   truck's sensors at t_k+1 and the controller's command for the sensors of t_k move along.
//!
//! ValveController's valves depend directly on its inputs, but the command VehicleCargo holds from
//! t_k+1 is the one for the sensors of t_k: the loop has one communication step of pure delay,
//! as in both SSP masters (docs/systems.md, "The closed semi-active loop"). fmpy differs from this only over
//! its first step (q = 0, closed valves, zero sensors), which this master does not copy.
//!
//! The road is a function of distance, the front axle at speed·t_k (RoadProfile adds the steps
//! up instead: the same road to an ulp of the distance).

use std::path::Path;

use crate::archive::{self, FmuCrate, Platform};
use crate::host::{Instance, Library};
use crate::Result;
use road::{Profile, Road, RoadClass};

/// ValveController's inputs: the VehicleCargo outputs of the same names.
pub const SENSORS: [&str; 6] = ["h_rl", "h_rr", "h_rl_vel", "h_rr_vel", "body_rl_z_vel", "body_rr_z_vel"];

/// ValveController's outputs and VehicleCargo's valve inputs.
pub const VALVES: [&str; 2] = ["valve_rl", "valve_rr"];

/// The road inputs of VehicleCargo.
const ROAD: [&str; 4] = ["q1", "q2", "q3", "q4"];

/// A loaded FMU binary and its variable table.
pub struct Fmu {
    library: Library,
    guid: String,
    name: String,
    variables: Vec<(String, u32)>,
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
        Ok(Fmu { library: Library::load(binary)?, guid, name, variables })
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
}

/// One run: the road, the start values of each FMU, the step and the number of steps.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    pub class: RoadClass,
    pub speed: f64,
    pub seed: u64,
    pub truck: Vec<(&'static str, Value)>,
    /// ValveController's start values, or `None` for the truck alone (its valves at their start
    /// values).
    pub controller: Option<Vec<(&'static str, Value)>>,
    pub step: f64,
    pub steps: usize,
}

/// What a run recorded at t_0 … t_n: VehicleCargo's outputs `names` and, under `VALVES`, the
/// valves the truck holds from each point (for t_n, the command read after the last step).
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    pub step: f64,
    pub names: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

impl Trace {
    pub fn column(&self, name: &str) -> &[f64] {
        let at = self.names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name:?}"));
        &self.columns[at]
    }

    /// t_k for every row.
    pub fn times(&self) -> Vec<f64> {
        (0..self.columns[0].len()).map(|k| k as f64 * self.step).collect()
    }
}

/// One instance with its start values set and initialized; `inputs` are set in initialization
/// mode.
fn initialized<'lib>(
    fmu: &'lib Fmu,
    starts: &[(&str, Value)],
    stop: f64,
    inputs: impl FnOnce(&mut Instance<'lib>) -> Result<()>,
) -> Result<Instance<'lib>> {
    let mut instance = fmu.instantiate(&fmu.name)?;
    for &(name, value) in starts {
        fmu.set_start(&mut instance, name, value)?;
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

/// Runs `run` with `truck` (VehicleCargo) and, when `run.controller` says so, `controller`
/// (ValveController), recording the truck's outputs `record`.
pub fn simulate(truck: &Fmu, controller: Option<&Fmu>, run: &Run, record: &[&str]) -> Result<Trace> {
    let (h, n) = (run.step, run.steps);
    let stop = n as f64 * h;
    let (road_vrs, valve_vrs, sensor_vrs, record_vrs) =
        (truck.vrs(&ROAD)?, truck.vrs(&VALVES)?, truck.vrs(&SENSORS)?, truck.vrs(record)?);
    let mut road = None;
    let mut car = initialized(truck, &run.truck, stop, |car| {
        let mut axles = [0.0; 2];
        let status = car.get_real(&truck.vrs(&["L1", "L2"])?, &mut axles);
        car.check(status, "fmi2GetReal(L1, L2)")?;
        let mut profile = Road::new(Profile::new(run.class, run.seed, 0.0), Vec::new(), axles.iter().sum());
        let status = car.set_real(&road_vrs, &profile.wheels(0.0));
        road = Some(profile);
        car.check(status, "fmi2SetReal(q1..q4)")
    })?;
    let mut road = road.expect("set during initialization");
    let mut sensors = [0.0; SENSORS.len()];
    let status = car.get_real(&sensor_vrs, &mut sensors);
    car.check(status, "fmi2GetReal(sensors)")?;

    // The controller, started on the truck's sensors at t_0, and its first command.
    let mut valves = [0.0; VALVES.len()];
    let mut control = match (controller, &run.controller) {
        (Some(fmu), Some(starts)) => {
            let (inputs, outputs) = (fmu.vrs(&SENSORS)?, fmu.vrs(&VALVES)?);
            let instance = initialized(fmu, starts, stop, |c| {
                let status = c.set_real(&inputs, &sensors);
                c.check(status, "fmi2SetReal(sensors)")
            })?;
            let status = instance.get_real(&outputs, &mut valves);
            instance.check(status, "fmi2GetReal(valves)")?;
            Some((instance, inputs, outputs))
        }
        (None, Some(_)) => return Err("the run has a controller's start values but no controller".into()),
        (_, None) => {
            let status = car.get_real(&valve_vrs, &mut valves);
            car.check(status, "fmi2GetReal(valves)")?;
            None
        }
    };

    let mut columns = vec![Vec::with_capacity(n + 1); record.len() + VALVES.len()];
    let mut outputs = vec![0.0; record.len()];
    let mut keep = |outputs: &[f64], valves: &[f64]| {
        columns.iter_mut().zip(outputs.iter().chain(valves)).for_each(|(column, &x)| column.push(x));
    };
    let status = car.get_real(&record_vrs, &mut outputs);
    car.check(status, "fmi2GetReal(outputs)")?;
    for k in 0..n {
        keep(&outputs, &valves);
        let t = k as f64 * h;
        let status = car.set_real(&road_vrs, &road.wheels(run.speed * t));
        car.check(status, "fmi2SetReal(q1..q4)")?;
        if let Some((c, inputs, _)) = control.as_mut() {
            let status = car.set_real(&valve_vrs, &valves);
            car.check(status, "fmi2SetReal(valves)")?;
            let status = c.set_real(inputs, &sensors);
            c.check(status, "fmi2SetReal(sensors)")?;
        }
        let status = car.do_step(t, h);
        car.check(status, format_args!("VehicleCargo: fmi2DoStep at t = {t}"))?;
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
    }
    keep(&outputs, &valves);
    let names = record.iter().chain(&VALVES).map(|name| name.to_string()).collect();
    Ok(Trace { step: h, names, columns })
}
