"""Closed-loop accuracy: FlexibleJointPlant + SmcHgoController co-simulated by sfjrm_cosim.masters.cosim against the
independent continuous-time reference of masters/reference.py (plant eqs 3-6, SMC eqs 25/28 with
sat and the clamp, high-gain observer eqs 35-38; Radau at rtol 1e-10, piecewise smooth).

The measure is max |theta1_cosim - theta1_ref| over all communication points of the run.

What limits the accuracy. The controller holds u over each communication step (sampled data): the
plant sees u(t_k) instead of u(t), on average a delay of h/2, which costs a first-order error C h in
the loop, whatever the reconstruction of y. On top, the observer sees y reconstructed over the step;
holding y biases xi_hat4 by about alpha4 h^2 y' / (12 eps^4) (spec, "Coupling"), which grows without
bound as eps shrinks at fixed h (the loop runs away), while polynomial extrapolation of order p is
trusted for h << eps^(4/(p+2)). The reference's own error is far below every bound here: it agrees
with a naive integration of the same equations to 1e-5 rad (test_reference_matches_plain_integration)
and with itself at rtol 1e-8 to about 1e-7 rad.

Run the case of your choice with the options of conftest.py, e.g.
    pytest tests/masters/test_closed_loop.py -k cli --ctrl eps=0.001 --cl-step 1e-4
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sfjrm_cosim.masters import reference as ref
from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate

REPO = Path(__file__).resolve().parents[2]
STOP = 10.0

XI_HAT_LIMITS = {"xi_hat_limit1": 0.8, "xi_hat_limit2": 1.25, "xi_hat_limit3": 4.0, "xi_hat_limit4": 9.5}
"""About twice the largest |xi_i| of the state-feedback loop from the paper's x(0) (reference:
0.402 rad, 0.616 rad/s, 2.02 rad/s2, 4.69 rad/s3), rounded; checked by
test_xi_hat_limits_are_about_twice_the_state_feedback_ranges."""

PEAKING_REMEDIES = {"observer_init_from_y": True, **XI_HAT_LIMITS}

MISMATCH = {"K": 0.36, "d_amplitude": 0.05, "d_frequency": 2.0}
"""Plant only: joint stiffness +20 % (the paper's bound on parameter errors) and a 0.05 N.m matched
disturbance torque at 2 rad/s (alone, Y = b d = 4.5 <= disturbance_bound 5 with the plant's b = 90)."""

MISMATCH_HEAVY = {"K": 0.36, "M": 1.1, "d_amplitude": 0.05, "d_frequency": 2.0}
"""Plant only: also the link mass +10 %. The matched uncertainty then includes
(M g L / I)(K / J) sin(xi1) off by about 235 sin(xi1) rad/s4, far above beta = 15: neither loop is
stabilized (in the reference the link swings out after about 2 s and ends at 9.4 rad in state feedback,
16.7 rad in output feedback, at 10 s), and there trajectories that start O(h) apart separate fast.
Compared over 0..2 s only, where the difference still measures the co-simulation, not the conditioning."""


# --- running and comparing --------------------------------------------------------------------------

@pytest.fixture(scope="session")
def fmus(request):
    dist = Path(request.config.getoption("--dist-dir")).resolve()
    paths = {"plant_fmu": dist / "FlexibleJointPlant.fmu", "controller_fmu": dist / "SmcHgoController.fmu"}
    for path in paths.values():
        if not path.is_file():
            pytest.fail(f"{path} does not exist: run `cargo xtask dist` in {REPO} first", pytrace=False)
    return paths


def make_case(fmus, step, stop_time=STOP, output_feedback=True, derivatives=False, plant=None, ctrl=None):
    return Case(step=step, stop_time=stop_time, output_feedback=output_feedback, derivatives=derivatives,
                plant=dict(plant or {}), ctrl=dict(ctrl or {}), **fmus)


def reference_for(case: Case) -> ref.Solution:
    """The continuous loop with the same plant, controller and stop time (cached for the session)."""
    return ref.cached(ref.loop_spec(case.plant, {"output_feedback": case.output_feedback, **case.ctrl},
                                    case.stop_time))


def _key(case: Case):
    return (case.step, case.stop_time, case.output_feedback, case.derivatives, tuple(sorted(case.plant.items())),
            tuple(sorted(case.ctrl.items())), str(case.plant_fmu), str(case.controller_fmu))


_cases: dict = {}


@lru_cache(maxsize=32)
def _cosimulate(key):
    result = cosimulate(_cases[key])
    return result.time.copy(), result.theta1.copy()


@dataclass
class Comparison:
    case: Case
    time: np.ndarray
    theta1: np.ndarray
    theta1_ref: np.ndarray
    reference: ref.Solution

    @property
    def error(self):
        return np.abs(self.theta1 - self.theta1_ref)

    @property
    def max(self):
        return float(np.max(self.error))

    @property
    def t_max(self):
        return float(self.time[int(np.argmax(self.error))])

    def describe(self):
        c = self.case
        what = "OFC" if c.output_feedback else "SFC"
        i = int(np.argmax(self.error))
        return (f"{what} h={c.step:g} 0..{c.stop_time:g} s plant={c.plant} ctrl={c.ctrl}"
                f"{' +derivatives' if c.derivatives else ''}: max|theta1 - ref| = {self.max:.3e} rad at "
                f"t = {self.t_max:.4f} s (cosim {self.theta1[i]:.5f}, ref {self.theta1_ref[i]:.5f}); "
                f"max|theta1| cosim {np.max(np.abs(self.theta1)):.4g}, ref {np.max(np.abs(self.theta1_ref)):.4g}; "
                f"reference: {self.reference.summary()}")


def compare(case: Case) -> Comparison:
    sol = reference_for(case)  # first: it rejects parameters it does not model
    key = _key(case)
    _cases[key] = case
    t, theta1 = _cosimulate(key)
    cmp = Comparison(case, t, theta1, sol.theta1(t), sol)
    print(cmp.describe())
    return cmp


def assert_within(cmp: Comparison, tol: float):
    assert np.all(np.isfinite(cmp.theta1)), f"non-finite theta1 in the co-simulation: {cmp.describe()}"
    assert cmp.max <= tol, f"{cmp.describe()} > {tol:g} rad"


# --- the reference itself -----------------------------------------------------------------------------

def plain_loop(spec: ref.LoopSpec, rtol=1e-7):
    """The same loop integrated the naive way, as a check of the reference: raw xi_hat variables, np.clip
    for sat, the clamp and the estimate limits, one Radau run over the whole interval (no events)."""
    p, c = spec.plant_params(), spec.ctrl_params()
    a, kI, kJ, J = p["M"] * p["g"] * p["L"] / p["I"], p["K"] / p["I"], p["K"] / p["J"], p["J"]
    an, kIn, kJn = c["M"] * c["g"] * c["L"] / c["I"], c["K"] / c["I"], c["K"] / c["J"]
    bn = c["K"] / (c["I"] * c["J"])
    beta, phi, eps = c["disturbance_bound"] + c["reaching_gain"], c["boundary_layer"], c["eps"]
    H = [c[f"alpha{i}"] / eps**i for i in range(1, 5)]
    lim = [c[f"xi_hat_limit{i}"] for i in range(1, 5)]

    def F(x):
        return -an * math.sin(x[0]) * (kJn - x[1] ** 2) - (kIn + kJn + an * math.cos(x[0])) * x[2]

    def f(t, w):
        z, xh = w[:4], w[4:]
        if c["output_feedback"]:
            x = [float(np.clip(v, -L, L)) if L > 0 else v for v, L in zip(xh, lim)]
        else:
            x = [z[0], z[1], -a * math.sin(z[0]) - kI * (z[0] - z[2]), -a * math.cos(z[0]) * z[1] - kI * (z[1] - z[3])]
        s = c["c1"] * x[0] + c["c2"] * x[1] + c["c3"] * x[2] + x[3]
        u = (-c["c1"] * x[1] - c["c2"] * x[2] - c["c3"] * x[3] - F(x) - beta * float(np.clip(s / phi, -1, 1))) / bn
        if c["saturate"]:
            u = float(np.clip(u, -c["u_max"], c["u_max"]))
        d = p["d_amplitude"] * math.sin(p["d_frequency"] * t)
        e = z[0] - xh[0]
        return [z[1], -a * math.sin(z[0]) - kI * (z[0] - z[2]), z[3], kJ * (z[0] - z[2]) + (u + d) / J,
                xh[1] + H[0] * e, xh[2] + H[1] * e, xh[3] + H[2] * e, F(xh) + bn * u + H[3] * e]

    z0 = [p["theta1_start"], p["omega1_start"], p["theta2_start"], p["omega2_start"]]
    xh0 = [z0[0] if c["observer_init_from_y"] else c["xi_hat1_start"]] + [c[f"xi_hat{i}_start"] for i in (2, 3, 4)]
    r = solve_ivp(f, (0.0, spec.stop_time), z0 + xh0, method="Radau", rtol=rtol, atol=rtol * 1e-2, dense_output=True)
    assert r.success, r.message
    return r.sol


@pytest.mark.parametrize("plant, ctrl", [
    pytest.param({}, {"eps": 0.1}, id="ofc-eps0.1"),
    pytest.param({}, {"eps": 0.01, **PEAKING_REMEDIES}, id="ofc-eps0.01-limits"),
    pytest.param(MISMATCH, {"output_feedback": False}, id="sfc-mismatch"),
])
def test_reference_matches_plain_integration(plant, ctrl):
    """The piecewise-smooth reference (branch logic, eta variables, restarts) against a naive Radau run.

    1e-5 rad: the naive run at rtol 1e-7 is itself off by up to about 1e-6 rad (it steps across the
    kinks); an event fired in the wrong direction or a wrong branch on any piece is off by far more."""
    spec = ref.loop_spec(plant, ctrl, STOP)
    sol = ref.cached(spec)
    t = np.linspace(0.0, STOP, 20001)
    err = np.abs(sol.theta1(t) - plain_loop(spec)(t)[0])
    print(f"{plant} {ctrl}: max |reference - plain| = {err.max():.2e} rad; reference: {sol.summary()}")
    assert err.max() <= 1e-5, f"at t = {t[np.argmax(err)]:.4f} s: {err.max():.3e} rad"


def test_reference_refuses_what_it_does_not_model():
    with pytest.raises(ValueError, match="sgn"):
        ref.solve(ref.loop_spec({}, {"boundary_layer": 0.0}, 1.0))
    with pytest.raises(KeyError, match="epsilon"):
        ref.loop_spec({}, {"epsilon": 0.1})


def test_xi_hat_limits_are_about_twice_the_state_feedback_ranges():
    r = ref.cached(ref.loop_spec({}, {"output_feedback": False}, STOP))(np.linspace(0.0, STOP, 100001))
    for i in range(1, 5):
        ratio = XI_HAT_LIMITS[f"xi_hat_limit{i}"] / np.max(np.abs(r[f"xi{i}"]))
        assert 1.8 <= ratio <= 2.2, f"xi_hat_limit{i}: {ratio:.2f} x max|xi{i}| under state feedback"


# --- accuracy at the required steps ---------------------------------------------------------------------
# The bounds are the required minimum accuracy of the co-simulation (the first-order sampled-data error
# C h plus the reconstruction error of y): h = 1e-3 in state feedback and for eps = 0.1, h = 1e-4 for
# eps = 0.01 and 0.001. They grow as eps shrinks because the peaking transient (xi_hat4 ~ 0.1/eps^3
# from the paper's observer start) drives u into the clamp harder and swings the link further (to about
# 6 rad at eps = 0.01), which the sampled u follows with a delay.

ACCURACY = [
    pytest.param(dict(step=1e-3, output_feedback=False), 3e-3, id="sfc-h1e-3"),
    pytest.param(dict(step=1e-3, ctrl={"eps": 0.1}), 1e-2, id="ofc-eps0.1-h1e-3"),
    pytest.param(dict(step=1e-4, ctrl={"eps": 0.01}), 2e-2, id="ofc-eps0.01-h1e-4"),
    pytest.param(dict(step=1e-4, ctrl={"eps": 0.001}), 3e-2, id="ofc-eps0.001-h1e-4"),
    # Khalil's remedies for peaking (observer started at y, estimates limited): same bounds
    pytest.param(dict(step=1e-3, ctrl={"eps": 0.1, **PEAKING_REMEDIES}), 1e-2, id="ofc-limits-eps0.1-h1e-3"),
    pytest.param(dict(step=1e-4, ctrl={"eps": 0.01, **PEAKING_REMEDIES}), 2e-2, id="ofc-limits-eps0.01-h1e-4"),
    pytest.param(dict(step=1e-4, ctrl={"eps": 0.001, **PEAKING_REMEDIES}), 3e-2, id="ofc-limits-eps0.001-h1e-4"),
]


@pytest.mark.parametrize("kw, tol", ACCURACY)
def test_accuracy(fmus, kw, tol):
    assert_within(compare(make_case(fmus, **kw)), tol)


def test_hold_runs_away_where_extrapolation_converges(fmus):
    """eps = 1e-3, h = 1e-4: holding y (y_extrapolation_order = 0) biases xi_hat4 by about
    alpha4 h^2 y' / (12 eps^4) ~ 8e2 y' rad/s3 and the co-simulated loop runs away (the steps do not
    fail: theta1 just leaves), while the continuous loop stays within 1.3 rad and the same co-simulation
    with the default cubic extrapolation (order 3) meets its bound: the reconstruction is the cause."""
    held = compare(make_case(fmus, 1e-4, ctrl={"eps": 0.001, "y_extrapolation_order": 0}))
    cubic = compare(make_case(fmus, 1e-4, ctrl={"eps": 0.001}))
    assert_within(cubic, 3e-2)
    assert np.max(np.abs(held.theta1_ref)) < 1.3
    assert np.all(np.isfinite(held.theta1)), held.describe()
    assert held.max > 1.0 and np.max(np.abs(held.theta1)) > 2.0, f"expected a runaway: {held.describe()}"


@pytest.mark.parametrize("kw, tol", [
    pytest.param(dict(step=1e-3, output_feedback=False, plant=MISMATCH), 3e-3, id="sfc-h1e-3"),
    pytest.param(dict(step=1e-4, plant=MISMATCH, ctrl={"eps": 0.01}), 2e-2, id="ofc-eps0.01-h1e-4"),
    pytest.param(dict(step=1e-3, stop_time=2.0, output_feedback=False, plant=MISMATCH_HEAVY), 3e-3,
                 id="sfc-heavy-0..2s-h1e-3"),
    pytest.param(dict(step=1e-4, stop_time=2.0, plant=MISMATCH_HEAVY, ctrl={"eps": 0.01}), 2e-2,
                 id="ofc-heavy-eps0.01-0..2s-h1e-4"),
])
def test_robustness_parameter_mismatch_and_disturbance(fmus, kw, tol):
    """Plant off the controller's nominal parameters plus d(t) = 0.05 sin(2 t): the reference's plant
    uses the plant's parameters, its F, b and observer the nominal ones. Same bounds as the nominal
    cases at the same eps and step: the mismatch changes the trajectory, not the sampled-data error."""
    assert_within(compare(make_case(fmus, **kw)), tol)


# --- convergence in h ------------------------------------------------------------------------------------
# Theory: u is held over each step, a first-order error in h for every reconstruction of y, so
# log2(e(h) / e(h/2)) -> 1. Case: the observer started at y (no peaking from y(0) - xi_hat1(0)): from
# the paper's observer start the first crossing of the boundary layer takes 1e-4 s, less than a step,
# and the error coefficient e/h then depends on where the samples fall (+-20 % from one h to the next).
# Band [0.8, 1.25]: the orders measured here lie within 0.05 of 1; a second-order term of the hold
# (bias ~ h^2 / eps^4) or an O(1) inconsistency would leave it.

RECONSTRUCTIONS = {
    "hold (order 0)": dict(ctrl={"y_extrapolation_order": 0}),
    "order 1": dict(ctrl={"y_extrapolation_order": 1}),
    "order 2": dict(ctrl={"y_extrapolation_order": 2}),
    "order 3": dict(ctrl={"y_extrapolation_order": 3}),
    "plant derivatives": dict(derivatives=True),
}
STUDIES = {
    # eps = 0.1: every reconstruction converges (hold needs h << eps^2 = 1e-2)
    "eps=0.1, 0..10 s": dict(ctrl={"eps": 0.1, "observer_init_from_y": True}, stop_time=10.0,
                            steps=(1e-3, 5e-4, 2.5e-4)),
    # eps = 0.01: hold needs h << 1e-4; at these steps it converges but its h^2/eps^4 bias dominates
    # (pre-asymptotic, order about 2): reported, and checked to be the hold's own error
    "eps=0.01, 0..2 s": dict(ctrl={"eps": 0.01, "observer_init_from_y": True}, stop_time=2.0,
                            steps=(4e-5, 2e-5, 1e-5)),
}
ORDER_BAND = (0.8, 1.25)
_table: dict = {}


def write_convergence_table():
    lines = ["# Observed order of convergence of the co-simulated closed loop", "",
             "Written by `.venv/bin/python -m pytest tests/masters/test_closed_loop.py -k convergence_order`.", "",
             "max |theta1_cosim - theta1_ref| over the run against the continuous-time reference, at steps "
             "h, h/2, h/4; order = log2(e(h) / e(h/2)). Controller defaults, observer_init_from_y = true.", ""]
    for study, rows in _table.items():
        steps = STUDIES[study]["steps"]
        lines += [f"## {study}", "",
                  "| y reconstruction | " + " | ".join(f"e(h={h:g})" for h in steps)
                  + " | order h -> h/2 | order h/2 -> h/4 |",
                  "|---|" + "---|" * (len(steps) + 2)]
        for name in RECONSTRUCTIONS:
            if name in rows:
                errs, orders = rows[name]
                lines.append(f"| {name} | " + " | ".join(f"{e:.3e}" for e in errs) + " | "
                             + " | ".join(f"{o:.3f}" for o in orders) + " |")
        lines.append("")
    out = REPO / "results" / "convergence_orders.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))


@pytest.mark.parametrize("reconstruction", list(RECONSTRUCTIONS))
@pytest.mark.parametrize("study", list(STUDIES))
def test_convergence_order(fmus, study, reconstruction):
    s, r = STUDIES[study], RECONSTRUCTIONS[reconstruction]
    runs = [compare(make_case(fmus, h, s["stop_time"], derivatives=r.get("derivatives", False),
                              ctrl={**s["ctrl"], **r.get("ctrl", {})})) for h in s["steps"]]
    errs = [run.max for run in runs]
    orders = [math.log2(e0 / e1) for e0, e1 in zip(errs[:-1], errs[1:])]
    _table.setdefault(study, {})[reconstruction] = (errs, orders)
    write_convergence_table()
    report = f"{study}, {reconstruction}: errors {['%.3e' % e for e in errs]}, orders {['%.3f' % o for o in orders]}"
    print(report)
    assert all(np.isfinite(errs)) and all(e0 > e1 for e0, e1 in zip(errs[:-1], errs[1:])), f"not decreasing: {report}"
    if study.startswith("eps=0.01") and reconstruction.startswith("hold"):
        cubic = compare(make_case(fmus, s["steps"][0], s["stop_time"], ctrl={**s["ctrl"], "y_extrapolation_order": 3}))
        assert errs[0] > 3 * cubic.max, f"{report}; order 3 at h = {s['steps'][0]:g}: {cubic.max:.3e}"
        return
    lo, hi = ORDER_BAND
    assert all(lo <= o <= hi for o in orders), f"{report}: outside [{lo}, {hi}]"


# --- the case from the command line ---------------------------------------------------------------------

def test_cli_case(fmus, cli_closed_loop):
    """The case of --cl-scenario/--cl-step/--cl-stop-time/--plant/--ctrl against the reference, within
    --cl-tol. Defaults: the paper's output feedback, eps = 0.01, h = 1e-4, 0..10 s, 3e-2 rad (the
    largest of the required bounds above, that of eps = 1e-3 at h = 1e-4)."""
    o = cli_closed_loop
    if o["ctrl"].get("boundary_layer", 1.0) == 0:
        pytest.skip("boundary_layer = 0 (sgn): the continuous reference does not model the sliding motion")
    case = make_case(fmus, o["step"], o["stop_time"], output_feedback=o["output_feedback"],
                     plant=o["plant"], ctrl=o["ctrl"])
    assert_within(compare(case), o["tol"])



def test_the_archives_are_found_where_sfjrm_dist_names(dist_dir, tmp_path):
    """$SFJRM_DIST names the folder of the packed FMUs for an installed package: a run from another
    directory reads the archives there (a copy of dist/) and writes what a run given --dist writes."""
    moved = tmp_path / "archives"
    shutil.copytree(dist_dir, moved)
    env = dict(os.environ, SFJRM_DIST=str(moved))
    probe = subprocess.run([sys.executable, "-c", "import sfjrm_cosim; from sfjrm_cosim.masters.case import Case; "
                            "print(sfjrm_cosim.DIST); print(Case().plant_fmu)"],
                           cwd=tmp_path, env=env, capture_output=True, text=True, check=True)
    assert probe.stdout.split() == [str(moved), str(moved / "FlexibleJointPlant.fmu")]
    command = [sys.executable, "-m", "sfjrm_cosim", "run", "--scenario", "ofc", "--stop-time", "0.2", "--out"]
    by_env = subprocess.run([*command, str(tmp_path / "env.csv")], cwd=tmp_path, env=env,
                            capture_output=True, text=True)
    assert by_env.returncode == 0, by_env.stderr
    given = subprocess.run([*command, str(tmp_path / "given.csv"), "--dist", str(dist_dir)], cwd=tmp_path,
                           capture_output=True, text=True)
    assert given.returncode == 0, given.stderr
    assert (tmp_path / "env.csv").read_bytes() == (tmp_path / "given.csv").read_bytes()
    empty = tmp_path / "none"
    empty.mkdir()
    missing = subprocess.run([*command, str(tmp_path / "x.csv")], cwd=tmp_path,
                             env=dict(os.environ, SFJRM_DIST=str(empty)), capture_output=True, text=True)
    assert missing.returncode != 0 and "FlexibleJointPlant.fmu" in missing.stderr, missing.stderr
