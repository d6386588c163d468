//! The generic FMI 2.0 co-simulation instance: owns a model, the state machine, the argument
//! and value checks, and the status logging. Safe Rust; the C boundary is in `ffi`.
//!
//! Behaviour after an error, in one rule: a call that is refused (wrong state, bad argument,
//! bad value) returns `Error`, logs why and changes nothing, so the instance stays in its state.
//! An `fmi2ExitInitializationMode` refused for inconsistent parameters stays in initialization
//! mode. A step that fails (a non-finite state) puts the instance in the `error` state, where only
//! the getters, `fmi2Reset`, `fmi2FreeInstance` and the FMU-state calls are allowed.
//!
//! FMU states: `fmi2GetFMUstate` takes a [`Snapshot`] (a copy of the model, the state, the times
//! and the dirty flag) and `fmi2SetFMUstate` restores it, so that the instance continues bit for
//! bit as it did from there; `fmu_state` serializes snapshots.

use std::fmt::Display;

use crate::fmi::description::{
    Causality, Initial, ValueRef, VarType, Variability, Variable, VariableStore,
};
use crate::fmi::fmu_state::{self, Snapshot};
use crate::fmi::logging::{Category, Filter, Sink, Status};
use crate::fmi::model::{Model, Report, Value};
use crate::fmi::state_machine::{Call, State};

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
    state: State,
    model: M,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    /// Values were set or time advanced since the model last computed its outputs.
    dirty: bool,
}

/// Forwards a model's warnings to the logger and remembers that there were some.
struct Reporter<'a> {
    sink: &'a dyn Sink,
    filter: Filter,
    call: Call,
    warned: bool,
}

impl Report for Reporter<'_> {
    fn warning(&mut self, message: &str) {
        self.warned = true;
        if self.filter.enabled(Category::StatusWarning) {
            let text = format!("{}: {message}", self.call.name());
            self.sink
                .log(Status::Warning, Category::StatusWarning.name(), &text);
        }
    }
}

/// The three value types with typed storage, so get/set are written once.
pub trait Scalar: Copy {
    const TY: VarType;
    fn get(store: &impl VariableStore, vr: ValueRef) -> Option<Self>;
    fn slot(store: &mut impl VariableStore, vr: ValueRef) -> Option<&mut Self>;
    fn value(self) -> Value;
}

impl Scalar for f64 {
    const TY: VarType = VarType::Real;
    fn get(store: &impl VariableStore, vr: ValueRef) -> Option<Self> {
        store.real(vr)
    }
    fn slot(store: &mut impl VariableStore, vr: ValueRef) -> Option<&mut Self> {
        store.real_mut(vr)
    }
    fn value(self) -> Value {
        Value::Real(self)
    }
}

impl Scalar for i32 {
    const TY: VarType = VarType::Integer;
    fn get(store: &impl VariableStore, vr: ValueRef) -> Option<Self> {
        store.integer(vr)
    }
    fn slot(store: &mut impl VariableStore, vr: ValueRef) -> Option<&mut Self> {
        store.integer_mut(vr)
    }
    fn value(self) -> Value {
        Value::Integer(self)
    }
}

impl Scalar for bool {
    const TY: VarType = VarType::Boolean;
    fn get(store: &impl VariableStore, vr: ValueRef) -> Option<Self> {
        store.boolean(vr)
    }
    fn slot(store: &mut impl VariableStore, vr: ValueRef) -> Option<&mut Self> {
        store.boolean_mut(vr)
    }
    fn value(self) -> Value {
        Value::Boolean(self)
    }
}

/// May a variable be set in this state? (FMI 2.0, section 4.2.4 and the table in 2.2.7.)
fn settable(v: &Variable, state: State) -> Result<(), &'static str> {
    match v.causality {
        Causality::Output | Causality::CalculatedParameter | Causality::Independent => {
            return Err("is computed by the model and cannot be set");
        }
        Causality::Local => return Err("is internal and cannot be set"),
        Causality::Parameter | Causality::Input => {}
    }
    if v.variability == Variability::Constant {
        return Err("is a constant");
    }
    match state {
        State::Instantiated => Ok(()),
        State::InitializationMode
            if v.initial == Initial::Exact || v.causality == Causality::Input =>
        {
            Ok(())
        }
        State::InitializationMode => Err("cannot be set in initialization mode"),
        _ if v.causality == Causality::Input => Ok(()),
        _ if v.variability == Variability::Tunable => Ok(()),
        _ => Err("cannot be set after initialization (set it before fmi2ExitInitializationMode)"),
    }
}

