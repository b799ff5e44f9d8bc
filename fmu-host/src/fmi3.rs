//! A small FMI 3.0 Co-Simulation host over `raw3::Api3`, for tasks that run a packed FMI 3.0
//! archive the way an importer does (the FMI 3.0 tests call `Api3` directly, in any order).

use std::ffi::{c_char, c_void, CString};
use std::path::Path;
use std::sync::{Mutex, PoisonError};

use super::raw::{self, text};
use super::raw3::{self, Api3};
use crate::Result;

const OK: i32 = 0;
const WARNING: i32 = 1;

type Messages = Mutex<Vec<String>>;

/// fmi3LogMessageCallback: the environment is the instance's boxed `Messages`.
extern "C" fn record(env: *mut c_void, _status: i32, _category: *const c_char, message: *const c_char) {
    // SAFETY: the only environment registered is an instance's `Messages`, which outlives it;
    // the message is a C string or NULL.
    let (messages, message) = unsafe { (&*(env as *const Messages), text(message)) };
    messages.lock().unwrap_or_else(PoisonError::into_inner).push(message);
}

/// A loaded FMU binary's FMI 3.0 entry points; dlclose when dropped (instances borrow it).
pub struct Library3 {
    handle: *mut c_void,
    api: Api3,
}

impl Library3 {
    pub fn load(path: &Path) -> Result<Library3> {
        let (handle, api) = raw::open_with::<Api3>(path)?;
        Ok(Library3 { handle, api })
    }
}

impl Drop for Library3 {
    fn drop(&mut self) {
        // SAFETY: every Instance3 borrows the library, so none is alive here.
        unsafe { libc::dlclose(self.handle) };
    }
}

/// A Co-Simulation instance (no event mode, no early return); fmi3FreeInstance when dropped.
pub struct Instance3<'lib> {
    library: &'lib Library3,
    instance: raw3::Instance,
    log: Box<Messages>,
}

impl<'lib> Instance3<'lib> {
    /// fmi3InstantiateCoSimulation with logging off, or what the FMU logged about refusing.
    pub fn co_simulation(library: &'lib Library3, name: &str, token: &str) -> Result<Instance3<'lib>> {
        let log: Box<Messages> = Box::default();
        let (name, token) = (CString::new(name)?, CString::new(token)?);
        let env = &*log as *const Messages as *mut c_void;
        // SAFETY: C strings; the log outlives the instance.
        let instance = unsafe { library.api.co_simulation(&name, &token, false, false, env, Some(record)) };
        let instance = Instance3 { library, instance, log };
        match instance.instance.is_null() {
            true => Err(instance.failed("fmi3InstantiateCoSimulation", None)),
            false => Ok(instance),
        }
    }

    /// `Ok` for fmi3OK and fmi3Warning, else an error naming `call` with what the FMU logged.
    fn check(&self, status: i32, call: impl Fn() -> String) -> Result<()> {
        match status {
            OK | WARNING => Ok(()),
            _ => Err(self.failed(&call(), Some(status))),
        }
    }

    fn failed(&self, call: &str, status: Option<i32>) -> Box<dyn std::error::Error> {
        let log = self.log.lock().unwrap_or_else(PoisonError::into_inner).join(" | ");
        let status = status.map_or_else(|| "NULL".to_owned(), |status| format!("status {status}"));
        format!("{call} returned {status}; the FMU logged: {log}").into()
    }

    /// fmi3EnterInitializationMode at `start` (no tolerance; `stop` if given).
    pub fn enter_initialization_mode(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        // SAFETY: a live instance; plain values.
        let status = unsafe {
            (self.library.api.enter_initialization_mode)(
                self.instance,
                false,
                0.0,
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        };
        self.check(status, || "fmi3EnterInitializationMode".into())
    }

    /// fmi3ExitInitializationMode: Step Mode follows.
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        // SAFETY: a live instance.
        let status = unsafe { (self.library.api.exit_initialization_mode)(self.instance) };
        self.check(status, || "fmi3ExitInitializationMode".into())
    }

    /// fmi3SetFloat64 of scalar variables.
    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        assert_eq!(vrs.len(), values.len(), "one value per scalar variable");
        // SAFETY: arrays valid for their counts.
        let status = unsafe {
            (self.library.api.set_float64)(self.instance, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
        };
        self.check(status, || format!("fmi3SetFloat64({vrs:?})"))
    }

    /// fmi3GetFloat64 of scalar variables into `values`.
    pub fn get_float64(&self, vrs: &[u32], values: &mut [f64]) -> Result<()> {
        assert_eq!(vrs.len(), values.len(), "one value per scalar variable");
        // SAFETY: arrays valid for their counts.
        let status = unsafe {
            (self.library.api.get_float64)(self.instance, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), values.len())
        };
        self.check(status, || format!("fmi3GetFloat64({vrs:?})"))
    }

    /// fmi3DoStep from `t` over `h`; an event, a termination or an early return is an error
    /// (this instance asked for none of them).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
        // SAFETY: a live instance and valid out-pointers.
        let status = unsafe {
            (self.library.api.do_step)(self.instance, t, h, true, &mut event, &mut terminate, &mut early, &mut last)
        };
        self.check(status, || format!("fmi3DoStep at t = {t}"))?;
        match event || terminate || early {
            true => Err(format!("fmi3DoStep at t = {t}: event {event}, terminate {terminate}, early {early}").into()),
            false => Ok(()),
        }
    }
}

impl Drop for Instance3<'_> {
    fn drop(&mut self) {
        if !self.instance.is_null() {
            // SAFETY: made by fmi3InstantiateCoSimulation, freed once.
            unsafe { (self.library.api.free_instance)(self.instance) };
        }
    }
}
