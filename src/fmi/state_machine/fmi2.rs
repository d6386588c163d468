//! FMI 2.0's words and table: the C name of each function, the interface it belongs to, the states
//! in which it may be called (FMI 2.0.4, sections 3.2.3 for Model Exchange and 4.2.4 for
//! Co-Simulation), and the names of the states.

use super::*;

/// The state's name in FMI 2.0's words.
pub const fn state_name(state: State) -> &'static str {
    match state {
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

/// The C name of each function in FMI 2.0 (the FMI 3.0-only ones keep their FMI 3.0 name: an FMI
/// 2.0 instance never receives them).
pub const fn name(call: Call) -> &'static str {
    match call {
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

/// The interface each function belongs to in FMI 2.0; `None` for the functions both share.
pub const fn interface(call: Call) -> Option<Interface> {
    match call {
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

/// The FMI 2.0 table (FMI 2.0.4, sections 3.2.3 and 4.2.4): the states in which each function may
/// be called (by an instance of its interface).
pub const fn allowed(call: Call) -> u16 {
    let me = EVENT | CONTINUOUS;
    let any_but_fatal =
        INSTANTIATED | INIT | COMPLETE | IN_PROGRESS | FAILED | CANCELED | TERMINATED | ERROR | me;
    let settled = INSTANTIATED | INIT | COMPLETE | FAILED | CANCELED | TERMINATED | ERROR | me;
    let readable = INIT | COMPLETE | FAILED | CANCELED | TERMINATED | ERROR | me;
    match call {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn fmi2_allows(call: Call, state: State) -> bool {
        call.allowed_in_standard(Standard::Fmi2, state)
    }

    #[test]
    fn do_step_only_after_initialization() {
        assert!(fmi2_allows(Call::DoStep, State::StepMode));
        for s in [
            State::Instantiated,
            State::InitializationMode,
            State::Terminated,
            State::Error,
        ] {
            assert!(!fmi2_allows(Call::DoStep, s), "{s:?}");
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
            assert!(!fmi2_allows(call, State::Fatal), "{call:?}");
        }
        assert!(fmi2_allows(Call::FreeInstance, State::Fatal));
    }

    #[test]
    fn model_exchange_calls_follow_the_modes() {
        assert!(fmi2_allows(
            Call::SetContinuousStates,
            State::ContinuousTimeMode
        ));
        assert!(!fmi2_allows(Call::SetContinuousStates, State::EventMode));
        assert!(fmi2_allows(Call::UpdateDiscreteStates, State::EventMode));
        assert!(!fmi2_allows(
            Call::UpdateDiscreteStates,
            State::ContinuousTimeMode
        ));
        assert!(fmi2_allows(
            Call::GetNominalsOfContinuousStates,
            State::Instantiated
        ));
        assert!(!fmi2_allows(
            Call::GetContinuousStateDerivatives,
            State::InitializationMode
        ));
        assert!(fmi2_allows(Call::SetFloat64, State::ContinuousTimeMode));
        for call in [Call::SetInt32, Call::SetBoolean, Call::SetString] {
            assert!(fmi2_allows(call, State::EventMode), "{call:?}");
            assert!(!fmi2_allows(call, State::ContinuousTimeMode), "{call:?}");
        }
        assert_eq!(interface(Call::DoStep), Some(Interface::CoSimulation));
        assert_eq!(interface(Call::SetTime), Some(Interface::ModelExchange));
        assert_eq!(interface(Call::GetFloat64), None);
    }
}
