"""Child-process driver of tests/fmus/test_hostile.py: calls an FMU's shared library directly through
ctypes with hostile arguments and reports, per case, what happened.

    python hostile_driver.py UNZIP_DIR CASE [CASE ...]

prints "START <case>" on stderr before each case (so that the parent knows which case a crash or a
hang interrupted) and one JSON line {"case": ..., "ok": bool, "detail": ...} per finished case on
stdout. Importing this module (to list the cases) loads no library; only plain ctypes is used here.

A case is a function of a Ctx. It raises AssertionError (the FMU broke its contract) or returns
None. The expected behaviour is the contract of README.md, "How the FMUs behave towards a master",
and the FMI 2.0.4 state tables as written below: co-simulation (section 4.2.4) in ALLOWED, model
exchange (section 3.2.3) in ALLOWED_ME. An instance refuses every function of the other interface.

UNZIP_DIR of an FMI 3.0 archive (dist/fmi3/<Model>.fmu) runs the FMI 3.0 cases instead
(tests/support/hostile_fmi3.py: CASES3, its tables and Ctx3 over the fmi3* functions), see registry().
"""

import ctypes as C
import itertools
import json
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4

# --------------------------------------------------------------------------------------------
# The C API (fmi2FunctionTypes.h); fmi2Boolean is int, fmi2ValueReference unsigned int.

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
SIGNATURES = {
    "fmi2GetTypesPlatform": (C.c_char_p, []),
    "fmi2GetVersion": (C.c_char_p, []),
    "fmi2SetDebugLogging": (C.c_int, [c_comp, c_bool, C.c_size_t, P(C.c_char_p)]),
    "fmi2Instantiate": (c_comp, [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, P(Callbacks),
                                 c_bool, c_bool]),
    "fmi2FreeInstance": (None, [c_comp]),
    "fmi2SetupExperiment": (C.c_int, [c_comp, c_bool, C.c_double, C.c_double, c_bool, C.c_double]),
    "fmi2EnterInitializationMode": (C.c_int, [c_comp]),
    "fmi2ExitInitializationMode": (C.c_int, [c_comp]),
    "fmi2Terminate": (C.c_int, [c_comp]),
    "fmi2Reset": (C.c_int, [c_comp]),
    "fmi2GetReal": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(C.c_double)]),
    "fmi2GetInteger": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(C.c_int)]),
    "fmi2GetBoolean": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(c_bool)]),
    "fmi2GetString": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(C.c_char_p)]),
    "fmi2SetReal": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(C.c_double)]),
    "fmi2SetInteger": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(C.c_int)]),
    "fmi2SetBoolean": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(c_bool)]),
    "fmi2SetString": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(C.c_char_p)]),
    "fmi2GetFMUstate": (C.c_int, [c_comp, P(c_state)]),
    "fmi2SetFMUstate": (C.c_int, [c_comp, c_state]),
    "fmi2FreeFMUstate": (C.c_int, [c_comp, P(c_state)]),
    "fmi2SerializedFMUstateSize": (C.c_int, [c_comp, c_state, P(C.c_size_t)]),
    "fmi2SerializeFMUstate": (C.c_int, [c_comp, c_state, P(C.c_char), C.c_size_t]),
    "fmi2DeSerializeFMUstate": (C.c_int, [c_comp, P(C.c_char), C.c_size_t, P(c_state)]),
    "fmi2GetDirectionalDerivative": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(c_vr), C.c_size_t,
                                               P(C.c_double), P(C.c_double)]),
    "fmi2SetRealInputDerivatives": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(C.c_int),
                                              P(C.c_double)]),
    "fmi2GetRealOutputDerivatives": (C.c_int, [c_comp, P(c_vr), C.c_size_t, P(C.c_int),
                                               P(C.c_double)]),
    "fmi2DoStep": (C.c_int, [c_comp, C.c_double, C.c_double, c_bool]),
    "fmi2CancelStep": (C.c_int, [c_comp]),
    "fmi2GetStatus": (C.c_int, [c_comp, C.c_int, P(C.c_int)]),
    "fmi2GetRealStatus": (C.c_int, [c_comp, C.c_int, P(C.c_double)]),
    "fmi2GetIntegerStatus": (C.c_int, [c_comp, C.c_int, P(C.c_int)]),
    "fmi2GetBooleanStatus": (C.c_int, [c_comp, C.c_int, P(c_bool)]),
    "fmi2GetStringStatus": (C.c_int, [c_comp, C.c_int, P(C.c_char_p)]),
    # Model Exchange (fmi2FunctionTypes.h, section 3.2)
    "fmi2EnterEventMode": (C.c_int, [c_comp]),
    "fmi2NewDiscreteStates": (C.c_int, [c_comp, P(EventInfo)]),
    "fmi2EnterContinuousTimeMode": (C.c_int, [c_comp]),
    "fmi2CompletedIntegratorStep": (C.c_int, [c_comp, c_bool, P(c_bool), P(c_bool)]),
    "fmi2SetTime": (C.c_int, [c_comp, C.c_double]),
    "fmi2SetContinuousStates": (C.c_int, [c_comp, P(C.c_double), C.c_size_t]),
    "fmi2GetDerivatives": (C.c_int, [c_comp, P(C.c_double), C.c_size_t]),
    "fmi2GetEventIndicators": (C.c_int, [c_comp, P(C.c_double), C.c_size_t]),
    "fmi2GetContinuousStates": (C.c_int, [c_comp, P(C.c_double), C.c_size_t]),
    "fmi2GetNominalsOfContinuousStates": (C.c_int, [c_comp, P(C.c_double), C.c_size_t]),
}
ME_FUNCTIONS = ("fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
                "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetDerivatives",
                "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetNominalsOfContinuousStates")
ME, CS = 0, 1  # fmi2Type

# --------------------------------------------------------------------------------------------
# The FMI 2.0.4 co-simulation state table (section 4.2.4), written from the standard.

INST, INIT, COMPLETE, IN_PROGRESS, FAILED, CANCELED, TERMINATED, ERR = (
    "instantiated", "initialization mode", "step complete", "step in progress", "step failed",
    "step canceled", "terminated", "error")
_settled = {INST, INIT, COMPLETE, FAILED, CANCELED, TERMINATED, ERR}
_readable = {INIT, COMPLETE, FAILED, CANCELED, TERMINATED, ERR}
ALLOWED = {
    "fmi2SetDebugLogging": _settled | {IN_PROGRESS},
    "fmi2SetupExperiment": {INST},
    "fmi2EnterInitializationMode": {INST},
    "fmi2ExitInitializationMode": {INIT},
    "fmi2Terminate": {COMPLETE, FAILED},
    "fmi2Reset": set(_settled),
    "fmi2FreeInstance": set(_settled),
    **{f"fmi2Get{t}": set(_readable) for t in ("Real", "Integer", "Boolean", "String")},
    **{f"fmi2Set{t}": {INST, INIT, COMPLETE} for t in ("Real", "Integer", "Boolean", "String")},
    **{f: set(_settled) for f in ("fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
                                  "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
                                  "fmi2DeSerializeFMUstate")},
    "fmi2GetDirectionalDerivative": set(_readable),
    "fmi2SetRealInputDerivatives": {INST, INIT, COMPLETE},
    "fmi2GetRealOutputDerivatives": {COMPLETE, FAILED, CANCELED, TERMINATED, ERR},
    "fmi2DoStep": {COMPLETE},
    "fmi2CancelStep": {IN_PROGRESS},
    **{f"fmi2Get{t}Status": {COMPLETE, IN_PROGRESS, FAILED, CANCELED, TERMINATED}
       for t in ("", "Real", "Integer", "Boolean", "String")},
}
# Reachable from outside: fmi2DoStep is synchronous and never returns fmi2Discard or fmi2Pending
# here, so "step in progress", "step failed" and "step canceled" cannot be entered.
REACHABLE = (INST, INIT, COMPLETE, TERMINATED, ERR)
CS_FUNCTIONS = ("fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep",
                *(f"fmi2Get{t}Status" for t in ("", "Real", "Integer", "Boolean", "String")))

# The FMI 2.0.4 model-exchange state table (section 3.2.3), written from the standard. The
# functions of co-simulation only are allowed nowhere in a model-exchange instance.
EVENT, CONT = "event mode", "continuous-time mode"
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
    **{f"fmi2Get{t}": set(_me_readable) for t in ("Real", "Integer", "Boolean", "String")},
    # Real: in continuous-time mode the continuous inputs only (checked per variable)
    "fmi2SetReal": {INST, INIT, EVENT, CONT},
    **{f"fmi2Set{t}": {INST, INIT, EVENT} for t in ("Integer", "Boolean", "String")},
    **{f: set(_me_all) for f in ("fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
                                 "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
                                 "fmi2DeSerializeFMUstate")},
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
for _f in ME_FUNCTIONS:
    ALLOWED[_f] = set()  # a co-simulation instance refuses them all
# The model-exchange states a master reaches: every one. The error state, which no call of these
# models' model exchange enters, by restoring an FMU state a co-simulation instance took in it
# (the states both interfaces share carry nothing of either).
REACHABLE_ME = (INST, INIT, EVENT, CONT, TERMINATED, ERR)
INSTANCE_FUNCTIONS = sorted(f for f in ALLOWED if f != "fmi2FreeInstance")


def forbidden(state, kind=CS):
    table = ALLOWED if kind == CS else ALLOWED_ME
    return [f for f in INSTANCE_FUNCTIONS if state not in table[f]]


def other_interface(function, kind):
    """The words of the refusal of a function the instance's interface does not have, else None."""
    if kind == CS and function in ME_FUNCTIONS:
        return "instantiated for co-simulation"
    if kind == ME and function in CS_FUNCTIONS:
        return "instantiated for model exchange"
    return None


# --------------------------------------------------------------------------------------------

