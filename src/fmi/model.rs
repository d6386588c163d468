//! The trait a model implements: safe Rust, no FMI types. The generic [`Instance`] owns the
//! FMI state machine, the checks and the logging; the model owns its variables and equations.
//!
//! [`Instance`]: crate::fmi::instance::Instance

use crate::fmi::description::{ModelInfo, ValueRef, VariableStore};
use crate::fmi::persist::Persist;

/// Where a model reports warnings while it computes (the instance forwards them to the logger).
pub trait Report {
    fn warning(&mut self, message: &str);
}

/// A value being set, for the model's own range checks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// A model is `Clone` (`fmi2GetFMUstate` takes a copy of it) and `Persist`
/// (`fmi2SerializeFMUstate` writes it: its generated `Variables`, then its internal state without
/// caches; `load` refuses values the model cannot hold, e.g. a non-finite state).
pub trait Model: Persist + Clone + Send + Sized + 'static {
    /// The generated `Variables` struct: fields named as in the XML, start values as default.
    type Variables: VariableStore + Persist + Default + Clone + Send;

    /// The generated metadata (identifier, GUID, description text, variable table).
    const INFO: &'static ModelInfo;

    /// The interfaces the description declares: the generated `Interfaces`
    /// ([`CoSimulationOnly`], [`WithEvents`] or [`WithContinuousStates`]). The latter two need
    /// [`ModelExchange`] (and [`ContinuousStates`]) implemented: a model that declares
    /// `<ModelExchange>` but lacks its hooks does not compile.
    type Interfaces: Interfaces<Self>;

    /// A fresh model holding these variable values (the start values, or what was set).
    fn new(variables: Self::Variables) -> Self;

    fn variables(&self) -> &Self::Variables;
    fn variables_mut(&mut self) -> &mut Self::Variables;

    /// The model's own check of a value about to be set (after the runtime has checked the value
    /// reference, the type, the state, finiteness and the XML's min/max). `Err` names why.
    fn check(&self, _vr: ValueRef, _value: Value) -> Result<(), String> {
        Ok(())
    }

    /// Recompute everything that is calculated (outputs, calculated parameters) from the
    /// current state, parameters and inputs at `time`. Called lazily before values are read.
    fn update(&mut self, time: f64);

    /// Called by `fmi2ExitInitializationMode`: take the initial state from the parameters.
    fn initialize(&mut self, start_time: f64, report: &mut dyn Report) -> Result<(), String>;

    /// Co-simulation only: the master reads values at the communication point `time` after
    /// setting inputs there (called before `update` whenever values were set or time advanced).
    /// A model with direct feedthrough through a discrete state (a sample taken at `time`) takes
    /// it here, from the inputs now.
    fn communication_point(&mut self, _time: f64) {}

    /// Refuse a step before it starts (the instance stays usable), e.g. one that would need
    /// too many substeps.
    fn check_step(&self, _step: f64) -> Result<(), String> {
        Ok(())
    }

    /// Advance the model from `time` over `step` (> 0, finite, checked by the runtime).
    fn do_step(&mut self, time: f64, step: f64, report: &mut dyn Report) -> Result<(), String>;

    /// `fmi2SetRealInputDerivatives`: the `order`-th time derivative of input `vr` at the current
    /// communication point, used over the next step. The runtime has checked that `vr` is a Real
    /// input, `order` is in 1..=3 and the value is finite, and calls this only when the XML
    /// declares `canInterpolateInputs = true`.
    fn set_input_derivative(&mut self, _vr: ValueRef, _order: i32, _value: f64) {}

    /// `fmi2GetRealOutputDerivatives`: the `order`-th time derivative of output `vr` now (the
    /// runtime has checked that `vr` is a Real output and `order` is in
    /// 1..=maxOutputDerivativeOrder); `None` if the model has none for that output.
    fn output_derivative(&self, _vr: ValueRef, _order: i32) -> Option<f64> {
        None
    }

    /// A value set by the master was stored (lets a model drop derived data, e.g. an input's
    /// derivatives when the input itself is set again).
    fn value_set(&mut self, _vr: ValueRef) {}
}

