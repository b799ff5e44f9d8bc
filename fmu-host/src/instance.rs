//! Creating an instance and moving it through the FMI 2.0 life cycle: instantiate (also with
//! the malformed arguments tests need), setup, initialization, terminate, reset, logging.

use std::ffi::{c_char, c_int, CString};
use std::fmt;

use super::{Callbacks, FmuType, Instance, Library, LogRecord, RawInstance, Status};
use crate::Result;

/// The arguments of fmi2Instantiate, including ones a well-behaved importer never passes.
#[derive(Debug, Clone, Copy)]
pub struct Instantiation<'a> {
    pub name: Option<&'a str>,
    pub fmu_type: FmuType,
    pub guid: &'a str,
    pub callbacks: Callbacks,
    pub logging_on: bool,
}

/// fmi2Instantiate returned NULL; `log` holds what the FMU said about it.
#[derive(Debug)]
pub struct Rejected {
    pub log: Vec<LogRecord>,
}

impl fmt::Display for Rejected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "fmi2Instantiate returned NULL")?;
        self.log.iter().try_for_each(|record| write!(f, "\n  {:?}: {}", record.status, record.message))
    }
}

impl std::error::Error for Rejected {}

impl<'lib> Instance<'lib> {
    /// A Co-Simulation instance with complete callbacks, as an importer creates it.
    pub fn instantiate(
        library: &'lib Library,
        name: &str,
        guid: &str,
        logging_on: bool,
    ) -> std::result::Result<Instance<'lib>, Rejected> {
        Instance::instantiate_with(
            library,
            &Instantiation {
                name: Some(name),
                fmu_type: FmuType::CoSimulation,
                guid,
                callbacks: Callbacks::Complete,
                logging_on,
            },
        )
    }

    /// fmi2Instantiate with arbitrary arguments (`RawInstance::instantiate_with`).
    pub fn instantiate_with(
        library: &'lib Library,
        arguments: &Instantiation,
    ) -> std::result::Result<Instance<'lib>, Rejected> {
        match RawInstance::instantiate_with(library.api, arguments) {
            Ok(raw) => Ok(Instance { library, raw, printed: Default::default() }),
            Err(log) => Err(Rejected { log }),
        }
    }

    /// Everything the FMU logged for this instance so far.
    pub fn log(&self) -> Vec<LogRecord> {
        self.raw.log()
    }

    /// `Ok` for fmi2OK, and for fmi2Warning after printing the FMU's new warnings to stderr (the
    /// call did its work, as the standard says; the user should still read why); else an
    /// error naming `call` with what the FMU logged. `call` is only formatted when not fmi2OK,
    /// so that checking costs a stepping loop nothing.
    pub fn check(&self, status: Status, call: impl fmt::Display) -> Result<()> {
        if status == Status::Ok {
            return Ok(());
        }
        if status == Status::Warning {
            let log = self.log();
            for record in log[self.printed.get().min(log.len())..].iter().filter(|r| r.status == Status::Warning) {
                eprintln!("warning from {}: {}", record.instance_name, record.message);
            }
            self.printed.set(log.len());
            return Ok(());
        }
        let log: Vec<String> = self.log().into_iter().map(|record| record.message).collect();
        Err(format!("{call} returned {status:?}; the FMU logged: {}", log.join(" | ")).into())
    }

    /// fmi2SetupExperiment; `None` leaves tolerance or stop time undefined.
    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        // SAFETY: a live component; plain values.
        Status::from_raw(unsafe {
            (self.library.api.setup_experiment)(
                self.raw.c,
                c_int::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        })
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.library.api.enter_initialization_mode)(self.raw.c) })
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.library.api.exit_initialization_mode)(self.raw.c) })
    }

    pub fn terminate(&mut self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.library.api.terminate)(self.raw.c) })
    }

    pub fn reset(&mut self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.library.api.reset)(self.raw.c) })
    }

    /// fmi2SetDebugLogging; no categories means every category.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let owned: Vec<CString> =
            categories.iter().map(|name| CString::new(*name).expect("category names have no NUL")).collect();
        let pointers: Vec<*const c_char> = owned.iter().map(|name| name.as_ptr()).collect();
        // SAFETY: `pointers` holds pointers.len() C strings that live through the call.
        Status::from_raw(unsafe {
            (self.library.api.set_debug_logging)(self.raw.c, c_int::from(on), pointers.len(), pointers.as_ptr())
        })
    }
}
