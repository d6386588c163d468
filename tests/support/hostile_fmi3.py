"""The FMI 3.0 cases of tests/support/hostile_driver.py: the fmi3* entry points of an FMI 3.0 archive
(dist/fmi3/<Model>.fmu) called through ctypes with hostile arguments, co-simulation and model
exchange. hostile_driver.py runs these (CASES3) when the unzipped description is FMI 3.0; the
machinery (the log, "changes nothing", the counts) is hostile_driver's Ctx.

The expected behaviour is FMI 3.0.1: the state tables of co-simulation (section 4.2, these FMUs
have hasEventMode = false, so event mode is never entered) and model exchange (section 3.2) as
written below in ALLOWED3 and ALLOWED3_ME, fmi3Error for a call in a state the table forbids and
for illegal arguments (section 2.3.1), after which the instance is unchanged and usable; the
functions for what these FMUs do not have (UNSUPPORTED3) return fmi3Error with a message in any
state; fmi3InstantiateScheduledExecution returns NULL.
"""

import ctypes as C
import math

import hostile_driver as H
from hostile_driver import (CONT, ERR, ERROR, EVENT, INIT, INST, ME, CS, OK, TERMINATED, WARNING, Ctx, expect,
                            reals, trace)

c_b3 = C.c_bool  # fmi3Boolean
c_vr3 = C.c_uint32
c_comp = C.c_void_p
c_state = C.c_void_p
LOGGER3 = C.CFUNCTYPE(None, C.c_void_p, C.c_int, C.c_char_p, C.c_char_p)
STEP = "step mode"  # FMI 3.0's name of FMI 2.0's step complete (the runtime's state is the same)

P = C.POINTER
_vr_array = [c_comp, P(c_vr3), C.c_size_t]
_typed = {"Float32": C.c_float, "Float64": C.c_double, "Int8": C.c_int8, "UInt8": C.c_uint8,
          "Int16": C.c_int16, "UInt16": C.c_uint16, "Int32": C.c_int32, "UInt32": C.c_uint32,
          "Int64": C.c_int64, "UInt64": C.c_uint64, "Boolean": c_b3, "String": C.c_char_p}
