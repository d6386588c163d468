//! The trait a model implements: safe Rust, no FMI types. The generic [`Instance`] owns the
//! FMI state machine, the checks and the logging; the model owns its variables and equations.
//!
//! [`Instance`]: crate::fmi::instance::Instance

use crate::fmi::description::{ModelInfo, ValueRef, VariableStore};
use crate::fmi::fmu_state::Persist;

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

    /// Model Exchange only, called by `fmi2ExitInitializationMode` before `initialize`: refuse
    /// parameters the model cannot serve as a Model Exchange FMU (`Err` names why).
    fn check_model_exchange(&self) -> Result<(), String> {
        Ok(())
    }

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

    // --- Model Exchange (FMI 2.0, chapter 3), for a model whose XML declares `<ModelExchange>`.
    // The runtime has checked the state machine, the lengths (the XML's numbers of states and
    // event indicators) and that set states are finite. States are in the order of the XML's
    // `ModelStructure/Derivatives`.

    /// The continuous states now (before initialization: the ones it will start from).
    fn continuous_states(&self, _x: &mut [f64]) {}

    /// Continue from these continuous states.
    fn set_continuous_states(&mut self, _x: &[f64]) {}

    /// The states' time derivatives at `time` with the current inputs.
    fn derivatives(&self, _time: f64, _dx: &mut [f64]) {}

    /// The nominal values of the states (the scale a solver's tolerances use): the XML's
    /// `nominal` attributes unless the model knows better from its parameters.
    fn nominals(&self, x: &mut [f64]) {
        x.copy_from_slice(Self::INFO.nominals);
    }

    /// The event indicators at `time`: each changes sign where the equations change form (a
    /// kink of the right-hand side, an event).
    fn event_indicators(&self, _time: f64, _z: &mut [f64]) {}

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

    /// A value set by the master was stored (lets a model drop derived data, e.g. an input's
    /// derivatives when the input itself is set again).
    fn value_set(&mut self, _vr: ValueRef) {}
}
