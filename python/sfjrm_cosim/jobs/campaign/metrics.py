"""The stabilized criterion and the metrics of one run.

A run is stabilized when it completed without an FMU error, every recorded value is finite, and
max |theta1| over the last ``window`` seconds is below ``band`` (default: 0.01 rad over the last 1 s).
Settling time: the first time after which |theta1| stays below ``band`` (inf if it never does).
"""

import math

import numpy as np

from sfjrm_cosim.metrics import settling_time

BAND = 0.01
WINDOW = 1.0


def evaluate(t, theta1, u, band=BAND, window=WINDOW):
    """The metrics and the verdict of one trace (arrays over the communication points)."""
    t, theta1, u = (np.asarray(a, dtype=float) for a in (t, theta1, u))
    finite = bool(np.all(np.isfinite(theta1)) and np.all(np.isfinite(u)))
    last = t >= t[-1] - window * (1 + 1e-9)  # the last second, its first point included
    final = float(np.max(np.abs(theta1[last]))) if finite else math.inf
    return {
        "final_theta1": final,
        "peak_theta1": float(np.max(np.abs(theta1))) if finite else math.inf,
        "peak_u": float(np.max(np.abs(u))) if finite else math.inf,
        "settling_time": settling_time(t, theta1, band) if finite else math.inf,
        "stabilized": finite and final < band,
    }


def failed():
    """The metrics of a run that did not complete."""
    return {"final_theta1": math.inf, "peak_theta1": math.inf, "peak_u": math.inf,
            "settling_time": math.inf, "stabilized": False}
