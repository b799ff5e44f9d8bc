//! The host's raw FMI 3.0 instance (`xtask::host::RawInstance3`: its logger and log) with the
//! steps and checks the FMI 3.0 tests of VehicleCargo and of the companion FMUs share (each
//! adds its model's own).
#![allow(dead_code)] // each suite uses its part

use std::ffi::CStr;
use std::ops::Deref;

use xtask::host::raw3::Api3;
use xtask::host::{LogRecord, RawInstance3, Status};

pub const OK: i32 = 0;
pub const ERROR: i32 = 3;

/// A Co-Simulation instance (logging on) with the tests' checks; freed when dropped.
pub struct RawFmu3(RawInstance3);

impl Deref for RawFmu3 {
    type Target = RawInstance3;
    fn deref(&self) -> &RawInstance3 {
        &self.0
    }
}

impl RawFmu3 {
    /// fmi3InstantiateCoSimulation (logging on, with `event_mode`), or the log of the refusal.
    pub fn co_simulation(api: Api3, name: &CStr, token: &CStr, event_mode: bool) -> Result<RawFmu3, Vec<LogRecord>> {
        let (name, token) = (name.to_str().expect("UTF-8"), token.to_str().expect("UTF-8"));
        RawInstance3::co_simulation(api, name, token, true, event_mode).map(RawFmu3)
    }

    /// fmi3InstantiateModelExchange (logging on), or the log of the refusal.
    pub fn model_exchange(api: Api3, name: &CStr, token: &CStr) -> Result<RawFmu3, Vec<LogRecord>> {
        let (name, token) = (name.to_str().expect("UTF-8"), token.to_str().expect("UTF-8"));
        RawInstance3::model_exchange(api, name, token, true).map(RawFmu3)
    }

    pub fn get(&self, vrs: &[u32]) -> (i32, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: arrays valid for their counts.
        let status = unsafe { (self.api.get_float64)(self.i, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        (status, out)
    }

    pub fn set(&self, vrs: &[u32], values: &[f64]) -> i32 {
        // SAFETY: arrays valid for their counts.
        unsafe { (self.api.set_float64)(self.i, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) }
    }

    /// fmi3EnterInitializationMode at t = 0 (no tolerance, no stop time), then Exit: Step Mode.
    #[track_caller]
    pub fn initialize(&self) {
        // SAFETY: a live instance.
        unsafe {
            assert_eq!((self.api.enter_initialization_mode)(self.i, false, 0.0, 0.0, false, 0.0), OK);
            assert_eq!((self.api.exit_initialization_mode)(self.i), OK, "{:?}", self.log());
        }
    }

    pub fn step(&self, t: f64, h: f64) -> (i32, f64) {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        // SAFETY: valid out-pointers.
        let status =
            unsafe { (self.api.do_step)(self.i, t, h, true, &mut event, &mut terminate, &mut early, &mut last) };
        assert!(!(event || terminate || early), "no events, termination or early return here");
        (status, last)
    }

    /// `status` is fmi3Error and an error message names all of `mentions`; clears the log.
    #[track_caller]
    pub fn assert_refused(&self, status: i32, mentions: &[&str]) {
        let log = self.log();
        assert_eq!(status, ERROR, "accepted; expected an error naming {mentions:?}; log {log:#?}");
        assert!(
            log.iter().any(|r| r.status == Status::Error && mentions.iter().all(|x| r.message.contains(x))),
            "no error naming {mentions:?} in {log:#?}"
        );
        self.clear_log();
    }

    /// After an error only reset (or an FMU state) brings the instance back.
    pub fn reset(&self) {
        // SAFETY: a live instance.
        unsafe { assert_eq!((self.api.reset)(self.i), OK) };
    }
}
