//! FMI 2.0's logger callback as the core's log [`Sink`]: printf-like, so every message is
//! passed as a format with each `%` doubled and no arguments.

use super::types::{CallbackFunctions, ComponentEnvironment, Logger, Status};
/// The log categories, the core's (the codegen checks a modelDescription lists them).
pub use fmi_core::logger::CATEGORIES;
use fmi_core::logger::{to_c_string, Log, Sink};
use std::ffi::CStr;

/// The FMI 2.0 logger and its component environment.
struct Fmi2Sink {
    logger: Logger,
    environment: ComponentEnvironment,
}

// SAFETY: the environment pointer is only handed back to the host's logger, which FMI requires
// to be callable from whichever thread the host uses the instance on.
unsafe impl Send for Fmi2Sink {}

impl Sink for Fmi2Sink {
    fn emit(&self, instance_name: &CStr, status: Status, category: &str, message: &str) {
        // SAFETY: both were handed over by the host in fmi2Instantiate.
        unsafe { emit(self.logger, self.environment, instance_name, status, category, message) };
    }
}

/// The log of an instance, to the host's logger.
pub fn log(callbacks: &CallbackFunctions, logger: Logger, instance_name: &str, logging_on: bool) -> Log {
    let sink = Fmi2Sink { logger, environment: callbacks.component_environment };
    Log::new(Box::new(sink), instance_name, logging_on)
}

/// Calls the host's logger with `message` as data: every `%` is doubled so that a printf-like
/// host prints it verbatim and reads no arguments.
///
/// # Safety
/// `logger` and `env` must be the host's callback and environment from fmi2Instantiate.
pub unsafe fn emit(
    logger: Logger,
    env: ComponentEnvironment,
    instance: &CStr,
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
