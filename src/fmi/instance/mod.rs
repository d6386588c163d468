//! The generic FMU instance of both standards, FMI 2.0 and 3.0, Co-Simulation and Model Exchange:
//! owns a model, the state machine, the argument and value checks, and the status logging. Safe Rust; the C boundary is in `ffi`.
//!
//! Every entry point (one public method per FMI function) runs its body through one gate,
//! `Instance::entry`: the state machine's check of the call ([`Call::allowed_in_standard`]), then the body.
//! Inside, a refusal is `Err(status)` whose message is already logged, so `?` carries it out; the
//! entry returns its status (or its value) to the FFI layer. The entry points of the lifecycle,
//! the step and the status calls are here, those of the values and derivatives in `values.rs`,
//! those of the FMU states in `fmu_states.rs`.
//!
//! Behaviour after an error, in one rule: a call that is refused (wrong state, bad argument,
//! bad value) returns `Error`, logs why and changes nothing, so the instance stays in its state.
//! An `fmi2ExitInitializationMode` refused for inconsistent parameters stays in initialization
//! mode. A step that fails (a non-finite state) puts the instance in the `error` state, where only
//! the getters, `fmi2Reset`, `fmi2FreeInstance` and the FMU-state calls are allowed.
//!
//! FMU states: `fmi2GetFMUstate` takes a [`Snapshot`](crate::fmi::fmu_state::Snapshot) (a copy of the model, the state, the times
//! and the dirty flag) and `fmi2SetFMUstate` restores it, so that the instance continues bit for
//! bit as it did from there; `fmu_state` serializes snapshots.

use std::borrow::Borrow;
use std::fmt::Display;

use crate::fmi::description::{ValueRef, VarType, Variable};
use crate::fmi::logging::{Category, Filter, Sink, Status};
use crate::fmi::model::{Interfaces, Model, Report};
use crate::fmi::state_machine::{Call, Interface, Standard, State};

mod fmu_states;
mod model_exchange;
#[cfg(test)]
mod model_exchange_tests;
#[cfg(test)]
mod tests;
mod values;

pub use model_exchange::EventInfo;
pub use values::Scalar;

/// Orders of input derivatives a model accepts (`fmi2SetRealInputDerivatives`).
pub const MAX_INPUT_DERIVATIVE_ORDER: i32 = 3;

/// A `doStep` whose communication point is off the end of the previous step by more than this
/// (relative to max(1, |t|)) is refused.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// FMI 2.0 `fmi2StatusKind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

impl StatusKind {
    pub fn from_raw(kind: i32) -> Option<Self> {
        match kind {
            0 => Some(StatusKind::DoStepStatus),
            1 => Some(StatusKind::PendingStatus),
            2 => Some(StatusKind::LastSuccessfulTime),
            3 => Some(StatusKind::Terminated),
            _ => None,
        }
    }
}

pub struct Instance<M: Model> {
    name: String,
    sink: Box<dyn Sink>,
    filter: Filter,
    standard: Standard,
    interface: Interface,
    state: State,
    model: M,
    time: f64,
    /// Model Exchange: the last time the master accepted (the end of initialization, an event,
    /// a completed integrator step); `fmi2SetTime` may not go back before it.
    accepted_time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    /// Values were set or time advanced since the model last computed its outputs.
    dirty: bool,
    /// Room for the event indicators, made once, where an FMI 3.0 read of one of them is
    /// computed (`numberOfEventIndicators` values).
    indicators: Vec<f64>,
}

/// Forwards a model's warnings to the logger and remembers that there were some.
struct Reporter<'a> {
    sink: &'a dyn Sink,
    filter: Filter,
    standard: Standard,
    call: Call,
    warned: bool,
}

impl Report for Reporter<'_> {
    fn warning(&mut self, message: &str) {
        self.warned = true;
        if self.filter.enabled(Category::StatusWarning) {
            let text = format!("{}: {message}", self.call.name_in(self.standard));
            self.sink
                .log(Status::Warning, Category::StatusWarning.name(), &text);
        }
    }
}

/// The status a C function returns for what an entry point's body achieved: the refusal's
/// status, else `Ok` (or the `Warning` a body that can warn returns).
pub trait ToStatus {
    fn to_status(self) -> Status;
}

impl ToStatus for Status {
    fn to_status(self) -> Status {
        self
    }
}

impl ToStatus for Result<(), Status> {
    fn to_status(self) -> Status {
        self.err().unwrap_or(Status::Ok)
    }
}

impl ToStatus for Result<Status, Status> {
    fn to_status(self) -> Status {
        self.unwrap_or_else(|refused| refused)
    }
}

