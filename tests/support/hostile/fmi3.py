"""The FMI 3.0 wrapper of the hostile suite: the fmi3* functions (fmi3Functions.h) through ctypes,
the FMI 3.0.1 state tables and Ctx3, the neutral calls of the cases made of fmi3* functions.

The expected behaviour is FMI 3.0.1: the state tables of co-simulation (section 4.2, these FMUs
have hasEventMode = false, so event mode is never entered) and model exchange (section 3.2) as
written below in ALLOWED[CS] and ALLOWED[ME], fmi3Error for a call in a state the table forbids and
for illegal arguments (section 2.3.1), after which the instance is unchanged and usable; the
functions for what these FMUs do not have (UNSUPPORTED) return fmi3Error with a message in any
state; fmi3InstantiateScheduledExecution returns NULL."""

import ctypes as C

from .common import (AUTO, CONT, CS, ERR, EVENT, INIT, INST, STEP_MODE as STEP, TERMINATED, Ctx, array_of, bind,
                     fmu_state_names, fmu_state_signatures, neutral_names)

c_b3 = C.c_bool  # fmi3Boolean
c_vr3 = C.c_uint32
c_comp = C.c_void_p
c_state = C.c_void_p
LOGGER3 = C.CFUNCTYPE(None, C.c_void_p, C.c_int, C.c_char_p, C.c_char_p)

P = C.POINTER
FMU_STATE = fmu_state_names(3, "FMUState", "Deserialize")
_vr_array = [c_comp, P(c_vr3), C.c_size_t]
_typed = {"Float32": C.c_float, "Float64": C.c_double, "Int8": C.c_int8, "UInt8": C.c_uint8,
          "Int16": C.c_int16, "UInt16": C.c_uint16, "Int32": C.c_int32, "UInt32": C.c_uint32,
          "Int64": C.c_int64, "UInt64": C.c_uint64, "Boolean": c_b3, "String": C.c_char_p}
