"""The disturbance-bound sweep: the same sets for every value, one row per (set, controller, value) in
an order that does not depend on the workers, the smallest-value selection, bad --sweep values refused.
Small: 3 sets, 2 values, 1.5 s."""

import csv
import json

import pytest

from sfjrm_cosim.__main__ import main
from sfjrm_cosim.jobs.campaign import driver, job, report, runner, sampling, sweep, sweep_report

N, SEED, STOP, VALUES = 3, 11, 1.5, "disturbance_bound=5,100"


@pytest.fixture(scope="module")
def dist(request):
    from pathlib import Path

    return Path(request.config.getoption("--dist-dir"))


@pytest.fixture(scope="module")
def configs(dist):
    name, values = sweep.parse(VALUES)
    return sweep.configurations(driver.configurations(dist, STOP, sweep.CONTROLLERS), name, values)


@pytest.fixture(scope="module")
def written(tmp_path_factory, dist):
    out = tmp_path_factory.mktemp("campaign")
    summary = job.run(N, SEED, 2, None, out, STOP, dist, show_progress=False, sweep_text=VALUES)
    with (out / "sweep" / "sweep.csv").open() as f:
        return out / "sweep", summary, list(csv.DictReader(f))


def test_parse_sorts_and_deduplicates_the_values():
    assert sweep.parse(" disturbance_bound = 20, 5,5 ,1e2") == ("disturbance_bound", [5.0, 20.0, 100.0])


def test_the_tasks_cover_every_set_controller_and_value_once(configs):
    controllers = ["sfc", "ofc_remedies", "ofc_remedies_eps0.001"]
    assert [(c["controller"], c["value"]) for c in configs.values()] == [(c, v) for v in (5.0, 100.0) for c in controllers]
    assert all(c["ctrl"]["disturbance_bound"] == c["value"] for c in configs.values())
    assert configs["ofc_remedies disturbance_bound=5"]["ctrl"]["eps"] == 0.01
    assert configs["ofc_remedies_eps0.001 disturbance_bound=5"]["ctrl"]["eps"] == 0.001


def test_two_workers_give_the_tasks_run_in_this_process_in_index_order(dist, configs):
    sets = sweep.with_nominal(sampling.draw(N, SEED))
    rows, info = driver.run(sets, configs, STOP, dist, workers=2, show_progress=False)
    blobs = [(dist / f"{m}.fmu").read_bytes() for m in ("FlexibleJointPlant", "SmcHgoController")]
    assert info["workers"] == 2 and info["runs"] == (N + 1) * len(configs)
    assert rows == [runner.simulate(i, sets[i], name, configs[name], STOP, *blobs)
                    for i in range(N + 1) for name in configs]


def test_one_row_per_set_controller_and_value_with_the_same_sets_for_every_value(written):
    _, summary, rows = written
    keys = [(int(r["index"]), r["controller"], float(r["disturbance_bound"])) for r in rows]
    assert sorted(keys) == sorted((i, c, v) for i in range(N) for c in sweep.CONTROLLERS for v in (5.0, 100.0))
    sets = sampling.draw(N, SEED)
    for r in rows:
        assert {k: float(r[k]) for k in sampling.NAMES} == sets[int(r["index"])]
    for c in summary["controllers"].values():
        assert [e["runs"] for e in c["values"]] == [N, N]


def test_the_job_writes_the_files_with_their_command(written):
    out, summary, _ = written
    for name in ("sweep.csv", "summary.md", "summary.json", "sweep.png"):
        assert (out / name).stat().st_size > 0, name
    text = (out / "summary.md").read_text()
    assert text.splitlines()[2].startswith(f"Written by `python -m sfjrm_cosim campaign --sweep {VALUES}` in ")
    assert json.loads((out / "summary.json").read_text())["theory"]["sup"] == pytest.approx(summary["theory"]["sup"])
    for c in summary["controllers"].values():
        for e in c["values"]:
            assert 0.0 <= e["mean_clamp_fraction"] <= 1.0 and e["ci95"][0] <= e["fraction"] <= e["ci95"][1]


