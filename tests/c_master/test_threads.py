"""Concurrency: many instances of both FMUs stepped from several threads at once, through ctypes on the
packaged .so files (ctypes releases the GIL during each foreign call, so the FMU code really runs in
parallel). FMI 2.0 allows any one instance to be used from one thread at a time; instances must not
share mutable state, so that every closed loop gives bit-identical results whatever the threads do.

- 64 closed loops (plant theta1_start and controller eps spread over ranges), 0.5 s at h = 1e-4:
  run from 8 threads taking loops from a shared queue in chunks of steps (so that the steps of
  different loops interleave, and a loop moves between threads), and one after another in the main
  thread: the hashes of (theta1, u, xi_hat1..4) at every step are identical.
- The same while one thread drives its own instances through refused calls and a failed step (into
  the error state): the other loops are unaffected and log nothing.
- Model exchange: 64 closed loops of model-exchange instances (the same parameter spreads, output
  feedback), each integrated by its own fixed-step explicit RK4 over both FMUs' states (0.05 s at
  h = 1e-4; fmi2SetTime, fmi2SetContinuousStates, fmi2GetDerivatives at every stage,
  fmi2CompletedIntegratorStep at every step), from 8 threads as above and one after another: the
  hashes of (t, x, theta1, u) at every step are identical.
"""

import ctypes as C
import hashlib
import math
import queue
import struct
import threading
from concurrent.futures import ThreadPoolExecutor

import pytest

from fmu_binaries import unzip_both
from test_memory import unpacked

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
N_LOOPS = 64
N_THREADS = 8
STEP = 1e-4
N_STEPS = 5000  # 0.5 s
CHUNK = 125  # steps a thread does on one loop before putting it back in the queue
THETA1_START = [-0.3 + 0.6 * i / (N_LOOPS - 1) for i in range(N_LOOPS)]
EPS = [0.005 * 10 ** (i / (N_LOOPS - 1)) for i in range(N_LOOPS)]  # 0.005 .. 0.05

# The C API's types and signatures, declared once for the ctypes tests.
from hostile.fmi2 import ALLOC, FREE, LOGGER, SIGNATURES, STEP_FINISHED, Callbacks, c_vr  # noqa: E402

LIBC = C.CDLL(None)
LIBC.calloc.restype, LIBC.calloc.argtypes = C.c_void_p, [C.c_size_t, C.c_size_t]
LIBC.free.argtypes = [C.c_void_p]


class Log:
    """Every message of every instance: (instance, status, category, message). Thread-safe."""

    def __init__(self):
        self.lock = threading.Lock()
        self.entries = []
        self._logger = LOGGER(self._log)
        self._alloc = ALLOC(lambda n, size: LIBC.calloc(n, size))
        self._free = FREE(lambda p: LIBC.free(p))
        self.callbacks = Callbacks(self._logger, self._alloc, self._free, STEP_FINISHED(), None)

    def _log(self, _env, instance, status, category, message):
        with self.lock:
            self.entries.append(((instance or b"").decode(), status, (category or b"").decode(),
                                 (message or b"").decode("utf-8", "replace")))

    def of(self, name):
        with self.lock:
            return [e for e in self.entries if e[0] == name]


class Lib:
    def __init__(self, unzipped):
        self.md = unzipped
        self.dll = C.CDLL(str(unzipped.so))
        for name, (res, args) in SIGNATURES.items():
            f = getattr(self.dll, name)
            f.restype, f.argtypes = res, args
            setattr(self, name[4:], f)

    def vrs(self, *names):
        return (c_vr * len(names))(*(self.md.vr[n] for n in names))


def check(status, what, want=OK):
    assert status == want, f"{what} returned {status}, expected {want}"


