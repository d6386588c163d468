"""The FMI 2.0 wrapper of the hostile suite: the C API (fmi2FunctionTypes.h) through ctypes, the
FMI 2.0.4 state tables (co-simulation, section 4.2.4: ALLOWED[CS]; model exchange, section 3.2.3:
ALLOWED[ME]) and Ctx2, the neutral calls of the cases made of fmi2* functions."""

import ctypes as C

from .common import (CANCELED, COMPLETE, CONT, CS, ERR, EVENT, FAILED, IN_PROGRESS, INIT, INST, OK, TERMINATED, AUTO,
                     LIBC, Ctx, array_of, bind, expect, fmu_state_names, fmu_state_signatures, neutral_names)

# fmi2Boolean is int, fmi2ValueReference unsigned int.
c_vr = C.c_uint
c_bool = C.c_int
c_comp = C.c_void_p
c_state = C.c_void_p
LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p)
ALLOC = C.CFUNCTYPE(C.c_void_p, C.c_size_t, C.c_size_t)
FREE = C.CFUNCTYPE(None, C.c_void_p)
STEP_FINISHED = C.CFUNCTYPE(None, C.c_void_p, C.c_int)


class EventInfo(C.Structure):
    _fields_ = [("newDiscreteStatesNeeded", c_bool), ("terminateSimulation", c_bool),
                ("nominalsOfContinuousStatesChanged", c_bool), ("valuesOfContinuousStatesChanged", c_bool),
                ("nextEventTimeDefined", c_bool), ("nextEventTime", C.c_double)]


class Callbacks(C.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", ALLOC), ("freeMemory", FREE),
                ("stepFinished", STEP_FINISHED), ("componentEnvironment", C.c_void_p)]


P = C.POINTER
FMU_STATE = fmu_state_names(2, "FMUstate", "DeSerialize")
_values = {"Real": C.c_double, "Integer": C.c_int, "Boolean": c_bool, "String": C.c_char_p}
SIGNATURES = {
    "fmi2GetTypesPlatform": (C.c_char_p, []),
    "fmi2GetVersion": (C.c_char_p, []),
    "fmi2SetDebugLogging": (C.c_int, [c_comp, c_bool, C.c_size_t, P(C.c_char_p)]),
    "fmi2Instantiate": (c_comp, [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, P(Callbacks),
                                 c_bool, c_bool]),
    "fmi2FreeInstance": (None, [c_comp]),
    "fmi2SetupExperiment": (C.c_int, [c_comp, c_bool, C.c_double, C.c_double, c_bool, C.c_double]),
    **{f: (C.c_int, [c_comp]) for f in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode",
                                        "fmi2Terminate", "fmi2Reset", "fmi2CancelStep", "fmi2EnterEventMode",
                                        "fmi2EnterContinuousTimeMode")},
    **{f"fmi2{io}{t}": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(ty)])
       for t, ty in _values.items() for io in ("Get", "Set")},
    **fmu_state_signatures(FMU_STATE),
    "fmi2GetDirectionalDerivative": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(c_vr), C.c_size_t,
                                               P(C.c_double), P(C.c_double)]),
    **{f: (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(C.c_int), P(C.c_double)])
       for f in ("fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives")},
    "fmi2DoStep": (C.c_int, [c_comp, C.c_double, C.c_double, c_bool]),
    **{f"fmi2Get{t}Status": (C.c_int, [c_comp, C.c_int, P(ty)])
       for t, ty in (("", C.c_int), ("Real", C.c_double), ("Integer", C.c_int), ("Boolean", c_bool),
                     ("String", C.c_char_p))},
    # Model Exchange (fmi2FunctionTypes.h, section 3.2)
    "fmi2NewDiscreteStates": (C.c_int, [c_comp, P(EventInfo)]),
    "fmi2CompletedIntegratorStep": (C.c_int, [c_comp, c_bool, P(c_bool), P(c_bool)]),
    "fmi2SetTime": (C.c_int, [c_comp, C.c_double]),
    **{f: (C.c_int, [c_comp, P(C.c_double), C.c_size_t])
       for f in ("fmi2SetContinuousStates", "fmi2GetDerivatives", "fmi2GetEventIndicators",
                 "fmi2GetContinuousStates", "fmi2GetNominalsOfContinuousStates")},
}
NO_INSTANCE = ("fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate")
ME_FUNCTIONS = ("fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
                "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetDerivatives",
                "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetNominalsOfContinuousStates")
CS_FUNCTIONS = ("fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep",
                *(f"fmi2Get{t}Status" for t in ("", "Real", "Integer", "Boolean", "String")))