/// The Model Exchange hooks (FMI 2.0, chapter 3) of a model whose description declares
/// `<ModelExchange>`. The runtime has checked the state machine and the lengths (the XML's number
/// of event indicators).
pub trait ModelExchange: Model {
    /// The event indicators at `time`: each changes sign where the equations change form (a
    /// kink of the right-hand side, an event). `z` has the XML's `numberOfEventIndicators`
    /// elements (none: nothing to write).
    fn event_indicators(&self, time: f64, z: &mut [f64]);

    /// Called by `fmi2ExitInitializationMode` before `initialize`: refuse parameters the model
    /// cannot serve as a Model Exchange FMU (`Err` names why).
    fn check_model_exchange(&self) -> Result<(), String> {
        Ok(())
    }

    /// `fmi2NewDiscreteStates` at `time`: update the discrete states (a time event, a state
    /// event located at an event indicator's sign change). `Err` refuses the call.
    fn event_update(&mut self, _time: f64) -> Result<(), String> {
        Ok(())
    }

    /// The time of the next time event, if any (`fmi2EventInfo.nextEventTime`), as of the last
    /// `event_update` or `initialize`.
    fn next_event_time(&self) -> Option<f64> {
        None
    }
}

/// The continuous states of a Model Exchange model (`ModelStructure/Derivatives` is not empty).
/// The runtime has checked the lengths (the XML's number of states) and that set states are
/// finite. States are in the order of the XML's `ModelStructure/Derivatives`.
///
/// A model of a description with continuous states compiles with these hooks:
///
/// ```
/// # use sfjrm::fmi::logging::{Sink, Status};
/// # use sfjrm::fmi::state_machine::{Interface, Standard};
/// # use sfjrm::fmi::{ContinuousStates, Instance, Model, ModelExchange, ModelInfo};
/// # use sfjrm::fmi::{Persist, Reader, Report, Writer};
/// # use sfjrm::models::plant::{self, Variables};
/// # struct Quiet;
/// # impl Sink for Quiet {
/// #     fn log(&self, _: Status, _: &str, _: &str) {}
/// # }
/// #[derive(Clone)]
/// struct Lag(Variables);
/// # impl Persist for Lag {
/// #     fn save(&self, w: &mut Writer) { self.0.save(w) }
/// #     fn load(r: &mut Reader) -> Result<Self, String> { Variables::load(r).map(Lag) }
/// # }
/// impl Model for Lag {
///     type Variables = Variables;
///     // The plant's description: <ModelExchange> with four continuous states.
///     const INFO: &'static ModelInfo = &plant::INFO;
///     type Interfaces = plant::Interfaces;
/// #   fn new(v: Variables) -> Self { Lag(v) }
/// #   fn variables(&self) -> &Variables { &self.0 }
/// #   fn variables_mut(&mut self) -> &mut Variables { &mut self.0 }
/// #   fn update(&mut self, _: f64) {}
/// #   fn initialize(&mut self, _: f64, _: &mut dyn Report) -> Result<(), String> { Ok(()) }
/// #   fn do_step(&mut self, _: f64, _: f64, _: &mut dyn Report) -> Result<(), String> { Ok(()) }
/// }
/// impl ModelExchange for Lag {
///     fn event_indicators(&self, _: f64, _: &mut [f64]) {}
/// }
/// impl ContinuousStates for Lag {
///     fn continuous_states(&self, x: &mut [f64]) { x.fill(0.0) }
///     fn set_continuous_states(&mut self, _: &[f64]) {}
///     fn derivatives(&self, _: f64, dx: &mut [f64]) { dx.fill(0.0) }
/// }
/// let made = Instance::<Lag>::instantiate(Standard::Fmi2, "lag", plant::GUID, Interface::ModelExchange, false, Box::new(Quiet));
/// assert!(made.is_ok());
/// ```
///
/// and not without them (the generated `Interfaces` needs `ContinuousStates`):
///
/// ```compile_fail,E0277
/// # use sfjrm::fmi::logging::{Sink, Status};
/// # use sfjrm::fmi::state_machine::{Interface, Standard};
/// # use sfjrm::fmi::{ContinuousStates, Instance, Model, ModelExchange, ModelInfo};
/// # use sfjrm::fmi::{Persist, Reader, Report, Writer};
/// # use sfjrm::models::plant::{self, Variables};
/// # struct Quiet;
/// # impl Sink for Quiet {
/// #     fn log(&self, _: Status, _: &str, _: &str) {}
/// # }
/// #[derive(Clone)]
/// struct Lag(Variables);
/// # impl Persist for Lag {
/// #     fn save(&self, w: &mut Writer) { self.0.save(w) }
/// #     fn load(r: &mut Reader) -> Result<Self, String> { Variables::load(r).map(Lag) }
/// # }
/// impl Model for Lag {
///     type Variables = Variables;
///     // The plant's description: <ModelExchange> with four continuous states.
///     const INFO: &'static ModelInfo = &plant::INFO;
///     type Interfaces = plant::Interfaces;
/// #   fn new(v: Variables) -> Self { Lag(v) }
/// #   fn variables(&self) -> &Variables { &self.0 }
/// #   fn variables_mut(&mut self) -> &mut Variables { &mut self.0 }
/// #   fn update(&mut self, _: f64) {}
/// #   fn initialize(&mut self, _: f64, _: &mut dyn Report) -> Result<(), String> { Ok(()) }
/// #   fn do_step(&mut self, _: f64, _: f64, _: &mut dyn Report) -> Result<(), String> { Ok(()) }
/// }
/// impl ModelExchange for Lag {
///     fn event_indicators(&self, _: f64, _: &mut [f64]) {}
/// }
/// let made = Instance::<Lag>::instantiate(Standard::Fmi2, "lag", plant::GUID, Interface::ModelExchange, false, Box::new(Quiet));
/// assert!(made.is_ok());
/// ```
///
/// nor with the hooks but another `type Interfaces` than its description's (the runtime's
/// compile-time check, when the FMU instantiates it):
///
/// ```compile_fail,E0080
/// # use sfjrm::fmi::logging::{Sink, Status};
/// # use sfjrm::fmi::state_machine::{Interface, Standard};
/// # use sfjrm::fmi::{ContinuousStates, Instance, Model, ModelExchange, ModelInfo};
/// # use sfjrm::fmi::{Persist, Reader, Report, Writer};
/// # use sfjrm::models::plant::{self, Variables};
/// # struct Quiet;
/// # impl Sink for Quiet {
/// #     fn log(&self, _: Status, _: &str, _: &str) {}
/// # }
/// #[derive(Clone)]
/// struct Lag(Variables);
/// # impl Persist for Lag {
/// #     fn save(&self, w: &mut Writer) { self.0.save(w) }
/// #     fn load(r: &mut Reader) -> Result<Self, String> { Variables::load(r).map(Lag) }
/// # }
/// impl Model for Lag {
///     type Variables = Variables;
///     // The plant's description: <ModelExchange> with four continuous states.
///     const INFO: &'static ModelInfo = &plant::INFO;
///     type Interfaces = sfjrm::fmi::model::CoSimulationOnly;
/// #   fn new(v: Variables) -> Self { Lag(v) }
/// #   fn variables(&self) -> &Variables { &self.0 }
/// #   fn variables_mut(&mut self) -> &mut Variables { &mut self.0 }
/// #   fn update(&mut self, _: f64) {}
/// #   fn initialize(&mut self, _: f64, _: &mut dyn Report) -> Result<(), String> { Ok(()) }
/// #   fn do_step(&mut self, _: f64, _: f64, _: &mut dyn Report) -> Result<(), String> { Ok(()) }
/// }
/// impl ModelExchange for Lag {
///     fn event_indicators(&self, _: f64, _: &mut [f64]) {}
/// }
/// impl ContinuousStates for Lag {
///     fn continuous_states(&self, x: &mut [f64]) { x.fill(0.0) }
///     fn set_continuous_states(&mut self, _: &[f64]) {}
///     fn derivatives(&self, _: f64, dx: &mut [f64]) { dx.fill(0.0) }
/// }
/// let made = Instance::<Lag>::instantiate(Standard::Fmi2, "lag", plant::GUID, Interface::ModelExchange, false, Box::new(Quiet));
/// assert!(made.is_ok());
/// ```
pub trait ContinuousStates: ModelExchange {
    /// The continuous states now (before initialization: the ones it will start from).
    fn continuous_states(&self, x: &mut [f64]);

