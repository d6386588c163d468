"""The functions each packaged FMU binary exports (FMI 2.0: 34 of co-simulation, 10 of model exchange;
FMI 3.0: all 75 of fmi3Functions.h) and the dynamic symbol table as `nm -D` reads it; shared by
tests/fmus/test_exports.py and the platform tests of tests/c_master/."""

import subprocess

FMUS = ("FlexibleJointPlant", "SmcHgoController", "EncoderSensor")

FMI2_CS_FUNCTIONS = frozenset("""
fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset
fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString
fmi2SetReal fmi2SetInteger fmi2SetBoolean fmi2SetString
fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate
fmi2SerializedFMUstateSize fmi2SerializeFMUstate fmi2DeSerializeFMUstate
fmi2GetDirectionalDerivative fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives
fmi2DoStep fmi2CancelStep
fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus fmi2GetStringStatus
""".split())

FMI2_ME_FUNCTIONS = frozenset("""
fmi2EnterEventMode fmi2NewDiscreteStates fmi2EnterContinuousTimeMode fmi2CompletedIntegratorStep
fmi2SetTime fmi2SetContinuousStates fmi2GetDerivatives fmi2GetEventIndicators fmi2GetContinuousStates
fmi2GetNominalsOfContinuousStates
""".split())
FMI2_FUNCTIONS = FMI2_CS_FUNCTIONS | FMI2_ME_FUNCTIONS

# FMI 3.0 (fmi3Functions.h of the standard, v3.0): all of them, for both interfaces and scheduled
# execution (which the FMUs refuse).
FMI3_FUNCTIONS = frozenset("""
fmi3GetVersion fmi3SetDebugLogging
fmi3InstantiateModelExchange fmi3InstantiateCoSimulation fmi3InstantiateScheduledExecution
fmi3FreeInstance fmi3EnterInitializationMode fmi3ExitInitializationMode fmi3EnterEventMode
fmi3Terminate fmi3Reset
fmi3GetFloat32 fmi3GetFloat64 fmi3GetInt8 fmi3GetUInt8 fmi3GetInt16 fmi3GetUInt16 fmi3GetInt32
fmi3GetUInt32 fmi3GetInt64 fmi3GetUInt64 fmi3GetBoolean fmi3GetString fmi3GetBinary fmi3GetClock
fmi3SetFloat32 fmi3SetFloat64 fmi3SetInt8 fmi3SetUInt8 fmi3SetInt16 fmi3SetUInt16 fmi3SetInt32
fmi3SetUInt32 fmi3SetInt64 fmi3SetUInt64 fmi3SetBoolean fmi3SetString fmi3SetBinary fmi3SetClock
fmi3GetNumberOfVariableDependencies fmi3GetVariableDependencies
fmi3GetFMUState fmi3SetFMUState fmi3FreeFMUState fmi3SerializedFMUStateSize
fmi3SerializeFMUState fmi3DeserializeFMUState
fmi3GetDirectionalDerivative fmi3GetAdjointDerivative
fmi3EnterConfigurationMode fmi3ExitConfigurationMode
fmi3GetIntervalDecimal fmi3GetIntervalFraction fmi3GetShiftDecimal fmi3GetShiftFraction
fmi3SetIntervalDecimal fmi3SetIntervalFraction fmi3SetShiftDecimal fmi3SetShiftFraction
fmi3EvaluateDiscreteStates fmi3UpdateDiscreteStates
fmi3EnterContinuousTimeMode fmi3CompletedIntegratorStep fmi3SetTime fmi3SetContinuousStates
fmi3GetContinuousStateDerivatives fmi3GetEventIndicators fmi3GetContinuousStates
fmi3GetNominalsOfContinuousStates fmi3GetNumberOfEventIndicators fmi3GetNumberOfContinuousStates
fmi3EnterStepMode fmi3GetOutputDerivatives fmi3DoStep fmi3ActivateModelPartition
""".split())
EXPORTED = FMI2_FUNCTIONS | FMI3_FUNCTIONS

# nm symbol types that denote code: text (T/t), weak (W/w), indirect function (i).
FUNCTION_TYPES = set("TtWwi")
# Types that are not functions (data, bss, read-only data, weak objects, absolute): ignored.
NON_FUNCTION_TYPES = set("DdBbRrVvAGgSs")


def dynamic_symbols(nm, so):
    out = subprocess.run([nm, "-D", "--defined-only", str(so)], check=True,
                         capture_output=True, text=True).stdout
    symbols = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3:
            _, kind, name = parts
        elif len(parts) == 2:  # absolute/undefined-address entries print no value
            kind, name = parts
        else:
            continue
        symbols.append((kind, name.split("@")[0]))
    return symbols
