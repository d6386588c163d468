"""The design job (`python -m sfjrm_cosim design`): its refusals before any run, its ordering of
settings against a lexicographic sort written here, its search against the exhaustive grid of a small
space (the optimizer must find the grid's best), its verification interval against the Wilson formula,
and its resumption from the journal of an interrupted run."""

from __future__ import annotations

import csv
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sfjrm_cosim.jobs.design import hardware, job, objective, space, verify

# A small space: two parameters on three values each, the others fixed; few sets, short verification.
SMALL = ["eps=0.05,0.1,0.2", "disturbance_bound=5,20,80", "boundary_layer=0.05", "limit_factor=2",
         "surface_pole=2"]
SMALL_ARGS = dict(seed=3, search_sets=6, verify_sets=8, sensitivity_points=0, workers=2, show_progress=False)


@pytest.fixture(scope="module")
def dist(request):
    return Path(request.config.getoption("--dist-dir")).resolve()


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "sfjrm_cosim", "design", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


@pytest.mark.parametrize("args, message", [
    (["--counts-per-rev", "0"], "--counts-per-rev must be >= 4"),
    (["--counts-per-rev", "2"], "at least 4 counts per revolution"),
    (["--noise-std=-1e-4"], "noise_std must be >= 0"),
    (["--sensor", "enc12", "--sample-period", "2"], "not well below the nominal loop's settling time"),
    (["--sensor", "enc12", "--sample-period", "0"], "the sample period T must be > 0"),
    (["--sensor", "enc12", "--uncertainty", "1.5"], "the uncertainty U must be in [0, 1)"),
    (["--sensor", "enc12", "--u-max", "0"], "u_max must be > 0"),
    (["--sensor", "enc99"], "unknown sensor 'enc99'"),
    ([], "say which hardware to design for"),
    (["--sensor", "enc12", "--counts-per-rev", "4096"], "either --sensor or --counts-per-rev"),
    (["--sensor", "enc12", *[f"--space={t}" for t in ("eps=0.01", "disturbance_bound=5", "boundary_layer=0.05",
                                                      "limit_factor=2", "surface_pole=1")]],
     "the search space is empty"),
    (["--sensor", "enc12", "--space", "eps=0.2:0.01"], "the range 0.2:0.01 is empty"),
    (["--sensor", "enc12", "--space", "gain=1:2"], "unknown parameter 'gain'"),
    (["--sensor", "enc12", "--space", "limit_factor=0.5:2"], "clips the estimates"),
    (["--sensor", "enc12", "--grid", "1"], "--grid needs at least 2 values"),
])
def test_an_impossible_request_stops_before_any_run(args, message, tmp_path, dist):
    out = tmp_path / "design"
    p = cli(*args, "--out-dir", str(out), "--dist", str(dist))
    assert p.returncode == 2, p.stderr
    assert message in p.stderr
    assert "Traceback" not in p.stderr
    assert not out.exists()  # nothing was designed, nothing written


def _measures(**kw):
    m = {"fraction": 0.5, "sets": 10, "settling_time": 5.0, "tracking_rms_error": 0.01, "violation": 0.0}
    m.update(kw)
    return m


def test_the_score_orders_quiet_then_stabilized_then_settling_and_tracking():
    rng = np.random.default_rng(0)
    n = 20
    points = []
    for _ in range(400):
        m = _measures(sets=n, fraction=int(rng.integers(0, n + 1)) / n, settling_time=float(rng.uniform(0, 12)),
                      tracking_rms_error=float(10 ** rng.uniform(-4, 0)),
                      violation=0.0 if rng.random() < 0.6 else float(10 ** rng.uniform(-3, 2)))
        points.append(m)
    by_score = sorted(points, key=objective.score)

    def lexicographic(m):  # the order the docs state, written independently of score()
        quiet = m["violation"] == 0
        secondary = min(1, m["settling_time"] / 10) + min(1, m["tracking_rms_error"] / objective.TRACKING_SCALE)
        return (not quiet, -m["fraction"], secondary if quiet else m["violation"])

    keys = [lexicographic(m) for m in by_score]
    quiet_keys = [k for k in keys if not k[0]]
    assert keys[:len(quiet_keys)] == quiet_keys  # every quiet setting before every other
    assert quiet_keys == sorted(quiet_keys)  # quiet ones: fraction first, then settling + tracking
    loud = [m for m in by_score if m["violation"] > 0]
    for a, b in zip(loud, loud[1:]):  # not quiet: never a lower score for fewer sets with a larger violation
        assert not (a["fraction"] < b["fraction"] and a["violation"] > b["violation"])


def test_the_surface_pole_gives_the_coefficients_of_its_cube():
    for pole in (0.5, 1.0, 2.5):
        c = space.surface(pole)
        # p^3 + c3 p^2 + c2 p + c1 = (p + pole)^3 (the sliding dynamics of s = c1 xi1 + c2 xi2 + c3 xi3 + xi4)
        assert np.allclose([1, c["c3"], c["c2"], c["c1"]], np.poly([-pole] * 3))
    assert np.allclose([1, *(space.surface(None)[k] for k in ("c3", "c2", "c1"))], np.poly([-1, -2, -3]))


def test_the_space_reads_ranges_values_and_fixed_values():
    free, fixed = space.parse(["eps=0.002:0.05", "disturbance_bound=10,5,20", "surface_pole=1.5"])
    names = [p.name for p in free]
    assert names == ["eps", "disturbance_bound", "boundary_layer", "limit_factor"]
    assert free[1].values == (5.0, 10.0, 20.0) and fixed == {"surface_pole": 1.5}
    s = space.setting(free, fixed, space.coordinates(free, {**space.PAPER, "eps": 0.01, "disturbance_bound": 10.0,
                                                            "boundary_layer": 0.1, "limit_factor": 3.0}))
    assert (s["eps"], s["disturbance_bound"], s["boundary_layer"], s["limit_factor"], s["surface_pole"]) == \
        (0.01, 10.0, 0.1, 3.0, 1.5)
    lo, hi = free[0].bounds()
    assert space.setting(free, fixed, [hi + 1, 0, 0, 0])["eps"] == 0.05  # clipped to the range