/// The checks of a value a variable may hold, beyond its type and whether it may be set now:
/// finite, within the XML's min/max, and the model's own check. `Err` names the variable.
fn check_value<M: Model>(model: &M, v: &Variable, value: Value) -> Result<(), String> {
    if let Value::Real(x) = value
        && !x.is_finite()
    {
        return Err(format!("variable \"{}\": value {x} is not finite", v.name));
    }
    let x = match value {
        Value::Real(x) => x,
        Value::Integer(i) => f64::from(i),
        Value::Boolean(_) => 0.0,
    };
    if v.min.is_some_and(|min| x < min) || v.max.is_some_and(|max| x > max) {
        return Err(format!(
            "variable \"{}\": value {x} is outside [{}, {}]",
            v.name,
            v.min.unwrap_or(f64::NEG_INFINITY),
            v.max.unwrap_or(f64::INFINITY)
        ));
    }
    model
        .check(v.vr, value)
        .map_err(|why| format!("variable \"{}\": {why}", v.name))
}

/// The value of any variable of a store, as a [`Value`].
fn value_of(store: &impl VariableStore, v: &Variable) -> Option<Value> {
    match v.ty {
        VarType::Real => store.real(v.vr).map(Value::Real),
        VarType::Integer => store.integer(v.vr).map(Value::Integer),
        VarType::Boolean => store.boolean(v.vr).map(Value::Boolean),
        VarType::String => None,
    }
}