SIGNATURES = {
    "fmi3GetVersion": (C.c_char_p, []),
    "fmi3SetDebugLogging": (C.c_int, [c_comp, c_b3, C.c_size_t, P(C.c_char_p)]),
    "fmi3InstantiateModelExchange": (c_comp, [C.c_char_p, C.c_char_p, C.c_char_p, c_b3, c_b3, C.c_void_p,
                                              LOGGER3]),
    "fmi3InstantiateCoSimulation": (c_comp, [C.c_char_p, C.c_char_p, C.c_char_p, c_b3, c_b3, c_b3, c_b3,
                                             P(c_vr3), C.c_size_t, C.c_void_p, LOGGER3, C.c_void_p]),
    "fmi3InstantiateScheduledExecution": (c_comp, [C.c_char_p, C.c_char_p, C.c_char_p, c_b3, c_b3, C.c_void_p,
                                                   LOGGER3, C.c_void_p, C.c_void_p, C.c_void_p]),
    "fmi3FreeInstance": (None, [c_comp]),
    "fmi3EnterInitializationMode": (C.c_int, [c_comp, c_b3, C.c_double, C.c_double, c_b3, C.c_double]),
    **{f: (C.c_int, [c_comp]) for f in ("fmi3ExitInitializationMode", "fmi3EnterEventMode", "fmi3Terminate",
                                        "fmi3Reset", "fmi3EnterConfigurationMode", "fmi3ExitConfigurationMode",
                                        "fmi3EvaluateDiscreteStates", "fmi3EnterContinuousTimeMode",
                                        "fmi3EnterStepMode")},
    **{f"fmi3{io}{t}": (C.c_int, [*_vr_array, P(ty), C.c_size_t]) for t, ty in _typed.items()
       for io in ("Get", "Set")},
    **{f"fmi3{io}Binary": (C.c_int, [*_vr_array, P(C.c_size_t), P(C.c_void_p), C.c_size_t]) for io in ("Get", "Set")},
    **{f"fmi3{io}Clock": (C.c_int, [*_vr_array, P(c_b3)]) for io in ("Get", "Set")},
    "fmi3GetNumberOfVariableDependencies": (C.c_int, [c_comp, c_vr3, P(C.c_size_t)]),
    "fmi3GetVariableDependencies": (C.c_int, [c_comp, c_vr3, P(C.c_size_t), P(c_vr3), P(C.c_size_t),
                                              P(C.c_int), C.c_size_t]),
    **fmu_state_signatures(FMU_STATE),
    **{f: (C.c_int, [c_comp, P(c_vr3), C.c_size_t, P(c_vr3), C.c_size_t, P(C.c_double), C.c_size_t,
                     P(C.c_double), C.c_size_t])
       for f in ("fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative")},
    "fmi3GetIntervalDecimal": (C.c_int, [*_vr_array, P(C.c_double), P(C.c_int)]),
    "fmi3GetIntervalFraction": (C.c_int, [*_vr_array, P(C.c_uint64), P(C.c_uint64), P(C.c_int)]),
    "fmi3GetShiftDecimal": (C.c_int, [*_vr_array, P(C.c_double)]),
    "fmi3GetShiftFraction": (C.c_int, [*_vr_array, P(C.c_uint64), P(C.c_uint64)]),
    "fmi3SetIntervalDecimal": (C.c_int, [*_vr_array, P(C.c_double)]),
    "fmi3SetIntervalFraction": (C.c_int, [*_vr_array, P(C.c_uint64), P(C.c_uint64)]),
    "fmi3SetShiftDecimal": (C.c_int, [*_vr_array, P(C.c_double)]),
    "fmi3SetShiftFraction": (C.c_int, [*_vr_array, P(C.c_uint64), P(C.c_uint64)]),
    "fmi3UpdateDiscreteStates": (C.c_int, [c_comp, *[P(c_b3)] * 5, P(C.c_double)]),
    "fmi3CompletedIntegratorStep": (C.c_int, [c_comp, c_b3, P(c_b3), P(c_b3)]),
    "fmi3SetTime": (C.c_int, [c_comp, C.c_double]),
    "fmi3SetContinuousStates": (C.c_int, [c_comp, P(C.c_double), C.c_size_t]),
    **{f: (C.c_int, [c_comp, P(C.c_double), C.c_size_t])
       for f in ("fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetContinuousStates",
                 "fmi3GetNominalsOfContinuousStates")},
    "fmi3GetNumberOfEventIndicators": (C.c_int, [c_comp, P(C.c_size_t)]),
    "fmi3GetNumberOfContinuousStates": (C.c_int, [c_comp, P(C.c_size_t)]),
    "fmi3GetOutputDerivatives": (C.c_int, [*_vr_array, P(C.c_int32), P(C.c_double), C.c_size_t]),
    "fmi3DoStep": (C.c_int, [c_comp, C.c_double, C.c_double, c_b3, P(c_b3), P(c_b3), P(c_b3), P(C.c_double)]),
    "fmi3ActivateModelPartition": (C.c_int, [c_comp, c_vr3, C.c_double]),
}
NO_INSTANCE = ("fmi3GetVersion", "fmi3InstantiateModelExchange", "fmi3InstantiateCoSimulation",
               "fmi3InstantiateScheduledExecution")

# What these FMUs do not have: fmi3Error with a message, in every state (the FMU has nothing to
# check the state against first). fmi3EnterStepMode: co-simulation without event mode.
UNSUPPORTED = tuple(
    [f"fmi3{io}{t}" for io in ("Get", "Set") for t in ("Float32", "Int8", "UInt8", "Int16", "UInt16", "UInt32",
                                                      "Int64", "UInt64", "Binary", "Clock")]
    + [f"fmi3{io}{k}{r}" for io in ("Get", "Set") for k in ("Interval", "Shift") for r in ("Decimal", "Fraction")]
    + ["fmi3GetNumberOfVariableDependencies", "fmi3GetVariableDependencies", "fmi3GetDirectionalDerivative",
       "fmi3GetAdjointDerivative", "fmi3EvaluateDiscreteStates", "fmi3ActivateModelPartition",
       "fmi3EnterConfigurationMode", "fmi3EnterStepMode"])

# --------------------------------------------------------------------------------------------
# FMI 3.0.1 state tables, written from the standard for what these FMUs declare: co-simulation
# (section 4.2: no event mode, no intermediate update, no configuration mode entered) and model
# exchange (section 3.2). The error state allows the getters and the FMU-state functions.