    /// Continue from these continuous states.
    fn set_continuous_states(&mut self, x: &[f64]);

    /// The states' time derivatives at `time` with the current inputs.
    fn derivatives(&self, time: f64, dx: &mut [f64]);

    /// The nominal values of the states (the scale a solver's tolerances use): the XML's
    /// `nominal` attributes unless the model knows better from its parameters.
    fn nominals(&self, x: &mut [f64]) {
        x.copy_from_slice(Self::INFO.nominals);
    }
}

/// How the runtime reaches the Model Exchange hooks of a model, whatever it declares: the
/// generated `Interfaces` type of its description picks one of the three implementations.
pub trait Interfaces<M>: 'static {
    /// `<ModelExchange>` is declared.
    const MODEL_EXCHANGE: bool;
    /// `ModelStructure/Derivatives` is not empty.
    const CONTINUOUS_STATES: bool;
    fn event_indicators(model: &M, time: f64, z: &mut [f64]);
    fn check_model_exchange(model: &M) -> Result<(), String>;
    fn event_update(model: &mut M, time: f64) -> Result<(), String>;
    fn next_event_time(model: &M) -> Option<f64>;
    fn continuous_states(model: &M, x: &mut [f64]);
    fn set_continuous_states(model: &mut M, x: &[f64]);
    fn derivatives(model: &M, time: f64, dx: &mut [f64]);
    fn nominals(model: &M, x: &mut [f64]);
}

