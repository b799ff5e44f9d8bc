//! The C symbols of the FMI 2.0 API, as tables: each line names a symbol, its C signature and
//! the [`ffi`](crate::ffi) function it forwards to, so a symbol cannot be declared with one
//! signature and called with another. Every FMU has the 34 of Co-Simulation (the common ones
//! with them); one that offers Model Exchange adds its 10.

/// Exports the 34 functions of the FMI 2.0 Co-Simulation API for one model type, and with
/// `model_exchange` the 10 of Model Exchange too (the model implements
/// [`ContinuousStates`](crate::ContinuousStates) and sets `MODEL_EXCHANGE`).
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty, model_exchange) => {
        $crate::export_fmi2!($model);

        /// The C entry points of Model Exchange. Safety: the FMI 2.0 standard's contract.
        pub mod fmi2_model_exchange_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            use $crate::ffi::model_exchange as me;
            use $crate::ffi;
            use $crate::fmi_core::ffi as core_ffi;
            use $crate::types::*;
            type M = $model;
            type I = $crate::Instance<M>;

            $crate::fmi2_symbols! {
                fmi2EnterEventMode(c: Component) -> Status
                    = ffi::simple::<M>(c, "fmi2EnterEventMode", |i| i.enter_event_mode());
                fmi2NewDiscreteStates(c: Component, info: *mut EventInfo) -> Status = me::new_discrete_states::<M>(c, info);
                fmi2EnterContinuousTimeMode(c: Component) -> Status
                    = ffi::simple::<M>(c, "fmi2EnterContinuousTimeMode", |i| i.enter_continuous_time_mode());
                fmi2CompletedIntegratorStep(c: Component, _no_set_prior: Boolean, enter_event: *mut Boolean,
                    terminate: *mut Boolean) -> Status = me::completed_integrator_step::<M>(c, enter_event, terminate);
                fmi2SetTime(c: Component, t: Real) -> Status = core_ffi::with::<I>(c, "fmi2SetTime", |i| i.set_time(t));
                fmi2SetContinuousStates(c: Component, x: *const Real, nx: usize) -> Status
                    = me::set_continuous_states::<M>(c, x, nx);
                fmi2GetDerivatives(c: Component, dx: *mut Real, nx: usize) -> Status
                    = me::with_array::<M, _>(c, "fmi2GetDerivatives", (dx, nx, "derivatives[]"),
                        |i, dx| i.get_derivatives(dx, "derivatives"));
                fmi2GetEventIndicators(c: Component, z: *mut Real, ni: usize) -> Status
                    = me::with_array::<M, _>(c, "fmi2GetEventIndicators", (z, ni, "eventIndicators[]"),
                        |i, z| i.get_event_indicators(z, "eventIndicators"));
                fmi2GetContinuousStates(c: Component, x: *mut Real, nx: usize) -> Status
                    = me::with_array::<M, _>(c, "fmi2GetContinuousStates", (x, nx, "x[]"),
                        |i, x| i.get_continuous_states(x, "x"));
                fmi2GetNominalsOfContinuousStates(c: Component, x_nominal: *mut Real, nx: usize) -> Status
                    = me::with_array::<M, _>(c, "fmi2GetNominalsOfContinuousStates", (x_nominal, nx, "x_nominal[]"),
                        |i, x| i.get_nominals(x, "x_nominal"));
            }
        }
    };
    ($model:ty) => {
        /// The C entry points. Safety: the FMI 2.0 standard's contract on every pointer.
        pub mod fmi2_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            use std::ffi::{c_char, c_int};
            use $crate::ffi;
            use $crate::fmi_core::ffi as core_ffi;
            use $crate::types::*;
            use $crate::ValueType;
            type M = $model;
            type I = $crate::Instance<M>;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                ffi::TYPES_PLATFORM.as_ptr()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                ffi::VERSION.as_ptr()
            }
            $crate::fmi_core::fmu_state_symbols!(I: fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate,
                fmi2SerializedFMUstateSize, fmi2SerializeFMUstate, fmi2DeSerializeFMUstate);
            $crate::fmi2_symbols! {
                fmi2SetDebugLogging(c: Component, on: Boolean, n: usize, cats: *const FmiString) -> Status
                    = ffi::set_debug_logging::<M>(c, on, n, cats);
                fmi2Instantiate(name: FmiString, fmu_type: c_int, guid: FmiString, _resource_location: FmiString,
                    callbacks: *const CallbackFunctions, _visible: Boolean, logging_on: Boolean) -> Component
                    = ffi::instantiate::<M>(name, fmu_type, guid, callbacks, logging_on);
                fmi2FreeInstance(c: Component) -> () = core_ffi::free_instance::<I>(c);
                fmi2SetupExperiment(c: Component, tol_defined: Boolean, tol: Real, start: Real, stop_defined: Boolean,
                    stop: Real) -> Status = ffi::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop);
                fmi2EnterInitializationMode(c: Component) -> Status
                    = ffi::simple::<M>(c, "fmi2EnterInitializationMode", |i| i.enter_initialization_mode());
                fmi2ExitInitializationMode(c: Component) -> Status
                    = ffi::simple::<M>(c, "fmi2ExitInitializationMode", |i| i.exit_initialization_mode());
                fmi2Terminate(c: Component) -> Status = ffi::simple::<M>(c, "fmi2Terminate", |i| i.terminate());
                fmi2Reset(c: Component) -> Status = ffi::simple::<M>(c, "fmi2Reset", |i| i.reset());
                fmi2GetReal(c: Component, vr: *const ValueReference, n: usize, value: *mut Real) -> Status
                    = ffi::get_real::<M>(c, vr, n, value);
                fmi2GetInteger(c: Component, vr: *const ValueReference, n: usize, value: *mut Integer) -> Status
                    = ffi::get_integer::<M>(c, vr, n, value);
                fmi2GetBoolean(c: Component, vr: *const ValueReference, n: usize, value: *mut Boolean) -> Status
                    = ffi::get_none::<M, _>(c, "fmi2GetBoolean", ValueType::Boolean, vr, n, value);
                fmi2GetString(c: Component, vr: *const ValueReference, n: usize, value: *mut FmiString) -> Status
                    = ffi::get_none::<M, _>(c, "fmi2GetString", ValueType::String, vr, n, value);
                fmi2SetReal(c: Component, vr: *const ValueReference, n: usize, value: *const Real) -> Status
                    = ffi::set_real::<M>(c, vr, n, value);
                fmi2SetInteger(c: Component, vr: *const ValueReference, n: usize, value: *const Integer) -> Status
                    = ffi::set_integer::<M>(c, vr, n, value);
                fmi2SetBoolean(c: Component, vr: *const ValueReference, n: usize, value: *const Boolean) -> Status
                    = ffi::set_none::<M, _>(c, "fmi2SetBoolean", ValueType::Boolean, vr, n, value);
                fmi2SetString(c: Component, vr: *const ValueReference, n: usize, value: *const FmiString) -> Status
                    = ffi::set_none::<M, _>(c, "fmi2SetString", ValueType::String, vr, n, value);
                fmi2GetDirectionalDerivative(c: Component, unknown: *const ValueReference, n_unknown: usize,
                    known: *const ValueReference, n_known: usize, dv_known: *const Real, dv_unknown: *mut Real) -> Status
                    = ffi::get_directional_derivative::<M>(c, unknown, n_unknown, known, n_known, dv_known, dv_unknown);
                fmi2SetRealInputDerivatives(c: Component, vr: *const ValueReference, n: usize, order: *const Integer,
                    value: *const Real) -> Status = ffi::set_real_input_derivatives::<M>(c, vr, n, order, value);
                fmi2GetRealOutputDerivatives(c: Component, vr: *const ValueReference, n: usize, order: *const Integer,
                    value: *mut Real) -> Status = ffi::get_real_output_derivatives::<M>(c, vr, n, order, value);
                fmi2DoStep(c: Component, t: Real, h: Real, _no_set_prior: Boolean) -> Status = ffi::do_step::<M>(c, t, h);
                fmi2CancelStep(c: Component) -> Status = ffi::simple::<M>(c, "fmi2CancelStep", |i| i.cancel_step());
                fmi2GetStatus(c: Component, kind: c_int, value: *mut Status) -> Status = ffi::get_status::<M>(c, kind, value);
                fmi2GetRealStatus(c: Component, kind: c_int, value: *mut Real) -> Status
                    = ffi::get_real_status::<M>(c, kind, value);
                fmi2GetIntegerStatus(c: Component, kind: c_int, value: *mut Integer) -> Status
                    = ffi::get_no_status::<M, _>(c, "fmi2GetIntegerStatus", kind, value);
                fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut Boolean) -> Status
                    = ffi::get_boolean_status::<M>(c, kind, value);
                fmi2GetStringStatus(c: Component, kind: c_int, value: *mut FmiString) -> Status
                    = ffi::get_no_status::<M, _>(c, "fmi2GetStringStatus", kind, value);
            }
        }
    };
}

/// One `#[no_mangle] unsafe extern "C" fn` per line of the table in [`export_fmi2!`].
#[doc(hidden)]
#[macro_export]
macro_rules! fmi2_symbols {
    ($($symbol:ident($($arg:ident: $ty:ty),*) -> $ret:ty = $body:expr;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $symbol($($arg: $ty),*) -> $ret {
                unsafe { $body }
            }
        )*
    };
}
