"""Tracking (beyond the paper): the controller's inputs theta1_ref..theta1_ref_d4 and the law on the
error e = xi - (r, r', r'', r''') with r'''' fed forward, against the continuous-time reference of
masters/reference.py extended with r (written from the spec's formulas, not from the FMU's code).

The reference r is the package's rest-to-rest move 0 -> 1 rad in 2 s from t = 0.5 s
(sfjrm_cosim.trajectory.RestToRest), the plant starts at rest at 0 rad, 5 s in all. Checked here:
- the move itself: its derivatives are those of r (by independent numerical differentiation), zero
  at both ends, continuous;
- the continuous-time loop through Model Exchange equals the reference within 1e-7 rad, for state
  feedback and output feedback with the peaking remedies at eps 0.1, 0.01 and 0.001;
- co-simulation at h = 1e-4 with the plant's derivatives of theta1 converges to the reference at
  first order (u held over the step), the error halving with h;
- physics: started on the sliding surface (e(0) = 0) on the nominal model, the continuous loop keeps
  e = 0, so theta1 follows r to the reference's accuracy, the clamp is never reached, and at the end
  theta1 rests at 1 rad with u = M g L sin(1) holding the link against gravity.
With r = 0 the law is eq 28 bit for bit: the Rust test a_zero_reference_is_eq28_bit_for_bit shows it
for the law, and tests/jobs/test_job_records.py that the main job's regulation runs print the published
numbers.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from sfjrm_cosim.masters import reference as ref
from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate
from sfjrm_cosim.metrics import estimate_limits
from sfjrm_cosim.masters.model_exchange import MECase, simulate
from sfjrm_cosim.trajectory import RestToRest

STOP = 5.0
MOVE = RestToRest(r0=0.0, r1=1.0, start=0.5, duration=2.0)
AT_REST = {"theta1_start": 0.0}
REF_TOL = dict(rtol=1e-10, atol=1e-10)
"""The reference's tolerances here. atol 1e-12 (the regulation tests') makes Radau crawl while the link
is held at 1 rad (22,566 steps in the last 2.5 s, 28 s in all for state feedback); at 1e-10 it takes
1-2 s per case and differs from the 1e-12 solution by 2.7e-11 rad."""


@pytest.fixture(scope="session")
def dist(request):
    return Path(request.config.getoption("--dist-dir")).resolve()


@lru_cache(maxsize=None)
def reference(output_feedback: bool, ctrl: tuple = ()):
    spec = ref.loop_spec(plant=AT_REST, ctrl={"output_feedback": output_feedback, **dict(ctrl)},
                         stop_time=STOP, reference=MOVE)
    return ref.solve(spec, **REF_TOL)


@lru_cache(maxsize=None)
def remedies(eps: float) -> tuple:
    """Observer started at y, estimates limited to twice the state-feedback loop's peaks of xi1..xi4
    (as the main job does), at eps."""
    sfc = reference(False)(np.linspace(0.0, STOP, 5001))
    return tuple(sorted({"eps": eps, "observer_init_from_y": True, **estimate_limits(sfc)}.items()))


CASES = [pytest.param(False, None, id="sfc"),
         *[pytest.param(True, eps, id=f"ofc-remedies-eps{eps:g}") for eps in (0.1, 0.01, 0.001)]]


def test_the_move_is_rest_to_rest_with_consistent_derivatives():
    t = np.linspace(0.0, 3.0, 300001)
    table = MOVE.table(t)
    dt = t[1] - t[0]
    # Central differences are second order where r is smooth: off the two ends, where the fifth derivative jumps.
    smooth = np.all([np.abs(t - end) > 2 * dt for end in MOVE.breakpoints], axis=0)
    for k in range(1, 5):  # each derivative against the numerical derivative of the one below it
        numeric = np.gradient(table[:, k - 1], dt)
        scale = np.abs(table[:, k]).max()
        assert np.abs(numeric - table[:, k])[smooth].max() <= 1e-7 * scale, k
    for end, r in ((MOVE.start, MOVE.r0), (MOVE.start + MOVE.duration, MOVE.r1)):
        for side in (end - 1e-9, end + 1e-9):  # continuous across the ends, at rest there
            values = MOVE.at(side)
            assert values[0] == pytest.approx(r, abs=1e-12)
            assert np.abs(values[1:]).max() <= 1e-6  # r'''' goes to 0 linearly
    assert MOVE.at(MOVE.start + MOVE.duration / 2)[0] == pytest.approx(0.5, abs=1e-15)
    with pytest.raises(ValueError, match="duration"):
        RestToRest(duration=0.0)


@pytest.mark.parametrize("output_feedback, eps", CASES)
def test_model_exchange_tracks_as_the_reference(dist, output_feedback, eps):
    ctrl = remedies(eps) if output_feedback else ()
    sol = reference(output_feedback, ctrl)
    result, _ = simulate(MECase(stop_time=STOP, output_feedback=output_feedback, ctrl=dict(ctrl), plant=AT_REST,
                                reference=MOVE, plant_fmu=dist / "FlexibleJointPlant.fmu",
                                controller_fmu=dist / "SmcHgoController.fmu"))
    assert result.time[-1] == pytest.approx(STOP)
    err = np.abs(result.theta1 - sol.theta1(result.time)).max()
    assert err <= 1e-7, f"max |theta1_ME - theta1_ref| = {err:.3e} rad"
    # The recorded r is the move.
    np.testing.assert_array_equal(result.theta1_ref, MOVE.table(result.time)[:, 0])


@pytest.mark.parametrize("output_feedback, eps", [CASES[0], CASES[2]])
def test_co_simulation_converges_to_the_reference_at_first_order(dist, output_feedback, eps):
    ctrl = remedies(eps) if output_feedback else ()
    sol = reference(output_feedback, ctrl)
    errors = {}
    for h in (1e-4, 2e-4):
        r = cosimulate(Case(step=h, stop_time=STOP, output_feedback=output_feedback, ctrl=dict(ctrl), plant=AT_REST,
                            reference=MOVE, derivatives=True, plant_fmu=dist / "FlexibleJointPlant.fmu",
                            controller_fmu=dist / "SmcHgoController.fmu"))
        errors[h] = np.abs(r.theta1 - sol.theta1(r.time)).max()
    assert errors[1e-4] <= 2e-5, errors
    assert 1.7 <= errors[2e-4] / errors[1e-4] <= 2.3, errors


def test_the_continuous_loop_stays_on_the_error_surface_and_holds_the_link():
    sol = reference(False)
    rows = sol(np.linspace(0.0, STOP, 5001))
    r = MOVE.table(rows.time)
    assert np.abs(rows.theta1 - r[:, 0]).max() <= 1e-8  # e = 0 from e(0) = 0
    assert np.abs(rows.s).max() <= 1e-7
    assert np.abs(rows.u).max() < 10.0  # the clamp is never reached
    p = ref.PLANT_DEFAULTS
    assert rows.u[-1] == pytest.approx(p["M"] * p["g"] * p["L"] * math.sin(1.0), rel=1e-6)


def test_a_constant_reference_is_held_by_co_simulation(dist):
    """r = 0.3 rad from the start (a move from 0.3 to 0.3): the loop from the paper's x(0) = 0.1 rad
    settles at 0.3 rad."""
    hold = RestToRest(r0=0.3, r1=0.3)
    r = cosimulate(Case(step=1e-4, stop_time=10.0, output_feedback=False, reference=hold,
                        plant_fmu=dist / "FlexibleJointPlant.fmu", controller_fmu=dist / "SmcHgoController.fmu"))
    assert abs(r.theta1[-1] - 0.3) <= 1e-3
    assert np.all(r.theta1_ref == 0.3)


def test_the_run_command_tracks_through_an_encoder(dist, tmp_path):
    """`python -m sfjrm_cosim run --reference ... --sensor ...`: the CSV holds r (the move) and y, and
    y is the encoder's reading, an exact multiple of q = 2 pi / 4096 below theta1."""
    from sfjrm_cosim.__main__ import main

    out = tmp_path / "run.csv"
    main(["run", "--step", "1e-3", "--stop-time", "3", "--plant", "theta1_start=0", "--reference", "0:1:0.5:2",
          "--sensor", "counts_per_rev=4096", "--ctrl", "eps=0.1", "--ctrl", "observer_init_from_y=true",
          "--dist", str(dist), "--out", str(out)])
    data = np.genfromtxt(out, delimiter=",", names=True)
    np.testing.assert_array_equal(data["theta1_ref"], MOVE.table(data["time"])[:, 0])
    q = 2 * math.pi / 4096
    counts = data["y"] / q
    assert np.all(np.abs(counts - np.round(counts)) <= 1e-9)
    assert np.all((data["theta1"] - data["y"] >= -1e-12) & (data["theta1"] - data["y"] < q))
    assert abs(data["theta1"][-1] - 1.0) < 0.05
    with pytest.raises(SystemExit):
        main(["run", "--reference", "0:1:0.5:0", "--dist", str(dist), "--out", str(out)])