class Model:
    """What the cases need from modelDescription.xml, FMI 2.0 or FMI 3.0 (`fmi` is 2 or 3; the
    FMI 3.0 types are named by their FMI 2.0 names: Float64 is "Real", Int32 "Integer")."""

    def __init__(self, unzip_dir):
        root = ET.parse(Path(unzip_dir) / "modelDescription.xml").getroot()
        self.fmi = 3 if root.get("fmiVersion", "").startswith("3") else 2
        self.guid = root.get("guid") if self.fmi == 2 else root.get("instantiationToken")
        self.identifier = root.find("CoSimulation").get("modelIdentifier")
        platform = "linux64" if self.fmi == 2 else "x86_64-linux"
        self.so = Path(unzip_dir) / "binaries" / platform / f"{self.identifier}.so"
        self.vars = []
        if self.fmi == 2:
            self.ni = int(root.get("numberOfEventIndicators", "0"))
            self.nx = len(root.find("ModelStructure").findall("Derivatives/Unknown"))
            variables = [(sv, next(ch.tag for ch in sv if ch.tag in ("Real", "Integer", "Boolean", "String")))
                         for sv in root.iter("ScalarVariable")]
        else:
            self.ni = len(root.find("ModelStructure").findall("EventIndicator"))
            self.nx = len(root.find("ModelStructure").findall("ContinuousStateDerivative"))
            names = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean", "String": "String"}
            variables = [(v, names[v.tag]) for v in root.find("ModelVariables")]
        for sv, ty in variables:
            self.vars.append({"name": sv.get("name"), "vr": int(sv.get("valueReference")),
                              "causality": sv.get("causality", "local"),
                              "variability": sv.get("variability", "continuous"), "type": ty})

    def var(self, name):
        return next(v for v in self.vars if v["name"] == name)

    def first(self, ty, causality=None):
        for v in self.vars:
            if v["type"] == ty and (causality is None or v["causality"] == causality):
                return v
        return None

    def unknown_vr(self):
        used = {v["vr"] for v in self.vars}
        return next(vr for vr in itertools.count(1000) if vr not in used)


class Lib:
    def __init__(self, so):
        self.dll = C.CDLL(str(so))
        for name, (res, args) in SIGNATURES.items():
            f = getattr(self.dll, name)
            f.restype, f.argtypes = res, args
            setattr(self, name, f)


LIBC = C.CDLL(None)
LIBC.calloc.restype, LIBC.calloc.argtypes = C.c_void_p, [C.c_size_t, C.c_size_t]
LIBC.free.argtypes = [C.c_void_p]


class Ctx:
    """One FMU's library, its model description and the log of every instance of this process."""

    def __init__(self, unzip_dir):
        self.md = Model(unzip_dir)
        self.lib = Lib(self.md.so)
        self.log = []  # (instance, status, category, message)
        self.names = itertools.count(1)

        def logger(_env, instance, status, category, message):
            text = (message or b"").decode("utf-8", "replace").replace("%%", "%")
            self.log.append(((instance or b"").decode("utf-8", "replace"), status,
                             (category or b"").decode(), text))

        self._logger = LOGGER(logger)
        self._alloc = ALLOC(lambda n, size: LIBC.calloc(n, size))
        self._free = FREE(lambda p: LIBC.free(p))
        self.callbacks = Callbacks(self._logger, self._alloc, self._free, STEP_FINISHED(), None)
        real_in = self.md.first("Real", "input")
        self.real_input = real_in["vr"]
        self.real_output = self.md.first("Real", "output")["vr"]
        self.real_param = self.md.first("Real", "parameter")["vr"]
        self.real_param_name = self.md.first("Real", "parameter")["name"]
        self.real_input_name = real_in["name"]
        self.bool_var = self.md.first("Boolean")
        self.int_var = self.md.first("Integer")

    # ---- instances and states

    def instantiate(self, name=None, kind=1, guid=None, callbacks="default", logging_on=1):
        name = name if name is not None else f"{self.md.identifier}_{next(self.names)}"
        cb = C.byref(self.callbacks) if callbacks == "default" else callbacks
        return self.lib.fmi2Instantiate(
            None if name is None else name.encode(), kind,
            (self.md.guid if guid is None else guid).encode() if guid is not False else None,
            b"file:///nonexistent", cb, 0, logging_on)

    def new(self, state=INST, kind=CS):
        """A fresh instance in `state` (one of REACHABLE, or of REACHABLE_ME with kind=ME) and its name."""
        name = f"{self.md.identifier}_{next(self.names)}"
        c = self.instantiate(name, kind=kind)
        assert c, f"fmi2Instantiate({name!r}) returned NULL: {self.messages(name)}"
        L = self.lib
        if state == INST:
            return c, name
        if kind == ME and state == ERR:
            # no model-exchange call fails: restore a state a co-simulation instance took in error
            cs, _ = self.new(ERR)
            st = c_state()
            expect(L.fmi2GetFMUstate(cs, C.byref(st)), OK, "fmi2GetFMUstate (co-simulation, error)")
            expect(L.fmi2SetFMUstate(c, st), OK, "fmi2SetFMUstate of the error state")
            expect(L.fmi2FreeFMUstate(cs, C.byref(st)), OK, "fmi2FreeFMUstate")
            self.free(cs)
            return c, name
        expect(L.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK, "fmi2SetupExperiment")
        expect(L.fmi2EnterInitializationMode(c), OK, "fmi2EnterInitializationMode")
        if state == INIT:
            return c, name
        if state == ERR and self.md.identifier == "EncoderSensor":
            # The encoder's step fails only on a reading that is not finite: a count of theta beyond
            # a double's range (fail_step sets theta = 1e308).
            counts = self.md.var("counts_per_rev")["vr"]
            expect(L.fmi2SetInteger(c, vrs(counts), 1, ints(2**31 - 1)), OK, "fmi2SetInteger")
        expect(L.fmi2ExitInitializationMode(c), (OK, WARNING), "fmi2ExitInitializationMode")
        if state in (COMPLETE, EVENT):
            return c, name
        if kind == ME:
            expect(L.fmi2EnterContinuousTimeMode(c), OK, "fmi2EnterContinuousTimeMode")
            if state == CONT:
                return c, name
            if state == TERMINATED:
                self.integrator_step(c, 1e-3)
                expect(L.fmi2Terminate(c), OK, "fmi2Terminate")
                return c, name
            raise ValueError(state)
        if state == TERMINATED:
            expect(L.fmi2DoStep(c, 0.0, 1e-3, 1), (OK, WARNING), "fmi2DoStep")
            expect(L.fmi2Terminate(c), OK, "fmi2Terminate")
            return c, name
        if state == ERR:
            self.fail_step(c, name)
            return c, name
        raise ValueError(state)

    def fail_step(self, c, name):
        """Drive the instance into the error state with a step whose state becomes non-finite."""
        huge = self.huge_input_value()
        expect(self.lib.fmi2SetReal(c, vrs(self.real_input), 1, reals(huge)), OK, "fmi2SetReal")
        seen = len(self.log)
        status = self.lib.fmi2DoStep(c, 0.0, 1e-2, 1)
        assert status == ERROR, (f"fmi2DoStep with {self.real_input_name} = {huge} returned {status}, "
                                 "expected fmi2Error (non-finite state)")
        self.expect_logged(name, "fmi2DoStep", seen)

    def integrator_step(self, c, t, t0=0.0):
        """One explicit Euler step of the continuous states from time t0 to t, completed (model
        exchange, continuous-time mode)."""
        L, nx = self.lib, self.md.nx
        x, dx = reals(*[0.0] * nx), reals(*[0.0] * nx)
        expect(L.fmi2GetContinuousStates(c, x, nx), OK, "fmi2GetContinuousStates")
        expect(L.fmi2GetDerivatives(c, dx, nx), OK, "fmi2GetDerivatives")
        expect(L.fmi2SetTime(c, t), OK, f"fmi2SetTime({t})")
        expect(L.fmi2SetContinuousStates(c, reals(*[a + (t - t0) * b for a, b in zip(x, dx)]), nx), OK,
               "fmi2SetContinuousStates")
        enter, stop = c_bool(7), c_bool(7)
        expect(L.fmi2CompletedIntegratorStep(c, 1, C.byref(enter), C.byref(stop)), OK,
               "fmi2CompletedIntegratorStep")
        assert (enter.value, stop.value) == (0, 0), (
            f"fmi2CompletedIntegratorStep: enterEventMode {enter.value}, terminateSimulation {stop.value}; "
            "these models have no step events")

    def huge_input_value(self):
        return 1e308

    def free(self, c):
        self.lib.fmi2FreeInstance(c)

    # ---- the log

    def messages(self, name, since=0):
        return [r for r in self.log[since:] if r[0] == name]

    def expect_logged(self, name, function, since, status=ERROR, also=None):
        new = self.messages(name, since)
        hits = [r for r in new if r[1] == status and function in r[3]
                and (also is None or also in r[3])]
        assert hits, (f"no status-{status} message naming {function}"
                      + (f" and {also!r}" if also else "") + f"; new messages: {new}")

    # ---- "changes nothing": the serialized FMU state before and after a refused call

    def fingerprint(self, c):
        """The serialized FMU state. Reading a variable first: fmi2Get* refreshes outputs computed
        lazily (a cache, not a change), which would otherwise show up in the bytes. In
        instantiated the read is refused (and logged) and refreshes nothing."""
        L = self.lib
        L.fmi2GetReal(c, vrs(self.real_output), 1, reals(0.0))
        s = c_state()
        assert L.fmi2GetFMUstate(c, C.byref(s)) == OK, "fmi2GetFMUstate failed"
        size = C.c_size_t()
        assert L.fmi2SerializedFMUstateSize(c, s, C.byref(size)) == OK
        buf = C.create_string_buffer(size.value)
        assert L.fmi2SerializeFMUstate(c, s, buf, size.value) == OK
        assert L.fmi2FreeFMUstate(c, C.byref(s)) == OK and not s.value
        return buf.raw

    def refused(self, c, name, function, call, status=ERROR, also=None):
        """call() returns `status`, logs it naming `function`, and changes nothing."""
        global TRIED
        before = self.fingerprint(c)
        seen = len(self.log)
        TRIED += 1
        print(f"CALL {function} (refused call #{TRIED} of this case)", file=sys.stderr, flush=True)
        got = call()
        assert got == status, f"{function}: returned {got}, expected {status}"
        self.expect_logged(name, function, seen, status, also)
        assert self.fingerprint(c) == before, f"{function}: the refused call changed the instance"


