//! The adapters both standards share: each turns the C arguments into Rust values through the
//! boundary's checks (a refused argument is logged and carried out by `?`), calls the
//! [`Instance`] entry point of the call, which checks the state, and returns its status. The
//! layers [`fmi2`](super::fmi2) and [`fmi3`](super::fmi3) call them with their own C types
//! converted, beside the adapters of their own functions.
//!
//! The order of the checks is part of the behaviour: the arguments first (every array of a call
//! is checked, so that each bad one is logged), then the state, then the values.

use std::ffi::{c_char, c_int, c_void};

use super::boundary::{free_component, slice, slice_mut, text, with};
use super::fmu_state_box::{self, snapshot_arg, state_slot, store};
use super::{Component, FmuState, Outcome};
use crate::fmi::description::ValueRef;
use crate::fmi::instance::{Instance, Scalar};
use crate::fmi::logging::Status;
use crate::fmi::model::Model;
use crate::fmi::state_machine::Call;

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
    on: c_int,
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

/// A mode change without arguments: `fmi2EnterEventMode`, `fmi2EnterContinuousTimeMode`.
///
/// # Safety
/// `c` is NULL or a pointer the master got from `fmi2Instantiate` of this library.
pub unsafe fn mode<M: Model>(c: Component, call: Call) -> c_int {
    let body = |inst: &mut Instance<M>| -> Status {
        inst.trace(call, String::new);
        match call {
            Call::EnterEventMode => inst.enter_event_mode(),
            _ => inst.enter_continuous_time_mode(),
        }
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi2SetTime`.
///
/// # Safety
/// `c` as [`mode`].
pub unsafe fn set_time<M: Model>(c: Component, time: f64) -> c_int {
    let body = |inst: &mut Instance<M>| -> Status {
        inst.trace(Call::SetTime, || format!("time={time}"));
        inst.set_time(time)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, Call::SetTime, body) }
}

/// `fmi2SetContinuousStates`.
///
/// # Safety
/// `c` as [`mode`]; `x` NULL or `nx` readable values.
pub unsafe fn set_continuous_states<M: Model>(c: Component, x: *const f64, nx: usize) -> c_int {
    let call = Call::SetContinuousStates;
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, || format!("nx={nx}"));
        // SAFETY: NULL or `nx` values, by the contract.
        let x = unsafe { slice(inst, call, "x[]", x, nx) }?;
        Ok(inst.set_continuous_states(x))
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi2GetDerivatives`, `fmi2GetEventIndicators`, `fmi2GetContinuousStates`,
/// `fmi2GetNominalsOfContinuousStates`: a vector of `n` values written to `out`.
///
/// # Safety
/// `c` as [`mode`]; `out` NULL or `n` writable values.
pub unsafe fn vector<M: Model>(c: Component, call: Call, out: *mut f64, n: usize) -> c_int {
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, || format!("n={n}"));
        let what = match call {
            Call::GetContinuousStateDerivatives => "derivatives[]",
            Call::GetEventIndicators => "eventIndicators[]",
            Call::GetContinuousStates => "x[]",
            _ => "x_nominal[]",
        };
        // SAFETY: NULL or room for `n` values, by the contract.
        let out = unsafe { slice_mut(inst, call, what, out, n) }?;
        Ok(match call {
            Call::GetContinuousStateDerivatives => inst.get_derivatives(out),
            Call::GetEventIndicators => inst.get_event_indicators(out),
            Call::GetContinuousStates => inst.get_continuous_states(out),
            _ => inst.get_nominals_of_continuous_states(out),
        })
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}
