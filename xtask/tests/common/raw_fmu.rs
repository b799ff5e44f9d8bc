//! The host's raw FMI 2.0 instance (`xtask::host::RawInstance`: its callbacks and log) with
//! the checks the hardening suites of VehicleCargo and ValveController share (each wraps it
//! with its own model's steps). Raw, because the safe `Instance` cannot pass a NULL array or a
//! foreign pointer.
#![allow(dead_code)] // each suite uses its part

use std::ffi::c_int;
use std::ops::Deref;
use std::ptr;

use xtask::host::raw::{Api, Component, FmuStatePointer as State};
use xtask::host::{log, FmuType, RawInstance, Status};

pub const OK: c_int = 0;
pub const WARNING: c_int = 1;
pub const ERROR: c_int = 3;

/// The host's raw instance (logging on), with the checks the hardening suites share.
pub struct RawFmu(RawInstance);

impl Deref for RawFmu {
    type Target = RawInstance;
    fn deref(&self) -> &RawInstance {
        &self.0
    }
}

impl RawFmu {
    /// An instance of `fmu_type` (fmi2ModelExchange = 0, fmi2CoSimulation = 1) of whichever FMU
    /// `api` is, by its GUID.
    pub fn of_type(api: Api, name: &str, guid: &str, fmu_type: c_int) -> RawFmu {
        let fmu_type = if fmu_type == 0 { FmuType::ModelExchange } else { FmuType::CoSimulation };
        let instance = RawInstance::instantiate(api, name, fmu_type, guid, true);
        RawFmu(instance.unwrap_or_else(|log| panic!("fmi2Instantiate refused: {log:#?}")))
    }

    /// `status` is fmi2Error and one error message names all of `mentions`; clears the log.
    #[track_caller]
    pub fn assert_refused(&self, status: c_int, mentions: &[&str]) {
        self.assert_answered(status, Status::Error, mentions);
    }

    /// The call was discarded (a shorter step may do) with a message naming all of `mentions`.
    #[track_caller]
    pub fn assert_discarded(&self, status: c_int, mentions: &[&str]) {
        self.assert_answered(status, Status::Discard, mentions);
    }

    #[track_caller]
    fn assert_answered(&self, status: c_int, expected: Status, mentions: &[&str]) {
        let log = self.log();
        assert_eq!(Status::from_raw(status), expected, "expected {expected:?} naming {mentions:?}; log {log:#?}");
        assert!(
            log.iter().any(|r| r.status == expected && mentions.iter().all(|m| r.message.contains(m))),
            "no {expected:?} message naming {mentions:?} in {log:#?}"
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

    /// Whether fmi2DoStep's `status` says the step was taken (`log::stepped`).
    pub fn stepped(&self, status: c_int) -> bool {
        log::stepped(Status::from_raw(status), &self.log())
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
