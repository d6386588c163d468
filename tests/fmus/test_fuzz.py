"""Fuzzing the FMUs with random sequences of FMI 2.0 calls (hypothesis), through the FMI 2.0
functions of dist/<Model>.fmu and, the same sequences, through the FMI 3.0 functions of
dist/fmi3/<Model>.fmu (tests/support/fuzz_driver.py's Fmi3Calls: each FMI 2.0 call made by the FMI 3.0
function that does the same, fmi3DoStep's outputs checked, what FMI 3.0 lacks as functions the FMUs
refuse).

Each example is a random one of the two FMUs and a sequence of up to 60 calls of any of the 34
co-simulation functions and the 10 of model exchange (half of the sequences instantiate for model
exchange: solver steps, events, fmi2SetTime forward and back, states and vectors of any length, NULL
arrays and pointers) with random arguments: valid and out-of-range value references, finite,
NaN, infinite and huge reals, random integers and booleans, step sizes (0, negative, NaN, huge)
and communication points (right and wrong), NULL or valid pointers, FMU states got, set, freed,
serialized and deserialized from valid, corrupted and truncated buffers, fmi2Reset, fmi2Terminate,
fmi2FreeInstance and fmi2Instantiate again (with valid or refused arguments).

The sequences run in one long-lived child process per FMU (tests/support/fuzz_driver.py, which holds the
oracle: status in 0..4, never fmi2Fatal, fmi2Error on a NULL instance, a refused call changes no
byte of the serialized FMU state except the documented failing-step transition into the error
state). A crash (a signal) or a call taking longer than CALL_TIMEOUT seconds fails the example
with the sequence and the call that was running, printed as JSON for replay with
`echo '<json>' | python tests/support/fuzz_driver.py UNZIP_DIR`.

Short run (CI; 200 examples, derandomized, so the same sequences every time):

    pytest tests/fmus/test_fuzz.py --dist-dir dist

Long run: the environment variable FUZZ_EXAMPLES sets the number of examples, e.g.

    FUZZ_EXAMPLES=20000 pytest tests/fmus/test_fuzz.py --dist-dir dist -s

FUZZ_SEED=<int> draws other sequences (with derandomize off). The session ends with a "fuzz"
section: one summary line per FMU from its (last) child, with sequences, calls, refused calls whose
serialized state was compared, failing steps into the error state and the histogram of the
returned statuses ("void/pointer": the calls that return no status), and the total over both.
"""

import json
import os
import select
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import fmpy
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

HERE = Path(__file__).resolve().parents[1] / "support"
FMUS = ("FlexibleJointPlant", "SmcHgoController", "EncoderSensor")
STANDARDS = (2, 3)  # the FMI 2.0 archives and the FMI 3.0 ones (dist/fmi3), each EXAMPLES sequences
CALL_TIMEOUT = 5.0  # seconds for one call (the child announces each call)
MAX_CALLS = 60
EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "200"))
FUZZ_SEED = os.environ.get("FUZZ_SEED")

# Known contract violations found by the fuzzer: (name, model, sequence, reason); each one is
# replayed as a test marked xfail(strict=True).
KNOWN_BUGS = []


# --------------------------------------------------------------------------------------------
# The child

class Child:
    """One fuzz_driver.py process for one unzipped FMU."""

    def __init__(self, unzip_dir):
        self.unzip_dir = unzip_dir
        self.summaries = []
        self.proc = None

    def start(self):
        self.err = tempfile.TemporaryFile()
        self.proc = subprocess.Popen([sys.executable, str(HERE / "fuzz_driver.py"), str(self.unzip_dir)],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.err,
                                     cwd=HERE, bufsize=0)
        self.buf = b""

    def _line(self, timeout):
        while b"\n" not in self.buf:
            ready, _, _ = select.select([self.proc.stdout], [], [], timeout)
            if not ready:
                return None
            chunk = os.read(self.proc.stdout.fileno(), 65536)
            if not chunk:
                return b""
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        return line

    def _died(self):
        self.proc.wait()
        rc = self.proc.returncode
        self.err.seek(0)
        tail = self.err.read().decode("utf-8", "replace").strip().splitlines()[-8:]
        self.proc = None
        how = (f"killed by signal {signal.Signals(-rc).name}" if rc < 0 else f"exited with status {rc}")
        return how, tail

    def run(self, ops):
        """{"ok", "detail", "calls", "statuses"} for one sequence; restarts after a crash or a hang."""
        if self.proc is None:
            self.start()
        self.proc.stdin.write((json.dumps(ops) + "\n").encode())
        self.proc.stdin.flush()
        current = None
        while True:
            line = self._line(CALL_TIMEOUT)
            if line is None:
                self.proc.kill()
                how, tail = self._died()
                return {"ok": False, "calls": 0, "statuses": {},
                        "detail": f"HANG: call {current} {ops[current] if current is not None else ''} "
                                  f"took more than {CALL_TIMEOUT:g} s; stderr: {tail}"}
            if line == b"":
                how, tail = self._died()
                return {"ok": False, "calls": 0, "statuses": {},
                        "detail": f"CRASH: the child {how} in call {current} "
                                  f"{ops[current] if current is not None else ''}; stderr: {tail}"}
            if line.startswith(b"C "):
                current = int(line[2:])
            elif line.startswith(b"R "):
                return json.loads(line[2:])

    def close(self):
        if self.proc is None:
            return
        self.proc.stdin.close()
        deadline = time.monotonic() + 30
        while True:
            line = self._line(max(0.1, deadline - time.monotonic()))
            if not line:
                break
            if line.startswith(b"SUMMARY "):
                self.summaries.append(line[8:].decode())
        self.proc.wait(timeout=30)
        self.proc = None


