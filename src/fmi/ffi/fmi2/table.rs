//! The table of the FMI 2.0 C functions: for each, its C signature and the adapter call with
//! each pointer argument converted into a checked value ([`args`](crate::fmi::ffi::args), the
//! FMU-state arguments, the logger), read by the generators of
//! [`export`](crate::fmi::ffi) (the generic functions of [`api`](super::api) and the exported
//! functions of an FMU). The functions taking an instance are under `instance`, where the
//! generator converts `c` into a [`Handle`](crate::fmi::ffi::handle::Handle).

/// Calls `$crate::<callback>! { <extra>; instance { ... } other { ... } }` with the table.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_table {
    ($callback:ident { $($extra:tt)* }) => {
        $crate::$callback! { $($extra)*;
            instance {
                fmi2SetDebugLogging(c: Component, on: Boolean, n: usize, cats: *const *const c_char)
                    -> c_int = set_debug_logging(c, on, texts(cats, n));
                fmi2FreeInstance(c: Component)
                    -> () = free_instance(c);
                fmi2SetupExperiment(c: Component, _tol_defined: Boolean, _tol: f64, start: f64, stop_defined: Boolean, stop: f64)
                    -> c_int = setup_experiment(c, start, stop_defined, stop);
                fmi2EnterInitializationMode(c: Component)
                    -> c_int = simple(c, Call::EnterInitializationMode);
                fmi2ExitInitializationMode(c: Component)
                    -> c_int = simple(c, Call::ExitInitializationMode);
                fmi2Terminate(c: Component)
                    -> c_int = simple(c, Call::Terminate);
                fmi2Reset(c: Component)
                    -> c_int = simple(c, Call::Reset);
                fmi2GetReal(c: Component, vr: *const ValueRef, n: usize, value: *mut f64)
                    -> c_int = get(c, Call::GetFloat64, array(vr, n), array_mut(value, n));
                fmi2GetInteger(c: Component, vr: *const ValueRef, n: usize, value: *mut c_int)
                    -> c_int = get(c, Call::GetInt32, array(vr, n), array_mut(value, n));
                fmi2GetBoolean(c: Component, vr: *const ValueRef, n: usize, value: *mut Boolean)
                    -> c_int = get_boolean(c, Call::GetBoolean, array(vr, n), array_mut(value, n));
                fmi2GetString(c: Component, vr: *const ValueRef, n: usize, value: *mut *const c_char)
                    -> c_int = string_access(c, Call::GetString, array(vr, n), unread(value));
                fmi2SetReal(c: Component, vr: *const ValueRef, n: usize, value: *const f64)
                    -> c_int = set(c, Call::SetFloat64, array(vr, n), array(value, n));
                fmi2SetInteger(c: Component, vr: *const ValueRef, n: usize, value: *const c_int)
                    -> c_int = set(c, Call::SetInt32, array(vr, n), array(value, n));
                fmi2SetBoolean(c: Component, vr: *const ValueRef, n: usize, value: *const Boolean)
                    -> c_int = set_boolean(c, Call::SetBoolean, array(vr, n), array(value, n));
                fmi2SetString(c: Component, vr: *const ValueRef, n: usize, value: *const *const c_char)
                    -> c_int = string_access(c, Call::SetString, array(vr, n), unread(value));
                fmi2GetFMUstate(c: Component, state: *mut FmuState)
                    -> c_int = get_fmu_state(c, fmu_state_slot(state));
                fmi2SetFMUstate(c: Component, state: FmuState)
                    -> c_int = set_fmu_state(c, fmu_state(state));
                fmi2FreeFMUstate(c: Component, state: *mut FmuState)
                    -> c_int = free_fmu_state(c, fmu_state_slot(state));
                fmi2SerializedFMUstateSize(c: Component, state: FmuState, size: *mut usize)
                    -> c_int = serialized_fmu_state_size(c, fmu_state(state), out(size));
                fmi2SerializeFMUstate(c: Component, state: FmuState, bytes: *mut c_char, size: usize)
                    -> c_int = serialize_fmu_state(c, fmu_state(state), array_mut(bytes.cast::<u8>(), size));
                fmi2DeSerializeFMUstate(c: Component, bytes: *const c_char, size: usize, state: *mut FmuState)
                    -> c_int = deserialize_fmu_state(c, array(bytes.cast::<u8>(), size), fmu_state_slot(state));
                fmi2GetDirectionalDerivative(c: Component, _unknowns: *const ValueRef, _n_unknowns: usize, _knowns: *const ValueRef, _n_knowns: usize, _dv_known: *const f64, _dv_unknown: *mut f64)
                    -> c_int = unsupported(c, Call::GetDirectionalDerivative);
                fmi2SetRealInputDerivatives(c: Component, vr: *const ValueRef, n: usize, order: *const c_int, value: *const f64)
                    -> c_int = set_input_derivatives(c, array(vr, n), array(order, n), array(value, n));
                fmi2GetRealOutputDerivatives(c: Component, vr: *const ValueRef, n: usize, order: *const c_int, value: *mut f64)
                    -> c_int = get_output_derivatives(c, array(vr, n), array(order, n), array_mut(value, n));
                fmi2DoStep(c: Component, t: f64, h: f64, _no_set_prior: Boolean)
                    -> c_int = do_step(c, t, h);
                fmi2CancelStep(c: Component)
                    -> c_int = simple(c, Call::CancelStep);
                fmi2GetStatus(c: Component, kind: c_int, value: *mut c_int)
                    -> c_int = other_status(c, Call::GetStatus, kind, unread(value));
                fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64)
                    -> c_int = real_status(c, kind, out(value));
                fmi2GetIntegerStatus(c: Component, kind: c_int, value: *mut c_int)
                    -> c_int = other_status(c, Call::GetIntegerStatus, kind, unread(value));
                fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut Boolean)
                    -> c_int = boolean_status(c, kind, out(value));
                fmi2GetStringStatus(c: Component, kind: c_int, value: *mut *const c_char)
                    -> c_int = other_status(c, Call::GetStringStatus, kind, unread(value));
                fmi2EnterEventMode(c: Component)
                    -> c_int = mode(c, Call::EnterEventMode);
                fmi2NewDiscreteStates(c: Component, info: *mut EventInfo)
                    -> c_int = new_discrete_states(c, out(info));
                fmi2EnterContinuousTimeMode(c: Component)
                    -> c_int = mode(c, Call::EnterContinuousTimeMode);
                fmi2CompletedIntegratorStep(c: Component, _no_set_prior: Boolean, enter_event_mode: *mut Boolean, terminate: *mut Boolean)
                    -> c_int = completed_integrator_step(c, out(enter_event_mode), out(terminate));
                fmi2SetTime(c: Component, time: f64)
                    -> c_int = set_time(c, time);
                fmi2SetContinuousStates(c: Component, x: *const f64, nx: usize)
                    -> c_int = set_continuous_states(c, array(x, nx));
                fmi2GetDerivatives(c: Component, dx: *mut f64, nx: usize)
                    -> c_int = vector(c, Call::GetContinuousStateDerivatives, array_mut(dx, nx));
                fmi2GetEventIndicators(c: Component, z: *mut f64, ni: usize)
                    -> c_int = vector(c, Call::GetEventIndicators, array_mut(z, ni));
                fmi2GetContinuousStates(c: Component, x: *mut f64, nx: usize)
                    -> c_int = vector(c, Call::GetContinuousStates, array_mut(x, nx));
                fmi2GetNominalsOfContinuousStates(c: Component, x: *mut f64, nx: usize)
                    -> c_int = vector(c, Call::GetNominalsOfContinuousStates, array_mut(x, nx));
            }
            other {
                fmi2Instantiate(name: *const c_char, kind: c_int, guid: *const c_char, _resources: *const c_char, functions: *const CallbackFunctions, _visible: Boolean, logging_on: Boolean)
                    -> Component = instantiate(text(name), kind, text(guid), fmi2_logger(functions), logging_on);
            }
        }
    };
}
