//! A small FMI 2.0 Co-Simulation host: it dlopens an FMU binary and drives its C ABI the way an
//! importer does, so `simulate` and the C-API tests exercise the real shared library.

pub mod raw;

use std::ffi::{c_char, c_int, c_void, CString};
use std::fmt;
use std::path::Path;
use std::sync::{Mutex, PoisonError};

pub use raw::FMI2_FUNCTIONS;
use raw::{text, Api, CallbackFunctions, Component, FmuStatePointer, Logger};

use crate::Result;

/// fmi2Status; `Invalid` keeps a value outside the standard's range instead of hiding it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[must_use]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    Invalid(i32),
}

impl Status {
    fn from_raw(raw: c_int) -> Status {
        match raw {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            other => Status::Invalid(other),
        }
    }
}

/// fmi2Type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmuType {
    ModelExchange = 0,
    CoSimulation = 1,
}

/// fmi2StatusKind, the question of fmi2Get*Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus = 0,
    PendingStatus = 1,
    LastSuccessfulTime = 2,
    Terminated = 3,
}

/// Which callbacks fmi2Instantiate gets: tests also need the malformed variants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Callbacks {
    Complete,
    WithoutLogger,
    Null,
}

/// One call of the FMU's logger, with the `%%` the FMU doubles turned back into `%`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogRecord {
    pub instance_name: String,
    pub status: Status,
    pub category: String,
    pub message: String,
}

type LogSink = Mutex<Vec<LogRecord>>;

/// The logger handed to the FMU: appends to the instance's `LogSink` in `environment`.
extern "C" fn record_log(
    environment: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if environment.is_null() {
        return;
    }
    // SAFETY: the only environment this host registers is its instance's boxed LogSink, which
    // outlives the instance; the strings come from the FMU as C strings or NULL.
    let (sink, record) = unsafe {
        let record = LogRecord {
            instance_name: text(instance_name),
            status: Status::from_raw(status),
            category: text(category),
            message: text(message).replace("%%", "%"),
        };
        (&*(environment as *const LogSink), record)
    };
    sink.lock().unwrap_or_else(PoisonError::into_inner).push(record);
}

/// An FMU state saved by fmi2GetFMUstate (or made by fmi2DeSerializeFMUstate). It belongs to
/// the instance that made it: hand it back to that instance's `free_fmu_state`, or it leaks.
#[derive(Debug)]
pub struct FmuState(FmuStatePointer);

/// A loaded FMU binary; dlclose when dropped (instances borrow it, so they go first).
pub struct Library {
    handle: *mut c_void,
    api: Api,
}

impl Library {
    /// dlopens `path` and resolves every function of `FMI2_FUNCTIONS`.
    pub fn load(path: &Path) -> Result<Library> {
        let (handle, api) = raw::open(path)?;
        Ok(Library { handle, api })
    }

    /// fmi2GetTypesPlatform.
    pub fn types_platform(&self) -> String {
        // SAFETY: the function takes no arguments and returns a static C string.
        unsafe { text((self.api.get_types_platform)()) }
    }

    /// fmi2GetVersion.
    pub fn version(&self) -> String {
        // SAFETY: as for types_platform.
        unsafe { text((self.api.get_version)()) }
    }
}

impl Drop for Library {
    fn drop(&mut self) {
        // SAFETY: every Instance borrows the Library, so none is alive here.
        unsafe { libc::dlclose(self.handle) };
    }
}

/// The arguments of fmi2Instantiate, including ones a well-behaved importer never passes.
#[derive(Debug, Clone, Copy)]
pub struct Instantiation<'a> {
    pub name: Option<&'a str>,
    pub fmu_type: FmuType,
    pub guid: &'a str,
    pub callbacks: Callbacks,
    pub logging_on: bool,
}

/// fmi2Instantiate returned NULL; `log` holds what the FMU said about it.
#[derive(Debug)]
pub struct Rejected {
    pub log: Vec<LogRecord>,
}

impl fmt::Display for Rejected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "fmi2Instantiate returned NULL")?;
        self.log.iter().try_for_each(|record| write!(f, "\n  {:?}: {}", record.status, record.message))
    }
}

impl std::error::Error for Rejected {}

/// One FMU instance; fmi2FreeInstance when dropped.
pub struct Instance<'lib> {
    library: &'lib Library,
    component: Component,
    log: Box<LogSink>,
    // Kept alive for the instance's lifetime: the FMU may hold on to the pointer.
    _callbacks: Box<CallbackFunctions>,
}

