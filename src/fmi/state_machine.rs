//! The state machines of FMI 2.0 and FMI 3.0, both interfaces: the states and, in one table per
//! standard, the states in which each API function may be called (FMI 2.0.4, sections 3.2.3 for
//! Model Exchange and 4.2.4 for Co-Simulation: [`Call::allowed`]; FMI 3.0, sections 3.2 and 4.2:
//! [`Call::allowed_fmi3`]). The two interfaces share instantiated, initialization mode,
//! terminated, error and fatal; the step states are co-simulation's, event and continuous-time
//! mode model exchange's. A function of one interface only is refused by an instance of the other
//! ([`Call::interface_in`]).
//!
//! FMI 3.0 has the same states for what these FMUs do: its step mode is FMI 2.0's step complete
//! (a step is synchronous, so no step is ever in progress), event and continuous-time mode are
//! model exchange's; co-simulation never enters event mode (`hasEventMode = false`), and
//! configuration mode is never entered (no structural parameters), so `fmi3ExitConfigurationMode`
//! is allowed in no state.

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
    pub const fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initialization mode",
            State::StepMode => "step complete",
            State::StepInProgress => "step in progress",
            State::StepFailed => "step failed",
            State::StepCanceled => "step canceled",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
            State::EventMode => "event mode",
            State::ContinuousTimeMode => "continuous-time mode",
        }
    }

    /// The state's name in the standard's words.
    pub const fn name_in(self, standard: Standard) -> &'static str {
        match (standard, self) {
            (Standard::Fmi3, State::StepMode) => "step mode",
            _ => self.name(),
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

/// Declares [`Unsupported`], one variant per C function, named as the function.
macro_rules! unsupported_functions {
    ($($name:ident),* $(,)?) => {
        /// The FMI 3.0 functions these FMUs refuse whatever the state, named as in C (a fieldless
        /// enum, so that [`Call`] stays a small `Copy` value on every call's path).
        #[allow(non_camel_case_types)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Unsupported {
            $($name),*
        }

        impl Unsupported {
            /// The C name.
            pub const fn name(self) -> &'static str {
                match self {
                    $(Unsupported::$name => stringify!($name)),*
                }
            }
        }
    };
}

unsupported_functions!(
    fmi3ActivateModelPartition,
    fmi3GetBinary,
    fmi3GetClock,
    fmi3GetFloat32,
    fmi3GetInt16,
    fmi3GetInt64,
    fmi3GetInt8,
    fmi3GetIntervalDecimal,
    fmi3GetIntervalFraction,
    fmi3GetNumberOfVariableDependencies,
    fmi3GetShiftDecimal,
    fmi3GetShiftFraction,
    fmi3GetUInt16,
    fmi3GetUInt32,
    fmi3GetUInt64,
    fmi3GetUInt8,
    fmi3GetVariableDependencies,
    fmi3SetBinary,
    fmi3SetClock,
    fmi3SetFloat32,
    fmi3SetInt16,
    fmi3SetInt64,
    fmi3SetInt8,
    fmi3SetIntervalDecimal,
    fmi3SetIntervalFraction,
    fmi3SetShiftDecimal,
    fmi3SetShiftFraction,
    fmi3SetUInt16,
    fmi3SetUInt32,
    fmi3SetUInt64,
    fmi3SetUInt8,
);

