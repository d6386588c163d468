"""The campaign on a real Dask cluster (`dask scheduler` and two `dask worker` processes on
127.0.0.1) with one worker killed by SIGKILL mid-run, and an interrupted campaign or sweep resumed:
every run present, none lost or repeated, the files the same as an uninterrupted run's."""

import csv
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from distributed import Client

N = 120  # sets: 360 runs of 10 s, about 4 s on 2 workers; long enough to interrupt mid-run
DASK = Path(sys.executable).parent / "dask"


def campaign(out: Path, dist_dir: Path, *args) -> list[str]:
    return [sys.executable, "-m", "sfjrm_cosim", "campaign", "--n", str(N), "--seed", "3", "--dist", str(dist_dir),
            "--out-dir", str(out), "--no-progress", *args]


def default_sigint():
    """In the child, before Python starts: SIGINT to its default, so that Python turns it into
    KeyboardInterrupt (a pytest-xdist worker ignores SIGINT, and an ignored signal is inherited)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def journal_rows(out: Path) -> int:
    return sum(len(p.read_text().splitlines()) for p in out.glob(".journal/*.jsonl"))


def wait_for(condition, timeout: float, what: str):
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            pytest.fail(f"timed out after {timeout:g} s waiting for {what}")
        time.sleep(0.05)


def rows_of(path: Path) -> list[dict]:
    with path.open() as f:
        return list(csv.DictReader(f))


def tables(summary: Path) -> list[str]:
    """summary.md without the lines that say when and how fast it ran."""
    return [line for line in summary.read_text().splitlines()
            if not line.startswith("Written by") and "wall time" not in line]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory, dist_dir):
    """The campaign on the embedded LocalCluster, never interrupted: what the others must equal."""
    out = tmp_path_factory.mktemp("uninterrupted")
    subprocess.run(campaign(out, dist_dir), check=True, capture_output=True, text=True)
    assert not (out / ".journal").exists()  # removed once the files are written
    return out


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two workers, each its own process; yields (address, worker processes)."""
    scheduler_file = tmp_path / "scheduler.json"
    processes = [subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                   "--scheduler-file", scheduler_file], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        wait_for(scheduler_file.exists, 60, "the scheduler")
        workers = [subprocess.Popen([DASK, "worker", "--scheduler-file", scheduler_file, "--nthreads", "1", "--no-nanny",
                                     "--no-dashboard", "--memory-limit", "0", "--name", f"w{i}"],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for i in range(2)]
        processes += workers
        with Client(scheduler_file=str(scheduler_file), timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
            address = client.scheduler.address
        yield address, workers
    finally:
        for p in processes:
            p.kill()
            p.wait()


def test_a_worker_killed_mid_run_loses_no_run(cluster, tmp_path, dist_dir, uninterrupted):
    address, workers = cluster
    out = tmp_path / "cluster"
    job = subprocess.Popen(campaign(out, dist_dir, "--scheduler", address), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True)
    wait_for(lambda: journal_rows(out) >= N // 2 or job.poll() is not None, 120, "a quarter of the runs")
    assert job.poll() is None, "the campaign finished before a worker could be killed: raise N"
    workers[0].send_signal(signal.SIGKILL)
    output, _ = job.communicate(timeout=300)
    assert job.returncode == 0, output
    assert workers[0].wait() == -signal.SIGKILL
    assert f"{3 * N} runs on 2 worker(s)" in output
    assert rows_of(out / "runs.csv") == rows_of(uninterrupted / "runs.csv")
    assert tables(out / "summary.md") == tables(uninterrupted / "summary.md")


@pytest.mark.parametrize("how", ["Ctrl-C", "SIGKILL of the client and its cluster"])
def test_an_interrupted_campaign_resumes_where_it_stopped(how, tmp_path, dist_dir, uninterrupted):
    out = tmp_path / "resumed"
    job = subprocess.Popen(campaign(out, dist_dir), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           start_new_session=True, preexec_fn=default_sigint)
    wait_for(lambda: journal_rows(out) >= N // 2 or job.poll() is not None, 120, "some runs in the journal")
    assert job.poll() is None, "the campaign finished before it could be interrupted: raise N"
    if how == "Ctrl-C":
        os.killpg(job.pid, signal.SIGINT)
        output, _ = job.communicate(timeout=120)
        assert job.returncode != 0 and "interrupted" in output and "resumes" in output, output
    else:
        os.killpg(job.pid, signal.SIGKILL)
        job.communicate(timeout=60)
    kept = journal_rows(out)
    assert 0 < kept < 3 * N
    assert not (out / "runs.csv").exists()

    again = subprocess.run(campaign(out, dist_dir), capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stdout + again.stderr
    done, todo = map(int, re.search(r": (\d+) of \d+ runs done before, (\d+) to run", again.stdout).groups())
    # Every kept run is reused and only the others are computed (none lost, none repeated).
    assert done == kept and done + todo == 3 * N
    assert rows_of(out / "runs.csv") == rows_of(uninterrupted / "runs.csv")
    assert tables(out / "summary.md") == tables(uninterrupted / "summary.md")
    assert not (out / ".journal").exists()


def test_an_interrupted_sweep_resumes_to_the_same_files(tmp_path, dist_dir):
    sweep = ["--sweep", "disturbance_bound=10,50", "--n", "40"]

    def command(out):
        return [a for a in campaign(out, dist_dir) if a not in ("--n", str(N))] + sweep

    whole = tmp_path / "whole"
    subprocess.run(command(whole), check=True, capture_output=True)
    out = tmp_path / "resumed"
    job = subprocess.Popen(command(out), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    wait_for(lambda: journal_rows(out / "sweep") >= 20 or job.poll() is not None, 120, "some sweep runs")
    assert job.poll() is None, "the sweep finished before it could be interrupted"
    os.killpg(job.pid, signal.SIGKILL)
    job.wait()
    assert 0 < journal_rows(out / "sweep")
    subprocess.run(command(out), check=True, capture_output=True)
    assert rows_of(out / "sweep" / "sweep.csv") == rows_of(whole / "sweep" / "sweep.csv")
    assert tables(out / "sweep" / "summary.md") == tables(whole / "sweep" / "summary.md")
