//! The adapters both standards share: each is the body of one C function, which the layer's
//! generic function runs on the instance through [`Handle::with`](super::handle::Handle::with)
//! (the one place that finds the instance and catches panics). It takes the instance, the call
//! and the C arguments as the generic function converted them ([`args`](super::args), the
//! FMU-state arguments), checks them (a refused argument is logged and carried out by `?`), calls
//! the [`Instance`] entry point of the call, which checks the state, and returns its status. The
//! layers [`fmi2`](super::fmi2) and [`fmi3`](super::fmi3) call them beside the adapters of their
//! own functions. Safe code: the module forbids `unsafe`.
//!
//! The order of the checks is part of the behaviour: the arguments first (every array of a call
//! is checked, so that each bad one is logged), then the state, then the values.

#![forbid(unsafe_code)]

use std::ffi::c_int;

use super::Outcome;
use super::args::{CArray, CArrayMut, CTexts, Counted, Out, Unread};
use super::fmu_state_box::{StateArg, StateSlot};
use crate::fmi::description::ValueRef;
use crate::fmi::instance::{Instance, Scalar};
use crate::fmi::logging::Status;
use crate::fmi::model::Model;
use crate::fmi::state_machine::Call;

/// `fmi2SetDebugLogging`.
pub fn set_debug_logging<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    on: c_int,
    categories: CTexts,
) -> Outcome {
    let names = categories.get(inst, call)?;
    Ok(inst.set_debug_logging(on != 0, &names))
}

/// A call without arguments: `fmi2EnterInitializationMode`, `fmi2Terminate`, ...
pub fn simple<M: Model>(inst: &mut Instance<M>, call: Call) -> Status {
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
}

/// `fmi2GetReal`, `fmi2GetInteger`, `fmi3GetFloat64`, `fmi3GetInt32`: the values of `vr[]`.
pub fn get<M: Model, T: Scalar>(
    inst: &mut Instance<M>,
    call: Call,
    vr: CArray<ValueRef>,
    out: CArrayMut<T>,
) -> Outcome {
    get_as::<M, T, T>(inst, call, vr, out, |x| x)
}

/// `fmi2GetBoolean`, `fmi3GetBoolean`: `B` is the standard's C boolean (`fmi2Boolean` a C int,
/// `fmi3Boolean` a byte).
pub fn get_boolean<M: Model, B: From<bool>>(
    inst: &mut Instance<M>,
    call: Call,
    vr: CArray<ValueRef>,
    out: CArrayMut<B>,
) -> Outcome {
    get_as::<M, bool, B>(inst, call, vr, out, B::from)
}

/// `fmi2SetReal`, `fmi2SetInteger`, `fmi3SetFloat64`, `fmi3SetInt32`: `vr[]` set to `value[]`.
pub fn set<M: Model, T: Scalar>(
    inst: &mut Instance<M>,
    call: Call,
    vr: CArray<ValueRef>,
    values: CArray<T>,
) -> Outcome {
    set_as::<M, T, T>(inst, call, vr, values, |x| x)
}

/// `fmi2SetBoolean`, `fmi3SetBoolean`: any non-zero value of the standard's C boolean `B` is true.
pub fn set_boolean<M: Model, B: Copy + From<bool> + PartialEq>(
    inst: &mut Instance<M>,
    call: Call,
    vr: CArray<ValueRef>,
    values: CArray<B>,
) -> Outcome {
    set_as::<M, bool, B>(inst, call, vr, values, |x| x != B::from(false))
}

/// The values of `vr[]`, each written to `value[]` as `to_c` makes it.
fn get_as<M: Model, T: Scalar, C>(
    inst: &mut Instance<M>,
    call: Call,
    vr: CArray<ValueRef>,
    out: CArrayMut<C>,
    to_c: impl Fn(T) -> C,
) -> Outcome {
    let vrs = vr.slice(inst, call, "vr[]");
    let out = out.slice(inst, call, "value[]");
    let (vrs, out) = (vrs?, out?);
    Ok(inst.get_with(call, vrs, |i, x| out[i] = to_c(x)))
}

/// `vr[]` set to `value[]`, each read as `from_c` makes it.
fn set_as<M: Model, T: Scalar, C: Copy>(
    inst: &mut Instance<M>,
    call: Call,
    vr: CArray<ValueRef>,
    values: CArray<C>,
    from_c: impl Fn(C) -> T,
) -> Outcome {
    let vrs = vr.slice(inst, call, "vr[]");
    let values = values.slice(inst, call, "value[]");
    let (vrs, values) = (vrs?, values?);
    Ok(inst.set_with(call, vrs, |i| from_c(values[i])))
}

/// `fmi2GetString`, `fmi2SetString`: the models have no String variables.
pub fn string_access<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    vr: CArray<ValueRef>,
    values: Unread,
) -> Outcome {
    let n = vr.count();
    let vrs = vr.slice(inst, call, "vr[]")?;
    if n > 0 && values.is_null() {
        return Err(inst.error(call, "argument value[] is NULL"));
    }
    Ok(inst.string_access(call, vrs))
}

/// `fmi2GetRealOutputDerivatives`.
pub fn get_output_derivatives<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    vr: CArray<ValueRef>,
    order: CArray<c_int>,
    out: CArrayMut<f64>,
) -> Outcome {
    let vrs = vr.slice(inst, call, "vr[]");
    let orders = order.slice(inst, call, "order[]");
    let out = out.slice(inst, call, "value[]");
    let (vrs, orders, out) = (vrs?, orders?, out?);
    Ok(inst.get_real_output_derivatives(vrs, orders, out))
}

