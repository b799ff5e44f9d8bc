//! Running a case on an instance of the FMU, the instance reused (fmi2Reset) from run to run.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use std::rc::Rc;

use super::analysis::Basics;
use super::roads::Roads;
use super::spectral::Spectral;
use super::{Case, Hold, Inputs, OutputMetrics};
use crate::cosim::Fmu;
use crate::host::Instance;
use crate::Result;
use road::Coherence;
use vehicle_cargo::model::range::Condition;

/// VehicleCargo's output saying which conditions of its mode's range fail (a bit set).
const OUT_OF_RANGE: &str = "out_of_range";

/// The road inputs of an FMU driven by the engine.
const ROAD: [&str; 4] = ["q1", "q2", "q3", "q4"];

/// What a run hands back.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Outcome {
    /// The values the case's copies set, `(parameter, value)`.
    pub copied: Vec<(String, f64)>,
    /// The outputs after initialization (at t_0).
    pub initial: Vec<f64>,
    /// Per output, over the steps after the warm-up.
    pub metrics: Vec<OutputMetrics>,
    /// With `keep_series`: per output, its value after every step (t_1 … t_n).
    pub columns: Vec<Vec<f64>>,
    /// With `keep_series`: the inputs held over every step, and q(t_n) last (n + 1 rows).
    pub inputs: Vec<[f64; 4]>,
    /// Wall time of the run in the engine (instance, road, stepping, metrics), s.
    pub seconds: f64,
    /// Of `seconds`: making the road's inputs (nothing for a road the engine kept), and
    /// reducing the outputs after the steps (PSDs, comfort figures).
    pub road_seconds: f64,
    pub metrics_seconds: f64,
    /// Which run of its instance this was (1: a new instance; more: after fmi2Reset).
    pub instance_run: usize,
    /// For an FMU with `out_of_range`: the share of the steps after the warm-up at which its
    /// mode did not hold, first any condition, then each of [`Condition::ALL`].
    pub out_of_range: Option<OutOfRange>,
}

/// The shares of time out of the model's range (0 … 1), from `out_of_range` after every step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OutOfRange {
    pub any: f64,
    /// `(condition name, share)` in the order of [`Condition::ALL`].
    pub conditions: Vec<(&'static str, f64)>,
}

/// How many steps after the warm-up were out of the model's range, in all and per condition,
/// counted as `out_of_range` is read after each step.
#[derive(Debug, Clone, Copy, Default)]
struct RangeCounts {
    steps: usize,
    any: usize,
    each: [usize; Condition::ALL.len()],
}

impl RangeCounts {
    fn add(&mut self, code: f64) {
        self.steps += 1;
        self.any += usize::from(code != 0.0);
        for (count, condition) in self.each.iter_mut().zip(Condition::ALL) {
            *count += usize::from((code as u32) & condition.bit() != 0);
        }
    }

    fn shares(&self) -> OutOfRange {
        let share = |n: usize| if self.steps == 0 { f64::NAN } else { n as f64 / self.steps as f64 };
        OutOfRange {
            any: share(self.any),
            conditions: Condition::ALL.iter().zip(self.each).map(|(c, n)| (c.name(), share(n))).collect(),
        }
    }
}

/// An FMU loaded once and the instance its runs share.
pub struct Engine<'fmu> {
    fmu: &'fmu Fmu,
    instance: Option<Instance<'fmu>>,
    /// Runs on the current instance (the first needs no fmi2Reset).
    runs: usize,
    roads: Roads,
    spectral: Spectral,
}

/// The FMU extracted at `dir` (modelDescription.xml and binaries/linux64/*.so), loaded.
pub fn load_extracted(dir: &Path) -> Result<Fmu> {
    let model_description = fs::read_to_string(dir.join("modelDescription.xml"))
        .map_err(|error| format!("{}: no modelDescription.xml: {error}", dir.display()))?;
    let binaries = dir.join("binaries").join("linux64");
    let binary: Option<PathBuf> = fs::read_dir(&binaries)
        .map_err(|error| format!("{}: {error}", binaries.display()))?
        .filter_map(|entry| entry.ok().map(|entry| entry.path()))
        .find(|path| path.extension().is_some_and(|ext| ext == "so"));
    let binary = binary.ok_or_else(|| format!("{}: no .so", binaries.display()))?;
    Fmu::load(&binary, &model_description)
}

