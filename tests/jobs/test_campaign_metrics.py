"""The stabilized criterion on synthetic traces whose verdicts are known in closed form."""

import math

import numpy as np

from sfjrm_cosim.jobs.campaign import metrics

T = np.arange(0, 10001) * 1e-3  # 10 s at 1 ms


def test_a_decaying_trace_is_stabilized_and_settles_at_ln10():
    theta1 = 0.1 * np.exp(-T)  # below 0.01 rad from t = ln 10 on
    m = metrics.evaluate(T, theta1, np.zeros_like(T))
    assert m["stabilized"]
    assert m["final_theta1"] == theta1[T >= 9.0].max()
    assert abs(m["settling_time"] - math.log(10)) <= 1e-3
    assert m["peak_theta1"] == 0.1


def test_an_oscillation_above_the_band_in_the_last_second_is_not():
    theta1 = 0.1 * np.exp(-T) + 0.012 * np.sin(40 * T)
    m = metrics.evaluate(T, theta1, 3 * np.cos(T))
    assert not m["stabilized"]
    assert 0.0119 < m["final_theta1"] <= 0.0121
    assert m["settling_time"] == math.inf
    assert m["peak_u"] == 3.0


def test_a_late_excursion_counts_only_inside_the_window():
    theta1 = np.where((T > 8.5) & (T < 8.9), 0.5, 1e-4)  # before the last second
    assert metrics.evaluate(T, theta1, T)["stabilized"]
    theta1 = np.where((T > 9.2) & (T < 9.3), 0.5, 1e-4)  # inside it
    assert not metrics.evaluate(T, theta1, T)["stabilized"]


def test_a_run_away_or_non_finite_trace_is_not():
    assert not metrics.evaluate(T, 0.1 * np.exp(T), T)["stabilized"]
    theta1 = 1e-4 * np.ones_like(T)
    theta1[5000] = np.nan
    m = metrics.evaluate(T, theta1, T)
    assert not m["stabilized"] and m["final_theta1"] == math.inf
    assert not metrics.failed()["stabilized"]
