//! What the fuzz targets share: an in-process FMU instance driven through the exported C
//! functions of a model's rlib (the same code as its cdylib), a logger that checks every
//! message, and the oracles (statuses, finite values, errors that say why).
//!
//! Each target links exactly one model crate: VehicleCargo and RoadProfile both export the
//! `fmi2*` symbols, and one binary holding both would call whichever the linker picked. So the
//! harness is generic over [`Target`], and `fuzz_harness::target!(model_crate)` declares, in the
//! target itself, that model's `api` (its `fmi2_exports`), `GUID`, `VARIABLES`, `Fmu`, `vr`,
//! `observed` and `real_parameters`.

#![allow(clippy::missing_safety_doc)]

use std::cell::RefCell;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::marker::PhantomData;
use std::ptr;

pub use fmi2;
use fmi2::types::{CallbackFunctions, Component, FmiString, FmuStatePtr, Logger, Real, Status};
use fmi2::{Causality, ValueType, Variable};

/// The C entry points the harness itself calls, of one model crate.
pub struct Exports {
    pub instantiate: unsafe extern "C" fn(
        FmiString,
        c_int,
        FmiString,
        FmiString,
        *const CallbackFunctions,
        c_int,
        c_int,
    ) -> Component,
    pub free_instance: unsafe extern "C" fn(Component),
    pub free_fmu_state: unsafe extern "C" fn(Component, *mut FmuStatePtr) -> Status,
    pub get_real: unsafe extern "C" fn(Component, *const u32, usize, *mut Real) -> Status,
    pub get_integer: unsafe extern "C" fn(Component, *const u32, usize, *mut c_int) -> Status,
    pub set_real: unsafe extern "C" fn(Component, *const u32, usize, *const Real) -> Status,
    pub set_integer: unsafe extern "C" fn(Component, *const u32, usize, *const c_int) -> Status,
    pub do_step: unsafe extern "C" fn(Component, Real, Real, c_int) -> Status,
    pub get_real_status: unsafe extern "C" fn(Component, c_int, *mut Real) -> Status,
    pub set_fmu_state: unsafe extern "C" fn(Component, FmuStatePtr) -> Status,
    pub serialized_size: unsafe extern "C" fn(Component, FmuStatePtr, *mut usize) -> Status,
    pub serialize: unsafe extern "C" fn(Component, FmuStatePtr, *mut c_char, usize) -> Status,
    pub deserialize: unsafe extern "C" fn(Component, *const c_char, usize, *mut FmuStatePtr) -> Status,
    pub directional_derivative:
        unsafe extern "C" fn(Component, *const u32, usize, *const u32, usize, *const Real, *mut Real) -> Status,
}

/// One model under test: its interface and entry points (`target!` implements it).
pub trait Target: 'static {
    const GUID: &'static str;
    const VARIABLES: &'static [Variable];
    const EXPORTS: Exports;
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
                const EXPORTS: $crate::Exports = $crate::Exports {
                    instantiate: api::fmi2Instantiate,
                    free_instance: api::fmi2FreeInstance,
                    free_fmu_state: api::fmi2FreeFMUstate,
                    get_real: api::fmi2GetReal,
                    get_integer: api::fmi2GetInteger,
                    set_real: api::fmi2SetReal,
                    set_integer: api::fmi2SetInteger,
                    do_step: api::fmi2DoStep,
                    get_real_status: api::fmi2GetRealStatus,
                    set_fmu_state: api::fmi2SetFMUstate,
                    serialized_size: api::fmi2SerializedFMUstateSize,
                    serialize: api::fmi2SerializeFMUstate,
                    deserialize: api::fmi2DeSerializeFMUstate,
                    directional_derivative: api::fmi2GetDirectionalDerivative,
                };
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

/// What the logger saw since the last `take_log`.
#[derive(Default)]
pub struct LogSink {
    pub errors: usize,
    pub messages: Vec<(Status, String)>,
}

/// The FMI 2.0 logger: every message must be a format with each `%` doubled (so a printf-like
/// host prints it verbatim and reads no argument), and pass [`record`].
unsafe extern "C" fn check_log(
    env: *mut c_void,
    instance: *const c_char,
    status: Status,
    category: *const c_char,
    message: *const c_char,
) {
    assert!(!env.is_null() && !instance.is_null() && !category.is_null() && !message.is_null());
    let format = CStr::from_ptr(message).to_str().expect("log messages are UTF-8");
    let mut chars = format.chars();
    while let Some(c) = chars.next() {
        if c == '%' {
            assert_eq!(chars.next(), Some('%'), "an undoubled % in the log format {format:?}");
        }
    }
    record(&*(env as *const RefCell<LogSink>), status, &format.replace("%%", "%"), "fmi2");
}