def trace(label):
    print(f"CALL {label}", file=sys.stderr, flush=True)


TRIED = 0  # hostile calls made by the current case (refused() and expect())


def expect(got, want, what):
    global TRIED
    TRIED += 1
    want = want if isinstance(want, tuple) else (want,)
    assert got in want, f"{what} returned {got}, expected {want}"


def vrs(*v):
    return (c_vr * len(v))(*v)


def reals(*x):
    return (C.c_double * len(x))(*x)


def ints(*x):
    return (C.c_int * len(x))(*x)


# --------------------------------------------------------------------------------------------
# A valid call of every instance function (valid pointers, sensible values), to test states.

def plausible_call(f, c):
    """`f(c, ...)` with plausible arguments, none NULL: sizes and counts 1, numbers 0, and room for 64
    bytes behind every pointer (for a call refused before it reads its arguments)."""
    args = []
    for t in f.argtypes[1:]:
        if t is C.c_size_t:
            args.append(1)
        elif issubclass(t, C._SimpleCData) and t._type_ in "bBhHiIlLqQfd?":
            args.append(t(0))
        else:
            args.append(C.cast(C.create_string_buffer(64), t))
    return lambda: f(c, *args)


def refuses_the_other_standard(ctx, c, name, functions, made_by):
    """Every function of `functions` (the other standard's, each taking an instance) with the instance
    `c`: refused with Error (the free function: nothing freed), the reason logged through the
    instance's own logger, the instance unchanged (its serialized state) and still usable."""
    before = ctx.fingerprint(c)
    for function in functions:
        since = len(ctx.log)
        trace(f"{function}({name}, ...)")
        got = plausible_call(getattr(ctx.lib, function), c)()
        if not function.endswith("FreeInstance"):
            expect(got, ERROR, f"{function} of an instance made by {made_by}")
        ctx.expect_logged(name, function, since, also=f"made by {made_by}")
    assert ctx.fingerprint(c) == before, "a refused call of the other standard changed the instance"


def valid_call(ctx, c, function):
    L = ctx.lib
    o, i = ctx.real_output, ctx.real_input
    out_d, out_i, out_s = reals(0.0), ints(0), (C.c_char_p * 1)()
    nx, ni = ctx.md.nx, ctx.md.ni
    st = c_state()

    def int_args():
        return (vrs(ctx.int_var["vr"]), 1) if ctx.int_var else (vrs(0), 0)

    def bool_args():
        return (vrs(ctx.bool_var["vr"]), 1) if ctx.bool_var else (vrs(0), 0)

    calls = {
        "fmi2SetDebugLogging": lambda: L.fmi2SetDebugLogging(
            c, 1, 1, (C.c_char_p * 1)(b"logStatusError")),
        "fmi2SetupExperiment": lambda: L.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
        "fmi2EnterInitializationMode": lambda: L.fmi2EnterInitializationMode(c),
        "fmi2ExitInitializationMode": lambda: L.fmi2ExitInitializationMode(c),
        "fmi2Terminate": lambda: L.fmi2Terminate(c),
        "fmi2Reset": lambda: L.fmi2Reset(c),
        "fmi2GetReal": lambda: L.fmi2GetReal(c, vrs(o), 1, out_d),
        "fmi2GetInteger": lambda: L.fmi2GetInteger(c, *int_args(), out_i),
        "fmi2GetBoolean": lambda: L.fmi2GetBoolean(c, *bool_args(), out_i),
        "fmi2GetString": lambda: L.fmi2GetString(c, vrs(0), 0, out_s),
        "fmi2SetReal": lambda: L.fmi2SetReal(c, vrs(i), 1, reals(0.0)),
        "fmi2SetInteger": lambda: L.fmi2SetInteger(c, *int_args(), ints(3)),
        "fmi2SetBoolean": lambda: L.fmi2SetBoolean(c, *bool_args(), ints(1)),
        "fmi2SetString": lambda: L.fmi2SetString(c, vrs(0), 0, (C.c_char_p * 1)(b"x")),
        "fmi2GetFMUstate": lambda: L.fmi2GetFMUstate(c, C.byref(st)),
        "fmi2GetDirectionalDerivative": lambda: L.fmi2GetDirectionalDerivative(
            c, vrs(o), 1, vrs(i), 1, reals(1.0), out_d),
        "fmi2SetRealInputDerivatives": lambda: L.fmi2SetRealInputDerivatives(
            c, vrs(i), 1, ints(1), reals(0.0)),
        "fmi2GetRealOutputDerivatives": lambda: L.fmi2GetRealOutputDerivatives(
            c, vrs(o), 1, ints(1), out_d),
        "fmi2DoStep": lambda: L.fmi2DoStep(c, 0.0, 1e-3, 1),
        "fmi2CancelStep": lambda: L.fmi2CancelStep(c),
        "fmi2GetStatus": lambda: L.fmi2GetStatus(c, 0, out_i),
        "fmi2GetRealStatus": lambda: L.fmi2GetRealStatus(c, 2, out_d),
        "fmi2GetIntegerStatus": lambda: L.fmi2GetIntegerStatus(c, 0, out_i),
        "fmi2GetBooleanStatus": lambda: L.fmi2GetBooleanStatus(c, 3, out_i),
        "fmi2GetStringStatus": lambda: L.fmi2GetStringStatus(c, 0, out_s),
        "fmi2EnterEventMode": lambda: L.fmi2EnterEventMode(c),
        "fmi2NewDiscreteStates": lambda: L.fmi2NewDiscreteStates(c, C.byref(EventInfo())),
        "fmi2EnterContinuousTimeMode": lambda: L.fmi2EnterContinuousTimeMode(c),
        "fmi2CompletedIntegratorStep": lambda: L.fmi2CompletedIntegratorStep(
            c, 1, C.byref(c_bool()), C.byref(c_bool())),
        "fmi2SetTime": lambda: L.fmi2SetTime(c, 1e-3),
        "fmi2SetContinuousStates": lambda: L.fmi2SetContinuousStates(c, reals(*[0.1] * nx), nx),
        "fmi2GetDerivatives": lambda: L.fmi2GetDerivatives(c, reals(*[0.0] * nx), nx),
        "fmi2GetEventIndicators": lambda: L.fmi2GetEventIndicators(c, reals(*[0.0] * max(1, ni)), ni),
        "fmi2GetContinuousStates": lambda: L.fmi2GetContinuousStates(c, reals(*[0.0] * nx), nx),
        "fmi2GetNominalsOfContinuousStates": lambda: L.fmi2GetNominalsOfContinuousStates(
            c, reals(*[0.0] * nx), nx),
    }
    # The FMU-state functions are allowed in every reachable state; they get a live state.
    if function in calls:
        return calls[function]
    raise KeyError(function)


# --------------------------------------------------------------------------------------------
# The cases. CASES maps a name to (function, isolate): isolated cases run alone in their child.

CASES = {}


def case(name, isolate=False):
    def register(f):
        CASES[name] = (f, isolate)
        return f
    return register


# ---- every function in every reachable state where the standard forbids it

def _refused_in_state(ctx, c, name, state, kind):
    for function in forbidden(state, kind):
        ctx.refused(c, name, function, valid_call(ctx, c, function),
                    also=other_interface(function, kind) or "not allowed")


def _state_case(state):
    def run(ctx):
        # ERR is reached with a failing fmi2DoStep (Ctx.fail_step: a non-finite state)
        c, name = ctx.new(state)
        try:
            _refused_in_state(ctx, c, name, state, CS)
            # Still usable: the next allowed transition succeeds.
            L = ctx.lib
            if state == INST:
                expect(L.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK, "fmi2SetupExperiment")
                expect(L.fmi2EnterInitializationMode(c), OK, "fmi2EnterInitializationMode")
            elif state == INIT:
                expect(L.fmi2ExitInitializationMode(c), (OK, WARNING), "fmi2ExitInitializationMode")
            elif state == COMPLETE:
                expect(L.fmi2DoStep(c, 0.0, 1e-3, 1), (OK, WARNING), "fmi2DoStep")
                expect(L.fmi2Terminate(c), OK, "fmi2Terminate")
            else:  # terminated, error: fmi2Reset, then a full start again
                expect(L.fmi2Reset(c), OK, "fmi2Reset")
                expect(L.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK, "fmi2SetupExperiment")
                expect(L.fmi2EnterInitializationMode(c), OK, "fmi2EnterInitializationMode")
                expect(L.fmi2ExitInitializationMode(c), (OK, WARNING), "fmi2ExitInitializationMode")
                expect(L.fmi2DoStep(c, 0.0, 1e-3, 1), (OK, WARNING), "fmi2DoStep")
        finally:
            ctx.free(c)
    return run


for _s in REACHABLE:
    case(f"state[{_s}]")(_state_case(_s))


def _me_state_case(state):
    def run(ctx):
        c, name = ctx.new(state, kind=ME)
        try:
            _refused_in_state(ctx, c, name, state, ME)
            # Still usable: the next allowed transitions succeed.
            L = ctx.lib
            if state in (TERMINATED, ERR):
                expect(L.fmi2Reset(c), OK, "fmi2Reset")
            if state in (INST, TERMINATED, ERR):
                expect(L.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK, "fmi2SetupExperiment")
                expect(L.fmi2EnterInitializationMode(c), OK, "fmi2EnterInitializationMode")
            if state not in (EVENT, CONT):
                expect(L.fmi2ExitInitializationMode(c), (OK, WARNING), "fmi2ExitInitializationMode")
            if state != CONT:
                expect(L.fmi2EnterContinuousTimeMode(c), OK, "fmi2EnterContinuousTimeMode")
            ctx.integrator_step(c, 1e-3)
            expect(L.fmi2EnterEventMode(c), OK, "fmi2EnterEventMode")
            expect(L.fmi2Terminate(c), OK, "fmi2Terminate")
        finally:
            ctx.free(c)
    return run


