//! The generic FMI 2.0 co-simulation instance: owns a model, the state machine, the argument
//! and value checks, and the status logging. Safe Rust; the C boundary is in `ffi`.
//!
//! Every entry point (one public method per FMI function) runs its body through one gate,
//! `Instance::entry`: the state machine's check of the call ([`Call::allowed_in`]), then the body.
//! Inside, a refusal is `Err(status)` whose message is already logged, so `?` carries it out; the
//! entry returns its status (or its value) to the FFI layer.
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

use std::borrow::Borrow;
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

    /// The gate every entry point goes through (the Reference FMUs' `BEGIN_FUNCTION` with its
    /// state masks): the state machine's check of `call` (a call in the wrong state is logged and
    /// refused), then `body`. `inst` is `&self` or `&mut self`, as the entry needs. A refusal is
    /// `Err(status)` whose message is already logged, so that `?` carries it out of the body.
    fn entry<I: Borrow<Self>, T>(
        inst: I,
        call: Call,
        body: impl FnOnce(I) -> Result<T, Status>,
    ) -> Result<T, Status> {
        let state = inst.borrow().state;
        if !call.allowed_in(state) {
            let why = format!("not allowed in state \"{}\"", state.name());
            return Err(inst.borrow().error(call, why));
        }
        body(inst)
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
        Self::entry(self, call, |inst| {
            if !start.is_finite() {
                return Err(inst.error(call, format_args!("startTime {start} is not finite")));
            }
            if let Some(stop) = stop
                && !(stop.is_finite() && stop >= start)
            {
                return Err(inst.error(
                    call,
                    format_args!("stopTime {stop} is not a finite time >= startTime {start}"),
                ));
            }
            inst.start_time = start;
            inst.stop_time = stop;
            inst.time = start;
            inst.dirty = true;
            Ok(())
        })
        .to_status()
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        Self::entry(self, Call::EnterInitializationMode, |inst| {
            inst.state = State::InitializationMode;
            Ok(())
        })
        .to_status()
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        let call = Call::ExitInitializationMode;
        Self::entry(self, call, |inst| {
            let start_time = inst.start_time;
            let (result, status) =
                inst.computing(call, |model, report| model.initialize(start_time, report));
            inst.time = inst.start_time;
            inst.dirty = true;
            // The model refuses inconsistent parameters before it changes anything: stay in
            // initialization mode, so that the master can correct them and call again.
            result.map_err(|why| inst.error(call, why))?;
            inst.state = State::StepComplete;
            Ok(status)
        })
        .to_status()
    }

    pub fn terminate(&mut self) -> Status {
        Self::entry(self, Call::Terminate, |inst| {
            inst.state = State::Terminated;
            Ok(())
        })
        .to_status()
    }

    /// `fmi2Reset`: back to `instantiated` with every start value, as after `fmi2Instantiate`.
    pub fn reset(&mut self) -> Status {
        Self::entry(self, Call::Reset, |inst| {
            inst.model = M::new(M::Variables::default());
            inst.state = State::Instantiated;
            inst.time = 0.0;
            inst.start_time = 0.0;
            inst.stop_time = None;
            inst.dirty = true;
            Ok(())
        })
        .to_status()
    }

    /// Reads `vrs` into `put(i, value)`; stops at the first unknown or mistyped reference.
    pub fn get_with<T: Scalar>(
        &mut self,
        call: Call,
        vrs: &[ValueRef],
        mut put: impl FnMut(usize, T),
    ) -> Status {
        Self::entry(self, call, |inst| {
            inst.refresh();
            for (i, vr) in vrs.iter().enumerate() {
                inst.known(call, *vr, T::TY)?;
                let value = T::get(inst.model.variables(), *vr);
                put(i, value.expect("generated table and store agree"));
            }
            Ok(())
        })
        .to_status()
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
        Self::entry(self, call, |inst| {
            for (i, vr) in vrs.iter().enumerate() {
                inst.check_set(call, *vr, value(i))?;
            }
            for (i, vr) in vrs.iter().enumerate() {
                let slot = T::slot(inst.model.variables_mut(), *vr);
                *slot.expect("generated table and store agree") = value(i);
                inst.model.value_set(*vr);
            }
            inst.dirty |= !vrs.is_empty();
            Ok(())
        })
        .to_status()
    }

    /// The models have no String variables: any value reference is refused.
    pub fn string_access(&mut self, call: Call, vrs: &[ValueRef]) -> Status {
        Self::entry(self, call, |inst| match vrs.first() {
            None => Ok(()),
            Some(vr) => {
                inst.known(call, *vr, VarType::String)?;
                unreachable!("build.rs refuses String variables")
            }
        })
        .to_status()
    }

    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[ValueRef],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        let call = Call::SetRealInputDerivatives;
        Self::entry(self, call, |inst| {
            if !M::INFO.can_interpolate_inputs {
                return Err(inst.error(
                    call,
                    "this FMU does not interpolate inputs (canInterpolateInputs = false)",
                ));
            }
            for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
                inst.check_input_derivative(call, *vr, *order, *value)?;
            }
            for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
                inst.model.set_input_derivative(*vr, *order, *value);
            }
            Ok(())
        })
        .to_status()
    }

    fn check_input_derivative(
        &self,
        call: Call,
        vr: ValueRef,
        order: i32,
        value: f64,
    ) -> Result<(), Status> {
        let v = self.known(call, vr, VarType::Real)?;
        if v.causality != Causality::Input {
            return Err(self.error(
                call,
                format_args!("variable \"{}\" ({}) is not an input", v.name, v.kind()),
            ));
        }
        if !(1..=MAX_INPUT_DERIVATIVE_ORDER).contains(&order) {
            return Err(self.error(
                call,
                format_args!(
                    "variable \"{}\": order {order} is not in 1..={MAX_INPUT_DERIVATIVE_ORDER}",
                    v.name
                ),
            ));
        }
        if !value.is_finite() {
            return Err(self.error(
                call,
                format_args!("variable \"{}\": derivative {value} is not finite", v.name),
            ));
        }
        Ok(())
    }

    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[ValueRef],
        orders: &[i32],
        out: &mut [f64],
    ) -> Status {
        let call = Call::GetRealOutputDerivatives;
        Self::entry(self, call, |inst| {
            inst.refresh();
            for ((vr, order), slot) in vrs.iter().zip(orders).zip(out.iter_mut()) {
                *slot = inst.output_derivative(call, *vr, *order)?;
            }
            Ok(())
        })
        .to_status()
    }

    fn output_derivative(&self, call: Call, vr: ValueRef, order: i32) -> Result<f64, Status> {
        let max = M::INFO.max_output_derivative_order;
        let v = self.known(call, vr, VarType::Real)?;
        if v.causality != Causality::Output {
            return Err(self.error(
                call,
                format_args!("variable \"{}\" ({}) is not an output", v.name, v.kind()),
            ));
        }
        if !(1..=max).contains(&order) {
            return Err(self.error(
                call,
                format_args!(
                    "variable \"{}\": order {order} is not in 1..={max} (maxOutputDerivativeOrder)",
                    v.name
                ),
            ));
        }
        self.model.output_derivative(vr, order).ok_or_else(|| {
            self.error(
                call,
                format_args!("variable \"{}\": no derivative of order {order}", v.name),
            )
        })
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

    /// `fmi2GetFMUstate`: a copy of everything the instance needs to continue from now.
    pub fn get_fmu_state(&self) -> Result<Snapshot<M>, Status> {
        Self::entry(self, Call::GetFmuState, |inst| {
            Ok(Snapshot {
                model: inst.model.clone(),
                state: inst.state,
                time: inst.time,
                start_time: inst.start_time,
                stop_time: inst.stop_time,
                dirty: inst.dirty,
            })
        })
    }

    /// `fmi2SetFMUstate`: continue from `snapshot` (which stays valid).
    pub fn set_fmu_state(&mut self, snapshot: &Snapshot<M>) -> Status {
        Self::entry(self, Call::SetFmuState, |inst| {
            inst.model.clone_from(&snapshot.model);
            inst.state = snapshot.state;
            inst.time = snapshot.time;
            inst.start_time = snapshot.start_time;
            inst.stop_time = snapshot.stop_time;
            inst.dirty = snapshot.dirty;
            Ok(())
        })
        .to_status()
    }

    /// `fmi2FreeFMUstate`: the state check (the FFI layer frees the snapshot when it passes).
    pub fn free_fmu_state(&self) -> Status {
        Self::entry(self, Call::FreeFmuState, |_| Ok(())).to_status()
    }

    /// `fmi2SerializedFMUstateSize`.
    pub fn serialized_fmu_state_size(&self, snapshot: &Snapshot<M>) -> Result<usize, Status> {
        Self::entry(self, Call::SerializedFmuStateSize, |_| {
            Ok(fmu_state::encode(snapshot).len())
        })
    }

    /// `fmi2SerializeFMUstate`: writes the serialized state at the start of `out`, which must be
    /// at least `fmi2SerializedFMUstateSize` bytes long.
    pub fn serialize_fmu_state(&self, snapshot: &Snapshot<M>, out: &mut [u8]) -> Status {
        let call = Call::SerializeFmuState;
        Self::entry(self, call, |inst| {
            let bytes = fmu_state::encode(snapshot);
            let Some(head) = out.get_mut(..bytes.len()) else {
                return Err(inst.error(
                    call,
                    format_args!(
                        "the buffer of {} bytes is too small for the state's {} bytes (fmi2SerializedFMUstateSize)",
                        out.len(),
                        bytes.len()
                    ),
                ));
            };
            head.copy_from_slice(&bytes);
            Ok(())
        })
        .to_status()
    }

    /// `fmi2DeSerializeFMUstate`: the snapshot `bytes` hold, if they are an intact state of this
    /// model whose parameters and inputs pass the checks of a set value; else a logged `Error`.
    pub fn deserialize_fmu_state(&self, bytes: &[u8]) -> Result<Snapshot<M>, Status> {
        let call = Call::DeSerializeFmuState;
        Self::entry(self, call, |inst| {
            let snapshot = fmu_state::decode::<M>(bytes).map_err(|why| inst.error(call, why))?;
            let settable =
                |v: &&Variable| matches!(v.causality, Causality::Parameter | Causality::Input);
            for v in M::INFO.variables.iter().filter(settable) {
                let value = value_of(snapshot.model.variables(), v)
                    .expect("generated table and store agree");
                check_value(&snapshot.model, v, value)
                    .map_err(|why| inst.error(call, format_args!("the state's {why}")))?;
            }
            Ok(snapshot)
        })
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
