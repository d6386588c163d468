"""Time spent inside the raw ctypes calls of an fmpy FMU2Slave, per FMI function and array length.

fmpy keeps the ctypes function objects of the loaded library in `slave._functions` and calls them
through `_call` (which then checks the status). `probe(slave, fmu_name)` replaces the entries the
co-simulation loop uses by `TimedCall`s: each call is timed with `time.perf_counter_ns` just around
the ctypes call, so an interval holds ctypes' conversion of the arguments and the result, the FMU's
own code, and about one call of the timer (`timer_overhead_ns`, subtracted in the totals), but not
fmpy's Python wrappers around it (building the ctypes arrays, the status check, the list of results).
"""

from __future__ import annotations

import time
from collections import defaultdict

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