for _s in REACHABLE_ME:
    case(f"me_state[{_s}]")(_me_state_case(_s))


def count_state_calls():
    return sum(len(forbidden(s)) for s in REACHABLE) + sum(len(forbidden(s, ME)) for s in REACHABLE_ME)


# ---- NULL pointers

def _null_component(ctx):
    L = ctx.lib
    n, d, i = None, reals(0.0), ints(0)
    nx = ctx.md.nx
    x = reals(*[0.0] * max(nx, ctx.md.ni, 1))
    v = vrs(ctx.real_output)
    st = c_state()
    size = C.c_size_t()
    calls = {
        "fmi2SetDebugLogging": lambda: L.fmi2SetDebugLogging(n, 1, 0, None),
        "fmi2SetupExperiment": lambda: L.fmi2SetupExperiment(n, 0, 0.0, 0.0, 0, 0.0),
        "fmi2EnterInitializationMode": lambda: L.fmi2EnterInitializationMode(n),
        "fmi2ExitInitializationMode": lambda: L.fmi2ExitInitializationMode(n),
        "fmi2Terminate": lambda: L.fmi2Terminate(n),
        "fmi2Reset": lambda: L.fmi2Reset(n),
        "fmi2GetReal": lambda: L.fmi2GetReal(n, v, 1, d),
        "fmi2GetInteger": lambda: L.fmi2GetInteger(n, v, 1, i),
        "fmi2GetBoolean": lambda: L.fmi2GetBoolean(n, v, 1, i),
        "fmi2GetString": lambda: L.fmi2GetString(n, v, 1, (C.c_char_p * 1)()),
        "fmi2SetReal": lambda: L.fmi2SetReal(n, v, 1, d),
        "fmi2SetInteger": lambda: L.fmi2SetInteger(n, v, 1, i),
        "fmi2SetBoolean": lambda: L.fmi2SetBoolean(n, v, 1, i),
        "fmi2SetString": lambda: L.fmi2SetString(n, v, 1, (C.c_char_p * 1)(b"x")),
        "fmi2GetFMUstate": lambda: L.fmi2GetFMUstate(n, C.byref(st)),
        "fmi2SetFMUstate": lambda: L.fmi2SetFMUstate(n, None),
        "fmi2FreeFMUstate": lambda: L.fmi2FreeFMUstate(n, C.byref(st)),
        "fmi2SerializedFMUstateSize": lambda: L.fmi2SerializedFMUstateSize(n, None, C.byref(size)),
        "fmi2SerializeFMUstate": lambda: L.fmi2SerializeFMUstate(n, None, C.create_string_buffer(8), 8),
        "fmi2DeSerializeFMUstate": lambda: L.fmi2DeSerializeFMUstate(
            n, C.create_string_buffer(8), 8, C.byref(st)),
        "fmi2GetDirectionalDerivative": lambda: L.fmi2GetDirectionalDerivative(n, v, 1, v, 1, d, d),
        "fmi2SetRealInputDerivatives": lambda: L.fmi2SetRealInputDerivatives(n, v, 1, ints(1), d),
        "fmi2GetRealOutputDerivatives": lambda: L.fmi2GetRealOutputDerivatives(n, v, 1, ints(1), d),
        "fmi2DoStep": lambda: L.fmi2DoStep(n, 0.0, 1e-3, 1),
        "fmi2CancelStep": lambda: L.fmi2CancelStep(n),
        "fmi2GetStatus": lambda: L.fmi2GetStatus(n, 0, i),
        "fmi2GetRealStatus": lambda: L.fmi2GetRealStatus(n, 2, d),
        "fmi2GetIntegerStatus": lambda: L.fmi2GetIntegerStatus(n, 0, i),
        "fmi2GetBooleanStatus": lambda: L.fmi2GetBooleanStatus(n, 3, i),
        "fmi2GetStringStatus": lambda: L.fmi2GetStringStatus(n, 0, (C.c_char_p * 1)()),
        "fmi2EnterEventMode": lambda: L.fmi2EnterEventMode(n),
        "fmi2NewDiscreteStates": lambda: L.fmi2NewDiscreteStates(n, C.byref(EventInfo())),
        "fmi2EnterContinuousTimeMode": lambda: L.fmi2EnterContinuousTimeMode(n),
        "fmi2CompletedIntegratorStep": lambda: L.fmi2CompletedIntegratorStep(n, 1, C.byref(c_bool()),
                                                                             C.byref(c_bool())),
        "fmi2SetTime": lambda: L.fmi2SetTime(n, 0.0),
        "fmi2SetContinuousStates": lambda: L.fmi2SetContinuousStates(n, x, nx),
        "fmi2GetDerivatives": lambda: L.fmi2GetDerivatives(n, x, nx),
        "fmi2GetEventIndicators": lambda: L.fmi2GetEventIndicators(n, x, ctx.md.ni),
        "fmi2GetContinuousStates": lambda: L.fmi2GetContinuousStates(n, x, nx),
        "fmi2GetNominalsOfContinuousStates": lambda: L.fmi2GetNominalsOfContinuousStates(n, x, nx),
    }
    assert sorted(calls) == INSTANCE_FUNCTIONS
    return calls


@case("null[component]")
def _(ctx):
    for function, call in _null_component(ctx).items():
        trace(f"{function}(NULL, ...)")
        expect(call(), ERROR, f"{function}(NULL, ...)")
    ctx.lib.fmi2FreeInstance(None)  # ignored, no crash


def _null_arguments(ctx, c):
    """(function, what, call) with one NULL pointer argument each (n > 0 where there is an n)."""
    L = ctx.lib
    o, i = ctx.real_output, ctx.real_input
    bvr = ctx.bool_var["vr"] if ctx.bool_var else o
    ivr = ctx.int_var["vr"] if ctx.int_var else o
    d, n1 = reals(0.0), ints(0)
    buf = C.create_string_buffer(4096)
    live = c_state()
    assert L.fmi2GetFMUstate(c, C.byref(live)) == OK
    size = C.c_size_t()
    assert L.fmi2SerializedFMUstateSize(c, live, C.byref(size)) == OK
    assert L.fmi2SerializeFMUstate(c, live, buf, size.value) == OK
    out = c_state()
    cases = [
        ("fmi2SetDebugLogging", "categories[] NULL, n = 1", lambda: L.fmi2SetDebugLogging(c, 1, 1, None)),
        ("fmi2SetDebugLogging", "categories[0] NULL", lambda: L.fmi2SetDebugLogging(c, 1, 1, (C.c_char_p * 1)())),
        ("fmi2GetReal", "vr[] NULL", lambda: L.fmi2GetReal(c, None, 1, d)),
        ("fmi2GetReal", "value[] NULL", lambda: L.fmi2GetReal(c, vrs(o), 1, None)),
        ("fmi2GetInteger", "vr[] NULL", lambda: L.fmi2GetInteger(c, None, 1, n1)),
        ("fmi2GetInteger", "value[] NULL", lambda: L.fmi2GetInteger(c, vrs(ivr), 1, None)),
        ("fmi2GetBoolean", "vr[] NULL", lambda: L.fmi2GetBoolean(c, None, 1, n1)),
        ("fmi2GetBoolean", "value[] NULL", lambda: L.fmi2GetBoolean(c, vrs(bvr), 1, None)),
        ("fmi2GetString", "vr[] NULL", lambda: L.fmi2GetString(c, None, 1, (C.c_char_p * 1)())),
        ("fmi2GetString", "value[] NULL", lambda: L.fmi2GetString(c, vrs(o), 1, None)),
        ("fmi2SetReal", "vr[] NULL", lambda: L.fmi2SetReal(c, None, 1, d)),
        ("fmi2SetReal", "value[] NULL", lambda: L.fmi2SetReal(c, vrs(i), 1, None)),
        ("fmi2SetInteger", "vr[] NULL", lambda: L.fmi2SetInteger(c, None, 1, n1)),
        ("fmi2SetInteger", "value[] NULL", lambda: L.fmi2SetInteger(c, vrs(ivr), 1, None)),
        ("fmi2SetBoolean", "vr[] NULL", lambda: L.fmi2SetBoolean(c, None, 1, n1)),
        ("fmi2SetBoolean", "value[] NULL", lambda: L.fmi2SetBoolean(c, vrs(bvr), 1, None)),
        ("fmi2SetString", "vr[] NULL", lambda: L.fmi2SetString(c, None, 1, (C.c_char_p * 1)(b"x"))),
        ("fmi2SetString", "value[] NULL", lambda: L.fmi2SetString(c, vrs(o), 1, None)),
        ("fmi2GetFMUstate", "FMUstate* NULL", lambda: L.fmi2GetFMUstate(c, None)),
        ("fmi2SetFMUstate", "FMUstate NULL", lambda: L.fmi2SetFMUstate(c, None)),
        ("fmi2FreeFMUstate", "FMUstate* NULL", lambda: L.fmi2FreeFMUstate(c, None)),
        ("fmi2SerializedFMUstateSize", "FMUstate NULL", lambda: L.fmi2SerializedFMUstateSize(c, None, C.byref(size))),
        ("fmi2SerializedFMUstateSize", "size* NULL", lambda: L.fmi2SerializedFMUstateSize(c, live, None)),
        ("fmi2SerializeFMUstate", "FMUstate NULL", lambda: L.fmi2SerializeFMUstate(c, None, buf, size.value)),
        ("fmi2SerializeFMUstate", "serializedState[] NULL", lambda: L.fmi2SerializeFMUstate(c, live, None, size.value)),
        ("fmi2DeSerializeFMUstate", "serializedState[] NULL", lambda: L.fmi2DeSerializeFMUstate(c, None, size.value, C.byref(out))),
        ("fmi2DeSerializeFMUstate", "FMUstate* NULL", lambda: L.fmi2DeSerializeFMUstate(c, buf, size.value, None)),
        ("fmi2GetDirectionalDerivative", "all arrays NULL", lambda: L.fmi2GetDirectionalDerivative(c, None, 1, None, 1, None, None)),
        ("fmi2SetRealInputDerivatives", "vr[] NULL", lambda: L.fmi2SetRealInputDerivatives(c, None, 1, ints(1), d)),
        ("fmi2SetRealInputDerivatives", "order[] NULL", lambda: L.fmi2SetRealInputDerivatives(c, vrs(i), 1, None, d)),
        ("fmi2SetRealInputDerivatives", "value[] NULL", lambda: L.fmi2SetRealInputDerivatives(c, vrs(i), 1, ints(1), None)),
        ("fmi2GetRealOutputDerivatives", "vr[] NULL", lambda: L.fmi2GetRealOutputDerivatives(c, None, 1, ints(1), d)),
        ("fmi2GetRealOutputDerivatives", "order[] NULL", lambda: L.fmi2GetRealOutputDerivatives(c, vrs(o), 1, None, d)),
        ("fmi2GetRealOutputDerivatives", "value[] NULL", lambda: L.fmi2GetRealOutputDerivatives(c, vrs(o), 1, ints(1), None)),
        ("fmi2GetStatus", "value* NULL", lambda: L.fmi2GetStatus(c, 0, None)),
        ("fmi2GetRealStatus", "value* NULL", lambda: L.fmi2GetRealStatus(c, 2, None)),
        ("fmi2GetIntegerStatus", "value* NULL", lambda: L.fmi2GetIntegerStatus(c, 0, None)),
        ("fmi2GetBooleanStatus", "value* NULL", lambda: L.fmi2GetBooleanStatus(c, 3, None)),
        ("fmi2GetStringStatus", "value* NULL", lambda: L.fmi2GetStringStatus(c, 0, None)),
    ]
    return cases, live


