//! An FMI 2.0 instance through the raw C entry points, with a logger that keeps every message:
//! what the hardening suites of VehicleCargo and ValveController share (each wraps it with its
//! own model's steps). Raw, because the safe `Instance` cannot pass a NULL array or a foreign
//! pointer.
#![allow(dead_code)] // each suite uses its part

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr;
use std::sync::{Mutex, PoisonError};

use xtask::host::raw::{Api, CallbackFunctions as Callbacks, Component, FmuStatePointer as State};

pub const OK: c_int = 0;
pub const WARNING: c_int = 1;
pub const ERROR: c_int = 3;

/// One logged message: status and text (the `%%` the FMU doubles turned back into `%`),
/// and the raw format and instance name as the logger received them.
#[derive(Debug, Clone)]
pub struct Record {
    pub status: c_int,
    pub message: String,
    pub format: String,
    pub instance: String,
}

pub type Sink = Mutex<Vec<Record>>;

/// The FMI 2.0 logger: the environment is a `Sink`.
pub extern "C" fn record(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    _: *const c_char,
    format: *const c_char,
) {
    // SAFETY: the environment is the instance's boxed Sink; the strings are C strings.
    unsafe {
        let text = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                CStr::from_ptr(p).to_string_lossy().into_owned()
            }
        };
        let format = text(format);
        let record = Record { status, message: format.replace("%%", "%"), format, instance: text(instance) };
        (*(env as *const Sink)).lock().unwrap_or_else(PoisonError::into_inner).push(record);
    }
}

/// An instance with its logger (logging on); freed when dropped.
pub struct RawFmu {
    pub api: Api,
    pub c: Component,
    sink: Box<Sink>,
    _callbacks: Box<Callbacks>,
}

// SAFETY: an instance is used by one thread at a time (FMI allows any thread).
unsafe impl Send for RawFmu {}

impl RawFmu {
    /// An instance of `fmu_type` (fmi2ModelExchange = 0, fmi2CoSimulation = 1) of whichever FMU
    /// `api` is, by its GUID.
    pub fn of_type(api: Api, name: &str, guid: &str, fmu_type: c_int) -> RawFmu {
        let sink: Box<Sink> = Box::default();
        let callbacks = Box::new(Callbacks {
            logger: Some(record),
            allocate_memory: Some(libc::calloc),
            free_memory: Some(libc::free),
            step_finished: None,
            component_environment: &*sink as *const Sink as *mut c_void,
        });
        let (name, guid) = (CString::new(name).unwrap(), CString::new(guid).unwrap());
        // SAFETY: valid strings; callbacks and sink outlive the instance.
        let c = unsafe { (api.instantiate)(name.as_ptr(), fmu_type, guid.as_ptr(), ptr::null(), &*callbacks, 0, 1) };
        assert!(!c.is_null(), "fmi2Instantiate refused: {:#?}", sink.lock().unwrap());
        RawFmu { api, c, sink, _callbacks: callbacks }
    }

    pub fn log(&self) -> Vec<Record> {
        self.sink.lock().unwrap_or_else(PoisonError::into_inner).clone()
    }

    pub fn clear_log(&self) {
        self.sink.lock().unwrap_or_else(PoisonError::into_inner).clear();
    }

    /// `status` is fmi2Error and one error message names all of `mentions`; clears the log.
    #[track_caller]
    pub fn assert_refused(&self, status: c_int, mentions: &[&str]) {
        let log = self.log();
        assert_eq!(status, ERROR, "accepted; expected an error naming {mentions:?}; log {log:#?}");
        assert!(
            log.iter().any(|r| r.status == ERROR && mentions.iter().all(|m| r.message.contains(m))),
            "no error message naming {mentions:?} in {log:#?}"
        );
        self.clear_log();
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> c_int {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold vrs.len() elements.
        unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get_real(&self, vrs: &[u32]) -> (c_int, Vec<f64>) {
        let mut values = vec![f64::NAN; vrs.len()];
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe { (self.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        (s, values)
    }

    pub fn set_integer(&self, vrs: &[u32], values: &[c_int]) -> c_int {
        // SAFETY: both arrays hold vrs.len() elements.
        unsafe { (self.api.set_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get_integer(&self, vrs: &[u32]) -> (c_int, Vec<c_int>) {
        let mut values = vec![0; vrs.len()];
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe { (self.api.get_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        (s, values)
    }

    pub fn do_step(&self, t: f64, h: f64) -> c_int {
        // SAFETY: a live component.
        unsafe { (self.api.do_step)(self.c, t, h, 1) }
    }

    /// Whether fmi2DoStep's `status` says the step was taken: fmi2OK, or fmi2Warning with the
    /// model's warning that it left its range (docs/validity.md, "What the FMU checks") last in
    /// the log: a hard test's inputs may be rougher than the linear model holds.
    pub fn stepped(&self, status: c_int) -> bool {
        let said = || self.log().last().is_some_and(|r| r.status == WARNING && r.message.contains("leaves its range"));
        status == OK || status == WARNING && said()
    }

    pub fn call(&self, f: unsafe extern "C" fn(Component) -> c_int) -> c_int {
        // SAFETY: a live component.
        unsafe { f(self.c) }
    }

    /// fmi2SetupExperiment at t = 0 (no stop time) and fmi2EnterInitializationMode.
    #[track_caller]
    pub fn enter_initialization(&self) {
        // SAFETY: a live component.
        unsafe { assert_eq!((self.api.setup_experiment)(self.c, 0, 0.0, 0.0, 0, 0.0), OK) };
        assert_eq!(self.call(self.api.enter_initialization_mode), OK, "{:#?}", self.log());
    }

    pub fn time(&self) -> Option<f64> {
        let mut t = f64::NAN;
        // SAFETY: a live component and a valid out-pointer.
        (unsafe { (self.api.get_real_status)(self.c, 2, &mut t) } == OK).then_some(t)
    }

    pub fn save(&self) -> State {
        let mut state: State = ptr::null_mut();
        // SAFETY: a live component; a NULL state to fill.
        assert_eq!(unsafe { (self.api.get_fmu_state)(self.c, &mut state) }, OK);
        state
    }

    pub fn serialize(&self) -> Vec<u8> {
        let mut state = self.save();
        let mut size = 0;
        // SAFETY: the state this instance made; a buffer of the size it gives.
        unsafe {
            assert_eq!((self.api.serialized_fmu_state_size)(self.c, state, &mut size), OK);
            let mut bytes = vec![0u8; size];
            assert_eq!((self.api.serialize_fmu_state)(self.c, state, bytes.as_mut_ptr().cast(), size), OK);
            assert_eq!((self.api.free_fmu_state)(self.c, &mut state), OK);
            bytes
        }
    }

    /// fmi2DeSerializeFMUstate, then fmi2SetFMUstate when it was accepted: the first's status.
    pub fn restore(&self, bytes: &[u8]) -> c_int {
        let mut state: State = ptr::null_mut();
        // SAFETY: a buffer of the length given; the state made is freed here.
        unsafe {
            let s = (self.api.deserialize_fmu_state)(self.c, bytes.as_ptr().cast(), bytes.len(), &mut state);
            if s == OK {
                assert_eq!((self.api.set_fmu_state)(self.c, state), OK, "{:#?}", self.log());
                assert_eq!((self.api.free_fmu_state)(self.c, &mut state), OK);
            }
            s
        }
    }
}

impl Drop for RawFmu {
    fn drop(&mut self) {
        // SAFETY: made by fmi2Instantiate, freed once.
        unsafe { (self.api.free_instance)(self.c) };
    }
}
