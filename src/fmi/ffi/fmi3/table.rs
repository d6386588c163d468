//! The table of the FMI 3.0 C functions, read by the generators of [`export`](crate::fmi::ffi)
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
macro_rules! __fmi3_table {
    ($callback:ident { $($extra:tt)* }) => {
        $crate::$callback! { $($extra)*;
            free { fmi3FreeInstance }
            instance {
                fmi3SetDebugLogging(c: Component, on: Boolean3, n: usize, cats: *const *const c_char)
                    -> c_int = Call::SetDebugLogging => set_debug_logging(on, texts(cats, n));
                fmi3EnterInitializationMode(c: Component, _tol_defined: Boolean3, _tol: f64, start: f64, stop_defined: Boolean3, stop: f64)
                    -> c_int = Call::EnterInitializationMode => enter_initialization_mode(start, stop_defined, stop);
                fmi3ExitInitializationMode(c: Component)
                    -> c_int = Call::ExitInitializationMode => simple();
                fmi3EnterEventMode(c: Component)
                    -> c_int = Call::EnterEventMode => mode();
                fmi3Terminate(c: Component)
                    -> c_int = Call::Terminate => simple();
                fmi3Reset(c: Component)
                    -> c_int = Call::Reset => simple();
                fmi3GetFloat32(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut f32, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetFloat32) => unsupported("this FMU has no Float32 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetFloat64(c: Component, vr: *const ValueRef, n_vr: usize, values: *mut f64, n: usize)
                    -> c_int = Call::GetFloat64 => counted(get, array(vr, n_vr), array_mut(values, n));
                fmi3GetInt8(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut i8, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetInt8) => unsupported("this FMU has no Int8 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetUInt8(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut u8, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetUInt8) => unsupported("this FMU has no UInt8 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetInt16(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut i16, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetInt16) => unsupported("this FMU has no Int16 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetUInt16(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut u16, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetUInt16) => unsupported("this FMU has no UInt16 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetInt32(c: Component, vr: *const ValueRef, n_vr: usize, values: *mut i32, n: usize)
                    -> c_int = Call::GetInt32 => counted(get, array(vr, n_vr), array_mut(values, n));
                fmi3GetUInt32(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut u32, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetUInt32) => unsupported("this FMU has no UInt32 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetInt64(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut i64, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetInt64) => unsupported("this FMU has no Int64 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetUInt64(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut u64, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetUInt64) => unsupported("this FMU has no UInt64 variables (its variables are Float64, Int32 and Boolean)");
                fmi3GetBoolean(c: Component, vr: *const ValueRef, n_vr: usize, values: *mut Boolean3, n: usize)
                    -> c_int = Call::GetBoolean => counted(get_boolean, array(vr, n_vr), array_mut(values, n));
                fmi3GetString(c: Component, vr: *const ValueRef, n_vr: usize, values: *mut *const c_char, n: usize)
                    -> c_int = Call::GetString => string_access(array(vr, n_vr), unread(values), n);
                fmi3GetBinary(c: Component, _vr: *const ValueRef, _n_vr: usize, _sizes: *mut usize, _values: *mut *const u8, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetBinary) => unsupported("this FMU has no Binary variables");
                fmi3GetClock(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *mut Boolean3)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetClock) => unsupported("this FMU has no clocks");
                fmi3SetFloat32(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const f32, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetFloat32) => unsupported("this FMU has no Float32 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetFloat64(c: Component, vr: *const ValueRef, n_vr: usize, values: *const f64, n: usize)
                    -> c_int = Call::SetFloat64 => counted(set, array(vr, n_vr), array(values, n));
                fmi3SetInt8(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const i8, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetInt8) => unsupported("this FMU has no Int8 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetUInt8(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const u8, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetUInt8) => unsupported("this FMU has no UInt8 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetInt16(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const i16, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetInt16) => unsupported("this FMU has no Int16 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetUInt16(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const u16, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetUInt16) => unsupported("this FMU has no UInt16 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetInt32(c: Component, vr: *const ValueRef, n_vr: usize, values: *const i32, n: usize)
                    -> c_int = Call::SetInt32 => counted(set, array(vr, n_vr), array(values, n));
                fmi3SetUInt32(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const u32, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetUInt32) => unsupported("this FMU has no UInt32 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetInt64(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const i64, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetInt64) => unsupported("this FMU has no Int64 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetUInt64(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const u64, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetUInt64) => unsupported("this FMU has no UInt64 variables (its variables are Float64, Int32 and Boolean)");
                fmi3SetBoolean(c: Component, vr: *const ValueRef, n_vr: usize, values: *const Boolean3, n: usize)
                    -> c_int = Call::SetBoolean => counted(set_boolean, array(vr, n_vr), array(values, n));
                fmi3SetString(c: Component, vr: *const ValueRef, n_vr: usize, values: *const *const c_char, n: usize)
                    -> c_int = Call::SetString => string_access(array(vr, n_vr), unread(values), n);
                fmi3SetBinary(c: Component, _vr: *const ValueRef, _n_vr: usize, _sizes: *const usize, _values: *const *const u8, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetBinary) => unsupported("this FMU has no Binary variables");
                fmi3SetClock(c: Component, _vr: *const ValueRef, _n_vr: usize, _values: *const Boolean3)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetClock) => unsupported("this FMU has no clocks");
                fmi3GetNumberOfVariableDependencies(c: Component, _vr: ValueRef, _n: *mut usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetNumberOfVariableDependencies) => unsupported("not provided (providesPerElementDependencies = false): the dependencies are those of ModelStructure");
                fmi3GetVariableDependencies(c: Component, _dependent: ValueRef, _element_of_dependent: *mut usize, _independents: *mut ValueRef, _elements_of_independents: *mut usize, _kinds: *mut c_int, _n: usize)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetVariableDependencies) => unsupported("not provided (providesPerElementDependencies = false): the dependencies are those of ModelStructure");
                fmi3GetFMUState(c: Component, state: *mut FmuState)
                    -> c_int = Call::GetFmuState => get_fmu_state(fmu_state_slot(state));
                fmi3SetFMUState(c: Component, state: FmuState)
                    -> c_int = Call::SetFmuState => set_fmu_state(fmu_state(state));
                fmi3FreeFMUState(c: Component, state: *mut FmuState)
                    -> c_int = Call::FreeFmuState => free_fmu_state(fmu_state_slot(state));
                fmi3SerializedFMUStateSize(c: Component, state: FmuState, size: *mut usize)
                    -> c_int = Call::SerializedFmuStateSize => serialized_fmu_state_size(fmu_state(state), out(size));
                fmi3SerializeFMUState(c: Component, state: FmuState, bytes: *mut u8, size: usize)
                    -> c_int = Call::SerializeFmuState => serialize_fmu_state(fmu_state(state), array_mut(bytes, size));
                fmi3DeserializeFMUState(c: Component, bytes: *const u8, size: usize, state: *mut FmuState)
                    -> c_int = Call::DeserializeFmuState => deserialize_fmu_state(array(bytes, size), fmu_state_slot(state));
                fmi3GetDirectionalDerivative(c: Component, _unknowns: *const ValueRef, _n_unknowns: usize, _knowns: *const ValueRef, _n_knowns: usize, _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize)
                    -> c_int = Call::GetDirectionalDerivative => unsupported("not provided (providesDirectionalDerivatives = false)");
                fmi3GetAdjointDerivative(c: Component, _unknowns: *const ValueRef, _n_unknowns: usize, _knowns: *const ValueRef, _n_knowns: usize, _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize)
                    -> c_int = Call::GetAdjointDerivative => unsupported("not provided (providesAdjointDerivatives = false)");
                fmi3EnterConfigurationMode(c: Component)
                    -> c_int = Call::EnterConfigurationMode => unsupported("this FMU has no structural parameters, so no configuration mode");
                fmi3ExitConfigurationMode(c: Component)
                    -> c_int = Call::ExitConfigurationMode => unsupported("this FMU has no configuration mode");
                fmi3GetIntervalDecimal(c: Component, _vr: *const ValueRef, _n_vr: usize, _intervals: *mut f64, _qualifiers: *mut c_int)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetIntervalDecimal) => unsupported("this FMU has no clocks");
                fmi3GetIntervalFraction(c: Component, _vr: *const ValueRef, _n_vr: usize, _counters: *mut u64, _resolutions: *mut u64, _qualifiers: *mut c_int)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetIntervalFraction) => unsupported("this FMU has no clocks");
                fmi3GetShiftDecimal(c: Component, _vr: *const ValueRef, _n_vr: usize, _shifts: *mut f64)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetShiftDecimal) => unsupported("this FMU has no clocks");
                fmi3GetShiftFraction(c: Component, _vr: *const ValueRef, _n_vr: usize, _counters: *mut u64, _resolutions: *mut u64)
                    -> c_int = Call::Unsupported(Unsupported::fmi3GetShiftFraction) => unsupported("this FMU has no clocks");
                fmi3SetIntervalDecimal(c: Component, _vr: *const ValueRef, _n_vr: usize, _intervals: *const f64)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetIntervalDecimal) => unsupported("this FMU has no clocks");
                fmi3SetIntervalFraction(c: Component, _vr: *const ValueRef, _n_vr: usize, _counters: *const u64, _resolutions: *const u64)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetIntervalFraction) => unsupported("this FMU has no clocks");
                fmi3SetShiftDecimal(c: Component, _vr: *const ValueRef, _n_vr: usize, _shifts: *const f64)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetShiftDecimal) => unsupported("this FMU has no clocks");
                fmi3SetShiftFraction(c: Component, _vr: *const ValueRef, _n_vr: usize, _counters: *const u64, _resolutions: *const u64)
                    -> c_int = Call::Unsupported(Unsupported::fmi3SetShiftFraction) => unsupported("this FMU has no clocks");
                fmi3EvaluateDiscreteStates(c: Component)
                    -> c_int = Call::EvaluateDiscreteStates => unsupported("not provided (providesEvaluateDiscreteStates = false)");
                fmi3UpdateDiscreteStates(c: Component, needs_update: *mut Boolean3, terminate: *mut Boolean3, nominals_changed: *mut Boolean3, values_changed: *mut Boolean3, next_defined: *mut Boolean3, next_time: *mut f64)
                    -> c_int = Call::UpdateDiscreteStates => update_discrete_states([out(needs_update), out(terminate), out(nominals_changed), out(values_changed), out(next_defined)], out(next_time));
                fmi3EnterContinuousTimeMode(c: Component)
                    -> c_int = Call::EnterContinuousTimeMode => mode();
                fmi3CompletedIntegratorStep(c: Component, _no_set_prior: Boolean3, enter_event_mode: *mut Boolean3, terminate: *mut Boolean3)
                    -> c_int = Call::CompletedIntegratorStep => completed_integrator_step(out(enter_event_mode), out(terminate));
                fmi3SetTime(c: Component, time: f64)
                    -> c_int = Call::SetTime => set_time(time);
                fmi3SetContinuousStates(c: Component, x: *const f64, nx: usize)
                    -> c_int = Call::SetContinuousStates => set_continuous_states(array(x, nx));
                fmi3GetContinuousStateDerivatives(c: Component, dx: *mut f64, nx: usize)
                    -> c_int = Call::GetContinuousStateDerivatives => vector(array_mut(dx, nx));
                fmi3GetEventIndicators(c: Component, z: *mut f64, ni: usize)
                    -> c_int = Call::GetEventIndicators => vector(array_mut(z, ni));
                fmi3GetContinuousStates(c: Component, x: *mut f64, nx: usize)
                    -> c_int = Call::GetContinuousStates => vector(array_mut(x, nx));
                fmi3GetNominalsOfContinuousStates(c: Component, x: *mut f64, nx: usize)
                    -> c_int = Call::GetNominalsOfContinuousStates => vector(array_mut(x, nx));
                fmi3GetNumberOfEventIndicators(c: Component, n: *mut usize)
                    -> c_int = Call::GetNumberOfEventIndicators => number_of(out(n));
                fmi3GetNumberOfContinuousStates(c: Component, n: *mut usize)
                    -> c_int = Call::GetNumberOfContinuousStates => number_of(out(n));
                fmi3EnterStepMode(c: Component)
                    -> c_int = Call::EnterStepMode => unsupported("this FMU has no event mode in co-simulation (hasEventMode = false): fmi3ExitInitializationMode enters step mode");
                fmi3GetOutputDerivatives(c: Component, vr: *const ValueRef, n_vr: usize, orders: *const i32, values: *mut f64, n: usize)
                    -> c_int = Call::GetOutputDerivatives => get_output_derivatives(array(vr, n_vr), array(orders, n_vr), array_mut(values, n));
                fmi3DoStep(c: Component, t: f64, h: f64, _no_set_prior: Boolean3, event_handling_needed: *mut Boolean3, terminate: *mut Boolean3, early_return: *mut Boolean3, last_successful_time: *mut f64)
                    -> c_int = Call::DoStep => do_step(t, h, [out(event_handling_needed), out(terminate), out(early_return)], out(last_successful_time));
                fmi3ActivateModelPartition(c: Component, _clock: ValueRef, _time: f64)
                    -> c_int = Call::Unsupported(Unsupported::fmi3ActivateModelPartition) => unsupported("this FMU is not a scheduled-execution FMU");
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