# --------------------------------------------------------------------------------------------
# The FMI 2.0.4 co-simulation state table (section 4.2.4), written from the standard.

_settled = {INST, INIT, COMPLETE, FAILED, CANCELED, TERMINATED, ERR}
_readable = {INIT, COMPLETE, FAILED, CANCELED, TERMINATED, ERR}
_types = ("Real", "Integer", "Boolean", "String")
ALLOWED_CS = {
    "fmi2SetDebugLogging": _settled | {IN_PROGRESS},
    "fmi2SetupExperiment": {INST},
    "fmi2EnterInitializationMode": {INST},
    "fmi2ExitInitializationMode": {INIT},
    "fmi2Terminate": {COMPLETE, FAILED},
    "fmi2Reset": set(_settled),
    "fmi2FreeInstance": set(_settled),
    **{f"fmi2Get{t}": set(_readable) for t in _types},
    **{f"fmi2Set{t}": {INST, INIT, COMPLETE} for t in _types},
    **{f: set(_settled) for f in FMU_STATE.values()},
    "fmi2GetDirectionalDerivative": set(_readable),
    "fmi2SetRealInputDerivatives": {INST, INIT, COMPLETE},
    "fmi2GetRealOutputDerivatives": {COMPLETE, FAILED, CANCELED, TERMINATED, ERR},
    "fmi2DoStep": {COMPLETE},
    "fmi2CancelStep": {IN_PROGRESS},
    **{f"fmi2Get{t}Status": {COMPLETE, IN_PROGRESS, FAILED, CANCELED, TERMINATED} for t in ("", *_types)},
    **{f: set() for f in ME_FUNCTIONS},  # a co-simulation instance refuses them all
}
# Reachable from outside: fmi2DoStep is synchronous and never returns fmi2Discard or fmi2Pending
# here, so "step in progress", "step failed" and "step canceled" cannot be entered.
REACHABLE_CS = (INST, INIT, COMPLETE, TERMINATED, ERR)

# The FMI 2.0.4 model-exchange state table (section 3.2.3), written from the standard. The
# functions of co-simulation only are allowed nowhere in a model-exchange instance.
_me_all = {INST, INIT, EVENT, CONT, TERMINATED, ERR}
_me_readable = {INIT, EVENT, CONT, TERMINATED, ERR}
ALLOWED_ME = {
    "fmi2SetDebugLogging": set(_me_all),
    "fmi2SetupExperiment": {INST},
    "fmi2EnterInitializationMode": {INST},
    "fmi2ExitInitializationMode": {INIT},
    "fmi2Terminate": {EVENT, CONT},
    "fmi2Reset": set(_me_all),
    "fmi2FreeInstance": set(_me_all),
    **{f"fmi2Get{t}": set(_me_readable) for t in _types},
    # Real: in continuous-time mode the continuous inputs only (checked per variable)
    "fmi2SetReal": {INST, INIT, EVENT, CONT},
    **{f"fmi2Set{t}": {INST, INIT, EVENT} for t in ("Integer", "Boolean", "String")},
    **{f: set(_me_all) for f in FMU_STATE.values()},
    "fmi2GetDirectionalDerivative": set(_me_readable),
    "fmi2EnterEventMode": {EVENT, CONT},
    "fmi2NewDiscreteStates": {EVENT},
    "fmi2EnterContinuousTimeMode": {EVENT},
    "fmi2CompletedIntegratorStep": {CONT},
    "fmi2SetTime": {EVENT, CONT},
    "fmi2SetContinuousStates": {CONT},
    "fmi2GetEventIndicators": set(_me_readable),
    "fmi2GetContinuousStates": set(_me_readable),
    "fmi2GetDerivatives": {EVENT, CONT, TERMINATED, ERR},
    "fmi2GetNominalsOfContinuousStates": {INST, EVENT, CONT, TERMINATED, ERR},
    **{f: set() for f in CS_FUNCTIONS},
}
# The model-exchange states a master reaches: every one. The error state, which no call of these
# models' model exchange enters, by restoring an FMU state a co-simulation instance took in it
# (the states both interfaces share carry nothing of either).
REACHABLE_ME = (INST, INIT, EVENT, CONT, TERMINATED, ERR)
INSTANCE_FUNCTIONS = sorted(f for f in ALLOWED_CS if f != "fmi2FreeInstance")

vrs, ints = array_of(c_vr), array_of(C.c_int)


