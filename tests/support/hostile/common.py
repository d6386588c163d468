"""What both standards' wrappers share: statuses, state names, the model description, the count of
checked calls, and Ctx, the machinery of a case (the log, "changes nothing", instances driven into
a state), written against the standard-neutral methods each wrapper (fmi2.py, fmi3.py) provides."""

import ctypes as C
import importlib
import itertools
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
ME, CS = 0, 1  # the interface of an instance (fmi2Type's values)

# Instance states of both standards' tables. STEP is FMI 2.0's "step complete", FMI 3.0's "step
# mode" (the runtime's state is the same); each wrapper names its own (Ctx.STEP).
INST, INIT, COMPLETE, IN_PROGRESS, FAILED, CANCELED, TERMINATED, ERR = (
    "instantiated", "initialization mode", "step complete", "step in progress", "step failed",
    "step canceled", "terminated", "error")
STEP_MODE = "step mode"
EVENT, CONT = "event mode", "continuous-time mode"

AUTO = object()  # instantiate(): a fresh instance name

TRIED = 0  # hostile calls made by the current case (refused() and expect()); reset by the driver


def tried(n=1):
    global TRIED
    TRIED += n


def expect(got, want, what):
    tried()
    want = want if isinstance(want, tuple) else (want,)
    assert got in want, f"{what} returned {got}, expected {want}"


def _asserted(condition, message):
    assert condition, message


def trace(label):
    print(f"CALL {label}", file=sys.stderr, flush=True)


def array(ctype, *x):
    """A C array of `ctype` holding x."""
    return (ctype * len(x))(*x)


def array_of(ctype):
    """The maker of C arrays of `ctype` (reals, vrs, ...)."""
    return lambda *x: array(ctype, *x)


reals = array_of(C.c_double)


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


def bind(dll, signatures, target):
    """Sets each function of `signatures` ({name: (restype, argtypes)}) of `dll` on `target`."""
    for name, (res, args) in signatures.items():
        f = getattr(dll, name)
        f.restype, f.argtypes = res, args
        setattr(target, name, f)


def fmu_state_names(fmi, state, deserialize):
    """The six FMU-state functions of FMI `fmi`.0 by their neutral operations: FMI 2.0 spells them
    fmi2GetFMUstate ... fmi2DeSerializeFMUstate, FMI 3.0 fmi3GetFMUState ... fmi3DeserializeFMUState."""
    f = f"fmi{fmi}"
    return {"get_fmu_state": f"{f}Get{state}", "set_fmu_state": f"{f}Set{state}",
            "free_fmu_state": f"{f}Free{state}", "serialized_size": f"{f}Serialized{state}Size",
            "serialize": f"{f}Serialize{state}", "deserialize": f"{f}{deserialize}{state}"}


def fmu_state_signatures(names):
    """The ctypes signatures of the FMU-state functions `names` (fmu_state_names()): the same in both
    standards (the instance and the FMU state are pointers)."""
    P, ptr = C.POINTER, C.c_void_p
    return {names["get_fmu_state"]: (C.c_int, [ptr, P(ptr)]),
            names["set_fmu_state"]: (C.c_int, [ptr, ptr]),
            names["free_fmu_state"]: (C.c_int, [ptr, P(ptr)]),
            names["serialized_size"]: (C.c_int, [ptr, ptr, P(C.c_size_t)]),
            names["serialize"]: (C.c_int, [ptr, ptr, P(C.c_char), C.c_size_t]),
            names["deserialize"]: (C.c_int, [ptr, P(C.c_char), C.c_size_t, P(ptr)])}


def neutral_names(fmi, fmu_state, derivatives):
    """Ctx.NAMES of FMI `fmi`.0 for the operations both standards have: the same name after the
    prefix fmi2/fmi3, but the FMU-state functions (fmu_state_names()) and the derivatives of the
    continuous states (`derivatives`)."""
    f = f"fmi{fmi}"
    return {"set_debug_logging": f"{f}SetDebugLogging", "exit_init": f"{f}ExitInitializationMode",
            "terminate": f"{f}Terminate", "reset": f"{f}Reset", "free_instance": f"{f}FreeInstance",
            **fmu_state,
            "enter_event_mode": f"{f}EnterEventMode", "enter_continuous_time_mode": f"{f}EnterContinuousTimeMode",
            "completed_integrator_step": f"{f}CompletedIntegratorStep", "set_time": f"{f}SetTime",
            "set_continuous_states": f"{f}SetContinuousStates", "get_derivatives": f"{f}{derivatives}",
            "get_event_indicators": f"{f}GetEventIndicators", "get_continuous_states": f"{f}GetContinuousStates",
            "get_nominals": f"{f}GetNominalsOfContinuousStates"}


