"""How a setting is judged, in this order:

1. **quiet**: u does not chatter and rarely sits at the clamp. The RMS of the increments of u per
   sample is at most ``MAX_DU`` (1 %) of u_max in both scenarios of the sensor study and, as a median,
   over the last 5 s of the parameter sets' runs; the fraction of time at the clamp is at most
   ``MAX_CLAMP`` (1 %) in both scenarios' windows and, as a mean, over the sets' runs; both scenario
   runs finish with the link within 0.5 rad of r.
2. the **fraction of parameter sets stabilized** (the campaign's criterion);
3. then the median **regulation settling time** of the sets (into the campaign's 0.01 rad) and the
   **RMS tracking error** of the rest-to-rest move.

``score`` turns that order into one number to minimize: a quiet setting scores 1 - fraction plus at
most half of one set's worth (1 / 2 n) for settling and tracking, so a setting that stabilizes one
more set always wins (a quiet setting scores at most 1 + 1 / 2n); a setting that is not quiet scores
above 2, less the more sets it stabilizes and the smaller its violation.
"""

from __future__ import annotations

import math

import numpy as np

MAX_DU = 0.01
"""RMS of the increments of u per sample, as a fraction of u_max (the sensor study's chatter limit)."""
MAX_CLAMP = 0.01
"""Fraction of the time at the clamp."""
TRACKING_SCALE = 0.1
"""rad: the RMS tracking error that counts as the secondary term's worst."""


def summarize(e: dict, u_max: float, stop_time: float = 10.0) -> dict:
    """The measures of an evaluation (``evaluate.evaluate``'s result) and its score."""
    rows, sc = e["rows"], e["scenarios"]
    n = len(rows)
    if e["limits"] is None or not rows:
        return {"setting": e["setting"], "sets": n, "stabilized": 0, "fraction": 0.0, "quiet": False,
                "violation": math.inf, "score": 3.0, "failed": "the state-feedback loop that sets the limits failed"}
    k = sum(r["stabilized"] for r in rows)
    track, reg = sc["tracking"], sc["regulation"]
    out = {
        "setting": e["setting"], "sets": n, "stabilized": k, "fraction": k / n,
        "settling_time": float(np.median([r["settling_time"] for r in rows])),
        "rms_du": float(np.median([r["rms_du"] for r in rows])),
        "clamp_fraction": float(np.mean([r["clamp_fraction"] for r in rows])),
        "failed_runs": sum(bool(r["error"]) for r in rows),
        "tracking_rms_error": track.get("rms_error", math.inf) if track["usable"] else math.inf,
        "tracking_rms_du": track.get("rms_du", math.inf) if track["usable"] else math.inf,
        "tracking_clamp_fraction": track.get("clamp_fraction", 1.0) if track["usable"] else 1.0,
        "regulation_rms_du": reg.get("rms_du", math.inf) if reg["usable"] else math.inf,
        "regulation_clamp_fraction": reg.get("clamp_fraction", 1.0) if reg["usable"] else 1.0,
        "limits": e["limits"],
    }
    out["violation"] = violation(out, u_max)
    out["quiet"] = out["violation"] == 0
    out["score"] = score(out, stop_time)
    return out


def violation(m: dict, u_max: float) -> float:
    """0 for a quiet setting; else the sum of how far each measure exceeds its limit, relative to it."""
    du = [m["rms_du"], m["tracking_rms_du"], m["regulation_rms_du"]]
    clamp = [m["clamp_fraction"], m["tracking_clamp_fraction"], m["regulation_clamp_fraction"]]
    v = sum(max(0.0, d / (MAX_DU * u_max) - 1) for d in du) + sum(max(0.0, c / MAX_CLAMP - 1) for c in clamp)
    return v if math.isfinite(v) else math.inf


def score(m: dict, stop_time: float = 10.0) -> float:
    """Lower is better: see the module's docstring."""
    f = m["fraction"]
    if m["violation"] > 0:
        return 2.0 + 0.5 * (1 - f) + 0.5 * (math.tanh(m["violation"]) if math.isfinite(m["violation"]) else 1.0)
    settle = min(1.0, m["settling_time"] / stop_time) if math.isfinite(m["settling_time"]) else 1.0
    track = min(1.0, m["tracking_rms_error"] / TRACKING_SCALE)
    return (1 - f) + (settle + track) / (4 * m["sets"])


def pareto(points: list[dict]) -> list[int]:
    """The indices of the quiet points no other quiet point beats on all of: fraction stabilized
    (higher), tracking RMS error and RMS du (lower)."""
    quiet = [i for i, p in enumerate(points) if p["quiet"]]

    def beats(a, b):
        ge = (a["fraction"] >= b["fraction"] and a["tracking_rms_error"] <= b["tracking_rms_error"]
              and a["rms_du"] <= b["rms_du"])
        gt = (a["fraction"] > b["fraction"] or a["tracking_rms_error"] < b["tracking_rms_error"]
              or a["rms_du"] < b["rms_du"])
        return ge and gt

    return [i for i in quiet if not any(beats(points[j], points[i]) for j in quiet if j != i)]
