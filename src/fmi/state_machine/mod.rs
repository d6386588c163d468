//! The state machines of FMI 2.0 and FMI 3.0, both interfaces, in the standards' common terms: the
//! states ([`State`]), the instance functions ([`Call`], named after FMI 3.0 where the two differ)
//! and the standard an instance was made by. Each standard's words and table are its own module,
//! side by side: [`fmi2`] (FMI 2.0.4, sections 3.2.3 for Model Exchange and 4.2.4 for
//! Co-Simulation) and [`fmi3`] (FMI 3.0, sections 3.2 and 4.2, and the functions for what these
//! FMUs do not have). The two interfaces share instantiated, initialization mode, terminated,
//! error and fatal; the step states are co-simulation's, event and continuous-time mode model
//! exchange's. A function of one interface only is refused by an instance of the other
//! ([`Call::interface_in`]).
//!
//! FMI 3.0 has the same states for what these FMUs do: its step mode is FMI 2.0's step complete
//! (a step is synchronous, so no step is ever in progress), event and continuous-time mode are
//! model exchange's; co-simulation never enters event mode (`hasEventMode = false`), and
//! configuration mode is never entered (no structural parameters), so `fmi3ExitConfigurationMode`
//! is allowed in no state.

pub mod fmi2;
pub mod fmi3;

pub use fmi3::Unsupported;

/// An instance's state; each is one bit so that a set of states is a mask. `StepMode` is FMI
/// 2.0's step complete.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u16)]
pub enum State {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepMode = 1 << 2,
    StepInProgress = 1 << 3,
    StepFailed = 1 << 4,
    StepCanceled = 1 << 5,
    Terminated = 1 << 6,
    Error = 1 << 7,
    Fatal = 1 << 8,
    EventMode = 1 << 9,
    ContinuousTimeMode = 1 << 10,
}

/// The standard an instance was instantiated through (`fmi2Instantiate` or
/// `fmi3Instantiate...`): it names the functions and states in messages and picks the table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

/// The interface an instance was instantiated for (`fmi2Type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

impl Interface {
    pub const fn name(self) -> &'static str {
        match self {
            Interface::ModelExchange => "model exchange",
            Interface::CoSimulation => "co-simulation",
        }
    }
}

impl State {
    /// The state's name in the standard's words.
    pub const fn name_in(self, standard: Standard) -> &'static str {
        match standard {
            Standard::Fmi2 => fmi2::state_name(self),
            Standard::Fmi3 => fmi3::state_name(self),
        }
    }
}

const INSTANTIATED: u16 = State::Instantiated as u16;
const INIT: u16 = State::InitializationMode as u16;
const COMPLETE: u16 = State::StepMode as u16;
const IN_PROGRESS: u16 = State::StepInProgress as u16;
const FAILED: u16 = State::StepFailed as u16;
const CANCELED: u16 = State::StepCanceled as u16;
const TERMINATED: u16 = State::Terminated as u16;
const ERROR: u16 = State::Error as u16;
const EVENT: u16 = State::EventMode as u16;
const CONTINUOUS: u16 = State::ContinuousTimeMode as u16;
const FATAL: u16 = State::Fatal as u16;

/// Every instance function of both standards and both interfaces, one variant for a function the
/// two share, named after FMI 3.0 where their names differ (`GetFloat64` is `fmi2GetReal` and
/// `fmi3GetFloat64`; [`Call::name_in`] gives the C name of each standard).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    FreeInstance,
    GetFloat64,
    GetInt32,
    GetBoolean,
    GetString,
    SetFloat64,
    SetInt32,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeserializeFmuState,
    GetDirectionalDerivative,
    SetInputDerivatives,
    GetOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    EnterEventMode,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    // FMI 3.0 only.
    EnterStepMode,
    GetNumberOfContinuousStates,
    GetNumberOfEventIndicators,
    EnterConfigurationMode,
    ExitConfigurationMode,
    EvaluateDiscreteStates,
    GetAdjointDerivative,
    /// An FMI 3.0 function for something these FMUs do not have (other variable types, clocks,
    /// scheduled execution, per-element dependencies).
    Unsupported(Unsupported),
}

impl Call {
    /// The C name in the standard an instance was instantiated through.
    pub const fn name_in(self, standard: Standard) -> &'static str {
        match standard {
            Standard::Fmi2 => fmi2::name(self),
            Standard::Fmi3 => fmi3::name(self),
        }
    }

    /// The interface a call belongs to in `standard`; `None` for the functions both share.
    pub const fn interface_in(self, standard: Standard) -> Option<Interface> {
        match standard {
            Standard::Fmi2 => fmi2::interface(self),
            Standard::Fmi3 => fmi3::interface(self),
        }
    }

    /// Whether `standard`'s table allows this call in `state`.
    pub const fn allowed_in_standard(self, standard: Standard, state: State) -> bool {
        let mask = match standard {
            Standard::Fmi2 => fmi2::allowed(self),
            Standard::Fmi3 => fmi3::allowed(self),
        };
        mask & state as u16 != 0
    }
}
