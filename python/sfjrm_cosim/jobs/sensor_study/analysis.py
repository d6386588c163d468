"""The study's conclusions from its runs: the best eps per sensor and measure, and the comparison of the
estimation error with the high-gain observer's theory.

Theory. Driven by y = theta1 + n with a measurement error n of size sigma, the observer's error in
xi4 is bounded by about a eps + b sigma / eps^3: the model error (here the plant's +20 % stiffness and
its disturbance) is integrated through a chain whose gain falls as eps, and the gain alpha4 / eps^4
on y - xi_hat1 passes n to xi_hat4 divided by the observer's time scale eps once. Its minimum over
eps is at eps* = (3 b sigma / a)^(1/4): best eps ~ sigma^(1/4).

What is measured. For each noisy sensor, the eps minimizing the RMS of e4 over the window is found
on the grid and refined by the vertex of the parabola through log(rms e4) at the three grid points
around it, in log eps (the grid's minimum itself when it sits at an end of the grid). The exponent
is the slope of log(best eps) against log(sigma) over the noise sensors (least squares). The model
a eps + b sigma / eps^3 is also fitted to every noisy run at once (a, b >= 0; least squares on the
log of the RMS), and so is a eps + b sigma / eps^m with the power m free: its minimum
eps* = (m b sigma / a)^(1/(1+m)) is given for every sensor, the quantized ones at their
sigma = q / sqrt(12). The theory's 1 / eps^3 assumes a bounded measurement error acting on the
observer directly; here the error is a new sample every h = 1 ms, extrapolated between samples, so
the power m is measured rather than assumed.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from sfjrm_cosim.jobs.sensor_study import grid

CONTROL_MEASURES = {"rms_error": "RMS of theta1 - r", "rms_du": "RMS of the increments of u"}

CHATTER = 0.1
"""N.m: a loop whose u changes by more than this RMS from one 1 ms sample to the next (1 % of the
clamp) chatters: the motor sees a noise torque at the sample rate."""


def usable(row) -> bool:
    """A run that finished with finite values and kept the link within 0.5 rad of r over the window."""
    return not row["error"] and math.isfinite(row["max_error"]) and row["max_error"] < 0.5


def quiet(row) -> bool:
    """Usable, and u does not chatter."""
    return usable(row) and row["rms_du"] <= CHATTER


def table(rows, scenario: str, measure: str, keep=usable) -> np.ndarray:
    """measure[sensor, eps] for one scenario (NaN where the run is not kept: not usable by default)."""
    out = np.full((len(grid.SENSORS), len(grid.EPS)), np.nan)
    for row in rows:
        if row["scenario"] == scenario and keep(row):
            out[[s.name for s in grid.SENSORS].index(row["sensor"]), grid.EPS.index(row["eps"])] = row[measure]
    return out


def refined_minimum(eps: list[float], values: np.ndarray) -> float:
    """The eps of the smallest value, refined by a parabola in (log eps, log value) through the three
    points around it; NaN when no value is finite."""
    values = np.asarray(values, dtype=float)
    if not np.isfinite(values).any():
        return math.nan
    k = int(np.nanargmin(values))
    if k == 0 or k == len(eps) - 1 or not np.isfinite(values[k - 1 : k + 2]).all():
        return float(eps[k])
    x = np.log(eps[k - 1 : k + 2])
    y = np.log(values[k - 1 : k + 2])
    c2, c1, _ = np.polyfit(x, y, 2)
    if c2 <= 0:
        return float(eps[k])
    return float(math.exp(min(max(-c1 / (2 * c2), x.min()), x.max())))


def best_eps(rows, scenario: str, measure: str) -> dict[str, float]:
    """The grid eps with the smallest measure, per sensor, among the runs whose u does not chatter
    (NaN when there is none)."""
    t = table(rows, scenario, measure, keep=quiet)
    return {s.name: (float(grid.EPS[int(np.nanargmin(t[i]))]) if np.isfinite(t[i]).any() else math.nan)
            for i, s in enumerate(grid.SENSORS)}


def fit_error_model(rows, scenario: str, free_power: bool = False) -> dict:
    """a, b of rms_e4 ~ a eps + b sigma / eps^m over the noisy sensors' usable runs, m = 3 (the
    theory) or, with ``free_power``, fitted too."""
    eps, sigma, e4 = [], [], []
    for row in rows:
        s = grid.sensor(row["sensor"])
        if row["scenario"] == scenario and s.noise_std > 0 and usable(row):
            eps.append(row["eps"])
            sigma.append(s.noise_std)
            e4.append(row["rms_e4"])
    eps, sigma, e4 = map(np.asarray, (eps, sigma, e4))

    def residual(p):
        a, b = np.exp(p[:2])
        m = p[2] if free_power else 3.0
        return np.log(a * eps + b * sigma / eps**m) - np.log(e4)

    fit = least_squares(residual, x0=[0.0, 0.0, 3.0] if free_power else [0.0, 0.0])
    a, b = np.exp(fit.x[:2])
    m = float(fit.x[2]) if free_power else 3.0
    return {"a": float(a), "b": float(b), "m": m, "rms_log_residual": float(np.sqrt(np.mean(fit.fun**2))),
            "runs": int(eps.size)}


def theory(rows, scenario: str) -> dict:
    """The best eps for e4 per noisy sensor (refined), the exponent measured, and the model's fit."""
    t = table(rows, scenario, "rms_e4")
    best = {}
    for i, s in enumerate(grid.SENSORS):
        best[s.name] = refined_minimum(grid.EPS, t[i])
    sigmas = np.array([s.noise_std for s in grid.NOISE_SENSORS])
    measured = np.array([best[s.name] for s in grid.NOISE_SENSORS])
    ok = np.isfinite(measured)
    exponent = float(np.polyfit(np.log(sigmas[ok]), np.log(measured[ok]), 1)[0]) if ok.sum() >= 2 else math.nan
    # The slope between consecutive noise levels: where the law holds, each is the same.
    local = [float(np.log(measured[i + 1] / measured[i]) / np.log(sigmas[i + 1] / sigmas[i]))
             for i in range(len(sigmas) - 1)]
    model = fit_error_model(rows, scenario)
    free = fit_error_model(rows, scenario, free_power=True)
    m = free["m"]
    # d/d eps (a eps + b sigma eps^-m) = 0 at eps* = (m b sigma / a)^(1 / (1 + m)).
    predicted = {s.name: ((m * free["b"] * s.noise_equivalent / free["a"]) ** (1 / (1 + m)) if s.noise_equivalent
                          else math.nan) for s in grid.SENSORS}
    return {"best_e4": best, "exponent": exponent, "local_exponents": local, "model": model, "free": free,
            "predicted": predicted}