def entries(counts, runs):
    """Synthetic entries: counts[v] of `runs` sets stabilized at value v."""
    return [{"value": v, **report.fraction([{"stabilized": i < k, "error": ""} for i in range(runs)])}
            for v, k in counts.items()]


def test_the_smallest_value_needs_99_percent_and_a_lower_bound_of_95_percent():
    # 296 / 300 = 0.987 < 0.99; 297 / 300 = 0.99 with the lower bound 0.971
    assert sweep.smallest(entries({5: 100, 20: 296, 50: 297, 100: 300}, 300)) == 50
    assert sweep.smallest(entries({5: 100, 20: 300, 50: 297}, 300)) == 20
    # 20 / 20: the lower bound is 0.025^(1/20) = 0.832 < 0.95
    few = entries({5: 20, 10: 20}, 20)
    assert few[0]["ci95"][0] == pytest.approx(0.025 ** (1 / 20))
    assert sweep.smallest(few) is None
    s = {"parameter": "disturbance_bound", "values": [5, 10], "controllers": {"sfc": {"values": few}}}
    assert sweep_report.smallest_text(s, "sfc") == "none up to 10"


@pytest.mark.parametrize("text, message", [
    ("reaching_gain=5,10", "unknown parameter 'reaching_gain'"),
    ("disturbance_bound=5,abc", "'abc' is not a number"),
    ("disturbance_bound=5,0", "must be positive"),
    ("disturbance_bound=-5", "must be positive"),
    ("disturbance_bound=5,inf", "must be positive and finite"),
    ("disturbance_bound", "expected NAME=V1,V2,..."),
])
def test_bad_sweep_values_are_refused_with_a_message(text, message, capsys, dist, tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        main(["campaign", "--dist", str(dist), "--out-dir", str(tmp_path), "--sweep", text])
    assert exit_info.value.code not in (0, None)
    assert message in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_what_n_sets_resolve():
    r = sweep.resolution(300)
    assert r["needed"] == 297 and r["ci95_at_needed"][0] >= 0.95  # 296 / 300 = 0.987 < 0.99
    assert 0.05 < r["half_width_at_half"] < 0.06  # about 1.96 sqrt(0.25 / 300) = 0.057
    assert sweep.resolution(20)["needed"] is None  # 20 / 20: the lower bound 0.832
    assert "cannot hold" in sweep_report.resolution_text(20, {"fraction": 0.99, "ci95_low": 0.95})


def test_the_range_where_the_claim_holds_and_where_it_fails_again():
    assert sweep.holding_range(entries({5: 100, 50: 300, 100: 300, 200: 250, 400: 300}, 300)) == (50, 100, 200)
    assert sweep.holding_range(entries({5: 100, 50: 300, 100: 300}, 300)) == (50, None, None)
    assert sweep.holding_range(entries({5: 100, 50: 200}, 300)) is None
    s = {"parameter": "L", "values": [5, 50, 100, 200],
         "controllers": {"sfc": {"values": entries({5: 100, 50: 300, 100: 300, 200: 250}, 300)}}}
    assert sweep_report.smallest_text(s, "sfc") == "L >= 50 (holds up to 100, not at 200)"


def test_the_loop_gain_of_the_held_u_in_the_boundary_layer():
    # beta h / phi = (L + k) h / phi: (50 + 10) 1e-3 / 0.05 = 1.2
    assert sweep.loop_gain({"step": 1e-3, "ctrl": {}}, 50.0) == pytest.approx(1.2)
    assert sweep.loop_gain({"step": 1e-3, "ctrl": {"boundary_layer": 0.5}}, 90.0) == pytest.approx(0.2)
    assert sweep.loop_gain({"step": 1e-3, "ctrl": {"boundary_layer": 0.0}}, 5.0) == float("inf")
