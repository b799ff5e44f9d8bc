//! What the fuzz targets share: an in-process FMU instance driven through the exported C
//! functions of a model's rlib (the same code as its cdylib) by the repository's one host
//! (`fmu-host`: its symbol table, callbacks and log), the checks of every logged message, and
//! the oracles (statuses, finite values, errors that say why).
//!
//! Each target links exactly one model crate: VehicleCargo and RoadProfile both export the
//! `fmi2*` symbols, and one binary holding both would call whichever the linker picked. So the
//! harness is generic over [`Target`], and `fuzz_harness::target!(model_crate)` declares, in the
//! target itself, that model's `api` (its `fmi2_exports`), `GUID`, `VARIABLES`, `Fmu`, `vr`,
//! `observed` and `real_parameters`. The host's table of the model's entry points is filled
//! from the rlib's functions (`in_process!`) instead of dlsym: a fuzz binary exports no symbols.

#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_int, c_void};
use std::marker::PhantomData;
use std::ops::Deref;
use std::ptr;

mod inputs;

pub use fmi2;
use fmi2::types::{FmuStatePtr, Status};
use fmi2::{Causality, ValueType, Variable};
pub use fmu_host;
use fmu_host::raw::Api;
use fmu_host::{FmuType, Log, LogRecord, RawInstance};
pub use inputs::{assert_tolerance_checked, tolerance, Num, Vr, When};

/// One model under test: its interface and entry points (`target!` implements it).
pub trait Target: 'static {
    const GUID: &'static str;
    const VARIABLES: &'static [Variable];
    /// The model's FMI 2.0 entry points, in this process, as the host's table.
    fn api() -> Api;
}

/// The host's table of FMI 2.0 entry points from the functions of the module `$exports` (a
/// model's `fmi2_exports`), each found by its symbol's name.
#[macro_export]
macro_rules! in_process {
    ($exports:path) => {
        $crate::in_process!(@table $exports; fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging
            fmi2Instantiate fmi2FreeInstance fmi2SetupExperiment fmi2EnterInitializationMode
            fmi2ExitInitializationMode fmi2Terminate fmi2Reset fmi2GetReal fmi2GetInteger
            fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean fmi2SetString
            fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize
            fmi2SerializeFMUstate fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative
            fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives fmi2DoStep fmi2CancelStep
            fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus
            fmi2GetStringStatus)
    };
    (@table $exports:path; $($name:ident)*) => {{
        use $exports as exports;
        let lookup = |name: &str| -> $crate::fmu_host::Result<*mut std::ffi::c_void> {
            match name {
                $(stringify!($name) => Ok(exports::$name as *mut std::ffi::c_void),)*
                _ => Err(format!("the harness does not know {name}").into()),
            }
        };
        // SAFETY: the functions are the model's exports of FMI 2.0's C signatures, and live
        // as long as the process.
        unsafe { <$crate::fmu_host::raw::Api as $crate::fmu_host::raw::Resolve>::resolve_with(&lookup) }
            .unwrap_or_else(|error| panic!("{error}"))
    }};
}

/// Declares, in a fuzz target, the model crate `$model` as the one under test: a module
/// `target` with `Model` (its [`Target`]), `api` (its exported C functions), `GUID`,
/// `VARIABLES`, `Fmu` and the helpers `vr`, `observed` and `real_parameters`.
#[macro_export]
macro_rules! target {
    ($model:ident) => {
        mod target {
            #![allow(dead_code)]
            pub use $model::fmi2_exports as api;
            pub use $model::package::{GUID, VARIABLES};

            pub struct Model;

            impl $crate::Target for Model {
                const GUID: &'static str = GUID;
                const VARIABLES: &'static [$crate::fmi2::Variable] = &VARIABLES;
                fn api() -> $crate::fmu_host::raw::Api {
                    static API: std::sync::OnceLock<$crate::fmu_host::raw::Api> = std::sync::OnceLock::new();
                    *API.get_or_init(|| $crate::in_process!($model::fmi2_exports))
                }
            }

            pub type Fmu = $crate::Fmu<Model>;

            /// Value reference of a variable name.
            pub fn vr(name: &str) -> u32 {
                $crate::vr(&VARIABLES, name)
            }

            /// Outputs, locals and calculated parameters.
            pub fn observed() -> Vec<u32> {
                $crate::observed(&VARIABLES)
            }

            /// The Real parameters with their declared ranges.
            pub fn real_parameters() -> Vec<(u32, f64, f64)> {
                $crate::real_parameters(&VARIABLES)
            }
        }
    };
}

