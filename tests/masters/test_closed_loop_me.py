"""The continuous-time loop: both FMUs as Model Exchange FMUs, solved as one ODE by the package's
Model Exchange master (scipy Radau with event location at the controller's indicators, see
sfjrm_cosim.masters.model_exchange), against the independent continuous-time reference of
masters/reference.py, over 10 s.

There is no held u and no reconstructed y here, so nothing but the two solvers separates the runs:
max |theta1_ME - theta1_ref| <= 1e-6 rad for state feedback and for output feedback with the peaking
remedies, at eps 0.1, 0.01 and 0.001; <= 1e-4 rad for the loops as published (clamp +-10, observer
started at 0, no estimate limits), whose peaking makes them far more sensitive (the eps = 0.01 one
swings to -6 rad before it settles, so a small difference in when a kink is crossed grows). The
master runs at rtol 1e-9 (the finest the observer's raw states allow at eps = 0.001, see
MECase), the reference at rtol 1e-10 in its well-conditioned coordinates.

Each case's cost (solver steps, right-hand sides, events, wall time) is printed in the terminal
summary.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sfjrm_cosim.masters import reference as ref
from sfjrm_cosim.masters.model_exchange import MECase, simulate
from test_closed_loop import PEAKING_REMEDIES

STOP = 10.0
COSTS: list[tuple[str, str]] = []

CASES = [
    pytest.param(dict(output_feedback=False), 1e-6, id="sfc"),
    *[pytest.param(dict(ctrl={"eps": eps, **PEAKING_REMEDIES}), 1e-6, id=f"ofc-remedies-eps{eps:g}")
      for eps in (0.1, 0.01, 0.001)],
    *[pytest.param(dict(ctrl={"eps": eps}), 1e-4, id=f"ofc-paper-eps{eps:g}") for eps in (0.1, 0.01, 0.001)],
]


@pytest.fixture(scope="session")
def dist(request):
    return Path(request.config.getoption("--dist-dir")).resolve()


def run(dist, output_feedback=True, ctrl=None, plant=None):
    case = MECase(stop_time=STOP, output_feedback=output_feedback, ctrl=dict(ctrl or {}),
                  plant=dict(plant or {}), plant_fmu=dist / "FlexibleJointPlant.fmu",
                  controller_fmu=dist / "SmcHgoController.fmu")
    return simulate(case)


@pytest.mark.parametrize("kw, tol", CASES)
def test_model_exchange_loop_matches_the_reference(request, dist, kw, tol):
    result, stats = run(dist, **kw)
    ctrl = {"output_feedback": kw.get("output_feedback", True), **kw.get("ctrl", {})}
    sol = ref.cached(ref.loop_spec(ctrl=ctrl, stop_time=STOP))
    err = np.abs(result.theta1 - sol.theta1(result.time))
    i = int(np.argmax(err))
    COSTS.append((request.node.callspec.id, f"{stats.line()}; max |theta1 - ref| {err[i]:.2e} rad"))
    assert result.time[-1] == pytest.approx(STOP)
    assert err[i] <= tol, f"|theta1_ME - theta1_ref| = {err[i]:.3g} rad at t = {result.time[i]:.4f} s > {tol:g}"
    # u is the law at the state (no hold): it equals the reference's u wherever the run is accurate.
    u_ref = sol(result.time[::500]).u
    assert np.abs(result.u[::500] - u_ref).max() <= 1e3 * tol


def test_the_paper_loop_at_eps_001_swings_to_minus_6_rad(dist):
    """The as-published loop at the default eps = 0.01: the peaking of the observer throws the link
    to about -6 rad before the loop catches it (the reference says the same)."""
    result, _ = run(dist, ctrl={"eps": 0.01})
    sol = ref.cached(ref.loop_spec(ctrl={"eps": 0.01}, stop_time=STOP))
    assert result.theta1.min() == pytest.approx(sol.theta1(result.time).min(), abs=1e-4)
    assert result.theta1.min() < -5.5


def test_sgn_is_refused_as_filippov_sliding(dist):
    """boundary_layer = 0 (sgn): the vector field jumps at s = 0 and the loop slides there; an
    event-locating solver would stop at every crossing, so the master stops after max_events."""
    case = MECase(stop_time=1.0, output_feedback=False, ctrl={"boundary_layer": 0.0}, max_events=200,
                  plant_fmu=dist / "FlexibleJointPlant.fmu", controller_fmu=dist / "SmcHgoController.fmu")
    with pytest.raises(RuntimeError, match="chattering"):
        simulate(case)


