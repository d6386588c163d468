"""Which communication step to use for which eps: the closed loop (output feedback, the paper's
defaults, 10 s) co-simulated at decreasing steps for each reconstruction of y, against the
independent continuous-time reference (python/sfjrm_cosim/masters/reference.py, Radau rtol 1e-10). Writes
results/step_table.md: the error grid and the largest step whose theta1 stays within the tolerance."""

import math
import time
from pathlib import Path

import numpy as np

from sfjrm_cosim.masters.reference import loop_spec, solve
from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate
from sfjrm_cosim.provenance import Origin

STEPS = [1e-2, 5e-3, 2e-3, 1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5]
RECONSTRUCTIONS = {
    "hold (order 0)": dict(ctrl={"y_extrapolation_order": 0}),
    "extrapolation order 1": dict(ctrl={"y_extrapolation_order": 1}),
    "extrapolation order 2": dict(ctrl={"y_extrapolation_order": 2}),
    "extrapolation order 3 (default)": dict(ctrl={"y_extrapolation_order": 3}),
    "plant derivatives (orders 1..3)": dict(derivatives=True),
}
ORDER = {"hold (order 0)": 0, "extrapolation order 1": 1, "extrapolation order 2": 2,
         "extrapolation order 3 (default)": 3, "plant derivatives (orders 1..3)": 3}


def error(case: Case, reference) -> float:
    try:
        r = cosimulate(case)
    except Exception:  # noqa: BLE001 - a step the FMU refuses (non-finite state) counts as divergence
        return math.inf
    e = np.abs(r.theta1 - reference(r.time).theta1).max()
    return float(e) if np.isfinite(e) else math.inf


def run(out: Path, tolerance: float, eps_values, stop_time: float, origin: Origin | None = None):
    origin = Origin.of(origin, "step-table")
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        "# Communication step versus eps",
        "",
        "",  # the line with the command and its wall time, once the table is done
        "",
        f"Output feedback, the paper's defaults (clamp +-10 N.m, observer from 0), {stop_time:g} s; "
        "max |theta1 - theta1_ref| over the communication points, against the continuous-time reference "
        "(Radau, rtol 1e-10). Steps are scanned from large to small and the scan stops after two steps "
        f"within {tolerance:g} rad. 'inf': the loop ran away (or a step failed). "
        "'trusted' is the step above which the controller warns: 0.1 eps^(4/(p+2)).",
        "",
    ]
    summary = ["| eps | reconstruction | largest step within tolerance | trusted (warning above) |", "|---|---|---|---|"]
    for eps in eps_values:
        t0 = time.perf_counter()
        reference = solve(loop_spec(ctrl={"eps": eps}, stop_time=stop_time))
        lines.append(f"## eps = {eps:g} (reference: {time.perf_counter() - t0:.1f} s)")
        lines.append("")
        lines.append("| reconstruction | " + " | ".join(f"h = {h:g}" for h in STEPS) + " |")
        lines.append("|---|" + "---|" * len(STEPS))
        for name, kw in RECONSTRUCTIONS.items():
            errors, good = {}, 0
            for h in STEPS:
                ctrl = {"eps": eps, **kw.get("ctrl", {})}
                errors[h] = error(Case(step=h, stop_time=stop_time, ctrl=ctrl, derivatives=kw.get("derivatives", False)), reference)
                good = good + 1 if errors[h] <= tolerance else 0
                if good == 2:
                    break
            cells = [f"{errors[h]:.2e}" if h in errors else "" for h in STEPS]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
            ok = [h for h in STEPS if h in errors and all(errors[k] <= tolerance for k in errors if k <= h)]
            largest = f"{max(ok):g} s" if ok else f"none >= {STEPS[-1]:g} s"
            trusted = 0.1 * eps ** (4.0 / (ORDER[name] + 2))
            summary.append(f"| {eps:g} | {name} | {largest} | {trusted:.2g} s |")
            print(f"eps {eps:g}, {name}: largest step within {tolerance:g} rad: {largest}; trusted {trusted:.2g} s", flush=True)
        lines.append("")
    lines[2] = origin.line() + "."
    header = 6  # title, blank, command, blank, paragraph, blank
    text = "\n".join(lines[:header] + ["## Summary", ""] + summary + [""] + lines[header:]) + "\n"
    path = out / "step_table.md"
    path.write_text(text)
    print(f"wrote {path}")