impl<'fmu> Engine<'fmu> {
    pub fn new(fmu: &'fmu Fmu) -> Engine<'fmu> {
        Engine { fmu, instance: None, runs: 0, roads: Roads::default(), spectral: Spectral::default() }
    }

    /// Runs `case` (a spectral one on a Model Exchange instance of its own); an instance that
    /// failed is freed, and the next run gets a new one.
    pub fn run(&mut self, case: &Case) -> Result<Outcome> {
        if case.spectral {
            return self.spectral.run(self.fmu, case);
        }
        let result = self.run_on_instance(case);
        if result.is_err() {
            self.instance = None;
        }
        result
    }

    /// A clean instance: the current one after fmi2Reset, or a new one.
    fn fresh(&mut self) -> Result<()> {
        if let Some(instance) = self.instance.as_mut().filter(|_| self.runs > 0) {
            if instance.reset() != crate::host::Status::Ok {
                self.instance = None;
            }
        }
        if self.instance.is_none() {
            self.instance = Some(self.fmu.instantiate("engine")?);
            self.runs = 0;
        }
        self.runs += 1;
        Ok(())
    }

    fn run_on_instance(&mut self, case: &Case) -> Result<Outcome> {
        let fmu = self.fmu;
        if !(case.step.is_finite() && case.step > 0.0) {
            return Err(format!("step {} is not positive", case.step).into());
        }
        let outputs: Vec<&str> = case.outputs.iter().map(String::as_str).collect();
        let started = Instant::now();
        let inputs: &[&str] = if case.inputs == Inputs::None { &[] } else { &ROAD };
        let (road_vrs, mut output_vrs) = (fmu.vrs(inputs)?, fmu.vrs(&outputs)?);
        // Read with the outputs, last, after every step.
        let monitored = fmu.vrs(&[OUT_OF_RANGE]).ok();
        output_vrs.extend(monitored.iter().flatten());
        self.fresh()?;
        let (instance, roads) = (self.instance.as_mut().expect("made fresh"), &mut self.roads);
        let copied = enter_initialization(fmu, instance, case)?;
        let road_started = Instant::now();
        let source = InputSource::new(&case.inputs, case.hold, case.steps, case.step, roads, || {
            let mut axles = [0.0; 2];
            let status = instance.get_real(&fmu.vrs(&["L1", "L2"])?, &mut axles);
            instance.check(status, "fmi2GetReal(L1, L2)")?;
            Ok(axles[0] + axles[1])
        })?;
        let road_seconds = road_started.elapsed().as_secs_f64();
        let mut q = source.at(0);
        let status = instance.set_real(&road_vrs, &q[..road_vrs.len()]);
        instance.check(status, "fmi2SetReal(q1..q4)")?;
        let status = instance.exit_initialization_mode();
        instance.check(status, "fmi2ExitInitializationMode")?;
        let mut initial = vec![0.0; output_vrs.len()];
        let status = instance.get_real(&output_vrs, &mut initial);
        instance.check(status, "fmi2GetReal(outputs)")?;
        initial.truncate(outputs.len());

        let keep_inputs = case.keep_series || case.write_inputs.is_some();
        let mut held = Vec::with_capacity(if keep_inputs { case.steps + 1 } else { 0 });
        // Series only where they are needed; every output's basics summed as it comes.
        let keep_all = case.keep_series || case.write_series.is_some();
        let kept: Vec<usize> = (0..outputs.len()).filter(|&o| keep_all || case.analysis.needs_series(o)).collect();
        let mut columns: Vec<Vec<f64>> =
            (0..outputs.len()).map(|o| Vec::with_capacity(if kept.contains(&o) { case.steps } else { 0 })).collect();
        let mut basics = vec![Basics::default(); outputs.len()];
        let mut y = vec![0.0; output_vrs.len()];
        let mut range = RangeCounts::default();
        let orders = [1; 4];
        for k in 0..case.steps {
            let t = k as f64 * case.step;
            if k > 0 {
                q = source.at(k);
            }
            if keep_inputs {
                held.push(q);
            }
            let status = instance.set_real(&road_vrs, &q[..road_vrs.len()]);
            instance.check(status, format_args!("fmi2SetReal(q1..q4) at t = {t}"))?;
            if case.hold == Hold::Linear {
                let next = source.at(k + 1);
                let slopes: [f64; 4] = std::array::from_fn(|i| (next[i] - q[i]) / case.step);
                let n = road_vrs.len();
                let status = instance.set_real_input_derivatives(&road_vrs, &orders[..n], &slopes[..n]);
                instance.check(status, format_args!("fmi2SetRealInputDerivatives(q1..q4) at t = {t}"))?;
            }
            let status = instance.do_step(t, case.step);
            instance.check(status, format_args!("fmi2DoStep at t = {t}"))?;
            let status = instance.get_real(&output_vrs, &mut y);
            instance.check(status, format_args!("fmi2GetReal(outputs) at t = {}", t + case.step))?;
            for &o in &kept {
                columns[o].push(y[o]);
            }
            if k >= case.skip {
                basics.iter_mut().zip(&y).for_each(|(basics, &value)| basics.add(value));
                if monitored.is_some() {
                    range.add(y[outputs.len()]);
                }
            }
        }
        let status = instance.terminate();
        instance.check(status, "fmi2Terminate")?;
        if keep_inputs {
            held.push(source.at(case.steps));
        }
        if let Some(path) = &case.write_inputs {
            write_f64(path, held[..case.steps].iter().flatten())?;
        }
        if let Some(path) = &case.write_series {
            write_f64(path, (0..case.steps).flat_map(|k| columns.iter().map(move |column| &column[k])))?;
        }
        let metrics_started = Instant::now();
        let after: Vec<&[f64]> = columns.iter().map(|column| &column[case.skip.min(column.len())..]).collect();
        let metrics = case.analysis.reduce(&basics, &after, case.step);
        let out_of_range = monitored.map(|_| range.shares());
        if !case.keep_series {
            columns.clear();
            held.clear();
        }
        let metrics_seconds = metrics_started.elapsed().as_secs_f64();
        let seconds = started.elapsed().as_secs_f64();
        Ok(Outcome {
            copied,
            initial,
            metrics,
            columns,
            inputs: held,
            seconds,
            road_seconds,
            metrics_seconds,
            instance_run: self.runs,
            out_of_range,
        })
    }
}

/// Where a run's inputs come from: none, the road crate (the front axle at speed·t_k, from the
/// engine's kept roads) or a table.
enum InputSource<'a> {
    None,
    Road(Rc<Vec<[f64; 4]>>),
    Table(&'a [[f64; 4]]),
}

impl<'a> InputSource<'a> {
    fn new(
        inputs: &'a Inputs,
        hold: Hold,
        steps: usize,
        step: f64,
        roads: &mut Roads,
        wheelbase: impl FnOnce() -> Result<f64>,
    ) -> Result<InputSource<'a>> {
        Ok(match inputs {
            Inputs::None if hold == Hold::Linear => {
                return Err("hold linear moves the road inputs, and this case has none (no road or inputs line)".into())
            }
            Inputs::None => InputSource::None,
            Inputs::Road(spec) => {
                if !(spec.speed.is_finite() && spec.speed > 0.0) {
                    return Err(format!("road speed {} is not positive", spec.speed).into());
                }
                if let Coherence::Correlation(rho) = spec.coherence {
                    if !(0.0..=1.0).contains(&rho) {
                        return Err(format!("road correlation {rho} outside [0, 1]").into());
                    }
                }
                let wheelbase = match spec.wheelbase {
                    Some(wheelbase) => wheelbase,
                    None => wheelbase()?,
                };
                if !(wheelbase.is_finite() && wheelbase >= 0.0) {
                    return Err(format!("wheelbase {wheelbase} is not a length").into());
                }
                InputSource::Road(roads.inputs(spec, wheelbase, step, steps))
            }
            Inputs::Table(rows) => {
                // A linear hold's last step also needs the row at its end, t_n.
                let needed = if hold == Hold::Linear { steps + 1 } else { steps.max(1) };
                if rows.len() < needed {
                    let why = if hold == Hold::Linear { " (a linear hold needs the inputs at t_n too)" } else { "" };
                    return Err(format!("{} input rows for {steps} steps{why}", rows.len()).into());
                }
                InputSource::Table(rows)
            }
        })
    }

