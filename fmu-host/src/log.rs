//! The host's one log capture, for both standards: a `Log` an instance's callbacks point at,
//! and the FMI 2.0 and FMI 3.0 loggers that append to it. The safe instances, the raw ones the
//! hostile tests drive and the fuzz harness all read what the FMU said from here.

use std::ffi::{c_char, c_int, c_void};
use std::sync::{Mutex, PoisonError};

use super::raw::{text, CallbackFunctions, Logger};
use super::Status;

/// One call of the FMU's logger.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogRecord {
    /// FMI 2.0's instanceName argument; empty under FMI 3.0, whose callback has none.
    pub instance_name: String,
    pub status: Status,
    pub category: String,
    /// The text, with the `%%` an FMI 2.0 FMU doubles turned back into `%`.
    pub message: String,
    /// The message as the logger received it (FMI 2.0: a printf format).
    pub format: String,
}

/// What an FMU logged for one instance. Box it: the callbacks hold its address.
#[derive(Debug, Default)]
pub struct Log(Mutex<Vec<LogRecord>>);

impl Log {
    /// The instance environment (FMI 2.0's componentEnvironment, FMI 3.0's instanceEnvironment)
    /// for [`record`] and [`record3`]; valid while `self` is neither moved nor dropped.
    pub fn environment(&self) -> *mut c_void {
        self as *const Log as *mut c_void
    }

    /// Every record so far.
    pub fn records(&self) -> Vec<LogRecord> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner).clone()
    }

    /// Forgets every record so far.
    pub fn clear(&self) {
        self.0.lock().unwrap_or_else(PoisonError::into_inner).clear();
    }

    fn push(&self, record: LogRecord) {
        self.0.lock().unwrap_or_else(PoisonError::into_inner).push(record);
    }
}

/// The FMI 2.0 logger (declared without the variadic tail: the FMU formats its messages itself
/// and passes no arguments); the environment is a [`Log`], or NULL (then nothing is kept).
///
/// # Safety
/// The environment is NULL or a live `Log`; the strings are NULL or C strings.
pub unsafe extern "C" fn record(
    environment: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if environment.is_null() {
        return;
    }
    // SAFETY: the caller's promise: a live Log, C strings or NULL.
    unsafe {
        let format = text(message);
        let record = LogRecord {
            instance_name: text(instance_name),
            status: Status::from_raw(status),
            category: text(category),
            message: format.replace("%%", "%"),
            format,
        };
        (*(environment as *const Log)).push(record);
    }
}

/// fmi3LogMessageCallback (plain text, no format); the environment is a [`Log`], or NULL.
///
/// # Safety
/// As for [`record`].
pub unsafe extern "C" fn record3(
    environment: *mut c_void,
    status: i32,
    category: *const c_char,
    message: *const c_char,
) {
    if environment.is_null() {
        return;
    }
    // SAFETY: the caller's promise, as for `record`.
    unsafe {
        let message = text(message);
        let record = LogRecord {
            instance_name: String::new(),
            status: Status::from_raw(status),
            category: text(category),
            format: message.clone(),
            message,
        };
        (*(environment as *const Log)).push(record);
    }
}

/// fmi2CallbackFunctions writing into `log` (without a logger if `logger` is false, as a
/// malformed host passes them), with calloc and free; box it, the FMU may keep the pointer.
pub fn callbacks(log: &Log, logger: bool) -> CallbackFunctions {
    CallbackFunctions {
        logger: logger.then_some(record as Logger),
        allocate_memory: Some(libc::calloc),
        free_memory: Some(libc::free),
        step_finished: None,
        component_environment: log.environment(),
    }
}

/// Whether a step whose call returned `status` was taken: OK, or Warning with the model's
/// warning that it left its range (docs/validity.md, "What the FMU checks") as the last
/// record of `log`: a test's or a fuzzer's road may be rougher than the linear model holds.
pub fn stepped(status: Status, log: &[LogRecord]) -> bool {
    let said = || log.last().is_some_and(|r| r.status == Status::Warning && r.message.contains("leaves its range"));
    status == Status::Ok || status == Status::Warning && said()
}
