//! FMI 3.0's words and table (FMI 3.0, sections 3.2 and 4.2): the C name of each function, the
//! interface it belongs to, the states in which it may be called, the names of the states, and
//! the functions for what these FMUs do not have ([`Unsupported`]).

use super::*;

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

/// The state's name in FMI 3.0's words (FMI 2.0's step complete is its step mode).
pub const fn state_name(state: State) -> &'static str {
    match state {
        State::Instantiated => "instantiated",
        State::InitializationMode => "initialization mode",
        State::StepMode => "step mode",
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

/// The C name of each function in FMI 3.0 (the FMI 2.0-only ones keep their FMI 2.0 name: an FMI
/// 3.0 instance never receives them).
pub const fn name(call: Call) -> &'static str {
    match call {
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
        Call::SetInputDerivatives
        | Call::CancelStep
        | Call::GetStatus
        | Call::GetRealStatus
        | Call::GetIntegerStatus
        | Call::GetBooleanStatus
        | Call::GetStringStatus => super::fmi2::name(call),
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

/// The interface each function belongs to in FMI 3.0; `None` for the functions both share. Event
/// mode and its discrete-state update are co-simulation's too (when it has event mode).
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
        | Call::GetStringStatus
        | Call::EnterStepMode
        | Call::EvaluateDiscreteStates => Some(Interface::CoSimulation),
        Call::EnterContinuousTimeMode
        | Call::CompletedIntegratorStep
        | Call::SetTime
        | Call::SetContinuousStates
        | Call::GetContinuousStateDerivatives
        | Call::GetEventIndicators
        | Call::GetContinuousStates
        | Call::GetNominalsOfContinuousStates
        | Call::GetNumberOfContinuousStates
        | Call::GetNumberOfEventIndicators => Some(Interface::ModelExchange),
        _ => None,
    }
}

/// The FMI 3.0 table: the states in which FMI 3.0 allows this call (of an instance of its
/// interface). The FMI 2.0-only functions (`fmi2SetupExperiment`, the input derivatives,
/// `fmi2CancelStep`, the status calls) are allowed in none.
pub const fn allowed(call: Call) -> u16 {
    let me = EVENT | CONTINUOUS;
    let any_but_fatal = INSTANTIATED | INIT | COMPLETE | TERMINATED | ERROR | me;
    let readable = INIT | COMPLETE | TERMINATED | ERROR | me;
    match call {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn fmi2_allows(call: Call, state: State) -> bool {
        call.allowed_in_standard(Standard::Fmi2, state)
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
        assert!(!fmi2_allows(
            Call::GetContinuousStateDerivatives,
            State::InitializationMode
        ));
        // FMI 2.0-only functions are allowed in no FMI 3.0 state, and the reverse.
        for s in [State::Instantiated, State::StepMode, State::EventMode] {
            assert!(!fmi3(Call::SetupExperiment, s));
            assert!(!fmi3(Call::SetInputDerivatives, s));
            assert!(!fmi3(Call::ExitConfigurationMode, s));
            assert!(!fmi2_allows(Call::GetNumberOfEventIndicators, s));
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
