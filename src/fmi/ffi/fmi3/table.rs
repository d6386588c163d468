//! The table of the FMI 3.0 C functions: for each, its C signature and the adapter call with
//! each pointer argument converted into a checked value ([`args`](crate::fmi::ffi::args), the
//! FMU-state arguments, the logger), read by the generators of
//! [`export`](crate::fmi::ffi) (the generic functions of [`api`](super::api) and the exported
//! functions of an FMU). The functions taking an instance are under `instance`, where the
//! generator converts `c` into a [`Handle`](crate::fmi::ffi::handle::Handle).

/// Calls `$crate::<callback>! { <extra>; instance { ... } other { ... } }` with the table.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_table {
    ($callback:ident { $($extra:tt)* }) => {
        $crate::$callback! { $($extra)*;
            instance {
                fmi3SetDebugLogging(c: Component, on: Boolean3, n: usize, cats: *const *const c_char)
                    -> c_int = set_debug_logging(c, on, texts(cats, n));
                fmi3FreeInstance(c: Component)
                    -> () = free_instance(c);
                fmi3EnterInitializationMode(c: Component, _tol_defined: Boolean3, _tol: f64, start: f64, stop_defined: Boolean3, stop: f64)
                    -> c_int = enter_initialization_mode(c, start, stop_defined, stop);
                fmi3ExitInitializationMode(c: Component)
                    -> c_int = simple(c, Call::ExitInitializationMode);
                fmi3EnterEventMode(c: Component)
                    -> c_int = mode(c, Call::EnterEventMode);
                fmi3Terminate(c: Component)
                    -> c_int = simple(c, Call::Terminate);
                fmi3Reset(c: Component)
                    -> c_int = simple(c, Call::Reset);
                fmi3GetFloat32(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut f32, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetFloat32), "this FMU has no Float32 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetFloat64(c: Component, vr: *const ValueRef, n_vr: usize, values: *mut f64, n: usize)
                    -> c_int = counted(c, Call::GetFloat64, get, array(vr, n_vr), array_mut(values, n));
                fmi3GetInt8(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut i8, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetInt8), "this FMU has no Int8 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetUInt8(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut u8, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetUInt8), "this FMU has no UInt8 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetInt16(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut i16, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetInt16), "this FMU has no Int16 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetUInt16(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut u16, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetUInt16), "this FMU has no UInt16 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetInt32(c: Component, vr: *const ValueRef, n_vr: usize, values: *mut i32, n: usize)
                    -> c_int = counted(c, Call::GetInt32, get, array(vr, n_vr), array_mut(values, n));
                fmi3GetUInt32(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut u32, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetUInt32), "this FMU has no UInt32 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetInt64(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut i64, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetInt64), "this FMU has no Int64 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetUInt64(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut u64, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetUInt64), "this FMU has no UInt64 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetBoolean(c: Component, vr: *const ValueRef, n_vr: usize, values: *mut Boolean3, n: usize)
                    -> c_int = counted(c, Call::GetBoolean, get_boolean, array(vr, n_vr), array_mut(values, n));
                fmi3GetString(c: Component, vr: *const ValueRef, n_vr: usize, values: *mut *const c_char, n: usize)
                    -> c_int = string_access(c, Call::GetString, array(vr, n_vr), unread(values), n);
                fmi3GetBinary(c: Component, _vr: *const ValueRef, _n_vr: usize, _sizes: *mut usize, _values: *mut *const u8, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetBinary), "this FMU has no Binary variables");
                fmi3GetClock(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut Boolean3)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetClock), "this FMU has no clocks");
                fmi3SetFloat32(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const f32, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetFloat32), "this FMU has no Float32 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetFloat64(c: Component, vr: *const ValueRef, n_vr: usize, values: *const f64, n: usize)
                    -> c_int = counted(c, Call::SetFloat64, set, array(vr, n_vr), array(values, n));
                fmi3SetInt8(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const i8, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetInt8), "this FMU has no Int8 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetUInt8(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const u8, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetUInt8), "this FMU has no UInt8 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetInt16(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const i16, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetInt16), "this FMU has no Int16 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetUInt16(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const u16, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetUInt16), "this FMU has no UInt16 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetInt32(c: Component, vr: *const ValueRef, n_vr: usize, values: *const i32, n: usize)
                    -> c_int = counted(c, Call::SetInt32, set, array(vr, n_vr), array(values, n));
                fmi3SetUInt32(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const u32, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetUInt32), "this FMU has no UInt32 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetInt64(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const i64, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetInt64), "this FMU has no Int64 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetUInt64(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const u64, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetUInt64), "this FMU has no UInt64 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetBoolean(c: Component, vr: *const ValueRef, n_vr: usize, values: *const Boolean3, n: usize)
                    -> c_int = counted(c, Call::SetBoolean, set_boolean, array(vr, n_vr), array(values, n));
                fmi3SetString(c: Component, vr: *const ValueRef, n_vr: usize, values: *const *const c_char, n: usize)
                    -> c_int = string_access(c, Call::SetString, array(vr, n_vr), unread(values), n);
                fmi3SetBinary(c: Component, _vr: *const ValueRef, _n_vr: usize, _sizes: *const usize, _values: *const *const u8, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetBinary), "this FMU has no Binary variables");
                fmi3SetClock(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const Boolean3)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetClock), "this FMU has no clocks");
                fmi3GetNumberOfVariableDependencies(c: Component, _vr: ValueRef, _n: *mut usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetNumberOfVariableDependencies), "not provided (providesPerElementDependencies = false): the dependencies are those of ModelStructure");
                fmi3GetVariableDependencies(c: Component, _dependent: ValueRef, _element_of_dependent: *mut usize, _independents: *mut ValueRef, _elements_of_independents: *mut usize, _kinds: *mut c_int, _n: usize)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetVariableDependencies), "not provided (providesPerElementDependencies = false): the dependencies are those of ModelStructure");
                fmi3GetFMUState(c: Component, state: *mut FmuState)
                    -> c_int = get_fmu_state(c, fmu_state_slot(state));
                fmi3SetFMUState(c: Component, state: FmuState)
                    -> c_int = set_fmu_state(c, fmu_state(state));
                fmi3FreeFMUState(c: Component, state: *mut FmuState)
                    -> c_int = free_fmu_state(c, fmu_state_slot(state));
                fmi3SerializedFMUStateSize(c: Component, state: FmuState, size: *mut usize)
                    -> c_int = serialized_fmu_state_size(c, fmu_state(state), out(size));
                fmi3SerializeFMUState(c: Component, state: FmuState, bytes: *mut u8, size: usize)
                    -> c_int = serialize_fmu_state(c, fmu_state(state), array_mut(bytes, size));
                fmi3DeserializeFMUState(c: Component, bytes: *const u8, size: usize, state: *mut FmuState)
                    -> c_int = deserialize_fmu_state(c, array(bytes, size), fmu_state_slot(state));
                fmi3GetDirectionalDerivative(c: Component, _unknowns: *const ValueRef, _n_unknowns: usize, _knowns: *const ValueRef, _n_knowns: usize, _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize)
                    -> c_int = unsupported(c, Call::GetDirectionalDerivative, "not provided (providesDirectionalDerivatives = false)");
                fmi3GetAdjointDerivative(c: Component, _unknowns: *const ValueRef, _n_unknowns: usize, _knowns: *const ValueRef, _n_knowns: usize, _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize)
                    -> c_int = unsupported(c, Call::GetAdjointDerivative, "not provided (providesAdjointDerivatives = false)");
                fmi3EnterConfigurationMode(c: Component)
                    -> c_int = unsupported(c, Call::EnterConfigurationMode, "this FMU has no structural parameters, so no configuration mode");
                fmi3ExitConfigurationMode(c: Component)
                    -> c_int = unsupported(c, Call::ExitConfigurationMode, "this FMU has no configuration mode");
                fmi3GetIntervalDecimal(c: Component, _vr: *const ValueRef, _n_vr: usize, _intervals: *mut f64, _qualifiers: *mut c_int)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetIntervalDecimal), "this FMU has no clocks");
                fmi3GetIntervalFraction(c: Component, _vr: *const ValueRef, _n_vr: usize, _counters: *mut u64, _resolutions: *mut u64, _qualifiers: *mut c_int)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetIntervalFraction), "this FMU has no clocks");
                fmi3GetShiftDecimal(c: Component, _vr: *const ValueRef, _n_vr: usize, _shifts: *mut f64)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetShiftDecimal), "this FMU has no clocks");
                fmi3GetShiftFraction(c: Component, _vr: *const ValueRef, _n_vr: usize, _counters: *mut u64, _resolutions: *mut u64)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3GetShiftFraction), "this FMU has no clocks");
                fmi3SetIntervalDecimal(c: Component, _vr: *const ValueRef, _n_vr: usize, _intervals: *const f64)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetIntervalDecimal), "this FMU has no clocks");
                fmi3SetIntervalFraction(c: Component, _vr: *const ValueRef, _n_vr: usize, _counters: *const u64, _resolutions: *const u64)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetIntervalFraction), "this FMU has no clocks");
                fmi3SetShiftDecimal(c: Component, _vr: *const ValueRef, _n_vr: usize, _shifts: *const f64)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetShiftDecimal), "this FMU has no clocks");
                fmi3SetShiftFraction(c: Component, _vr: *const ValueRef, _n_vr: usize, _counters: *const u64, _resolutions: *const u64)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3SetShiftFraction), "this FMU has no clocks");
                fmi3EvaluateDiscreteStates(c: Component)
                    -> c_int = unsupported(c, Call::EvaluateDiscreteStates, "not provided (providesEvaluateDiscreteStates = false)");
                fmi3UpdateDiscreteStates(c: Component, needs_update: *mut Boolean3, terminate: *mut Boolean3, nominals_changed: *mut Boolean3, values_changed: *mut Boolean3, next_defined: *mut Boolean3, next_time: *mut f64)
                    -> c_int = update_discrete_states(c, [out(needs_update), out(terminate), out(nominals_changed), out(values_changed), out(next_defined)], out(next_time));
                fmi3EnterContinuousTimeMode(c: Component)
                    -> c_int = mode(c, Call::EnterContinuousTimeMode);
                fmi3CompletedIntegratorStep(c: Component, _no_set_prior: Boolean3, enter_event_mode: *mut Boolean3, terminate: *mut Boolean3)
                    -> c_int = completed_integrator_step(c, out(enter_event_mode), out(terminate));
                fmi3SetTime(c: Component, time: f64)
                    -> c_int = set_time(c, time);
                fmi3SetContinuousStates(c: Component, x: *const f64, nx: usize)
                    -> c_int = set_continuous_states(c, array(x, nx));
                fmi3GetContinuousStateDerivatives(c: Component, dx: *mut f64, nx: usize)
                    -> c_int = vector(c, Call::GetContinuousStateDerivatives, array_mut(dx, nx));
                fmi3GetEventIndicators(c: Component, z: *mut f64, ni: usize)
                    -> c_int = vector(c, Call::GetEventIndicators, array_mut(z, ni));
                fmi3GetContinuousStates(c: Component, x: *mut f64, nx: usize)
                    -> c_int = vector(c, Call::GetContinuousStates, array_mut(x, nx));
                fmi3GetNominalsOfContinuousStates(c: Component, x: *mut f64, nx: usize)
                    -> c_int = vector(c, Call::GetNominalsOfContinuousStates, array_mut(x, nx));
                fmi3GetNumberOfEventIndicators(c: Component, n: *mut usize)
                    -> c_int = number_of(c, Call::GetNumberOfEventIndicators, out(n));
                fmi3GetNumberOfContinuousStates(c: Component, n: *mut usize)
                    -> c_int = number_of(c, Call::GetNumberOfContinuousStates, out(n));
                fmi3EnterStepMode(c: Component)
                    -> c_int = unsupported(c, Call::EnterStepMode, "this FMU has no event mode in co-simulation (hasEventMode = false): fmi3ExitInitializationMode enters step mode");
                fmi3GetOutputDerivatives(c: Component, vr: *const ValueRef, n_vr: usize, orders: *const i32, values: *mut f64, n: usize)
                    -> c_int = get_output_derivatives(c, array(vr, n_vr), array(orders, n_vr), array_mut(values, n));
                fmi3DoStep(c: Component, t: f64, h: f64, _no_set_prior: Boolean3, event_handling_needed: *mut Boolean3, terminate: *mut Boolean3, early_return: *mut Boolean3, last_successful_time: *mut f64)
                    -> c_int = do_step(c, t, h, out(event_handling_needed), out(terminate), out(early_return), out(last_successful_time));
                fmi3ActivateModelPartition(c: Component, _clock: ValueRef, _time: f64)
                    -> c_int = unsupported(c, Call::Unsupported(Unsupported::fmi3ActivateModelPartition), "this FMU is not a scheduled-execution FMU");
            }
            other {
                fmi3InstantiateModelExchange(name: *const c_char, token: *const c_char, _resources: *const c_char, _visible: Boolean3, logging_on: Boolean3, environment: *mut c_void, logger: Option<LogMessage3>)
                    -> Component = instantiate(Interface::ModelExchange, text(name), text(token), logging_on, fmi3_logger(environment, logger));
                fmi3InstantiateCoSimulation(name: *const c_char, token: *const c_char, _resources: *const c_char, _visible: Boolean3, logging_on: Boolean3, _event_mode_used: Boolean3, _early_return_allowed: Boolean3, _required: *const ValueRef, _n_required: usize, environment: *mut c_void, logger: Option<LogMessage3>, _intermediate_update: *mut c_void)
                    -> Component = instantiate(Interface::CoSimulation, text(name), text(token), logging_on, fmi3_logger(environment, logger));
                fmi3InstantiateScheduledExecution(_name: *const c_char, _token: *const c_char, _resources: *const c_char, _visible: Boolean3, _logging_on: Boolean3, environment: *mut c_void, logger: Option<LogMessage3>, _clock_update: *mut c_void, _lock: *mut c_void, _unlock: *mut c_void)
                    -> Component = instantiate_scheduled(fmi3_logger(environment, logger));
            }
        }
    };
}