class Pair:
    """A plant and a controller instance of one output-feedback closed loop, instantiated as fmi_type
    (1 co-simulation, 0 model exchange) under names and initialized: the experiment (stop_defined,
    stop_time), the start values theta1_start and eps, and the plant's theta1 as the controller's y
    before the controller leaves initialization mode. k counts the steps; hash records the run."""

    def __init__(self, plant, ctrl, log, names, fmi_type, experiment, theta1_start, eps):
        self.plant, self.ctrl, self.names = plant, ctrl, names
        self.p, self.c = (lib.Instantiate(name.encode(), fmi_type, lib.md.guid.encode(), lib.md.uri.encode(),
                                          C.byref(log.callbacks), 0, 0) for lib, name in zip((plant, ctrl), names))
        assert self.p and self.c, ("fmi2Instantiate returned NULL" if fmi_type == 1
                                   else "fmi2Instantiate(fmi2ModelExchange) returned NULL")
        self.vr_theta1, self.vr_tau, self.vr_y = plant.vrs("theta1"), plant.vrs("tau"), ctrl.vrs("y")
        self.k = 0
        self.hash = hashlib.sha256()
        for lib, inst, name, value in ((plant, self.p, "theta1_start", theta1_start), (ctrl, self.c, "eps", eps)):
            check(lib.SetupExperiment(inst, 0, 0.0, 0.0, *experiment), "fmi2SetupExperiment")
            check(lib.SetReal(inst, lib.vrs(name), 1, (C.c_double * 1)(value)), f"fmi2SetReal {name}")
            check(lib.EnterInitializationMode(inst), "fmi2EnterInitializationMode")
        theta1 = (C.c_double * 1)()
        check(plant.ExitInitializationMode(self.p), "fmi2ExitInitializationMode")
        check(plant.GetReal(self.p, self.vr_theta1, 1, theta1), "fmi2GetReal theta1")
        check(ctrl.SetReal(self.c, self.vr_y, 1, theta1), "fmi2SetReal y")
        check(ctrl.ExitInitializationMode(self.c), "fmi2ExitInitializationMode")

    def close(self):
        for lib, inst in ((self.plant, self.p), (self.ctrl, self.c)):
            lib.Terminate(inst)
            lib.FreeInstance(inst)


class Loop(Pair):
    """One plant and one controller instance in output-feedback closed loop (masters/cosim.py's order)."""

    def __init__(self, plant, ctrl, log, index, theta1_start, eps):
        stop = N_STEPS * STEP
        super().__init__(plant, ctrl, log, (f"plant{index}", f"ctrl{index}"), 1, (1, stop * (1 + 1e-12) + 1e-12),
                         theta1_start, eps)
        self.log = log
        self.vr_ctrl_out = ctrl.vrs("u", "xi_hat1", "xi_hat2", "xi_hat3", "xi_hat4")
        self.theta1 = (C.c_double * 1)()
        self.cout = (C.c_double * 5)()

    def exchange(self):
        check(self.plant.GetReal(self.p, self.vr_theta1, 1, self.theta1), "plant fmi2GetReal")
        check(self.ctrl.SetReal(self.c, self.vr_y, 1, self.theta1), "controller fmi2SetReal")
        check(self.ctrl.GetReal(self.c, self.vr_ctrl_out, 5, self.cout), "controller fmi2GetReal")
        check(self.plant.SetReal(self.p, self.vr_tau, 1, self.cout), "plant fmi2SetReal")
        self.hash.update(bytes(self.theta1))
        self.hash.update(bytes(self.cout))

    def advance(self, n):
        """Up to n steps; True when the loop has reached the stop time (and recorded its last point)."""
        for _ in range(min(n, N_STEPS - self.k)):
            self.exchange()
            t = self.k * STEP
            check(self.plant.DoStep(self.p, t, STEP, 1), f"{self.names[0]} fmi2DoStep at t={t}")
            check(self.ctrl.DoStep(self.c, t, STEP, 1), f"{self.names[1]} fmi2DoStep at t={t}")
            self.k += 1
        if self.k == N_STEPS:
            self.exchange()
            return True
        return False

    def result(self):
        return self.hash.hexdigest(), self.theta1[0], self.cout[0]


