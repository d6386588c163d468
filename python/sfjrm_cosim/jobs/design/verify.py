"""Verification: a setting re-run on fresh parameter sets (another seed, never seen by the search)
and on the sensor study's two scenarios, with the Wilson 95 % interval of its stabilized fraction."""

from __future__ import annotations

import math

import numpy as np
from scipy.stats import binomtest

from sfjrm_cosim.jobs.campaign.driver import batches
from sfjrm_cosim.jobs.design import evaluate, objective
from sfjrm_cosim.jobs.design.hardware import Hardware


def wilson(k: int, n: int) -> list[float]:
    """The Wilson score 95 % interval of k successes in n."""
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    return [float(ci.low), float(ci.high)]


def _limits_task(s, hw, plant_fmu, controller_fmu, sensor_fmu):
    return evaluate.limits(s, hw, {"plant_fmu": plant_fmu, "controller_fmu": controller_fmu})


def _regulate_task(s, hw, limits, batch, noise_base, plant_fmu, controller_fmu, sensor_fmu):
    if limits is None:
        return []
    indices, sets = zip(*batch)
    return evaluate.regulate(s, hw, limits, list(sets), indices, noise_base,
                             {"plant_fmu": plant_fmu, "controller_fmu": controller_fmu, "sensor_fmu": sensor_fmu})


def _scenarios_task(s, hw, limits, noise_seed, plant_fmu, controller_fmu, sensor_fmu):
    if limits is None:
        return {}
    return evaluate.scenarios(s, hw, limits, noise_seed,
                              {"plant_fmu": plant_fmu, "controller_fmu": controller_fmu, "sensor_fmu": sensor_fmu})


def verify(client, fmus: dict, hw: Hardware, settings: dict[str, dict], sets: list[dict], noise_base: int,
           workers: int, bar=None) -> dict:
    """{label: the summary of setting on ``sets`` (``objective.summarize``) with its Wilson interval
    and its rows} for each labelled setting, all run on the client at once."""
    limits = {label: client.submit(_limits_task, s, hw, pure=False, **fmus) for label, s in settings.items()}
    parts = list(batches(list(enumerate(sets)), workers))
    jobs = {label: ([client.submit(_regulate_task, s, hw, limits[label], b, noise_base, pure=False, **fmus)
                     for b in parts],
                    client.submit(_scenarios_task, s, hw, limits[label], noise_base + len(sets), pure=False, **fmus))
            for label, s in settings.items()}
    out = {}
    for label, (regs, scen) in jobs.items():
        lim = limits[label].result()
        if lim is None:
            e = {"setting": settings[label], "limits": None, "rows": [], "scenarios": {}}
        else:
            rows = []
            for f, b in zip(regs, parts):
                rows += f.result()
                if bar is not None:
                    bar.update(len(b))
            e = {"setting": settings[label], "limits": lim, "rows": rows, "scenarios": scen.result()}
        m = objective.summarize(e, hw.u_max, evaluate.STOP_TIME)
        m["ci95"] = wilson(m["stabilized"], len(sets))
        m["rows"] = e["rows"]
        m["scenarios"] = e["scenarios"]
        out[label] = m
    return out


def holds(m: dict, fraction: float = 0.99) -> bool:
    """The verified setting stabilizes at least ``fraction`` of the sets and is quiet."""
    return m["quiet"] and m["fraction"] >= fraction


def settling_percentiles(rows) -> list[float]:
    """The 50th and 90th percentiles of the settling times (inf where more than that share never settles)."""
    if not rows:
        return [math.inf, math.inf]
    t = np.array([r["settling_time"] for r in rows], dtype=float)
    return [float(np.percentile(t, q, method="inverted_cdf")) for q in (50, 90)]