class Ctx2(Ctx, fmi=2, signatures=SIGNATURES, allowed=(ALLOWED_CS, ALLOWED_ME), reachable=(REACHABLE_CS, REACHABLE_ME),
           one_interface=(CS_FUNCTIONS, ME_FUNCTIONS)):
    """The neutral calls of the cases through the fmi2* functions."""

    STEP = COMPLETE
    STATE_FUNCTIONS = INSTANCE_FUNCTIONS
    NAMES = {**neutral_names(2, FMU_STATE, "GetDerivatives"), "set_input_derivatives": "fmi2SetRealInputDerivatives"}
    VALUE_TYPES = _values
    FUNCTIONS = {"setup": "fmi2SetupExperiment", "enter_init": "fmi2EnterInitializationMode",
                 "do_step": "fmi2DoStep", "get_output_derivatives": "fmi2GetRealOutputDerivatives",
                 "update_discrete_states": "fmi2NewDiscreteStates"}
    UPDATE_DISCRETE_STATES_OUTPUTS = ("eventInfo",)

    def __init__(self, unzip_dir):
        super().__init__(unzip_dir)

        def logger(_env, instance, status, category, message):
            text = (message or b"").decode("utf-8", "replace").replace("%%", "%")
            self.log.append(((instance or b"").decode("utf-8", "replace"), status,
                             (category or b"").decode(), text))

        self._logger = LOGGER(logger)
        self._alloc = ALLOC(lambda n, size: LIBC.calloc(n, size))
        self._free = FREE(lambda p: LIBC.free(p))
        self.callbacks = Callbacks(self._logger, self._alloc, self._free, STEP_FINISHED(), None)

    # ---- the neutral calls

    def instantiate(self, name=AUTO, kind=CS, guid=None, callbacks="default", logging_on=1):
        """callbacks: "default", or a pointer to (or None for) fmi2CallbackFunctions; name None
        passes NULL."""
        name = name if name is not AUTO else f"{self.md.identifier}_{next(self.names)}"
        cb = C.byref(self.callbacks) if callbacks == "default" else callbacks
        return self.lib.fmi2Instantiate(
            None if name is None else name.encode(), kind,
            (self.md.guid if guid is None else guid).encode() if guid is not False else None,
            b"file:///nonexistent", cb, 0, logging_on)

    def setup(self, c, start=0.0, stop=None):
        """The call that takes the experiment: fmi2SetupExperiment."""
        return self.lib.fmi2SetupExperiment(c, 0, 0.0, start, stop is not None, stop or 0.0)

    def enter_init(self, c, start=0.0, stop=None):
        expect(self.setup(c, start, stop), OK, "fmi2SetupExperiment")
        return self.lib.fmi2EnterInitializationMode(c)

    def step(self, c, t, h):
        """(status, the step's outputs: FMI 2.0 has none)."""
        return self.lib.fmi2DoStep(c, t, h, 1), None, None

    @staticmethod
    def fname(io, ty):
        return f"fmi2{io}{ty}"

    def get(self, ty, c, vr, n, values, nvalues=None):
        return getattr(self.lib, f"fmi2Get{ty}")(c, vr, n, values)

    def set(self, ty, c, vr, n, values, nvalues=None):
        return getattr(self.lib, f"fmi2Set{ty}")(c, vr, n, values)

    vrs = staticmethod(vrs)
    boolean = staticmethod(c_bool)

    def get_output_derivatives(self, c, vr, n, order, values, nvalues=None):
        return self.lib.fmi2GetRealOutputDerivatives(c, vr, n, order, values)

    def update_discrete_states(self, c):
        """(status, [the five flags], nextEventTime) of fmi2NewDiscreteStates."""
        info = EventInfo(7, 7, 7, 7, 7, -1.0)
        got = self.lib.fmi2NewDiscreteStates(c, C.byref(info))
        return got, [info.newDiscreteStatesNeeded, info.terminateSimulation, info.nominalsOfContinuousStatesChanged,
                     info.valuesOfContinuousStatesChanged, info.nextEventTimeDefined], info.nextEventTime

    def update_discrete_states_null_calls(self, c):
        """fmi2NewDiscreteStates with its one output NULL."""
        return [lambda: self.lib.fmi2NewDiscreteStates(c, None)]

    def other_standard_functions(self):
        """Every fmi3* function that takes an instance (the library exports both standards)."""
        from . import fmi3
        functions = sorted(set(fmi3.SIGNATURES) - set(fmi3.NO_INSTANCE))
        bind(self.lib.dll, {f: fmi3.SIGNATURES[f] for f in functions}, self.lib)
        return functions

