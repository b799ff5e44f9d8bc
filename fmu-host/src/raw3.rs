//! The FMI 3.0 C ABI as plain function pointers, for the tests that drive the same binary's
//! fmi3* symbols directly (any pointer, any count, any call order). fmi3Boolean is C's `bool`.

use std::ffi::{c_char, c_void, CStr};
use std::ptr;

pub type Instance = *mut c_void;
pub type FmuState = *mut c_void;
/// fmi3LogMessageCallback: environment, status, category, message.
pub type LogMessage = unsafe extern "C" fn(*mut c_void, i32, *const c_char, *const c_char);

/// Every function of fmi3Functions.h: what the library exports (the win64 check wants exactly
/// these beside FMI 2.0's for a crate with FMI 3.0).
pub const FMI3_FUNCTIONS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

fmi_api! {
    /// The FMI 3.0 entry points the tests call (Copy, Send and Sync: plain function pointers).
    Api3,
    /// Their symbols.
    API3_FUNCTIONS;
    get_version = "fmi3GetVersion": fn() -> *const c_char;
    set_debug_logging = "fmi3SetDebugLogging": fn(Instance, bool, usize, *const *const c_char) -> i32;
    instantiate_co_simulation = "fmi3InstantiateCoSimulation": fn(*const c_char, *const c_char, *const c_char,
        bool, bool, bool, bool, *const u32, usize, *mut c_void, Option<LogMessage>, *const c_void) -> Instance;
    instantiate_model_exchange = "fmi3InstantiateModelExchange": fn(*const c_char, *const c_char, *const c_char,
        bool, bool, *mut c_void, Option<LogMessage>) -> Instance;
    free_instance = "fmi3FreeInstance": fn(Instance);
    enter_initialization_mode = "fmi3EnterInitializationMode": fn(Instance, bool, f64, f64, bool, f64) -> i32;
    exit_initialization_mode = "fmi3ExitInitializationMode": fn(Instance) -> i32;
    terminate = "fmi3Terminate": fn(Instance) -> i32;
    reset = "fmi3Reset": fn(Instance) -> i32;
    get_float64 = "fmi3GetFloat64": fn(Instance, *const u32, usize, *mut f64, usize) -> i32;
    set_float64 = "fmi3SetFloat64": fn(Instance, *const u32, usize, *const f64, usize) -> i32;
    get_int64 = "fmi3GetInt64": fn(Instance, *const u32, usize, *mut i64, usize) -> i32;
    set_int64 = "fmi3SetInt64": fn(Instance, *const u32, usize, *const i64, usize) -> i32;
    get_int32 = "fmi3GetInt32": fn(Instance, *const u32, usize, *mut i32, usize) -> i32;
    set_int32 = "fmi3SetInt32": fn(Instance, *const u32, usize, *const i32, usize) -> i32;
    get_boolean = "fmi3GetBoolean": fn(Instance, *const u32, usize, *mut bool, usize) -> i32;
    get_fmu_state = "fmi3GetFMUState": fn(Instance, *mut FmuState) -> i32;
    set_fmu_state = "fmi3SetFMUState": fn(Instance, FmuState) -> i32;
    free_fmu_state = "fmi3FreeFMUState": fn(Instance, *mut FmuState) -> i32;
    serialized_fmu_state_size = "fmi3SerializedFMUStateSize": fn(Instance, FmuState, *mut usize) -> i32;
    serialize_fmu_state = "fmi3SerializeFMUState": fn(Instance, FmuState, *mut u8, usize) -> i32;
    deserialize_fmu_state = "fmi3DeserializeFMUState": fn(Instance, *const u8, usize, *mut FmuState) -> i32;
    get_directional_derivative = "fmi3GetDirectionalDerivative": fn(Instance, *const u32, usize, *const u32, usize,
        *const f64, usize, *mut f64, usize) -> i32;
    get_adjoint_derivative = "fmi3GetAdjointDerivative": fn(Instance, *const u32, usize, *const u32, usize,
        *const f64, usize, *mut f64, usize) -> i32;
    enter_configuration_mode = "fmi3EnterConfigurationMode": fn(Instance) -> i32;
    enter_step_mode = "fmi3EnterStepMode": fn(Instance) -> i32;
    get_output_derivatives = "fmi3GetOutputDerivatives": fn(Instance, *const u32, usize, *const i32, *mut f64,
        usize) -> i32;
    enter_event_mode = "fmi3EnterEventMode": fn(Instance) -> i32;
    update_discrete_states = "fmi3UpdateDiscreteStates": fn(Instance, *mut bool, *mut bool, *mut bool, *mut bool,
        *mut bool, *mut f64) -> i32;
    enter_continuous_time_mode = "fmi3EnterContinuousTimeMode": fn(Instance) -> i32;
    completed_integrator_step = "fmi3CompletedIntegratorStep": fn(Instance, bool, *mut bool, *mut bool) -> i32;
    set_time = "fmi3SetTime": fn(Instance, f64) -> i32;
    set_continuous_states = "fmi3SetContinuousStates": fn(Instance, *const f64, usize) -> i32;
    get_continuous_states = "fmi3GetContinuousStates": fn(Instance, *mut f64, usize) -> i32;
    get_continuous_state_derivatives = "fmi3GetContinuousStateDerivatives": fn(Instance, *mut f64, usize) -> i32;
    get_nominals_of_continuous_states = "fmi3GetNominalsOfContinuousStates": fn(Instance, *mut f64, usize) -> i32;
    get_event_indicators = "fmi3GetEventIndicators": fn(Instance, *mut f64, usize) -> i32;
    get_number_of_continuous_states = "fmi3GetNumberOfContinuousStates": fn(Instance, *mut usize) -> i32;
    get_number_of_event_indicators = "fmi3GetNumberOfEventIndicators": fn(Instance, *mut usize) -> i32;
    do_step = "fmi3DoStep": fn(Instance, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> i32;
}

impl Api3 {
    /// fmi3InstantiateCoSimulation with what the tests vary: no resources, not visible, no early
    /// return, no required intermediate variables, no intermediate-update callback.
    ///
    /// # Safety
    /// `env` is what `log` expects and outlives the instance.
    pub unsafe fn co_simulation(
        &self,
        name: &CStr,
        token: &CStr,
        logging_on: bool,
        event_mode: bool,
        env: *mut c_void,
        log: Option<LogMessage>,
    ) -> Instance {
        // SAFETY: C strings; the caller's promise on env and log.
        unsafe {
            (self.instantiate_co_simulation)(
                name.as_ptr(),
                token.as_ptr(),
                ptr::null(),
                false,
                logging_on,
                event_mode,
                false,
                ptr::null(),
                0,
                env,
                log,
                ptr::null(),
            )
        }
    }
}