def test_the_wilson_interval_is_the_score_interval():
    z = 1.959963984540054
    for k, n in ((990, 1000), (1000, 1000), (0, 50), (37, 100)):
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        assert verify.wilson(k, n) == pytest.approx([centre - half, centre + half], abs=1e-9)


def test_the_sample_period_is_checked_against_the_settling_time():
    hw = hardware.Hardware("x", sample_period=0.5)
    hardware.check(hw)  # alone, a valid request...
    with pytest.raises(ValueError, match="not well below"):
        hardware.check(hw, settling_time=4.0)  # ...but not for a loop that settles in 4 s


@pytest.fixture(scope="module")
def small(dist, tmp_path_factory):
    """The small space searched by differential evolution and evaluated exhaustively."""
    out = tmp_path_factory.mktemp("design")
    hw = [hardware.SENSORS["enc12"]]
    de = job.run(hw, out / "de", dist, SMALL, generations=3, population=3, **SMALL_ARGS)["enc12"]
    grid = job.run(hw, out / "grid", dist, SMALL, grid_per_range=3, **SMALL_ARGS)["enc12"]
    return out, de, grid


def _trials(path: Path) -> list[dict]:
    return list(csv.DictReader(path.open()))


def test_the_search_finds_the_best_point_of_the_exhaustive_grid(small):
    out, de, grid = small
    points = [t for t in _trials(out / "grid" / "enc12" / "trials.csv")
              if float(t["surface_pole"] or "nan") == 2.0]  # the grid's points, not the paper's eps scan
    assert len(points) == 9
    assert {(float(t["eps"]), float(t["disturbance_bound"])) for t in points} == \
        {(e, d) for e in (0.05, 0.1, 0.2) for d in (5, 20, 80)}
    best = min(points, key=lambda t: (t["quiet"] != "True", -int(t["stabilized"]), float(t["score"])))
    found = de["recommended"]
    # the optimizer's pick is the grid's best: as quiet, as many sets, and within the secondary terms' share
    assert found["quiet"] == (best["quiet"] == "True")
    assert found["stabilized"] == int(best["stabilized"])
    assert found["score"] <= float(best["score"]) + 1 / (2 * SMALL_ARGS["search_sets"])
    # the same setting evaluated by both runs gives the same measures (same sets, same seeds)
    again = next(t for t in points if float(t["eps"]) == found["setting"]["eps"]
                 and float(t["disturbance_bound"]) == found["setting"]["disturbance_bound"])
    assert float(again["score"]) == pytest.approx(found["score"], rel=1e-12)


def test_the_verification_uses_fresh_sets_and_reports_them(small):
    out, de, _ = small
    v = de["verification"]
    assert set(v) >= {"recommended", "paper"}
    for m in v.values():
        assert m["sets"] == SMALL_ARGS["verify_sets"]
        assert m["ci95"] == pytest.approx(verify.wilson(m["stabilized"], m["sets"]))
    rows = list(csv.DictReader((out / "de" / "enc12" / "verification.csv").open()))
    assert len(rows) == len(v) * SMALL_ARGS["verify_sets"]
    assert de["verify_seed"] != de["seed"]
    summary = json.loads((out / "de" / "enc12" / "summary.json").read_text())
    assert summary["recommended"]["setting"] == de["recommended"]["setting"]
    text = (out / "de" / "summary.md").read_text()
    assert "4096 counts/rev" in text and space.text(de["recommended"]["setting"]) in text
    assert (out / "de" / "enc12" / "pareto.png").is_file()
    assert not (out / "de" / "enc12" / "sensitivity.png").exists()  # --sensitivity-points 0: none drawn


def test_an_interrupted_design_resumes_from_its_journal(small, dist, tmp_path, monkeypatch):
    out, de, _ = small
    hw = [hardware.SENSORS["enc12"]]

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr(verify, "verify", interrupted)
        with pytest.raises(KeyboardInterrupt):
            job.run(hw, tmp_path, dist, SMALL, generations=3, population=3, **SMALL_ARGS)
    assert list((tmp_path / "enc12" / ".journal").glob("*.jsonl"))
    again = job.run(hw, tmp_path, dist, SMALL, generations=3, population=3, **SMALL_ARGS)["enc12"]
    assert again["search"]["resumed"] == again["search"]["evaluations"] == de["search"]["evaluations"]
    assert (tmp_path / "enc12" / "trials.csv").read_text() == (out / "de" / "enc12" / "trials.csv").read_text()
    assert not (tmp_path / "enc12" / ".journal").exists()


def test_a_design_redrawn_from_its_files_is_the_one_written(small, tmp_path):
    out, _, _ = small
    copy = tmp_path / "de"
    shutil.copytree(out / "de", copy)
    for path in [copy / "summary.md", *copy.glob("*/summary.md"), *copy.glob("*/*.png")]:
        path.unlink()
    p = cli("--replot", "--out-dir", str(copy))
    assert p.returncode == 0, p.stderr
    assert (copy / "enc12" / "summary.md").read_text() == (out / "de" / "enc12" / "summary.md").read_text()
    assert (copy / "summary.md").read_text() == (out / "de" / "summary.md").read_text()
    assert (copy / "enc12" / "pareto.png").is_file()
