//! Stepping: fmi2DoStep, fmi2CancelStep and the fmi2Get*Status inquiries about a step.

use std::ffi::{c_char, c_int};

use super::raw::text;
use super::{Instance, Status, StatusKind};

impl Instance<'_> {
    /// fmi2DoStep with noSetFMUStatePriorToCurrentPoint = true, as fmpy calls it.
    pub fn do_step(&mut self, current_time: f64, step: f64) -> Status {
        // SAFETY: a live component; plain values.
        Status::from_raw(unsafe { (self.library.api.do_step)(self.raw.c, current_time, step, 1) })
    }

    /// fmi2DoStep with an explicit noSetFMUStatePriorToCurrentPoint.
    pub fn do_step_with(&mut self, current_time: f64, step: f64, no_set_fmu_state_prior: bool) -> Status {
        // SAFETY: a live component; plain values.
        Status::from_raw(unsafe {
            (self.library.api.do_step)(self.raw.c, current_time, step, c_int::from(no_set_fmu_state_prior))
        })
    }

    pub fn cancel_step(&mut self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.library.api.cancel_step)(self.raw.c) })
    }

    /// fmi2GetStatus: the call's status and the answer (`Invalid(-1)` if the FMU wrote none).
    pub fn get_status(&mut self, kind: StatusKind) -> (Status, Status) {
        let mut value: c_int = -1;
        // SAFETY: a live component and a valid out-pointer.
        let status = unsafe { (self.library.api.get_status)(self.raw.c, kind as c_int, &mut value) };
        (Status::from_raw(status), Status::from_raw(value))
    }

    /// fmi2GetRealStatus: the call's status and the answer (NaN if the FMU wrote none).
    pub fn get_real_status(&mut self, kind: StatusKind) -> (Status, f64) {
        let mut value = f64::NAN;
        // SAFETY: a live component and a valid out-pointer.
        let status = unsafe { (self.library.api.get_real_status)(self.raw.c, kind as c_int, &mut value) };
        (Status::from_raw(status), value)
    }

    /// fmi2GetIntegerStatus: the call's status and the answer.
    pub fn get_integer_status(&mut self, kind: StatusKind) -> (Status, i32) {
        let mut value: c_int = 0;
        // SAFETY: a live component and a valid out-pointer.
        let status = unsafe { (self.library.api.get_integer_status)(self.raw.c, kind as c_int, &mut value) };
        (Status::from_raw(status), value)
    }

    /// fmi2GetBooleanStatus: the call's status and the answer.
    pub fn get_boolean_status(&mut self, kind: StatusKind) -> (Status, bool) {
        let mut value: c_int = 0;
        // SAFETY: a live component and a valid out-pointer.
        let status = unsafe { (self.library.api.get_boolean_status)(self.raw.c, kind as c_int, &mut value) };
        (Status::from_raw(status), value != 0)
    }

    /// fmi2GetStringStatus: the call's status and the answer (`None` if it stayed NULL).
    pub fn get_string_status(&mut self, kind: StatusKind) -> (Status, Option<String>) {
        let mut value: *const c_char = std::ptr::null();
        // SAFETY: a live component and a valid out-pointer; a string the FMU returns is copied
        // before the next call.
        let status = unsafe { (self.library.api.get_string_status)(self.raw.c, kind as c_int, &mut value) };
        // SAFETY: NULL or a C string from the FMU.
        (Status::from_raw(status), (!value.is_null()).then(|| unsafe { text(value) }))
    }
}
