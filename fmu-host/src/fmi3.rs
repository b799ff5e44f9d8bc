//! A small FMI 3.0 Co-Simulation host over `RawInstance3`, for tasks that run a packed FMI 3.0
//! archive the way an importer does (the FMI 3.0 tests call `Api3` directly, in any order).

use std::ffi::c_void;
use std::marker::PhantomData;
use std::path::Path;

use super::raw;
use super::raw3::Api3;
use super::RawInstance3;
use crate::Result;

const OK: i32 = 0;
const WARNING: i32 = 1;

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
    raw: RawInstance3,
    library: PhantomData<&'lib Library3>,
}

impl<'lib> Instance3<'lib> {
    /// fmi3InstantiateCoSimulation with logging off, or what the FMU logged about refusing.
    pub fn co_simulation(library: &'lib Library3, name: &str, token: &str) -> Result<Instance3<'lib>> {
        match RawInstance3::co_simulation(library.api, name, token, false, false) {
            Ok(raw) => Ok(Instance3 { raw, library: PhantomData }),
            Err(log) => Err(failed(&log, "fmi3InstantiateCoSimulation", None)),
        }
    }

    /// `Ok` for fmi3OK and fmi3Warning, else an error naming `call` with what the FMU logged.
    fn check(&self, status: i32, call: impl Fn() -> String) -> Result<()> {
        match status {
            OK | WARNING => Ok(()),
            _ => Err(failed(&self.raw.log(), &call(), Some(status))),
        }
    }

    /// fmi3EnterInitializationMode at `start` (no tolerance; `stop` if given).
    pub fn enter_initialization_mode(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        // SAFETY: a live instance; plain values.
        let status = unsafe {
            (self.raw.api.enter_initialization_mode)(self.raw.i, false, 0.0, start, stop.is_some(), stop.unwrap_or(0.0))
        };
        self.check(status, || "fmi3EnterInitializationMode".into())
    }

    /// fmi3ExitInitializationMode: Step Mode follows.
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        // SAFETY: a live instance.
        let status = unsafe { (self.raw.api.exit_initialization_mode)(self.raw.i) };
        self.check(status, || "fmi3ExitInitializationMode".into())
    }

    /// fmi3SetFloat64 of scalar variables.
    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        assert_eq!(vrs.len(), values.len(), "one value per scalar variable");
        // SAFETY: arrays valid for their counts.
        let status =
            unsafe { (self.raw.api.set_float64)(self.raw.i, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) };
        self.check(status, || format!("fmi3SetFloat64({vrs:?})"))
    }

    /// fmi3GetFloat64 of scalar variables into `values`.
    pub fn get_float64(&self, vrs: &[u32], values: &mut [f64]) -> Result<()> {
        assert_eq!(vrs.len(), values.len(), "one value per scalar variable");
        // SAFETY: arrays valid for their counts.
        let status = unsafe {
            (self.raw.api.get_float64)(self.raw.i, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), values.len())
        };
        self.check(status, || format!("fmi3GetFloat64({vrs:?})"))
    }

    /// fmi3DoStep from `t` over `h`; an event, a termination or an early return is an error
    /// (this instance asked for none of them).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
        // SAFETY: a live instance and valid out-pointers.
        let status = unsafe {
            (self.raw.api.do_step)(self.raw.i, t, h, true, &mut event, &mut terminate, &mut early, &mut last)
        };
        self.check(status, || format!("fmi3DoStep at t = {t}"))?;
        match event || terminate || early {
            true => Err(format!("fmi3DoStep at t = {t}: event {event}, terminate {terminate}, early {early}").into()),
            false => Ok(()),
        }
    }
}

/// The error of a call that returned `status` (None: NULL), with what the FMU logged.
fn failed(log: &[super::LogRecord], call: &str, status: Option<i32>) -> Box<dyn std::error::Error> {
    let log: Vec<&str> = log.iter().map(|record| record.message.as_str()).collect();
    let status = status.map_or_else(|| "NULL".to_owned(), |status| format!("status {status}"));
    format!("{call} returned {status}; the FMU logged: {}", log.join(" | ")).into()
}