/// fmi2Status (or fmi3Status) from a call through the host's table; any other value is a
/// finding.
#[track_caller]
pub fn status(raw: c_int, what: &str) -> Status {
    match raw {
        0 => Status::Ok,
        1 => Status::Warning,
        2 => Status::Discard,
        3 => Status::Error,
        4 => Status::Fatal,
        other => panic!("{what} returned the undefined status {other}"),
    }
}

/// Checks every message `log` holds and forgets them; returns how many were refusals (errors,
/// and discards or warnings when `discarded`: a Discard is logged as either). Each must
/// have a text and name its category; under FMI 2.0 (`instance` given) come with the instance's name and be a
/// format with each `%` doubled (so a printf-like host prints it verbatim and reads no
/// argument); a warning or an error must start with the name of the function that failed (of
/// the standard `prefix`).
#[track_caller]
pub fn check_log(log: &Log, prefix: &str, instance: Option<&str>) -> usize {
    refusals_logged(log, prefix, instance, false)
}

fn refusals_logged(log: &Log, prefix: &str, instance: Option<&str>, discarded: bool) -> usize {
    use fmu_host::Status as Logged;
    let records = log.records();
    log.clear();
    let refusal = |status| match status {
        Logged::Error => true,
        Logged::Discard | Logged::Warning => discarded,
        _ => false,
    };
    records.iter().filter(|r| refusal(check_record(r, prefix, instance))).count()
}

/// One message's checks (see `check_log`); its status.
#[track_caller]
fn check_record(r: &LogRecord, prefix: &str, instance: Option<&str>) -> fmu_host::Status {
    use fmu_host::Status as Logged;
    assert!(!r.category.is_empty() && !r.format.is_empty(), "a message without a category or a text: {r:?}");
    assert!(!r.format.contains(char::REPLACEMENT_CHARACTER), "a log message that is not UTF-8: {r:?}");
    if let Some(name) = instance {
        assert_eq!(r.instance_name, name, "a message for another instance name");
        let mut chars = r.format.chars();
        while let Some(c) = chars.next() {
            if c == '%' {
                assert_eq!(chars.next(), Some('%'), "an undoubled % in the log format {:?}", r.format);
            }
        }
    }
    if matches!(r.status, Logged::Error | Logged::Discard | Logged::Warning | Logged::Fatal) {
        let (status, text) = (r.status, &r.message);
        assert!(text.starts_with(prefix) && text.contains(": "), "a {status:?} that names no function: {text:?}");
    }
    r.status
}

/// Checks a call's status: a defined one (no Fatal), and an Error or Discard with a logged reason unless
/// the host switched logging off; and every message since the last check (`check_log`).
#[track_caller]
pub fn check_status(
    log: &Log,
    prefix: &str,
    instance: Option<&str>,
    errors_logged: bool,
    status: Status,
    what: &str,
) -> Status {
    let errors = refusals_logged(log, prefix, instance, status == Status::Discard);
    if matches!(status, Status::Error | Status::Discard) && errors_logged {
        assert!(errors > 0, "{what} returned {status:?} without logging why");
    }
    assert!(status != Status::Fatal, "{what} returned {status:?}");
    status
}

/// The texts of the messages since the last check.
pub fn messages(log: &[LogRecord]) -> Vec<String> {
    log.iter().map(|r| r.message.clone()).collect()
}

/// One instance of model `M` through the host (its callbacks and log, logging off, as a
/// plain importer leaves it); freed (with its saved states) when dropped.
pub struct Fmu<M: Target> {
    raw: RawInstance,
    name: String,
    pub states: Vec<FmuStatePtr>,
    /// Errors must be logged unless the fuzzer switched a log category off.
    pub errors_logged: bool,
    model: PhantomData<M>,
}