_all = {INST, INIT, STEP, EVENT, CONT, TERMINATED, ERR}
_readable = {INIT, STEP, EVENT, CONT, TERMINATED, ERR}
_common = {
    "fmi3SetDebugLogging": set(_all),
    "fmi3EnterInitializationMode": {INST},
    "fmi3ExitInitializationMode": {INIT},
    "fmi3Terminate": {STEP, EVENT, CONT},
    "fmi3Reset": set(_all),
    **{f"fmi3Get{t}": set(_readable) for t in ("Float64", "Int32", "Boolean", "String")},
    # Float64: in continuous-time mode the continuous inputs only (checked per variable)
    "fmi3SetFloat64": {INST, INIT, STEP, EVENT, CONT},
    **{f"fmi3Set{t}": {INST, INIT, STEP, EVENT} for t in ("Int32", "Boolean", "String")},
    **{f: set(_all) for f in FMU_STATE.values()},
    "fmi3ExitConfigurationMode": set(),  # configuration mode is never entered
    "fmi3EnterEventMode": {EVENT, CONT},  # co-simulation: only with event mode, which these FMUs lack
    "fmi3UpdateDiscreteStates": {EVENT},
}
CS_ONLY = ("fmi3DoStep", "fmi3GetOutputDerivatives")
ME_ONLY = ("fmi3EnterContinuousTimeMode", "fmi3CompletedIntegratorStep", "fmi3SetTime", "fmi3SetContinuousStates",
           "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetContinuousStates",
           "fmi3GetNominalsOfContinuousStates", "fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates")
ALLOWED_CS = {
    **_common,
    "fmi3DoStep": {STEP},
    "fmi3GetOutputDerivatives": {STEP, TERMINATED, ERR},
    **{f: set() for f in ME_ONLY},
    "fmi3EnterEventMode": set(),
    "fmi3UpdateDiscreteStates": set(),
}
ALLOWED_ME = {
    **_common,
    **{f: set() for f in CS_ONLY},
    "fmi3EnterContinuousTimeMode": {EVENT},
    "fmi3CompletedIntegratorStep": {CONT},
    "fmi3SetTime": {EVENT, CONT},
    "fmi3SetContinuousStates": {CONT},
    **{f: {INIT, EVENT, CONT, TERMINATED, ERR}
       for f in ("fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetContinuousStates")},
    "fmi3GetNominalsOfContinuousStates": {INST, INIT, EVENT, CONT, TERMINATED, ERR},
    # constants of the description: in any state
    **{f: {INST, INIT, EVENT, CONT, TERMINATED, ERR}
       for f in ("fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates")},
}
ALWAYS = ("fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates")
REACHABLE_CS = (INST, INIT, STEP, TERMINATED, ERR)
REACHABLE_ME = (INST, INIT, EVENT, CONT, TERMINATED, ERR)
STATE_FUNCTIONS = sorted(ALLOWED_CS)

b3, vrs3 = array_of(c_b3), array_of(c_vr3)
_values = {"Real": C.c_double, "Integer": C.c_int32, "Boolean": c_b3, "String": C.c_char_p}
_fmi3_type = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}


