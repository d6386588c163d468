//! The adapters of the FMI 3.0 functions, as [`fmi2::calls`](crate::fmi::ffi::fmi2::calls) has them for FMI 2.0. The
//! same [`Instance`] serves both standards: an FMI 3.0 instance differs in the names of its
//! messages, its table of allowed calls, its instantiation token and the variables only its
//! description has (`time`, the event indicators'). Where FMI 3.0 passes what FMI 2.0 passes, the
//! FMI 2.0 adapter is called (an `fmi3Boolean` is a C `bool`, one byte, read as `u8`, so that no
//! byte a master passes is an invalid Rust value).
//!
//! Arrays: FMI 3.0 passes `nValues` beside `nValueReferences`; the models have scalar variables
//! only, so the two must be equal.

use std::ffi::{c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::{Boolean3, LogMessage3};
use crate::fmi::description::ValueRef;
use crate::fmi::ffi::adapters::{get_as, set_as};
use crate::fmi::ffi::boundary::{CLogger3, NullSink, new_component, text, with};
use crate::fmi::ffi::{Component, Outcome};
use crate::fmi::instance::{Instance, Scalar};
use crate::fmi::logging::{Sink, Status};
use crate::fmi::model::Model;
use crate::fmi::state_machine::{Call, Interface, Standard};

pub use crate::fmi::ffi::adapters::{
    deserialize_fmu_state, free_fmu_state, free_instance, get_fmu_state, mode, serialize_fmu_state,
    serialized_fmu_state_size, set_continuous_states, set_fmu_state, set_time, simple, vector,
};

/// `fmi3InstantiateCoSimulation` and `fmi3InstantiateModelExchange`: NULL when the strings or the
/// instance are refused (logged through `logMessage` when there is one; FMI 3.0 allows NULL).
///
/// # Safety
/// Pointers are NULL or valid as the standard describes.
pub unsafe fn instantiate<M: Model>(
    interface: Interface,
    name: *const c_char,
    token: *const c_char,
    logging_on: Boolean3,
    environment: *mut c_void,
    logger: Option<LogMessage3>,
) -> Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or a NUL-terminated string.
        let name_text = unsafe { text(name) };
        // SAFETY: NULL or a NUL-terminated string.
        let token_text = unsafe { text(token) };
        let sink: Box<dyn Sink> = match logger {
            Some(logger) => Box::new(CLogger3::new(logger, environment)),
            None => Box::new(NullSink),
        };
        let function = match interface {
            Interface::CoSimulation => "fmi3InstantiateCoSimulation",
            Interface::ModelExchange => "fmi3InstantiateModelExchange",
        };
        let fail = |sink: &dyn Sink, why: &str| {
            sink.log(
                Status::Error,
                "logStatusError",
                &format!("{function}: {why}"),
            );
            std::ptr::null_mut()
        };
        let Some(name) = name_text else {
            return fail(&*sink, "instanceName is NULL or not UTF-8");
        };
        let Some(token) = token_text else {
            return fail(&*sink, "instantiationToken is NULL or not UTF-8");
        };
        let on = logging_on != 0;
        match Instance::<M>::instantiate_as(Standard::Fmi3, name, token, interface, on, sink) {
            Ok(instance) => new_component(instance),
            Err((sink, why)) => {
                sink.log(Status::Error, "logStatusError", &why);
                std::ptr::null_mut()
            }
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi3InstantiateScheduledExecution`: not provided (no `<ScheduledExecution>`), NULL.
///
/// # Safety
/// `logger` NULL or the master's callback, `environment` what it expects.
pub unsafe fn instantiate_scheduled<M: Model>(
    environment: *mut c_void,
    logger: Option<LogMessage3>,
) -> Component {
    if let Some(logger) = logger {
        let sink = CLogger3::new(logger, environment);
        let why = format!(
            "fmi3InstantiateScheduledExecution: {} is not a scheduled-execution FMU (its description declares Co-Simulation and Model Exchange)",
            M::INFO.model_identifier
        );
        let _ = catch_unwind(AssertUnwindSafe(|| {
            sink.log(Status::Error, "logStatusError", &why)
        }));
    }
    std::ptr::null_mut()
}

/// `fmi3EnterInitializationMode`: the experiment's times, then initialization mode.
///
/// # Safety
/// `c` is NULL or a pointer the master got from an instantiation function of this library.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: Component,
    start: f64,
    stop_defined: Boolean3,
    stop: f64,
) -> c_int {
    let call = Call::EnterInitializationMode;
    let body = |inst: &mut Instance<M>| -> Status {
        inst.trace(call, || {
            format!("startTime={start}, stopTimeDefined={stop_defined}, stopTime={stop}")
        });
        inst.enter_initialization_mode_with(start, (stop_defined != 0).then_some(stop))
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// A refused call whose `nValues` is not `nValueReferences`.
///
/// # Safety
/// As [`enter_initialization_mode`].
unsafe fn count_mismatch<M: Model>(c: Component, call: Call, n_vr: usize, n: usize) -> c_int {
    let body = |inst: &mut Instance<M>| -> Status {
        inst.error(
            call,
            format_args!(
                "nValues = {n}, but nValueReferences = {n_vr} (the variables are scalars: one value each)"
            ),
        )
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi3GetFloat64`, `fmi3GetInt32`.
///
/// # Safety
/// As [`enter_initialization_mode`]; `vr` NULL or `n_vr` readable values, `out` NULL or `n`
/// writable.
pub unsafe fn get<M: Model, T: Scalar>(
    c: Component,
    call: Call,
    vr: *const ValueRef,
    n_vr: usize,
    out: *mut T,
    n: usize,
) -> c_int {
    if n != n_vr {
        // SAFETY: forwarded contract.
        return unsafe { count_mismatch::<M>(c, call, n_vr, n) };
    }
    // SAFETY: forwarded contract.
    unsafe { get_as::<M, T, T>(c, call, vr, n, out, |x| x) }
}

/// `fmi3GetBoolean`.
///
/// # Safety
/// As [`get`].
pub unsafe fn get_boolean<M: Model>(
    c: Component,
    vr: *const ValueRef,
    n_vr: usize,
    out: *mut Boolean3,
    n: usize,
) -> c_int {
    let call = Call::GetBoolean;
    if n != n_vr {
        // SAFETY: forwarded contract.
        return unsafe { count_mismatch::<M>(c, call, n_vr, n) };
    }
    // SAFETY: forwarded contract.
    unsafe { get_as::<M, bool, _>(c, call, vr, n, out, Boolean3::from) }
}

/// `fmi3SetFloat64`, `fmi3SetInt32`.
///
/// # Safety
/// As [`enter_initialization_mode`]; `vr` NULL or `n_vr` readable values, `values` NULL or `n`.
pub unsafe fn set<M: Model, T: Scalar>(
    c: Component,
    call: Call,
    vr: *const ValueRef,
    n_vr: usize,
    values: *const T,
    n: usize,
) -> c_int {
    if n != n_vr {
        // SAFETY: forwarded contract.
        return unsafe { count_mismatch::<M>(c, call, n_vr, n) };
    }
    // SAFETY: forwarded contract.
    unsafe { set_as::<M, T, T>(c, call, vr, n, values, |x| x) }
}

/// `fmi3SetBoolean`: any non-zero byte is true.
///
/// # Safety
/// As [`set`].
pub unsafe fn set_boolean<M: Model>(
    c: Component,
    vr: *const ValueRef,
    n_vr: usize,
    values: *const Boolean3,
    n: usize,
) -> c_int {
    let call = Call::SetBoolean;
    if n != n_vr {
        // SAFETY: forwarded contract.
        return unsafe { count_mismatch::<M>(c, call, n_vr, n) };
    }
    // SAFETY: forwarded contract.
    unsafe { set_as::<M, bool, _>(c, call, vr, n, values, |x| x != 0) }
}

/// `fmi3GetString`, `fmi3SetString`: the models have no String variables.
///
/// # Safety
/// As [`get`].
pub unsafe fn string_access<M: Model>(
    c: Component,
    call: Call,
    vr: *const ValueRef,
    n_vr: usize,
    values: *const c_void,
    n: usize,
) -> c_int {
    if n != n_vr {
        // SAFETY: forwarded contract.
        return unsafe { count_mismatch::<M>(c, call, n_vr, n) };
    }
    // SAFETY: forwarded contract.
    unsafe { crate::fmi::ffi::adapters::string_access::<M>(c, call, vr, n, values) }
}

/// A function for what these FMUs do not have: the state check, then a logged `Error`.
///
/// # Safety
/// As [`enter_initialization_mode`].
pub unsafe fn unsupported<M: Model>(c: Component, call: Call, why: &'static str) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, |inst| inst.unsupported(call, why)) }
}

/// Writes `value` to `p` if it is non-NULL and aligned; `false` otherwise.
///
/// # Safety
/// `p` is NULL or writable.
unsafe fn put<T>(p: *mut T, value: T) -> bool {
    if p.is_null() || !p.is_aligned() {
        return false;
    }
    // SAFETY: checked non-null and aligned; writable by the contract.
    unsafe { p.write(value) };
    true
}

/// `fmi3DoStep`: the step, then its outputs: no event, no termination, no early return, and the
/// time the instance reached as `lastSuccessfulTime`.
///
/// # Safety
/// As [`enter_initialization_mode`]; the four outputs NULL or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: Component,
    t: f64,
    h: f64,
    event_handling_needed: *mut Boolean3,
    terminate_simulation: *mut Boolean3,
    early_return: *mut Boolean3,
    last_successful_time: *mut f64,
) -> c_int {
    let call = Call::DoStep;
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, || {
            format!("currentCommunicationPoint={t}, communicationStepSize={h}")
        });
        let ok = |p: *mut Boolean3| !p.is_null();
        if !(ok(event_handling_needed)
            && ok(terminate_simulation)
            && ok(early_return)
            && !last_successful_time.is_null()
            && last_successful_time.is_aligned())
        {
            return Err(inst.error(
                call,
                "argument eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is NULL or misaligned",
            ));
        }
        let status = inst.do_step(t, h);
        // SAFETY: checked non-null; one writable byte by the contract.
        unsafe { put(event_handling_needed, 0) };
        // SAFETY: as above.
        unsafe { put(terminate_simulation, 0) };
        // SAFETY: as above.
        unsafe { put(early_return, 0) };
        // SAFETY: checked non-null and aligned; writable by the contract.
        unsafe { put(last_successful_time, inst.time()) };
        Ok(status)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi3GetOutputDerivatives`.
///
/// # Safety
/// As [`get`]; `order` NULL or `n_vr` readable values.
pub unsafe fn get_output_derivatives<M: Model>(
    c: Component,
    vr: *const ValueRef,
    n_vr: usize,
    order: *const i32,
    out: *mut f64,
    n: usize,
) -> c_int {
    let call = Call::GetOutputDerivatives;
    if n != n_vr {
        // SAFETY: forwarded contract.
        return unsafe { count_mismatch::<M>(c, call, n_vr, n) };
    }
    // SAFETY: forwarded contract.
    unsafe { crate::fmi::ffi::adapters::get_output_derivatives::<M>(c, vr, n, order, out) }
}

/// `fmi3UpdateDiscreteStates`: `fmi2NewDiscreteStates` with one output per field.
///
/// # Safety
/// As [`enter_initialization_mode`]; the outputs NULL or writable.
pub unsafe fn update_discrete_states<M: Model>(
    c: Component,
    needs_update: *mut Boolean3,
    terminate: *mut Boolean3,
    nominals_changed: *mut Boolean3,
    values_changed: *mut Boolean3,
    next_defined: *mut Boolean3,
    next_time: *mut f64,
) -> c_int {
    let call = Call::UpdateDiscreteStates;
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, String::new);
        let flags = [
            needs_update,
            terminate,
            nominals_changed,
            values_changed,
            next_defined,
        ];
        if flags.iter().any(|p| p.is_null()) || next_time.is_null() || !next_time.is_aligned() {
            return Err(inst.error(
                call,
                "an output argument (discreteStatesNeedUpdate ... nextEventTime) is NULL or misaligned",
            ));
        }
        let event = inst.new_discrete_states()?;
        let values = [
            event.new_discrete_states_needed,
            event.terminate_simulation,
            event.nominals_of_continuous_states_changed,
            event.values_of_continuous_states_changed,
            event.next_event_time.is_some(),
        ];
        for (p, v) in flags.into_iter().zip(values) {
            // SAFETY: checked non-null; one writable byte by the contract.
            unsafe { put(p, Boolean3::from(v)) };
        }
        // SAFETY: checked non-null and aligned; writable by the contract.
        unsafe { put(next_time, event.next_event_time.unwrap_or(0.0)) };
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi3CompletedIntegratorStep`.
///
/// # Safety
/// As [`enter_initialization_mode`]; the outputs NULL or writable.
pub unsafe fn completed_integrator_step<M: Model>(
    c: Component,
    enter_event_mode: *mut Boolean3,
    terminate: *mut Boolean3,
) -> c_int {
    let call = Call::CompletedIntegratorStep;
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, String::new);
        if enter_event_mode.is_null() || terminate.is_null() {
            return Err(inst.error(
                call,
                "argument enterEventMode or terminateSimulation is NULL",
            ));
        }
        let (event, stop) = inst.completed_integrator_step()?;
        // SAFETY: checked non-null; one writable byte by the contract.
        unsafe { put(enter_event_mode, Boolean3::from(event)) };
        // SAFETY: as above.
        unsafe { put(terminate, Boolean3::from(stop)) };
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi3GetNumberOfContinuousStates`, `fmi3GetNumberOfEventIndicators`.
///
/// # Safety
/// As [`enter_initialization_mode`]; `out` NULL or writable.
pub unsafe fn number_of<M: Model>(c: Component, call: Call, out: *mut usize) -> c_int {
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, String::new);
        let n = inst.number_of(call)?;
        // SAFETY: NULL (refused) or writable by the contract.
        if unsafe { put(out, n) } {
            Ok(Status::Ok)
        } else {
            Err(inst.error(call, "the output argument is NULL or misaligned"))
        }
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi3SetDebugLogging`.
///
/// # Safety
/// As [`adapters::set_debug_logging`](crate::fmi::ffi::adapters::set_debug_logging).
pub unsafe fn set_debug_logging<M: Model>(
    c: Component,
    on: Boolean3,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        crate::fmi::ffi::adapters::set_debug_logging::<M>(c, c_int::from(on != 0), n, categories)
    }
}