SIGNATURES3 = {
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
    **{f"fmi3Get{t}": (C.c_int, [*_vr_array, P(ty), C.c_size_t]) for t, ty in _typed.items()},
    **{f"fmi3Set{t}": (C.c_int, [*_vr_array, P(ty), C.c_size_t]) for t, ty in _typed.items()},
    "fmi3GetBinary": (C.c_int, [*_vr_array, P(C.c_size_t), P(C.c_void_p), C.c_size_t]),
    "fmi3SetBinary": (C.c_int, [*_vr_array, P(C.c_size_t), P(C.c_void_p), C.c_size_t]),
    "fmi3GetClock": (C.c_int, [*_vr_array, P(c_b3)]),
    "fmi3SetClock": (C.c_int, [*_vr_array, P(c_b3)]),
    "fmi3GetNumberOfVariableDependencies": (C.c_int, [c_comp, c_vr3, P(C.c_size_t)]),
    "fmi3GetVariableDependencies": (C.c_int, [c_comp, c_vr3, P(C.c_size_t), P(c_vr3), P(C.c_size_t),
                                              P(C.c_int), C.c_size_t]),
    "fmi3GetFMUState": (C.c_int, [c_comp, P(c_state)]),
    "fmi3SetFMUState": (C.c_int, [c_comp, c_state]),
    "fmi3FreeFMUState": (C.c_int, [c_comp, P(c_state)]),
    "fmi3SerializedFMUStateSize": (C.c_int, [c_comp, c_state, P(C.c_size_t)]),
    "fmi3SerializeFMUState": (C.c_int, [c_comp, c_state, P(C.c_char), C.c_size_t]),
    "fmi3DeserializeFMUState": (C.c_int, [c_comp, P(C.c_char), C.c_size_t, P(c_state)]),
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
NO_INSTANCE3 = ("fmi3GetVersion", "fmi3InstantiateModelExchange", "fmi3InstantiateCoSimulation",
                "fmi3InstantiateScheduledExecution")

# What these FMUs do not have: fmi3Error with a message, in every state (the FMU has nothing to
# check the state against first). fmi3EnterStepMode: co-simulation without event mode.
UNSUPPORTED3 = tuple(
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
_common3 = {
    "fmi3SetDebugLogging": set(_all),
    "fmi3EnterInitializationMode": {INST},
    "fmi3ExitInitializationMode": {INIT},
    "fmi3Terminate": {STEP, EVENT, CONT},
    "fmi3Reset": set(_all),
    **{f"fmi3Get{t}": set(_readable) for t in ("Float64", "Int32", "Boolean", "String")},
    # Float64: in continuous-time mode the continuous inputs only (checked per variable)
    "fmi3SetFloat64": {INST, INIT, STEP, EVENT, CONT},
    **{f"fmi3Set{t}": {INST, INIT, STEP, EVENT} for t in ("Int32", "Boolean", "String")},
    **{f: set(_all) for f in ("fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState",
                              "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState", "fmi3DeserializeFMUState")},
    "fmi3ExitConfigurationMode": set(),  # configuration mode is never entered
    "fmi3EnterEventMode": {EVENT, CONT},  # co-simulation: only with event mode, which these FMUs lack
    "fmi3UpdateDiscreteStates": {EVENT},
}
CS_ONLY3 = ("fmi3DoStep", "fmi3GetOutputDerivatives")
ME_ONLY3 = ("fmi3EnterContinuousTimeMode", "fmi3CompletedIntegratorStep", "fmi3SetTime", "fmi3SetContinuousStates",
            "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetContinuousStates",
            "fmi3GetNominalsOfContinuousStates", "fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates")
ALLOWED3 = {
    **_common3,
    "fmi3DoStep": {STEP},
    "fmi3GetOutputDerivatives": {STEP, TERMINATED, ERR},
    **{f: set() for f in ME_ONLY3},
    "fmi3EnterEventMode": set(),
    "fmi3UpdateDiscreteStates": set(),
}
ALLOWED3_ME = {
    **_common3,
    **{f: set() for f in CS_ONLY3},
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
ALWAYS3 = ("fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates")
REACHABLE3 = (INST, INIT, STEP, TERMINATED, ERR)
REACHABLE3_ME = (INST, INIT, EVENT, CONT, TERMINATED, ERR)
STATE_FUNCTIONS3 = sorted(ALLOWED3)


def forbidden3(state, kind=CS):
    table = ALLOWED3 if kind == CS else ALLOWED3_ME
    return [f for f in STATE_FUNCTIONS3 if state not in table[f]]


def refusal_words3(function, kind):
    """What the refusal of a function in a state the table forbids says."""
    if kind == CS and function in ME_ONLY3:
        return "instantiated for co-simulation"
    if kind == CS and function in ("fmi3EnterEventMode", "fmi3UpdateDiscreteStates"):
        return ""  # FMI 3.0 functions of both interfaces, without event mode refused in any words
    if kind == ME and function in CS_ONLY3:
        return "instantiated for model exchange"
    return "not allowed"


def count_state_calls3():
    return (sum(len(forbidden3(s)) for s in REACHABLE3) + sum(len(forbidden3(s, ME)) for s in REACHABLE3_ME)
            + len(UNSUPPORTED3) * (len(REACHABLE3) + len(REACHABLE3_ME)))


def b3(*x):
    return (c_b3 * len(x))(*x)


def vrs3(*v):
    return (c_vr3 * len(v))(*v)


AUTO = object()  # a fresh instance name


class Ctx3(Ctx):
    """Ctx over the fmi3* functions: instances, states, fingerprints and frees through FMI 3.0. The
    logger gets the instance name through instanceEnvironment (FMI 3.0 passes no instance name)."""

    def __init__(self, unzip_dir):
        super().__init__(unzip_dir)
        assert self.md.fmi == 3, "an FMI 3.0 description is needed"
        L = self.lib
        for name, (res, args) in SIGNATURES3.items():
            f = getattr(L.dll, name)
            f.restype, f.argtypes = res, args
            setattr(L, name, f)
        self.envs = {}

        def logger3(env, status, category, message):
            name = C.string_at(env).decode() if env else ""
            self.log.append((name, status, (category or b"").decode(),
                             (message or b"").decode("utf-8", "replace")))

        self._logger3 = LOGGER3(logger3)

    def env(self, name):
        return C.addressof(self.envs.setdefault(name, C.create_string_buffer(name.encode())))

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

    def enter_init(self, c, start=0.0, stop=None):
        return self.lib.fmi3EnterInitializationMode(c, 0, 0.0, start, stop is not None, stop or 0.0)

    def new(self, state=INST, kind=CS):
        name = f"{self.md.identifier}_{next(self.names)}"
        c = self.instantiate(name, kind=kind)
        assert c, f"fmi3Instantiate({name!r}) returned NULL: {self.messages(name)}"
        L = self.lib
        if state == INST:
            return c, name
        if kind == ME and state == ERR:
            # no model-exchange call fails: restore a state a co-simulation instance took in error
            cs, _ = self.new(ERR)
            st = c_state()
            expect(L.fmi3GetFMUState(cs, C.byref(st)), OK, "fmi3GetFMUState (co-simulation, error)")
            expect(L.fmi3SetFMUState(c, st), OK, "fmi3SetFMUState of the error state")
            expect(L.fmi3FreeFMUState(cs, C.byref(st)), OK, "fmi3FreeFMUState")
            self.free(cs)
            return c, name
        expect(self.enter_init(c), OK, "fmi3EnterInitializationMode")
        if state == INIT:
            return c, name
        if state == ERR and self.md.identifier == "EncoderSensor":
            counts = self.md.var("counts_per_rev")["vr"]
            expect(L.fmi3SetInt32(c, vrs3(counts), 1, (C.c_int32 * 1)(2**31 - 1), 1), OK, "fmi3SetInt32")
        expect(L.fmi3ExitInitializationMode(c), (OK, WARNING), "fmi3ExitInitializationMode")
        if state in (STEP, EVENT):
            return c, name
        if kind == ME:
            expect(L.fmi3EnterContinuousTimeMode(c), OK, "fmi3EnterContinuousTimeMode")
            if state == CONT:
                return c, name
            if state == TERMINATED:
                self.integrator_step(c, 1e-3)
                expect(L.fmi3Terminate(c), OK, "fmi3Terminate")
                return c, name
            raise ValueError(state)
        if state == TERMINATED:
            expect(self.step(c, 0.0, 1e-3)[0], (OK, WARNING), "fmi3DoStep")
            expect(L.fmi3Terminate(c), OK, "fmi3Terminate")
            return c, name
        if state == ERR:
            self.fail_step(c, name)
            return c, name
        raise ValueError(state)

    def step(self, c, t, h, outs=True):
        """fmi3DoStep with the four outputs (or NULL ones); (status, [3 flags], lastSuccessfulTime)."""
        flags, last = [c_b3(True) for _ in range(3)], C.c_double(-7.0)
        args = [C.byref(f) for f in flags] + [C.byref(last)] if outs is True else outs
        got = self.lib.fmi3DoStep(c, t, h, 1, *args)
        return got, [f.value for f in flags], last.value

    def fail_step(self, c, name):
        huge = self.huge_input_value()
        expect(self.lib.fmi3SetFloat64(c, vrs3(self.real_input), 1, reals(huge), 1), OK, "fmi3SetFloat64")
        seen = len(self.log)
        status = self.step(c, 0.0, 1e-2)[0]
        assert status == ERROR, f"fmi3DoStep with {self.real_input_name} = {huge} returned {status}, expected fmi3Error"
        self.expect_logged(name, "fmi3DoStep", seen)

    def integrator_step(self, c, t, t0=0.0):
        L, nx = self.lib, self.md.nx
        x, dx = reals(*[0.0] * nx), reals(*[0.0] * nx)
        expect(L.fmi3GetContinuousStates(c, x, nx), OK, "fmi3GetContinuousStates")
        expect(L.fmi3GetContinuousStateDerivatives(c, dx, nx), OK, "fmi3GetContinuousStateDerivatives")
        expect(L.fmi3SetTime(c, t), OK, f"fmi3SetTime({t})")
        expect(L.fmi3SetContinuousStates(c, reals(*[a + (t - t0) * b for a, b in zip(x, dx)]), nx), OK,
               "fmi3SetContinuousStates")
        enter, stop = c_b3(True), c_b3(True)
        expect(L.fmi3CompletedIntegratorStep(c, 1, C.byref(enter), C.byref(stop)), OK, "fmi3CompletedIntegratorStep")
        assert (enter.value, stop.value) == (False, False), "fmi3CompletedIntegratorStep: an event, none expected"

    def free(self, c):
        self.lib.fmi3FreeInstance(c)

    def fingerprint(self, c):
        L = self.lib
        L.fmi3GetFloat64(c, vrs3(self.real_output), 1, reals(0.0), 1)
        s = c_state()
        assert L.fmi3GetFMUState(c, C.byref(s)) == OK, "fmi3GetFMUState failed"
        return self.serialized(c, s, free=True)

    def serialized(self, c, s, free=False):
        L = self.lib
        size = C.c_size_t()
        assert L.fmi3SerializedFMUStateSize(c, s, C.byref(size)) == OK, "fmi3SerializedFMUStateSize failed"
        buf = C.create_string_buffer(size.value)
        assert L.fmi3SerializeFMUState(c, s, buf, size.value) == OK, "fmi3SerializeFMUState failed"
        if free:
            assert L.fmi3FreeFMUState(c, C.byref(s)) == OK and not s.value, "fmi3FreeFMUState failed"
        return buf.raw

    def taken(self, c):
        st = c_state()
        expect(self.lib.fmi3GetFMUState(c, C.byref(st)), OK, "fmi3GetFMUState")
        return st, self.serialized(c, st)

    def me_vectors(self, c):
        L, nx, ni = self.lib, self.md.nx, self.md.ni
        x, dx, z = reals(*[0.0] * nx), reals(*[0.0] * nx), reals(*[0.0] * max(1, ni))
        assert L.fmi3GetContinuousStates(c, x, nx) == OK, "fmi3GetContinuousStates failed"
        assert L.fmi3GetContinuousStateDerivatives(c, dx, nx) == OK, "fmi3GetContinuousStateDerivatives failed"
        assert L.fmi3GetEventIndicators(c, z, ni) == OK, "fmi3GetEventIndicators failed"
        return bytes(x), bytes(dx), bytes(z)[:8 * ni]

    def me_refused(self, c, name, function, call, also=None):
        before = self.me_vectors(c)
        self.refused(c, name, function, call, also=also)
        assert self.me_vectors(c) == before, f"{function}: the refused call changed x, dx or z"


# --------------------------------------------------------------------------------------------
# A valid call of every instance function (valid pointers, sensible values).

def valid_call3(ctx, c, function):
    L = ctx.lib
    o, i = ctx.real_output, ctx.real_input
    nx, ni = ctx.md.nx, ctx.md.ni
    st = c_state()
    ivr = ctx.int_var["vr"] if ctx.int_var else None
    bvr = ctx.bool_var["vr"] if ctx.bool_var else None

    def arr(vr):  # (vr[], nvr) of a variable the model may not have
        return (vrs3(vr), 1) if vr is not None else (vrs3(0), 0)

    calls = {
        "fmi3SetDebugLogging": lambda: L.fmi3SetDebugLogging(c, 1, 1, (C.c_char_p * 1)(b"logStatusError")),
        "fmi3EnterInitializationMode": lambda: ctx.enter_init(c),
        "fmi3ExitInitializationMode": lambda: L.fmi3ExitInitializationMode(c),
        "fmi3Terminate": lambda: L.fmi3Terminate(c),
        "fmi3Reset": lambda: L.fmi3Reset(c),
        "fmi3GetFloat64": lambda: L.fmi3GetFloat64(c, vrs3(o), 1, reals(0.0), 1),
        "fmi3GetInt32": lambda: L.fmi3GetInt32(c, *arr(ivr), (C.c_int32 * 1)(), arr(ivr)[1]),
        "fmi3GetBoolean": lambda: L.fmi3GetBoolean(c, *arr(bvr), b3(False), arr(bvr)[1]),
        "fmi3GetString": lambda: L.fmi3GetString(c, vrs3(0), 0, (C.c_char_p * 1)(), 0),
        "fmi3SetFloat64": lambda: L.fmi3SetFloat64(c, vrs3(i), 1, reals(0.0), 1),
        "fmi3SetInt32": lambda: L.fmi3SetInt32(c, *arr(ivr), (C.c_int32 * 1)(3), arr(ivr)[1]),
        "fmi3SetBoolean": lambda: L.fmi3SetBoolean(c, *arr(bvr), b3(True), arr(bvr)[1]),
        "fmi3SetString": lambda: L.fmi3SetString(c, vrs3(0), 0, (C.c_char_p * 1)(b"x"), 0),
        "fmi3GetFMUState": lambda: L.fmi3GetFMUState(c, C.byref(st)),
        "fmi3ExitConfigurationMode": lambda: L.fmi3ExitConfigurationMode(c),
        "fmi3EnterEventMode": lambda: L.fmi3EnterEventMode(c),
        "fmi3UpdateDiscreteStates": lambda: L.fmi3UpdateDiscreteStates(
            c, *[C.byref(c_b3()) for _ in range(5)], C.byref(C.c_double())),
        "fmi3DoStep": lambda: ctx.step(c, 0.0, 1e-3)[0],
        "fmi3GetOutputDerivatives": lambda: L.fmi3GetOutputDerivatives(
            c, vrs3(o), 1, (C.c_int32 * 1)(1), reals(0.0), 1),
        "fmi3EnterContinuousTimeMode": lambda: L.fmi3EnterContinuousTimeMode(c),
        "fmi3CompletedIntegratorStep": lambda: L.fmi3CompletedIntegratorStep(
            c, 1, C.byref(c_b3()), C.byref(c_b3())),
        "fmi3SetTime": lambda: L.fmi3SetTime(c, 1e-3),
        "fmi3SetContinuousStates": lambda: L.fmi3SetContinuousStates(c, reals(*[0.1] * nx), nx),
        "fmi3GetContinuousStateDerivatives": lambda: L.fmi3GetContinuousStateDerivatives(c, reals(*[0.0] * nx), nx),
        "fmi3GetEventIndicators": lambda: L.fmi3GetEventIndicators(c, reals(*[0.0] * max(1, ni)), ni),
        "fmi3GetContinuousStates": lambda: L.fmi3GetContinuousStates(c, reals(*[0.0] * nx), nx),
        "fmi3GetNominalsOfContinuousStates": lambda: L.fmi3GetNominalsOfContinuousStates(c, reals(*[0.0] * nx), nx),
        **{f: (lambda f=getattr(L, f): f(c, C.byref(C.c_size_t()))) for f in ALWAYS3},
    }
    return calls[function]


def unsupported_call(ctx, c, function):
    """A call of a function these FMUs do not have, with plausible (non-NULL) arguments."""
    return H.plausible_call(getattr(ctx.lib, function), c)


# --------------------------------------------------------------------------------------------
# The cases

CASES3 = {}


def case3(name, isolate=False):
    def register(f):
        CASES3[name] = (f, isolate)
        return f
    return register


def _refused_in_state3(ctx, c, name, state, kind):
    for function in forbidden3(state, kind):
        ctx.refused(c, name, function, valid_call3(ctx, c, function),
                    also=refusal_words3(function, kind))
    for function in UNSUPPORTED3:
        ctx.refused(c, name, function, unsupported_call(ctx, c, function))
    for function in ALWAYS3 if kind == ME else ():  # allowed everywhere, constants of the description
        n = C.c_size_t(99)
        expect(getattr(ctx.lib, function)(c, C.byref(n)), OK, function)
        want = ctx.md.ni if "Event" in function else ctx.md.nx
        assert n.value == want, f"{function} in {state}: {n.value}, the description has {want}"


def _state_case3(state, kind):
    def run(ctx):
        c, name = ctx.new(state, kind=kind)
        L = ctx.lib
        try:
            _refused_in_state3(ctx, c, name, state, kind)
            # Still usable: the next allowed transitions succeed.
            if state in (TERMINATED, ERR):
                expect(L.fmi3Reset(c), OK, "fmi3Reset")
            if state in (INST, TERMINATED, ERR):
                expect(ctx.enter_init(c), OK, "fmi3EnterInitializationMode")
            if state not in (STEP, EVENT, CONT):
                expect(L.fmi3ExitInitializationMode(c), (OK, WARNING), "fmi3ExitInitializationMode")
            if kind == CS:
                expect(ctx.step(c, 0.0, 1e-3)[0], (OK, WARNING), "fmi3DoStep")
            else:
                if state != CONT:
                    expect(L.fmi3EnterContinuousTimeMode(c), OK, "fmi3EnterContinuousTimeMode")
                ctx.integrator_step(c, 1e-3)
                expect(L.fmi3EnterEventMode(c), OK, "fmi3EnterEventMode")
            expect(L.fmi3Terminate(c), OK, "fmi3Terminate")
        finally:
            ctx.free(c)
    return run


for _s in REACHABLE3:
    case3(f"fmi3_state[{_s}]")(_state_case3(_s, CS))
for _s in REACHABLE3_ME:
    case3(f"fmi3_me_state[{_s}]")(_state_case3(_s, ME))


# ---- NULL pointers

@case3("fmi3_null[instance]", isolate=True)
def _(ctx):
    """Every function that takes an instance, with instance NULL: fmi3Error (no logger to tell)."""
    fmu_state = {"fmi3SetFMUState", "fmi3FreeFMUState", "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState",
                 "fmi3DeserializeFMUState"}  # below
    for function in sorted(set(SIGNATURES3) - set(NO_INSTANCE3) - {"fmi3FreeInstance"} - fmu_state):
        f = getattr(ctx.lib, function)
        if function in ALLOWED3:
            call = valid_call3(ctx, None, function)
        else:
            call = unsupported_call(ctx, None, function)
        trace(f"{function}(NULL, ...)")
        expect(call(), ERROR, f"{function}(NULL, ...)")
    L, st, buf = ctx.lib, c_state(), C.create_string_buffer(64)
    for function, call in (
            ("fmi3SetFMUState", lambda: L.fmi3SetFMUState(None, None)),
            ("fmi3FreeFMUState", lambda: L.fmi3FreeFMUState(None, C.byref(st))),
            ("fmi3SerializedFMUStateSize", lambda: L.fmi3SerializedFMUStateSize(None, None, C.byref(C.c_size_t()))),
            ("fmi3SerializeFMUState", lambda: L.fmi3SerializeFMUState(None, None, buf, 64)),
            ("fmi3DeserializeFMUState", lambda: L.fmi3DeserializeFMUState(None, buf, 64, C.byref(st)))):
        trace(f"{function}(NULL, ...)")
        expect(call(), ERROR, f"{function}(NULL, ...)")
    ctx.lib.fmi3FreeInstance(None)  # ignored, no crash


def _null_arguments3(ctx, c, kind):
    """(function, what, call) with one NULL pointer argument each (n > 0 where there is an n)."""
    L = ctx.lib
    o, i = ctx.real_output, ctx.real_input
    bvr = ctx.bool_var["vr"] if ctx.bool_var else o
    ivr = ctx.int_var["vr"] if ctx.int_var else o
    d = reals(0.0)
    live = c_state()
    assert L.fmi3GetFMUState(c, C.byref(live)) == OK
    blob = ctx.serialized(c, live)
    buf = C.create_string_buffer(blob, len(blob))
    size = C.c_size_t()
    out = c_state()
    cases = [
        ("fmi3SetDebugLogging", "categories[] NULL, n = 1", lambda: L.fmi3SetDebugLogging(c, 1, 1, None)),
        ("fmi3SetDebugLogging", "categories[0] NULL", lambda: L.fmi3SetDebugLogging(c, 1, 1, (C.c_char_p * 1)())),
    ]
    for t, vr, room in (("Float64", o, lambda: reals(0.0)), ("Int32", ivr, lambda: (C.c_int32 * 1)()),
                        ("Boolean", bvr, lambda: b3(False)), ("String", o, lambda: (C.c_char_p * 1)(b"x"))):
        for io in ("Get", "Set"):
            f = getattr(L, f"fmi3{io}{t}")
            if io == "Set" and t == "Float64":
                vr = i
            cases += [(f"fmi3{io}{t}", "valueReferences[] NULL", lambda f=f, room=room: f(c, None, 1, room(), 1)),
                      (f"fmi3{io}{t}", "values[] NULL", lambda f=f, vr=vr: f(c, vrs3(vr), 1, None, 1))]
    cases += [
        ("fmi3GetFMUState", "FMUState* NULL", lambda: L.fmi3GetFMUState(c, None)),
        ("fmi3SetFMUState", "FMUState NULL", lambda: L.fmi3SetFMUState(c, None)),
        ("fmi3FreeFMUState", "FMUState* NULL", lambda: L.fmi3FreeFMUState(c, None)),
        ("fmi3SerializedFMUStateSize", "FMUState NULL", lambda: L.fmi3SerializedFMUStateSize(c, None, C.byref(size))),
        ("fmi3SerializedFMUStateSize", "size* NULL", lambda: L.fmi3SerializedFMUStateSize(c, live, None)),
        ("fmi3SerializeFMUState", "FMUState NULL", lambda: L.fmi3SerializeFMUState(c, None, buf, len(blob))),
        ("fmi3SerializeFMUState", "serializedState[] NULL", lambda: L.fmi3SerializeFMUState(c, live, None, len(blob))),
        ("fmi3DeserializeFMUState", "serializedState[] NULL",
         lambda: L.fmi3DeserializeFMUState(c, None, len(blob), C.byref(out))),
        ("fmi3DeserializeFMUState", "FMUState* NULL", lambda: L.fmi3DeserializeFMUState(c, buf, len(blob), None)),
    ]
    if kind == ME:
        cases += [(f, "the output NULL", lambda f=getattr(L, f): f(c, None)) for f in ALWAYS3]
    if kind == CS:
        cases += [
            ("fmi3GetOutputDerivatives", "valueReferences[] NULL",
             lambda: L.fmi3GetOutputDerivatives(c, None, 1, (C.c_int32 * 1)(1), d, 1)),
            ("fmi3GetOutputDerivatives", "orders[] NULL", lambda: L.fmi3GetOutputDerivatives(c, vrs3(o), 1, None, d, 1)),
            ("fmi3GetOutputDerivatives", "values[] NULL",
             lambda: L.fmi3GetOutputDerivatives(c, vrs3(o), 1, (C.c_int32 * 1)(1), None, 1)),
        ]
        for k, label in enumerate(("eventHandlingNeeded", "terminateSimulation", "earlyReturn", "lastSuccessfulTime")):
            def call(k=k):
                outs = [C.byref(c_b3()) for _ in range(3)] + [C.byref(C.c_double())]
                outs[k] = None
                return ctx.step(c, 0.0, 1e-3, outs=outs)[0]
            cases.append(("fmi3DoStep", f"{label} NULL", call))
    return cases, live


def _null_arguments_case(kind, state):
    def run(ctx):
        c, name = ctx.new(state, kind=kind)
        cases, live = _null_arguments3(ctx, c, kind)
        for function, what, call in cases:
            trace(f"{function} with {what}")
            try:
                ctx.refused(c, name, function, call)
            except AssertionError as e:
                raise AssertionError(f"{function} with {what}: {e}") from None
        expect(ctx.lib.fmi3FreeFMUState(c, C.byref(live)), OK, "fmi3FreeFMUState")
        if kind == CS:
            got, flags, last = ctx.step(c, 0.0, 1e-3)
            expect(got, (OK, WARNING), "fmi3DoStep after the refusals")
            assert flags == [False] * 3 and last == 1e-3, (flags, last)
        else:
            expect(ctx.lib.fmi3EnterContinuousTimeMode(c), OK, "fmi3EnterContinuousTimeMode after the refusals")
            ctx.integrator_step(c, 1e-3)
        ctx.free(c)
    return run


case3("fmi3_null[arguments, co-simulation]", isolate=True)(_null_arguments_case(CS, STEP))
case3("fmi3_null[arguments, model exchange]", isolate=True)(_null_arguments_case(ME, EVENT))


@case3("fmi3_null[n=0 is legal]")
def _(ctx):
    """nValueReferences = nValues = 0 with NULL arrays, in step mode where every one is allowed."""
    c, name = ctx.new(STEP)
    L = ctx.lib
    calls = [("fmi3SetDebugLogging", lambda: L.fmi3SetDebugLogging(c, 1, 0, None))]
    for io in ("Get", "Set"):
        for t in ("Float64", "Int32", "Boolean", "String"):
            calls.append((f"fmi3{io}{t}", lambda f=getattr(L, f"fmi3{io}{t}"): f(c, None, 0, None, 0)))
    calls.append(("fmi3GetOutputDerivatives", lambda: L.fmi3GetOutputDerivatives(c, None, 0, None, None, 0)))
    for function, call in calls:
        trace(f"{function}(c, NULL, 0, NULL, 0)")
        seen = len(ctx.log)
        got = call()
        errors = [r for r in ctx.messages(name, seen) if r[1] >= ERROR]
        assert got == OK, f"{function}(c, NULL, 0, NULL, 0) returned {got}, expected fmi3OK: {errors}"
    st = c_state()
    expect(L.fmi3FreeFMUState(c, C.byref(st)), OK, "fmi3FreeFMUState(c, &NULL)")
    expect(ctx.step(c, 0.0, 1e-3)[0], (OK, WARNING), "fmi3DoStep")
    ctx.free(c)


@case3("fmi3_null[huge n]")
def _(ctx):
    c, name = ctx.new(STEP)
    L = ctx.lib
    for n in (2**31, 2**62, 2**64 - 1):
        for function, call in [
            ("fmi3GetFloat64", lambda: L.fmi3GetFloat64(c, None, n, None, n)),
            ("fmi3SetFloat64", lambda: L.fmi3SetFloat64(c, None, n, None, n)),
            ("fmi3GetFloat64", lambda: L.fmi3GetFloat64(c, vrs3(ctx.real_output), n, None, n)),
            ("fmi3SetInt32", lambda: L.fmi3SetInt32(c, None, n, None, n)),
            ("fmi3GetBoolean", lambda: L.fmi3GetBoolean(c, None, n, None, n)),
            ("fmi3SetString", lambda: L.fmi3SetString(c, None, n, None, n)),
            ("fmi3SetDebugLogging", lambda: L.fmi3SetDebugLogging(c, 1, n, None)),
            ("fmi3GetOutputDerivatives", lambda: L.fmi3GetOutputDerivatives(c, None, n, None, None, n)),
            ("fmi3SerializeFMUState", lambda: L.fmi3SerializeFMUState(c, None, None, n)),
        ]:
            try:
                ctx.refused(c, name, function, call)
            except AssertionError as e:
                raise AssertionError(f"n = {n}: {e}") from None
    ctx.free(c)


# ---- instantiation

@case3("fmi3_instantiate[refused]")
def _(ctx):
    """NULL, wrong (the FMI 2.0 GUID), empty token; NULL and empty names: NULL and an Error message
    naming the function; a NULL logMessage (allowed in FMI 3.0) gives a working instance, and a
    refusal without a logger returns NULL quietly; fmi3InstantiateScheduledExecution: NULL."""
    L = ctx.lib
    fmi2_guid = "{00000000-0000-0000-0000-000000000000}"
    for kind, function in ((CS, "fmi3InstantiateCoSimulation"), (ME, "fmi3InstantiateModelExchange")):
        for label, kwargs in [("wrong token", {"guid": fmi2_guid}), ("NULL token", {"guid": False}),
                              ("empty token", {"guid": ""}), ("empty instance name", {"name": ""}),
                              ("NULL instance name", {"name": None})]:
            trace(f"{function} with {label}")
            seen = len(ctx.log)
            H.TRIED += 1
            c = ctx.instantiate(kind=kind, **kwargs)
            if c:
                ctx.free(c)
            assert not c, f"{function} with {label}: not NULL"
            new = [r for r in ctx.log[seen:] if r[1] == ERROR and function in r[3]]
            assert new, f"{function} with {label}: no Error message naming it; {ctx.log[seen:]}"
            H.TRIED += 1
            assert not ctx.instantiate(kind=kind, callbacks=None, **{"guid": fmi2_guid, **kwargs}), (
                f"{function} with {label} and no logger: not NULL")
        H.TRIED += 1
        c = ctx.instantiate(kind=kind, callbacks=None)
        assert c, f"{function} with logMessage NULL returned NULL"
        expect(ctx.enter_init(c, stop=math.nan), ERROR, "fmi3EnterInitializationMode(stop NaN) without a logger")
        expect(ctx.enter_init(c), OK, "fmi3EnterInitializationMode")
        expect(L.fmi3ExitInitializationMode(c), (OK, WARNING), "fmi3ExitInitializationMode")
        ctx.free(c)
    for logger in (ctx._logger3, LOGGER3()):
        seen = len(ctx.log)
        H.TRIED += 1
        c = L.fmi3InstantiateScheduledExecution(b"s", ctx.md.guid.encode(), None, 0, 1, ctx.env("s"), logger,
                                                None, None, None)
        assert not c, "fmi3InstantiateScheduledExecution: not NULL"
        if logger is ctx._logger3:
            assert [r for r in ctx.log[seen:] if r[1] == ERROR and "fmi3InstantiateScheduledExecution" in r[3]], (
                ctx.log[seen:])
    c, _ = ctx.new(STEP)  # the library still works
    ctx.free(c)


# ---- values

@case3("fmi3_values[wrong type, unknown vr, nValues]")
def _(ctx):
    c, name = ctx.new(STEP)
    L = ctx.lib
    r, rn = ctx.real_param, ctx.real_param_name
    unknown = ctx.md.unknown_vr()
    i32, b = (lambda *x: (C.c_int32 * len(x))(*x)), b3
    o, i = ctx.real_output, ctx.real_input
    checks = [
        ("fmi3GetInt32", rn, lambda: L.fmi3GetInt32(c, vrs3(r), 1, i32(0), 1)),
        ("fmi3GetBoolean", rn, lambda: L.fmi3GetBoolean(c, vrs3(r), 1, b(0), 1)),
        ("fmi3SetBoolean", ctx.real_input_name, lambda: L.fmi3SetBoolean(c, vrs3(i), 1, b(1), 1)),
        ("fmi3SetInt32", ctx.real_input_name, lambda: L.fmi3SetInt32(c, vrs3(i), 1, i32(1), 1)),
        ("fmi3GetString", None, lambda: L.fmi3GetString(c, vrs3(r), 1, (C.c_char_p * 1)(), 1)),
        ("fmi3SetString", None, lambda: L.fmi3SetString(c, vrs3(i), 1, (C.c_char_p * 1)(b"1"), 1)),
        ("fmi3GetFloat64", str(unknown), lambda: L.fmi3GetFloat64(c, vrs3(unknown), 1, reals(0), 1)),
        ("fmi3SetFloat64", str(unknown), lambda: L.fmi3SetFloat64(c, vrs3(unknown), 1, reals(0), 1)),
        ("fmi3GetFloat64", str(unknown), lambda: L.fmi3GetFloat64(c, vrs3(o, unknown), 2, reals(0, 0), 2)),
        ("fmi3SetFloat64", str(unknown), lambda: L.fmi3SetFloat64(c, vrs3(i, unknown), 2, reals(0.5, 0), 2)),
        ("fmi3GetInt32", str(unknown), lambda: L.fmi3GetInt32(c, vrs3(unknown), 1, i32(0), 1)),
        ("fmi3SetBoolean", str(unknown), lambda: L.fmi3SetBoolean(c, vrs3(unknown), 1, b(0), 1)),
        ("fmi3GetFloat64", "4294967295", lambda: L.fmi3GetFloat64(c, vrs3(2**32 - 1), 1, reals(0), 1)),
        ("fmi3SetFloat64", ctx.md.first("Real", "output")["name"], lambda: L.fmi3SetFloat64(c, vrs3(o), 1, reals(1.0), 1)),
        ("fmi3SetFloat64", "cannot be set", lambda: L.fmi3SetFloat64(c, vrs3(1000), 1, reals(1.0), 1)),  # time
        ("fmi3GetOutputDerivatives", str(unknown),
         lambda: L.fmi3GetOutputDerivatives(c, vrs3(unknown), 1, i32(1), reals(0), 1)),
        ("fmi3GetOutputDerivatives", "order", lambda: L.fmi3GetOutputDerivatives(c, vrs3(o), 1, i32(99), reals(0), 1)),
        ("fmi3GetOutputDerivatives", "order", lambda: L.fmi3GetOutputDerivatives(c, vrs3(o), 1, i32(0), reals(0), 1)),
    ]
    # nValues other than nValueReferences (the variables are scalars); the arrays are long enough
    room = reals(*[0.0] * 8)
    for nvr, n in ((1, 0), (1, 2), (2, 1), (0, 1), (1, 2**64 - 1)):
        two = vrs3(o, o)
        for io in ("Get", "Set"):
            vr = two if io == "Get" else vrs3(i, i)
            checks.append((f"fmi3{io}Float64", f"nValues = {n}",
                           lambda f=getattr(L, f"fmi3{io}Float64"), vr=vr, nvr=nvr, n=n: f(c, vr, nvr, room, n)))
        checks.append(("fmi3GetInt32", f"nValues = {n}",
                       lambda nvr=nvr, n=n: L.fmi3GetInt32(c, two, nvr, (C.c_int32 * 8)(), n)))
        checks.append(("fmi3SetBoolean", f"nValues = {n}", lambda nvr=nvr, n=n: L.fmi3SetBoolean(c, two, nvr, b3(*[0] * 8), n)))
        checks.append(("fmi3GetOutputDerivatives", f"nValues = {n}",
                       lambda nvr=nvr, n=n: L.fmi3GetOutputDerivatives(c, two, nvr, i32(1, 1), room, n)))
    if ctx.bool_var:
        checks += [("fmi3GetFloat64", ctx.bool_var["name"], lambda: L.fmi3GetFloat64(c, vrs3(ctx.bool_var["vr"]), 1, reals(0), 1)),
                   ("fmi3SetInt32", ctx.bool_var["name"], lambda: L.fmi3SetInt32(c, vrs3(ctx.bool_var["vr"]), 1, i32(1), 1))]
    if ctx.int_var:
        checks += [("fmi3GetBoolean", ctx.int_var["name"], lambda: L.fmi3GetBoolean(c, vrs3(ctx.int_var["vr"]), 1, b(0), 1)),
                   ("fmi3SetFloat64", ctx.int_var["name"], lambda: L.fmi3SetFloat64(c, vrs3(ctx.int_var["vr"]), 1, reals(1.0), 1))]
    for function, word, call in checks:
        ctx.refused(c, name, function, call, also=word)
    expect(ctx.step(c, 0.0, 1e-3)[0], (OK, WARNING), "fmi3DoStep")
    ctx.free(c)


@case3("fmi3_values[non-finite]")
def _(ctx):
    L = ctx.lib
    for kind, states in ((CS, (INST, INIT, STEP)), (ME, (INST, INIT, EVENT))):
        for state in states:
            c, name = ctx.new(state, kind=kind)
            for x in (math.nan, math.inf, -math.inf):
                ctx.refused(c, name, "fmi3SetFloat64",
                            lambda: L.fmi3SetFloat64(c, vrs3(ctx.real_input), 1, reals(x), 1), also=ctx.real_input_name)
                if state in (INST, INIT):
                    ctx.refused(c, name, "fmi3SetFloat64",
                                lambda: L.fmi3SetFloat64(c, vrs3(ctx.real_param), 1, reals(x), 1),
                                also=ctx.real_param_name)
                if state == INST:
                    for start, stop in ((x, None), (0.0, x)):
                        ctx.refused(c, name, "fmi3EnterInitializationMode", lambda: ctx.enter_init(c, start, stop))
            if state == INST:  # a stop time before the start time
                ctx.refused(c, name, "fmi3EnterInitializationMode", lambda: ctx.enter_init(c, 1.0, 0.5))
                expect(ctx.enter_init(c), OK, "fmi3EnterInitializationMode after the refusals")
            ctx.free(c)


STEP_SIZES3 = {"0": 0.0, "-0": -0.0, "-1e-3": -1e-3, "nan": math.nan, "inf": math.inf, "-inf": -math.inf,
               "1e300": 1e300, "max": 1.7976931348623157e308}


def _step_case3(h):
    def run(ctx):
        c, name = ctx.new(STEP)
        out = {}

        def call():
            out["r"] = ctx.step(c, 0.0, h)
            return out["r"][0]

        ctx.refused(c, name, "fmi3DoStep", call)
        # lastSuccessfulTime: the time the instance reached, the start of the refused step
        assert out["r"][1:] == ([False] * 3, 0.0), out["r"]
        got, flags, last = ctx.step(c, 0.0, 1e-3)
        expect(got, (OK, WARNING), "fmi3DoStep after the refusal")
        assert (flags, last) == ([False] * 3, 1e-3), (flags, last)
        ctx.free(c)
    return run


for _label, _h in STEP_SIZES3.items():
    case3(f"fmi3_step[h={_label}]", isolate=True)(_step_case3(_h))


@case3("fmi3_step[communication point]")
def _(ctx):
    c, name = ctx.new(STEP)
    expect(ctx.step(c, 0.0, 1e-3)[0], (OK, WARNING), "fmi3DoStep")
    for t in (0.0, 2e-3, 5e-4, 1.0, -1e-3, math.nan, math.inf, -math.inf):
        ctx.refused(c, name, "fmi3DoStep", lambda: ctx.step(c, t, 1e-3)[0])
    expect(ctx.step(c, 1e-3, 1e-3)[0], (OK, WARNING), "fmi3DoStep continuing at 1e-3")
    c2, name2 = ctx.new(INST)  # past a defined stop time
    expect(ctx.enter_init(c2, 0.0, 1e-2), OK, "fmi3EnterInitializationMode(stop 1e-2)")
    expect(ctx.lib.fmi3ExitInitializationMode(c2), (OK, WARNING), "fmi3ExitInitializationMode")
    ctx.refused(c2, name2, "fmi3DoStep", lambda: ctx.step(c2, 0.0, 1.0)[0], also="stopTime")
    expect(ctx.step(c2, 0.0, 1e-2)[0], (OK, WARNING), "fmi3DoStep up to the stop time")
    ctx.free(c)
    ctx.free(c2)


@case3("fmi3_misc[unknown log category]")
def _(ctx):
    c, name = ctx.new(STEP)
    L = ctx.lib
    for on in (0, 1):
        for cats in ([b"logNoSuchCategory"], [b"logStatusError", b"nonsense"], [b""]):
            ctx.refused(c, name, "fmi3SetDebugLogging",
                        lambda: L.fmi3SetDebugLogging(c, on, len(cats), (C.c_char_p * len(cats))(*cats)))
    expect(L.fmi3SetDebugLogging(c, 1, 1, (C.c_char_p * 1)(b"logAll")), OK, "fmi3SetDebugLogging(logAll)")
    ctx.refused(c, name, "fmi3DoStep", lambda: ctx.step(c, 0.0, -1.0)[0])
    ctx.free(c)
    name = f"{ctx.md.identifier}_quiet"  # errors are logged without debug logging
    c = ctx.instantiate(name, logging_on=0)
    assert c
    ctx.refused(c, name, "fmi3DoStep", lambda: ctx.step(c, 0.0, 1e-3)[0], also="not allowed")
    ctx.free(c)


# ---- FMU states

@case3("fmi3_fmu_state[buffers, garbage, round trip]")
def _(ctx):
    """Serialize into buffers too small, deserialize damaged bytes: refused, the instance unchanged;
    the exact bytes round-trip (restored, the instance serializes to them)."""
    c, name = ctx.new(STEP)
    L = ctx.lib
    expect(ctx.step(c, 0.0, 1e-3)[0], (OK, WARNING), "fmi3DoStep")
    ctx.fingerprint(c)  # outputs refreshed first, as every fingerprint below does
    st, blob = ctx.taken(c)
    for n in (0, 1, 8, len(blob) - 1):
        small = C.create_string_buffer(max(n, 1))
        ctx.refused(c, name, "fmi3SerializeFMUState", lambda: L.fmi3SerializeFMUState(c, st, small, n))
    damaged = {"truncated": blob[:len(blob) // 2], "one byte short": blob[:-1], "empty": b"",
               "garbage": bytes(range(256)) * 2, "zeros": bytes(len(blob)),
               "flipped": blob[:20] + bytes([blob[20] ^ 0x10]) + blob[21:], "extended": blob + b"\0"}
    for label, bad in damaged.items():
        out = c_state()
        trace(f"fmi3DeserializeFMUState({label})")
        ctx.refused(c, name, "fmi3DeserializeFMUState",
                    lambda: L.fmi3DeserializeFMUState(c, C.create_string_buffer(bad, max(len(bad), 1)), len(bad),
                                                      C.byref(out)))
        assert not out.value, f"fmi3DeserializeFMUState({label}) refused but wrote a state"
    expect(ctx.step(c, 1e-3, 1e-3)[0], (OK, WARNING), "fmi3DoStep")
    st2 = c_state()
    expect(L.fmi3DeserializeFMUState(c, C.create_string_buffer(blob, len(blob)), len(blob), C.byref(st2)), OK,
           "fmi3DeserializeFMUState")
    assert ctx.serialized(c, st2) == blob, "a deserialized state serializes to other bytes"
    expect(L.fmi3SetFMUState(c, st2), OK, "fmi3SetFMUState")
    assert ctx.fingerprint(c) == blob, "restored, the instance serializes to other bytes"
    got, _, last = ctx.step(c, 1e-3, 1e-3)
    expect(got, (OK, WARNING), "fmi3DoStep after the restore")
    assert last == 2e-3, last
    for s in (st, st2):
        expect(L.fmi3FreeFMUState(c, C.byref(s)), OK, "fmi3FreeFMUState")
        assert not s.value, "fmi3FreeFMUState did not set *FMUState to NULL"
    ctx.free(c)


@case3("fmi3_fmu_state[other interface, other standard]")
def _(ctx):
    """A co-simulation state offered to a model-exchange instance and back, live and serialized:
    refused; and an FMI 2.0 instance's state (the same library) offered live to an FMI 3.0 one."""
    L = ctx.lib
    me, me_name = ctx.new(EVENT, kind=ME)
    cs, cs_name = ctx.new(STEP)
    me_st, me_blob = ctx.taken(me)
    cs_st, cs_blob = ctx.taken(cs)

    def deser(c, blob):
        out = c_state()
        got = L.fmi3DeserializeFMUState(c, C.create_string_buffer(blob, len(blob)), len(blob), C.byref(out))
        if out.value:
            L.fmi3FreeFMUState(c, C.byref(out))
        return got

    ctx.refused(cs, cs_name, "fmi3SetFMUState", lambda: L.fmi3SetFMUState(cs, me_st), also="model exchange")
    ctx.refused(cs, cs_name, "fmi3DeserializeFMUState", lambda: deser(cs, me_blob), also="model exchange")
    ctx.me_refused(me, me_name, "fmi3SetFMUState", lambda: L.fmi3SetFMUState(me, cs_st), also="co-simulation")
    ctx.me_refused(me, me_name, "fmi3DeserializeFMUState", lambda: deser(me, cs_blob), also="co-simulation")
    expect(L.fmi3SetFMUState(cs, cs_st), OK, "fmi3SetFMUState (own)")
    expect(L.fmi3SetFMUState(me, me_st), OK, "fmi3SetFMUState (own)")
    for c, s in ((me, me_st), (cs, cs_st)):
        expect(L.fmi3FreeFMUState(c, C.byref(s)), OK, "fmi3FreeFMUState")
    expect(ctx.step(cs, 0.0, 1e-3)[0], (OK, WARNING), "fmi3DoStep")
    ctx.free(me)
    ctx.free(cs)


@case3("fmi3_misc[foreign FMU state pointers]", isolate=True)
def _(ctx):
    """An instance, zeroed memory or garbage passed as an FMUState: refused (best-effort tag check)."""
    c, name = ctx.new(STEP)
    L = ctx.lib
    other, _ = ctx.new(STEP)
    garbage = C.create_string_buffer(b"\x01" * 64)
    size = C.c_size_t()
    for ptr in (other, C.addressof(C.create_string_buffer(64)), C.addressof(garbage)):
        ctx.refused(c, name, "fmi3SetFMUState", lambda: L.fmi3SetFMUState(c, ptr))
        ctx.refused(c, name, "fmi3SerializedFMUStateSize", lambda: L.fmi3SerializedFMUStateSize(c, ptr, C.byref(size)))
        ctx.refused(c, name, "fmi3SerializeFMUState", lambda: L.fmi3SerializeFMUState(c, ptr, garbage, 64))
        slot = c_state(ptr)
        ctx.refused(c, name, "fmi3FreeFMUState", lambda: L.fmi3FreeFMUState(c, C.byref(slot)))
    ctx.free(other)
    expect(ctx.step(c, 0.0, 1e-3)[0], (OK, WARNING), "fmi3DoStep")
    ctx.free(c)


# ---- frees

@case3("fmi3_free[NULL]")
def _(ctx):
    ctx.lib.fmi3FreeInstance(None)
    c, _ = ctx.new(STEP)
    ctx.free(c)


@case3("fmi3_free[double free of an instance, best-effort]", isolate=True)
def _(ctx):
    """BEST-EFFORT as the FMI 2.0 case: a second fmi3FreeInstance of a just-freed pointer is ignored."""
    for kind, state in ((CS, STEP), (ME, CONT)):
        c, _ = ctx.new(state, kind=kind)
        ctx.lib.fmi3FreeInstance(c)
        ctx.lib.fmi3FreeInstance(c)
    c2, _ = ctx.new(STEP)
    ctx.free(c2)


@case3("fmi3_free[double free of an FMU state, best-effort]", isolate=True)
def _(ctx):
    c, name = ctx.new(STEP)
    L = ctx.lib
    st = c_state()
    expect(L.fmi3GetFMUState(c, C.byref(st)), OK, "fmi3GetFMUState")
    copy = c_state(st.value)
    expect(L.fmi3FreeFMUState(c, C.byref(st)), OK, "fmi3FreeFMUState")
    assert not st.value, "fmi3FreeFMUState did not set *FMUState to NULL"
    expect(L.fmi3FreeFMUState(c, C.byref(st)), OK, "fmi3FreeFMUState(&NULL) after the free")
    for function, call in (("fmi3FreeFMUState", lambda: L.fmi3FreeFMUState(c, C.byref(copy))),
                           ("fmi3SetFMUState", lambda: L.fmi3SetFMUState(c, copy))):
        seen = len(ctx.log)
        expect(call(), ERROR, f"{function} of the freed pointer")
        ctx.expect_logged(name, function, seen)
    expect(ctx.step(c, 0.0, 1e-3)[0], (OK, WARNING), "fmi3DoStep")
    ctx.free(c)


# ---- model exchange: NULL arguments, lengths, non-finite states and times

@case3("fmi3_me[NULL arrays and outputs]", isolate=True)
def _(ctx):
    L, nx, ni = ctx.lib, ctx.md.nx, ctx.md.ni
    c, name = ctx.new(CONT, kind=ME)
    b = c_b3()
    for function in ("fmi3SetContinuousStates", "fmi3GetContinuousStateDerivatives", "fmi3GetContinuousStates",
                     "fmi3GetNominalsOfContinuousStates", "fmi3GetEventIndicators"):
        f = getattr(L, function)
        for n in ((ni,) if function == "fmi3GetEventIndicators" else (nx,)) + (2**31, 2**64 - 1):
            if n:
                trace(f"{function}(c, NULL, {n})")
                ctx.me_refused(c, name, function, lambda: f(c, None, n))
    for args in ((None, C.byref(b)), (C.byref(b), None), (None, None)):
        ctx.me_refused(c, name, "fmi3CompletedIntegratorStep", lambda: L.fmi3CompletedIntegratorStep(c, 1, *args))
    if ni == 0:
        expect(L.fmi3GetEventIndicators(c, None, 0), OK, "fmi3GetEventIndicators(c, NULL, 0)")
    expect(L.fmi3EnterEventMode(c), OK, "fmi3EnterEventMode")
    for k in range(6):
        outs = [C.byref(c_b3()) for _ in range(5)] + [C.byref(C.c_double())]
        outs[k] = None
        ctx.me_refused(c, name, "fmi3UpdateDiscreteStates", lambda: L.fmi3UpdateDiscreteStates(c, *outs))
    flags, t_next = [c_b3(True) for _ in range(5)], C.c_double(-1.0)
    expect(L.fmi3UpdateDiscreteStates(c, *map(C.byref, flags), C.byref(t_next)), OK, "fmi3UpdateDiscreteStates")
    timed = ctx.md.identifier == "EncoderSensor"  # the encoder's samples are time events
    assert [f.value for f in flags] == [False] * 4 + [timed], [f.value for f in flags]
    ctx.free(c)


@case3("fmi3_me[nx, ni other than the model's, non-finite states]")
def _(ctx):
    L, nx, ni = ctx.lib, ctx.md.nx, ctx.md.ni
    c, name = ctx.new(CONT, kind=ME)
    room = reals(*[0.25] * (4 * nx + 8))
    for n in sorted({0, nx - 1, nx + 1, 2 * nx} - {nx, -1}):
        for function in ("fmi3SetContinuousStates", "fmi3GetContinuousStateDerivatives", "fmi3GetContinuousStates",
                         "fmi3GetNominalsOfContinuousStates"):
            f = getattr(L, function)
            ctx.me_refused(c, name, function, lambda: f(c, room, n), also="nx")
    for n in sorted({0, ni - 1, ni + 1, ni + 5} - {ni, -1}):
        ctx.me_refused(c, name, "fmi3GetEventIndicators", lambda: L.fmi3GetEventIndicators(c, room, n), also="ni")
    x = reals(*[0.0] * nx)
    expect(L.fmi3GetContinuousStates(c, x, nx), OK, "fmi3GetContinuousStates")
    for k in range(nx):
        for bad in (math.nan, math.inf, -math.inf):
            y = reals(*x)
            y[k] = bad
            ctx.me_refused(c, name, "fmi3SetContinuousStates", lambda: L.fmi3SetContinuousStates(c, y, nx),
                           also="not finite")
    ctx.integrator_step(c, 1e-3)
    ctx.free(c)


@case3("fmi3_me[time non-finite, backwards]")
def _(ctx):
    L = ctx.lib
    c, name = ctx.new(EVENT, kind=ME)
    for t in (math.nan, math.inf, -math.inf):
        ctx.me_refused(c, name, "fmi3SetTime", lambda: L.fmi3SetTime(c, t), also="not finite")
    ctx.me_refused(c, name, "fmi3SetTime", lambda: L.fmi3SetTime(c, -1e-3), also="before")
    expect(L.fmi3EnterContinuousTimeMode(c), OK, "fmi3EnterContinuousTimeMode")
    for t in (1e-2, 5e-3, 0.0):
        expect(L.fmi3SetTime(c, t), OK, f"fmi3SetTime({t})")
    ctx.integrator_step(c, 5e-3)
    ctx.me_refused(c, name, "fmi3SetTime", lambda: L.fmi3SetTime(c, 4e-3), also="before")
    expect(L.fmi3GetFloat64(c, vrs3(1000), 1, reals(0.0), 1), OK, "fmi3GetFloat64(time)")
    t = reals(0.0)
    L.fmi3GetFloat64(c, vrs3(1000), 1, t, 1)
    assert t[0] == 5e-3, f"the time variable reads {t[0]}, the last set time is 5e-3"
    ctx.free(c)


@case3("fmi3_other_standard[fmi2 functions]")
def _(ctx):
    """An instance made by fmi3Instantiate... given to every fmi2* function that takes an instance:
    each refuses it and says why through the FMI 3.0 logger, the instance is left as it was."""
    no_instance = ("fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate")
    functions = sorted(f for f in H.SIGNATURES if f not in no_instance)
    for kind, state in ((CS, STEP), (ME, EVENT)):
        c, name = ctx.new(state, kind=kind)
        H.refuses_the_other_standard(ctx, c, name, functions, "fmi3Instantiate")
        ctx.free(c)


def _isolated3(name):
    return CASES3[name][1]


def _assert_tables():
    # every instance function is in a table, the unsupported set, or ALWAYS3
    every = set(SIGNATURES3) - set(NO_INSTANCE3) - {"fmi3FreeInstance"}
    assert set(ALLOWED3) == set(ALLOWED3_ME)
    assert set(ALLOWED3) | set(UNSUPPORTED3) == every, sorted(every ^ (set(ALLOWED3) | set(UNSUPPORTED3)))
    assert not set(ALLOWED3) & set(UNSUPPORTED3)


_assert_tables()