impl<'lib> Instance<'lib> {
    /// A Co-Simulation instance with complete callbacks, as an importer creates it.
    pub fn instantiate(
        library: &'lib Library,
        name: &str,
        guid: &str,
        logging_on: bool,
    ) -> std::result::Result<Instance<'lib>, Rejected> {
        Instance::instantiate_with(
            library,
            &Instantiation {
                name: Some(name),
                fmu_type: FmuType::CoSimulation,
                guid,
                callbacks: Callbacks::Complete,
                logging_on,
            },
        )
    }

    /// fmi2Instantiate with arbitrary arguments. The strings passed are overwritten after the
    /// call, so an FMU that keeps our pointers instead of copying shows it in its log.
    pub fn instantiate_with(
        library: &'lib Library,
        arguments: &Instantiation,
    ) -> std::result::Result<Instance<'lib>, Rejected> {
        let log: Box<LogSink> = Box::default();
        let callbacks = Box::new(CallbackFunctions {
            logger: (arguments.callbacks == Callbacks::Complete).then_some(record_log as Logger),
            allocate_memory: Some(libc::calloc),
            free_memory: Some(libc::free),
            step_finished: None,
            component_environment: &*log as *const LogSink as *mut c_void,
        });
        let mut name = arguments.name.map(c_bytes);
        let mut guid = c_bytes(arguments.guid);
        // SAFETY: the strings are NUL-terminated and live through the call; the callbacks and
        // the log sink live as long as the returned instance.
        let component = unsafe {
            (library.api.instantiate)(
                name.as_ref().map_or(std::ptr::null(), |name| name.as_ptr().cast()),
                arguments.fmu_type as c_int,
                guid.as_ptr().cast(),
                std::ptr::null(),
                match arguments.callbacks {
                    Callbacks::Null => std::ptr::null(),
                    _ => &*callbacks,
                },
                0,
                c_int::from(arguments.logging_on),
            )
        };
        name.iter_mut().chain([&mut guid]).for_each(|bytes| scrub(bytes));
        if component.is_null() {
            return Err(Rejected { log: log.lock().unwrap_or_else(PoisonError::into_inner).clone() });
        }
        Ok(Instance { library, component, log, _callbacks: callbacks })
    }

    /// Everything the FMU logged for this instance so far.
    pub fn log(&self) -> Vec<LogRecord> {
        self.log.lock().unwrap_or_else(PoisonError::into_inner).clone()
    }

    /// fmi2SetupExperiment; `None` leaves tolerance or stop time undefined.
    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        // SAFETY: a live component; plain values.
        Status::from_raw(unsafe {
            (self.library.api.setup_experiment)(
                self.component,
                c_int::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        })
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.library.api.enter_initialization_mode)(self.component) })
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.library.api.exit_initialization_mode)(self.component) })
    }

    pub fn terminate(&mut self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.library.api.terminate)(self.component) })
    }

    pub fn reset(&mut self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.library.api.reset)(self.component) })
    }

    /// fmi2DoStep with noSetFMUStatePriorToCurrentPoint = true, as fmpy calls it.
    pub fn do_step(&mut self, current_time: f64, step: f64) -> Status {
        // SAFETY: a live component; plain values.
        Status::from_raw(unsafe { (self.library.api.do_step)(self.component, current_time, step, 1) })
    }

    pub fn cancel_step(&mut self) -> Status {
        // SAFETY: a live component.
        Status::from_raw(unsafe { (self.library.api.cancel_step)(self.component) })
    }

    /// fmi2GetFMUstate into a new state; `Err` carries the status when the FMU refused.
    pub fn get_fmu_state(&mut self) -> std::result::Result<FmuState, Status> {
        let mut state: FmuStatePointer = std::ptr::null_mut();
        // SAFETY: a live component; `state` is NULL, so the FMU allocates a new one.
        let status = Status::from_raw(unsafe { (self.library.api.get_fmu_state)(self.component, &mut state) });
        match status {
            Status::Ok | Status::Warning if !state.is_null() => Ok(FmuState(state)),
            _ => Err(status),
        }
    }

    /// fmi2GetFMUstate into an existing state (the FMU overwrites it in place).
    pub fn update_fmu_state(&mut self, state: &mut FmuState) -> Status {
        // SAFETY: a live component and a state it made.
        Status::from_raw(unsafe { (self.library.api.get_fmu_state)(self.component, &mut state.0) })
    }

    pub fn set_fmu_state(&mut self, state: &FmuState) -> Status {
        // SAFETY: a live component and a state it made.
        Status::from_raw(unsafe { (self.library.api.set_fmu_state)(self.component, state.0) })
    }

    /// fmi2FreeFMUstate; the state is gone afterwards whatever the status.
    pub fn free_fmu_state(&mut self, mut state: FmuState) -> Status {
        // SAFETY: a live component and a state it made, freed exactly once (it is moved in).
        Status::from_raw(unsafe { (self.library.api.free_fmu_state)(self.component, &mut state.0) })
    }

    /// fmi2SerializedFMUstateSize.
    pub fn serialized_fmu_state_size(&mut self, state: &FmuState) -> std::result::Result<usize, Status> {
        let mut size = 0;
        // SAFETY: a live component, a state it made and a valid out-pointer.
        let status = Status::from_raw(unsafe {
            (self.library.api.serialized_fmu_state_size)(self.component, state.0, &mut size)
        });
        if status == Status::Ok {
            Ok(size)
        } else {
            Err(status)
        }
    }

    /// fmi2SerializedFMUstateSize, then fmi2SerializeFMUstate into a buffer of that size.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> std::result::Result<Vec<u8>, Status> {
        let mut bytes = vec![0u8; self.serialized_fmu_state_size(state)?];
        // SAFETY: a live component, a state it made and a buffer of the size given.
        let status = Status::from_raw(unsafe {
            (self.library.api.serialize_fmu_state)(self.component, state.0, bytes.as_mut_ptr().cast(), bytes.len())
        });
        if status == Status::Ok {
            Ok(bytes)
        } else {
            Err(status)
        }
    }

    /// fmi2DeSerializeFMUstate into a new state.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> std::result::Result<FmuState, Status> {
        let mut state: FmuStatePointer = std::ptr::null_mut();
        // SAFETY: a live component, a buffer of the length given and a NULL state to fill.
        let status = Status::from_raw(unsafe {
            (self.library.api.deserialize_fmu_state)(self.component, bytes.as_ptr().cast(), bytes.len(), &mut state)
        });
        match status {
            Status::Ok | Status::Warning if !state.is_null() => Ok(FmuState(state)),
            _ => Err(status),
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
    }

    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.get_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
    }

    pub fn get_integer(&self, vrs: &[u32], values: &mut [i32]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.get_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })
    }
    /// fmi2SetDebugLogging; no categories means every category.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let owned: Vec<CString> =
            categories.iter().map(|name| CString::new(*name).expect("category names have no NUL")).collect();
        let pointers: Vec<*const c_char> = owned.iter().map(|name| name.as_ptr()).collect();
        // SAFETY: `pointers` holds pointers.len() C strings that live through the call.
        Status::from_raw(unsafe {
            (self.library.api.set_debug_logging)(self.component, c_int::from(on), pointers.len(), pointers.as_ptr())
        })
    }

    /// fmi2DoStep with an explicit noSetFMUStatePriorToCurrentPoint.
    pub fn do_step_with(&mut self, current_time: f64, step: f64, no_set_fmu_state_prior: bool) -> Status {
        // SAFETY: a live component; plain values.
        Status::from_raw(unsafe {
            (self.library.api.do_step)(self.component, current_time, step, c_int::from(no_set_fmu_state_prior))
        })
    }

    pub fn get_boolean(&self, vrs: &[u32], values: &mut [i32]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.get_boolean)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.set_boolean)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
    }

    /// fmi2GetString; a NULL string the FMU returns reads as `None`.
    pub fn get_string(&self, vrs: &[u32], values: &mut [Option<String>]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        let mut pointers: Vec<*const c_char> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: both arrays hold vrs.len() elements; the FMU fills in C strings or NULL that
        // stay valid until its next call, and they are copied right away.
        let status = Status::from_raw(unsafe {
            (self.library.api.get_string)(self.component, vrs.as_ptr(), vrs.len(), pointers.as_mut_ptr())
        });
        for (value, pointer) in values.iter_mut().zip(pointers) {
            // SAFETY: as above.
            *value = (!pointer.is_null()).then(|| unsafe { text(pointer) });
        }
        status
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        let owned: Vec<CString> =
            values.iter().map(|value| CString::new(*value).expect("FMI strings have no NUL")).collect();
        let pointers: Vec<*const c_char> = owned.iter().map(|value| value.as_ptr()).collect();
        // SAFETY: both arrays hold vrs.len() elements; the strings live through the call.
        Status::from_raw(unsafe {
            (self.library.api.set_string)(self.component, vrs.as_ptr(), vrs.len(), pointers.as_ptr())
        })
    }

    /// fmi2SerializeFMUstate into `buffer` as it is: its length is passed as the size, right
    /// or wrong, so tests can check that the FMU refuses a size other than its own.
    pub fn serialize_fmu_state_into(&mut self, state: &FmuState, buffer: &mut [u8]) -> Status {
        // SAFETY: a live component, a state it made and a buffer of the length passed.
        Status::from_raw(unsafe {
            (self.library.api.serialize_fmu_state)(self.component, state.0, buffer.as_mut_ptr().cast(), buffer.len())
        })
    }

    /// fmi2GetDirectionalDerivative: dv_unknown = J·dv_known for J = ∂unknowns/∂knowns.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Status {
        assert_eq!(knowns.len(), dv_known.len(), "one seed per known");
        assert_eq!(unknowns.len(), dv_unknown.len(), "one result per unknown");
        // SAFETY: each array holds as many elements as the count passed with it.
        Status::from_raw(unsafe {
            (self.library.api.get_directional_derivative)(
                self.component,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                dv_known.as_ptr(),
                dv_unknown.as_mut_ptr(),
            )
        })
    }

    pub fn set_real_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Status {
        assert!(vrs.len() == orders.len() && vrs.len() == values.len(), "one order and value per reference");
        // SAFETY: the three arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.set_real_input_derivatives)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        })
    }

    pub fn get_real_output_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &mut [f64]) -> Status {
        assert!(vrs.len() == orders.len() && vrs.len() == values.len(), "one order and value per reference");
        // SAFETY: the three arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.get_real_output_derivatives)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_mut_ptr(),
            )
        })
    }

    /// fmi2GetStatus: the call's status and the answer (`Invalid(-1)` if the FMU wrote none).
    pub fn get_status(&mut self, kind: StatusKind) -> (Status, Status) {
        let mut value: c_int = -1;
        // SAFETY: a live component and a valid out-pointer.
        let status = unsafe { (self.library.api.get_status)(self.component, kind as c_int, &mut value) };
        (Status::from_raw(status), Status::from_raw(value))
    }

    /// fmi2GetRealStatus: the call's status and the answer (NaN if the FMU wrote none).
    pub fn get_real_status(&mut self, kind: StatusKind) -> (Status, f64) {
        let mut value = f64::NAN;
        // SAFETY: a live component and a valid out-pointer.
        let status = unsafe { (self.library.api.get_real_status)(self.component, kind as c_int, &mut value) };
        (Status::from_raw(status), value)
    }

    /// fmi2GetIntegerStatus: the call's status and the answer.
    pub fn get_integer_status(&mut self, kind: StatusKind) -> (Status, i32) {
        let mut value: c_int = 0;
        // SAFETY: a live component and a valid out-pointer.
        let status = unsafe { (self.library.api.get_integer_status)(self.component, kind as c_int, &mut value) };
        (Status::from_raw(status), value)
    }

    /// fmi2GetBooleanStatus: the call's status and the answer.
    pub fn get_boolean_status(&mut self, kind: StatusKind) -> (Status, bool) {
        let mut value: c_int = 0;
        // SAFETY: a live component and a valid out-pointer.
        let status = unsafe { (self.library.api.get_boolean_status)(self.component, kind as c_int, &mut value) };
        (Status::from_raw(status), value != 0)
    }

    /// fmi2GetStringStatus: the call's status and the answer (`None` if it stayed NULL).
    pub fn get_string_status(&mut self, kind: StatusKind) -> (Status, Option<String>) {
        let mut value: *const c_char = std::ptr::null();
        // SAFETY: a live component and a valid out-pointer; a string the FMU returns is copied
        // before the next call.
        let status = unsafe { (self.library.api.get_string_status)(self.component, kind as c_int, &mut value) };
        // SAFETY: NULL or a C string from the FMU.
        (Status::from_raw(status), (!value.is_null()).then(|| unsafe { text(value) }))
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: the component came from fmi2Instantiate and is freed exactly once.
        unsafe { (self.library.api.free_instance)(self.component) };
    }
}

/// `text` as a NUL-terminated buffer; an interior NUL is a caller bug.
fn c_bytes(text: &str) -> Vec<u8> {
    CString::new(text).expect("FMI strings have no NUL").into_bytes_with_nul()
}

/// Overwrites a C string we lent to the FMU, keeping its terminator.
fn scrub(bytes: &mut [u8]) {
    let end = bytes.len() - 1;
    bytes[..end].fill(b'#');
}