@pytest.fixture(scope="module")
def libs(request, tmp_path_factory):
    plant, ctrl = unpacked(request, tmp_path_factory, unzip_both, "thr_fmus")
    return Lib(plant), Lib(ctrl)


def make_loops(libs, log, tag):
    plant, ctrl = libs
    return [Loop(plant, ctrl, log, f"{tag}{i}", THETA1_START[i], EPS[i]) for i in range(N_LOOPS)]


def run_sequential(libs, log):
    loops = make_loops(libs, log, "seq")
    try:
        for loop in loops:
            while not loop.advance(N_STEPS):
                pass
        return [loop.result() for loop in loops]
    finally:
        for loop in loops:
            loop.close()


def run_threaded(libs, log, saboteur=None):
    """The loops stepped by N_THREADS workers sharing a queue; saboteur() runs as one more task."""
    loops = make_loops(libs, log, "thr")
    work = queue.Queue()
    for loop in loops:
        work.put(loop)
    done = []
    halfway = threading.Event()  # set when half of the loops have finished
    users = {}  # loop -> the set of threads that stepped it
    lock = threading.Lock()

    def worker():
        steps = 0
        while True:
            try:
                loop = work.get_nowait()
            except queue.Empty:
                return steps
            with lock:
                users.setdefault(id(loop), set()).add(threading.get_ident())
            finished = loop.advance(CHUNK)
            steps += CHUNK
            if finished:
                with lock:
                    done.append(loop)
                    if len(done) >= N_LOOPS // 2:
                        halfway.set()
            else:
                work.put(loop)

    try:
        with ThreadPoolExecutor(max_workers=N_THREADS + (saboteur is not None)) as pool:
            futures = [pool.submit(worker) for _ in range(N_THREADS)]
            bad = pool.submit(saboteur, halfway) if saboteur else None
            for f in futures:
                f.result()
            if bad:
                bad.result()
        assert len(done) == N_LOOPS
        # The loops did move between threads (otherwise the test shows less than it claims).
        assert sum(len(u) > 1 for u in users.values()) > 0
        return [loop.result() for loop in loops]
    finally:
        for loop in loops:
            loop.close()


@pytest.fixture(scope="module")
def sequential(libs):
    log = Log()
    results = run_sequential(libs, log)
    errors = [e for e in log.entries if e[1] >= ERROR]
    assert not errors, errors[:5]
    # Sanity: the parameters made the loops differ.
    assert len({r[0] for r in results}) == N_LOOPS
    assert all(math.isfinite(r[1]) and math.isfinite(r[2]) for r in results)
    return results


def test_threads_match_sequential(libs, sequential):
    log = Log()
    threaded = run_threaded(libs, log)
    assert not [e for e in log.entries if e[1] >= ERROR]
    mismatched = [i for i, (a, b) in enumerate(zip(threaded, sequential)) if a != b]
    assert not mismatched, f"loops {mismatched} differ between threaded and sequential runs"
    for (_, theta1_a, u_a), (_, theta1_b, u_b) in zip(threaded, sequential):
        assert struct.pack("<dd", theta1_a, u_a) == struct.pack("<dd", theta1_b, u_b)


