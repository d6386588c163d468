"""Measures of a closed-loop trajectory, shared by the jobs: settling and convergence times,
chattering, differences between runs sampled at the same times."""

import numpy as np
from scipy.ndimage import uniform_filter1d

SETTLE_BAND = 1e-3  # rad: the paper job's settling band for theta1, 1 % of theta1(0)
REACHING_BAND = 0.05  # rad/s3: |s| at which the sliding phase starts (the default boundary layer)
HIGH_PASS_WINDOW = 0.05  # s: the moving average that the chattering's high-pass RMS takes off u


def settling_time(t, y, band):
    """First time after which |y| stays within band (t[0] if always, inf if not by the end)."""
    outside = np.nonzero(np.abs(y) > band)[0]
    if len(outside) == 0:
        return float(t[0])
    return float(t[outside[-1] + 1]) if outside[-1] + 1 < len(t) else np.inf


def first_time_within(t, y, band):
    """First time |y| <= band (inf if never): the reaching time of a sliding variable."""
    inside = np.nonzero(np.abs(y) <= band)[0]
    return float(t[inside[0]]) if len(inside) else np.inf


def total_variation_rate(t, u):
    """Total variation of u per second: sum |u[k+1] - u[k]| / (t[-1] - t[0]) [unit of u / s].

    A held (piecewise constant) u that switches between +-a at every sample of step h has 2 a / h;
    a smooth u of amplitude a and angular frequency w has 2 a w / pi."""
    return float(np.abs(np.diff(u)).sum() / (t[-1] - t[0]))


def high_pass_rms(t, u, window):
    """RMS of u minus its moving average over `window` seconds: the part of u faster than 1/window."""
    n = max(1, int(round(window / float(np.median(np.diff(t))))))
    return float(np.sqrt(np.mean((u - uniform_filter1d(u, n, mode="nearest")) ** 2)))


def max_difference(t_a, a, t_b, b):
    """max |a - b| over the times of a, b interpolated linearly there (inf if either is not finite)."""
    d = np.abs(a - np.interp(t_a, t_b, b))
    return float(d.max()) if np.all(np.isfinite(d)) else np.inf


def clamp_fraction(t, u, u_max, rel_tol=1e-9):
    """Fraction of the time u sits at the clamp, |u| >= u_max (1 - rel_tol): u is held over each step
    [t[k], t[k+1]], so each step counts with its length (the last point starts no step)."""
    t, u = np.asarray(t, dtype=float), np.asarray(u, dtype=float)
    dt = np.diff(t)
    at_clamp = np.abs(u[:-1]) >= u_max * (1 - rel_tol)
    return float(dt[at_clamp].sum() / (t[-1] - t[0]))


XI = ("xi1", "xi2", "xi3", "xi4")


def estimate_limits(sfc, factor=2.0):
    """The controller's xi_hat_limit1..4: factor times the peaks of |xi1..xi4| of a state-feedback
    run (a record array with those fields), the peaking remedy every job uses."""
    return {f"xi_hat_limit{i + 1}": factor * float(np.abs(sfc[x]).max()) for i, x in enumerate(XI)}


def chattering(r) -> dict:
    """Chattering of u over the sliding phase of a co-simulation's record array (from the first
    |s| <= REACHING_BAND to the end): its total variation per second and its high-pass RMS."""
    t_reach = first_time_within(r.time, r.s, REACHING_BAND)
    if not np.isfinite(t_reach) or t_reach >= r.time[-1] - 1e-9:
        return {"t_reach": np.inf, "tv_rate": np.nan, "hp_rms": np.nan}
    w = r.time >= t_reach
    return {"t_reach": t_reach, "tv_rate": total_variation_rate(r.time[w], r.u[w]),
            "hp_rms": high_pass_rms(r.time[w], r.u[w], HIGH_PASS_WINDOW)}