@case("null[arguments]")
def _(ctx):
    c, name = ctx.new(COMPLETE)
    cases, live = _null_arguments(ctx, c)
    for function, what, call in cases:
        trace(f"{function} with {what}")
        try:
            ctx.refused(c, name, function, call)
        except AssertionError as e:
            raise AssertionError(f"{function} with {what}: {e}") from None
    expect(ctx.lib.fmi2FreeFMUstate(c, C.byref(live)), OK, "fmi2FreeFMUstate")
    expect(ctx.lib.fmi2DoStep(c, 0.0, 1e-3, 1), (OK, WARNING), "fmi2DoStep after the refusals")
    ctx.free(c)


@case("null[n=0 is legal]")
def _(ctx):
    """nvr = 0 with NULL arrays, in step complete where every one of these calls is allowed."""
    c, name = ctx.new(COMPLETE)
    L = ctx.lib
    calls = [
        ("fmi2SetDebugLogging", lambda: L.fmi2SetDebugLogging(c, 1, 0, None)),
        ("fmi2GetReal", lambda: L.fmi2GetReal(c, None, 0, None)),
        ("fmi2GetInteger", lambda: L.fmi2GetInteger(c, None, 0, None)),
        ("fmi2GetBoolean", lambda: L.fmi2GetBoolean(c, None, 0, None)),
        ("fmi2GetString", lambda: L.fmi2GetString(c, None, 0, None)),
        ("fmi2SetReal", lambda: L.fmi2SetReal(c, None, 0, None)),
        ("fmi2SetInteger", lambda: L.fmi2SetInteger(c, None, 0, None)),
        ("fmi2SetBoolean", lambda: L.fmi2SetBoolean(c, None, 0, None)),
        ("fmi2SetString", lambda: L.fmi2SetString(c, None, 0, None)),
        ("fmi2SetRealInputDerivatives", lambda: L.fmi2SetRealInputDerivatives(c, None, 0, None, None)),
        ("fmi2GetRealOutputDerivatives", lambda: L.fmi2GetRealOutputDerivatives(c, None, 0, None, None)),
    ]
    for function, call in calls:
        trace(f"{function}(c, NULL, 0, NULL)")
        seen = len(ctx.log)
        got = call()
        errors = [r for r in ctx.messages(name, seen) if r[1] >= ERROR]
        assert got == OK, f"{function}(c, NULL, 0, NULL) returned {got}, expected fmi2OK: {errors}"
    # fmi2FreeFMUstate with *FMUstate == NULL is ignored (FMI 2.0: "the call is ignored").
    st = c_state()
    expect(L.fmi2FreeFMUstate(c, C.byref(st)), OK, "fmi2FreeFMUstate(c, &NULL)")
    expect(L.fmi2DoStep(c, 0.0, 1e-3, 1), (OK, WARNING), "fmi2DoStep")
    ctx.free(c)


@case("null[huge n]")
def _(ctx):
    """n far beyond any array with NULL arrays: refused, not read."""
    c, name = ctx.new(COMPLETE)
    L = ctx.lib
    d = reals(0.0)
    for n in (2**31, 2**62, 2**64 - 1):
        for function, call in [
            ("fmi2GetReal", lambda: L.fmi2GetReal(c, None, n, None)),
            ("fmi2SetReal", lambda: L.fmi2SetReal(c, None, n, None)),
            ("fmi2GetReal", lambda: L.fmi2GetReal(c, vrs(ctx.real_output), n, None)),
            ("fmi2SetInteger", lambda: L.fmi2SetInteger(c, None, n, None)),
            ("fmi2GetBoolean", lambda: L.fmi2GetBoolean(c, None, n, None)),
            ("fmi2SetString", lambda: L.fmi2SetString(c, None, n, None)),
            ("fmi2SetDebugLogging", lambda: L.fmi2SetDebugLogging(c, 1, n, None)),
            ("fmi2SetRealInputDerivatives", lambda: L.fmi2SetRealInputDerivatives(c, None, n, None, d)),
            ("fmi2GetRealOutputDerivatives", lambda: L.fmi2GetRealOutputDerivatives(c, None, n, None, d)),
            ("fmi2SerializeFMUstate", lambda: L.fmi2SerializeFMUstate(c, None, None, n)),
        ]:
            try:
                ctx.refused(c, name, function, call)
            except AssertionError as e:
                raise AssertionError(f"n = {n}: {e}") from None
    ctx.free(c)


# ---- fmi2Instantiate

@case("instantiate[refused]")
def _(ctx):
    global TRIED
    TRIED += 8  # the eight refused fmi2Instantiate calls below (the setups count themselves)
    L = ctx.lib
    no_logger = Callbacks(LOGGER(), ctx._alloc, ctx._free, STEP_FINISHED(), None)
    assert not ctx.instantiate(callbacks=C.byref(no_logger)), "no logger: not NULL"
    assert not ctx.instantiate(callbacks=None), "NULL callbacks: not NULL"
    for label, kwargs in [("wrong GUID", {"guid": "{00000000-0000-0000-0000-000000000000}"}),
                          ("NULL GUID", {"guid": False}),
                          ("empty GUID", {"guid": ""}),
                          ("fmuType = 7", {"kind": 7}),
                          ("empty instance name", {"name": ""})]:
        trace(f"fmi2Instantiate with {label}")
        seen = len(ctx.log)
        c = ctx.instantiate(**kwargs)
        if c:
            L.fmi2FreeInstance(c)
        assert not c, f"fmi2Instantiate with {label}: not NULL"
        new = [r for r in ctx.log[seen:] if r[1] == ERROR and "fmi2Instantiate" in r[3]]
        assert new, f"fmi2Instantiate with {label}: no Error message naming it; {ctx.log[seen:]}"
    # NULL instance name
    seen = len(ctx.log)
    c = L.fmi2Instantiate(None, 1, ctx.md.guid.encode(), b"file:///x", C.byref(ctx.callbacks), 0, 1)
    assert not c, "NULL instance name: not NULL"
    assert [r for r in ctx.log[seen:] if r[1] == ERROR and "fmi2Instantiate" in r[3]], (
        f"NULL instance name: no Error message naming fmi2Instantiate; {ctx.log[seen:]}")
    # and the library still works
    c, _ = ctx.new(COMPLETE)
    ctx.free(c)


# ---- wrong type, unknown value reference, non-finite values, bad steps