/// The FMI 3.0 logger (fmi3LogMessageCallback: plain text, no format), for
/// fmi3Instantiate*'s `logMessage` with a `RefCell<LogSink>` as the instance environment.
pub unsafe extern "C" fn check_log3(env: *mut c_void, status: Status, category: *const c_char, message: *const c_char) {
    assert!(!env.is_null() && !category.is_null() && !message.is_null());
    let text = CStr::from_ptr(message).to_str().expect("log messages are UTF-8");
    record(&*(env as *const RefCell<LogSink>), status, text, "fmi3");
}

/// Keeps one message; a warning or an error must start with the name of the function that
/// failed (of the standard `prefix`).
fn record(sink: &RefCell<LogSink>, status: Status, text: &str, prefix: &str) {
    if matches!(status, Status::Error | Status::Warning | Status::Fatal) {
        assert!(text.starts_with(prefix) && text.contains(": "), "a {status:?} that names no function: {text:?}");
    }
    let mut sink = sink.borrow_mut();
    if status == Status::Error {
        sink.errors += 1;
    }
    if sink.messages.len() < 64 {
        sink.messages.push((status, text.to_string()));
    }
}

/// Checks a call's status: a defined one (no Fatal, no Pending), and an Error with a logged
/// reason unless the host switched logging off; then forgets the call's messages.
#[track_caller]
pub fn check_status(sink: &RefCell<LogSink>, errors_logged: bool, status: Status, what: &str) -> Status {
    let mut sink = sink.borrow_mut();
    if status == Status::Error && errors_logged {
        assert!(sink.errors > 0, "{what} returned Error without logging why");
    }
    assert!(status != Status::Fatal, "{what} returned {status:?}");
    sink.errors = 0;
    sink.messages.clear();
    status
}

