"""The effort measures and the theory's bound on cases computed by hand."""

import math

import numpy as np
import pytest

from sfjrm_cosim import metrics
from sfjrm_cosim.jobs.campaign import effort, sampling, theory

NOMINAL = sampling.NOMINAL
B_N = 0.3 / (0.5 * 0.008)  # 75


def test_the_time_at_the_clamp_counts_each_held_step_with_its_length():
    t = np.arange(11.0)
    u = np.array([10, 10 * (1 - 1e-12), 0, 9.99, 3, -10, 0, 0, 0, 0, 10])  # the last point starts no step
    assert metrics.clamp_fraction(t, u, 10.0) == pytest.approx(0.3)
    t = np.array([0.0, 1.0, 4.0])
    assert metrics.clamp_fraction(t, np.array([0.0, -4.0, 0.0]), 4.0) == pytest.approx(0.75)


def test_the_clamp_of_a_configuration():
    assert effort.u_max({"ctrl": {}}) == 10.0
    assert effort.u_max({"ctrl": {"u_max": 4.0}}) == 4.0
    assert effort.u_max({"ctrl": {"saturate": False}}) == math.inf


def test_the_nominal_plant_leaves_only_the_disturbance():
    xi = np.array([0.3, -0.5, 2.0, 4.0])
    assert theory.lumped(dict(NOMINAL), xi, 0.04) == pytest.approx(B_N * 0.04)


def test_the_gravity_error_at_rest():
    p = {**NOMINAL, "M": 1.2}  # b_p = b_n: Y = -b_n g (M_p - M_n) L sin xi1
    xi = np.array([0.5, 0.0, 0.0, 0.0])
    assert theory.lumped(p, xi, 0.0) == pytest.approx(-B_N * 9.8 * 0.2 * math.sin(0.5))


def test_the_gain_error_on_the_surface_terms():
    p = {**NOMINAL, "K": 0.36}  # b_p = 1.2 b_n; xi1 = xi3 = 0: F = 0, Y = (1 / 1.2 - 1) c1 xi2
    assert theory.lumped(p, np.array([0.0, 1.0, 0.0, 0.0]), 0.0) == pytest.approx((1 / 1.2 - 1) * 6.0)


def test_the_bound_on_one_state_is_at_the_corner_of_largest_m_l():
    theta = 0.4
    b = theory.bound(np.array([0.0]), np.array([[theta], [0.0], [0.0], [0.0]]), n=500)
    # |M_p L_p - 1| is largest at M = L = 1.2 (0.44): sup = b_n (g 0.44 sin theta + 0.05)
    assert b["sup"] == pytest.approx(B_N * (9.8 * 0.44 * math.sin(theta) + 0.05))
    assert b["params"]["M"] == pytest.approx(1.2) and b["params"]["L"] == pytest.approx(1.2)
    assert b["parameter_sets"] == 532 and b["states"] == 1