class Totals:
    def __init__(self):
        self.sequences, self.calls, self.statuses, self.failures = 0, 0, {}, 0
        self.started = time.monotonic()
        self.lines = []

    def pytest_terminal_summary(self, terminalreporter):
        if self.lines:
            terminalreporter.section("fuzz")
            for line in self.lines:
                terminalreporter.write_line(line)

    def add(self, r):
        self.sequences += 1
        self.calls += r["calls"]
        for k, v in r["statuses"].items():
            self.statuses[k] = self.statuses.get(k, 0) + v
        self.failures += not r["ok"]


@pytest.fixture(scope="module")
def children(request, tmp_path_factory):
    dist = Path(request.config.getoption("--dist-dir")).resolve()
    out = {}
    for model in FMUS:
        for fmi in STANDARDS:
            fmu = (dist / "fmi3" if fmi == 3 else dist) / f"{model}.fmu"
            if not fmu.is_file():
                pytest.fail(f"{fmu} does not exist: run `cargo xtask dist` first", pytrace=False)
            unzipped = fmpy.extract(str(fmu), str(tmp_path_factory.mktemp(f"fuzz{fmi}_{model}")))
            out[model, fmi] = Child(Path(unzipped))
    totals = Totals()
    request.config.pluginmanager.register(totals, "fuzz_totals")
    yield out, totals
    for (model, fmi), child in out.items():
        child.close()
        totals.lines += [f"{model} (FMI {fmi}.0) child: {s}" for s in child.summaries]
    totals.lines.append(
        f"total: sequences={totals.sequences} calls={totals.calls} "
        f"statuses={json.dumps(dict(sorted(totals.statuses.items())))} "
        f"failing={totals.failures} duration={time.monotonic() - totals.started:.1f} s")


# --------------------------------------------------------------------------------------------
# The strategies

special = st.sampled_from(["nan", "inf", "-inf", 0.0, -0.0, 1e308, -1e308, 5e-324, 1e300])
reals = st.one_of(st.floats(-10, 10), special, st.floats(allow_nan=False, allow_infinity=False))
i32 = st.integers(-2**31, 2**31 - 1)
vr_code = st.one_of(st.tuples(st.just("t"), st.integers(0, 63)), st.just(("in", 0)),
                    st.tuples(st.just("v"), st.integers(0, 63)),
                    st.tuples(st.just("u"), st.integers(0, 1000)),
                    st.tuples(st.just("r"), st.sampled_from([0, 2**31, 2**32 - 1]) | st.integers(0, 2**32 - 1)))
vr_list = st.one_of(st.lists(vr_code, max_size=4), st.none())
n_override = st.one_of(st.none(), st.none(), st.sampled_from([0, 1, 2**31, 2**64 - 1]))


def _n_for(vrs_):
    # a count other than the array length is only safe with NULL arrays
    return st.just(None) if vrs_ is not None else n_override


@st.composite
def values_op(draw, name):
    v = draw(vr_list)
    a = {"vrs": v, "n": draw(_n_for(v))}
    if name.startswith("fmi2Get"):
        a["null_out"] = draw(st.booleans()) if v is None else False
        return [name, a]
    ty = name[7:]
    elem = {"Real": reals, "Integer": i32, "Boolean": st.sampled_from([0, 1, 1, 0, 2, -1]) | i32,
            "String": st.one_of(st.none(), st.text(max_size=8))}[ty]
    a["vals"] = None if v is None else draw(st.lists(elem, min_size=1, max_size=4))
    return [name, a]


