"""The disturbance bound the theory asks for: L >= sup |Y| over the +-20 % box (eqs 22-24, 30).

In eq 22, phi = F(xi) + b u + Y with the controller's nominal F_n, b_n, so Y lumps the model error
and the matched disturbance: Y = F_p(xi) - F_n(xi) + (b_p - b_n) u + b_p d (F_p, b_p the plant's true
ones, xi the plant's normal form, which state feedback measures). With the law of eq 28 substituted
for u, s' = (b_p / b_n) (Y_L - beta sw(s)), where

    Y_L = (b_n / b_p) (c1 xi2 + c2 xi3 + c3 xi4 + F_p(xi)) - (c1 xi2 + c2 xi3 + c3 xi4 + F_n(xi)) + b_n d

does not depend on u or beta (Y_L = Y when b_p = b_n); eq 30's argument goes through with Y_L in
place of Y, so the theory needs L >= sup |Y_L| (beta = L + k, unclamped law). Its leading term near
rest, -b_n g (M_p L_p - M_n L_n) sin xi1 + b_n d, is ``mismatch``'s.

``bound`` takes the sup by sampling: the parameter box densely (its 32 corners and uniform draws of
M, L, K, I, J within +-20 %), |d| at its largest (0.05 N.m, the sign that adds), and the states that
nominal state feedback visits from x(0) (``nominal_trajectory``). It is the bound along that region,
not over every state a perturbed plant may reach (those swing further when they lose the sliding mode).
"""

import itertools

import numpy as np

from sfjrm_cosim.jobs.campaign import sampling
from sfjrm_cosim.jobs.campaign.mismatch import G, b
from sfjrm_cosim.masters.reference import CTRL_DEFAULTS
from sfjrm_cosim.masters.case import XI, Case
from sfjrm_cosim.masters.cosim import cosimulate

C = tuple(CTRL_DEFAULTS[c] for c in ("c1", "c2", "c3"))  # Table 2
REACHING_GAIN = CTRL_DEFAULTS["reaching_gain"]  # k of Table 2: beta = L + k
PLANT = ["M", "L", "K", "I", "J"]


def F(p, xi):
    """eq 21 with parameters p (numbers or arrays broadcasting against xi1, xi2, xi3)."""
    a = p["M"] * G * p["L"] / p["I"]
    return -a * np.sin(xi[0]) * (p["K"] / p["J"] - xi[1] ** 2) - (p["K"] / p["I"] + p["K"] / p["J"]
                                                                     + a * np.cos(xi[0])) * xi[2]


def lumped(p, xi, d, nominal=sampling.NOMINAL):
    """Y_L at plant parameters p, normal-form state xi = (xi1, xi2, xi3, xi4) and disturbance d [N.m]."""
    cx = C[0] * xi[1] + C[1] * xi[2] + C[2] * xi[3]
    bn = b(nominal)
    return bn / b(p) * (cx + F(p, xi)) - (cx + F(nominal, xi)) + bn * d


def box(n: int, seed: int = 0, nominal=sampling.NOMINAL, spread=sampling.RELATIVE_SPREAD):
    """Parameter sets of the box, as arrays by name: its 2^5 corners, then n uniform draws."""
    corners = np.array(list(itertools.product((1 - spread, 1 + spread), repeat=len(PLANT))))
    draws = np.random.default_rng(seed).uniform(1 - spread, 1 + spread, size=(n, len(PLANT)))
    factors = np.vstack([corners, draws])
    return {k: nominal[k] * factors[:, i] for i, k in enumerate(PLANT)}


def nominal_trajectory(dist, stop_time: float = 10.0, step: float = 1e-3, every: int = 10):
    """(t, xi) of nominal state feedback from x(0), every ``every``-th communication point."""
    r = cosimulate(Case(step=step, stop_time=stop_time, output_feedback=False,
                        plant_fmu=dist / "FlexibleJointPlant.fmu", controller_fmu=dist / "SmcHgoController.fmu"))
    return r.time[::every], np.array([r[x][::every] for x in XI])


def bound(t, xi, n: int = 20000, seed: int = 0, d_max: float = sampling.DISTURBANCE["d_amplitude"][1],
          chunk: int = 2000) -> dict:
    """sup |Y_L| over the box's samples x the states xi[:, j] (times t[j]) x |d| <= d_max, and where."""
    params = box(n, seed)
    best = {"sup": -np.inf}
    for lo in range(0, len(params["M"]), chunk):
        p = {k: v[lo:lo + chunk, None] for k, v in params.items()}
        y = np.abs(lumped(p, xi[:, None, :], 0.0)) + b(sampling.NOMINAL) * d_max
        i, j = np.unravel_index(int(np.argmax(y)), y.shape)
        if y[i, j] > best["sup"]:
            best = {"sup": float(y[i, j]), "params": {k: float(v[i, 0]) for k, v in p.items()},
                    "time": float(t[j]), "xi": [float(x) for x in xi[:, j]]}
    return {**best, "parameter_sets": len(params["M"]), "states": int(xi.shape[1]), "d_max": d_max,
            "method": (f"sampled: the +-{100 * sampling.RELATIVE_SPREAD:g} % box of M, L, K, I, J (its 32 "
                       f"corners and {n} uniform draws) x the {xi.shape[1]} states of nominal state feedback "
                       f"from x(0) over {t[-1]:g} s x |d| = {d_max:g} N.m")}