/// The host's instance: its table (`api`), component (`c`) and `log`.
impl<M: Target> Deref for Fmu<M> {
    type Target = RawInstance;
    fn deref(&self) -> &RawInstance {
        &self.raw
    }
}

impl<M: Target> Fmu<M> {
    /// A Co-Simulation instance.
    pub fn new(name: &str) -> Fmu<M> {
        Fmu::with_type(name, 1)
    }

    /// An instance of `fmu_type` (0 Model Exchange, 1 Co-Simulation).
    pub fn with_type(name: &str, fmu_type: c_int) -> Fmu<M> {
        let name = name.replace('\0', "");
        let fmu_type = if fmu_type == 0 { FmuType::ModelExchange } else { FmuType::CoSimulation };
        let raw = RawInstance::instantiate(M::api(), &name, fmu_type, M::GUID, false)
            .unwrap_or_else(|log| panic!("fmi2Instantiate refused a valid call: {log:?}"));
        let fmu = Fmu { raw, name, states: Vec::new(), errors_logged: true, model: PhantomData };
        check_log(fmu.raw.log_capture(), "fmi2", Some(&fmu.name));
        fmu
    }

    /// Checks a call's status and its messages: see [`check_status`].
    #[track_caller]
    pub fn check(&self, status: Status, what: &str) -> Status {
        check_status(self.raw.log_capture(), "fmi2", Some(&self.name), self.errors_logged, status, what)
    }

    /// What the FMU logged since the last check.
    pub fn messages(&self) -> Vec<String> {
        messages(&self.log())
    }

