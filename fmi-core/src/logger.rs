//! Messages to the importer's logger, filtered by the categories of the modelDescription.

use super::Status;
use std::ffi::{CStr, CString};

/// The log categories listed in every modelDescription this layer serves.
pub const CATEGORIES: [&str; 5] = ["logEvents", "logStatusWarning", "logStatusError", "logStatusFatal", "logAll"];

/// The category a message of the given status belongs to.
fn category_of(status: Status) -> &'static str {
    match status {
        Status::Ok => "logEvents",
        Status::Warning | Status::Discard => "logStatusWarning",
        Status::Error => "logStatusError",
        Status::Fatal => "logStatusFatal",
    }
}

/// Where a standard's messages go: its host callback, called with a message already filtered
/// by category: FMI 2.0's printf-like logger, FMI 3.0's plain one (each standard's crate has
/// its own).
pub trait Sink: Send {
    fn emit(&self, instance_name: &CStr, status: Status, category: &str, message: &str);
}

pub struct Log {
    sink: Box<dyn Sink>,
    /// The FMU's own copy of the instance name (the host's string may not outlive the call).
    instance_name: CString,
    enabled: [bool; CATEGORIES.len()],
}

impl Log {
    /// Errors, fatal errors and warnings are always reported (a user needs to know why a call
    /// failed); life-cycle events only with debug logging on.
    pub fn new(sink: Box<dyn Sink>, instance_name: &str, logging_on: bool) -> Self {
        Log { sink, instance_name: to_c_string(instance_name), enabled: [logging_on, true, true, true, logging_on] }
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
        self.sink.emit(&self.instance_name, status, category, message);
    }
}

/// A C string of `s`, with interior NULs (which C cannot carry) replaced.
pub fn to_c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).expect("NULs were replaced")
}