@case("values[wrong type, unknown vr]")
def _(ctx):
    c, name = ctx.new(COMPLETE)
    L = ctx.lib
    r, rn = ctx.real_param, ctx.real_param_name
    unknown = ctx.md.unknown_vr()
    checks = [
        ("fmi2GetInteger", rn, lambda: L.fmi2GetInteger(c, vrs(r), 1, ints(0))),
        ("fmi2GetBoolean", rn, lambda: L.fmi2GetBoolean(c, vrs(r), 1, ints(0))),
        ("fmi2SetBoolean", ctx.real_input_name, lambda: L.fmi2SetBoolean(c, vrs(ctx.real_input), 1, ints(1))),
        ("fmi2SetInteger", ctx.real_input_name, lambda: L.fmi2SetInteger(c, vrs(ctx.real_input), 1, ints(1))),
        ("fmi2GetString", None, lambda: L.fmi2GetString(c, vrs(r), 1, (C.c_char_p * 1)())),
        ("fmi2SetString", None, lambda: L.fmi2SetString(c, vrs(ctx.real_input), 1, (C.c_char_p * 1)(b"1"))),
        ("fmi2GetReal", str(unknown), lambda: L.fmi2GetReal(c, vrs(unknown), 1, reals(0))),
        ("fmi2SetReal", str(unknown), lambda: L.fmi2SetReal(c, vrs(unknown), 1, reals(0))),
        ("fmi2GetReal", str(unknown), lambda: L.fmi2GetReal(c, vrs(ctx.real_output, unknown), 2, reals(0, 0))),
        ("fmi2SetReal", str(unknown), lambda: L.fmi2SetReal(c, vrs(ctx.real_input, unknown), 2, reals(0.5, 0))),
        ("fmi2GetInteger", str(unknown), lambda: L.fmi2GetInteger(c, vrs(unknown), 1, ints(0))),
        ("fmi2SetBoolean", str(unknown), lambda: L.fmi2SetBoolean(c, vrs(unknown), 1, ints(0))),
        ("fmi2GetReal", "4294967295", lambda: L.fmi2GetReal(c, vrs(2**32 - 1), 1, reals(0))),
        ("fmi2SetRealInputDerivatives", str(unknown), lambda: L.fmi2SetRealInputDerivatives(c, vrs(unknown), 1, ints(1), reals(0))),
        ("fmi2GetRealOutputDerivatives", str(unknown), lambda: L.fmi2GetRealOutputDerivatives(c, vrs(unknown), 1, ints(1), reals(0))),
        ("fmi2SetRealInputDerivatives", "order", lambda: L.fmi2SetRealInputDerivatives(c, vrs(ctx.real_input), 1, ints(0), reals(0))),
        ("fmi2SetRealInputDerivatives", "order", lambda: L.fmi2SetRealInputDerivatives(c, vrs(ctx.real_input), 1, ints(-1), reals(0))),
        ("fmi2GetRealOutputDerivatives", "order", lambda: L.fmi2GetRealOutputDerivatives(c, vrs(ctx.real_output), 1, ints(99), reals(0))),
        ("fmi2SetReal", ctx.md.first("Real", "output")["name"], lambda: L.fmi2SetReal(c, vrs(ctx.real_output), 1, reals(1.0))),
        ("fmi2GetStatus", "fmi2StatusKind", lambda: L.fmi2GetStatus(c, 99, ints(0))),
        ("fmi2GetRealStatus", "fmi2StatusKind", lambda: L.fmi2GetRealStatus(c, -1, reals(0))),
    ]
    if ctx.bool_var:
        checks += [("fmi2GetReal", ctx.bool_var["name"], lambda: L.fmi2GetReal(c, vrs(ctx.bool_var["vr"]), 1, reals(0))),
                   ("fmi2SetInteger", ctx.bool_var["name"], lambda: L.fmi2SetInteger(c, vrs(ctx.bool_var["vr"]), 1, ints(1)))]
    if ctx.int_var:
        checks += [("fmi2GetBoolean", ctx.int_var["name"], lambda: L.fmi2GetBoolean(c, vrs(ctx.int_var["vr"]), 1, ints(0))),
                   ("fmi2SetReal", ctx.int_var["name"], lambda: L.fmi2SetReal(c, vrs(ctx.int_var["vr"]), 1, reals(1.0)))]
    for function, word, call in checks:
        ctx.refused(c, name, function, call, also=word)
    expect(L.fmi2DoStep(c, 0.0, 1e-3, 1), (OK, WARNING), "fmi2DoStep")
    ctx.free(c)


@case("values[non-finite]")
def _(ctx):
    L = ctx.lib
    bad = (math.nan, math.inf, -math.inf)
    for state in (INST, INIT, COMPLETE):
        c, name = ctx.new(state)
        for x in bad:
            ctx.refused(c, name, "fmi2SetReal", lambda: L.fmi2SetReal(c, vrs(ctx.real_input), 1, reals(x)),
                        also=ctx.real_input_name)
            if state != COMPLETE:  # fixed parameters are only settable before initialization ends
                ctx.refused(c, name, "fmi2SetReal", lambda: L.fmi2SetReal(c, vrs(ctx.real_param), 1, reals(x)),
                            also=ctx.real_param_name)
            ctx.refused(c, name, "fmi2SetRealInputDerivatives",
                        lambda: L.fmi2SetRealInputDerivatives(c, vrs(ctx.real_input), 1, ints(1), reals(x)),
                        also=ctx.real_input_name)
            if state == INST:
                for args in [(0, 0.0, x, 0, 0.0), (0, 0.0, 0.0, 1, x)]:
                    ctx.refused(c, name, "fmi2SetupExperiment", lambda: L.fmi2SetupExperiment(c, *args))
        ctx.free(c)
    # a stop time before the start time
    c, name = ctx.new(INST)
    ctx.refused(c, name, "fmi2SetupExperiment", lambda: L.fmi2SetupExperiment(c, 0, 0.0, 1.0, 1, 0.5))
    ctx.free(c)


STEP_SIZES = {"0": 0.0, "-0": -0.0, "-1e-3": -1e-3, "nan": math.nan, "inf": math.inf, "-inf": -math.inf,
              "1e300": 1e300, "max": 1.7976931348623157e308}


def _step_case(label, h):
    def run(ctx):
        c, name = ctx.new(COMPLETE)
        L = ctx.lib
        ctx.refused(c, name, "fmi2DoStep", lambda: L.fmi2DoStep(c, 0.0, h, 1))
        expect(L.fmi2DoStep(c, 0.0, 1e-3, 1), (OK, WARNING), "fmi2DoStep after the refusal")
        ctx.free(c)
    return run


for _label, _h in STEP_SIZES.items():
    case(f"step[h={_label}]", isolate=True)(_step_case(_label, _h))


@case("step[communication point]")
def _(ctx):
    c, name = ctx.new(COMPLETE)
    L = ctx.lib
    expect(L.fmi2DoStep(c, 0.0, 1e-3, 1), (OK, WARNING), "fmi2DoStep")
    for t in (0.0, 2e-3, 5e-4, 1.0, -1e-3, math.nan, math.inf, -math.inf):
        ctx.refused(c, name, "fmi2DoStep", lambda: L.fmi2DoStep(c, t, 1e-3, 1))
    expect(L.fmi2DoStep(c, 1e-3, 1e-3, 1), (OK, WARNING), "fmi2DoStep continuing at 1e-3")
    # past a defined stop time
    c2, name2 = ctx.new(INST)
    expect(L.fmi2SetupExperiment(c2, 0, 0.0, 0.0, 1, 1e-2), OK, "fmi2SetupExperiment")
    expect(L.fmi2EnterInitializationMode(c2), OK, "fmi2EnterInitializationMode")
    expect(L.fmi2ExitInitializationMode(c2), (OK, WARNING), "fmi2ExitInitializationMode")
    ctx.refused(c2, name2, "fmi2DoStep", lambda: L.fmi2DoStep(c2, 0.0, 1.0, 1))
    expect(L.fmi2DoStep(c2, 0.0, 1e-2, 1), (OK, WARNING), "fmi2DoStep up to the stop time")
    ctx.free(c)
    ctx.free(c2)


# ---- logging categories, FMU state pointers of the wrong kind

@case("misc[unknown log category]")
def _(ctx):
    c, name = ctx.new(COMPLETE)
    L = ctx.lib
    for on in (0, 1):
        for cats in ([b"logNoSuchCategory"], [b"logStatusError", b"nonsense"], [b""]):
            ctx.refused(c, name, "fmi2SetDebugLogging",
                        lambda: L.fmi2SetDebugLogging(c, on, len(cats), (C.c_char_p * len(cats))(*cats)))
    expect(L.fmi2SetDebugLogging(c, 1, 1, (C.c_char_p * 1)(b"logAll")), OK, "fmi2SetDebugLogging(logAll)")
    # switching off only logFmiCalls keeps the error messages
    expect(L.fmi2SetDebugLogging(c, 0, 1, (C.c_char_p * 1)(b"logFmiCalls")), OK,
           "fmi2SetDebugLogging(off, logFmiCalls)")
    ctx.refused(c, name, "fmi2DoStep", lambda: L.fmi2DoStep(c, 0.0, -1.0, 1))
    # every category off (the master's explicit choice): still refused, now without a message
    expect(L.fmi2SetDebugLogging(c, 0, 0, None), OK, "fmi2SetDebugLogging(off, all)")
    expect(L.fmi2DoStep(c, 0.0, -1.0, 1), ERROR, "fmi2DoStep(h = -1) with every category off")
    ctx.free(c)
    # errors are logged without debug logging (fmi2Instantiate loggingOn = fmi2False)
    name = f"{ctx.md.identifier}_quiet"
    c = ctx.instantiate(name, logging_on=0)
    assert c
    ctx.refused(c, name, "fmi2DoStep", lambda: L.fmi2DoStep(c, 0.0, 1e-3, 1), also="not allowed")
    ctx.refused(c, name, "fmi2SetReal",
                lambda: L.fmi2SetReal(c, vrs(ctx.real_input), 1, reals(math.nan)), also=ctx.real_input_name)
    ctx.free(c)


@case("misc[foreign FMU state pointers]")
def _(ctx):
    """An instance, a freed state, or garbage passed as an FMUstate: refused."""
    c, name = ctx.new(COMPLETE)
    L = ctx.lib
    other, _ = ctx.new(COMPLETE)
    garbage = C.create_string_buffer(b"\x01" * 64)
    size = C.c_size_t()
    for label, ptr in [("an instance", other), ("zeroed memory", C.addressof(C.create_string_buffer(64))),
                       ("garbage", C.addressof(garbage))]:
        ctx.refused(c, name, "fmi2SetFMUstate", lambda: L.fmi2SetFMUstate(c, ptr))
        ctx.refused(c, name, "fmi2SerializedFMUstateSize",
                    lambda: L.fmi2SerializedFMUstateSize(c, ptr, C.byref(size)))
        slot = c_state(ptr)
        ctx.refused(c, name, "fmi2FreeFMUstate", lambda: L.fmi2FreeFMUstate(c, C.byref(slot)))
    # bytes that are not a serialized state
    ctx.refused(c, name, "fmi2DeSerializeFMUstate",
                lambda: L.fmi2DeSerializeFMUstate(c, garbage, 64, C.byref(c_state())))
    ctx.refused(c, name, "fmi2DeSerializeFMUstate",
                lambda: L.fmi2DeSerializeFMUstate(c, garbage, 0, C.byref(c_state())))
    # a buffer too small for the serialized state
    st = c_state()
    expect(L.fmi2GetFMUstate(c, C.byref(st)), OK, "fmi2GetFMUstate")
    ctx.refused(c, name, "fmi2SerializeFMUstate", lambda: L.fmi2SerializeFMUstate(c, st, garbage, 8))
    expect(L.fmi2FreeFMUstate(c, C.byref(st)), OK, "fmi2FreeFMUstate")
    ctx.free(other)
    ctx.free(c)