def test_failing_instance_does_not_affect_others(libs, sequential):
    plant, ctrl = libs
    log = Log()
    outcome = {}

    def saboteur(halfway):
        """One thread's own instances, while the others step: refused calls (until half of the loops
        have finished), then a failed step into the error state."""
        name_p, name_c = b"bad_plant", b"bad_ctrl"
        p = plant.Instantiate(name_p, 1, plant.md.guid.encode(), plant.md.uri.encode(), C.byref(log.callbacks), 0, 0)
        c = ctrl.Instantiate(name_c, 1, ctrl.md.guid.encode(), ctrl.md.uri.encode(), C.byref(log.callbacks), 0, 0)
        assert p and c
        try:
            statuses = []
            while not halfway.is_set() or len(statuses) < 400:
                statuses.append(plant.DoStep(p, 0.0, STEP, 1))  # instantiated: not allowed
                statuses.append(ctrl.GetReal(c, (c_vr * 1)(ctrl.md.unknown_vr), 1, (C.c_double * 1)()))
            for lib, inst in ((plant, p), (ctrl, c)):
                check(lib.SetupExperiment(inst, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment")
                check(lib.EnterInitializationMode(inst), "fmi2EnterInitializationMode")
                check(lib.ExitInitializationMode(inst), "fmi2ExitInitializationMode")
            for _ in range(200):
                statuses.append(ctrl.SetReal(c, ctrl.vrs("y"), 1, (C.c_double * 1)(math.nan)))
                statuses.append(plant.DoStep(p, 1.0, STEP, 1))  # does not continue the previous step
                statuses.append(ctrl.DoStep(c, 0.0, -STEP, 1))  # negative step
            # A failed computation: a huge torque makes the plant's state non-finite.
            check(plant.SetReal(p, plant.vrs("tau"), 1, (C.c_double * 1)(1e308)), "fmi2SetReal tau")
            fail = plant.DoStep(p, 0.0, 1e-2, 1)
            after = plant.DoStep(p, 1e-2, 1e-2, 1)  # in the error state: refused
            outcome.update(statuses=statuses, fail=fail, after=after)
        finally:
            for lib, inst in ((plant, p), (ctrl, c)):
                lib.FreeInstance(inst)

    threaded = run_threaded(libs, log, saboteur)

    assert outcome["statuses"] and set(outcome["statuses"]) == {ERROR}, set(outcome["statuses"])
    assert outcome["fail"] == ERROR and outcome["after"] == ERROR, outcome
    assert log.of("bad_plant") and log.of("bad_ctrl")
    others = [e for e in log.entries if e[0] not in ("bad_plant", "bad_ctrl") and e[1] >= WARNING]
    assert not others, others[:5]
    mismatched = [i for i, (a, b) in enumerate(zip(threaded, sequential)) if a != b]
    assert not mismatched, f"loops {mismatched} changed while another thread's instance failed"


# --- model exchange ---------------------------------------------------------------------------------

ME_STEP = 1e-4
ME_STEPS = 500  # 0.05 s
ME_CHUNK = 25


class MeLoop(Pair):
    """A plant and a controller instantiated for model exchange, in output-feedback closed loop
    (plant theta1 -> controller y, controller u -> plant tau), integrated with classical RK4 of
    fixed step over the 8 continuous states of both."""

    def __init__(self, plant, ctrl, log, index, theta1_start, eps):
        super().__init__(plant, ctrl, log, (f"me_plant{index}", f"me_ctrl{index}"), 0, (0, 0.0), theta1_start, eps)
        self.np, self.nc = plant.md.nx, ctrl.md.nx
        self.vr_u = ctrl.vrs("u")
        self.buf = (C.c_double * max(self.np, self.nc))()
        self.one = (C.c_double * 1)()
        for lib, inst in ((plant, self.p), (ctrl, self.c)):
            check(lib.EnterContinuousTimeMode(inst), "fmi2EnterContinuousTimeMode")
        self.x = self.states()

    def states(self):
        out = []
        for lib, inst, n in ((self.plant, self.p, self.np), (self.ctrl, self.c, self.nc)):
            check(lib.GetContinuousStates(inst, self.buf, n), "fmi2GetContinuousStates")
            out += list(self.buf[:n])
        return out

    def rhs(self, t, x):
        """The closed loop's derivatives at (t, x); also (theta1, u) there."""
        P, Q = self.plant, self.ctrl
        for lib, inst, part in ((P, self.p, x[:self.np]), (Q, self.c, x[self.np:])):
            check(lib.SetTime(inst, t), f"fmi2SetTime({t})")
            check(lib.SetContinuousStates(inst, (C.c_double * len(part))(*part), len(part)), "fmi2SetContinuousStates")
        check(P.GetReal(self.p, self.vr_theta1, 1, self.one), "plant fmi2GetReal")
        theta1 = self.one[0]
        check(Q.SetReal(self.c, self.vr_y, 1, self.one), "controller fmi2SetReal y")
        check(Q.GetReal(self.c, self.vr_u, 1, self.one), "controller fmi2GetReal u")
        u = self.one[0]
        check(P.SetReal(self.p, self.vr_tau, 1, self.one), "plant fmi2SetReal tau")
        dx = []
        for lib, inst, n in ((P, self.p, self.np), (Q, self.c, self.nc)):
            check(lib.GetDerivatives(inst, self.buf, n), "fmi2GetDerivatives")
            dx += list(self.buf[:n])
        return dx, theta1, u

    def advance(self, n):
        """Up to n RK4 steps; True when the loop has reached the end."""
        h = ME_STEP
        enter, stop = C.c_int(), C.c_int()
        for _ in range(min(n, ME_STEPS - self.k)):
            t, x = self.k * h, self.x
            k1, theta1, u = self.rhs(t, x)
            k2, _, _ = self.rhs(t + h / 2, [a + h / 2 * b for a, b in zip(x, k1)])
            k3, _, _ = self.rhs(t + h / 2, [a + h / 2 * b for a, b in zip(x, k2)])
            k4, _, _ = self.rhs(t + h, [a + h * b for a, b in zip(x, k3)])
            self.x = [a + h / 6 * (b1 + 2 * b2 + 2 * b3 + b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)]
            self.k += 1
            self.rhs(self.k * h, self.x)  # the accepted point, as a solver sets it before completing
            for lib, inst in ((self.plant, self.p), (self.ctrl, self.c)):
                check(lib.CompletedIntegratorStep(inst, 1, C.byref(enter), C.byref(stop)), "fmi2CompletedIntegratorStep")
            self.hash.update(struct.pack(f"<{len(x) + 3}d", t, *x, theta1, u))
        return self.k == ME_STEPS

    def result(self):
        return self.hash.hexdigest(), self.x[0], self.x[self.np]


def make_me_loops(libs, log, tag):
    plant, ctrl = libs
    return [MeLoop(plant, ctrl, log, f"{tag}{i}", THETA1_START[i], EPS[i]) for i in range(N_LOOPS)]


def test_model_exchange_threads_match_sequential(libs):
    log = Log()
    seq_loops = make_me_loops(libs, log, "seq")
    try:
        for loop in seq_loops:
            while not loop.advance(ME_STEPS):
                pass
        sequential = [loop.result() for loop in seq_loops]
    finally:
        for loop in seq_loops:
            loop.close()
    assert not [e for e in log.entries if e[1] >= ERROR], log.entries[:5]
    assert len({r[0] for r in sequential}) == N_LOOPS
    assert all(math.isfinite(r[1]) and math.isfinite(r[2]) for r in sequential)

    loops = make_me_loops(libs, log, "thr")
    work = queue.Queue()
    for loop in loops:
        work.put(loop)
    users, lock = {}, threading.Lock()

    def worker():
        while True:
            try:
                loop = work.get_nowait()
            except queue.Empty:
                return
            with lock:
                users.setdefault(id(loop), set()).add(threading.get_ident())
            if not loop.advance(ME_CHUNK):
                work.put(loop)

    try:
        with ThreadPoolExecutor(max_workers=N_THREADS) as pool:
            for f in [pool.submit(worker) for _ in range(N_THREADS)]:
                f.result()
        threaded = [loop.result() for loop in loops]
    finally:
        for loop in loops:
            loop.close()
    assert sum(len(u) > 1 for u in users.values()) > 0, "no loop moved between threads"
    assert not [e for e in log.entries if e[1] >= ERROR], log.entries[:5]
    mismatched = [i for i, (a, b) in enumerate(zip(threaded, sequential)) if a != b]
    assert not mismatched, f"model-exchange loops {mismatched} differ between threaded and sequential runs"
