"""One run of the sensor study, as a Dask task: the loop of `grid` for one (scenario, sensor, eps),
with the measures taken over the scenario's window. A run that fails (an FMU error) is returned with
its message and NaN measures; it never raises. The FMUs arrive as bytes (see campaign.runner)."""

from __future__ import annotations

import math

import numpy as np

from sfjrm_cosim.jobs.campaign.runner import fmu_file, run_case
from sfjrm_cosim.masters.case import XI, Case
from sfjrm_cosim.jobs.sensor_study import grid

MEASURES = ["rms_error", "max_error", "rms_u", "rms_du", "clamp_fraction",
            *[f"rms_e{i}" for i in range(1, 5)], *[f"peak_e{i}" for i in range(1, 5)], "rms_y_error"]
"""Over the window: the RMS and peak of theta1 - r (r = 0 when regulating); of u and of its
increments u(t_k+1) - u(t_k) (what the motor sees as chatter); the fraction of the time at the clamp;
the RMS and peak of the estimation errors e_i = xi_i - xi_hat_i; the RMS of y - theta1 (the
measurement error the sensor made)."""


def measures(r, window, u_max: float) -> dict:
    t0, t1 = window
    w = (r.time >= t0 - 1e-12) & (r.time <= t1 + 1e-12)
    error = r.theta1[w] - r.theta1_ref[w]
    u = r.u[w]
    out = {
        "rms_error": float(np.sqrt(np.mean(error**2))),
        "max_error": float(np.abs(error).max()),
        "rms_u": float(np.sqrt(np.mean(u**2))),
        "rms_du": float(np.sqrt(np.mean(np.diff(u) ** 2))),
        "clamp_fraction": float(np.mean(np.abs(u) >= u_max * (1 - 1e-12))),
        "rms_y_error": float(np.sqrt(np.mean((r.y[w] - r.theta1[w]) ** 2))),
    }
    for i, x in enumerate(XI, start=1):
        e = r[x][w] - r[f"xi_hat{i}"][w]
        out[f"rms_e{i}"] = float(np.sqrt(np.mean(e**2)))
        out[f"peak_e{i}"] = float(np.abs(e).max())
    return out


def run(task: grid.Task, ctrl: dict, plant_fmu: bytes, controller_fmu: bytes, sensor_fmu: bytes,
        master: str = "native") -> dict:
    """The row of runs.csv for ``task``; ``ctrl``: the controller's start values besides eps; ``master``:
    "native" (the default) or "fmpy", the same rows."""
    scenario, sensor = grid.scenario(task.scenario), grid.sensor(task.sensor)
    ctrl = {**ctrl, "eps": task.eps}
    case = Case(step=grid.STEP, stop_time=scenario.stop_time, output_feedback=True, ctrl=ctrl,
                plant=dict(scenario.plant), reference=scenario.reference, sensor=sensor.values(task.seed),
                plant_fmu=fmu_file(plant_fmu, "FlexibleJointPlant.fmu"),
                controller_fmu=fmu_file(controller_fmu, "SmcHgoController.fmu"),
                sensor_fmu=fmu_file(sensor_fmu, "EncoderSensor.fmu"), master=master)
    row = {"index": task.index, "scenario": task.scenario, "sensor": task.sensor, "eps": task.eps,
           "noise_seed": task.seed}
    r, error = run_case(case)
    if r is None:
        row.update({m: math.nan for m in MEASURES})
        row["error"] = error
        return row
    row.update(measures(r, scenario.window, ctrl.get("u_max", 10.0)))
    finite = all(math.isfinite(row[m]) for m in MEASURES)
    row["error"] = "" if finite else "non-finite values"
    return row
