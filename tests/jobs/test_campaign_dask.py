"""The campaign on Dask: the same results for 1 and 2 workers and on a cluster given by address, the
same as running each task in this process; a failing run is a result with its message; bad options
are refused. Small: 4 sets, 1.5 s."""

import csv
import math

import pytest
from distributed import LocalCluster

from sfjrm_cosim.__main__ import main
from sfjrm_cosim.jobs.campaign import driver, job, runner, sampling

N, STOP = 4, 1.5


@pytest.fixture(scope="module")
def dist(request):
    from pathlib import Path

    return Path(request.config.getoption("--dist-dir"))


@pytest.fixture(scope="module")
def setup(dist):
    return sampling.draw(N, 11), driver.configurations(dist, STOP)


@pytest.fixture(scope="module")
def one_worker(setup, dist):
    sets, configs = setup
    rows, info = driver.run(sets, configs, STOP, dist, workers=1, show_progress=False)
    assert info["workers"] == 1
    return rows


def in_process(sets, configs, dist):
    blobs = [(dist / f"{m}.fmu").read_bytes() for m in ("FlexibleJointPlant", "SmcHgoController")]
    return [runner.simulate(i, sets[i], name, configs[name], STOP, *blobs)
            for i in range(len(sets)) for name in configs]


def test_one_worker_equals_the_tasks_run_in_this_process(setup, dist, one_worker):
    sets, configs = setup
    assert one_worker == in_process(sets, configs, dist)
    assert [(r["index"], r["controller"]) for r in one_worker] == [(i, c) for i in range(N) for c in configs]
    assert all(r["error"] == "" and math.isfinite(r["final_theta1"]) for r in one_worker)


def test_two_workers_give_identical_results(setup, dist, one_worker):
    sets, configs = setup
    rows, info = driver.run(sets, configs, STOP, dist, workers=2, show_progress=False)
    assert info["workers"] == 2
    assert rows == one_worker


def test_an_existing_cluster_given_by_address(setup, dist, one_worker):
    sets, configs = setup
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        rows, info = driver.run(sets, configs, STOP, dist, scheduler=cluster.scheduler_address, show_progress=False)
    assert info["scheduler"] == cluster.scheduler_address and info["workers"] == 2
    assert rows == one_worker


def test_a_failing_run_is_a_result_with_the_fmus_message(setup, dist):
    _, configs = setup
    blobs = [(dist / f"{m}.fmu").read_bytes() for m in ("FlexibleJointPlant", "SmcHgoController")]
    row = runner.simulate(0, {"M": -1.0}, "sfc", configs["sfc"], STOP, *blobs)
    assert not row["stabilized"] and row["final_theta1"] == math.inf
    assert "M" in row["error"] and "Error" in row["error"]


def test_the_job_writes_the_report(tmp_path, dist, one_worker):
    summary = job.run(N, 11, 1, None, tmp_path, STOP, dist, show_progress=False)
    for name in ("runs.csv", "summary.md", "summary.json", "final_theta1.png", "peak_u.png", "verdicts.png"):
        assert (tmp_path / name).stat().st_size > 0
    with (tmp_path / "runs.csv").open() as f:
        records = list(csv.DictReader(f))
    assert [float(r["final_theta1"]) for r in records] == [r["final_theta1"] for r in one_worker]
    for name, c in summary["controllers"].items():
        assert c["stabilized"] == sum(r["stabilized"] == "True" for r in records if r["controller"] == name)
        assert c["ci95"][0] <= c["fraction"] <= c["ci95"][1]
    text = (tmp_path / "summary.md").read_text()
    assert "seed 11" in text
    assert text.splitlines()[2].startswith("Written by `python -m sfjrm_cosim campaign` in ")


@pytest.mark.parametrize("argv, message", [
    (["--n", "0"], "--n and --workers must be >= 1"),
    (["--workers", "0"], "--n and --workers must be >= 1"),
    (["--controller", "pid"], "unknown controller"),
    (["--stop-time", "0.5"], "must exceed the criterion's window"),
    (["--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "1"], "cannot reach the Dask scheduler"),
])
def test_bad_options_are_refused_with_a_message(argv, message, capsys, dist):
    with pytest.raises(SystemExit) as exit_info:
        main(["campaign", "--dist", str(dist), *argv])
    assert exit_info.value.code not in (0, None)
    assert message in capsys.readouterr().err + str(exit_info.value.code)