class Ctx3(Ctx, fmi=3, signatures=SIGNATURES, allowed=(ALLOWED_CS, ALLOWED_ME), reachable=(REACHABLE_CS, REACHABLE_ME),
           one_interface=(CS_ONLY, ME_ONLY)):
    """The neutral calls of the cases through the fmi3* functions. The logger gets the instance name
    through instanceEnvironment (FMI 3.0 passes no instance name)."""

    STEP = STEP
    STATE_FUNCTIONS = STATE_FUNCTIONS
    UNSUPPORTED = UNSUPPORTED
    ALWAYS = ALWAYS
    # FMI 3.0 functions of both interfaces, without event mode refused in any words
    UNWORDED = ("fmi3EnterEventMode", "fmi3UpdateDiscreteStates")
    NAMES = neutral_names(3, FMU_STATE, "GetContinuousStateDerivatives")
    VALUE_TYPES = _values
    FUNCTIONS = {"setup": "fmi3EnterInitializationMode", "enter_init": "fmi3EnterInitializationMode",
                 "do_step": "fmi3DoStep", "get_output_derivatives": "fmi3GetOutputDerivatives",
                 "update_discrete_states": "fmi3UpdateDiscreteStates"}

    def __init__(self, unzip_dir):
        super().__init__(unzip_dir)
        self.envs = {}

        def logger3(env, status, category, message):
            name = C.string_at(env).decode() if env else ""
            self.log.append((name, status, (category or b"").decode(),
                             (message or b"").decode("utf-8", "replace")))

        self._logger3 = LOGGER3(logger3)

    def env(self, name):
        return C.addressof(self.envs.setdefault(name, C.create_string_buffer(name.encode())))

    # ---- the neutral calls

    def instantiate(self, name=AUTO, kind=CS, guid=None, callbacks="default", logging_on=1):
        """callbacks: "default" (the logger), None (logMessage NULL); name None passes NULL."""
        name = name if name is not AUTO else f"{self.md.identifier}_{next(self.names)}"
        token = (self.md.guid if guid is None else guid).encode() if guid is not False else None
        logger = self._logger3 if callbacks == "default" else LOGGER3()
        env = self.env(name) if name else None
        raw = None if name is None else name.encode()
        if kind == CS:
            return self.lib.fmi3InstantiateCoSimulation(raw, token, b"file:///nonexistent", 0, logging_on, 0, 0,
                                                       None, 0, env, logger, None)
        return self.lib.fmi3InstantiateModelExchange(raw, token, b"file:///nonexistent", 0, logging_on, env, logger)

    def setup(self, c, start=0.0, stop=None):
        """The call that takes the experiment: fmi3EnterInitializationMode."""
        return self.lib.fmi3EnterInitializationMode(c, 0, 0.0, start, stop is not None, stop or 0.0)

    enter_init = setup

    def step(self, c, t, h, outs=True):
        """fmi3DoStep with the four outputs (or NULL ones); (status, [3 flags], lastSuccessfulTime)."""
        flags, last = [c_b3(True) for _ in range(3)], C.c_double(-7.0)
        args = [C.byref(f) for f in flags] + [C.byref(last)] if outs is True else outs
        got = self.lib.fmi3DoStep(c, t, h, 1, *args)
        return got, [f.value for f in flags], last.value

    @staticmethod
    def fname(io, ty):
        return f"fmi3{io}{_fmi3_type[ty]}"

    def get(self, ty, c, vr, n, values, nvalues=None):
        return getattr(self.lib, self.fname("Get", ty))(c, vr, n, values, n if nvalues is None else nvalues)

    def set(self, ty, c, vr, n, values, nvalues=None):
        return getattr(self.lib, self.fname("Set", ty))(c, vr, n, values, n if nvalues is None else nvalues)

    vrs = staticmethod(vrs3)

    @staticmethod
    def boolean(x):
        return c_b3(bool(x))

    def get_output_derivatives(self, c, vr, n, order, values, nvalues=None):
        return self.lib.fmi3GetOutputDerivatives(c, vr, n, order, values, n if nvalues is None else nvalues)

    def update_discrete_states(self, c):
        """(status, [the five flags], nextEventTime) of fmi3UpdateDiscreteStates."""
        flags, t_next = [c_b3(True) for _ in range(5)], C.c_double(-1.0)
        got = self.lib.fmi3UpdateDiscreteStates(c, *map(C.byref, flags), C.byref(t_next))
        return got, [f.value for f in flags], t_next.value

    def update_discrete_states_null_calls(self, c):
        """fmi3UpdateDiscreteStates with one of its six outputs NULL."""
        calls = []
        for k in range(6):
            outs = [C.byref(c_b3()) for _ in range(5)] + [C.byref(C.c_double())]
            outs[k] = None
            calls.append(lambda outs=outs: self.lib.fmi3UpdateDiscreteStates(c, *outs))
        return calls

    def other_standard_functions(self):
        """Every fmi2* function that takes an instance (the library exports both standards)."""
        from . import fmi2
        functions = sorted(f for f in fmi2.SIGNATURES if f not in fmi2.NO_INSTANCE)
        bind(self.lib.dll, {f: fmi2.SIGNATURES[f] for f in functions}, self.lib)
        return functions

