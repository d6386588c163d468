"""The sensor study (`python -m sfjrm_cosim sensor`), run whole on an embedded Dask cluster into a
temporary directory, checked against what does not depend on the code under test: the sensors'
measurement errors against their specification, the observer's estimation error against the
high-gain observer's scaling laws, the study's reproducibility from its seed, and its report."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

from sfjrm_cosim.jobs.sensor_study import grid, job, task

FMUS = ("FlexibleJointPlant", "SmcHgoController", "EncoderSensor")


@pytest.fixture(scope="module")
def dist(request):
    return Path(request.config.getoption("--dist-dir")).resolve()


@pytest.fixture(scope="module")
def study(dist, tmp_path_factory):
    out = tmp_path_factory.mktemp("sensor")
    summary = job.run(out, dist, seed=1, workers=2, show_progress=False)
    rows = list(csv.DictReader((out / "runs.csv").open()))
    return out, summary, rows


def cell(rows, scenario, sensor, eps, measure):
    row = next(r for r in rows if r["scenario"] == scenario and r["sensor"] == sensor and float(r["eps"]) == eps)
    return float(row[measure])


def test_every_cell_of_the_grid_ran_once(study):
    _, summary, rows = study
    assert summary["runs"] == len(rows) == len(grid.SCENARIOS) * len(grid.SENSORS) * len(grid.EPS) == 112
    keys = {(r["scenario"], r["sensor"], float(r["eps"])) for r in rows}
    assert len(keys) == 112
    for r in rows:  # a failed run says why; a finished one has every measure
        if r["error"]:
            assert all(math.isnan(float(r[m])) for m in task.MEASURES) or r["error"] == "non-finite values"
        else:
            assert all(math.isfinite(float(r[m])) for m in task.MEASURES), r


def test_the_sensors_measure_as_specified(study):
    """RMS of y - theta1 over the window, at eps = 0.2 (a calm loop): the noise's sigma (5000 samples:
    within 5 %); for a quantizer between q/sqrt(12) / 2 and q (floor: the error lies in (-q, 0]); 0 for
    the ideal sensor."""
    _, _, rows = study
    for scenario in grid.SCENARIOS:
        for s in grid.SENSORS:
            rms = cell(rows, scenario.name, s.name, 0.2, "rms_y_error")
            if s.noise_std:
                assert rms == pytest.approx(s.noise_std, rel=0.05), (scenario.name, s.name)
            elif s.counts_per_rev:
                q = 2 * math.pi / s.counts_per_rev
                assert q / math.sqrt(12) / 2 <= rms <= q, (scenario.name, s.name)
            else:
                assert rms == 0.0


def test_the_estimation_error_follows_the_high_gain_scaling(study):
    """Ideal sensor, tracking: the estimation error of xi4 falls in proportion to eps (the a eps of
    the theory: within a factor 1.5 of proportional between eps 0.02 and 0.002). Noisy sensors at
    eps = 0.01, where noise dominates: e4 grows in proportion to sigma (the observer is linear in
    its input; 1e-4 -> 1e-3 within a factor 1.5 of x10)."""
    _, _, rows = study
    e = {eps: cell(rows, "tracking", "ideal", eps, "rms_e4") for eps in (0.02, 0.002)}
    assert 10 / 1.5 <= e[0.02] / e[0.002] <= 10 * 1.5, e
    low, high = (cell(rows, "regulation", f"noise{s}", 0.01, "rms_e4") for s in ("1e-4", "1e-3"))
    assert 10 / 1.5 <= high / low <= 10 * 1.5, (low, high)


def test_the_best_eps_scales_near_sigma_to_the_quarter(study):
    """The measured exponent of best eps ~ sigma^x: the theory's 1/4 for a bounded error, about 1/5 for
    a noise term falling as eps^-4; the study must land between."""
    _, summary, _ = study
    for name, r in summary["results"].items():
        assert 0.15 <= r["theory"]["exponent"] <= 0.3, (name, r["theory"]["exponent"])
        assert 3.0 <= r["theory"]["free"]["m"] <= 4.5, (name, r["theory"]["free"])
    # Noisier sensors never allow a smaller best eps (for the estimation error).
    for name, r in summary["results"].items():
        best = [r["theory"]["best_e4"][s.name] for s in grid.NOISE_SENSORS]
        assert best == sorted(best), (name, best)


def test_a_run_is_reproducible_from_its_seed(study, dist):
    _, _, rows = study
    tasks = grid.tasks(seed=1)
    assert tasks == grid.tasks(seed=1) and [t.seed for t in tasks] != [t.seed for t in grid.tasks(seed=2)]
    pick = next(t for t in tasks if t.scenario == "tracking" and t.sensor == "noise1e-4" and t.eps == 0.02)
    blobs = {k: (dist / f"{m}.fmu").read_bytes() for k, m in job.FMUS.items()}
    ctrl = job.remedies(dist, grid.scenario(pick.scenario))
    again = task.run(pick, ctrl, **blobs)
    recorded = rows[pick.index]
    for m in task.MEASURES:
        assert f"{again[m]:.6g}" == recorded[m], m


def test_the_report(study):
    out, summary, _ = study
    md = (out / "summary.md").read_text()
    for png in ("sensor_heat_maps.png", "sensor_curves.png"):
        assert (out / png).stat().st_size > 10_000 and f"]({png})" in md
    assert md.startswith("# ") and "Written by `python -m sfjrm_cosim sensor" in md
    verdicts = md.split("## What it means for the paper's eps")[1].split("Each cell")[0]
    assert sum(line.startswith(f"| {eps:g} |") for line in verdicts.splitlines() for eps in grid.PAPER_EPS) == 4
    assert json.loads((out / "summary.json").read_text())["runs"] == 112
    # The study's best eps for the ideal sensor in tracking is the smallest: no noise, no floor.
    assert summary["results"]["tracking"]["best"]["rms_error"]["ideal"] == min(grid.EPS)
