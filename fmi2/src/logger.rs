//! Messages to the importer's logger, filtered by the categories of the modelDescription.

use super::types::{CallbackFunctions, ComponentEnvironment, Logger, Status};
use std::ffi::CString;

/// The log categories listed in every modelDescription this layer serves.
pub const CATEGORIES: [&str; 5] = ["logEvents", "logStatusWarning", "logStatusError", "logStatusFatal", "logAll"];

/// The category a message of the given status belongs to.
fn category_of(status: Status) -> &'static str {
    match status {
        Status::Ok | Status::Pending => "logEvents",
        Status::Warning | Status::Discard => "logStatusWarning",
        Status::Error => "logStatusError",
        Status::Fatal => "logStatusFatal",
    }
}

pub struct Log {
    logger: Logger,
    environment: ComponentEnvironment,
    /// The FMU's own copy of the instance name (the host's string may not outlive the call).
    instance_name: CString,
    enabled: [bool; CATEGORIES.len()],
}

// SAFETY: the environment pointer is only handed back to the host's logger, which FMI requires
// to be callable from whichever thread the host uses the instance on.
unsafe impl Send for Log {}

impl Log {
    /// Errors, fatal errors and warnings are always reported (a user needs to know why a call
    /// failed); life-cycle events only with debug logging on.
    pub fn new(callbacks: &CallbackFunctions, logger: Logger, instance_name: &str, logging_on: bool) -> Self {
        Log {
            logger,
            environment: callbacks.component_environment,
            instance_name: to_c_string(instance_name),
            enabled: [logging_on, true, true, true, logging_on],
        }
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("")
    }

    /// Switches all categories (an empty list) or the named ones; returns the unknown names.
    pub fn set_categories(&mut self, on: bool, names: &[&str]) -> Vec<String> {
        if names.is_empty() {
            self.enabled = [on; CATEGORIES.len()];
            return Vec::new();
        }
        let mut unknown = Vec::new();
        for name in names {
            match CATEGORIES.iter().position(|c| c == name) {
                Some(i) => self.enabled[i] = on,
                None => unknown.push(name.to_string()),
            }
        }
        unknown
    }

    fn is_enabled(&self, category: &str) -> bool {
        let all = self.enabled[CATEGORIES.len() - 1];
        all || CATEGORIES.iter().zip(self.enabled).any(|(c, on)| *c == category && on)
    }

    pub fn log(&self, status: Status, message: &str) {
        let category = category_of(status);
        if !self.is_enabled(category) {
            return;
        }
        // SAFETY: both were handed over by the host in fmi2Instantiate.
        unsafe { emit(self.logger, self.environment, &self.instance_name, status, category, message) };
    }
}

/// A C string of `s`, with interior NULs (which C cannot carry) replaced.
pub fn to_c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).expect("NULs were replaced")
}

/// Calls the host's logger with `message` as data: every `%` is doubled so that a printf-like
/// host prints it verbatim and reads no arguments.
///
/// # Safety
/// `logger` and `env` must be the host's callback and environment from fmi2Instantiate.
pub unsafe fn emit(
    logger: Logger,
    env: ComponentEnvironment,
    instance: &CString,
    status: Status,
    category: &str,
    message: &str,
) {
    let format = to_c_string(&message.replace('%', "%%"));
    let category = to_c_string(category);
    // All strings are valid NUL-terminated C strings that live across the call, and the format
    // has no conversion that would read a variadic argument.
    logger(env, instance.as_ptr(), status, category.as_ptr(), format.as_ptr());
}
