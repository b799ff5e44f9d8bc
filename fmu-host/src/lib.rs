//! The repository's one FMU host: it dlopens an FMU binary (or takes the entry points an
//! in-process rlib exports, as the fuzz targets do) and drives its C ABI the way an importer
//! does, so the run engine, `simulate`, `bench`, the C-API tests and the fuzz harness all
//! exercise the library through the same symbol tables, callbacks and log capture.
//!
//! This file holds the types the C ABI talks in and the two handles, `Library` and `Instance`;
//! the calls on an instance are grouped by what they are for in the files below it (their
//! `impl` blocks see the private fields declared here).

pub mod fmi3;
mod instance;
pub mod log;
mod model_exchange;
#[macro_use]
pub mod raw;
pub mod raw3;
mod raw_instance;
mod state;
mod step;
mod values;

use std::ffi::{c_int, c_void};
use std::path::Path;

pub use instance::{Instantiation, Rejected};
pub use log::{Log, LogRecord};
use raw::{text, Api, FmuStatePointer, ModelExchangeApi};
pub use raw::{EventInfo, FMI2_FUNCTIONS, FMI2_ME_FUNCTIONS};
pub use raw_instance::{RawInstance, RawInstance3};

/// Failures are reported as text for a person; no caller matches on error kinds.
pub type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// fmi2Status; `Invalid` keeps a value outside the standard's range instead of hiding it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[must_use]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    Invalid(i32),
}

impl Status {
    /// The status an FMI 2.0 or 3.0 call returned (both standards number them alike).
    pub fn from_raw(raw: c_int) -> Status {
        match raw {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            other => Status::Invalid(other),
        }
    }
}

/// fmi2Type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmuType {
    ModelExchange = 0,
    CoSimulation = 1,
}

/// fmi2StatusKind, the question of fmi2Get*Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus = 0,
    PendingStatus = 1,
    LastSuccessfulTime = 2,
    Terminated = 3,
}

/// Which callbacks fmi2Instantiate gets: tests also need the malformed variants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Callbacks {
    Complete,
    WithoutLogger,
    Null,
}

/// An FMU state saved by fmi2GetFMUstate (or made by fmi2DeSerializeFMUstate). It belongs to
/// the instance that made it: hand it back to that instance's `free_fmu_state`, or it leaks.
#[derive(Debug)]
pub struct FmuState(FmuStatePointer);

/// A loaded FMU binary; dlclose when dropped (instances borrow it, so they go first).
pub struct Library {
    handle: *mut c_void,
    api: Api,
    /// Model Exchange's functions, if the binary offers them.
    me: Option<ModelExchangeApi>,
}

impl Library {
    /// dlopens `path` and resolves every function of `FMI2_FUNCTIONS` (and of
    /// `FMI2_ME_FUNCTIONS` when it has them).
    pub fn load(path: &Path) -> Result<Library> {
        let (handle, api) = raw::open(path)?;
        // SAFETY: `handle` is live; the Library closes it last.
        Ok(Library { handle, api, me: unsafe { raw::model_exchange(handle) } })
    }

    /// Model Exchange's entry points, None for a Co-Simulation-only binary.
    pub fn model_exchange(&self) -> Option<&ModelExchangeApi> {
        self.me.as_ref()
    }

    /// fmi2GetTypesPlatform.
    pub fn types_platform(&self) -> String {
        // SAFETY: the function takes no arguments and returns a static C string.
        unsafe { text((self.api.get_types_platform)()) }
    }

    /// fmi2GetVersion.
    pub fn version(&self) -> String {
        // SAFETY: as for types_platform.
        unsafe { text((self.api.get_version)()) }
    }
}

impl Drop for Library {
    fn drop(&mut self) {
        // SAFETY: every Instance borrows the Library, so none is alive here.
        unsafe { libc::dlclose(self.handle) };
    }
}

/// One FMU instance; fmi2FreeInstance when dropped.
pub struct Instance<'lib> {
    library: &'lib Library,
    /// The component with its callbacks and log (it frees the component when dropped).
    raw: RawInstance,
    /// How many of the log's records `check` has printed (each warning is printed once).
    printed: std::cell::Cell<usize>,
}