impl<M: Model> Instance<M> {
    /// `fmi2Instantiate`, or `fmi3InstantiateCoSimulation`/`fmi3InstantiateModelExchange` with
    /// `token` the instantiation token, after the FFI layer has checked the pointers.
    pub fn instantiate(
        standard: Standard,
        name: &str,
        token: &str,
        interface: Interface,
        logging_on: bool,
        sink: Box<dyn Sink>,
    ) -> Result<Self, (Box<dyn Sink>, String)> {
        // The model's `type Interfaces` is the one its description declares (checked when the
        // FMU's crate instantiates this function, i.e. at compile time).
        const {
            assert!(
                <M::Interfaces as Interfaces<M>>::MODEL_EXCHANGE == M::INFO.model_exchange
                    && <M::Interfaces as Interfaces<M>>::CONTINUOUS_STATES
                        != M::INFO.states.is_empty(),
                "the model's `type Interfaces` is not the generated `Interfaces` of its description"
            )
        };
        let info = M::INFO;
        let function = match (standard, interface) {
            (Standard::Fmi2, _) => "fmi2Instantiate",
            (Standard::Fmi3, Interface::CoSimulation) => "fmi3InstantiateCoSimulation",
            (Standard::Fmi3, Interface::ModelExchange) => "fmi3InstantiateModelExchange",
        };
        let refuse = |sink, why: String| Err((sink, format!("{function}: {why}")));
        if name.is_empty() {
            return refuse(sink, "the instance name is empty".into());
        }
        if interface == Interface::ModelExchange && !info.model_exchange {
            return refuse(
                sink,
                format!(
                    "{} is a co-simulation FMU; model exchange is not supported",
                    info.model_identifier
                ),
            );
        }
        let (what, expected) = match standard {
            Standard::Fmi2 => ("GUID", info.guid),
            Standard::Fmi3 => ("instantiationToken", info.instantiation_token),
        };
        if token != expected {
            return refuse(
                sink,
                format!(
                    "{what} \"{token}\" does not match this binary's \"{expected}\": the modelDescription.xml is not the one {} was built from",
                    info.model_identifier
                ),
            );
        }
        Ok(Instance {
            name: name.to_owned(),
            sink,
            filter: Filter::new(logging_on),
            standard,
            interface,
            state: State::Instantiated,
            model: M::new(M::Variables::default()),
            time: 0.0,
            accepted_time: 0.0,
            start_time: 0.0,
            stop_time: None,
            dirty: true,
            indicators: vec![0.0; M::INFO.event_indicators],
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn state(&self) -> State {
        self.state
    }

    pub fn interface(&self) -> Interface {
        self.interface
    }

    pub fn standard(&self) -> Standard {
        self.standard
    }

    pub fn model(&self) -> &M {
        &self.model
    }

    /// The single place where messages are filtered and sent.
    pub fn log(&self, status: Status, message: &str) {
        if let Some(category) = Category::of_status(status)
            && self.filter.enabled(category)
        {
            self.sink.log(status, category.name(), message);
        }
    }

    /// Log `call: message` as an error and return `Error`.
    pub fn error(&self, call: Call, message: impl Display) -> Status {
        self.log(
            Status::Error,
            &format!("{}: {message}", call.name_in(self.standard)),
        );
        Status::Error
    }

    /// Trace a call (category logFmiCalls); the arguments are formatted only when it is on.
    pub fn trace(&self, call: Call, args: impl FnOnce() -> String) {
        if self.filter.enabled(Category::FmiCalls) {
            let text = format!("{}({})", call.name_in(self.standard), args());
            self.sink.log(Status::Ok, Category::FmiCalls.name(), &text);
        }
    }

    /// The gate every entry point goes through (the Reference FMUs' `BEGIN_FUNCTION` with its
    /// state masks): the state machine's check of `call` (a function of the other interface, or
    /// a call in the wrong state, is logged and refused), then `body`. `inst` is `&self` or `&mut self`, as the entry needs. A refusal is
    /// `Err(status)` whose message is already logged, so that `?` carries it out of the body.
    fn entry<I: Borrow<Self>, T>(
        inst: I,
        call: Call,
        body: impl FnOnce(I) -> Result<T, Status>,
    ) -> Result<T, Status> {
        let this = inst.borrow();
        let (state, interface, standard) = (this.state, this.interface, this.standard);
        if let Some(only) = call.interface_in(standard)
            && only != interface
        {
            let why = format!(
                "a {} function; this instance was instantiated for {}",
                only.name(),
                interface.name()
            );
            return Err(inst.borrow().error(call, why));
        }
        if !call.allowed_in_standard(standard, state) {
            let why = format!("not allowed in state \"{}\"", state.name_in(standard));
            return Err(inst.borrow().error(call, why));
        }
        body(inst)
    }

    /// Called by the FFI layer when a model panicked: nothing of the instance can be trusted.
    pub fn set_fatal(&mut self) {
        self.state = State::Fatal;
    }

    /// The variable of a value reference, of type `ty`. An FMI 3.0 instance also knows the
    /// variables only its description has (`time`, the event indicators').
    fn known(&self, call: Call, vr: ValueRef, ty: VarType) -> Result<&'static Variable, Status> {
        let found = M::INFO.variable(vr).or_else(|| match self.standard {
            Standard::Fmi3 => M::INFO.fmi3_variable(vr),
            Standard::Fmi2 => None,
        });
        let type_name = |ty: VarType| match (self.standard, ty) {
            (Standard::Fmi3, VarType::Real) => "Float64",
            (Standard::Fmi3, VarType::Integer) => "Int32",
            _ => ty.name(),
        };
        match found {
            None => Err(self.error(call, format_args!("unknown value reference {vr}"))),
            Some(v) if v.ty != ty => Err(self.error(
                call,
                format_args!(
                    "variable \"{}\" (value reference {vr}) is {}, not {}",
                    v.name,
                    type_name(v.ty),
                    type_name(ty)
                ),
            )),
            Some(v) => Ok(v),
        }
    }

    /// The value of a variable only the FMI 3.0 description has: the time, or an event
    /// indicator.
    fn fmi3_value(&mut self, v: &Variable) -> f64 {
        match M::INFO.fmi3_event_indicator(v.vr) {
            None => self.time,
            Some(k) => {
                let z = &mut self.indicators;
                M::Interfaces::event_indicators(&self.model, self.time, z);
                z[k]
            }
        }
    }

    fn refresh(&mut self) {
        if self.dirty {
            if self.interface == Interface::CoSimulation {
                self.model.communication_point(self.time);
            }
            self.model.update(self.time);
            self.dirty = false;
        }
    }

    /// Lets the model compute with a reporter that forwards its warnings: `Warning` if it
    /// warned, else `Ok`; the model's `Err` as it is.
    fn computing<R>(
        &mut self,
        call: Call,
        f: impl FnOnce(&mut M, &mut dyn Report) -> Result<R, String>,
    ) -> (Result<R, String>, Status) {
        let mut reporter = Reporter {
            sink: &*self.sink,
            filter: self.filter,
            standard: self.standard,
            call,
            warned: false,
        };
        let result = f(&mut self.model, &mut reporter);
        let status = if reporter.warned {
            Status::Warning
        } else {
            Status::Ok
        };
        (result, status)
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let call = Call::SetDebugLogging;
        Self::entry(self, call, |inst| {
            let set = inst.filter.set(on, categories);
            set.map_err(|why| inst.error(call, why))
        })
        .to_status()
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Status {
        let call = Call::SetupExperiment;
        Self::entry(self, call, |inst| inst.set_experiment(call, start, stop)).to_status()
    }

    /// The start and stop times of `fmi2SetupExperiment` (and of `fmi3EnterInitializationMode`),
    /// checked before any is stored.
    fn set_experiment(&mut self, call: Call, start: f64, stop: Option<f64>) -> Result<(), Status> {
        if !start.is_finite() {
            return Err(self.error(call, format_args!("startTime {start} is not finite")));
        }
        if let Some(stop) = stop
            && !(stop.is_finite() && stop >= start)
        {
            return Err(self.error(
                call,
                format_args!("stopTime {stop} is not a finite time >= startTime {start}"),
            ));
        }
        self.start_time = start;
        self.stop_time = stop;
        self.time = start;
        self.accepted_time = start;
        self.dirty = true;
        Ok(())
    }

    /// `fmi3EnterInitializationMode`: FMI 3.0 passes the experiment here; refused times leave
    /// the instance in `instantiated`.
    pub fn enter_initialization_mode_with(&mut self, start: f64, stop: Option<f64>) -> Status {
        let call = Call::EnterInitializationMode;
        Self::entry(self, call, |inst| {
            inst.set_experiment(call, start, stop)?;
            inst.state = State::InitializationMode;
            Ok(())
        })
        .to_status()
    }

    /// An entry point whose whole work is to move the state machine to `to`.
    fn transition(&mut self, call: Call, to: State) -> Status {
        Self::entry(self, call, |inst| {
            inst.state = to;
            Ok(())
        })
        .to_status()
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        self.transition(Call::EnterInitializationMode, State::InitializationMode)
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        let call = Call::ExitInitializationMode;
        Self::entry(self, call, |inst| {
            let start_time = inst.start_time;
            if inst.interface == Interface::ModelExchange {
                let refused = M::Interfaces::check_model_exchange(&inst.model);
                refused.map_err(|why| inst.error(call, why))?;
            }
            let (result, status) =
                inst.computing(call, |model, report| model.initialize(start_time, report));
            inst.time = inst.start_time;
            inst.accepted_time = inst.start_time;
            inst.dirty = true;
            // The model refuses inconsistent parameters before it changes anything: stay in
            // initialization mode, so that the master can correct them and call again.
            result.map_err(|why| inst.error(call, why))?;
            inst.state = match inst.interface {
                Interface::CoSimulation => State::StepMode,
                Interface::ModelExchange => State::EventMode,
            };
            Ok(status)
        })
        .to_status()
    }

    pub fn terminate(&mut self) -> Status {
        self.transition(Call::Terminate, State::Terminated)
    }

    /// `fmi2Reset`: back to `instantiated` with every start value, as after `fmi2Instantiate`.
    pub fn reset(&mut self) -> Status {
        Self::entry(self, Call::Reset, |inst| {
            inst.model = M::new(M::Variables::default());
            inst.state = State::Instantiated;
            inst.time = 0.0;
            inst.accepted_time = 0.0;
            inst.start_time = 0.0;
            inst.stop_time = None;
            inst.dirty = true;
            Ok(())
        })
        .to_status()
    }

    /// `fmi2DoStep`: checks the communication point, the step and the stop time, then lets the
    /// model advance. A failed step leaves the instance in the `error` state.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        let call = Call::DoStep;
        Self::entry(self, call, |inst| {
            inst.check_step(call, t, h)?;
            let (result, status) =
                inst.computing(call, |model, report| model.do_step(t, h, report));
            inst.dirty = true;
            match result {
                Ok(()) => {
                    inst.time = t + h;
                    Ok(status)
                }
                Err(why) => {
                    inst.state = State::Error;
                    Err(inst.error(call, format_args!("step [{t}, {}] failed: {why}", t + h)))
                }
            }
        })
        .to_status()
    }

    /// The checks of `fmi2DoStep`'s arguments and of the model's `check_step`.
    fn check_step(&self, call: Call, t: f64, h: f64) -> Result<(), Status> {
        if !t.is_finite() {
            return Err(self.error(
                call,
                format_args!("currentCommunicationPoint {t} is not finite"),
            ));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(self.error(
                call,
                format_args!("communicationStepSize {h} must be finite and > 0"),
            ));
        }
        let tolerance = TIME_TOLERANCE * self.time.abs().max(1.0);
        if (t - self.time).abs() > tolerance {
            return Err(self.error(
                call,
                format_args!(
                    "currentCommunicationPoint {t} does not continue the previous step, which ended at {}",
                    self.time
                ),
            ));
        }
        if let Some(stop) = self.stop_time
            && t + h > stop + TIME_TOLERANCE * stop.abs().max(1.0)
        {
            return Err(self.error(
                call,
                format_args!("the step [{t}, {}] goes past stopTime {stop}", t + h),
            ));
        }
        self.model
            .check_step(h)
            .map_err(|why| self.error(call, why))
    }

    /// Everything a model does not provide: state check, then a logged refusal.
    pub fn unsupported(&self, call: Call, why: &str) -> Status {
        Self::entry(self, call, |inst| Err::<(), _>(inst.error(call, why))).to_status()
    }

    /// `fmi2Get*Status`. The FMU is never asynchronous, so there is no pending status.
    pub fn status_real(&self, call: Call, kind: i32) -> Result<f64, Status> {
        Self::entry(self, call, |inst| match StatusKind::from_raw(kind) {
            Some(StatusKind::LastSuccessfulTime) => Ok(inst.time),
            other => Err(inst.status_refused(call, kind, other)),
        })
    }

    pub fn status_boolean(&self, call: Call, kind: i32) -> Result<bool, Status> {
        Self::entry(self, call, |inst| match StatusKind::from_raw(kind) {
            Some(StatusKind::Terminated) => Ok(false),
            other => Err(inst.status_refused(call, kind, other)),
        })
    }

    /// `fmi2GetStatus`, `fmi2GetIntegerStatus`, `fmi2GetStringStatus`: nothing to report.
    pub fn status_none(&self, call: Call, kind: i32) -> Status {
        Self::entry(self, call, |inst| {
            Err::<(), _>(inst.status_refused(call, kind, StatusKind::from_raw(kind)))
        })
        .to_status()
    }

    fn status_refused(&self, call: Call, kind: i32, parsed: Option<StatusKind>) -> Status {
        match parsed {
            None => self.error(call, format_args!("{kind} is not an fmi2StatusKind")),
            Some(k) => {
                let text = format!(
                    "{}: status kind {k:?} is not available from this call (this FMU never returns fmi2Pending)",
                    call.name_in(self.standard)
                );
                self.log(Status::Discard, &text);
                Status::Discard
            }
        }
    }

    /// The current communication time.
    pub fn time(&self) -> f64 {
        self.time
    }
}
