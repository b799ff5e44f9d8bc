//! The C types of the FMI 2.0 API (fmi2TypesPlatform.h and fmi2FunctionTypes.h).

use std::ffi::{c_char, c_int, c_void};

pub type Component = *mut c_void;
pub type ComponentEnvironment = *mut c_void;
pub type FmuStatePtr = *mut c_void;
pub type ValueReference = u32;
pub type Real = f64;
pub type Integer = c_int;
pub type Boolean = c_int;
pub type FmiString = *const c_char;
pub type Byte = c_char;

pub const FMI_TRUE: Boolean = 1;
pub const FMI_FALSE: Boolean = 0;

/// fmi2Status: the core's (fmi2Pending, 5, answers an asynchronous step; none is taken here).
pub use fmi_core::Status;

/// fmi2Type.
pub const MODEL_EXCHANGE: c_int = 0;
pub const CO_SIMULATION: c_int = 1;

/// fmi2EventInfo, what fmi2NewDiscreteStates reports.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct EventInfo {
    pub new_discrete_states_needed: Boolean,
    pub terminate_simulation: Boolean,
    pub nominals_of_continuous_states_changed: Boolean,
    pub values_of_continuous_states_changed: Boolean,
    pub next_event_time_defined: Boolean,
    pub next_event_time: Real,
}

/// fmi2StatusKind.
pub const DO_STEP_STATUS: c_int = 0;
pub const PENDING_STATUS: c_int = 1;
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
pub const TERMINATED: c_int = 3;

/// fmi2CallbackLogger: printf-like, so the message is always passed as a format with every
/// `%` doubled and no arguments.
pub type Logger = unsafe extern "C" fn(ComponentEnvironment, FmiString, Status, FmiString, FmiString, ...);

#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(ComponentEnvironment, Status)>,
    pub component_environment: ComponentEnvironment,
}