/// Co-simulation only. The runtime refuses a Model Exchange instance of such a model at
/// instantiation; it has no event indicators and no states, so these write nothing.
pub struct CoSimulationOnly;

/// Model Exchange without continuous states (events only).
pub struct WithEvents;

/// Model Exchange with continuous states.
pub struct WithContinuousStates;

impl<M: Model> Interfaces<M> for CoSimulationOnly {
    const MODEL_EXCHANGE: bool = false;
    const CONTINUOUS_STATES: bool = false;
    fn event_indicators(_: &M, _: f64, _: &mut [f64]) {}
    fn check_model_exchange(_: &M) -> Result<(), String> {
        Err("the model description declares no <ModelExchange>".into())
    }
    fn event_update(_: &mut M, _: f64) -> Result<(), String> {
        Ok(())
    }
    fn next_event_time(_: &M) -> Option<f64> {
        None
    }
    fn continuous_states(_: &M, _: &mut [f64]) {}
    fn set_continuous_states(_: &mut M, _: &[f64]) {}
    fn derivatives(_: &M, _: f64, _: &mut [f64]) {}
    fn nominals(_: &M, _: &mut [f64]) {}
}

/// The hooks every Model Exchange implementation shares.
macro_rules! model_exchange_hooks {
    () => {
        fn event_indicators(model: &M, time: f64, z: &mut [f64]) {
            model.event_indicators(time, z)
        }
        fn check_model_exchange(model: &M) -> Result<(), String> {
            model.check_model_exchange()
        }
        fn event_update(model: &mut M, time: f64) -> Result<(), String> {
            model.event_update(time)
        }
        fn next_event_time(model: &M) -> Option<f64> {
            model.next_event_time()
        }
    };
}

impl<M: ModelExchange> Interfaces<M> for WithEvents {
    const MODEL_EXCHANGE: bool = true;
    const CONTINUOUS_STATES: bool = false;
    model_exchange_hooks!();
    fn continuous_states(_: &M, _: &mut [f64]) {}
    fn set_continuous_states(_: &mut M, _: &[f64]) {}
    fn derivatives(_: &M, _: f64, _: &mut [f64]) {}
    fn nominals(_: &M, _: &mut [f64]) {}
}

impl<M: ContinuousStates> Interfaces<M> for WithContinuousStates {
    const MODEL_EXCHANGE: bool = true;
    const CONTINUOUS_STATES: bool = true;
    model_exchange_hooks!();
    fn continuous_states(model: &M, x: &mut [f64]) {
        model.continuous_states(x)
    }
    fn set_continuous_states(model: &mut M, x: &[f64]) {
        model.set_continuous_states(x)
    }
    fn derivatives(model: &M, time: f64, dx: &mut [f64]) {
        model.derivatives(time, dx)
    }
    fn nominals(model: &M, x: &mut [f64]) {
        model.nominals(x)
    }
}