# ---- frees


@case("free[NULL]")
def _(ctx):
    ctx.lib.fmi2FreeInstance(None)
    c, _ = ctx.new(COMPLETE)
    ctx.free(c)


@case("free[double free of an instance, best-effort]", isolate=True)
def _(ctx):
    """BEST-EFFORT: reads freed memory. The runtime clears its magic tag before freeing, so a second
    fmi2FreeInstance of a just-freed pointer is ignored while the allocator keeps that memory
    mapped (glibc malloc does for blocks below its mmap threshold; the block is not reused here
    because nothing is allocated in between)."""
    c, _ = ctx.new(COMPLETE)
    ctx.lib.fmi2FreeInstance(c)
    ctx.lib.fmi2FreeInstance(c)
    c2, _ = ctx.new(COMPLETE)  # the library and the allocator still work
    ctx.free(c2)


@case("free[double free of an FMU state, best-effort]", isolate=True)
def _(ctx):
    """BEST-EFFORT as above: a copy of a freed FMUstate pointer is refused with a message."""
    c, name = ctx.new(COMPLETE)
    L = ctx.lib
    st = c_state()
    expect(L.fmi2GetFMUstate(c, C.byref(st)), OK, "fmi2GetFMUstate")
    copy = c_state(st.value)
    expect(L.fmi2FreeFMUstate(c, C.byref(st)), OK, "fmi2FreeFMUstate")
    assert not st.value, "fmi2FreeFMUstate did not set *FMUstate to NULL"
    expect(L.fmi2FreeFMUstate(c, C.byref(st)), OK, "fmi2FreeFMUstate(&NULL) after the free")
    seen = len(ctx.log)
    expect(L.fmi2FreeFMUstate(c, C.byref(copy)), ERROR, "fmi2FreeFMUstate of the freed pointer")
    ctx.expect_logged(name, "fmi2FreeFMUstate", seen)
    seen = len(ctx.log)
    expect(L.fmi2SetFMUstate(c, copy), ERROR, "fmi2SetFMUstate of the freed pointer")
    ctx.expect_logged(name, "fmi2SetFMUstate", seen)
    expect(L.fmi2DoStep(c, 0.0, 1e-3, 1), (OK, WARNING), "fmi2DoStep")
    ctx.free(c)


# ---- model exchange: NULL arguments, lengths, non-finite states and times, FMU states

def me_vectors(ctx, c):
    """The bytes of (continuous states, derivatives, event indicators) of a model-exchange
    instance, for "changes nothing" beside the serialized state."""
    L, nx, ni = ctx.lib, ctx.md.nx, ctx.md.ni
    x, dx, z = reals(*[0.0] * nx), reals(*[0.0] * nx), reals(*[0.0] * max(1, ni))
    assert L.fmi2GetContinuousStates(c, x, nx) == OK, "fmi2GetContinuousStates failed"
    assert L.fmi2GetDerivatives(c, dx, nx) == OK, "fmi2GetDerivatives failed"
    assert L.fmi2GetEventIndicators(c, z, ni) == OK, "fmi2GetEventIndicators failed"
    return bytes(x), bytes(dx), bytes(z)[:8 * ni]


def me_refused(ctx, c, name, function, call, also=None):
    """ctx.refused, and the states, derivatives and event indicators are the same bytes after."""
    before = me_vectors(ctx, c)
    ctx.refused(c, name, function, call, also=also)
    assert me_vectors(ctx, c) == before, f"{function}: the refused call changed x, dx or z"


def serialized(ctx, c, st):
    L = ctx.lib
    size = C.c_size_t()
    expect(L.fmi2SerializedFMUstateSize(c, st, C.byref(size)), OK, "fmi2SerializedFMUstateSize")
    buf = C.create_string_buffer(size.value)
    expect(L.fmi2SerializeFMUstate(c, st, buf, size.value), OK, "fmi2SerializeFMUstate")
    return buf.raw


def taken(ctx, c):
    """(live FMU state, its serialized bytes)."""
    st = c_state()
    expect(ctx.lib.fmi2GetFMUstate(c, C.byref(st)), OK, "fmi2GetFMUstate")
    return st, serialized(ctx, c, st)


@case("null[model exchange arguments]")
def _(ctx):
    """NULL arrays with n > 0 (and impossibly large n), NULL eventInfo and Boolean pointers."""
    L, nx, ni = ctx.lib, ctx.md.nx, ctx.md.ni
    c, name = ctx.new(CONT, kind=ME)
    b = c_bool()
    checks = [("fmi2SetContinuousStates", lambda n: L.fmi2SetContinuousStates(c, None, n)),
              ("fmi2GetDerivatives", lambda n: L.fmi2GetDerivatives(c, None, n)),
              ("fmi2GetContinuousStates", lambda n: L.fmi2GetContinuousStates(c, None, n)),
              ("fmi2GetNominalsOfContinuousStates", lambda n: L.fmi2GetNominalsOfContinuousStates(c, None, n)),
              ("fmi2GetEventIndicators", lambda n: L.fmi2GetEventIndicators(c, None, n))]
    for function, call in checks:
        for n in ((ni,) if function == "fmi2GetEventIndicators" else (nx,)) + (2**31, 2**64 - 1):
            if n == 0:
                continue  # NULL with n = 0 is legal (below)
            trace(f"{function}(c, NULL, {n})")
            me_refused(ctx, c, name, function, lambda: call(n))
    for label, args in [("enterEventMode NULL", (None, C.byref(b))), ("terminateSimulation NULL", (C.byref(b), None)),
                        ("both NULL", (None, None))]:
        trace(f"fmi2CompletedIntegratorStep with {label}")
        me_refused(ctx, c, name, "fmi2CompletedIntegratorStep", lambda: L.fmi2CompletedIntegratorStep(c, 1, *args))
    if ni == 0:  # a model without event indicators: NULL with n = 0 is what a master passes
        expect(L.fmi2GetEventIndicators(c, None, 0), OK, "fmi2GetEventIndicators(c, NULL, 0)")
    expect(L.fmi2EnterEventMode(c), OK, "fmi2EnterEventMode")
    me_refused(ctx, c, name, "fmi2NewDiscreteStates", lambda: L.fmi2NewDiscreteStates(c, None))
    expect(L.fmi2NewDiscreteStates(c, C.byref(EventInfo())), OK, "fmi2NewDiscreteStates")
    ctx.free(c)


@case("me_values[nx, ni other than the model's]")
def _(ctx):
    L, nx, ni = ctx.lib, ctx.md.nx, ctx.md.ni
    c, name = ctx.new(CONT, kind=ME)
    room = reals(*[0.25] * (4 * nx + 8))  # any length below fits: only the count is wrong
    for n in sorted({0, nx - 1, nx + 1, 2 * nx} - {nx, -1}):
        for function in ("fmi2SetContinuousStates", "fmi2GetDerivatives", "fmi2GetContinuousStates",
                         "fmi2GetNominalsOfContinuousStates"):
            f = getattr(L, function)
            me_refused(ctx, c, name, function, lambda: f(c, room, n), also="nx")
    for n in sorted({0, ni - 1, ni + 1, ni + 5} - {ni, -1}):
        me_refused(ctx, c, name, "fmi2GetEventIndicators", lambda: L.fmi2GetEventIndicators(c, room, n), also="ni")
    ctx.integrator_step(c, 1e-3)
    ctx.free(c)


@case("me_values[non-finite states]")
def _(ctx):
    L, nx = ctx.lib, ctx.md.nx
    c, name = ctx.new(CONT, kind=ME)
    x = reals(*[0.0] * nx)
    expect(L.fmi2GetContinuousStates(c, x, nx), OK, "fmi2GetContinuousStates")
    for i in range(nx):
        for bad in (math.nan, math.inf, -math.inf):
            y = reals(*x)
            y[i] = bad
            me_refused(ctx, c, name, "fmi2SetContinuousStates", lambda: L.fmi2SetContinuousStates(c, y, nx),
                       also="not finite")
    ctx.integrator_step(c, 1e-3)
    ctx.free(c)


