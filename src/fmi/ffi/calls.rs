//! One adapter per FMI function, called by the exported `extern "C"` function of the same name
//! ([`export_fmu!`](crate::export_fmu)). Each turns the C arguments into Rust values through the
//! boundary's checks (a refused argument is logged and carried out by `?`), calls the
//! [`Instance`] entry point of the call, which checks the state, and returns its status.
//!
//! The order of the checks is part of the behaviour: the arguments first (every array of a call
//! is checked, so that each bad one is logged), then the state, then the values.

use std::ffi::{c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::boundary::{CLogger, free_component, new_component, slice, slice_mut, text, with};
use super::fmu_state_box::{self, snapshot_arg, state_slot, store};
use super::{Boolean, CallbackFunctions, Component, FmuState, Outcome};
use crate::fmi::description::ValueRef;
use crate::fmi::instance::{Instance, Scalar};
use crate::fmi::logging::{Sink, Status};
use crate::fmi::model::Model;
use crate::fmi::state_machine::{Call, Interface};

pub use super::model_exchange::{
    completed_integrator_step, mode, new_discrete_states, set_continuous_states, set_time, vector,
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

/// `fmi2FreeInstance`: NULL and foreign pointers are ignored.
///
/// # Safety
/// `c` is NULL or a pointer the master got from `fmi2Instantiate` of this library.
pub unsafe fn free_instance<M: Model>(c: Component) {
    // SAFETY: forwarded contract.
    unsafe { free_component::<M>(c) }
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// `c` as [`free_instance`]; `categories` NULL or `n` NULL or NUL-terminated strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: Component,
    on: Boolean,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    let call = Call::SetDebugLogging;
    let body = |inst: &mut Instance<M>| -> Outcome {
        // SAFETY: NULL or `n` string pointers, by the contract.
        let raw = unsafe { slice(inst, call, "categories[]", categories, n) }?;
        let mut names = Vec::with_capacity(raw.len());
        for (i, p) in raw.iter().enumerate() {
            // SAFETY: NULL or a NUL-terminated string, by the contract.
            let Some(name) = (unsafe { text(*p) }) else {
                return Err(inst.error(call, format_args!("categories[{i}] is NULL or not UTF-8")));
            };
            names.push(name);
        }
        Ok(inst.set_debug_logging(on != 0, &names))
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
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

/// A call without arguments: `fmi2EnterInitializationMode`, `fmi2Terminate`, ...
///
/// # Safety
/// `c` as [`free_instance`].
pub unsafe fn simple<M: Model>(c: Component, call: Call) -> c_int {
    let body = |inst: &mut Instance<M>| -> Status {
        inst.trace(call, String::new);
        match call {
            Call::EnterInitializationMode => inst.enter_initialization_mode(),
            Call::ExitInitializationMode => inst.exit_initialization_mode(),
            Call::Terminate => inst.terminate(),
            Call::Reset => inst.reset(),
            Call::CancelStep => {
                inst.unsupported(call, "no step is in progress: fmi2DoStep is synchronous")
            }
            _ => inst.unsupported(call, "not a call without arguments"),
        }
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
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

/// The values of `vr[]`, each written to `value[]` as `to_c` makes it.
///
/// # Safety
/// As [`get`].
pub(super) unsafe fn get_as<M: Model, T: Scalar, C>(
    c: Component,
    call: Call,
    vr: *const ValueRef,
    n: usize,
    out: *mut C,
    to_c: impl Fn(T) -> C,
) -> c_int {
    let body = |inst: &mut Instance<M>| -> Outcome {
        // SAFETY: NULL or `n` value references, by the contract.
        let vrs = unsafe { slice(inst, call, "vr[]", vr, n) };
        // SAFETY: NULL or room for `n` values, by the contract.
        let out = unsafe { slice_mut(inst, call, "value[]", out, n) };
        let (vrs, out) = (vrs?, out?);
        Ok(inst.get_with(call, vrs, |i, x| out[i] = to_c(x)))
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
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

/// `vr[]` set to `value[]`, each read as `from_c` makes it.
///
/// # Safety
/// As [`set`].
pub(super) unsafe fn set_as<M: Model, T: Scalar, C: Copy>(
    c: Component,
    call: Call,
    vr: *const ValueRef,
    n: usize,
    values: *const C,
    from_c: impl Fn(C) -> T,
) -> c_int {
    let body = |inst: &mut Instance<M>| -> Outcome {
        // SAFETY: NULL or `n` value references, by the contract.
        let vrs = unsafe { slice(inst, call, "vr[]", vr, n) };
        // SAFETY: NULL or `n` values, by the contract.
        let values = unsafe { slice(inst, call, "value[]", values, n) };
        let (vrs, values) = (vrs?, values?);
        Ok(inst.set_with(call, vrs, |i| from_c(values[i])))
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi2GetString`, `fmi2SetString`: the models have no String variables.
///
/// # Safety
/// `c` as [`free_instance`]; `vr` NULL or `n` readable values.
pub unsafe fn string_access<M: Model>(
    c: Component,
    call: Call,
    vr: *const ValueRef,
    n: usize,
    values: *const c_void,
) -> c_int {
    let body = |inst: &mut Instance<M>| -> Outcome {
        // SAFETY: NULL or `n` value references, by the contract.
        let vrs = unsafe { slice(inst, call, "vr[]", vr, n) }?;
        if n > 0 && values.is_null() {
            return Err(inst.error(call, "argument value[] is NULL"));
        }
        Ok(inst.string_access(call, vrs))
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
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

/// `fmi2GetRealOutputDerivatives`.
///
/// # Safety
/// `c` as [`free_instance`]; `vr` and `order` NULL or `n` readable values, `out` NULL or `n`
/// writable.
pub unsafe fn get_output_derivatives<M: Model>(
    c: Component,
    vr: *const ValueRef,
    n: usize,
    order: *const c_int,
    out: *mut f64,
) -> c_int {
    let call = Call::GetOutputDerivatives;
    let body = |inst: &mut Instance<M>| -> Outcome {
        // SAFETY: NULL or `n` value references, by the contract.
        let vrs = unsafe { slice(inst, call, "vr[]", vr, n) };
        // SAFETY: NULL or `n` orders, by the contract.
        let orders = unsafe { slice(inst, call, "order[]", order, n) };
        // SAFETY: NULL or room for `n` values, by the contract.
        let out = unsafe { slice_mut(inst, call, "value[]", out, n) };
        let (vrs, orders, out) = (vrs?, orders?, out?);
        Ok(inst.get_real_output_derivatives(vrs, orders, out))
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

/// `fmi2GetFMUstate`: a new state, or `*state` overwritten when it is a live state of this model.
///
/// # Safety
/// `c` as [`free_instance`]; `state` NULL or writable, `*state` NULL or a state of this
/// library, freed or not.
pub unsafe fn get_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> c_int {
    let call = Call::GetFmuState;
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, || format!("FMUstate*={state:p}"));
        // SAFETY: forwarded contract.
        let (slot, existing) = unsafe { state_slot(inst, call, state) }?;
        store(slot, existing, inst.get_fmu_state()?);
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// `c` as [`free_instance`]; `state` NULL or a state of this library, freed or not.
pub unsafe fn set_fmu_state<M: Model>(c: Component, state: FmuState) -> c_int {
    let call = Call::SetFmuState;
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, || format!("FMUstate={state:p}"));
        // SAFETY: forwarded contract.
        let snapshot = unsafe { snapshot_arg(inst, call, state) }?;
        Ok(inst.set_fmu_state(snapshot))
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it to NULL; a NULL `*state` is ignored.
///
/// # Safety
/// As [`get_fmu_state`].
pub unsafe fn free_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> c_int {
    let call = Call::FreeFmuState;
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, || format!("FMUstate*={state:p}"));
        // SAFETY: forwarded contract.
        let (slot, existing) = unsafe { state_slot::<M>(inst, call, state) }?;
        match inst.free_fmu_state() {
            Status::Ok => {}
            refused => return Err(refused),
        }
        if existing.is_some() {
            // SAFETY: `*slot` is the live state `state_slot` found; the master gives up
            // the pointer with this call.
            unsafe { fmu_state_box::free::<M>(slot) };
        }
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// As [`set_fmu_state`]; `size` NULL or writable.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> c_int {
    let call = Call::SerializedFmuStateSize;
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, || format!("FMUstate={state:p}"));
        if size.is_null() || !size.is_aligned() {
            return Err(inst.error(call, "argument size is NULL or misaligned"));
        }
        // SAFETY: forwarded contract.
        let snapshot = unsafe { snapshot_arg(inst, call, state) }?;
        let n = inst.serialized_fmu_state_size(snapshot)?;
        // SAFETY: checked non-null and aligned; writable by the contract.
        unsafe { *size = n };
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// As [`set_fmu_state`]; `bytes` NULL or `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Component,
    state: FmuState,
    bytes: *mut c_char,
    size: usize,
) -> c_int {
    let call = Call::SerializeFmuState;
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, || format!("FMUstate={state:p}, size={size}"));
        // SAFETY: forwarded contract.
        let snapshot = unsafe { snapshot_arg(inst, call, state) };
        // SAFETY: NULL or `size` writable bytes, by the contract.
        let out = unsafe { slice_mut(inst, call, "serializedState[]", bytes.cast(), size) };
        let (snapshot, out) = (snapshot?, out?);
        Ok(inst.serialize_fmu_state(snapshot, out))
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi2DeSerializeFMUstate`: a new state, or `*state` overwritten when it is a live state of
/// this model; nothing changes when the bytes are refused.
///
/// # Safety
/// As [`get_fmu_state`]; `bytes` NULL or `size` readable bytes.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Component,
    bytes: *const c_char,
    size: usize,
    state: *mut FmuState,
) -> c_int {
    let call = Call::DeserializeFmuState;
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, || format!("size={size}, FMUstate*={state:p}"));
        // SAFETY: NULL or `size` readable bytes, by the contract.
        let bytes = unsafe { slice(inst, call, "serializedState[]", bytes.cast(), size) }?;
        // SAFETY: forwarded contract.
        let (slot, existing) = unsafe { state_slot(inst, call, state) }?;
        store(slot, existing, inst.deserialize_fmu_state(bytes)?);
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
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