step_size = st.one_of(st.sampled_from([1e-3, 1e-4, 1e-2]), st.floats(1e-6, 0.1),
                      st.sampled_from([0.0, -0.0, -1e-3, "nan", "inf", "-inf", 1e300, 1.7976931348623157e308]),
                      st.floats(0.1, 1e3), reals)
comm_point = st.one_of(st.just("cur"), st.just("cur"), st.just("cur"), st.just("cur+"), st.just("0"), reals)
state_ref = st.fixed_dictionaries({"which": st.sampled_from(["state", "state", "state", "null", "garbage", "zeroed"]),
                                   "i": st.integers(0, 7)})
blob = st.fixed_dictionaries({
    "blob": st.sampled_from(["exact", "exact", "truncated", "flip", "extended", "time", "random", "null"]),
    "i": st.integers(0, 7), "pos": st.integers(0, 1000), "bit": st.integers(0, 7),
    "bytes": st.lists(st.integers(0, 255), max_size=40), "null_out": st.booleans()})


# model exchange vectors: the model's nx or ni (mostly), or any length; NULL with any count
vec_len = st.one_of(st.sampled_from(["nx", "nx", "nx", "ni", "ni"]), st.integers(0, 9))
null_vec = st.sampled_from([False] * 7 + [True])


def _op(fn, **fields):
    return st.fixed_dictionaries(fields).map(lambda a: [fn, a])


OPS = {
    "fmi2SetDebugLogging": _op("fmi2SetDebugLogging", on=st.sampled_from([0, 1]),
                               cats=st.one_of(st.none(), st.lists(st.integers(0, 8), max_size=3))),
    "fmi2SetupExperiment": _op("fmi2SetupExperiment", tol_def=st.sampled_from([0, 1]), tol=reals,
                               start=st.one_of(st.just(0.0), reals), stop_def=st.sampled_from([0, 1]),
                               stop=st.one_of(st.floats(0, 100), reals)),
    **{f: st.just([f]) for f in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode",
                                 "fmi2Terminate", "fmi2Reset", "fmi2CancelStep", "fmi2FreeInstance",
                                 "fmi2GetTypesPlatform", "fmi2GetVersion")},
    **{f"fmi2{io}{t}": values_op(f"fmi2{io}{t}")
       for io in ("Get", "Set") for t in ("Real", "Integer", "Boolean", "String")},
    "fmi2DoStep": _op("fmi2DoStep", t=comm_point, h=step_size, nsp=st.sampled_from([0, 1])),
    **{f"fmi2Get{t}Status": _op(f"fmi2Get{t}Status", kind=st.integers(-1, 5) | i32,
                                null_out=st.booleans())
       for t in ("", "Real", "Integer", "Boolean", "String")},
    "fmi2SetRealInputDerivatives": vr_list.flatmap(lambda v: _op(
        "fmi2SetRealInputDerivatives", vrs=st.just(v), n=_n_for(v),
        order=st.sampled_from([1, 1, 2, 0, -1, 99]) | i32, val=reals)),
    "fmi2GetRealOutputDerivatives": vr_list.flatmap(lambda v: _op(
        "fmi2GetRealOutputDerivatives", vrs=st.just(v), n=_n_for(v),
        order=st.sampled_from([1, 1, 2, 0, -1, 99]) | i32, val=reals)),
    "fmi2GetDirectionalDerivative": _op("fmi2GetDirectionalDerivative", unknowns=vr_list, knowns=vr_list),
    "fmi2GetFMUstate": _op("fmi2GetFMUstate", slot=st.sampled_from(["new", "new", "reuse", "null"]),
                           i=st.integers(0, 7)),
    "fmi2SetFMUstate": state_ref.map(lambda a: ["fmi2SetFMUstate", a]),
    "fmi2FreeFMUstate": st.fixed_dictionaries({
        "which": st.sampled_from(["state", "state", "null", "null_slot", "garbage", "zeroed"]),
        "i": st.integers(0, 7)}).map(lambda a: ["fmi2FreeFMUstate", a]),
    "fmi2SerializedFMUstateSize": st.tuples(state_ref, st.booleans()).map(
        lambda x: ["fmi2SerializedFMUstateSize", {**x[0], "null_out": x[1] and x[0]["which"] != "state"}]),
    "fmi2SerializeFMUstate": st.tuples(state_ref, st.sampled_from([0, 0, 0, -1, -8, 1, -1000]),
                                       st.booleans()).map(
        lambda x: ["fmi2SerializeFMUstate", {**x[0], "delta": x[1], "null_buf": x[2]}]),
    "fmi2DeSerializeFMUstate": blob.map(lambda a: ["fmi2DeSerializeFMUstate", a]),
    "fmi2Instantiate": st.just(["fmi2Instantiate", {"guid": "ok", "name": "ok", "callbacks": "ok",
                                                    "kind": 1, "logging": 1}]) | _op("fmi2Instantiate",
                           guid=st.sampled_from(["ok", "ok", "ok", "wrong", "null", "empty"]),
                           name=st.sampled_from(["ok", "ok", "ok", "empty", "null"]),
                           callbacks=st.sampled_from(["ok", "ok", "ok", "null", "no_logger"]),
                           kind=st.sampled_from([1, 1, 1, 0, 0, 7, -1]), logging=st.sampled_from([0, 1])),
    # model exchange
    **{f: st.just([f]) for f in ("fmi2EnterEventMode", "fmi2EnterContinuousTimeMode")},
    "fmi2NewDiscreteStates": _op("fmi2NewDiscreteStates", null_out=st.sampled_from([False, False, False, True])),
    "fmi2CompletedIntegratorStep": _op("fmi2CompletedIntegratorStep", nsp=st.sampled_from([0, 1]),
                                       null_enter=st.sampled_from([False] * 5 + [True]),
                                       null_term=st.sampled_from([False] * 5 + [True])),
    "fmi2SetTime": _op("fmi2SetTime", t=st.one_of(st.sampled_from(["cur", "cur+", "cur+", "back", "0"]), reals)),
    "fmi2SetContinuousStates": _op("fmi2SetContinuousStates", len=vec_len, null=null_vec, n=n_override,
                                   vals=st.lists(reals, min_size=1, max_size=6)),
    **{f: _op(f, len=vec_len, null=null_vec, n=n_override)
       for f in ("fmi2GetDerivatives", "fmi2GetEventIndicators", "fmi2GetContinuousStates",
                 "fmi2GetNominalsOfContinuousStates")},
}

