"""The sweep of one controller parameter (``--sweep disturbance_bound=5,10,...``): the campaign's
parameter sets (``sampling.draw(n, seed)``, the same for every value) co-simulated with each
controller at each value, plus the nominal plant (the controller's own model, no disturbance) for the
nominal settling time; one Dask task per (set, value, controller), all in one map (``driver.run``),
gathered in index order.

Per value and controller: the stabilized fraction (``report.fraction``: Clopper-Pearson 95 %), the
peak |u|, the time at the clamp, the chattering in the sliding phase and the nominal settling time
(``effort``), and the smallest value that stabilizes >= 99 % of the sets with the interval's lower
bound >= 95 %.
"""

import math

import numpy as np

from sfjrm_cosim.jobs.args import named, positive
from sfjrm_cosim.jobs.campaign import report, sampling
from sfjrm_cosim.jobs.campaign.theory import REACHING_GAIN
from sfjrm_cosim.masters.reference import CTRL_DEFAULTS, PLANT_DEFAULTS

SWEEPABLE = ("disturbance_bound",)  # L of eq 24: beta = disturbance_bound + reaching_gain
CONTROLLERS = ["sfc", "ofc_remedies", "ofc_remedies_eps0.001"]
DEFAULT_N = 1000  # 7 values x 3 controllers x 1000 sets, on the native master
STABILIZED = 0.99  # the smallest value needs this fraction stabilized...
LOWER = 0.95  # ...and this lower bound of its 95 % interval
NOMINAL_SET = {**sampling.NOMINAL, **{k: PLANT_DEFAULTS[k] for k in sampling.DISTURBANCE}}  # no disturbance
COLUMNS = ["final_theta1", "peak_theta1", "peak_u", "settling_time", "clamp_fraction", "hp_rms",
           "settling_time_paper", "stabilized", "error"]


def parse(text: str) -> tuple[str, list[float]]:
    """NAME=V1,V2,... -> (NAME, the values sorted); a ValueError names what is wrong."""
    name, values = named(text, "--sweep", "NAME=V1,V2,...", SWEEPABLE, "it can sweep")
    out = [positive(part, "--sweep", f"the values of {name}") for part in values.split(",")]
    return name, sorted(set(out))


def task_name(controller: str, name: str, value: float) -> str:
    return f"{controller} {name}={value:g}"


def configurations(base: dict, name: str, values) -> dict:
    """One configuration per (value, controller): the base configuration with ``name`` set to the value."""
    return {task_name(c, name, v): {**base[c], "ctrl": {**base[c]["ctrl"], name: v}, "controller": c, "value": v}
            for v in values for c in base}


def with_nominal(sets) -> list[dict]:
    """The drawn sets and, last, the nominal plant."""
    return [*sets, dict(NOMINAL_SET)]


def records(sets, rows, configs, name):
    """One record per (set, value, controller) of the drawn sets, and the nominal plant's, by task name."""
    drawn, nominal = [], {}
    for row in rows:
        cfg = configs[row["controller"]]
        if row["index"] == len(sets):
            nominal[row["controller"]] = row
            continue
        drawn.append({"index": row["index"], "controller": cfg["controller"], name: cfg["value"],
                      **sets[row["index"]], **{k: row[k] for k in COLUMNS}})
    return drawn, nominal


def _measured(values):
    return [v for v in values if v is not None and math.isfinite(v)]


def _median(values):
    v = _measured(values)
    return float(np.median(v)) if v else math.nan


def _mean(values):
    v = _measured(values)
    return float(np.mean(v)) if v else math.nan


def entry(rs, nominal_row, value) -> dict:
    """The measures of one controller at one value, over its runs ``rs``."""
    return {"value": value, **report.fraction(rs),
            "median_peak_u": float(np.median([r["peak_u"] for r in rs])),
            "max_peak_u": float(max(r["peak_u"] for r in rs)),
            "mean_clamp_fraction": _mean([r["clamp_fraction"] for r in rs]),
            "median_hp_rms": _median([r["hp_rms"] for r in rs]),
            "nominal_settling_time": nominal_row["settling_time_paper"]}


def holds(e, fraction=STABILIZED, lower=LOWER) -> bool:
    """The claim holds at this entry: its fraction is >= ``fraction`` and its interval's lower bound >= ``lower``."""
    return e["fraction"] >= fraction and e["ci95"][0] >= lower


def smallest(entries, fraction=STABILIZED, lower=LOWER):
    """The smallest value at which the claim holds (None if at none)."""
    ok = [e["value"] for e in entries if holds(e, fraction, lower)]
    return min(ok) if ok else None


def holding_range(entries):
    """(smallest value at which the claim holds, largest value before it fails again or None if it holds
    up to the last value, first value above the smallest at which it fails again or None); None if it
    holds at none."""
    entries = sorted(entries, key=lambda e: e["value"])
    low = smallest(entries)
    if low is None:
        return None
    above = [e for e in entries if e["value"] > low]
    again = next((e["value"] for e in above if not holds(e)), None)
    if again is None:
        return low, None, None
    return low, max(e["value"] for e in entries if low <= e["value"] < again), again


def loop_gain(config, value) -> float:
    """beta h / phi: how far the held u moves s over one step, relative to s, inside the boundary layer
    (above about 2 the sampled loop over-corrects s at every step: chattering set by the step h)."""
    phi = config["ctrl"].get("boundary_layer", CTRL_DEFAULTS["boundary_layer"])
    return (value + REACHING_GAIN) * config["step"] / phi if phi > 0 else math.inf


def resolution(n: int) -> dict:
    """What n sets resolve: the fewest stabilized at which the claim holds (None if none), its interval,
    and the half-width of the interval at half of the sets stabilized (the widest)."""
    def of(k):
        return report.fraction([{"stabilized": i < k, "error": ""} for i in range(n)])

    needed = next((of(k) for k in range(n + 1) if holds(of(k))), None)
    half = of(n // 2)["ci95"]
    return {"needed": needed and needed["stabilized"], "ci95_at_needed": needed and needed["ci95"],
            "half_width_at_half": (half[1] - half[0]) / 2}


def summarize(drawn, nominal, configs, name, values) -> dict:
    per = {}
    for controller in dict.fromkeys(c["controller"] for c in configs.values()):
        entries = [entry([r for r in drawn if r["controller"] == controller and r[name] == v],
                         nominal[task_name(controller, name, v)], v) for v in values]
        base = next(c for c in configs.values() if c["controller"] == controller)
        config = {k: base[k] for k in ("output_feedback", "step")} | {
            "ctrl": {k: v for k, v in base["ctrl"].items() if k != name}}
        per[controller] = {"config": config, "values": entries, "smallest": smallest(entries)}
    return {"parameter": name, "values": list(values), "criterion": report.criterion_text(),
            "target": {"fraction": STABILIZED, "ci95_low": LOWER}, "controllers": per}