/// `fmi2GetFMUstate`: a new state, or `*state` overwritten when it is a live state of this model.
pub fn get_fmu_state<M: Model>(inst: &mut Instance<M>, call: Call, state: StateSlot<M>) -> Outcome {
    inst.trace(call, || format!("FMUstate*={:p}", state.as_ptr()));
    let slot = state.open(inst, call)?;
    slot.store(inst.get_fmu_state()?);
    Ok(Status::Ok)
}

/// `fmi2SetFMUstate`.
pub fn set_fmu_state<M: Model>(inst: &mut Instance<M>, call: Call, state: StateArg<M>) -> Outcome {
    inst.trace(call, || format!("FMUstate={:p}", state.as_ptr()));
    let snapshot = state.snapshot(inst, call)?;
    Ok(inst.set_fmu_state(snapshot))
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it to NULL; a NULL `*state` is ignored.
pub fn free_fmu_state<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    state: StateSlot<M>,
) -> Outcome {
    inst.trace(call, || format!("FMUstate*={:p}", state.as_ptr()));
    let slot = state.open(inst, call)?;
    match inst.free_fmu_state() {
        Status::Ok => {}
        refused => return Err(refused),
    }
    slot.free();
    Ok(Status::Ok)
}

/// `fmi2SerializedFMUstateSize`.
pub fn serialized_fmu_state_size<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    state: StateArg<M>,
    size: Out<usize>,
) -> Outcome {
    inst.trace(call, || format!("FMUstate={:p}", state.as_ptr()));
    if !size.is_writable() {
        return Err(inst.error(call, "argument size is NULL or misaligned"));
    }
    let snapshot = state.snapshot(inst, call)?;
    let n = inst.serialized_fmu_state_size(snapshot)?;
    size.write(n);
    Ok(Status::Ok)
}

/// `fmi2SerializeFMUstate`.
pub fn serialize_fmu_state<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    state: StateArg<M>,
    bytes: CArrayMut<u8>,
) -> Outcome {
    let size = bytes.count();
    inst.trace(call, || {
        format!("FMUstate={:p}, size={size}", state.as_ptr())
    });
    let snapshot = state.snapshot(inst, call);
    let out = bytes.slice(inst, call, "serializedState[]");
    let (snapshot, out) = (snapshot?, out?);
    Ok(inst.serialize_fmu_state(snapshot, out))
}

/// `fmi2DeSerializeFMUstate`: a new state, or `*state` overwritten when it is a live state of
/// this model; nothing changes when the bytes are refused.
pub fn deserialize_fmu_state<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    bytes: CArray<u8>,
    state: StateSlot<M>,
) -> Outcome {
    let size = bytes.count();
    inst.trace(call, || {
        format!("size={size}, FMUstate*={:p}", state.as_ptr())
    });
    let bytes = bytes.slice(inst, call, "serializedState[]")?;
    let slot = state.open(inst, call)?;
    slot.store(inst.deserialize_fmu_state(bytes)?);
    Ok(Status::Ok)
}

/// A mode change without arguments: `fmi2EnterEventMode`, `fmi2EnterContinuousTimeMode`.
pub fn mode<M: Model>(inst: &mut Instance<M>, call: Call) -> Status {
    inst.trace(call, String::new);
    match call {
        Call::EnterEventMode => inst.enter_event_mode(),
        _ => inst.enter_continuous_time_mode(),
    }
}

/// `fmi2SetTime`.
pub fn set_time<M: Model>(inst: &mut Instance<M>, call: Call, time: f64) -> Status {
    inst.trace(call, || format!("time={time}"));
    inst.set_time(time)
}

/// `fmi2SetContinuousStates`.
pub fn set_continuous_states<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    x: CArray<f64>,
) -> Outcome {
    let nx = x.count();
    inst.trace(call, || format!("nx={nx}"));
    let x = x.slice(inst, call, "x[]")?;
    Ok(inst.set_continuous_states(x))
}

/// `fmi2GetDerivatives`, `fmi2GetEventIndicators`, `fmi2GetContinuousStates`,
/// `fmi2GetNominalsOfContinuousStates`: a vector of `n` values written to `out`.
pub fn vector<M: Model>(inst: &mut Instance<M>, call: Call, out: CArrayMut<f64>) -> Outcome {
    let n = out.count();
    inst.trace(call, || format!("n={n}"));
    let what = match call {
        Call::GetContinuousStateDerivatives => "derivatives[]",
        Call::GetEventIndicators => "eventIndicators[]",
        Call::GetContinuousStates => "x[]",
        _ => "x_nominal[]",
    };
    let out = out.slice(inst, call, what)?;
    Ok(match call {
        Call::GetContinuousStateDerivatives => inst.get_derivatives(out),
        Call::GetEventIndicators => inst.get_event_indicators(out),
        Call::GetContinuousStates => inst.get_continuous_states(out),
        _ => inst.get_nominals_of_continuous_states(out),
    })
}

/// `fmi2CompletedIntegratorStep`, `fmi3CompletedIntegratorStep`: `B` is the standard's C boolean.
pub fn completed_integrator_step<M: Model, B: From<bool>>(
    inst: &mut Instance<M>,
    call: Call,
    enter_event_mode: Out<B>,
    terminate: Out<B>,
) -> Outcome {
    inst.trace(call, String::new);
    if !(enter_event_mode.is_writable() && terminate.is_writable()) {
        return Err(inst.error(
            call,
            "argument enterEventMode or terminateSimulation is NULL or misaligned",
        ));
    }
    let (event, stop) = inst.completed_integrator_step()?;
    enter_event_mode.write(B::from(event));
    terminate.write(B::from(stop));
    Ok(Status::Ok)
}
