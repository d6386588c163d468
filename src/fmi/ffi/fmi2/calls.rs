//! The adapters of the FMI 2.0 functions, called by the layer's generic functions
//! ([`api`](super::api)) with their C arguments converted: those of FMI 2.0's own functions here
//! (and of its Model Exchange functions in [`model_exchange`](super::model_exchange)), those
//! both standards share re-exported from [`adapters`](crate::fmi::ffi::adapters). Safe code.

#![forbid(unsafe_code)]

use std::ffi::c_int;
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::Boolean;
use crate::fmi::description::ValueRef;
use crate::fmi::ffi::args::{CArray, CText, Out, Unread};
use crate::fmi::ffi::handle::new_component;
use crate::fmi::ffi::logger::MasterLogger;
use crate::fmi::ffi::{Component, Outcome};
use crate::fmi::instance::Instance;
use crate::fmi::logging::{Sink, Status};
use crate::fmi::model::Model;
use crate::fmi::state_machine::{Call, Interface, Standard};

pub use super::model_exchange::new_discrete_states;
pub use crate::fmi::ffi::adapters::{
    completed_integrator_step, deserialize_fmu_state, free_fmu_state, get, get_boolean,
    get_fmu_state, get_output_derivatives, mode, serialize_fmu_state, serialized_fmu_state_size,
    set, set_boolean, set_continuous_states, set_debug_logging, set_fmu_state, set_time, simple,
    string_access, vector,
};

/// `fmi2ModelExchange` and `fmi2CoSimulation` of `fmi2Type`.
const MODEL_EXCHANGE: c_int = 0;
const CO_SIMULATION: c_int = 1;

/// `fmi2Instantiate`: NULL when the callbacks, the strings or the instance are refused (logged
/// through the master's logger when there is one).
pub fn instantiate<M: Model>(
    name: CText,
    kind: c_int,
    guid: CText,
    logger: Option<MasterLogger>,
    logging_on: Boolean,
) -> Component {
    let Some(logger) = logger else {
        return std::ptr::null_mut();
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        let name_text = name.get();
        let guid_text = guid.get();
        let sink = logger.for_instance(name_text.unwrap_or("?"));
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
        match Instance::<M>::instantiate(
            Standard::Fmi2,
            name,
            guid,
            interface,
            logging_on != 0,
            sink,
        ) {
            Ok(instance) => new_component(instance),
            Err((sink, why)) => fail(&*sink, &why),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2SetupExperiment`.
pub fn setup_experiment<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    start: f64,
    stop_defined: Boolean,
    stop: f64,
) -> Status {
    inst.trace(call, || {
        format!("startTime={start}, stopTime={stop}, defined={stop_defined}")
    });
    inst.setup_experiment(start, (stop_defined != 0).then_some(stop))
}

/// `fmi2SetRealInputDerivatives`.
pub fn set_input_derivatives<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    vr: CArray<ValueRef>,
    order: CArray<c_int>,
    values: CArray<f64>,
) -> Outcome {
    let vrs = vr.slice(inst, call, "vr[]");
    let orders = order.slice(inst, call, "order[]");
    let values = values.slice(inst, call, "value[]");
    let (vrs, orders, values) = (vrs?, orders?, values?);
    Ok(inst.set_real_input_derivatives(vrs, orders, values))
}

/// `fmi2DoStep`.
pub fn do_step<M: Model>(inst: &mut Instance<M>, call: Call, t: f64, h: f64) -> Status {
    inst.trace(call, || {
        format!("currentCommunicationPoint={t}, communicationStepSize={h}")
    });
    inst.do_step(t, h)
}

/// `fmi2GetDirectionalDerivative`: declared false in the XML, refused.
pub fn unsupported<M: Model>(inst: &mut Instance<M>, call: Call) -> Status {
    let why = match call {
        Call::GetDirectionalDerivative => "not provided (providesDirectionalDerivative = false)",
        _ => "not provided by this FMU",
    };
    inst.unsupported(call, why)
}

/// `fmi2GetRealStatus`.
pub fn real_status<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    kind: c_int,
    value: Out<f64>,
) -> Outcome {
    let read = |inst: &Instance<M>, call| inst.status_real(call, kind);
    status_as(inst, call, value, read)
}

/// `fmi2GetBooleanStatus`.
pub fn boolean_status<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    kind: c_int,
    value: Out<Boolean>,
) -> Outcome {
    let read = |inst: &Instance<M>, call| inst.status_boolean(call, kind).map(Boolean::from);
    status_as(inst, call, value, read)
}

/// A status call with a value: `read` of the instance written to `*value`.
fn status_as<M: Model, C>(
    inst: &mut Instance<M>,
    call: Call,
    value: Out<C>,
    read: impl FnOnce(&Instance<M>, Call) -> Result<C, Status>,
) -> Outcome {
    if !value.is_writable() {
        return Err(inst.error(call, "argument value is NULL"));
    }
    value.write(read(inst, call)?);
    Ok(Status::Ok)
}

/// `fmi2GetStatus`, `fmi2GetIntegerStatus`, `fmi2GetStringStatus`.
pub fn other_status<M: Model>(
    inst: &mut Instance<M>,
    call: Call,
    kind: c_int,
    value: Unread,
) -> Outcome {
    if value.is_null() {
        return Err(inst.error(call, "argument value is NULL"));
    }
    Ok(inst.status_none(call, kind))
}