# Chunks that reach the states where most calls are allowed more often than random calls would:
# initialization up to step complete, an FMU-state round trip, free and instantiate again, steps, a failing step.
SETUP = [["fmi2SetupExperiment", {"tol_def": 0, "tol": 0.0, "start": 0.0, "stop_def": 0, "stop": 0.0}],
         ["fmi2EnterInitializationMode"], ["fmi2ExitInitializationMode"]]
_last = {"which": "state", "i": -1}
ROUND_TRIP = [["fmi2GetFMUstate", {"slot": "new", "i": 0}],
              ["fmi2SerializedFMUstateSize", {**_last, "null_out": False}],
              ["fmi2SerializeFMUstate", {**_last, "delta": 0, "null_buf": False}],
              ["fmi2DeSerializeFMUstate", {"blob": "exact", "i": -1, "pos": 0, "bit": 0, "bytes": [],
                                           "null_out": False}],
              ["fmi2SetFMUstate", _last]]
# A huge input makes the state non-finite within a step: the documented move to the error state.
FAIL_STEP = [["fmi2SetReal", {"vrs": [["in", 0]], "n": None, "vals": [1e308]}],
             ["fmi2DoStep", {"t": "cur", "h": 1e-2, "nsp": 1}]]
REINSTANTIATE = [["fmi2FreeInstance"], ["fmi2Instantiate", {"guid": "ok", "name": "ok", "callbacks": "ok",
                                                            "kind": 1, "logging": 1}]]
# Model exchange: a sequence that starts with ME_INSTANTIATE drives a model-exchange instance.
ME_INSTANTIATE = [["fmi2Instantiate", {"guid": "ok", "name": "ok", "callbacks": "ok", "kind": 0, "logging": 1}]]
ME_SETUP = SETUP + [["fmi2EnterContinuousTimeMode"]]
_states = {"len": "nx", "null": False, "n": None}
# a solver's step: advance the time, set states near the current ones, read derivatives and
# indicators, complete the step; and an event iteration
ME_STEP = st.tuples(st.sampled_from(["cur+", "cur+", "back", "cur"]), st.lists(st.floats(-1, 1), min_size=1, max_size=4)).map(
    lambda x: [["fmi2SetTime", {"t": x[0]}], ["fmi2SetContinuousStates", {**_states, "vals": x[1]}],
               ["fmi2GetDerivatives", _states], ["fmi2GetEventIndicators", {**_states, "len": "ni"}],
               ["fmi2CompletedIntegratorStep", {"nsp": 1, "null_enter": False, "null_term": False}]])
