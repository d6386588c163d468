//! The adapters of the FMI 3.0 functions, as [`fmi2::calls`](crate::fmi::ffi::fmi2::calls) has
//! them for FMI 2.0, called by the layer's generic functions ([`api`](super::api)) with their C
//! arguments converted. The same [`Instance`] serves both standards: an FMI 3.0 instance differs
//! in the names of its messages, its table of allowed calls, its instantiation token and the
//! variables only its description has (`time`, the event indicators'). Where FMI 3.0 passes what
//! FMI 2.0 passes, the shared adapter is called (an `fmi3Boolean` is a C `bool`, one byte, read as
//! `u8`, so that no byte a master passes is an invalid Rust value). Safe code.
//!
//! Arrays: FMI 3.0 passes `nValues` beside `nValueReferences`; the models have scalar variables
//! only, so the two must be equal.

#![forbid(unsafe_code)]

use std::ffi::c_int;
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::Boolean3;
use crate::fmi::description::ValueRef;
use crate::fmi::ffi::adapters;
use crate::fmi::ffi::args::{CArray, CArrayMut, CText, CTexts, Counted, Out, Unread};
use crate::fmi::ffi::handle::new_component;
use crate::fmi::ffi::logger::{CLogger3, NullSink};
use crate::fmi::ffi::{Component, Outcome};
use crate::fmi::instance::Instance;
use crate::fmi::logging::{Sink, Status};
use crate::fmi::model::Model;
use crate::fmi::state_machine::{Call, Interface, Standard};

pub use crate::fmi::ffi::adapters::{
    completed_integrator_step, deserialize_fmu_state, free_fmu_state, get, get_boolean,
    get_fmu_state, mode, serialize_fmu_state, serialized_fmu_state_size, set, set_boolean,
    set_continuous_states, set_fmu_state, set_time, simple, vector,
};

/// `fmi3InstantiateCoSimulation` and `fmi3InstantiateModelExchange`: NULL when the strings or the
/// instance are refused (logged through `logMessage` when there is one; FMI 3.0 allows NULL).
pub fn instantiate<M: Model>(
    interface: Interface,
    name: CText,
    token: CText,
    logging_on: Boolean3,
    logger: Option<CLogger3>,
) -> Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let name_text = name.get();
        let token_text = token.get();
        let sink: Box<dyn Sink> = match logger {
            Some(logger) => Box::new(logger),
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
        match Instance::<M>::instantiate(Standard::Fmi3, name, token, interface, on, sink) {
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
pub fn instantiate_scheduled<M: Model>(logger: Option<CLogger3>) -> Component {
    if let Some(sink) = logger {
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
pub fn enter_initialization_mode<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    start: f64,
    stop_defined: Boolean3,
    stop: f64,
) -> Status {
    inst.trace(call, || {
        format!("startTime={start}, stopTimeDefined={stop_defined}, stopTime={stop}")
    });
    inst.enter_initialization_mode_with(start, (stop_defined != 0).then_some(stop))
}

/// Refuses a call whose `nValues` is not `nValueReferences`.
fn same_count<M: Model>(inst: &Instance<M>, call: Call, n_vr: usize, n: usize) -> Outcome {
    if n == n_vr {
        return Ok(Status::Ok);
    }
    Err(inst.error(
        call,
        format_args!(
            "nValues = {n}, but nValueReferences = {n_vr} (the variables are scalars: one value each)"
        ),
    ))
}

/// `fmi3GetFloat64`, `fmi3GetInt32`, `fmi3GetBoolean` and their `Set`: `access` (the shared
/// [`get`], [`get_boolean`], [`set`], [`set_boolean`]) of `vr[]` and `values`, when `values` has
/// one value per reference.
pub fn counted<M: Model, A: Counted>(
    inst: &mut Instance<M>,
    call: Call,
    access: impl FnOnce(&mut Instance<M>, Call, CArray<ValueRef>, A) -> Outcome,
    vr: CArray<ValueRef>,
    values: A,
) -> Outcome {
    same_count(inst, call, vr.count(), values.count())?;
    access(inst, call, vr, values)
}

/// `fmi3GetString`, `fmi3SetString`: the models have no String variables.
pub fn string_access<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    vr: CArray<ValueRef>,
    values: Unread,
    n: usize,
) -> Outcome {
    same_count(inst, call, vr.count(), n)?;
    adapters::string_access(inst, call, vr, values)
}

/// A function for what these FMUs do not have: the state check, then a logged `Error`.
pub fn unsupported<M: Model>(inst: &mut Instance<M>, call: Call, why: &'static str) -> Status {
    inst.unsupported(call, why)
}

/// `fmi3DoStep`: the step, then its outputs: no event, no termination, no early return (`flags`:
/// `eventHandlingNeeded`, `terminateSimulation`, `earlyReturn`), and the time the instance
/// reached as `lastSuccessfulTime`.
pub fn do_step<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    t: f64,
    h: f64,
    flags: [Out<Boolean3>; 3],
    last_successful_time: Out<f64>,
) -> Outcome {
    inst.trace(call, || {
        format!("currentCommunicationPoint={t}, communicationStepSize={h}")
    });
    if !(flags.iter().all(Out::is_writable) && last_successful_time.is_writable()) {
        return Err(inst.error(
            call,
            "argument eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is NULL or misaligned",
        ));
    }
    let status = inst.do_step(t, h);
    for flag in flags {
        flag.write(0);
    }
    last_successful_time.write(inst.time());
    Ok(status)
}

/// `fmi3GetOutputDerivatives`.
pub fn get_output_derivatives<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    vr: CArray<ValueRef>,
    order: CArray<i32>,
    out: CArrayMut<f64>,
) -> Outcome {
    same_count(inst, call, vr.count(), out.count())?;
    adapters::get_output_derivatives(inst, call, vr, order, out)
}

/// `fmi3UpdateDiscreteStates`: `fmi2NewDiscreteStates` with one output per field.
pub fn update_discrete_states<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    flags: [Out<Boolean3>; 5],
    next_time: Out<f64>,
) -> Outcome {
    inst.trace(call, String::new);
    if !(flags.iter().all(Out::is_writable) && next_time.is_writable()) {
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
        p.write(Boolean3::from(v));
    }
    next_time.write(event.next_event_time.unwrap_or(0.0));
    Ok(Status::Ok)
}

/// `fmi3GetNumberOfContinuousStates`, `fmi3GetNumberOfEventIndicators`.
pub fn number_of<M: Model>(inst: &mut Instance<M>, call: Call, out: Out<usize>) -> Outcome {
    inst.trace(call, String::new);
    let n = inst.number_of(call)?;
    if out.write(n) {
        Ok(Status::Ok)
    } else {
        Err(inst.error(call, "the output argument is NULL or misaligned"))
    }
}

/// `fmi3SetDebugLogging`.
pub fn set_debug_logging<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    on: Boolean3,
    categories: CTexts,
) -> Outcome {
    adapters::set_debug_logging(inst, call, c_int::from(on != 0), categories)
}