impl<M: Model> Instance<M> {
    /// `fmi2Instantiate` after the FFI layer has checked the pointers.
    pub fn instantiate(
        name: &str,
        guid: &str,
        co_simulation: bool,
        logging_on: bool,
        sink: Box<dyn Sink>,
    ) -> Result<Self, (Box<dyn Sink>, String)> {
        let info = M::INFO;
        let refuse = |sink, why: String| Err((sink, format!("fmi2Instantiate: {why}")));
        if name.is_empty() {
            return refuse(sink, "the instance name is empty".into());
        }
        if !co_simulation {
            return refuse(
                sink,
                format!(
                    "{} is a co-simulation FMU; model exchange is not supported",
                    info.model_identifier
                ),
            );
        }
        if guid != info.guid {
            return refuse(
                sink,
                format!(
                    "GUID \"{guid}\" does not match this binary's \"{}\": the modelDescription.xml is not the one {} was built from",
                    info.guid, info.model_identifier
                ),
            );
        }
        Ok(Instance {
            name: name.to_owned(),
            sink,
            filter: Filter::new(logging_on),
            state: State::Instantiated,
            model: M::new(M::Variables::default()),
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            dirty: true,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn state(&self) -> State {
        self.state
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
        self.log(Status::Error, &format!("{}: {message}", call.name()));
        Status::Error
    }

    /// Trace a call (category logFmiCalls); the arguments are formatted only when it is on.
    pub fn trace(&self, call: Call, args: impl FnOnce() -> String) {
        if self.filter.enabled(Category::FmiCalls) {
            let text = format!("{}({})", call.name(), args());
            self.sink.log(Status::Ok, Category::FmiCalls.name(), &text);
        }
    }

    /// Checks the state table; logs and refuses a call in the wrong state.
    pub fn allow(&self, call: Call) -> Result<(), Status> {
        if call.allowed_in(self.state) {
            Ok(())
        } else {
            Err(self.error(
                call,
                format_args!("not allowed in state \"{}\"", self.state.name()),
            ))
        }
    }

    /// Called by the FFI layer when a model panicked: nothing of the instance can be trusted.
    pub fn set_fatal(&mut self) {
        self.state = State::Fatal;
    }

    fn known(&self, call: Call, vr: ValueRef, ty: VarType) -> Result<&'static Variable, Status> {
        match M::INFO.variable(vr) {
            None => Err(self.error(call, format_args!("unknown value reference {vr}"))),
            Some(v) if v.ty != ty => Err(self.error(
                call,
                format_args!(
                    "variable \"{}\" (value reference {vr}) is {}, not {}",
                    v.name,
                    v.ty.name(),
                    ty.name()
                ),
            )),
            Some(v) => Ok(v),
        }
    }

    fn refresh(&mut self) {
        if self.dirty {
            self.model.update(self.time);
            self.dirty = false;
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let call = Call::SetDebugLogging;
        if let Err(s) = self.allow(call) {
            return s;
        }
        match self.filter.set(on, categories) {
            Ok(()) => Status::Ok,
            Err(why) => self.error(call, why),
        }
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Status {
        let call = Call::SetupExperiment;
        if let Err(s) = self.allow(call) {
            return s;
        }
        if !start.is_finite() {
            return self.error(call, format_args!("startTime {start} is not finite"));
        }
        if let Some(stop) = stop
            && !(stop.is_finite() && stop >= start)
        {
            return self.error(
                call,
                format_args!("stopTime {stop} is not a finite time >= startTime {start}"),
            );
        }
        self.start_time = start;
        self.stop_time = stop;
        self.time = start;
        self.dirty = true;
        Status::Ok
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.allow(Call::EnterInitializationMode) {
            return s;
        }
        self.state = State::InitializationMode;
        Status::Ok
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        let call = Call::ExitInitializationMode;
        if let Err(s) = self.allow(call) {
            return s;
        }
        let mut reporter = Reporter {
            sink: &*self.sink,
            filter: self.filter,
            call,
            warned: false,
        };
        let result = self.model.initialize(self.start_time, &mut reporter);
        let warned = reporter.warned;
        self.time = self.start_time;
        self.dirty = true;
        match result {
            Ok(()) => {
                self.state = State::StepComplete;
                if warned { Status::Warning } else { Status::Ok }
            }
            // The model refuses inconsistent parameters before it changes anything: stay in
            // initialization mode, so that the master can correct them and call again.
            Err(why) => self.error(call, why),
        }
    }

    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.allow(Call::Terminate) {
            return s;
        }
        self.state = State::Terminated;
        Status::Ok
    }

    /// `fmi2Reset`: back to `instantiated` with every start value, as after `fmi2Instantiate`.
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.allow(Call::Reset) {
            return s;
        }
        self.model = M::new(M::Variables::default());
        self.state = State::Instantiated;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.dirty = true;
        Status::Ok
    }

    /// Reads `vrs` into `put(i, value)`; stops at the first unknown or mistyped reference.
    pub fn get_with<T: Scalar>(
        &mut self,
        call: Call,
        vrs: &[ValueRef],
        mut put: impl FnMut(usize, T),
    ) -> Status {
        if let Err(s) = self.allow(call) {
            return s;
        }
        self.refresh();
        for (i, vr) in vrs.iter().enumerate() {
            match self.known(call, *vr, T::TY) {
                Ok(_) => put(
                    i,
                    T::get(self.model.variables(), *vr).expect("generated table and store agree"),
                ),
                Err(s) => return s,
            }
        }
        Status::Ok
    }

    fn check_set<T: Scalar>(&self, call: Call, vr: ValueRef, value: T) -> Result<(), Status> {
        let v = self.known(call, vr, T::TY)?;
        if let Err(why) = settable(v, self.state) {
            return Err(self.error(
                call,
                format_args!("variable \"{}\" ({}) {why}", v.name, v.kind()),
            ));
        }
        check_value(&self.model, v, value.value()).map_err(|why| self.error(call, why))
    }

    /// Sets `vrs` to `value(i)`: checks every value first and stores them only if all are
    /// acceptable, so a refused call changes nothing.
    pub fn set_with<T: Scalar>(
        &mut self,
        call: Call,
        vrs: &[ValueRef],
        value: impl Fn(usize) -> T,
    ) -> Status {
        if let Err(s) = self.allow(call) {
            return s;
        }
        for (i, vr) in vrs.iter().enumerate() {
            if let Err(s) = self.check_set(call, *vr, value(i)) {
                return s;
            }
        }
        for (i, vr) in vrs.iter().enumerate() {
            *T::slot(self.model.variables_mut(), *vr).expect("generated table and store agree") =
                value(i);
            self.model.value_set(*vr);
        }
        self.dirty |= !vrs.is_empty();
        Status::Ok
    }

    /// The models have no String variables: any value reference is refused.
    pub fn string_access(&mut self, call: Call, vrs: &[ValueRef]) -> Status {
        if let Err(s) = self.allow(call) {
            return s;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => match self.known(call, *vr, VarType::String) {
                Ok(_) => unreachable!("build.rs refuses String variables"),
                Err(s) => s,
            },
        }
    }

    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[ValueRef],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        let call = Call::SetRealInputDerivatives;
        if let Err(s) = self.allow(call) {
            return s;
        }
        if !M::INFO.can_interpolate_inputs {
            return self.error(
                call,
                "this FMU does not interpolate inputs (canInterpolateInputs = false)",
            );
        }
        for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
            let v = match self.known(call, *vr, VarType::Real) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if v.causality != Causality::Input {
                return self.error(
                    call,
                    format_args!("variable \"{}\" ({}) is not an input", v.name, v.kind()),
                );
            }
            if !(1..=MAX_INPUT_DERIVATIVE_ORDER).contains(order) {
                return self.error(
                    call,
                    format_args!(
                        "variable \"{}\": order {order} is not in 1..={MAX_INPUT_DERIVATIVE_ORDER}",
                        v.name
                    ),
                );
            }
            if !value.is_finite() {
                return self.error(
                    call,
                    format_args!("variable \"{}\": derivative {value} is not finite", v.name),
                );
            }
        }
        for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
            self.model.set_input_derivative(*vr, *order, *value);
        }
        Status::Ok
    }

    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[ValueRef],
        orders: &[i32],
        out: &mut [f64],
    ) -> Status {
        let call = Call::GetRealOutputDerivatives;
        if let Err(s) = self.allow(call) {
            return s;
        }
        let max = M::INFO.max_output_derivative_order;
        self.refresh();
        for ((vr, order), slot) in vrs.iter().zip(orders).zip(out.iter_mut()) {
            let v = match self.known(call, *vr, VarType::Real) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if v.causality != Causality::Output {
                return self.error(
                    call,
                    format_args!("variable \"{}\" ({}) is not an output", v.name, v.kind()),
                );
            }
            if !(1..=max).contains(order) {
                return self.error(
                    call,
                    format_args!("variable \"{}\": order {order} is not in 1..={max} (maxOutputDerivativeOrder)", v.name),
                );
            }
            match self.model.output_derivative(*vr, *order) {
                Some(x) => *slot = x,
                None => {
                    return self.error(
                        call,
                        format_args!("variable \"{}\": no derivative of order {order}", v.name),
                    );
                }
            }
        }
        Status::Ok
    }

    /// `fmi2DoStep`: checks the communication point, the step and the stop time, then lets the
    /// model advance. A failed step leaves the instance in the `error` state.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        let call = Call::DoStep;
        if let Err(s) = self.allow(call) {
            return s;
        }
        if !t.is_finite() {
            return self.error(
                call,
                format_args!("currentCommunicationPoint {t} is not finite"),
            );
        }
        if !(h.is_finite() && h > 0.0) {
            return self.error(
                call,
                format_args!("communicationStepSize {h} must be finite and > 0"),
            );
        }
        let tolerance = TIME_TOLERANCE * self.time.abs().max(1.0);
        if (t - self.time).abs() > tolerance {
            return self.error(
                call,
                format_args!(
                    "currentCommunicationPoint {t} does not continue the previous step, which ended at {}",
                    self.time
                ),
            );
        }
        if let Some(stop) = self.stop_time
            && t + h > stop + TIME_TOLERANCE * stop.abs().max(1.0)
        {
            return self.error(
                call,
                format_args!("the step [{t}, {}] goes past stopTime {stop}", t + h),
            );
        }
        if let Err(why) = self.model.check_step(h) {
            return self.error(call, why);
        }
        let mut reporter = Reporter {
            sink: &*self.sink,
            filter: self.filter,
            call,
            warned: false,
        };
        let result = self.model.do_step(t, h, &mut reporter);
        let warned = reporter.warned;
        self.dirty = true;
        match result {
            Ok(()) => {
                self.time = t + h;
                if warned { Status::Warning } else { Status::Ok }
            }
            Err(why) => {
                self.state = State::Error;
                self.error(call, format_args!("step [{t}, {}] failed: {why}", t + h))
            }
        }
    }

    /// `fmi2GetFMUstate`: a copy of everything the instance needs to continue from now.
    pub fn get_fmu_state(&self) -> Result<Snapshot<M>, Status> {
        self.allow(Call::GetFmuState)?;
        Ok(Snapshot {
            model: self.model.clone(),
            state: self.state,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            dirty: self.dirty,
        })
    }

    /// `fmi2SetFMUstate`: continue from `snapshot` (which stays valid).
    pub fn set_fmu_state(&mut self, snapshot: &Snapshot<M>) -> Status {
        if let Err(s) = self.allow(Call::SetFmuState) {
            return s;
        }
        self.model.clone_from(&snapshot.model);
        self.state = snapshot.state;
        self.time = snapshot.time;
        self.start_time = snapshot.start_time;
        self.stop_time = snapshot.stop_time;
        self.dirty = snapshot.dirty;
        Status::Ok
    }

    /// `fmi2FreeFMUstate`: the state check (the FFI layer frees the snapshot when it passes).
    pub fn free_fmu_state(&self) -> Status {
        match self.allow(Call::FreeFmuState) {
            Ok(()) => Status::Ok,
            Err(s) => s,
        }
    }

    /// `fmi2SerializedFMUstateSize`.
    pub fn serialized_fmu_state_size(&self, snapshot: &Snapshot<M>) -> Result<usize, Status> {
        self.allow(Call::SerializedFmuStateSize)?;
        Ok(fmu_state::encode(snapshot).len())
    }

    /// `fmi2SerializeFMUstate`: writes the serialized state at the start of `out`, which must be
    /// at least `fmi2SerializedFMUstateSize` bytes long.
    pub fn serialize_fmu_state(&self, snapshot: &Snapshot<M>, out: &mut [u8]) -> Status {
        let call = Call::SerializeFmuState;
        if let Err(s) = self.allow(call) {
            return s;
        }
        let bytes = fmu_state::encode(snapshot);
        match out.get_mut(..bytes.len()) {
            Some(head) => {
                head.copy_from_slice(&bytes);
                Status::Ok
            }
            None => self.error(
                call,
                format_args!(
                    "the buffer of {} bytes is too small for the state's {} bytes (fmi2SerializedFMUstateSize)",
                    out.len(),
                    bytes.len()
                ),
            ),
        }
    }

    /// `fmi2DeSerializeFMUstate`: the snapshot `bytes` hold, if they are an intact state of this
    /// model whose parameters and inputs pass the checks of a set value; else a logged `Error`.
    pub fn deserialize_fmu_state(&self, bytes: &[u8]) -> Result<Snapshot<M>, Status> {
        let call = Call::DeSerializeFmuState;
        self.allow(call)?;
        let snapshot = fmu_state::decode::<M>(bytes).map_err(|why| self.error(call, why))?;
        let settable =
            |v: &&Variable| matches!(v.causality, Causality::Parameter | Causality::Input);
        for v in M::INFO.variables.iter().filter(settable) {
            let value =
                value_of(snapshot.model.variables(), v).expect("generated table and store agree");
            check_value(&snapshot.model, v, value)
                .map_err(|why| self.error(call, format_args!("the state's {why}")))?;
        }
        Ok(snapshot)
    }

    /// Everything a model does not provide: state check, then a logged refusal.
    pub fn unsupported(&self, call: Call, why: &str) -> Status {
        if let Err(s) = self.allow(call) {
            return s;
        }
        self.error(call, why)
    }

    /// `fmi2Get*Status`. The FMU is never asynchronous, so there is no pending status.
    pub fn status_real(&self, call: Call, kind: i32) -> Result<f64, Status> {
        self.allow(call)?;
        match StatusKind::from_raw(kind) {
            Some(StatusKind::LastSuccessfulTime) => Ok(self.time),
            other => Err(self.status_refused(call, kind, other)),
        }
    }

    pub fn status_boolean(&self, call: Call, kind: i32) -> Result<bool, Status> {
        self.allow(call)?;
        match StatusKind::from_raw(kind) {
            Some(StatusKind::Terminated) => Ok(false),
            other => Err(self.status_refused(call, kind, other)),
        }
    }

    /// `fmi2GetStatus`, `fmi2GetIntegerStatus`, `fmi2GetStringStatus`: nothing to report.
    pub fn status_none(&self, call: Call, kind: i32) -> Status {
        if let Err(s) = self.allow(call) {
            return s;
        }
        self.status_refused(call, kind, StatusKind::from_raw(kind))
    }

    fn status_refused(&self, call: Call, kind: i32, parsed: Option<StatusKind>) -> Status {
        match parsed {
            None => self.error(call, format_args!("{kind} is not an fmi2StatusKind")),
            Some(k) => {
                let text = format!(
                    "{}: status kind {k:?} is not available from this call (this FMU never returns fmi2Pending)",
                    call.name()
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
