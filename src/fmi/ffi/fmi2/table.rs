//! The table of the FMI 2.0 C functions, read by the generators of [`export`](crate::fmi::ffi)
//! (the generic functions of [`api`](super::api) and the exported functions of an FMU). For each
//! function taking an instance (`instance`): its C signature, the neutral [`Call`] it is (the key
//! of the state table and of the messages), and its adapter's arguments, each pointer converted
//! into a checked value ([`args`](crate::fmi::ffi::args), the FMU-state arguments). The generator
//! converts `c` into a [`Handle`](crate::fmi::ffi::handle::Handle) and runs the adapter on the
//! instance through `Handle::with`, as `adapter(inst, call, arguments...)`. `free` names the
//! function that frees an instance; `other` has the instantiate functions.
//!
//! [`Call`]: crate::fmi::state_machine::Call

/// Calls `$crate::<callback>! { <extra>; free { ... } instance { ... } other { ... } }` with the table.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_table {
    ($callback:ident { $($extra:tt)* }) => {
        $crate::$callback! { $($extra)*;
            free { fmi2FreeInstance }
            instance {
                fmi2SetDebugLogging(c: Component, on: Boolean, n: usize, cats: *const *const c_char)
                    -> c_int = Call::SetDebugLogging => set_debug_logging(on, texts(cats, n));
                fmi2SetupExperiment(c: Component, _tol_defined: Boolean, _tol: f64, start: f64, stop_defined: Boolean, stop: f64)
                    -> c_int = Call::SetupExperiment => setup_experiment(start, stop_defined, stop);
                fmi2EnterInitializationMode(c: Component)
                    -> c_int = Call::EnterInitializationMode => simple();
                fmi2ExitInitializationMode(c: Component)
                    -> c_int = Call::ExitInitializationMode => simple();
                fmi2Terminate(c: Component)
                    -> c_int = Call::Terminate => simple();
                fmi2Reset(c: Component)
                    -> c_int = Call::Reset => simple();
                fmi2GetReal(c: Component, vr: *const ValueRef, n: usize, value: *mut f64)
                    -> c_int = Call::GetFloat64 => get(array(vr, n), array_mut(value, n));
                fmi2GetInteger(c: Component, vr: *const ValueRef, n: usize, value: *mut c_int)
                    -> c_int = Call::GetInt32 => get(array(vr, n), array_mut(value, n));
                fmi2GetBoolean(c: Component, vr: *const ValueRef, n: usize, value: *mut Boolean)
                    -> c_int = Call::GetBoolean => get_boolean(array(vr, n), array_mut(value, n));
                fmi2GetString(c: Component, vr: *const ValueRef, n: usize, value: *mut *const c_char)
                    -> c_int = Call::GetString => string_access(array(vr, n), unread(value));
                fmi2SetReal(c: Component, vr: *const ValueRef, n: usize, value: *const f64)
                    -> c_int = Call::SetFloat64 => set(array(vr, n), array(value, n));
                fmi2SetInteger(c: Component, vr: *const ValueRef, n: usize, value: *const c_int)
                    -> c_int = Call::SetInt32 => set(array(vr, n), array(value, n));
                fmi2SetBoolean(c: Component, vr: *const ValueRef, n: usize, value: *const Boolean)
                    -> c_int = Call::SetBoolean => set_boolean(array(vr, n), array(value, n));
                fmi2SetString(c: Component, vr: *const ValueRef, n: usize, value: *const *const c_char)
                    -> c_int = Call::SetString => string_access(array(vr, n), unread(value));
                fmi2GetFMUstate(c: Component, state: *mut FmuState)
                    -> c_int = Call::GetFmuState => get_fmu_state(fmu_state_slot(state));
                fmi2SetFMUstate(c: Component, state: FmuState)
                    -> c_int = Call::SetFmuState => set_fmu_state(fmu_state(state));
                fmi2FreeFMUstate(c: Component, state: *mut FmuState)
                    -> c_int = Call::FreeFmuState => free_fmu_state(fmu_state_slot(state));
                fmi2SerializedFMUstateSize(c: Component, state: FmuState, size: *mut usize)
                    -> c_int = Call::SerializedFmuStateSize => serialized_fmu_state_size(fmu_state(state), out(size));
                fmi2SerializeFMUstate(c: Component, state: FmuState, bytes: *mut c_char, size: usize)
                    -> c_int = Call::SerializeFmuState => serialize_fmu_state(fmu_state(state), array_mut(bytes.cast::<u8>(), size));
                fmi2DeSerializeFMUstate(c: Component, bytes: *const c_char, size: usize, state: *mut FmuState)
                    -> c_int = Call::DeserializeFmuState => deserialize_fmu_state(array(bytes.cast::<u8>(), size), fmu_state_slot(state));
                fmi2GetDirectionalDerivative(c: Component, _unknowns: *const ValueRef, _n_unknowns: usize, _knowns: *const ValueRef, _n_knowns: usize, _dv_known: *const f64, _dv_unknown: *mut f64)
                    -> c_int = Call::GetDirectionalDerivative => unsupported();
                fmi2SetRealInputDerivatives(c: Component, vr: *const ValueRef, n: usize, order: *const c_int, value: *const f64)
                    -> c_int = Call::SetInputDerivatives => set_input_derivatives(array(vr, n), array(order, n), array(value, n));
                fmi2GetRealOutputDerivatives(c: Component, vr: *const ValueRef, n: usize, order: *const c_int, value: *mut f64)
                    -> c_int = Call::GetOutputDerivatives => get_output_derivatives(array(vr, n), array(order, n), array_mut(value, n));
                fmi2DoStep(c: Component, t: f64, h: f64, _no_set_prior: Boolean)
                    -> c_int = Call::DoStep => do_step(t, h);
                fmi2CancelStep(c: Component)
                    -> c_int = Call::CancelStep => simple();
                fmi2GetStatus(c: Component, kind: c_int, value: *mut c_int)
                    -> c_int = Call::GetStatus => other_status(kind, unread(value));
                fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64)
                    -> c_int = Call::GetRealStatus => real_status(kind, out(value));
                fmi2GetIntegerStatus(c: Component, kind: c_int, value: *mut c_int)
                    -> c_int = Call::GetIntegerStatus => other_status(kind, unread(value));
                fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut Boolean)
                    -> c_int = Call::GetBooleanStatus => boolean_status(kind, out(value));
                fmi2GetStringStatus(c: Component, kind: c_int, value: *mut *const c_char)
                    -> c_int = Call::GetStringStatus => other_status(kind, unread(value));
                fmi2EnterEventMode(c: Component)
                    -> c_int = Call::EnterEventMode => mode();
                fmi2NewDiscreteStates(c: Component, info: *mut EventInfo)
                    -> c_int = Call::UpdateDiscreteStates => new_discrete_states(out(info));
                fmi2EnterContinuousTimeMode(c: Component)
                    -> c_int = Call::EnterContinuousTimeMode => mode();
                fmi2CompletedIntegratorStep(c: Component, _no_set_prior: Boolean, enter_event_mode: *mut Boolean, terminate: *mut Boolean)
                    -> c_int = Call::CompletedIntegratorStep => completed_integrator_step(out(enter_event_mode), out(terminate));
                fmi2SetTime(c: Component, time: f64)
                    -> c_int = Call::SetTime => set_time(time);
                fmi2SetContinuousStates(c: Component, x: *const f64, nx: usize)
                    -> c_int = Call::SetContinuousStates => set_continuous_states(array(x, nx));
                fmi2GetDerivatives(c: Component, dx: *mut f64, nx: usize)
                    -> c_int = Call::GetContinuousStateDerivatives => vector(array_mut(dx, nx));
                fmi2GetEventIndicators(c: Component, z: *mut f64, ni: usize)
                    -> c_int = Call::GetEventIndicators => vector(array_mut(z, ni));
                fmi2GetContinuousStates(c: Component, x: *mut f64, nx: usize)
                    -> c_int = Call::GetContinuousStates => vector(array_mut(x, nx));
                fmi2GetNominalsOfContinuousStates(c: Component, x: *mut f64, nx: usize)
                    -> c_int = Call::GetNominalsOfContinuousStates => vector(array_mut(x, nx));
            }
            other {
                fmi2Instantiate(name: *const c_char, kind: c_int, guid: *const c_char, _resources: *const c_char, functions: *const CallbackFunctions, _visible: Boolean, logging_on: Boolean)
                    -> Component = instantiate(text(name), kind, text(guid), fmi2_logger(functions), logging_on);
            }
        }
    };
}
