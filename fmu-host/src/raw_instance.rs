//! An instance with the symbol table in the open: instantiated with the host's callbacks and
//! log, freed when dropped, and otherwise driven through `api` with any arguments (NULL
//! arrays, wrong counts, foreign handles, any call order), as the hostile tests and the fuzz
//! harness need. The safe `Instance` and `fmi3::Instance3` are built on them.

use std::ffi::{c_int, CString};

use super::log::{callbacks, record3, Log, LogRecord};
use super::raw::{Api, CallbackFunctions, Component};
use super::raw3::{self, Api3};
use super::{Callbacks, FmuType, Instantiation};

/// An FMI 2.0 instance; fmi2FreeInstance when dropped.
pub struct RawInstance {
    pub api: Api,
    pub c: Component,
    log: Box<Log>,
    _callbacks: Box<CallbackFunctions>,
}

// SAFETY: an instance is used by one thread at a time (FMI allows any thread).
unsafe impl Send for RawInstance {}

impl RawInstance {
    /// fmi2Instantiate (not visible) with complete callbacks, or what the FMU logged about
    /// refusing. Interior NULs of `name` and `guid` are a caller bug.
    pub fn instantiate(
        api: Api,
        name: &str,
        fmu_type: FmuType,
        guid: &str,
        logging_on: bool,
    ) -> Result<RawInstance, Vec<LogRecord>> {
        let callbacks = Callbacks::Complete;
        RawInstance::instantiate_with(api, &Instantiation { name: Some(name), fmu_type, guid, callbacks, logging_on })
    }

    /// fmi2Instantiate with arbitrary arguments (not visible), or what the FMU logged about
    /// refusing. The strings passed are overwritten after the call, so an FMU that keeps our
    /// pointers instead of copying shows it in its log.
    pub fn instantiate_with(api: Api, arguments: &Instantiation) -> Result<RawInstance, Vec<LogRecord>> {
        let log: Box<Log> = Box::default();
        let callbacks = Box::new(callbacks(&log, arguments.callbacks == Callbacks::Complete));
        let mut name = arguments.name.map(c_bytes);
        let mut guid = c_bytes(arguments.guid);
        // SAFETY: the strings are NUL-terminated and live through the call; the callbacks and
        // the log live as long as the returned instance.
        let c = unsafe {
            (api.instantiate)(
                name.as_ref().map_or(std::ptr::null(), |name| name.as_ptr().cast()),
                arguments.fmu_type as c_int,
                guid.as_ptr().cast(),
                std::ptr::null(),
                match arguments.callbacks {
                    Callbacks::Null => std::ptr::null(),
                    _ => &*callbacks,
                },
                0,
                c_int::from(arguments.logging_on),
            )
        };
        name.iter_mut().chain([&mut guid]).for_each(|bytes| scrub(bytes));
        match c.is_null() {
            true => Err(log.records()),
            false => Ok(RawInstance { api, c, log, _callbacks: callbacks }),
        }
    }

    /// Everything the FMU logged for this instance since the last `clear_log`.
    pub fn log(&self) -> Vec<LogRecord> {
        self.log.records()
    }

    pub fn clear_log(&self) {
        self.log.clear();
    }

    /// The log itself, for a host that checks each record as it reads it.
    pub fn log_capture(&self) -> &Log {
        &self.log
    }
}

impl Drop for RawInstance {
    fn drop(&mut self) {
        // SAFETY: made by fmi2Instantiate, freed once.
        unsafe { (self.api.free_instance)(self.c) };
    }
}

/// An FMI 3.0 instance; fmi3FreeInstance when dropped.
pub struct RawInstance3 {
    pub api: Api3,
    pub i: raw3::Instance,
    log: Box<Log>,
}

// SAFETY: as for RawInstance.
unsafe impl Send for RawInstance3 {}

impl RawInstance3 {
    /// fmi3InstantiateCoSimulation (see `Api3::co_simulation`), or the log of the refusal.
    pub fn co_simulation(
        api: Api3,
        name: &str,
        token: &str,
        logging_on: bool,
        event_mode: bool,
    ) -> Result<RawInstance3, Vec<LogRecord>> {
        let (name, token) = (CString::new(name).expect("no NUL"), CString::new(token).expect("no NUL"));
        RawInstance3::made(api, |log| {
            // SAFETY: C strings; the log outlives the instance.
            unsafe { api.co_simulation(&name, &token, logging_on, event_mode, log.environment(), Some(record3)) }
        })
    }

    /// fmi3InstantiateModelExchange (no resources, not visible), or the log of the refusal.
    pub fn model_exchange(
        api: Api3,
        name: &str,
        token: &str,
        logging_on: bool,
    ) -> Result<RawInstance3, Vec<LogRecord>> {
        let (name, token) = (CString::new(name).expect("no NUL"), CString::new(token).expect("no NUL"));
        RawInstance3::made(api, |log| {
            let (name, token, env) = (name.as_ptr(), token.as_ptr(), log.environment());
            // SAFETY: C strings; the log outlives the instance.
            unsafe {
                (api.instantiate_model_exchange)(name, token, std::ptr::null(), false, logging_on, env, Some(record3))
            }
        })
    }

    fn made(api: Api3, instantiate: impl FnOnce(&Log) -> raw3::Instance) -> Result<RawInstance3, Vec<LogRecord>> {
        let log: Box<Log> = Box::default();
        let i = instantiate(&log);
        match i.is_null() {
            true => Err(log.records()),
            false => Ok(RawInstance3 { api, i, log }),
        }
    }

    /// Everything the FMU logged for this instance since the last `clear_log`.
    pub fn log(&self) -> Vec<LogRecord> {
        self.log.records()
    }

    pub fn clear_log(&self) {
        self.log.clear();
    }
}

impl Drop for RawInstance3 {
    fn drop(&mut self) {
        // SAFETY: made by fmi3Instantiate…, freed once.
        unsafe { (self.api.free_instance)(self.i) };
    }
}

/// `text` as a NUL-terminated buffer; an interior NUL is a caller bug.
fn c_bytes(text: &str) -> Vec<u8> {
    CString::new(text).expect("FMI strings have no NUL").into_bytes_with_nul()
}

/// Overwrites a C string we lent to the FMU, keeping its terminator.
fn scrub(bytes: &mut [u8]) {
    let end = bytes.len() - 1;
    bytes[..end].fill(b'#');
}
