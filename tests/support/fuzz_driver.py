"""Child-process interpreter of tests/fmus/test_fuzz.py: runs random sequences of FMI 2.0 calls on one
FMU's shared library (through the ctypes signatures and loader of the hostile suite, tests/support/hostile/) and
checks every call against the contract of README.md, "How the FMUs behave towards a master".

    python fuzz_driver.py UNZIP_DIR < sequences.jsonl

reads one JSON sequence (a list of operations, see OPS) per line on stdin, and answers on stdout:
"C <k>" before call k of the sequence (so that the parent can time out a hanging call and name
it), then "R <json>" with {"ok", "detail", "calls", "statuses"} when the sequence is done. At the
end of stdin it prints "SUMMARY sequences=... calls=... statuses={...}". A crash (a signal) kills
the child: the parent then knows the sequence and the call that was running.

The oracle, per call: the status is one of 0..4, never fmi2Fatal (the runtime only goes fatal on
an internal panic); a call on a NULL instance returns fmi2Error; a call that returns fmi2Error
leaves the serialized FMU state byte-identical (compared before and after, when the instance lets
itself be serialized), except for the documented transition of a failing fmi2DoStep into the
error state, where the getters then still work; fmi2Instantiate returns NULL exactly for the
arguments README.md says it refuses. Model exchange (a sequence that instantiates with fmuType 0):
a function of the other interface returns fmi2Error; fmi2SetTime never accepts a non-finite time
or one before the last accepted time (the end of initialization, an event, a completed integrator
step), fmi2SetContinuousStates never a non-finite state or a count other than the model's.

To replay one sequence printed by a failing test:

    echo '<sequence json>' | python tests/support/fuzz_driver.py UNZIP_DIR
"""

import ctypes as C
import json
import math
import struct
import sys

from hostile.common import AUTO, CS, DISCARD, ERROR, FATAL, ME, OK, WARNING, reals
from hostile.driver import registry
from hostile.fmi2 import CS_FUNCTIONS, ME_FUNCTIONS, Callbacks, Ctx2, EventInfo, c_bool, c_state, c_vr, vrs
from hostile.fmi3 import Ctx3

TIME_TOLERANCE = 1e-9  # relative, as the runtime's (README: fmi2SetTime may not go before the accepted time)

STATUS_NAMES = {OK: "OK", WARNING: "Warning", DISCARD: "Discard", ERROR: "Error", FATAL: "Fatal"}
CATEGORIES = [b"logAll", b"logFmiCalls", b"logStatusError", b"logStatusWarning",
              b"logStatusDiscard", b"logStatusFatal", b"logStatusPending", b"logNoSuchCategory", b""]


class Violation(AssertionError):
    pass