@case("me_time[non-finite, backwards]")
def _(ctx):
    """fmi2SetTime: finite, and not before the last accepted time (the end of initialization, an
    event, a completed integrator step); a solver may go back within its step."""
    L = ctx.lib
    c, name = ctx.new(EVENT, kind=ME)
    for t in (math.nan, math.inf, -math.inf):
        me_refused(ctx, c, name, "fmi2SetTime", lambda: L.fmi2SetTime(c, t), also="not finite")
    me_refused(ctx, c, name, "fmi2SetTime", lambda: L.fmi2SetTime(c, -1e-3), also="before")
    expect(L.fmi2EnterContinuousTimeMode(c), OK, "fmi2EnterContinuousTimeMode")
    for t in (1e-2, 5e-3, 0.0):  # a rejected step and its retries, back to the accepted time
        expect(L.fmi2SetTime(c, t), OK, f"fmi2SetTime({t})")
    for t in (-1e-6, -1.0, math.nan):
        me_refused(ctx, c, name, "fmi2SetTime", lambda: L.fmi2SetTime(c, t))
    ctx.integrator_step(c, 5e-3)  # accepted: 5e-3
    me_refused(ctx, c, name, "fmi2SetTime", lambda: L.fmi2SetTime(c, 4e-3), also="before")
    expect(L.fmi2SetTime(c, 6e-3), OK, "fmi2SetTime(6e-3)")
    expect(L.fmi2SetTime(c, 5e-3), OK, "fmi2SetTime(5e-3), back to the accepted time")
    expect(L.fmi2SetTime(c, 6e-3), OK, "fmi2SetTime(6e-3)")
    expect(L.fmi2EnterEventMode(c), OK, "fmi2EnterEventMode")  # accepted: 6e-3
    me_refused(ctx, c, name, "fmi2SetTime", lambda: L.fmi2SetTime(c, 5.5e-3), also="before")
    info = EventInfo(7, 7, 7, 7, 7, -1.0)
    expect(L.fmi2NewDiscreteStates(c, C.byref(info)), OK, "fmi2NewDiscreteStates")
    flags = [info.newDiscreteStatesNeeded, info.terminateSimulation, info.nominalsOfContinuousStatesChanged,
             info.valuesOfContinuousStatesChanged, info.nextEventTimeDefined]
    # The plant and the controller have no time events; the encoder's next sample is one.
    timed = int(ctx.md.identifier == "EncoderSensor")
    assert flags == [0] * 4 + [timed], f"fmi2NewDiscreteStates: {flags}; time events expected: {timed}"
    if timed:
        assert info.nextEventTime == 7e-3, info.nextEventTime  # the sample after 6e-3 (period 1e-3)
    expect(L.fmi2EnterContinuousTimeMode(c), OK, "fmi2EnterContinuousTimeMode")
    me_refused(ctx, c, name, "fmi2SetTime", lambda: L.fmi2SetTime(c, 5.9e-3), also="before")
    ctx.integrator_step(c, 7e-3, t0=6e-3)
    ctx.free(c)
    # the floor after initialization is the start time
    c, name = ctx.new(INST, kind=ME)
    expect(L.fmi2SetupExperiment(c, 0, 0.0, 1.0, 0, 0.0), OK, "fmi2SetupExperiment(start 1)")
    expect(L.fmi2EnterInitializationMode(c), OK, "fmi2EnterInitializationMode")
    expect(L.fmi2ExitInitializationMode(c), (OK, WARNING), "fmi2ExitInitializationMode")
    me_refused(ctx, c, name, "fmi2SetTime", lambda: L.fmi2SetTime(c, 0.5), also="before")
    expect(L.fmi2SetTime(c, 1.0), OK, "fmi2SetTime(1.0)")
    ctx.free(c)


@case("me_fmu_state[round trip]")
def _(ctx):
    """An FMU state taken in continuous-time mode: restored (live and through its bytes), the
    instance has the same x, dx, z, mode and accepted time; the bytes re-serialize identically."""
    L, nx = ctx.lib, ctx.md.nx
    c, name = ctx.new(CONT, kind=ME)
    ctx.integrator_step(c, 1e-3)
    want = me_vectors(ctx, c)
    ctx.fingerprint(c)  # outputs refreshed first, as every fingerprint below does
    st, blob = taken(ctx, c)
    ctx.integrator_step(c, 2e-3, t0=1e-3)
    expect(L.fmi2SetContinuousStates(c, reals(*[0.3] * nx), nx), OK, "fmi2SetContinuousStates")
    expect(L.fmi2EnterEventMode(c), OK, "fmi2EnterEventMode")
    expect(L.fmi2SetFMUstate(c, st), OK, "fmi2SetFMUstate")
    assert me_vectors(ctx, c) == want, "fmi2SetFMUstate: x, dx or z differ from the snapshot's"
    assert ctx.fingerprint(c) == blob, "fmi2SetFMUstate: the instance serializes differently from the snapshot"
    # continuous-time mode and the accepted time 1e-3 came back
    me_refused(ctx, c, name, "fmi2SetTime", lambda: L.fmi2SetTime(c, 0.5e-3), also="before")
    me_refused(ctx, c, name, "fmi2NewDiscreteStates", lambda: L.fmi2NewDiscreteStates(c, C.byref(EventInfo())),
               also="not allowed")
    ctx.integrator_step(c, 3e-3, t0=1e-3)
    st2 = c_state()
    expect(L.fmi2DeSerializeFMUstate(c, C.create_string_buffer(blob, len(blob)), len(blob), C.byref(st2)), OK,
           "fmi2DeSerializeFMUstate")
    assert serialized(ctx, c, st2) == blob, "a deserialized state serializes to other bytes"
    expect(L.fmi2SetFMUstate(c, st2), OK, "fmi2SetFMUstate of the deserialized state")
    assert me_vectors(ctx, c) == want, "the deserialized state restores other x, dx or z"
    # an event-mode state comes back in event mode
    expect(L.fmi2EnterEventMode(c), OK, "fmi2EnterEventMode")
    ev, _ = taken(ctx, c)
    expect(L.fmi2EnterContinuousTimeMode(c), OK, "fmi2EnterContinuousTimeMode")
    expect(L.fmi2SetFMUstate(c, ev), OK, "fmi2SetFMUstate (event mode)")
    expect(L.fmi2NewDiscreteStates(c, C.byref(EventInfo())), OK, "fmi2NewDiscreteStates after the restore")
    for s_ in (st, st2, ev):
        expect(L.fmi2FreeFMUstate(c, C.byref(s_)), OK, "fmi2FreeFMUstate")
    ctx.free(c)


@case("me_fmu_state[other interface]")
def _(ctx):
    """A state taken in event or continuous-time mode is refused by a co-simulation instance, one
    taken in step complete by a model-exchange instance: live (fmi2SetFMUstate) and serialized."""
    L = ctx.lib
    me, me_name = ctx.new(EVENT, kind=ME)
    cs, cs_name = ctx.new(COMPLETE)
    expect(L.fmi2DoStep(cs, 0.0, 1e-3, 1), (OK, WARNING), "fmi2DoStep")
    me_event, me_event_blob = taken(ctx, me)
    expect(L.fmi2EnterContinuousTimeMode(me), OK, "fmi2EnterContinuousTimeMode")
    ctx.integrator_step(me, 1e-3)
    me_cont, me_cont_blob = taken(ctx, me)
    cs_st, cs_blob = taken(ctx, cs)

    def deser(c, blob):
        out = c_state()
        got = L.fmi2DeSerializeFMUstate(c, C.create_string_buffer(blob, len(blob)), len(blob), C.byref(out))
        if out.value:
            L.fmi2FreeFMUstate(c, C.byref(out))
        return got

    for st, blob in ((me_event, me_event_blob), (me_cont, me_cont_blob)):
        ctx.refused(cs, cs_name, "fmi2SetFMUstate", lambda: L.fmi2SetFMUstate(cs, st), also="model exchange")
        ctx.refused(cs, cs_name, "fmi2DeSerializeFMUstate", lambda: deser(cs, blob), also="model exchange")
    me_refused(ctx, me, me_name, "fmi2SetFMUstate", lambda: L.fmi2SetFMUstate(me, cs_st), also="co-simulation")
    me_refused(ctx, me, me_name, "fmi2DeSerializeFMUstate", lambda: deser(me, cs_blob), also="co-simulation")
    # each still takes its own
    expect(L.fmi2SetFMUstate(cs, cs_st), OK, "fmi2SetFMUstate (own)")
    expect(L.fmi2SetFMUstate(me, me_event), OK, "fmi2SetFMUstate (own)")
    for c, s_ in ((me, me_event), (me, me_cont), (cs, cs_st)):
        expect(L.fmi2FreeFMUstate(c, C.byref(s_)), OK, "fmi2FreeFMUstate")
    ctx.free(me)
    ctx.free(cs)


@case("instantiate[model exchange]")
def _(ctx):
    """fmuType = fmi2ModelExchange gives an instance; fmi2DoStep is refused by it."""
    c, name = ctx.new(EVENT, kind=ME)
    ctx.refused(c, name, "fmi2DoStep", lambda: ctx.lib.fmi2DoStep(c, 0.0, 1e-3, 1), also="model exchange")
    ctx.free(c)


@case("other_standard[fmi3 functions]")
def _(ctx):
    """An instance made by fmi2Instantiate given to every fmi3* function that takes an instance (the
    library exports both standards): each refuses it and says why, the instance is left as it was."""
    import hostile_fmi3
    functions = sorted(set(hostile_fmi3.SIGNATURES3) - set(hostile_fmi3.NO_INSTANCE3))
    for function in functions:
        res, args = hostile_fmi3.SIGNATURES3[function]
        f = getattr(ctx.lib.dll, function)
        f.restype, f.argtypes = res, args
        setattr(ctx.lib, function, f)
    for kind, state in ((CS, COMPLETE), (ME, EVENT)):
        c, name = ctx.new(state, kind=kind)
        refuses_the_other_standard(ctx, c, name, functions, "fmi2Instantiate")
        ctx.free(c)


# --------------------------------------------------------------------------------------------

def registry(unzip_dir):
    """(the Ctx class, the cases) for the unzipped archive: FMI 2.0 or FMI 3.0 (hostile_fmi3.py)."""
    if Model(unzip_dir).fmi == 3:
        import hostile_fmi3
        return hostile_fmi3.Ctx3, hostile_fmi3.CASES3
    return Ctx, CASES


def main(argv):
    unzip_dir, names = argv[1], argv[2:]
    context, cases = registry(unzip_dir)
    ctx = context(unzip_dir)
    for name in names:
        print(f"START {name}", file=sys.stderr, flush=True)
        global TRIED
        TRIED = 0
        f, _ = cases[name]
        try:
            f(ctx)
            result = {"case": name, "ok": True, "detail": ""}
        except AssertionError as e:
            result = {"case": name, "ok": False, "detail": str(e)}
        except Exception as e:  # a bug of the test itself: report it as a failure
            result = {"case": name, "ok": False, "detail": f"{type(e).__name__}: {e}"}
        result["calls"] = TRIED
        print(json.dumps(result), flush=True)


if __name__ == "__main__":
    # run as the imported module, whose globals (TRIED) hostile_fmi3.py shares
    import hostile_driver
    hostile_driver.main(sys.argv)
