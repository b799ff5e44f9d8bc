//! The benchmarks that take turns in every repetition: the floor, the model's Rust step, C-ABI
//! steps per suspension and integrator, and steps that need a new discretization.

use super::c_abi::{new_discretization, running, stepping, Extra, Novelty};
use super::floor::{exact_product, floor, floor_by_columns, floor_by_rows, model_step, native_floor};
use super::sampling::{samples, Batch};
use crate::host::Library;
use crate::model::Suspension;
use crate::Result;

/// The benchmarks that take turns in every repetition, and their samples.
pub(super) struct Timings {
    names: Vec<&'static str>,
    samples: Vec<Vec<f64>>,
    /// The vector width of the native floor, when this CPU has a wider one than the baseline.
    pub(super) native: Option<&'static str>,
}

pub(super) const FLOOR_COLUMNS: &str = "floor by columns";
pub(super) const FLOOR_ROWS: &str = "floor by rows";
pub(super) const FLOOR_NATIVE: &str = "floor by columns, native";
pub(super) const MODEL: &str = "model in Rust";
pub(super) const EXACT_PRODUCT: &str = "the exact step's product";
pub(super) const NEW_STEP_SIZE: &str = "new step size";
pub(super) const NEW_RF: &str = "new RF";
pub(super) const NEW_RF_RK4: &str = "new RF, rk4";
pub(super) const NEW_VALVE: &str = "new valve opening";
pub(super) const SAME_RF: &str = "same RF every step";
pub(super) const SWITCHED_VALVES: &str = "valves switched every step";
/// The C-ABI steps: name in the table, rear suspension, integrator.
pub(super) const C_ABI_STEPS: [(&str, Suspension, i32); 3] = [
    ("exact, air (32 states)", Suspension::Air, 1),
    ("exact, leaf (28 states)", Suspension::Leaf, 1),
    ("rk4, air (32 states)", Suspension::Air, 2),
];

/// The nonlinear mode's steps through the C ABI (air): name in the table, integrator.
pub(super) const NONLINEAR_STEPS: [(&str, i32); 2] =
    [("nonlinear, adaptive (rtol 1e-6), air", 3), ("nonlinear, rk4 (2.5 ms), air", 2)];

impl Timings {
    pub(super) fn measure(library: &Library, guid: &str, road: &[[f64; 4]], repetitions: usize) -> Result<Timings> {
        let mut batches: Vec<(&'static str, Batch)> = vec![
            (FLOOR_COLUMNS, floor(road, floor_by_columns)),
            (FLOOR_ROWS, floor(road, floor_by_rows)),
            (EXACT_PRODUCT, exact_product(road)?),
            (MODEL, model_step(road)?),
        ];
        let native = native_floor();
        if let Some((_, kernel)) = native {
            batches.push((FLOOR_NATIVE, floor(road, kernel)));
        }
        let plain = C_ABI_STEPS.map(|(name, suspension, integrator)| (name, suspension, integrator, Extra::Nothing));
        let ports = [
            (SAME_RF, Suspension::Air, 1, Extra::SameRf),
            (SWITCHED_VALVES, Suspension::Air, 1, Extra::SwitchedValves),
        ];
        for (name, suspension, integrator, extra) in plain.into_iter().chain(ports) {
            let mut batch = stepping(running(library, guid, suspension, (integrator, 1))?, road, extra);
            batch(2)?; // the first steps build the discretizations
            batches.push((name, batch));
        }
        for (name, integrator) in NONLINEAR_STEPS {
            let mut batch = stepping(running(library, guid, Suspension::Air, (integrator, 2))?, road, Extra::Nothing);
            batch(2)?;
            batches.push((name, batch));
        }
        let novel = [
            (NEW_STEP_SIZE, Novelty::StepSize, 1),
            (NEW_RF, Novelty::Rf, 1),
            (NEW_RF_RK4, Novelty::Rf, 2),
            (NEW_VALVE, Novelty::Valve, 1),
        ];
        for (name, novelty, integrator) in novel {
            let fmu = running(library, guid, Suspension::Air, (integrator, 1))?;
            batches.push((name, new_discretization(fmu, road, novelty)));
        }
        let (names, mut batches): (Vec<_>, Vec<_>) = batches.into_iter().unzip();
        Ok(Timings { names, samples: samples(&mut batches, repetitions)?, native: native.map(|(name, _)| name) })
    }

    pub(super) fn of(&self, name: &str) -> &[f64] {
        let i = self.names.iter().position(|n| *n == name).expect("a benchmark of that name");
        &self.samples[i]
    }

    /// The faster of benchmarks `a` and `b` in each repetition.
    fn faster(&self, a: &str, b: &str) -> Vec<f64> {
        self.of(a).iter().zip(self.of(b)).map(|(a, b)| a.min(*b)).collect()
    }

    /// The floor of each repetition: the faster of the two plain forms.
    pub(super) fn floor(&self) -> Vec<f64> {
        self.faster(FLOOR_COLUMNS, FLOOR_ROWS)
    }

    /// The native floor of each repetition, when there is one: the faster of the plain form
    /// compiled for the FMU's path and the FMU's own product, the same arithmetic, so that the
    /// compiler's choices for one of them cannot raise the floor (they once doubled it).
    pub(super) fn native_floor(&self) -> Option<Vec<f64>> {
        self.native.map(|_| self.faster(FLOOR_NATIVE, EXACT_PRODUCT))
    }
}
