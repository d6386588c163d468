"""What one controller setting does, measured in a Dask worker (the trajectories never leave it).

For a setting and the hardware: the estimate limits (``limits``: factor x the peaks of |xi_i| of
state feedback on the nominal model, in regulation and in tracking, at the hardware's step), then in
output feedback with the remedies, through the encoder:

- ``regulate``: the campaign's parameter sets from the paper's x(0), 10 s: the campaign's verdict
  (stabilized: max |theta1| over the last 1 s below 0.01 rad) and settling time, the RMS of the
  increments of u over the last 5 s, the fraction of the run at the clamp;
- ``scenarios``: the sensor study's two runs on its plant (K + U, disturbance 0.05 sin 2t):
  regulation measured over 5-10 s and the rest-to-rest move 0 -> 1 rad in 2 s measured over 0.5-6 s
  (`sensor_study.task.measures`).

A run that fails (an FMU error) is a failed row with its message; nothing here raises for it.
"""

from __future__ import annotations

import math

import numpy as np

from sfjrm_cosim.jobs.campaign import metrics as verdict
from sfjrm_cosim.jobs.campaign import sampling
from sfjrm_cosim.jobs.campaign.runner import fmu_file, run_case
from sfjrm_cosim.jobs.design import space
from sfjrm_cosim.jobs.design.hardware import Hardware
from sfjrm_cosim.masters.case import XI, Case
from sfjrm_cosim.metrics import clamp_fraction
from sfjrm_cosim.jobs.sensor_study import grid
from sfjrm_cosim.jobs.sensor_study.task import measures as window_measures

STOP_TIME = 10.0
DU_WINDOW = 5.0
"""s: the RMS of the increments of u of a regulation run is taken over its last 5 s (the settled loop)."""
FMUS = {"plant_fmu": "FlexibleJointPlant", "controller_fmu": "SmcHgoController", "sensor_fmu": "EncoderSensor"}


def control(s: dict, hw: Hardware, limits: dict | None = None) -> dict:
    """The controller's start values of setting ``s`` (output feedback with the remedies when ``limits``)."""
    out = {"eps": s["eps"], "disturbance_bound": s["disturbance_bound"], "boundary_layer": s["boundary_layer"],
           "u_max": hw.u_max, **space.surface(s["surface_pole"])}
    if limits is not None:
        out.update({"observer_init_from_y": True, **limits})
    return out


def _case(hw, blobs, *, output_feedback, ctrl, plant, stop_time, reference=None, noise_seed=0):
    files = {k: fmu_file(blobs[k], f"{FMUS[k]}.fmu") for k in FMUS if k in blobs}
    sensor = hw.sensor_values(noise_seed) if output_feedback else None
    return Case(step=hw.step, stop_time=stop_time, output_feedback=output_feedback, ctrl=ctrl, plant=plant,
                reference=reference, sensor=sensor, master="native", **files)


def scenario_plant(hw: Hardware, scenario: grid.Scenario) -> dict:
    """The sensor study's plant for ``scenario``, its stiffness error scaled to the uncertainty U."""
    plant = dict(scenario.plant)
    plant["K"] = sampling.NOMINAL["K"] * (1 + hw.uncertainty)
    return plant


def limits(s: dict, hw: Hardware, blobs: dict) -> dict | None:
    """xi_hat_limit1..4 of setting ``s``: limit_factor x the peaks of |xi_i| of state feedback on the
    nominal model over the regulation and the tracking scenario (None if either fails)."""
    peaks = np.zeros(4)
    for sc in grid.SCENARIOS:
        plant = {k: v for k, v in scenario_plant(hw, sc).items() if k not in dict(grid.PLANT)}
        r, _ = run_case(_case(hw, blobs, output_feedback=False, ctrl=control(s, hw), plant=plant,
                              stop_time=sc.stop_time, reference=sc.reference))
        if r is None:
            return None
        peaks = np.maximum(peaks, [float(np.abs(r[x]).max()) for x in XI])
    if not np.all(np.isfinite(peaks)):
        return None
    return {f"xi_hat_limit{i + 1}": s["limit_factor"] * float(p) for i, p in enumerate(peaks)}


def regulate(s: dict, hw: Hardware, limits_: dict, sets: list[dict], indices, noise_base: int, blobs: dict) -> list:
    """One row per parameter set: stabilized, settling_time, rms_du, clamp_fraction, peak_u, error."""
    rows = []
    ctrl = control(s, hw, limits_)
    for i, p in zip(indices, sets):
        r, error = run_case(_case(hw, blobs, output_feedback=True, ctrl=ctrl, plant=dict(p), stop_time=STOP_TIME,
                                  noise_seed=noise_base + i))
        row = {"index": i, "error": error}
        if r is None:
            row.update(stabilized=False, settling_time=math.inf, rms_du=math.inf, clamp_fraction=1.0,
                       peak_u=math.inf, final_theta1=math.inf)
        else:
            v = verdict.evaluate(r.time, r.theta1, r.u)
            last = r.time >= r.time[-1] - DU_WINDOW * (1 + 1e-9)
            finite = bool(np.all(np.isfinite(r.u)))
            row.update(stabilized=v["stabilized"], settling_time=v["settling_time"], peak_u=v["peak_u"],
                       final_theta1=v["final_theta1"],
                       rms_du=float(np.sqrt(np.mean(np.diff(r.u[last]) ** 2))) if finite else math.inf,
                       clamp_fraction=clamp_fraction(r.time, r.u, hw.u_max) if finite else 1.0)
            if not finite:
                row["error"] = "non-finite values"
        rows.append(row)
    return rows


def scenarios(s: dict, hw: Hardware, limits_: dict, noise_seed: int, blobs: dict) -> dict:
    """{scenario: its window measures, "usable" and "error"} for the sensor study's two scenarios."""
    out = {}
    ctrl = control(s, hw, limits_)
    for i, sc in enumerate(grid.SCENARIOS):
        r, error = run_case(_case(hw, blobs, output_feedback=True, ctrl=ctrl, plant=scenario_plant(hw, sc),
                                  stop_time=sc.stop_time, reference=sc.reference, noise_seed=noise_seed + i))
        m = window_measures(r, sc.window, hw.u_max) if r is not None else {}
        usable = bool(m) and all(math.isfinite(v) for v in m.values()) and m["max_error"] < 0.5
        out[sc.name] = {**m, "usable": usable, "error": error}
    return out


def evaluate(s: dict, hw: Hardware, sets: list[dict], noise_base: int, blobs: dict) -> dict:
    """Everything the search scores a setting by: its limits, its rows on ``sets`` and its scenarios."""
    lim = limits(s, hw, blobs)
    if lim is None:
        return {"setting": s, "limits": None, "rows": [], "scenarios": {}}
    return {"setting": s, "limits": lim, "rows": regulate(s, hw, lim, sets, range(len(sets)), noise_base, blobs),
            "scenarios": scenarios(s, hw, lim, noise_base + len(sets), blobs)}
