//! The C symbols of the FMI 3.0 API, as one table: each line names a symbol, its C signature
//! and the [`ffi`](crate::ffi) function it forwards to, so a symbol cannot be declared with one
//! signature and called with another. Every function of fmi3Functions.h is there, for every
//! model; the ones this FMU does not offer (its modelDescription says which) answer fmi3Error
//! with the reason.

/// Exports the functions of the FMI 3.0 API for one model type, beside its `fmi2*` ones. With
/// `model_exchange` the model implements [`ContinuousStates`](fmi_core::ContinuousStates) and
/// Model Exchange's functions run it (`MODEL_EXCHANGE` says whether
/// fmi3InstantiateModelExchange accepts); without, it offers Co-Simulation only, and the lines
/// of the table marked `[model_exchange]` answer fmi3Error without reaching the model (so it
/// need not know of continuous states).
#[macro_export]
macro_rules! export_fmi3 {
    (@indicators model_exchange) => {
        Indicators::DECLARED
    };
    (@indicators co_simulation) => {
        Indicators::NONE
    };
    ($model:ty, model_exchange) => {
        $crate::export_fmi3!(@table $model, model_exchange);
    };
    ($model:ty) => {
        $crate::export_fmi3!(@table $model, co_simulation);
    };
    (@table $model:ty, $offers:ident) => {
        /// The FMI 3.0 entry points. Safety: the FMI 3.0 standard's contract on every pointer.
        pub mod fmi3_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::*;
            use std::ffi::c_char;
            use $crate::ffi;
            use $crate::fmi_core::ffi as core_ffi;
            use $crate::fmi_core::Call;
            use $crate::instance::Indicators;
            use $crate::types::*;
            use $crate::ValueType;
            type M = $model;
            type I = $crate::Instance<M>;
            /// Why the clock and interval functions refuse.
            const NO_CLOCKS: &str = "this FMU has no clocks";
            /// The event indicators fmi3GetFloat64 answers (none without Model Exchange).
            const INDICATORS: Indicators<M> = $crate::export_fmi3!(@indicators $offers);

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                ffi::VERSION.as_ptr()
            }
            $crate::fmi_core::fmu_state_symbols!(I: fmi3GetFMUState, fmi3SetFMUState, fmi3FreeFMUState,
                fmi3SerializedFMUStateSize, fmi3SerializeFMUState, fmi3DeserializeFMUState);
            $crate::fmi3_symbols! { $offers;
                fmi3SetDebugLogging(c: InstancePtr, on: Boolean, n: usize, cats: *const FmiString) -> Status
                    = ffi::set_debug_logging::<M>(c, on, n, cats);
                fmi3InstantiateCoSimulation(name: FmiString, token: FmiString, _resource_path: FmiString,
                    _visible: Boolean, logging_on: Boolean, event_mode_used: Boolean, _early_return_allowed: Boolean,
                    _required: *const ValueReference, n_required: usize, env: InstanceEnvironment,
                    log: Option<LogMessage>, _intermediate_update: Option<IntermediateUpdate>) -> InstancePtr
                    = ffi::instantiate_co_simulation::<M>(name, token, logging_on, event_mode_used, n_required, env, log);
                fmi3InstantiateScheduledExecution(name: FmiString, _token: FmiString, _resource_path: FmiString,
                    _visible: Boolean, _logging_on: Boolean, env: InstanceEnvironment, log: Option<LogMessage>,
                    _clock_update: Option<ClockUpdate>, _lock: Option<Preemption>, _unlock: Option<Preemption>) -> InstancePtr
                    = { ffi::refuse_scheduled_execution(name, env, log); std::ptr::null_mut() };
                fmi3InstantiateModelExchange(name: FmiString, token: FmiString, _resource_path: FmiString,
                    _visible: Boolean, logging_on: Boolean, env: InstanceEnvironment, log: Option<LogMessage>)
                    -> InstancePtr = ffi::instantiate_model_exchange::<M>(name, token, logging_on, env, log);
                fmi3FreeInstance(c: InstancePtr) -> () = core_ffi::free_instance::<I>(c);
                fmi3EnterInitializationMode(c: InstancePtr, tol_defined: Boolean, tol: f64, start: f64, stop_defined: Boolean,
                    stop: f64) -> Status = ffi::enter_initialization_mode::<M>(c, tol_defined, tol, start, stop_defined, stop);
                fmi3ExitInitializationMode(c: InstancePtr) -> Status
                    = ffi::simple::<M>(c, "fmi3ExitInitializationMode", |i| i.exit_initialization_mode());
                fmi3Terminate(c: InstancePtr) -> Status = ffi::simple::<M>(c, "fmi3Terminate", |i| i.terminate());
                fmi3Reset(c: InstancePtr) -> Status = ffi::simple::<M>(c, "fmi3Reset", |i| i.reset());

                fmi3GetFloat64(c: InstancePtr, vr: *const ValueReference, n: usize, v: *mut f64, nv: usize) -> Status
                    = ffi::get::<M, f64>(c, "fmi3GetFloat64", vr, n, v, nv, |i, vrs, v| i.get_float64(vrs, v, &INDICATORS));
                fmi3SetFloat64(c: InstancePtr, vr: *const ValueReference, n: usize, v: *const f64, nv: usize) -> Status
                    = ffi::set::<M, f64>(c, "fmi3SetFloat64", vr, n, v, nv, |i, vrs, v| i.set_float64(vrs, v, &INDICATORS));
                fmi3GetInt32(c: InstancePtr, vr: *const ValueReference, n: usize, v: *mut i32, nv: usize) -> Status
                    = ffi::get_integers::<M, i32>(c, "fmi3GetInt32", ValueType::Integer, vr, n, v, nv);
                fmi3SetInt32(c: InstancePtr, vr: *const ValueReference, n: usize, v: *const i32, nv: usize) -> Status
                    = ffi::set_integers::<M, i32>(c, "fmi3SetInt32", ValueType::Integer, vr, n, v, nv);
                fmi3GetInt64(c: InstancePtr, vr: *const ValueReference, n: usize, v: *mut i64, nv: usize) -> Status
                    = ffi::get_integers::<M, i64>(c, "fmi3GetInt64", ValueType::Enumeration, vr, n, v, nv);
                fmi3SetInt64(c: InstancePtr, vr: *const ValueReference, n: usize, v: *const i64, nv: usize) -> Status
                    = ffi::set_integers::<M, i64>(c, "fmi3SetInt64", ValueType::Enumeration, vr, n, v, nv);
                fmi3GetFloat32(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *mut f32, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3GetFloat32", Call::Get, "Float32", vr, n, Some(nv));
                fmi3SetFloat32(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *const f32, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3SetFloat32", Call::Set, "Float32", vr, n, Some(nv));
                fmi3GetInt8(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *mut i8, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3GetInt8", Call::Get, "Int8", vr, n, Some(nv));
                fmi3SetInt8(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *const i8, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3SetInt8", Call::Set, "Int8", vr, n, Some(nv));
                fmi3GetUInt8(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *mut u8, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3GetUInt8", Call::Get, "UInt8", vr, n, Some(nv));
                fmi3SetUInt8(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *const u8, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3SetUInt8", Call::Set, "UInt8", vr, n, Some(nv));
                fmi3GetInt16(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *mut i16, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3GetInt16", Call::Get, "Int16", vr, n, Some(nv));
                fmi3SetInt16(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *const i16, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3SetInt16", Call::Set, "Int16", vr, n, Some(nv));
                fmi3GetUInt16(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *mut u16, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3GetUInt16", Call::Get, "UInt16", vr, n, Some(nv));
                fmi3SetUInt16(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *const u16, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3SetUInt16", Call::Set, "UInt16", vr, n, Some(nv));
                fmi3GetUInt32(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *mut u32, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3GetUInt32", Call::Get, "UInt32", vr, n, Some(nv));
                fmi3SetUInt32(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *const u32, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3SetUInt32", Call::Set, "UInt32", vr, n, Some(nv));
                fmi3GetUInt64(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *mut u64, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3GetUInt64", Call::Get, "UInt64", vr, n, Some(nv));
                fmi3SetUInt64(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *const u64, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3SetUInt64", Call::Set, "UInt64", vr, n, Some(nv));
                fmi3GetBoolean(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *mut Boolean, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3GetBoolean", Call::Get, "Boolean", vr, n, Some(nv));
                fmi3SetBoolean(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *const Boolean, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3SetBoolean", Call::Set, "Boolean", vr, n, Some(nv));
                fmi3GetString(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *mut FmiString, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3GetString", Call::Get, "String", vr, n, Some(nv));
                fmi3SetString(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *const FmiString, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3SetString", Call::Set, "String", vr, n, Some(nv));
                fmi3GetBinary(c: InstancePtr, vr: *const ValueReference, n: usize, _sizes: *mut usize,
                    _v: *mut *const u8, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3GetBinary", Call::Get, "Binary", vr, n, Some(nv));
                fmi3SetBinary(c: InstancePtr, vr: *const ValueReference, n: usize, _sizes: *const usize,
                    _v: *const *const u8, nv: usize) -> Status
                    = ffi::none::<M>(c, "fmi3SetBinary", Call::Set, "Binary", vr, n, Some(nv));
                fmi3GetClock(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *mut Boolean) -> Status
                    = ffi::none::<M>(c, "fmi3GetClock", Call::Get, "Clock", vr, n, None);
                fmi3SetClock(c: InstancePtr, vr: *const ValueReference, n: usize, _v: *const Boolean) -> Status
                    = ffi::none::<M>(c, "fmi3SetClock", Call::Set, "Clock", vr, n, None);

                fmi3GetNumberOfVariableDependencies(c: InstancePtr, _vr: ValueReference, _n: *mut usize) -> Status
                    = ffi::unsupported::<M>(c, "fmi3GetNumberOfVariableDependencies",
                        "providesPerElementDependencies = false; the modelDescription's ModelStructure lists them");
                fmi3GetVariableDependencies(c: InstancePtr, _dependent: ValueReference, _element: *mut usize,
                    _independents: *mut ValueReference, _elements: *mut usize, _kinds: *mut DependencyKind,
                    _n: usize) -> Status
                    = ffi::unsupported::<M>(c, "fmi3GetVariableDependencies",
                        "providesPerElementDependencies = false; the modelDescription's ModelStructure lists them");


                fmi3GetDirectionalDerivative(c: InstancePtr, u: *const ValueReference, nu: usize,
                    k: *const ValueReference, nk: usize, seed: *const f64, ns: usize, out: *mut f64, no: usize) -> Status
                    = ffi::derivative::<M>(c, false, u, nu, k, nk, seed, ns, out, no);
                fmi3GetAdjointDerivative(c: InstancePtr, u: *const ValueReference, nu: usize,
                    k: *const ValueReference, nk: usize, seed: *const f64, ns: usize, out: *mut f64, no: usize) -> Status
                    = ffi::derivative::<M>(c, true, u, nu, k, nk, seed, ns, out, no);

                fmi3EnterConfigurationMode(c: InstancePtr) -> Status
                    = ffi::unsupported::<M>(c, "fmi3EnterConfigurationMode", "this FMU has no structural parameters");
                fmi3ExitConfigurationMode(c: InstancePtr) -> Status
                    = ffi::unsupported::<M>(c, "fmi3ExitConfigurationMode", "this FMU has no structural parameters");
                fmi3GetIntervalDecimal(c: InstancePtr, _vr: *const ValueReference, _n: usize, _i: *mut f64,
                    _q: *mut IntervalQualifier) -> Status = ffi::unsupported::<M>(c, "fmi3GetIntervalDecimal", NO_CLOCKS);
                fmi3GetIntervalFraction(c: InstancePtr, _vr: *const ValueReference, _n: usize, _counters: *mut u64,
                    _r: *mut u64, _q: *mut IntervalQualifier) -> Status
                    = ffi::unsupported::<M>(c, "fmi3GetIntervalFraction", NO_CLOCKS);
                fmi3GetShiftDecimal(c: InstancePtr, _vr: *const ValueReference, _n: usize, _s: *mut f64) -> Status
                    = ffi::unsupported::<M>(c, "fmi3GetShiftDecimal", NO_CLOCKS);
                fmi3GetShiftFraction(c: InstancePtr, _vr: *const ValueReference, _n: usize, _counters: *mut u64,
                    _r: *mut u64) -> Status = ffi::unsupported::<M>(c, "fmi3GetShiftFraction", NO_CLOCKS);
                fmi3SetIntervalDecimal(c: InstancePtr, _vr: *const ValueReference, _n: usize, _i: *const f64) -> Status
                    = ffi::unsupported::<M>(c, "fmi3SetIntervalDecimal", NO_CLOCKS);
                fmi3SetIntervalFraction(c: InstancePtr, _vr: *const ValueReference, _n: usize, _counters: *const u64,
                    _r: *const u64) -> Status = ffi::unsupported::<M>(c, "fmi3SetIntervalFraction", NO_CLOCKS);
                fmi3SetShiftDecimal(c: InstancePtr, _vr: *const ValueReference, _n: usize, _s: *const f64) -> Status
                    = ffi::unsupported::<M>(c, "fmi3SetShiftDecimal", NO_CLOCKS);
                fmi3SetShiftFraction(c: InstancePtr, _vr: *const ValueReference, _n: usize, _counters: *const u64,
                    _r: *const u64) -> Status = ffi::unsupported::<M>(c, "fmi3SetShiftFraction", NO_CLOCKS);
                fmi3EvaluateDiscreteStates(c: InstancePtr) -> Status
                    = ffi::unsupported::<M>(c, "fmi3EvaluateDiscreteStates", "providesEvaluateDiscreteStates = false");
                fmi3ActivateModelPartition(c: InstancePtr, _clock: ValueReference, _t: f64) -> Status
                    = ffi::unsupported::<M>(c, "fmi3ActivateModelPartition", "this FMU offers no Scheduled Execution");

                [model_exchange] fmi3EnterEventMode(c: InstancePtr) -> Status
                    = ffi::simple::<M>(c, "fmi3EnterEventMode", |i| i.enter_event_mode());
                [model_exchange] fmi3UpdateDiscreteStates(c: InstancePtr, update: *mut Boolean, terminate: *mut Boolean,
                    nominals: *mut Boolean, values: *mut Boolean, next_defined: *mut Boolean, next: *mut f64) -> Status
                    = ffi::update_discrete_states::<M>(c, [update, terminate, nominals, values, next_defined], next);
                [model_exchange] fmi3EnterContinuousTimeMode(c: InstancePtr) -> Status
                    = ffi::simple::<M>(c, "fmi3EnterContinuousTimeMode", |i| i.enter_continuous_time_mode());
                [model_exchange] fmi3CompletedIntegratorStep(c: InstancePtr, _no_set_prior: Boolean, enter_event: *mut Boolean,
                    terminate: *mut Boolean) -> Status = ffi::completed_integrator_step::<M>(c, enter_event, terminate);
                [model_exchange] fmi3SetTime(c: InstancePtr, t: f64) -> Status = ffi::simple::<M>(c, "fmi3SetTime", |i| i.set_time(t));
                [model_exchange] fmi3SetContinuousStates(c: InstancePtr, x: *const f64, n: usize) -> Status
                    = ffi::set_continuous_states::<M>(c, x, n);
                [model_exchange] fmi3GetContinuousStates(c: InstancePtr, x: *mut f64, n: usize) -> Status
                    = ffi::with_states::<M, f64>(c, "fmi3GetContinuousStates", (x, n),
                        |i, x| i.get_continuous_states(x, "continuousStates"));
                [model_exchange] fmi3GetContinuousStateDerivatives(c: InstancePtr, dx: *mut f64, n: usize) -> Status
                    = ffi::with_states::<M, f64>(c, "fmi3GetContinuousStateDerivatives", (dx, n),
                        |i, dx| i.get_derivatives(dx, "derivatives"));
                [model_exchange] fmi3GetNominalsOfContinuousStates(c: InstancePtr, x: *mut f64, n: usize) -> Status
                    = ffi::with_states::<M, f64>(c, "fmi3GetNominalsOfContinuousStates", (x, n),
                        |i, x| i.get_nominals(x, "nominals"));
                [model_exchange] fmi3GetEventIndicators(c: InstancePtr, z: *mut f64, n: usize) -> Status
                    = ffi::with_states::<M, f64>(c, "fmi3GetEventIndicators", (z, n),
                        |i, z| i.get_event_indicators(z, "eventIndicators"));
                [model_exchange] fmi3GetNumberOfContinuousStates(c: InstancePtr, n: *mut usize) -> Status
                    = ffi::number_of::<M>(c, "fmi3GetNumberOfContinuousStates", n, <M as $crate::ContinuousStates>::STATES.len());
                [model_exchange] fmi3GetNumberOfEventIndicators(c: InstancePtr, n: *mut usize) -> Status
                    = ffi::number_of::<M>(c, "fmi3GetNumberOfEventIndicators", n, <M as $crate::ContinuousStates>::EVENT_INDICATORS);

                fmi3EnterStepMode(c: InstancePtr) -> Status
                    = ffi::simple::<M>(c, "fmi3EnterStepMode", |i| i.enter_step_mode());
                fmi3GetOutputDerivatives(c: InstancePtr, vr: *const ValueReference, n: usize, orders: *const i32,
                    v: *mut f64, nv: usize) -> Status = ffi::get_output_derivatives::<M>(c, vr, n, orders, v, nv);
                fmi3DoStep(c: InstancePtr, t: f64, h: f64, _no_set_prior: Boolean, event: *mut Boolean,
                    terminate: *mut Boolean, early: *mut Boolean, last: *mut f64) -> Status
                    = ffi::do_step::<M>(c, t, h, event, terminate, early, last);
            }
        }
    };
}

/// One `#[no_mangle] unsafe extern "C" fn` per line of the table in [`export_fmi3!`], its body
/// chosen by [`fmi3_body!`](crate::fmi3_body) from what the model offers.
#[doc(hidden)]
#[macro_export]
macro_rules! fmi3_symbols {
    ($offers:ident; $($([$needs:ident])? $symbol:ident($c:ident: $c_ty:ty $(, $arg:ident: $ty:ty)*) -> $ret:ty
        = $body:expr;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $symbol($c: $c_ty $(, $arg: $ty)*) -> $ret {
                unsafe { $crate::fmi3_body!($offers, [$($needs)?], $symbol, $c, ($($arg),*), $body) }
            }
        )*
    };
}

/// The body of one symbol: the table's, unless the line needs Model Exchange and the model
/// offers Co-Simulation only; then the body is dropped before it is compiled (it would need
/// [`ContinuousStates`](fmi_core::ContinuousStates)) and the call is refused with the reason.
#[doc(hidden)]
#[macro_export]
macro_rules! fmi3_body {
    (co_simulation, [model_exchange], $symbol:ident, $c:ident, ($($arg:ident),*), $body:expr) => {{
        // Nothing but the instance is read: the other arguments are refused unseen.
        let _ = ($($arg,)*);
        $crate::ffi::unsupported::<M>($c, stringify!($symbol), $crate::ffi::CO_SIMULATION_ONLY)
    }};
    ($offers:ident, [$($needs:ident)?], $symbol:ident, $c:ident, $args:tt, $body:expr) => {
        $body
    };
}
