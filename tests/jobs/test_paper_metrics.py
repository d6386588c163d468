"""The measures and verdicts of the paper reproduction (python/sfjrm_cosim/jobs/paper) on signals whose answer is
known in closed form."""

import math

import numpy as np
import pytest

from sfjrm_cosim import metrics
from sfjrm_cosim.jobs.paper import claims


@pytest.fixture
def t():
    return np.linspace(0.0, 10.0, 100001)


def test_settling_time_of_an_exponential(t):
    # 0.1 exp(-t) stays within 1e-3 from t = ln(100) on.
    assert metrics.settling_time(t, 0.1 * np.exp(-t), 1e-3) == pytest.approx(math.log(100.0), abs=2e-4)


def test_settling_time_of_a_decaying_oscillation(t):
    # |exp(-t/2) cos(2 pi t)| last exceeds 0.05 at the last peak above it, a multiple of 1/2 s.
    y = np.exp(-t / 2) * np.cos(2 * np.pi * t)
    last_peak = math.floor(2 * 2 * math.log(20.0)) / 2  # exp(-k/2 / 2) > 0.05 for peaks at k/2
    assert last_peak <= metrics.settling_time(t, y, 0.05) <= last_peak + 0.25


def test_settling_time_edges(t):
    assert metrics.settling_time(t, np.zeros_like(t), 1e-3) == 0.0
    assert metrics.settling_time(t, np.ones_like(t), 1e-3) == math.inf


def test_first_time_within(t):
    assert metrics.first_time_within(t, 1.0 - t, 0.25) == pytest.approx(0.75, abs=1e-4)
    assert metrics.first_time_within(t, 1.0 + t, 0.25) == math.inf


def test_total_variation_of_a_sampled_square_wave_and_a_sine():
    h, a = 1e-4, 0.7
    t = np.arange(0, 100001) * h
    square = a * (-1.0) ** np.arange(t.size)  # switches every sample: 2 a / h per second
    assert metrics.total_variation_rate(t, square) == pytest.approx(2 * a / h, rel=1e-9)
    w = 3.0
    sine = a * np.sin(w * t)  # 2 a w / pi per second (over whole half periods, nearly)
    assert metrics.total_variation_rate(t, sine) == pytest.approx(2 * a * w / math.pi, rel=2e-2)


def test_high_pass_rms_separates_chattering_from_a_smooth_signal():
    h = 1e-4
    t = np.arange(0, 100001) * h
    smooth = np.sin(2 * t)
    chatter = smooth + 0.3 * (-1.0) ** np.arange(t.size)
    assert metrics.high_pass_rms(t, smooth, 0.05) < 1e-3
    assert metrics.high_pass_rms(t, chatter, 0.05) == pytest.approx(0.3, rel=1e-2)


def test_max_difference_interpolates_and_flags_non_finite():
    ta = np.linspace(0, 1, 11)
    tb = np.linspace(0, 1, 101)
    assert metrics.max_difference(ta, 2 * ta, tb, 2 * tb + 0.5 * tb) == pytest.approx(0.5)
    assert metrics.max_difference(ta, np.full(11, np.nan), tb, tb) == math.inf


def test_verdict_words():
    assert claims.verdict(True) == "holds"
    assert claims.verdict(True, ["x"]) == "holds"
    assert claims.verdict(False) == "does not hold"
    assert claims.verdict(False, ["observer at y(0)", "tighter clamp"]) == \
        "does not hold; holds with observer at y(0) / tighter clamp"


@pytest.mark.parametrize("values, dec, inc", [
    ([3.0, 2.0, 1.0], True, False),
    ([1.0, 2.0, 3.0], False, True),
    ([3.0, 1.0, 2.0], False, False),
    ([2.0, 2.0, 1.0], False, False),
    ([math.inf, 2.0, 1.0], True, False),  # never, then converging faster and faster
    ([2.0, math.inf, 1.0], False, False),
    ([math.inf, math.inf, 1.0], False, False),
    ([1.0, 2.0, math.inf], False, False),  # a run that failed is no increase measured
])
def test_monotonicity(values, dec, inc):
    assert claims.strictly_decreasing(values) is dec
    assert claims.strictly_increasing(values) is inc


@pytest.mark.parametrize("times, faster", [
    ([2.0, 0.2, 0.02], True),
    ([0.0, 0.0, 0.0], True),  # within the band from the start for every eps: nothing slower
    ([1.3, 0.02, 0.0], True),
    ([0.0, 0.1, 0.0], False),
    ([math.inf, 0.2, 0.02], True),
    ([0.2, 0.2, 0.02], False),
    ([0.2, math.inf, 0.02], False),
])
def test_convergence_times_getting_faster(times, faster):
    assert claims.faster_or_never_out(times) is faster