impl Call {
    /// The C name, for messages.
    pub const fn name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::FreeInstance => "fmi2FreeInstance",
            Call::GetFloat64 => "fmi2GetReal",
            Call::GetInt32 => "fmi2GetInteger",
            Call::GetBoolean => "fmi2GetBoolean",
            Call::GetString => "fmi2GetString",
            Call::SetFloat64 => "fmi2SetReal",
            Call::SetInt32 => "fmi2SetInteger",
            Call::SetBoolean => "fmi2SetBoolean",
            Call::SetString => "fmi2SetString",
            Call::GetFmuState => "fmi2GetFMUstate",
            Call::SetFmuState => "fmi2SetFMUstate",
            Call::FreeFmuState => "fmi2FreeFMUstate",
            Call::SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
            Call::SerializeFmuState => "fmi2SerializeFMUstate",
            Call::DeserializeFmuState => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2GetStatus",
            Call::GetRealStatus => "fmi2GetRealStatus",
            Call::GetIntegerStatus => "fmi2GetIntegerStatus",
            Call::GetBooleanStatus => "fmi2GetBooleanStatus",
            Call::GetStringStatus => "fmi2GetStringStatus",
            Call::EnterEventMode => "fmi2EnterEventMode",
            Call::UpdateDiscreteStates => "fmi2NewDiscreteStates",
            Call::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            Call::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            Call::SetTime => "fmi2SetTime",
            Call::SetContinuousStates => "fmi2SetContinuousStates",
            Call::GetContinuousStateDerivatives => "fmi2GetDerivatives",
            Call::GetEventIndicators => "fmi2GetEventIndicators",
            Call::GetContinuousStates => "fmi2GetContinuousStates",
            Call::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
            Call::EnterStepMode => "fmi3EnterStepMode",
            Call::GetNumberOfContinuousStates => "fmi3GetNumberOfContinuousStates",
            Call::GetNumberOfEventIndicators => "fmi3GetNumberOfEventIndicators",
            Call::EnterConfigurationMode => "fmi3EnterConfigurationMode",
            Call::ExitConfigurationMode => "fmi3ExitConfigurationMode",
            Call::EvaluateDiscreteStates => "fmi3EvaluateDiscreteStates",
            Call::GetAdjointDerivative => "fmi3GetAdjointDerivative",
            Call::Unsupported(function) => function.name(),
        }
    }

    /// The C name in the standard an instance was instantiated through (FMI 2.0-only functions
    /// keep their FMI 2.0 name: an FMI 3.0 instance never receives them).
    pub const fn name_in(self, standard: Standard) -> &'static str {
        if let Standard::Fmi2 = standard {
            return self.name();
        }
        match self {
            Call::SetDebugLogging => "fmi3SetDebugLogging",
            Call::SetupExperiment | Call::EnterInitializationMode => "fmi3EnterInitializationMode",
            Call::ExitInitializationMode => "fmi3ExitInitializationMode",
            Call::Terminate => "fmi3Terminate",
            Call::Reset => "fmi3Reset",
            Call::FreeInstance => "fmi3FreeInstance",
            Call::GetFloat64 => "fmi3GetFloat64",
            Call::GetInt32 => "fmi3GetInt32",
            Call::GetBoolean => "fmi3GetBoolean",
            Call::GetString => "fmi3GetString",
            Call::SetFloat64 => "fmi3SetFloat64",
            Call::SetInt32 => "fmi3SetInt32",
            Call::SetBoolean => "fmi3SetBoolean",
            Call::SetString => "fmi3SetString",
            Call::GetFmuState => "fmi3GetFMUState",
            Call::SetFmuState => "fmi3SetFMUState",
            Call::FreeFmuState => "fmi3FreeFMUState",
            Call::SerializedFmuStateSize => "fmi3SerializedFMUStateSize",
            Call::SerializeFmuState => "fmi3SerializeFMUState",
            Call::DeserializeFmuState => "fmi3DeserializeFMUState",
            Call::GetDirectionalDerivative => "fmi3GetDirectionalDerivative",
            Call::GetOutputDerivatives => "fmi3GetOutputDerivatives",
            Call::DoStep => "fmi3DoStep",
            Call::EnterEventMode => "fmi3EnterEventMode",
            Call::UpdateDiscreteStates => "fmi3UpdateDiscreteStates",
            Call::EnterContinuousTimeMode => "fmi3EnterContinuousTimeMode",
            Call::CompletedIntegratorStep => "fmi3CompletedIntegratorStep",
            Call::SetTime => "fmi3SetTime",
            Call::SetContinuousStates => "fmi3SetContinuousStates",
            Call::GetContinuousStateDerivatives => "fmi3GetContinuousStateDerivatives",
            Call::GetEventIndicators => "fmi3GetEventIndicators",
            Call::GetContinuousStates => "fmi3GetContinuousStates",
            Call::GetNominalsOfContinuousStates => "fmi3GetNominalsOfContinuousStates",
            other => other.name(),
        }
    }

    /// The interface a call belongs to in `standard`; `None` for the functions both share.
    pub const fn interface_in(self, standard: Standard) -> Option<Interface> {
        match (standard, self) {
            (Standard::Fmi2, _) => self.interface(),
            // FMI 3.0: event mode and its discrete-state update are co-simulation's too (when it
            // has event mode).
            (Standard::Fmi3, Call::EnterEventMode | Call::UpdateDiscreteStates) => None,
            (Standard::Fmi3, Call::EnterStepMode | Call::EvaluateDiscreteStates) => {
                Some(Interface::CoSimulation)
            }
            (
                Standard::Fmi3,
                Call::GetNumberOfContinuousStates | Call::GetNumberOfEventIndicators,
            ) => Some(Interface::ModelExchange),
            (Standard::Fmi3, _) => self.interface(),
        }
    }

    /// The FMI 3.0 table: the states in which FMI 3.0 allows this call (of an instance of its
    /// interface). The FMI 2.0-only functions (`fmi2SetupExperiment`, the input derivatives,
    /// `fmi2CancelStep`, the status calls) are allowed in none.
    pub const fn allowed_fmi3(self) -> u16 {
        let me = EVENT | CONTINUOUS;
        let any_but_fatal = INSTANTIATED | INIT | COMPLETE | TERMINATED | ERROR | me;
        let readable = INIT | COMPLETE | TERMINATED | ERROR | me;
        match self {
            Call::SetDebugLogging | Call::Reset => any_but_fatal,
            Call::EnterInitializationMode => INSTANTIATED,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => COMPLETE | me,
            Call::FreeInstance => any_but_fatal | FATAL,
            Call::GetFloat64 | Call::GetInt32 | Call::GetBoolean | Call::GetString => readable,
            // Continuous-time mode changes only continuous inputs (Float64); the other types
            // change in event mode, or in step mode (FMI 3.0, sections 3.2.1 and 4.2.1).
            Call::SetFloat64 => INSTANTIATED | INIT | COMPLETE | me,
            Call::SetInt32 | Call::SetBoolean | Call::SetString => {
                INSTANTIATED | INIT | COMPLETE | EVENT
            }
            Call::GetFmuState
            | Call::SetFmuState
            | Call::FreeFmuState
            | Call::SerializedFmuStateSize
            | Call::SerializeFmuState
            | Call::DeserializeFmuState => any_but_fatal,
            Call::GetDirectionalDerivative | Call::GetAdjointDerivative => readable,
            Call::GetOutputDerivatives => COMPLETE | TERMINATED | ERROR,
            Call::DoStep => COMPLETE,
            // Only from event mode, which a co-simulation instance never enters.
            Call::EnterStepMode => EVENT,
            Call::EnterEventMode => me,
            Call::UpdateDiscreteStates | Call::EnterContinuousTimeMode => EVENT,
            Call::CompletedIntegratorStep | Call::SetContinuousStates => CONTINUOUS,
            Call::SetTime => me,
            Call::GetContinuousStateDerivatives
            | Call::GetEventIndicators
            | Call::GetContinuousStates => INIT | me | TERMINATED | ERROR,
            Call::GetNominalsOfContinuousStates => INSTANTIATED | INIT | me | TERMINATED | ERROR,
            // The numbers never change: any state.
            Call::GetNumberOfContinuousStates | Call::GetNumberOfEventIndicators => any_but_fatal,
            // Where the standard allows it; the FMU then refuses (no structural parameters).
            Call::EnterConfigurationMode => INSTANTIATED | COMPLETE | EVENT,
            Call::ExitConfigurationMode => 0,
            Call::EvaluateDiscreteStates | Call::Unsupported(_) => any_but_fatal,
            Call::SetupExperiment
            | Call::SetInputDerivatives
            | Call::CancelStep
            | Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => 0,
        }
    }

    /// Whether `standard`'s table allows this call in `state`.
    pub const fn allowed_in_standard(self, standard: Standard, state: State) -> bool {
        let mask = match standard {
            Standard::Fmi2 => self.allowed(),
            Standard::Fmi3 => self.allowed_fmi3(),
        };
        mask & state as u16 != 0
    }

    /// The interface this call belongs to; `None` for the functions both share.
    pub const fn interface(self) -> Option<Interface> {
        match self {
            Call::SetInputDerivatives
            | Call::GetOutputDerivatives
            | Call::DoStep
            | Call::CancelStep
            | Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => Some(Interface::CoSimulation),
            Call::EnterEventMode
            | Call::UpdateDiscreteStates
            | Call::EnterContinuousTimeMode
            | Call::CompletedIntegratorStep
            | Call::SetTime
            | Call::SetContinuousStates
            | Call::GetContinuousStateDerivatives
            | Call::GetEventIndicators
            | Call::GetContinuousStates
            | Call::GetNominalsOfContinuousStates => Some(Interface::ModelExchange),
            _ => None,
        }
    }

    /// The states in which the standard allows this call (of an instance of its interface).
    pub const fn allowed(self) -> u16 {
        let me = EVENT | CONTINUOUS;
        let any_but_fatal = INSTANTIATED
            | INIT
            | COMPLETE
            | IN_PROGRESS
            | FAILED
            | CANCELED
            | TERMINATED
            | ERROR
            | me;
        let settled = INSTANTIATED | INIT | COMPLETE | FAILED | CANCELED | TERMINATED | ERROR | me;
        let readable = INIT | COMPLETE | FAILED | CANCELED | TERMINATED | ERROR | me;
        match self {
            Call::SetDebugLogging => any_but_fatal,
            Call::SetupExperiment | Call::EnterInitializationMode => INSTANTIATED,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => COMPLETE | FAILED | me,
            Call::Reset => settled,
            // Freeing is always possible, so that no state can leak an instance.
            Call::FreeInstance => any_but_fatal | State::Fatal as u16,
            Call::GetFloat64 | Call::GetInt32 | Call::GetBoolean | Call::GetString => readable,
            Call::GetDirectionalDerivative => readable,
            // Continuous-time mode changes only continuous inputs, which are Real: Integer,
            // Boolean and String values change at events (FMI 2.0.4, section 3.2.3).
            Call::SetFloat64 => INSTANTIATED | INIT | COMPLETE | me,
            Call::SetInt32 | Call::SetBoolean | Call::SetString => {
                INSTANTIATED | INIT | COMPLETE | EVENT
            }
            Call::GetFmuState
            | Call::SetFmuState
            | Call::FreeFmuState
            | Call::SerializedFmuStateSize
            | Call::SerializeFmuState
            | Call::DeserializeFmuState => settled,
            Call::SetInputDerivatives => INSTANTIATED | INIT | COMPLETE,
            Call::GetOutputDerivatives => COMPLETE | FAILED | CANCELED | TERMINATED | ERROR,
            Call::DoStep => COMPLETE,
            Call::CancelStep => IN_PROGRESS,
            Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => COMPLETE | IN_PROGRESS | FAILED | CANCELED | TERMINATED,
            Call::EnterEventMode => me,
            Call::UpdateDiscreteStates | Call::EnterContinuousTimeMode => EVENT,
            Call::CompletedIntegratorStep | Call::SetContinuousStates => CONTINUOUS,
            Call::SetTime => me,
            Call::GetContinuousStateDerivatives => me | TERMINATED | ERROR,
            Call::GetEventIndicators | Call::GetContinuousStates => INIT | me | TERMINATED | ERROR,
            Call::GetNominalsOfContinuousStates => INSTANTIATED | me | TERMINATED | ERROR,
            // FMI 3.0 functions: not in the FMI 2.0 table.
            Call::EnterStepMode
            | Call::GetNumberOfContinuousStates
            | Call::GetNumberOfEventIndicators
            | Call::EnterConfigurationMode
            | Call::ExitConfigurationMode
            | Call::EvaluateDiscreteStates
            | Call::GetAdjointDerivative
            | Call::Unsupported(_) => 0,
        }
    }

    pub const fn allowed_in(self, state: State) -> bool {
        self.allowed() & state as u16 != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_only_after_initialization() {
        assert!(Call::DoStep.allowed_in(State::StepMode));
        for s in [
            State::Instantiated,
            State::InitializationMode,
            State::Terminated,
            State::Error,
        ] {
            assert!(!Call::DoStep.allowed_in(s), "{s:?}");
        }
    }

    #[test]
    fn nothing_but_free_is_allowed_when_fatal() {
        for call in [
            Call::SetDebugLogging,
            Call::Reset,
            Call::GetFloat64,
            Call::DoStep,
        ] {
            assert!(!call.allowed_in(State::Fatal), "{call:?}");
        }
        assert!(Call::FreeInstance.allowed_in(State::Fatal));
    }

    #[test]
    fn model_exchange_calls_follow_the_modes() {
        assert!(Call::SetContinuousStates.allowed_in(State::ContinuousTimeMode));
        assert!(!Call::SetContinuousStates.allowed_in(State::EventMode));
        assert!(Call::UpdateDiscreteStates.allowed_in(State::EventMode));
        assert!(!Call::UpdateDiscreteStates.allowed_in(State::ContinuousTimeMode));
        assert!(Call::GetNominalsOfContinuousStates.allowed_in(State::Instantiated));
        assert!(!Call::GetContinuousStateDerivatives.allowed_in(State::InitializationMode));
        assert!(Call::SetFloat64.allowed_in(State::ContinuousTimeMode));
        for call in [Call::SetInt32, Call::SetBoolean, Call::SetString] {
            assert!(call.allowed_in(State::EventMode), "{call:?}");
            assert!(!call.allowed_in(State::ContinuousTimeMode), "{call:?}");
        }
        assert_eq!(Call::DoStep.interface(), Some(Interface::CoSimulation));
        assert_eq!(Call::SetTime.interface(), Some(Interface::ModelExchange));
        assert_eq!(Call::GetFloat64.interface(), None);
    }

    #[test]
    fn the_fmi3_table_has_its_own_rows() {
        let fmi3 = |call: Call, s: State| call.allowed_in_standard(Standard::Fmi3, s);
        assert!(fmi3(Call::DoStep, State::StepMode));
        assert!(!fmi3(Call::DoStep, State::InitializationMode));
        // FMI 3.0 reads the model-exchange vectors in initialization mode, FMI 2.0 does not.
        assert!(fmi3(
            Call::GetContinuousStateDerivatives,
            State::InitializationMode
        ));
        assert!(!Call::GetContinuousStateDerivatives.allowed_in(State::InitializationMode));
        // FMI 2.0-only functions are allowed in no FMI 3.0 state, and the reverse.
        for s in [State::Instantiated, State::StepMode, State::EventMode] {
            assert!(!fmi3(Call::SetupExperiment, s));
            assert!(!fmi3(Call::SetInputDerivatives, s));
            assert!(!fmi3(Call::ExitConfigurationMode, s));
            assert!(!Call::GetNumberOfEventIndicators.allowed_in(s));
        }
        assert!(fmi3(Call::FreeInstance, State::Fatal));
        assert!(!fmi3(Call::Reset, State::Fatal));
        assert_eq!(Call::GetFloat64.name_in(Standard::Fmi3), "fmi3GetFloat64");
        assert_eq!(
            Call::UpdateDiscreteStates.name_in(Standard::Fmi3),
            "fmi3UpdateDiscreteStates"
        );
        assert_eq!(State::StepMode.name_in(Standard::Fmi3), "step mode");
        assert_eq!(Call::EnterEventMode.interface_in(Standard::Fmi3), None);
        assert_eq!(
            Call::EnterEventMode.interface_in(Standard::Fmi2),
            Some(Interface::ModelExchange)
        );
    }
}
