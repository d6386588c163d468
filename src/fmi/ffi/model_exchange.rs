//! The adapters of the Model Exchange functions (FMI 2.0, chapter 3), as [`calls`](super::calls)
//! has them for the functions both interfaces share and for co-simulation's.

use std::ffi::c_int;

use super::boundary::{slice, slice_mut, with};
use super::{Boolean, Component, EventInfo, Outcome};
use crate::fmi::instance::Instance;
use crate::fmi::logging::Status;
use crate::fmi::model::Model;
use crate::fmi::state_machine::Call;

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

/// `fmi2NewDiscreteStates`.
///
/// # Safety
/// `c` as [`mode`]; `info` NULL or writable.
pub unsafe fn new_discrete_states<M: Model>(c: Component, info: *mut EventInfo) -> c_int {
    let call = Call::UpdateDiscreteStates;
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, || format!("fmi2EventInfo*={info:p}"));
        if info.is_null() || !info.is_aligned() {
            return Err(inst.error(call, "argument fmi2EventInfo* is NULL or misaligned"));
        }
        let event = inst.new_discrete_states()?;
        let out = EventInfo {
            new_discrete_states_needed: event.new_discrete_states_needed.into(),
            terminate_simulation: event.terminate_simulation.into(),
            nominals_of_continuous_states_changed: event
                .nominals_of_continuous_states_changed
                .into(),
            values_of_continuous_states_changed: event.values_of_continuous_states_changed.into(),
            next_event_time_defined: event.next_event_time.is_some().into(),
            next_event_time: event.next_event_time.unwrap_or(0.0),
        };
        // SAFETY: checked non-null and aligned; writable by the contract.
        unsafe { info.write(out) };
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M, _>(c, call, body) }
}

/// `fmi2CompletedIntegratorStep`.
///
/// # Safety
/// `c` as [`mode`]; `enter_event_mode` and `terminate` NULL or writable.
pub unsafe fn completed_integrator_step<M: Model>(
    c: Component,
    enter_event_mode: *mut Boolean,
    terminate: *mut Boolean,
) -> c_int {
    let call = Call::CompletedIntegratorStep;
    let body = |inst: &mut Instance<M>| -> Outcome {
        inst.trace(call, String::new);
        let ok = |p: *mut Boolean| !p.is_null() && p.is_aligned();
        if !(ok(enter_event_mode) && ok(terminate)) {
            return Err(inst.error(
                call,
                "argument enterEventMode or terminateSimulation is NULL or misaligned",
            ));
        }
        let (event, stop) = inst.completed_integrator_step()?;
        // SAFETY: checked non-null and aligned; writable by the contract.
        unsafe { enter_event_mode.write(event.into()) };
        // SAFETY: checked non-null and aligned; writable by the contract.
        unsafe { terminate.write(stop.into()) };
        Ok(Status::Ok)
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
