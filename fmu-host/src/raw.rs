//! The FMI 2.0 C ABI as plain function pointers: the table of the 34 entry points every FMU
//! has, and the 10 of Model Exchange an FMU may add, resolved from a dlopen handle. The safe `Instance` is built on it; tests that must pass what no safe
//! wrapper would (null pointers, foreign components, any call order) use it directly.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::os::unix::ffi::OsStrExt;
use std::path::Path;

use crate::Result;

pub type Component = *mut c_void;
pub type FmuStatePointer = *mut c_void;
/// Declared without the variadic tail: the FMU never passes variadic arguments.
pub type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// fmi2CallbackFunctions; only the FMU reads it.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

impl CallbackFunctions {
    /// A logger that drops every message, and nothing else: for an instance whose log no one
    /// reads (a reference run beside the one under test).
    pub fn quiet() -> CallbackFunctions {
        extern "C" fn drop_message(_: *mut c_void, _: *const c_char, _: c_int, _: *const c_char, _: *const c_char) {}
        CallbackFunctions {
            logger: Some(drop_message),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        }
    }
}

/// Declares a table of typed entry points, the list of their symbols (in the order of the
/// standard's header) and the resolution of the one from the other (raw3.rs declares FMI 3.0's).
macro_rules! fmi_api {
    ($(#[$doc:meta])* $api:ident, $(#[$list_doc:meta])* $list:ident;
     $($field:ident = $symbol:literal: fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        $(#[$list_doc])*
        pub const $list: [&str; [$($symbol),*].len()] = [$($symbol),*];

        $(#[$doc])*
        #[derive(Clone, Copy)]
        pub struct $api {
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        impl $crate::raw::Resolve for $api {
            unsafe fn resolve_with(
                lookup: &dyn Fn(&str) -> $crate::Result<*mut std::ffi::c_void>,
            ) -> $crate::Result<$api> {
                Ok($api {
                    $($field: std::mem::transmute::<*mut std::ffi::c_void, unsafe extern "C" fn($($arg),*) $(-> $ret)?>(
                        lookup($symbol)?,
                    ),)*
                })
            }
        }
    };
}

/// A table of entry points that can be resolved from a dlopen handle.
pub trait Resolve: Sized {
    /// The table of the addresses `lookup` gives for the symbols' names.
    ///
    /// # Safety
    /// Each address must be a function of the standard's C signature for that name, valid
    /// while the table is used (an in-process rlib's export, or a symbol of an open library).
    unsafe fn resolve_with(lookup: &dyn Fn(&str) -> Result<*mut c_void>) -> Result<Self>;

    /// The table of a loaded library's symbols.
    ///
    /// # Safety
    /// `handle` must be a live dlopen handle of a binary of the table's standard, and the
    /// pointers are valid only while it stays open.
    unsafe fn resolve(handle: *mut c_void) -> Result<Self> {
        Self::resolve_with(&|name| symbol(handle, name))
    }
}

fmi_api! {
    /// The entry points of one loaded binary (Copy, Send and Sync: plain function pointers).
    Api,
    /// Every function of the FMI 2.0 Co-Simulation API. Importers such as fmpy resolve all
    /// of them when they load a binary, so one missing symbol makes the FMU unusable.
    FMI2_FUNCTIONS;
    get_types_platform = "fmi2GetTypesPlatform": fn() -> *const c_char;
    get_version = "fmi2GetVersion": fn() -> *const c_char;
    set_debug_logging = "fmi2SetDebugLogging": fn(Component, c_int, usize, *const *const c_char) -> c_int;
    instantiate = "fmi2Instantiate": fn(*const c_char, c_int, *const c_char, *const c_char,
        *const CallbackFunctions, c_int, c_int) -> Component;
    free_instance = "fmi2FreeInstance": fn(Component);
    setup_experiment = "fmi2SetupExperiment": fn(Component, c_int, f64, f64, c_int, f64) -> c_int;
    enter_initialization_mode = "fmi2EnterInitializationMode": fn(Component) -> c_int;
    exit_initialization_mode = "fmi2ExitInitializationMode": fn(Component) -> c_int;
    terminate = "fmi2Terminate": fn(Component) -> c_int;
    reset = "fmi2Reset": fn(Component) -> c_int;
    get_real = "fmi2GetReal": fn(Component, *const u32, usize, *mut f64) -> c_int;
    get_integer = "fmi2GetInteger": fn(Component, *const u32, usize, *mut c_int) -> c_int;
    get_boolean = "fmi2GetBoolean": fn(Component, *const u32, usize, *mut c_int) -> c_int;
    get_string = "fmi2GetString": fn(Component, *const u32, usize, *mut *const c_char) -> c_int;
    set_real = "fmi2SetReal": fn(Component, *const u32, usize, *const f64) -> c_int;
    set_integer = "fmi2SetInteger": fn(Component, *const u32, usize, *const c_int) -> c_int;
    set_boolean = "fmi2SetBoolean": fn(Component, *const u32, usize, *const c_int) -> c_int;
    set_string = "fmi2SetString": fn(Component, *const u32, usize, *const *const c_char) -> c_int;
    get_fmu_state = "fmi2GetFMUstate": fn(Component, *mut FmuStatePointer) -> c_int;
    set_fmu_state = "fmi2SetFMUstate": fn(Component, FmuStatePointer) -> c_int;
    free_fmu_state = "fmi2FreeFMUstate": fn(Component, *mut FmuStatePointer) -> c_int;
    serialized_fmu_state_size = "fmi2SerializedFMUstateSize": fn(Component, FmuStatePointer, *mut usize) -> c_int;
    serialize_fmu_state = "fmi2SerializeFMUstate": fn(Component, FmuStatePointer, *mut c_char, usize) -> c_int;
    deserialize_fmu_state = "fmi2DeSerializeFMUstate": fn(Component, *const c_char, usize,
        *mut FmuStatePointer) -> c_int;
    get_directional_derivative = "fmi2GetDirectionalDerivative": fn(Component, *const u32, usize, *const u32,
        usize, *const f64, *mut f64) -> c_int;
    set_real_input_derivatives = "fmi2SetRealInputDerivatives": fn(Component, *const u32, usize, *const c_int,
        *const f64) -> c_int;
    get_real_output_derivatives = "fmi2GetRealOutputDerivatives": fn(Component, *const u32, usize, *const c_int,
        *mut f64) -> c_int;
    do_step = "fmi2DoStep": fn(Component, f64, f64, c_int) -> c_int;
    cancel_step = "fmi2CancelStep": fn(Component) -> c_int;
    get_status = "fmi2GetStatus": fn(Component, c_int, *mut c_int) -> c_int;
    get_real_status = "fmi2GetRealStatus": fn(Component, c_int, *mut f64) -> c_int;
    get_integer_status = "fmi2GetIntegerStatus": fn(Component, c_int, *mut c_int) -> c_int;
    get_boolean_status = "fmi2GetBooleanStatus": fn(Component, c_int, *mut c_int) -> c_int;
    get_string_status = "fmi2GetStringStatus": fn(Component, c_int, *mut *const c_char) -> c_int;
}

/// fmi2EventInfo.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_of_continuous_states_changed: c_int,
    pub values_of_continuous_states_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

fmi_api! {
    /// Model Exchange's own entry points, when a binary has them.
    ModelExchangeApi,
    /// The functions Model Exchange adds to the common ones.
    FMI2_ME_FUNCTIONS;
    enter_event_mode = "fmi2EnterEventMode": fn(Component) -> c_int;
    new_discrete_states = "fmi2NewDiscreteStates": fn(Component, *mut EventInfo) -> c_int;
    enter_continuous_time_mode = "fmi2EnterContinuousTimeMode": fn(Component) -> c_int;
    completed_integrator_step = "fmi2CompletedIntegratorStep": fn(Component, c_int, *mut c_int, *mut c_int) -> c_int;
    set_time = "fmi2SetTime": fn(Component, f64) -> c_int;
    set_continuous_states = "fmi2SetContinuousStates": fn(Component, *const f64, usize) -> c_int;
    get_derivatives = "fmi2GetDerivatives": fn(Component, *mut f64, usize) -> c_int;
    get_event_indicators = "fmi2GetEventIndicators": fn(Component, *mut f64, usize) -> c_int;
    get_continuous_states = "fmi2GetContinuousStates": fn(Component, *mut f64, usize) -> c_int;
    get_nominals_of_continuous_states = "fmi2GetNominalsOfContinuousStates": fn(Component, *mut f64, usize) -> c_int;
}

/// Model Exchange's entry points of a library `open` loaded, None when it has none of them.
///
/// # Safety
/// `handle` must be a live dlopen handle; the pointers are valid only while it stays open.
pub unsafe fn model_exchange(handle: *mut c_void) -> Option<ModelExchangeApi> {
    <ModelExchangeApi as Resolve>::resolve(handle).ok()
}

/// dlopens `path` (RTLD_NOW | RTLD_LOCAL, as importers do) and resolves every FMI 2.0
/// function; the handle is the caller's to dlclose, after which the `Api` must not be called.
pub fn open(path: &Path) -> Result<(*mut c_void, Api)> {
    open_with(path)
}

/// As [`open`], for any table of entry points (FMI 3.0's: `raw3::Api3`).
pub fn open_with<A: Resolve>(path: &Path) -> Result<(*mut c_void, A)> {
    let c_path = CString::new(path.as_os_str().as_bytes())?;
    // SAFETY: a valid C string; the handle is closed on every path below.
    let handle = unsafe { libc::dlopen(c_path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
    if handle.is_null() {
        // SAFETY: dlerror returns NULL or a C string describing the failed dlopen.
        let reason = unsafe { text(libc::dlerror()) };
        return Err(format!("cannot load {}: {reason}", path.display()).into());
    }
    // SAFETY: `handle` is live; on failure nothing from it is kept.
    match unsafe { A::resolve(handle) } {
        Ok(api) => Ok((handle, api)),
        Err(error) => {
            unsafe { libc::dlclose(handle) };
            Err(format!("{}: {error}", path.display()).into())
        }
    }
}

/// Whether the dynamic loader has the library at `path` mapped (a dlclose that really unloads
/// makes this false: the FMU keeps no thread-local or global state that pins it).
pub fn is_loaded(path: &Path) -> bool {
    let Ok(path) = CString::new(path.as_os_str().as_bytes()) else { return false };
    // SAFETY: RTLD_NOLOAD only looks the library up; a handle it returns is closed at once.
    unsafe {
        let handle = libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_NOLOAD);
        if !handle.is_null() {
            libc::dlclose(handle);
        }
        !handle.is_null()
    }
}

/// The address of `name` in a loaded library.
///
/// # Safety
/// `handle` must be a live dlopen handle.
pub unsafe fn symbol(handle: *mut c_void, name: &str) -> Result<*mut c_void> {
    let c_name = CString::new(name).expect("symbol names have no NUL");
    let address = libc::dlsym(handle, c_name.as_ptr());
    if address.is_null() {
        Err(format!("missing symbol {name}").into())
    } else {
        Ok(address)
    }
}

/// Safety: `text` is NULL or points to a NUL-terminated string.
pub(super) unsafe fn text(text: *const c_char) -> String {
    if text.is_null() {
        String::new()
    } else {
        CStr::from_ptr(text).to_string_lossy().into_owned()
    }
}
