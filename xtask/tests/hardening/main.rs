//! Hostile input and hard use, through the real debug cdylib (dlopen): NULL and foreign
//! components, NULL arrays, unknown and mistyped value references, non-finite and out-of-range
//! values, bad step sizes, hostile serialized states, printf directives, calls after an error;
//! instantiate/free and load/unload cycles without memory growth; eight threads against eight
//! sequential runs; long runs and the whole parameter ranges with both integrators; and the
//! inputs the fuzzers found (fuzz/regressions/, replayed here).
//!
//! The raw C entry points come from `xtask::host::raw` (the safe `Instance` cannot pass a NULL
//! array or a foreign pointer). Every bug these tests and the fuzzers found
//! (K1–K9) is listed in docs/robustness.md with the test here that pins it.
//!
//! `HARDENING_LONG=1` runs the long versions (10,000 instantiate/free and 1,000 load/unload
//! cycles, a one-hour run at the default step, the full parameter grid).

#[path = "../common/mod.rs"]
mod common;
#[path = "../common/raw_fmu.rs"]
mod raw_fmu;

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;
use std::ptr;
use std::sync::OnceLock;

use vehicle_cargo::fmi::{Causality, ValueType};
use vehicle_cargo::package::{GUID, VARIABLES};
use xtask::host::raw::{self, is_loaded, Api, CallbackFunctions as Callbacks, Component, FmuStatePointer as State};
use xtask::model::{vr, INPUTS, OUTPUTS};

use raw_fmu::{RawFmu, ERROR, OK, WARNING};
use xtask::host::{log, Log, Status};

/// The communication step of the default experiment.
const H: f64 = 0.0025;

fn long() -> bool {
    std::env::var_os("HARDENING_LONG").is_some_and(|v| v != "0")
}

// ---------------------------------------------------------------------------------------------
// The raw C API.

/// dlopens the library at `path`; the handle is for dlclose.
fn load(path: &Path) -> (*mut c_void, Api) {
    raw::open(path).unwrap_or_else(|error| panic!("{error}"))
}

/// The library, loaded once for the tests that do not unload it.
fn api() -> Api {
    static API: OnceLock<Api> = OnceLock::new();
    *API.get_or_init(|| load(common::cdylib()).1)
}

/// A VehicleCargo instance: the shared raw one with this model's initialization.
struct Fmu(RawFmu);

impl std::ops::Deref for Fmu {
    type Target = RawFmu;
    fn deref(&self) -> &RawFmu {
        &self.0
    }
}

impl Fmu {
    fn new(name: &str) -> Fmu {
        Fmu::with(api(), name)
    }

    fn with(api: Api, name: &str) -> Fmu {
        Fmu::with_guid(api, name, GUID)
    }

    /// An instance of whichever FMU `api` is, by its GUID.
    fn with_guid(api: Api, name: &str, guid: &str) -> Fmu {
        Fmu::of_type(api, name, guid, 1)
    }

    /// A Model Exchange instance of VehicleCargo.
    fn model_exchange(name: &str) -> Fmu {
        Fmu::of_type(api(), name, GUID, 0)
    }

    /// An instance of `fmu_type` (fmi2ModelExchange = 0, fmi2CoSimulation = 1).
    fn of_type(api: Api, name: &str, guid: &str, fmu_type: c_int) -> Fmu {
        Fmu(RawFmu::of_type(api, name, guid, fmu_type))
    }

    #[track_caller]
    fn reals(&self, vrs: &[u32]) -> Vec<f64> {
        let (s, values) = self.get_real(vrs);
        assert_eq!(s, OK, "fmi2GetReal: {:#?}", self.log());
        values
    }

    /// Instantiated → StepComplete at t = 0 (no stop time) with road offsets `q`.
    #[track_caller]
    fn initialize(&self, q: [f64; 4]) {
        self.enter_initialization();
        assert_eq!(self.set_real(&INPUTS.map(vr), &q), OK);
        assert_eq!(self.call(self.api.exit_initialization_mode), OK, "{:#?}", self.log());
    }

    fn exit_initialization(&self) -> c_int {
        self.enter_initialization();
        self.call(self.api.exit_initialization_mode)
    }
}

fn variable(vr: u32) -> &'static vehicle_cargo::fmi::Variable {
    &VARIABLES[vr as usize]
}

fn real_parameters() -> impl Iterator<Item = &'static vehicle_cargo::fmi::Variable> {
    VARIABLES.iter().filter(|v| v.causality == Causality::Parameter && v.value_type == ValueType::Real)
}

/// Outputs, locals and calculated parameters.
fn observed() -> Vec<u32> {
    VARIABLES
        .iter()
        .filter(|v| matches!(v.causality, Causality::Output | Causality::Local | Causality::CalculatedParameter))
        .map(|v| v.vr)
        .collect()
}

/// A bumpy, asymmetric road.
fn road(t: f64) -> [f64; 4] {
    let wave = |a: f64, hz: f64, phase: f64| a * (2.0 * std::f64::consts::PI * hz * t + phase).sin();
    [wave(0.01, 1.3, 0.0), wave(0.008, 2.1, 1.0), wave(0.01, 1.7, -2.0), wave(0.006, 2.9, -1.0) + 0.005]
}

/// Every number written in `text`, for range messages.
fn numbers(text: &str) -> Vec<f64> {
    text.split(|c: char| !(c.is_ascii_digit() || ".eE+-".contains(c)))
        .filter_map(|word| word.trim_matches(|c: char| ".eE+".contains(c)).parse::<f64>().ok())
        .collect()
}

fn mentions_number(text: &str, value: f64) -> bool {
    numbers(text).iter().any(|n| (n - value).abs() <= 1e-9 * value.abs().max(1e-300))
}

mod cycles;
mod messages;
mod model_exchange;
mod numerics;
mod pointers;
mod regressions;
mod states;
mod threads;
mod values;

use pointers::call_everything;
use states::{layout, running_blob, Blob};