    pub fn get_real(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        let mut values = vec![f64::NAN; vrs.len()];
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe { (self.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        (self.check(status(s, "fmi2GetReal"), "fmi2GetReal"), values)
    }

    pub fn get_integer(&self, vrs: &[u32]) -> (Status, Vec<i32>) {
        let mut values = vec![0; vrs.len()];
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe { (self.api.get_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        (self.check(status(s, "fmi2GetInteger"), "fmi2GetInteger"), values)
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> Status {
        let n = vrs.len().min(values.len());
        // SAFETY: both arrays hold at least n elements.
        let s = unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), n, values.as_ptr()) };
        self.check(status(s, "fmi2SetReal"), "fmi2SetReal")
    }

    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> Status {
        let n = vrs.len().min(values.len());
        // SAFETY: both arrays hold at least n elements.
        let s = unsafe { (self.api.set_integer)(self.c, vrs.as_ptr(), n, values.as_ptr()) };
        self.check(status(s, "fmi2SetInteger"), "fmi2SetInteger")
    }

    /// fmi2GetDirectionalDerivative of `unknowns` for the seeds `dv` on `knowns`; with fmi2OK
    /// every value must be finite.
    #[track_caller]
    pub fn directional_derivative(&self, unknowns: &[u32], knowns: &[u32], dv: &[f64]) -> Status {
        let mut out = vec![f64::NAN; unknowns.len()];
        let (u, k) = (unknowns.as_ptr(), knowns.as_ptr());
        let n = knowns.len().min(dv.len());
        // SAFETY: each array holds the count passed with it.
        let s = unsafe {
            (self.api.get_directional_derivative)(self.c, u, unknowns.len(), k, n, dv.as_ptr(), out.as_mut_ptr())
        };
        let what = "fmi2GetDirectionalDerivative";
        let s = self.check(status(s, what), what);
        if s == Status::Ok {
            assert!(out.iter().all(|v| v.is_finite()), "directional derivative {out:?} for {dv:?}");
        }
        s
    }

    pub fn do_step(&self, t: f64, h: f64) -> Status {
        // SAFETY: a live component.
        let s = unsafe { (self.api.do_step)(self.c, t, h, 1) };
        self.check(status(s, "fmi2DoStep"), "fmi2DoStep")
    }

    /// The FMU's current time, when it may be asked (after initialization).
    pub fn time(&self) -> Option<f64> {
        let mut t = f64::NAN;
        // SAFETY: a live component and a valid out-pointer.
        let s = unsafe { (self.api.get_real_status)(self.c, 2, &mut t) };
        // Refused outside stepComplete/terminated: that error is expected, not a finding.
        check_log(self.raw.log_capture(), "fmi2", Some(&self.name));
        (status(s, "fmi2GetRealStatus") == Status::Ok).then_some(t)
    }

    /// Every output and local, and the calculated parameters: when the read succeeds, all finite.
    #[track_caller]
    pub fn assert_observations_finite(&self, context: &str) {
        let vrs = observed(M::VARIABLES);
        let (s, values) = self.get_real(&vrs);
        if s == Status::Ok {
            for (vr, v) in vrs.iter().zip(&values) {
                assert!(v.is_finite(), "{context}: {} = {v} read with fmi2OK", M::VARIABLES[*vr as usize].name);
            }
        }
    }
    /// Serializes `state` (one of this instance's), damages it (`flips` xor bytes, then
    /// `truncate`), deserializes it into `target` and, when accepted, restores it there and
    /// frees it. An intact blob must be accepted; a restored one must read finite. Returns
    /// whether a state was restored. Safety: `state` is a handle of this instance's library (a
    /// live state of this instance, or one the FMU must refuse).
    pub unsafe fn transfer(
        &self,
        state: FmuStatePtr,
        flips: &[(u16, u8)],
        truncate: Option<u16>,
        target: &Fmu<M>,
    ) -> bool {
        let mut size = 0usize;
        let checked = |fmu: &Fmu<M>, s: c_int, what: &str| fmu.check(status(s, what), what);
        // SAFETY: our live component and state, and buffers of the sizes passed.
        unsafe {
            let what = "fmi2SerializedFMUstateSize";
            if checked(self, (self.api.serialized_fmu_state_size)(self.c, state, &mut size), what) != Status::Ok {
                return false;
            }
            let mut bytes = vec![0u8; size];
            let s = (self.api.serialize_fmu_state)(self.c, state, bytes.as_mut_ptr().cast(), size);
            if checked(self, s, "fmi2SerializeFMUstate") != Status::Ok {
                return false;
            }
            let intact = bytes.clone();
            for (at, xor) in flips.iter().take(8) {
                if !bytes.is_empty() {
                    let i = *at as usize % bytes.len();
                    bytes[i] ^= xor;
                }
            }
            if let Some(n) = truncate {
                bytes.truncate(n as usize);
            }
            let mut restored: FmuStatePtr = ptr::null_mut();
            let s = (self.api.deserialize_fmu_state)(target.c, bytes.as_ptr().cast(), bytes.len(), &mut restored);
            let s = checked(target, s, "fmi2DeSerializeFMUstate");
            if bytes == intact {
                assert_eq!(s, Status::Ok, "an intact serialized state was refused");
            }
            if restored.is_null() {
                return false;
            }
            checked(target, (self.api.set_fmu_state)(target.c, restored), "fmi2SetFMUstate");
            target.assert_observations_finite("a deserialized state");
            checked(target, (self.api.free_fmu_state)(target.c, &mut restored), "fmi2FreeFMUstate");
            true
        }
    }
}

impl<M: Target> Drop for Fmu<M> {
    fn drop(&mut self) {
        // SAFETY: the states are ours and freed once; the host frees the instance after.
        unsafe {
            for mut s in std::mem::take(&mut self.states) {
                let _ = (self.api.free_fmu_state)(self.c, &mut s);
            }
        }
    }
}

/// Value reference of a variable name.
pub fn vr(variables: &[Variable], name: &str) -> u32 {
    variables.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

/// Outputs, locals and calculated parameters.
pub fn observed(variables: &[Variable]) -> Vec<u32> {
    variables
        .iter()
        .filter(|v| matches!(v.causality, Causality::Output | Causality::Local | Causality::CalculatedParameter))
        .map(|v| v.vr)
        .collect()
}

/// The Real parameters with their declared ranges.
pub fn real_parameters(variables: &[Variable]) -> Vec<(u32, f64, f64)> {
    variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter && v.value_type == ValueType::Real)
        .map(|v| (v.vr, v.min.unwrap_or(f64::MIN), v.max.unwrap_or(f64::MAX)))
        .collect()
}

/// What a target does with FMU states: save one (into slot `k % 4` when `k & 0x80` reuses it),
/// restore, free, or serialize one, damage it (`flips` xor bytes, then `truncate`) and
/// deserialize it into instance `to` (the target says which).
#[derive(arbitrary::Arbitrary, Debug)]
pub enum StateOp {
    Get(u8),
    Set(u8),
    Free(u8),
    Transfer { slot: u8, flips: Vec<(u16, u8)>, truncate: Option<u16>, to: u8 },
}

/// One standard's FMU-state calls (FMI 2.0's and 3.0's have the same C shapes), by name.
pub struct StateCalls {
    pub get: (&'static str, unsafe extern "C" fn(*mut c_void, *mut FmuStatePtr) -> Status),
    pub set: (&'static str, unsafe extern "C" fn(*mut c_void, FmuStatePtr) -> Status),
    pub free: (&'static str, unsafe extern "C" fn(*mut c_void, *mut FmuStatePtr) -> Status),
}

impl StateOp {
    /// Runs a save, restore or free on instance `c` with its saved `states`, each status
    /// through `check`; returns whether a state was restored. A transfer is the target's own
    /// (it needs the other instances): nothing happens here.
    pub unsafe fn run(
        &self,
        calls: &StateCalls,
        c: *mut c_void,
        states: &mut Vec<FmuStatePtr>,
        check: impl Fn(Status, &str) -> Status,
    ) -> bool {
        let slot = |k: u8, n: usize| k as usize % n.max(1);
        match *self {
            StateOp::Get(k) => {
                let mut state = match states.get(k as usize % 4) {
                    Some(&s) if k & 0x80 != 0 => s,
                    _ => ptr::null_mut(),
                };
                let reused = !state.is_null();
                check((calls.get.1)(c, &mut state), calls.get.0);
                if !reused && !state.is_null() {
                    states.push(state);
                }
                false
            }
            StateOp::Set(k) => match states.get(slot(k, states.len())) {
                Some(&state) => check((calls.set.1)(c, state), calls.set.0) == Status::Ok,
                None => false,
            },
            StateOp::Free(k) => {
                if !states.is_empty() {
                    let mut state = states.remove(slot(k, states.len()));
                    if check((calls.free.1)(c, &mut state), calls.free.0) != Status::Ok {
                        states.push(state);
                    }
                }
                false
            }
            StateOp::Transfer { .. } => false,
        }
    }
}

/// Model Exchange's calls of one standard on one instance, each with its status checked, for
/// [`euler_step`]: read states and derivatives, set the time and the states, complete the step.
pub struct MeCalls<'a> {
    pub states: &'a dyn Fn(&mut [f64]) -> Status,
    pub derivatives: &'a dyn Fn(&mut [f64]) -> Status,
    pub set_time: &'a dyn Fn(f64) -> Status,
    pub set_states: &'a dyn Fn(&[f64]) -> Status,
    pub completed: &'a dyn Fn() -> Status,
}

/// One explicit Euler step of `h` from time `*t` with `nx` states, as an ME integrator makes
/// it; states and derivatives read with OK must be finite. Returns whether the step was
/// completed (`*t` is the time last accepted).
pub fn euler_step(calls: &MeCalls, nx: usize, t: &mut f64, h: f64) -> bool {
    let (mut x, mut dx) = (vec![f64::NAN; nx], vec![f64::NAN; nx]);
    if (calls.states)(&mut x) != Status::Ok || (calls.derivatives)(&mut dx) != Status::Ok {
        return false;
    }
    assert!(x.iter().chain(&dx).all(|v| v.is_finite()), "states {x:?}, derivatives {dx:?} read with OK");
    if (calls.set_time)(*t + h) != Status::Ok {
        return false;
    }
    *t += h;
    x.iter_mut().zip(&dx).for_each(|(x, dx)| *x += h * dx);
    // A completed step may warn that the model left its range (docs/validity.md): still taken.
    (calls.set_states)(&x) == Status::Ok && matches!((calls.completed)(), Status::Ok | Status::Warning)
}
