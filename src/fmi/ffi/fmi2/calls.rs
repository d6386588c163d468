//! The adapters of the FMI 2.0 functions, called by the exported `extern "C"` function of the same
//! name ([`export_fmu!`](crate::export_fmu)): those of FMI 2.0's own functions here (and of its
//! Model Exchange functions in [`model_exchange`](super::model_exchange)), those both standards
//! share re-exported from [`adapters`](crate::fmi::ffi::adapters).

use std::ffi::{c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::{Boolean, CallbackFunctions};
use crate::fmi::description::ValueRef;
use crate::fmi::ffi::adapters::{get_as, set_as};
use crate::fmi::ffi::boundary::{CLogger, new_component, slice, text, with};
use crate::fmi::ffi::{Component, Outcome};
use crate::fmi::instance::{Instance, Scalar};
use crate::fmi::logging::{Sink, Status};
use crate::fmi::model::Model;
use crate::fmi::state_machine::{Call, Interface};

pub use super::model_exchange::{completed_integrator_step, new_discrete_states};
pub use crate::fmi::ffi::adapters::{
    deserialize_fmu_state, free_fmu_state, free_instance, get_fmu_state, get_output_derivatives,
    mode, serialize_fmu_state, serialized_fmu_state_size, set_continuous_states, set_debug_logging,
    set_fmu_state, set_time, simple, string_access, vector,
};

/// `fmi2ModelExchange` and `fmi2CoSimulation` of `fmi2Type`.
const MODEL_EXCHANGE: c_int = 0;
const CO_SIMULATION: c_int = 1;

/// `fmi2Instantiate`: NULL when the callbacks, the strings or the instance are refused (logged
/// through the master's logger when there is one).
///
/// # Safety
/// Pointers are NULL or valid as the standard describes.
pub unsafe fn instantiate<M: Model>(
    name: *const c_char,
    kind: c_int,
    guid: *const c_char,
    functions: *const CallbackFunctions,
    logging_on: Boolean,
) -> Component {
    // SAFETY: `functions` is NULL or the master's callback struct.
    let Some(functions) = (unsafe { functions.as_ref() }) else {
        return std::ptr::null_mut();
    };
    let Some(logger) = functions.logger else {
        return std::ptr::null_mut();
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or a NUL-terminated string.
        let name_text = unsafe { text(name) };
        // SAFETY: NULL or a NUL-terminated string.
        let guid_text = unsafe { text(guid) };
        let environment = functions.component_environment;
        let sink = CLogger::new(logger, environment, name_text.unwrap_or("?"));
        let fail = |sink: &dyn Sink, why: &str| {
            sink.log(Status::Error, "logStatusError", why);
            std::ptr::null_mut()
        };
        let Some(name) = name_text else {
            return fail(&sink, "fmi2Instantiate: instanceName is NULL or not UTF-8");
        };
        let Some(guid) = guid_text else {
            return fail(&sink, "fmi2Instantiate: fmuGUID is NULL or not UTF-8");
        };
        let interface = match kind {
            MODEL_EXCHANGE => Interface::ModelExchange,
            CO_SIMULATION => Interface::CoSimulation,
            _ => {
                let why = format!(
                    "fmi2Instantiate: fmuType {kind} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
                );
                return fail(&sink, &why);
            }
        };
        let sink = Box::new(sink);
        match Instance::<M>::instantiate(name, guid, interface, logging_on != 0, sink) {
            Ok(instance) => new_component(instance),
            Err((sink, why)) => fail(&*sink, &why),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// `c` as [`free_instance`].
pub unsafe fn setup_experiment<M: Model>(
    c: Component,
    start: f64,
    stop_defined: Boolean,
    stop: f64,
) -> c_int {
    let body = |inst: &mut Instance<M>| -> Status {
        inst.trace(Call::SetupExperiment, || {
            format!("startTime={start}, stopTime={stop}, defined={stop_defined}")
        });
        inst.setup_experiment(start, (stop_defined != 0).then_some(stop))
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, Call::SetupExperiment, body) }
}

/// `fmi2GetReal`, `fmi2GetInteger`.
///
/// # Safety
/// `c` as [`free_instance`]; `vr` NULL or `n` readable values, `out` NULL or `n` writable.
pub unsafe fn get<M: Model, T: Scalar>(
    c: Component,
    call: Call,
    vr: *const ValueRef,
    n: usize,
    out: *mut T,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { get_as::<M, T, T>(c, call, vr, n, out, |x| x) }
}

/// `fmi2GetBoolean` (an `fmi2Boolean` is a C int).
///
/// # Safety
/// As [`get`].
pub unsafe fn get_boolean<M: Model>(
    c: Component,
    vr: *const ValueRef,
    n: usize,
    out: *mut Boolean,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { get_as::<M, bool, _>(c, Call::GetBoolean, vr, n, out, Boolean::from) }
}

/// `fmi2SetReal`, `fmi2SetInteger`.
///
/// # Safety
/// `c` as [`free_instance`]; `vr` and `values` NULL or `n` readable values.
pub unsafe fn set<M: Model, T: Scalar>(
    c: Component,
    call: Call,
    vr: *const ValueRef,
    n: usize,
    values: *const T,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { set_as::<M, T, T>(c, call, vr, n, values, |x| x) }
}

/// `fmi2SetBoolean`: any non-zero value is true.
///
/// # Safety
/// As [`set`].
pub unsafe fn set_boolean<M: Model>(
    c: Component,
    vr: *const ValueRef,
    n: usize,
    values: *const Boolean,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe { set_as::<M, bool, _>(c, Call::SetBoolean, vr, n, values, |x| x != 0) }
}

/// `fmi2SetRealInputDerivatives`.
///
/// # Safety
/// `c` as [`free_instance`]; `vr`, `order` and `values` NULL or `n` readable values.
pub unsafe fn set_input_derivatives<M: Model>(
    c: Component,
    vr: *const ValueRef,
    n: usize,
    order: *const c_int,
    values: *const f64,
) -> c_int {
    let call = Call::SetInputDerivatives;
    let body = |inst: &mut Instance<M>| -> Outcome {
        // SAFETY: NULL or `n` value references, by the contract.
        let vrs = unsafe { slice(inst, call, "vr[]", vr, n) };
        // SAFETY: NULL or `n` orders, by the contract.
        let orders = unsafe { slice(inst, call, "order[]", order, n) };
        // SAFETY: NULL or `n` values, by the contract.
        let values = unsafe { slice(inst, call, "value[]", values, n) };
        let (vrs, orders, values) = (vrs?, orders?, values?);
        Ok(inst.set_real_input_derivatives(vrs, orders, values))
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi2DoStep`.
///
/// # Safety
/// `c` as [`free_instance`].
pub unsafe fn do_step<M: Model>(c: Component, t: f64, h: f64) -> c_int {
    let body = |inst: &mut Instance<M>| -> Status {
        inst.trace(Call::DoStep, || {
            format!("currentCommunicationPoint={t}, communicationStepSize={h}")
        });
        inst.do_step(t, h)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, Call::DoStep, body) }
}

/// `fmi2GetDirectionalDerivative`: declared false in the XML, refused.
///
/// # Safety
/// `c` as [`free_instance`].
pub unsafe fn unsupported<M: Model>(c: Component, call: Call) -> c_int {
    let why = match call {
        Call::GetDirectionalDerivative => "not provided (providesDirectionalDerivative = false)",
        _ => "not provided by this FMU",
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, |inst| inst.unsupported(call, why)) }
}

/// `fmi2GetRealStatus`.
///
/// # Safety
/// `c` as [`free_instance`]; `value` NULL or writable.
pub unsafe fn real_status<M: Model>(c: Component, kind: c_int, value: *mut f64) -> c_int {
    let read = |inst: &Instance<M>, call| inst.status_real(call, kind);
    // SAFETY: forwarded contract.
    unsafe { status_as(c, Call::GetRealStatus, value, read) }
}

/// `fmi2GetBooleanStatus`.
///
/// # Safety
/// `c` as [`free_instance`]; `value` NULL or writable.
pub unsafe fn boolean_status<M: Model>(c: Component, kind: c_int, value: *mut Boolean) -> c_int {
    let read = |inst: &Instance<M>, call| inst.status_boolean(call, kind).map(Boolean::from);
    // SAFETY: forwarded contract.
    unsafe { status_as(c, Call::GetBooleanStatus, value, read) }
}

/// A status call with a value: `read` of the instance written to `*value`.
///
/// # Safety
/// `c` as [`free_instance`]; `value` NULL or writable.
unsafe fn status_as<M: Model, C>(
    c: Component,
    call: Call,
    value: *mut C,
    read: impl FnOnce(&Instance<M>, Call) -> Result<C, Status>,
) -> c_int {
    let body = |inst: &mut Instance<M>| -> Outcome {
        // SAFETY: NULL or writable, by the contract.
        let Some(value) = (unsafe { value.as_mut() }) else {
            return Err(inst.error(call, "argument value is NULL"));
        };
        *value = read(inst, call)?;
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi2GetStatus`, `fmi2GetIntegerStatus`, `fmi2GetStringStatus`.
///
/// # Safety
/// `c` as [`free_instance`]; `value` NULL or writable.
pub unsafe fn other_status<M: Model>(
    c: Component,
    call: Call,
    kind: c_int,
    value: *mut c_void,
) -> c_int {
    let body = |inst: &mut Instance<M>| -> Outcome {
        if value.is_null() {
            return Err(inst.error(call, "argument value is NULL"));
        }
        Ok(inst.status_none(call, kind))
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}