ME_EVENT = [["fmi2EnterEventMode"], ["fmi2NewDiscreteStates", {"null_out": False}], ["fmi2EnterContinuousTimeMode"]]
# Rare: what ends or replaces the instance, and the two functions without an instance.
RARE = ("fmi2FreeInstance", "fmi2Instantiate", "fmi2GetTypesPlatform", "fmi2GetVersion")
_common = st.one_of(*(s for f, s in OPS.items() if f not in RARE)).map(lambda o: [o])
_chunks = {
    "call": _common,
    "rare": st.one_of(*(OPS[f] for f in RARE)).map(lambda o: [o]),
    "setup": st.just(SETUP),
    "round trip": st.integers(1, 5).map(lambda k: ROUND_TRIP[:k]),
    "reinstantiate": st.just(REINSTANTIATE + SETUP),
    "fail step": st.just(FAIL_STEP),
    "steps": st.tuples(st.integers(1, 4), st.sampled_from([1e-3, 1e-2, 1e-4])).map(
        lambda x: [["fmi2DoStep", {"t": "cur", "h": x[1], "nsp": 1}]] * x[0]),
    "me setup": st.just(ME_INSTANTIATE + ME_SETUP),
    "me step": ME_STEP,
    "me event": st.just(ME_EVENT),
}
# sampled_from weighs its (repeated) elements evenly: about 2/3 single random calls
_chunk = st.sampled_from(["call"] * 14 + ["rare", "setup", "setup", "round trip", "round trip",
                                          "reinstantiate", "fail step", "steps", "steps"]).flatmap(_chunks.get)
_me_chunk = st.sampled_from(["call"] * 14 + ["rare", "setup", "me setup", "round trip", "round trip",
                                             "me step", "me step", "me step", "me event"]).flatmap(_chunks.get)
# Half of the sequences drive a model-exchange instance (instantiated first, then up to ME_SETUP).
sequences = st.sampled_from(["cs", "me"]).flatmap(lambda kind: st.tuples(
    st.sampled_from(FMUS), st.sampled_from([3, 3, 3, 0, 1, 2] if kind == "cs" else [4, 4, 3, 0, 1]),
    st.integers(0, MAX_CALLS).flatmap(lambda n: st.lists(_chunk if kind == "cs" else _me_chunk,
                                                         min_size=n, max_size=n))).map(
    lambda x: (x[0], ((SETUP if kind == "cs" else ME_INSTANTIATE + ME_SETUP)[:x[1] + (kind == "me")]
                      + [o for chunk in x[2] for o in chunk])[:MAX_CALLS])))


def test_every_function_is_fuzzed():
    from hostile.fmi2 import ME_FUNCTIONS
    from exports import FMI2_CS_FUNCTIONS

    import fuzz_driver
    assert set(OPS) == FMI2_CS_FUNCTIONS | set(ME_FUNCTIONS)
    assert set(fuzz_driver.BUILDERS) == set(OPS) - {"fmi2FreeInstance", "fmi2Instantiate", "fmi2GetTypesPlatform",
                                                   "fmi2GetVersion"}


def _settings(f):
    f = settings(max_examples=EXAMPLES, deadline=None, derandomize=FUZZ_SEED is None, database=None,
                 suppress_health_check=list(HealthCheck), print_blob=True)(f)
    return seed(int(FUZZ_SEED))(f) if FUZZ_SEED is not None else f


@pytest.mark.parametrize("fmi", STANDARDS, ids=["fmi2", "fmi3"])
def test_fuzz(children, fmi):
    kids, totals = children

    @_settings
    @given(sequences)
    def check(example):
        model, ops = example
        r = kids[model, fmi].run(ops)
        totals.add(r)
        assert r["ok"], f"{model}: {r['detail']}\nreplay: {json.dumps(ops)}"

    check()


if KNOWN_BUGS:
    @pytest.mark.parametrize("name, model, ops, reason", KNOWN_BUGS, ids=[b[0] for b in KNOWN_BUGS])
    def test_known_bug(children, name, model, ops, reason, request):
        request.applymarker(pytest.mark.xfail(reason=reason, strict=True))
        kids, _ = children
        r = kids[model, 2].run(ops)
        assert r["ok"], f"{model}: {r['detail']}"