    /// The inputs at t_k; a table's last row stands for the time after its end.
    fn at(&self, k: usize) -> [f64; 4] {
        match self {
            InputSource::None => [0.0; 4],
            InputSource::Road(rows) => rows[k],
            InputSource::Table(rows) => rows[k.min(rows.len() - 1)],
        }
    }
}

/// `case`'s start values set on `instance`, the experiment set up at t = 0 and initialization
/// entered, then each copy's source read and set as its target's start: the copies made, by name.
/// The time-domain run and the spectral engine's linearization start every case this way.
pub(in crate::engine) fn enter_initialization(
    fmu: &Fmu,
    instance: &mut Instance,
    case: &Case,
) -> Result<Vec<(String, f64)>> {
    for (name, value) in &case.starts {
        fmu.set_start(instance, name, *value)?;
    }
    let status = instance.setup_experiment(None, 0.0, None);
    instance.check(status, "fmi2SetupExperiment")?;
    let status = instance.enter_initialization_mode();
    instance.check(status, "fmi2EnterInitializationMode")?;
    let mut copied = Vec::new();
    for (name, source) in &case.copies {
        let mut value = [0.0];
        let status = instance.get_real(&fmu.vrs(&[source])?, &mut value);
        instance.check(status, format_args!("fmi2GetReal({source})"))?;
        fmu.set_start(instance, name, crate::cosim::Value::Real(value[0]))?;
        copied.push((name.clone(), value[0]));
    }
    Ok(copied)
}

/// `values` as little-endian f64, one after the other.
fn write_f64<'v>(path: &Path, values: impl Iterator<Item = &'v f64>) -> Result<()> {
    let mut file = std::io::BufWriter::new(fs::File::create(path)?);
    for value in values {
        file.write_all(&value.to_le_bytes())?;
    }
    Ok(file.flush()?)
}