pub fn callbacks(sink: &RefCell<LogSink>) -> CallbackFunctions {
    // SAFETY: the FMU passes no variadic arguments (it formats messages itself), so a logger
    // declared with exactly the five fixed parameters receives all there is, as in C hosts.
    let logger: Logger = unsafe {
        std::mem::transmute::<unsafe extern "C" fn(_, _, _, _, _), Logger>(
            check_log as unsafe extern "C" fn(_, _, _, _, _),
        )
    };
    CallbackFunctions {
        logger: Some(logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: sink as *const RefCell<LogSink> as *mut c_void,
    }
}

/// One instance of model `M` with its logger; freed (with its saved states) when dropped.
pub struct Fmu<M: Target> {
    pub c: Component,
    pub sink: Box<RefCell<LogSink>>,
    _callbacks: Box<CallbackFunctions>,
    pub states: Vec<FmuStatePtr>,
    /// Errors must be logged unless the fuzzer switched a log category off.
    pub errors_logged: bool,
    model: PhantomData<M>,
}

impl<M: Target> Fmu<M> {
    /// A Co-Simulation instance.
    pub fn new(name: &str) -> Fmu<M> {
        Fmu::with_type(name, 1)
    }

    /// An instance of `fmu_type` (0 Model Exchange, 1 Co-Simulation).
    pub fn with_type(name: &str, fmu_type: c_int) -> Fmu<M> {
        let sink: Box<RefCell<LogSink>> = Box::default();
        let callbacks = Box::new(callbacks(&sink));
        let name = CString::new(name.replace('\0', "")).unwrap();
        let guid = CString::new(M::GUID).unwrap();
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c =
            unsafe { (M::EXPORTS.instantiate)(name.as_ptr(), fmu_type, guid.as_ptr(), ptr::null(), &*callbacks, 0, 0) };
        assert!(!c.is_null(), "fmi2Instantiate refused a valid call");
        Fmu { c, sink, _callbacks: callbacks, states: Vec::new(), errors_logged: true, model: PhantomData }
    }

    /// Checks a call's status: see [`check_status`].
    #[track_caller]
    pub fn check(&self, status: Status, what: &str) -> Status {
        check_status(&self.sink, self.errors_logged, status, what)
    }

    pub fn get_real(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        let mut values = vec![f64::NAN; vrs.len()];
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe { (M::EXPORTS.get_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        (self.check(s, "fmi2GetReal"), values)
    }

    pub fn get_integer(&self, vrs: &[u32]) -> (Status, Vec<i32>) {
        let mut values = vec![0; vrs.len()];
        // SAFETY: both arrays hold vrs.len() elements.
        let s = unsafe { (M::EXPORTS.get_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        (self.check(s, "fmi2GetInteger"), values)
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> Status {
        let n = vrs.len().min(values.len());
        // SAFETY: both arrays hold at least n elements.
        let s = unsafe { (M::EXPORTS.set_real)(self.c, vrs.as_ptr(), n, values.as_ptr()) };
        self.check(s, "fmi2SetReal")
    }

    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> Status {
        let n = vrs.len().min(values.len());
        // SAFETY: both arrays hold at least n elements.
        let s = unsafe { (M::EXPORTS.set_integer)(self.c, vrs.as_ptr(), n, values.as_ptr()) };
        self.check(s, "fmi2SetInteger")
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
            (M::EXPORTS.directional_derivative)(self.c, u, unknowns.len(), k, n, dv.as_ptr(), out.as_mut_ptr())
        };
        let s = self.check(s, "fmi2GetDirectionalDerivative");
        if s == Status::Ok {
            assert!(out.iter().all(|v| v.is_finite()), "directional derivative {out:?} for {dv:?}");
        }
        s
    }

    pub fn do_step(&self, t: f64, h: f64) -> Status {
        // SAFETY: a live component.
        let s = unsafe { (M::EXPORTS.do_step)(self.c, t, h, 1) };
        self.check(s, "fmi2DoStep")
    }

    /// The FMU's current time, when it may be asked (after initialization).
    pub fn time(&self) -> Option<f64> {
        let mut t = f64::NAN;
        // SAFETY: a live component and a valid out-pointer.
        let s = unsafe { (M::EXPORTS.get_real_status)(self.c, 2, &mut t) };
        // Refused outside stepComplete/terminated: that error is expected, not a finding.
        self.sink.borrow_mut().errors = 0;
        (s == Status::Ok).then_some(t)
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
        // SAFETY: our live component and state, and buffers of the sizes passed.
        unsafe {
            if self.check((M::EXPORTS.serialized_size)(self.c, state, &mut size), "fmi2SerializedFMUstateSize")
                != Status::Ok
            {
                return false;
            }
            let mut bytes = vec![0u8; size];
            let s = (M::EXPORTS.serialize)(self.c, state, bytes.as_mut_ptr().cast(), size);
            if self.check(s, "fmi2SerializeFMUstate") != Status::Ok {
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
            let s = (M::EXPORTS.deserialize)(target.c, bytes.as_ptr().cast(), bytes.len(), &mut restored);
            let s = target.check(s, "fmi2DeSerializeFMUstate");
            if bytes == intact {
                assert_eq!(s, Status::Ok, "an intact serialized state was refused");
            }
            if restored.is_null() {
                return false;
            }
            target.check((M::EXPORTS.set_fmu_state)(target.c, restored), "fmi2SetFMUstate");
            target.assert_observations_finite("a deserialized state");
            target.check((M::EXPORTS.free_fmu_state)(target.c, &mut restored), "fmi2FreeFMUstate");
            true
        }
    }
}

impl<M: Target> Drop for Fmu<M> {
    fn drop(&mut self) {
        // SAFETY: states and component are ours and freed once.
        unsafe {
            for mut s in std::mem::take(&mut self.states) {
                let _ = (M::EXPORTS.free_fmu_state)(self.c, &mut s);
            }
            (M::EXPORTS.free_instance)(self.c);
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

/// A value reference: mostly one of the model's, sometimes anything.
#[derive(arbitrary::Arbitrary, Debug, Clone, Copy)]
pub enum Vr {
    Known(u8),
    Any(u32),
}

impl Vr {
    /// The value reference, with `n` the number of the model's variables.
    pub fn get(self, n: usize) -> u32 {
        match self {
            Vr::Known(i) => i as u32 % n as u32,
            Vr::Any(v) => v,
        }
    }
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

/// A time for a call that takes one: the FMU's own, an offset from it, or anything.
#[derive(arbitrary::Arbitrary, Debug, Clone, Copy)]
pub enum When {
    Now,
    NowPlus(Num),
    Absolute(Num),
}

impl When {
    pub fn at(self, now: f64) -> f64 {
        match self {
            When::Now => now,
            When::NowPlus(d) => now + d.value(),
            When::Absolute(t) => t.value(),
        }
    }
}

/// A fuzzed number: raw bits, the specials, or a value spread over many decades.
#[derive(arbitrary::Arbitrary, Debug, Clone, Copy)]
pub enum Num {
    Bits(u64),
    Nan,
    Inf,
    NegInf,
    Zero,
    NegZero,
    /// sign · mantissa/65535 · 10^exponent, exponent in −12..=12 (and rarely beyond).
    Decades(bool, u16, i8),
}

impl Num {
    pub fn value(self) -> f64 {
        match self {
            Num::Bits(b) => f64::from_bits(b),
            Num::Nan => f64::NAN,
            Num::Inf => f64::INFINITY,
            Num::NegInf => f64::NEG_INFINITY,
            Num::Zero => 0.0,
            Num::NegZero => -0.0,
            Num::Decades(negative, mantissa, exponent) => {
                let exponent = if exponent.unsigned_abs() > 100 { exponent as i32 * 3 } else { exponent as i32 % 13 };
                let v = (mantissa as f64 / 65535.0) * 10f64.powi(exponent);
                if negative {
                    -v
                } else {
                    v
                }
            }
        }
    }
}