class Fmi3Calls:
    """The FMI 2.0 functions the Runner calls, each made of the FMI 3.0 function that does the same
    (for an FMI 3.0 archive): the sequences, the builders and the oracle stay those of FMI 2.0.

    fmi2SetupExperiment keeps the experiment for fmi3EnterInitializationMode (FMI 3.0 passes it
    there; a NULL instance is refused); fmi2DoStep is fmi3DoStep, whose outputs an accepted step
    must give as no event, no termination, no early return and lastSuccessfulTime = t + h; the
    Booleans are converted between fmi2Boolean (int) and fmi3Boolean (bool); fmi2NewDiscreteStates
    is fmi3UpdateDiscreteStates with the fields of the eventInfo. What FMI 3.0 does not have is
    called as a function these FMUs refuse in every state: fmi2CancelStep as fmi3EnterStepMode, the
    fmi2Get*Status functions as fmi3GetFloat32 ... and fmi2SetRealInputDerivatives as fmi3SetClock."""

    def __init__(self, ctx):
        self.ctx, self.L = ctx, ctx.lib
        self.experiments = {}  # instance -> (start, stopDefined, stop)
        L = self.L
        # the functions whose arguments are the same in both standards (the hostile wrappers' NAMES)
        same = {Ctx2.NAMES[op]: fmi3 for op, fmi3 in Ctx3.NAMES.items()
                if op in Ctx2.NAMES and not hasattr(Fmi3Calls, Ctx2.NAMES[op])}
        same["fmi2CancelStep"] = "fmi3EnterStepMode"
        for fmi2, fmi3 in same.items():
            setattr(self, fmi2, getattr(L, fmi3))
        for k, t in enumerate(("", "Real", "Integer", "Boolean", "String")):
            unsupported = getattr(L, ("fmi3GetFloat32", "fmi3GetInt8", "fmi3GetUInt8", "fmi3GetInt16",
                                      "fmi3GetUInt16")[k])
            setattr(self, f"fmi2Get{t}Status", lambda c, kind, out, f=unsupported: f(c, None, 0, None, 0))
        for t, t3 in (("Real", "Float64"), ("Integer", "Int32"), ("String", "String")):
            for io in ("Get", "Set"):
                f = getattr(L, f"fmi3{io}{t3}")
                setattr(self, f"fmi2{io}{t}", lambda c, vr, n, values, f=f: f(c, vr, n, values, n))

    def fmi2FreeInstance(self, c):
        self.experiments.pop(c, None)
        self.L.fmi3FreeInstance(c)

    def fmi2SetDebugLogging(self, c, on, n, categories):
        return self.L.fmi3SetDebugLogging(c, on != 0, n, categories)

    def fmi2SetupExperiment(self, c, tol_defined, tol, start, stop_defined, stop):
        if not c:
            return ERROR
        self.experiments[c] = (start, stop_defined != 0, stop)
        return OK

    def experiment(self, c):
        return self.experiments.get(c, (0.0, False, 0.0))

    def fmi2EnterInitializationMode(self, c):
        start, stop_defined, stop = self.experiment(c)
        return self.L.fmi3EnterInitializationMode(c, 0, 0.0, start, stop_defined, stop)

    def fmi2Reset(self, c):
        got = self.L.fmi3Reset(c)
        if got == OK:
            self.experiments.pop(c, None)
        return got

    def fmi2GetBoolean(self, c, vr, n, values):
        out = None if values is None else (C.c_bool * len(values))()
        got = self.L.fmi3GetBoolean(c, vr, n, out, n)
        if got in (OK, WARNING) and out is not None:
            for k in range(min(n, len(values))):
                values[k] = int(out[k])
        return got

    def fmi2SetBoolean(self, c, vr, n, values):
        arr = None if values is None else (C.c_bool * len(values))(*[v != 0 for v in values])
        return self.L.fmi3SetBoolean(c, vr, n, arr, n)

    def fmi2DoStep(self, c, t, h, no_set_prior):
        flags, last = [C.c_bool(True) for _ in range(3)], C.c_double(math.nan)
        got = self.L.fmi3DoStep(c, t, h, no_set_prior != 0, *map(C.byref, flags), C.byref(last))
        if got in (OK, WARNING) and ([f.value for f in flags] != [False] * 3 or last.value != t + h):
            raise Violation(f"fmi3DoStep({t}, {h}) returned {got} with eventHandlingNeeded, terminateSimulation, "
                            f"earlyReturn {[f.value for f in flags]}, lastSuccessfulTime {last.value}")
        return got

    def fmi2SetRealInputDerivatives(self, c, vr, n, order, values):
        return self.L.fmi3SetClock(c, vr, n, None)

    def fmi2GetRealOutputDerivatives(self, c, vr, n, order, values):
        return self.L.fmi3GetOutputDerivatives(c, vr, n, order, values, n)

    def fmi2GetDirectionalDerivative(self, c, vu, nu, vz, nz, seed, out):
        return self.L.fmi3GetDirectionalDerivative(c, vu, nu, vz, nz, seed, nz, out, nu)

    def fmi2NewDiscreteStates(self, c, info):
        if info is None:
            return self.L.fmi3UpdateDiscreteStates(c, None, None, None, None, None, None)
        flags, t = [C.c_bool() for _ in range(5)], C.c_double()
        got = self.L.fmi3UpdateDiscreteStates(c, *map(C.byref, flags), C.byref(t))
        e = info._obj
        (e.newDiscreteStatesNeeded, e.terminateSimulation, e.nominalsOfContinuousStatesChanged,
         e.valuesOfContinuousStatesChanged, e.nextEventTimeDefined) = [int(f.value) for f in flags]
        e.nextEventTime = t.value
        return got

    def fmi2CompletedIntegratorStep(self, c, no_set_prior, enter, stop):
        b = [None if p is None else C.c_bool() for p in (enter, stop)]
        got = self.L.fmi3CompletedIntegratorStep(c, no_set_prior != 0, *[None if x is None else C.byref(x) for x in b])
        for p, x in zip((enter, stop), b):
            if p is not None:
                p._obj.value = int(x.value)
        return got


