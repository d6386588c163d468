"""Time spent inside the raw ctypes calls of an fmpy FMU2Slave, per FMI function and array length.

fmpy keeps the ctypes function objects of the loaded library in `slave._functions` and calls them
through `_call` (which then checks the status). `probe(slave, fmu_name)` replaces the entries the
co-simulation loop uses by `TimedCall`s: each call is timed with `time.perf_counter_ns` just around
the ctypes call, so an interval holds ctypes' conversion of the arguments and the result, the FMU's
own code, and about one call of the timer (`timer_overhead_ns`, subtracted in the totals), but not
fmpy's Python wrappers around it (building the ctypes arrays, the status check, the list of results).
`CtypesCost` times the same calls on empty C functions: what ctypes costs by itself.
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

PROBED = ("fmi2DoStep", "fmi2GetReal", "fmi2SetReal", "fmi2GetRealOutputDerivatives",
          "fmi2SetRealInputDerivatives")
# Functions whose third argument is the array length nvr.
WITH_LENGTH = {"fmi2GetReal", "fmi2SetReal", "fmi2GetRealOutputDerivatives", "fmi2SetRealInputDerivatives"}


def timer_overhead_ns(samples: int = 200_000) -> float:
    """Median of t1 - t0 for two back-to-back perf_counter_ns calls: what a timed interval adds."""
    clock = time.perf_counter_ns
    diffs = np.empty(samples, dtype=np.int64)
    for i in range(samples):
        t0 = clock()
        diffs[i] = clock() - t0
    return float(np.median(diffs))


class TimedCall:
    """Stands in for one ctypes function in fmpy's table; records the duration of every call."""

    def __init__(self, func, fmu: str, name: str, sink: defaultdict):
        self.func = func
        # fmpy's _call reads these from the function object.
        self.argnames, self.argtypes, self.restype = func.argnames, func.argtypes, func.restype
        self.fmu, self.name, self.sink = fmu, name, sink

    def __call__(self, *args):
        clock = time.perf_counter_ns
        t0 = clock()
        result = self.func(*args)
        t1 = clock()
        n = args[2] if self.name in WITH_LENGTH else None
        self.sink[(self.fmu, self.name, n)].append(t1 - t0)
        return result


def probe(slave, fmu: str, sink: defaultdict):
    """Time the ctypes calls of `slave` that the loop makes; durations go to sink[(fmu, function, n)]."""
    for name in PROBED:
        slave._functions[name] = TimedCall(slave._functions[name], fmu, name, sink)


def new_sink() -> defaultdict:
    return defaultdict(list)


NOOP_SOURCE = Path(__file__).resolve().parent / "c" / "noop_fmi.c"


def build_noop(build_dir: Path) -> Path:
    """Compile python/sfjrm_cosim/jobs/bench/c/noop_fmi.c (empty functions with the FMI signatures) into a shared library."""
    build_dir = Path(build_dir)
    build_dir.mkdir(parents=True, exist_ok=True)
    lib = build_dir / "libnoop_fmi.so"
    cmd = ["gcc", "-O2", "-shared", "-fPIC", "-Wall", "-Wextra", "-Werror", "-o", str(lib), str(NOOP_SOURCE)]
    if shutil.which("gcc") is None:
        raise RuntimeError("gcc is needed to build python/sfjrm_cosim/jobs/bench/c/noop_fmi.c (the ctypes calibration)")
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"`{' '.join(cmd)}` failed:\n{done.stderr}")
    return lib


class CtypesCost:
    """What ctypes alone costs per call: the empty C functions of `build_noop`, declared with the argument
    and result types fmpy gives the FMU's functions (taken from an fmpy slave), called with arguments of
    the same kinds and lengths as in the loop and timed the same way as `TimedCall`."""

    def __init__(self, lib: Path, slave):
        self.lib = ctypes.CDLL(str(lib))
        self.funcs = {}
        for name in PROBED:
            f = getattr(self.lib, name)
            template = slave._functions[name]
            f.argnames, f.argtypes, f.restype = template.argnames, template.argtypes, template.restype
            self.funcs[name] = f

    def arguments(self, name: str, n):
        component = 1  # fmpy passes the instance as a Python int; the empty functions never read it
        if name == "fmi2DoStep":
            return (component, 0.0, 1e-3, 1)
        vr = (ctypes.c_uint * n)(*range(n))
        values = (ctypes.c_double * n)()
        if name in ("fmi2GetReal", "fmi2SetReal"):
            return (component, vr, n, values)
        return (component, vr, n, (ctypes.c_int * n)(*([1] * n)), values)

    def ns(self, name: str, n, overhead: float, calls: int = 20_000) -> float:
        """Median ns per call of the empty function through a TimedCall, timer overhead subtracted."""
        sink = new_sink()
        timed, args = TimedCall(self.funcs[name], "noop", name, sink), self.arguments(name, n)
        for _ in range(calls):
            timed(*args)
        return float(np.median(sink[("noop", name, None if name not in WITH_LENGTH else n)])) - overhead