LIBC = C.CDLL(None)
LIBC.calloc.restype, LIBC.calloc.argtypes = C.c_void_p, [C.c_size_t, C.c_size_t]
LIBC.free.argtypes = [C.c_void_p]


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
    def __init__(self, so, signatures):
        self.dll = C.CDLL(str(so))
        bind(self.dll, signatures, self)


class Ctx:
    """One FMU's library, its model description and the log of every instance of this process. A
    wrapper (fmi2.Ctx2, fmi3.Ctx3) adds the standard: its C functions (self.lib), its state tables,
    and the neutral calls the cases make (self.name(op) is the C name of the neutral operation op)."""

    FMI = None
    SIGNATURES = {}
    NAMES = {}  # neutral operation -> C function, for the calls whose arguments are the same
    VALUE_TYPES = {}  # the C type of each variable type ("Real", "Integer", "Boolean", "String")

    def __init_subclass__(cls, fmi, signatures, allowed, reachable, one_interface, **kw):
        """A standard's wrapper: FMI `fmi`.0, its ctypes `signatures`, its state tables `allowed` and
        `reachable` ((co-simulation, model exchange) each), and `one_interface`, the functions of
        (co-simulation only, model exchange only); its calls by name in the module calls{fmi}."""
        super().__init_subclass__(**kw)
        cls.FMI, cls.SIGNATURES = fmi, signatures
        cls.CALLS, cls.INSTANTIATE = f"calls{fmi}", f"fmi{fmi}Instantiate"
        cls.ALLOWED, cls.REACHABLE = dict(zip((CS, ME), allowed)), dict(zip((CS, ME), reachable))
        cls.CS_ONLY, cls.ME_ONLY = one_interface

    def __init__(self, unzip_dir):
        self.md = Model(unzip_dir)
        assert self.md.fmi == self.FMI, f"an FMI {self.FMI}.0 description is needed"
        self.fmi = self.FMI
        self.lib = Lib(self.md.so, self.SIGNATURES)
        self.log = []  # (instance, status, category, message)
        self.names = itertools.count(1)
        real_in = self.md.first("Real", "input")
        self.real_input = real_in["vr"]
        self.real_output = self.md.first("Real", "output")["vr"]
        self.real_param = self.md.first("Real", "parameter")["vr"]
        self.real_param_name = self.md.first("Real", "parameter")["name"]
        self.real_input_name = real_in["name"]
        self.bool_var = self.md.first("Boolean")
        self.int_var = self.md.first("Integer")
        self.time_var = next((v for v in self.md.vars if v["causality"] == "independent"), None)  # FMI 3.0

    FUNCTIONS = {}  # neutral operation -> C function, for those the wrapper defines as methods

    def name(self, op):
        """The C function of a neutral operation."""
        return self.NAMES.get(op) or self.FUNCTIONS[op]

    def __getattr__(self, op):
        names = type(self).NAMES
        if op in names:
            return getattr(self.lib, names[op])
        raise AttributeError(op)

    def has(self, op):
        """Whether the standard has the neutral operation op."""
        return op in self.NAMES or op in self.FUNCTIONS

    @classmethod
    def values(cls, ty, *x):
        """A C array of the variable type ty holding x."""
        return array(cls.VALUE_TYPES[ty], *x)

    # ---- instances and states

    def new(self, state=INST, kind=CS):
        """A fresh instance in `state` (one of REACHABLE[kind]) and its name."""
        name = f"{self.md.identifier}_{next(self.names)}"
        c = self.instantiate(name, kind=kind)
        assert c, f"{self.INSTANTIATE}({name!r}) returned NULL: {self.messages(name)}"
        if state == INST:
            return c, name
        if kind == ME and state == ERR:
            # no model-exchange call fails: restore a state a co-simulation instance took in error
            cs, _ = self.new(ERR)
            st = C.c_void_p()
            expect(self.get_fmu_state(cs, C.byref(st)), OK, f"{self.name('get_fmu_state')} (co-simulation, error)")
            expect(self.set_fmu_state(c, st), OK, f"{self.name('set_fmu_state')} of the error state")
            expect(self.free_fmu_state(cs, C.byref(st)), OK, self.name("free_fmu_state"))
            self.free(cs)
            return c, name
        expect(self.enter_init(c), OK, self.name("enter_init"))
        if state == INIT:
            return c, name
        if state == ERR and self.md.identifier == "EncoderSensor":
            # The encoder's step fails only on a reading that is not finite: a count of theta beyond
            # a double's range (fail_step sets theta = 1e308).
            counts = self.md.var("counts_per_rev")["vr"]
            expect(self.set("Integer", c, self.vrs(counts), 1, self.values("Integer", 2**31 - 1)), OK,
                   self.fname("Set", "Integer"))
        expect(self.exit_init(c), (OK, WARNING), self.name("exit_init"))
        if state in (self.STEP, EVENT):
            return c, name
        if kind == ME:
            expect(self.enter_continuous_time_mode(c), OK, self.name("enter_continuous_time_mode"))
            if state == CONT:
                return c, name
            if state == TERMINATED:
                self.integrator_step(c, 1e-3)
                expect(self.terminate(c), OK, self.name("terminate"))
                return c, name
            raise ValueError(state)
        if state == TERMINATED:
            expect(self.do_step(c, 0.0, 1e-3), (OK, WARNING), self.name("do_step"))
            expect(self.terminate(c), OK, self.name("terminate"))
            return c, name
        if state == ERR:
            self.fail_step(c, name)
            return c, name
        raise ValueError(state)

    def do_step(self, c, t, h):
        """The step's status (FMI 3.0: with its outputs, which Ctx3.step returns)."""
        return self.step(c, t, h)[0]

    def fail_step(self, c, name):
        """Drive the instance into the error state with a step whose state becomes non-finite."""
        huge = 1e308
        expect(self.set("Real", c, self.vrs(self.real_input), 1, reals(huge)), OK, self.fname("Set", "Real"))
        seen = len(self.log)
        status = self.do_step(c, 0.0, 1e-2)
        assert status == ERROR, (f"{self.name('do_step')} with {self.real_input_name} = {huge} returned {status}, "
                                 "expected Error (non-finite state)")
        self.expect_logged(name, self.name("do_step"), seen)

    def integrator_step(self, c, t, t0=0.0):
        """One explicit Euler step of the continuous states from time t0 to t, completed (model
        exchange, continuous-time mode)."""
        nx = self.md.nx
        x, dx = reals(*[0.0] * nx), reals(*[0.0] * nx)
        expect(self.get_continuous_states(c, x, nx), OK, self.name("get_continuous_states"))
        expect(self.get_derivatives(c, dx, nx), OK, self.name("get_derivatives"))
        expect(self.set_time(c, t), OK, f"{self.name('set_time')}({t})")
        expect(self.set_continuous_states(c, reals(*[a + (t - t0) * b for a, b in zip(x, dx)]), nx), OK,
               self.name("set_continuous_states"))
        enter, stop = self.boolean(7), self.boolean(7)
        expect(self.completed_integrator_step(c, 1, C.byref(enter), C.byref(stop)), OK,
               self.name("completed_integrator_step"))
        assert (int(enter.value), int(stop.value)) == (0, 0), (
            f"{self.name('completed_integrator_step')}: enterEventMode {enter.value}, terminateSimulation "
            f"{stop.value}; these models have no step events")

    def free(self, c):
        self.free_instance(c)

    # ---- the log

    def messages(self, name, since=0):
        return [r for r in self.log[since:] if r[0] == name]

    def expect_logged(self, name, function, since, status=ERROR, also=None):
        new = self.messages(name, since)
        hits = [r for r in new if r[1] == status and function in r[3]
                and (also is None or also in r[3])]
        assert hits, (f"no status-{status} message naming {function}"
                      + (f" and {also!r}" if also else "") + f"; new messages: {new}")

    # ---- FMU states; "changes nothing": the serialized FMU state before and after a refused call

    def serialized(self, c, s, free=False, counted=True):
        """The bytes of the FMU state s (its two calls checked, and counted unless not `counted`)."""
        check = expect if counted else (lambda got, want, what: _asserted(got == want, f"{what} failed"))
        size = C.c_size_t()
        check(self.serialized_size(c, s, C.byref(size)), OK, self.name("serialized_size"))
        buf = C.create_string_buffer(size.value)
        check(self.serialize(c, s, buf, size.value), OK, self.name("serialize"))
        if free:
            assert self.free_fmu_state(c, C.byref(s)) == OK and not s.value, f"{self.name('free_fmu_state')} failed"
        return buf.raw

    def taken(self, c):
        """(live FMU state, its serialized bytes)."""
        st = C.c_void_p()
        expect(self.get_fmu_state(c, C.byref(st)), OK, self.name("get_fmu_state"))
        return st, self.serialized(c, st)

    def deserialized(self, c, blob):
        """The status of deserializing `blob` (a state it gives is freed)."""
        out = C.c_void_p()
        got = self.deserialize(c, C.create_string_buffer(blob, len(blob)), len(blob), C.byref(out))
        if out.value:
            self.free_fmu_state(c, C.byref(out))
        return got

    def fingerprint(self, c):
        """The serialized FMU state. Reading a variable first: the getters refresh outputs computed
        lazily (a cache, not a change), which would otherwise show up in the bytes. In
        instantiated the read is refused (and logged) and refreshes nothing."""
        self.get("Real", c, self.vrs(self.real_output), 1, reals(0.0))
        s = C.c_void_p()
        assert self.get_fmu_state(c, C.byref(s)) == OK, f"{self.name('get_fmu_state')} failed"
        return self.serialized(c, s, free=True, counted=False)

    def refused(self, c, name, function, call, status=ERROR, also=None):
        """call() returns `status`, logs it naming `function`, and changes nothing."""
        before = self.fingerprint(c)
        seen = len(self.log)
        tried()
        print(f"CALL {function} (refused call #{TRIED} of this case)", file=sys.stderr, flush=True)
        got = call()
        assert got == status, f"{function}: returned {got}, expected {status}"
        self.expect_logged(name, function, seen, status, also)
        assert self.fingerprint(c) == before, f"{function}: the refused call changed the instance"

    def me_vectors(self, c):
        """The bytes of (continuous states, derivatives, event indicators) of a model-exchange
        instance, for "changes nothing" beside the serialized state."""
        nx, ni = self.md.nx, self.md.ni
        x, dx, z = reals(*[0.0] * nx), reals(*[0.0] * nx), reals(*[0.0] * max(1, ni))
        for op, v, n in (("get_continuous_states", x, nx), ("get_derivatives", dx, nx),
                         ("get_event_indicators", z, ni)):
            assert getattr(self, op)(c, v, n) == OK, f"{self.name(op)} failed"
        return bytes(x), bytes(dx), bytes(z)[:8 * ni]

    def me_refused(self, c, name, function, call, also=None):
        """refused(), and the states, derivatives and event indicators are the same bytes after."""
        before = self.me_vectors(c)
        self.refused(c, name, function, call, also=also)
        assert self.me_vectors(c) == before, f"{function}: the refused call changed x, dx or z"

    def refuses_the_other_standard(self, c, name):
        """Every function of the other standard taking an instance, with the instance `c`: refused
        with Error (the free function: nothing freed), the reason logged through the instance's own
        logger, the instance unchanged (its serialized state) and still usable."""
        functions = self.other_standard_functions()
        before = self.fingerprint(c)
        for function in functions:
            since = len(self.log)
            trace(f"{function}({name}, ...)")
            got = plausible_call(getattr(self.lib, function), c)()
            if not function.endswith("FreeInstance"):
                expect(got, ERROR, f"{function} of an instance made by {self.INSTANTIATE}")
            self.expect_logged(name, function, since, also=f"made by {self.INSTANTIATE}")
        assert self.fingerprint(c) == before, "a refused call of the other standard changed the instance"

    # ---- the calls of each function by name, from the wrapper's module CALLS (calls2.py, calls3.py)

    def calls(self):
        return importlib.import_module(f".{self.CALLS}", __package__)

    def valid_call(self, c, function):
        """A valid call of `function` (valid pointers, sensible values), to test states."""
        return self.calls().valid_call(self, c, function)

    def null_instance_calls(self):
        return self.calls().null_instance_calls(self)

    def null_argument_calls(self, c, kind):
        return self.calls().null_argument_calls(self, c, kind)

    def zero_length_calls(self, c):
        return self.calls().zero_length_calls(self, c)

    def huge_n_calls(self, c, n):
        return self.calls().huge_n_calls(self, c, n)

    def wrong_value_calls(self, c):
        return self.calls().wrong_value_calls(self, c)

    # ---- the state tables (ALLOWED[kind]: {function: states}, REACHABLE[kind]; UNSUPPORTED,
    # ALWAYS: the functions refused, respectively allowed, in every state)

    UNSUPPORTED = ()
    ALWAYS = ()
    UNWORDED = ()  # refused in a co-simulation instance without words of their own

    @classmethod
    def refusal_words(cls, function, kind):
        """What the refusal of a function in a state the table forbids says."""
        if kind == CS and function in cls.ME_ONLY:
            return "instantiated for co-simulation"
        if kind == CS and function in cls.UNWORDED:
            return ""
        if kind == ME and function in cls.CS_ONLY:
            return "instantiated for model exchange"
        return "not allowed"

    @classmethod
    def forbidden(cls, state, kind=CS):
        table = cls.ALLOWED[kind]
        return [f for f in cls.STATE_FUNCTIONS if state not in table[f]]

    @classmethod
    def count_state_calls(cls):
        return sum(len(cls.forbidden(s, k)) + len(cls.UNSUPPORTED) for k in (CS, ME) for s in cls.REACHABLE[k])