class Runner:
    """Interprets sequences for one FMU; one Runner lives as long as its child process."""

    def __init__(self, unzip_dir):
        self.ctx = registry(unzip_dir)[0](unzip_dir)
        # an FMI 3.0 archive: the same sequences and oracle through the FMI 3.0 functions
        self.fmi3 = self.ctx.md.fmi == 3
        self.L = Fmi3Calls(self.ctx) if self.fmi3 else self.ctx.lib
        md = self.ctx.md
        self.all_vars = md.vars
        self.by_type = {t: [v["vr"] for v in md.vars if v["type"] == t]
                        for t in ("Real", "Integer", "Boolean", "String")}
        self.max_vr = max(v["vr"] for v in md.vars)
        self.garbage = C.create_string_buffer(b"\x01" * 64)  # kept alive: a "foreign" FMU state
        self.zeroed = C.create_string_buffer(64)
        self.sequences = 0
        self.calls = 0
        self.statuses = {}
        self.discards = []
        self.error_transitions = 0  # failing fmi2DoStep into the error state
        self.compared = 0  # refused calls whose serialized state was compared

    # ---- argument decoding

    def vr(self, code, ty):
        kind, n = code
        if kind == "t":  # a valid vr of the function's type (or of any type if none)
            pool = self.by_type.get(ty) or [v["vr"] for v in self.all_vars]
            return pool[n % len(pool)]
        if kind == "v":  # any valid vr
            return self.all_vars[n % len(self.all_vars)]["vr"]
        if kind == "in":  # the first Real input
            return self.ctx.real_input
        if kind == "u":  # just out of range
            return self.max_vr + 1 + n
        return n  # "r": raw, any unsigned int

    def vr_array(self, codes, ty):
        if codes is None:
            return None
        return vrs(*[self.vr(c, ty) for c in codes]) if codes else (c_vr * 1)()

    @staticmethod
    def real(x):
        return {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}.get(x, x) if isinstance(x, str) else x

    def count(self, args, n_override):
        return len(args) if n_override is None else n_override

    # ---- the oracle

    def fingerprint(self, c):
        """The serialized FMU state (after a read refreshing lazily computed outputs, as
        hostile.common.Ctx.fingerprint does), or None where the instance refuses to serialize."""
        if not c:
            return None
        L = self.L
        L.fmi2GetReal(c, vrs(self.ctx.real_output), 1, reals(0.0))
        s = c_state()
        if L.fmi2GetFMUstate(c, C.byref(s)) != OK:
            return None
        try:
            size = C.c_size_t()
            if L.fmi2SerializedFMUstateSize(c, s, C.byref(size)) != OK:
                return None
            buf = C.create_string_buffer(size.value)
            if L.fmi2SerializeFMUstate(c, s, buf, size.value) != OK:
                return None
            return buf.raw
        finally:
            L.fmi2FreeFMUstate(c, C.byref(s))

    def record(self, status):
        self.calls += 1
        key = "void/pointer" if status is None else STATUS_NAMES.get(status, str(status))
        self.statuses[key] = self.statuses.get(key, 0) + 1

    # ---- one sequence

    def run(self, ops):
        self.sequences += 1
        self.c = None
        self.states = []  # live FMU state handles (c_state) of the current instance
        self.blobs = []   # serialized states (bytes, their time), valid across instances of this FMU
        self.state_time = {}  # FMU state address -> the time it was taken at
        self.t = 0.0      # the communication point a well-behaved master would use next (ME: the time)
        self.kind = CS
        self.start = 0.0  # the instance's start time (None: unknown after an FMU state was set)
        self.accepted = 0.0  # ME: the last accepted time (None: unknown after an FMU state was set)
        self.ctx.log.clear()
        statuses = {}
        k, op = None, None
        try:
            self.c = self.ctx.instantiate()
            if not self.c:
                raise Violation("fmi2Instantiate with valid arguments returned NULL")
            for k, op in enumerate(ops):
                print(f"C {k}", flush=True)
                status = self.step(op)
                key = "void/pointer" if status is None else STATUS_NAMES.get(status, str(status))
                statuses[key] = statuses.get(key, 0) + 1
                self.ctx.log.clear()
            result = {"ok": True, "detail": ""}
        except Violation as e:
            result = {"ok": False, "detail": f"call {k}: {op!r}: {e}" if op is not None else str(e)}
        finally:
            self.cleanup()
        result["calls"] = sum(statuses.values())
        result["statuses"] = statuses
        return result

    def cleanup(self):
        if self.c:
            for s in self.states:
                self.L.fmi2FreeFMUstate(self.c, C.byref(s))
            self.L.fmi2FreeInstance(self.c)
        self.c, self.states = None, []

    def drop_instance(self):
        self.c, self.states = None, []  # the states went with the instance: never used again

    def step(self, op):
        name, a = op[0], op[1] if len(op) > 1 else {}
        c = self.c
        if name == "fmi2FreeInstance":
            if c:
                for s in self.states:
                    self.L.fmi2FreeFMUstate(c, C.byref(s))
                self.L.fmi2FreeInstance(c)
            else:
                self.L.fmi2FreeInstance(None)
            self.drop_instance()
            self.record(None)
            return None
        if name == "fmi2Instantiate":
            return self.instantiate(a)
        if name in ("fmi2GetTypesPlatform", "fmi2GetVersion"):
            if self.fmi3:  # FMI 3.0 has no types platform
                name, want = "fmi3GetVersion", b"3.0"
            else:
                want = {"fmi2GetTypesPlatform": b"default", "fmi2GetVersion": b"2.0"}[name]
            got = getattr(self.ctx.lib, name)()
            if got != want:
                raise Violation(f"{name} returned {got!r}")
            self.record(None)
            return None
        call, after_ok = self.build(name, a, c)
        before = self.fingerprint(c)
        seen = len(self.ctx.log)
        status = call()
        self.call_log = [r[1:] for r in self.ctx.log[seen:] if r[2] != "logFmiCalls"]
        self.record(status)
        if status == DISCARD:
            self.discards.append((name, self.call_log))
        if status not in STATUS_NAMES:
            raise Violation(f"{name} returned {status}, not an fmi2Status")
        if status == FATAL:
            raise Violation(f"{name} returned fmi2Fatal; log: {self.call_log}")
        if not c and status != ERROR:
            raise Violation(f"{name} on a NULL instance returned {status}, expected fmi2Error")
        other = CS_FUNCTIONS if self.kind == ME else ME_FUNCTIONS
        if name in other and status != ERROR:
            raise Violation(f"{name} is not a function of this instance's interface, but returned {status}")
        if status in (OK, WARNING) and name in self.me_checks:
            self.me_checks[name](self, a)
        if status in (OK, WARNING):
            if after_ok:
                after_ok()
        elif status == ERROR and before is not None:
            self.compared += 1
            after = self.fingerprint(c)
            if after != before:
                self.check_error_transition(name, c, after)
        return status

    def check_error_transition(self, name, c, after):
        """The one documented change on failure: fmi2DoStep with a non-finite state enters the
        error state, where the getters still work and fmi2DoStep is refused."""
        if name != "fmi2DoStep":
            raise Violation(f"{name} returned fmi2Error but changed the instance; "
                            f"log: {self.call_log}")
        self.error_transitions += 1
        out = reals(0.0)
        got = self.L.fmi2GetReal(c, vrs(self.ctx.real_output), 1, out)
        if got not in (OK, WARNING):
            raise Violation(f"fmi2DoStep failed and changed the instance, then fmi2GetReal "
                            f"returned {got} (the error state keeps the getters)")
        # the error state refuses fmi2DoStep (a probe at the right communication point), changing
        # nothing; step complete would take it. The message is not required: logging may be off.
        probe_before = self.fingerprint(c)
        got = self.L.fmi2DoStep(c, self.t, 1e-3, 1)
        if got != ERROR or self.fingerprint(c) != probe_before:
            raise Violation(f"fmi2DoStep returned fmi2Error and changed the instance, but it is not in "
                            f"the error state (a valid fmi2DoStep then returned {got}); log: {self.call_log}")

    def instantiate(self, a):
        if self.c:
            for s in self.states:
                self.L.fmi2FreeFMUstate(self.c, C.byref(s))
            self.L.fmi2FreeInstance(self.c)
        self.drop_instance()
        guid = {"ok": None, "wrong": "{00000000-0000-0000-0000-000000000000}", "null": False,
                "empty": ""}[a["guid"]]
        name = {"ok": None, "empty": "", "null": "NULL"}[a["name"]]
        cb = "default" if a["callbacks"] == "ok" or self.fmi3 else (
            None if a["callbacks"] == "null" else C.byref(Callbacks(
                type(self.ctx.callbacks.logger)(), self.ctx._alloc, self.ctx._free,
                type(self.ctx.callbacks.stepFinished)(), None)))
        kind = a["kind"]
        if self.fmi3:
            # no fmuType: the function picks the interface; a NULL logMessage is allowed
            kind = ME if kind == ME else CS
            name = None if name == "NULL" else (AUTO if name is None else name)
            c = self.ctx.instantiate(name, kind=kind, guid=guid, logging_on=a["logging"],
                                     callbacks="default" if a["callbacks"] == "ok" else None)
            valid = a["guid"] == "ok" and a["name"] == "ok"
        elif name == "NULL":
            c = self.L.fmi2Instantiate(None, kind, self.ctx.md.guid.encode(), b"file:///x",
                                       C.byref(self.ctx.callbacks), 0, a["logging"])
        else:
            c = self.ctx.instantiate(AUTO if name is None else name, kind=kind, guid=guid, callbacks=cb,
                                     logging_on=a["logging"])
        self.record(None)
        if not self.fmi3:
            valid = (a["guid"] == "ok" and a["name"] == "ok" and a["callbacks"] == "ok" and kind in (ME, CS))
        if bool(c) != valid:
            if c:
                self.L.fmi2FreeInstance(c)
            raise Violation(f"fmi2Instantiate({a}) returned {'an instance' if c else 'NULL'}")
        self.c = c or None
        self.t = self.start = self.accepted = 0.0
        self.kind = kind
        return None

    # ---- building a call: (call, what to do after success), one builder per function (BUILDERS)

    def build(self, name, a, c):
        builder = BUILDERS.get(name)
        if builder is None:
            raise ValueError(f"unknown operation {name}")
        return builder(self, name, a, c)

    def build_debug_logging(self, name, a, c):
        cats = a["cats"]
        arr = None if cats is None else (C.c_char_p * max(1, len(cats)))(*[CATEGORIES[i % len(CATEGORIES)] for i in cats])
        n = 0 if cats is None else len(cats)
        return (lambda: self.L.fmi2SetDebugLogging(c, a["on"], n, arr)), None

    def build_setup_experiment(self, name, a, c):
        r = self.real
        args = (a["tol_def"], r(a["tol"]), r(a["start"]), a["stop_def"], r(a["stop"]))

        def ok():
            if not self.fmi3:  # FMI 3.0: when fmi3EnterInitializationMode takes them
                self.t = self.start = self.accepted = args[2]
        return (lambda: self.L.fmi2SetupExperiment(c, *args)), ok

    def build_no_arguments(self, name, a, c):
        def ok():
            if name == "fmi2EnterInitializationMode" and self.fmi3:
                self.t = self.start = self.accepted = self.L.experiment(c)[0]
            if name == "fmi2ExitInitializationMode":
                self.t = self.t if self.start is None else self.start
                self.accepted = self.start
            elif name in ("fmi2EnterEventMode", "fmi2EnterContinuousTimeMode") and self.accepted is not None:
                self.accepted = self.t
        return (lambda: getattr(self.L, name)(c)), ok

    def build_reset(self, name, a, c):
        def ok():
            self.t = self.start = self.accepted = 0.0
        return (lambda: self.L.fmi2Reset(c)), ok

    def build_get_values(self, name, a, c):
        ty = name[7:]
        codes = a["vrs"]
        v = self.vr_array(codes, ty)
        n = self.count(codes or [], a.get("n"))
        size = max(1, len(codes or []))
        out = None if codes is None else {
            "Real": C.c_double * size, "Integer": C.c_int * size, "Boolean": C.c_int * size,
            "String": C.c_char_p * size}[ty]()
        if a.get("null_out"):
            out = None
        return (lambda: getattr(self.L, name)(c, v, n, out)), None

    def build_set_values(self, name, a, c):
        ty = name[7:]
        codes = a["vrs"]
        v = self.vr_array(codes, ty)
        n = self.count(codes or [], a.get("n"))
        vals = a["vals"]
        k = len(codes or [])
        if vals is None or codes is None:
            arr = None
        else:
            vals = (vals * (k // max(1, len(vals)) + 1))[:k] if vals else [0] * k
            if ty == "Real":
                arr = (C.c_double * max(1, k))(*[self.real(x) for x in vals])
            elif ty == "String":
                arr = (C.c_char_p * max(1, k))(*[None if x is None else str(x).encode() for x in vals])
            else:
                arr = (C.c_int * max(1, k))(*[int(x) for x in vals])
        return (lambda: getattr(self.L, name)(c, v, n, arr)), None

    def build_do_step(self, name, a, c):
        r = self.real
        t = {"cur": self.t, "cur+": self.t + 1e-9, "0": 0.0}.get(a["t"], None)
        t = r(a["t"]) if t is None else t
        h = r(a["h"])

        def ok():
            self.t = t + h
        return (lambda: self.L.fmi2DoStep(c, t, h, a["nsp"])), ok

    def build_status(self, name, a, c):
        out = None if a.get("null_out") else (
            C.c_double() if name == "fmi2GetRealStatus" else
            C.c_char_p() if name == "fmi2GetStringStatus" else C.c_int())
        return (lambda: getattr(self.L, name)(c, a["kind"], None if out is None else C.byref(out))), None

    def build_derivatives(self, name, a, c):
        codes = a["vrs"]
        v = self.vr_array(codes, "Real")
        k = len(codes or [])
        n = self.count(codes or [], a.get("n"))
        orders = None if codes is None else (C.c_int * max(1, k))(*([a["order"]] * k))
        vals = None if codes is None else (C.c_double * max(1, k))(*([self.real(a["val"])] * k))
        return (lambda: getattr(self.L, name)(c, v, n, orders, vals)), None

    def build_directional_derivative(self, name, a, c):
        u, z = a["unknowns"], a["knowns"]
        vu, vz = self.vr_array(u, "Real"), self.vr_array(z, "Real")
        nu, nz = len(u or []), len(z or [])
        seed = None if z is None else (C.c_double * max(1, nz))(*([1.0] * nz))
        out = None if u is None else (C.c_double * max(1, nu))()
        return (lambda: self.L.fmi2GetDirectionalDerivative(c, vu, nu, vz, nz, seed, out)), None

    def build_get_state(self, name, a, c):
        if a["slot"] == "null":
            return (lambda: self.L.fmi2GetFMUstate(c, None)), None
        reuse = a["slot"] == "reuse" and self.states
        slot = self.states[a["i"] % len(self.states)] if reuse else c_state()

        def ok():
            if not reuse and slot.value:
                self.states.append(slot)
            self.state_time[slot.value] = self.t
        return (lambda: self.L.fmi2GetFMUstate(c, C.byref(slot))), ok

    def build_set_state(self, name, a, c):
        ptr = self.state_ptr(a)

        def ok():
            self.t = self.state_time.get(ptr, self.t)
            self.start = self.accepted = None  # the state's start and accepted times: not tracked
        return (lambda: self.L.fmi2SetFMUstate(c, ptr)), ok

    def build_free_state(self, name, a, c):
        if a["which"] == "null_slot":
            return (lambda: self.L.fmi2FreeFMUstate(c, None)), None
        if a["which"] == "state" and self.states:
            slot = self.states[a["i"] % len(self.states)]

            def ok():
                if not slot.value:
                    self.states.remove(slot)
            return (lambda: self.L.fmi2FreeFMUstate(c, C.byref(slot))), ok
        slot = c_state(self.state_ptr(a))
        return (lambda: self.L.fmi2FreeFMUstate(c, C.byref(slot))), None

    def build_state_size(self, name, a, c):
        ptr = self.state_ptr(a)
        size = C.c_size_t()
        out = None if a.get("null_out") else C.byref(size)
        return (lambda: self.L.fmi2SerializedFMUstateSize(c, ptr, out)), None

    def build_serialize(self, name, a, c):
        ptr = self.state_ptr(a)
        size = C.c_size_t()
        if ptr and self.L.fmi2SerializedFMUstateSize(c, ptr, C.byref(size)) != OK:
            size.value = 64
        want = size.value if ptr else 64
        n = max(0, want + a["delta"])
        buf = None if a.get("null_buf") else C.create_string_buffer(max(1, n))

        def ok():
            self.blobs.append((buf.raw[:n], self.state_time.get(ptr)))
        return (lambda: self.L.fmi2SerializeFMUstate(c, ptr, buf, n)), (ok if buf is not None else None)

    def build_deserialize(self, name, a, c):
        data, t = self.blob(a)
        buf = None if data is None else C.create_string_buffer(data, max(1, len(data)))
        n = len(data or b"")
        slot = c_state()
        out = None if a.get("null_out") else C.byref(slot)

        def ok():
            if out is not None and slot.value:
                self.states.append(slot)
                self.state_time[slot.value] = self.t if t is None else t
        return (lambda: self.L.fmi2DeSerializeFMUstate(c, buf, n, out)), ok

    def state_ptr(self, a):
        which = a["which"]
        if which == "state" and self.states:
            return self.states[a["i"] % len(self.states)].value
        if which == "garbage":
            return C.addressof(self.garbage)
        if which == "zeroed":
            return C.addressof(self.zeroed)
        return None  # "null", or no live state

    def blob(self, a):
        kind = a["blob"]
        if kind == "null":
            return None, None
        if kind == "random" or not self.blobs:
            return bytes(a["bytes"]), None
        data, t = self.blobs[a["i"] % len(self.blobs)]
        data = bytearray(data)
        if kind == "truncated" and data:
            data = data[:a["pos"] % len(data)]
        elif kind == "flip" and data:
            data[a["pos"] % len(data)] ^= 1 << (a["bit"] % 8)
        elif kind == "extended":
            data += bytes(a["bytes"]) or b"\0"
        elif kind == "time" and len(data) > 8:  # a plausible double anywhere: passes no CRC
            p = a["pos"] % (len(data) - 8)
            data[p:p + 8] = struct.pack("<d", math.nan)
        return bytes(data), t


    # ---- model exchange

    def length(self, code):
        return {"nx": self.ctx.md.nx, "ni": self.ctx.md.ni}.get(code, code)

    def vector_args(self, a, fill):
        """(array or NULL, n): an array of the drawn length, NULL with any count (a count beyond
        the array is only ever passed with NULL)."""
        k = self.length(a["len"])
        if a["null"]:
            return None, k if a["n"] is None else a["n"]
        return (C.c_double * max(1, k))(*fill(k)), k

    def build_new_discrete_states(self, name, a, c):
        info = None if a["null_out"] else C.byref(EventInfo())
        return (lambda: self.L.fmi2NewDiscreteStates(c, info)), None

    def build_completed_integrator_step(self, name, a, c):
        enter, stop = c_bool(), c_bool()
        pe = None if a["null_enter"] else C.byref(enter)
        ps = None if a["null_term"] else C.byref(stop)

        def ok():
            if self.accepted is not None:
                self.accepted = self.t
        return (lambda: self.L.fmi2CompletedIntegratorStep(c, a["nsp"], pe, ps)), ok

    def build_set_time(self, name, a, c):
        t = {"cur": self.t, "cur+": self.t + 1e-3, "back": self.t - 1e-4, "0": 0.0}.get(a["t"], None)
        t = self.real(a["t"]) if t is None else t

        def ok():
            self.t = t
        self.pending_time = t
        return (lambda: self.L.fmi2SetTime(c, t)), ok

    def check_set_time(self, a):
        t, floor = self.pending_time, self.accepted
        if not math.isfinite(t):
            raise Violation(f"fmi2SetTime accepted the non-finite time {t}")
        if floor is not None and t < floor - TIME_TOLERANCE * max(1.0, abs(floor)):
            raise Violation(f"fmi2SetTime accepted {t}, before the last accepted time {floor}")

    def build_set_states(self, name, a, c):
        vals = [self.real(x) for x in a["vals"]]
        arr, n = self.vector_args(a, lambda k: (vals * (k // len(vals) + 1))[:k])
        self.pending_states = (None if arr is None else list(arr)[:n], n)
        return (lambda: self.L.fmi2SetContinuousStates(c, arr, n)), None

    def check_set_states(self, a):
        x, n = self.pending_states
        if n != self.ctx.md.nx:
            raise Violation(f"fmi2SetContinuousStates accepted nx = {n}; the model has {self.ctx.md.nx}")
        if x is not None and not all(math.isfinite(v) for v in x):
            raise Violation(f"fmi2SetContinuousStates accepted the non-finite states {x}")

    def build_get_vector(self, name, a, c):
        arr, n = self.vector_args(a, lambda k: [0.0] * k)
        return (lambda: getattr(self.L, name)(c, arr, n)), None


# What a call that returned OK or Warning must have been given (model exchange): name -> check.
Runner.me_checks = {"fmi2SetTime": Runner.check_set_time, "fmi2SetContinuousStates": Runner.check_set_states}

TYPES = ("Real", "Integer", "Boolean", "String")
# The builder of each function's call (Runner.build): name -> Runner method (self, name, args, instance).
BUILDERS = {
    "fmi2SetDebugLogging": Runner.build_debug_logging,
    "fmi2SetupExperiment": Runner.build_setup_experiment,
    **dict.fromkeys(("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
                     "fmi2CancelStep"), Runner.build_no_arguments),
    "fmi2Reset": Runner.build_reset,
    **{f"fmi2Get{ty}": Runner.build_get_values for ty in TYPES},
    **{f"fmi2Set{ty}": Runner.build_set_values for ty in TYPES},
    "fmi2DoStep": Runner.build_do_step,
    **dict.fromkeys(("fmi2GetStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetRealStatus",
                     "fmi2GetStringStatus"), Runner.build_status),
    **dict.fromkeys(("fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives"), Runner.build_derivatives),
    "fmi2GetDirectionalDerivative": Runner.build_directional_derivative,
    "fmi2GetFMUstate": Runner.build_get_state,
    "fmi2SetFMUstate": Runner.build_set_state,
    "fmi2FreeFMUstate": Runner.build_free_state,
    "fmi2SerializedFMUstateSize": Runner.build_state_size,
    "fmi2SerializeFMUstate": Runner.build_serialize,
    "fmi2DeSerializeFMUstate": Runner.build_deserialize,
    **dict.fromkeys(("fmi2EnterEventMode", "fmi2EnterContinuousTimeMode"), Runner.build_no_arguments),
    "fmi2NewDiscreteStates": Runner.build_new_discrete_states,
    "fmi2CompletedIntegratorStep": Runner.build_completed_integrator_step,
    "fmi2SetTime": Runner.build_set_time,
    "fmi2SetContinuousStates": Runner.build_set_states,
    **dict.fromkeys(("fmi2GetDerivatives", "fmi2GetEventIndicators", "fmi2GetContinuousStates",
                     "fmi2GetNominalsOfContinuousStates"), Runner.build_get_vector),
}


def main(argv):
    runner = Runner(argv[1])
    for line in sys.stdin:
        line = line.strip()
        if not line:
            continue
        result = runner.run(json.loads(line))
        print("R " + json.dumps(result), flush=True)
    hist = dict(sorted(runner.statuses.items()))
    for d in runner.discards[:3]:
        print(f"DISCARD {d}", file=sys.stderr)
    print(f"SUMMARY sequences={runner.sequences} calls={runner.calls} refused_compared={runner.compared} "
          f"error_transitions={runner.error_transitions} statuses={json.dumps(hist)}",
          flush=True)


if __name__ == "__main__":
    main(sys.argv)
