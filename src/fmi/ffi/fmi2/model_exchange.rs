//! The adapters of FMI 2.0's own Model Exchange functions (FMI 2.0, chapter 3), as
//! [`calls`](super::calls) has them for the others.

use std::ffi::c_int;

use super::{Boolean, EventInfo};
use crate::fmi::ffi::boundary::with;
use crate::fmi::ffi::{Component, Outcome};
use crate::fmi::instance::Instance;
use crate::fmi::logging::Status;
use crate::fmi::model::Model;
use crate::fmi::state_machine::Call;

/// `fmi2NewDiscreteStates`.
///
/// # Safety
/// `c` as [`mode`](crate::fmi::ffi::adapters::mode); `info` NULL or writable.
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
/// `c` as [`mode`](crate::fmi::ffi::adapters::mode); `enter_event_mode` and `terminate` NULL or writable.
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
