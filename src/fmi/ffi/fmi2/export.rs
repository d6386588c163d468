//! The FMI 2.0 layer's exported functions: [`__fmi2_exports!`](crate::__fmi2_exports), which
//! [`export_fmu!`](crate::export_fmu) expands beside the FMI 3.0 ones, each function a one-line
//! delegation to its adapter in [`calls`](super::calls).

/// The complete FMI 2.0 C API (Co-Simulation and Model Exchange) of one model type, in a module of
/// its own (`fmi2_api`, re-exported), so that its `use`s do not meet the FMI 3.0 layer's.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_exports {
    ($model:ty) => {
        #[doc(hidden)]
        pub mod fmi2_api {
            #[allow(unused_imports)]
            use super::*;
            use ::std::ffi::{c_char, c_int, c_void};
            use $crate::fmi::description::ValueRef;
            use $crate::fmi::ffi::fmi2::{self, Boolean, CallbackFunctions, EventInfo};
            use $crate::fmi::ffi::{Component, FmuState};
            use $crate::fmi::state_machine::Call;

            #[allow(unsafe_code)]
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                fmi2::TYPES_PLATFORM.as_ptr()
            }

            #[allow(unsafe_code)]
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                fmi2::VERSION.as_ptr()
            }

            $crate::__layer_functions! { fmi2, Fmi2, $model;
                fmi2SetDebugLogging(c: Component, on: Boolean, n: usize, cats: *const *const c_char)
                    -> c_int = set_debug_logging(c, on, n, cats);
                fmi2Instantiate(
                    name: *const c_char,
                    kind: c_int,
                    guid: *const c_char,
                    _resources: *const c_char,
                    functions: *const CallbackFunctions,
                    _visible: Boolean,
                    logging_on: Boolean,
                ) -> Component = instantiate(name, kind, guid, functions, logging_on);
                fmi2FreeInstance(c: Component) -> () = free_instance(c);
                fmi2SetupExperiment(
                    c: Component,
                    _tol_defined: Boolean,
                    _tol: f64,
                    start: f64,
                    stop_defined: Boolean,
                    stop: f64,
                ) -> c_int = setup_experiment(c, start, stop_defined, stop);
                fmi2EnterInitializationMode(c: Component)
                    -> c_int = simple(c, Call::EnterInitializationMode);
                fmi2ExitInitializationMode(c: Component)
                    -> c_int = simple(c, Call::ExitInitializationMode);
                fmi2Terminate(c: Component) -> c_int = simple(c, Call::Terminate);
                fmi2Reset(c: Component) -> c_int = simple(c, Call::Reset);
                fmi2GetReal(c: Component, vr: *const ValueRef, n: usize, value: *mut f64)
                    -> c_int = get::<f64>(c, Call::GetFloat64, vr, n, value);
                fmi2GetInteger(c: Component, vr: *const ValueRef, n: usize, value: *mut c_int)
                    -> c_int = get::<i32>(c, Call::GetInt32, vr, n, value);
                fmi2GetBoolean(c: Component, vr: *const ValueRef, n: usize, value: *mut Boolean)
                    -> c_int = get_boolean(c, vr, n, value);
                fmi2GetString(c: Component, vr: *const ValueRef, n: usize, value: *mut *const c_char)
                    -> c_int = string_access(c, Call::GetString, vr, n, value.cast::<c_void>());
                fmi2SetReal(c: Component, vr: *const ValueRef, n: usize, value: *const f64)
                    -> c_int = set::<f64>(c, Call::SetFloat64, vr, n, value);
                fmi2SetInteger(c: Component, vr: *const ValueRef, n: usize, value: *const c_int)
                    -> c_int = set::<i32>(c, Call::SetInt32, vr, n, value);
                fmi2SetBoolean(c: Component, vr: *const ValueRef, n: usize, value: *const Boolean)
                    -> c_int = set_boolean(c, vr, n, value);
                fmi2SetString(
                    c: Component,
                    vr: *const ValueRef,
                    n: usize,
                    value: *const *const c_char,
                ) -> c_int = string_access(c, Call::SetString, vr, n, value.cast::<c_void>());
                fmi2GetFMUstate(c: Component, state: *mut FmuState)
                    -> c_int = get_fmu_state(c, state);
                fmi2SetFMUstate(c: Component, state: FmuState) -> c_int = set_fmu_state(c, state);
                fmi2FreeFMUstate(c: Component, state: *mut FmuState)
                    -> c_int = free_fmu_state(c, state);
                fmi2SerializedFMUstateSize(c: Component, state: FmuState, size: *mut usize)
                    -> c_int = serialized_fmu_state_size(c, state, size);
                fmi2SerializeFMUstate(c: Component, state: FmuState, bytes: *mut c_char, size: usize)
                    -> c_int = serialize_fmu_state(c, state, bytes, size);
                fmi2DeSerializeFMUstate(
                    c: Component,
                    bytes: *const c_char,
                    size: usize,
                    state: *mut FmuState,
                ) -> c_int = deserialize_fmu_state(c, bytes, size, state);
                fmi2GetDirectionalDerivative(
                    c: Component,
                    _unknowns: *const ValueRef,
                    _n_unknowns: usize,
                    _knowns: *const ValueRef,
                    _n_knowns: usize,
                    _dv_known: *const f64,
                    _dv_unknown: *mut f64,
                ) -> c_int = unsupported(c, Call::GetDirectionalDerivative);
                fmi2SetRealInputDerivatives(
                    c: Component,
                    vr: *const ValueRef,
                    n: usize,
                    order: *const c_int,
                    value: *const f64,
                ) -> c_int = set_input_derivatives(c, vr, n, order, value);
                fmi2GetRealOutputDerivatives(
                    c: Component,
                    vr: *const ValueRef,
                    n: usize,
                    order: *const c_int,
                    value: *mut f64,
                ) -> c_int = get_output_derivatives(c, vr, n, order, value);
                fmi2DoStep(c: Component, t: f64, h: f64, _no_set_prior: Boolean)
                    -> c_int = do_step(c, t, h);
                fmi2CancelStep(c: Component) -> c_int = simple(c, Call::CancelStep);
                fmi2GetStatus(c: Component, kind: c_int, value: *mut c_int)
                    -> c_int = other_status(c, Call::GetStatus, kind, value.cast::<c_void>());
                fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64)
                    -> c_int = real_status(c, kind, value);
                fmi2GetIntegerStatus(c: Component, kind: c_int, value: *mut c_int)
                    -> c_int = other_status(c, Call::GetIntegerStatus, kind, value.cast::<c_void>());
                fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut Boolean)
                    -> c_int = boolean_status(c, kind, value);
                fmi2GetStringStatus(c: Component, kind: c_int, value: *mut *const c_char)
                    -> c_int = other_status(c, Call::GetStringStatus, kind, value.cast::<c_void>());
                fmi2EnterEventMode(c: Component) -> c_int = mode(c, Call::EnterEventMode);
                fmi2NewDiscreteStates(c: Component, info: *mut EventInfo)
                    -> c_int = new_discrete_states(c, info);
                fmi2EnterContinuousTimeMode(c: Component)
                    -> c_int = mode(c, Call::EnterContinuousTimeMode);
                fmi2CompletedIntegratorStep(
                    c: Component,
                    _no_set_prior: Boolean,
                    enter_event_mode: *mut Boolean,
                    terminate: *mut Boolean,
                ) -> c_int = completed_integrator_step(c, enter_event_mode, terminate);
                fmi2SetTime(c: Component, time: f64) -> c_int = set_time(c, time);
                fmi2SetContinuousStates(c: Component, x: *const f64, nx: usize)
                    -> c_int = set_continuous_states(c, x, nx);
                fmi2GetDerivatives(c: Component, dx: *mut f64, nx: usize)
                    -> c_int = vector(c, Call::GetContinuousStateDerivatives, dx, nx);
                fmi2GetEventIndicators(c: Component, z: *mut f64, ni: usize)
                    -> c_int = vector(c, Call::GetEventIndicators, z, ni);
                fmi2GetContinuousStates(c: Component, x: *mut f64, nx: usize)
                    -> c_int = vector(c, Call::GetContinuousStates, x, nx);
                fmi2GetNominalsOfContinuousStates(c: Component, x: *mut f64, nx: usize)
                    -> c_int = vector(c, Call::GetNominalsOfContinuousStates, x, nx);
            }
        }
        pub use fmi2_api::*;
    };
}
