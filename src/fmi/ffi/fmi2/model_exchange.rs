//! The adapters of FMI 2.0's own Model Exchange functions (FMI 2.0, chapter 3), as
//! [`calls`](super::calls) has them for the others. Safe code.

#![forbid(unsafe_code)]

use super::EventInfo;
use crate::fmi::ffi::Outcome;
use crate::fmi::ffi::args::Out;
use crate::fmi::instance::Instance;
use crate::fmi::logging::Status;
use crate::fmi::model::Model;
use crate::fmi::state_machine::Call;

/// `fmi2NewDiscreteStates`.
pub fn new_discrete_states<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    info: Out<EventInfo>,
) -> Outcome {
    inst.trace(call, || format!("fmi2EventInfo*={:p}", info.as_ptr()));
    if !info.is_writable() {
        return Err(inst.error(call, "argument fmi2EventInfo* is NULL or misaligned"));
    }
    let event = inst.new_discrete_states()?;
    info.write(EventInfo {
        new_discrete_states_needed: event.new_discrete_states_needed.into(),
        terminate_simulation: event.terminate_simulation.into(),
        nominals_of_continuous_states_changed: event.nominals_of_continuous_states_changed.into(),
        values_of_continuous_states_changed: event.values_of_continuous_states_changed.into(),
        next_event_time_defined: event.next_event_time.is_some().into(),
        next_event_time: event.next_event_time.unwrap_or(0.0),
    });
    Ok(Status::Ok)
}
