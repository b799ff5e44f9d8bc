//! The C types of the FMI 3.0 API (fmi3PlatformTypes.h and fmi3FunctionTypes.h).

use std::ffi::{c_char, c_void};

/// fmi3Status: the core's five, with the values FMI 3.0 gives them.
pub use fmi_core::Status;

pub type InstancePtr = *mut c_void;
pub type InstanceEnvironment = *mut c_void;
pub type FmuStatePtr = *mut c_void;
pub type ValueReference = u32;
pub type FmiString = *const c_char;
/// fmi3Boolean is C's `bool`, one byte.
pub type Boolean = bool;

/// fmi3LogMessageCallback: the message is plain text (not a printf format, unlike FMI 2.0).
pub type LogMessage = unsafe extern "C" fn(InstanceEnvironment, Status, FmiString, FmiString);

/// fmi3IntermediateUpdateCallback: never called (providesIntermediateUpdate = false).
pub type IntermediateUpdate =
    unsafe extern "C" fn(InstanceEnvironment, f64, Boolean, Boolean, Boolean, Boolean, *mut Boolean, *mut f64);

/// fmi3ClockUpdateCallback and the preemption locks of Scheduled Execution (not offered).
pub type ClockUpdate = unsafe extern "C" fn(InstanceEnvironment);
pub type Preemption = unsafe extern "C" fn();

/// fmi3DependencyKind, for fmi3GetVariableDependencies.
pub type DependencyKind = i32;
/// fmi3IntervalQualifier, for the clock functions (no clocks here).
pub type IntervalQualifier = i32;
