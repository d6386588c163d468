"""The campaign on Dask: all parameter sets drawn up front, one task per (set, controller), results
gathered in index order, so that they do not depend on the number of workers or on scheduling.

By default an embedded ``LocalCluster`` (``workers`` processes, one thread each); with ``scheduler``
an existing cluster (``tcp://host:port``), whose workers need this package (``pip install -e python/``)
and the pinned packages (tests/requirements.txt) installed in their environment.
"""

import logging
import time
from contextlib import contextmanager
from pathlib import Path

import dask
from distributed import Client, LocalCluster, as_completed
from tqdm import tqdm

from sfjrm_cosim.jobs.campaign.journal import Journal, digest
from sfjrm_cosim.jobs.campaign.runner import simulate
from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate
from sfjrm_cosim.metrics import estimate_limits as limits_of

# The controller configurations. Steps: the largest at which verdicts and metrics agree with h/10
# (`python -m sfjrm_cosim campaign --check-convergence 30`); see README, "Robustness campaign".
CONTROLLERS = {
    # State feedback: xi1..xi4 from the plant.
    "sfc": {"output_feedback": False, "step": 1e-3, "ctrl": {}},
    # Output feedback, the paper's eps = 0.01 with the standard remedies for peaking: observer started
    # at the first measurement, estimates saturated to twice the nominal state-feedback peaks.
    "ofc_remedies": {"output_feedback": True, "step": 5e-4, "ctrl": {"eps": 0.01, "observer_init_from_y": True}},
    # Output feedback as published (observer from 0, no estimate limits) at the paper's eps = 0.1.
    "ofc_eps0.1": {"output_feedback": True, "step": 2e-3, "ctrl": {"eps": 0.1}},
    # The remedies at eps = 0.001: the largest step of 5e-5, 1e-4, 2e-4 (below the controller's trusted
    # 4e-4 s) whose verdicts agree with h/10 on the first 30 sets (`--check-convergence 30`); the step
    # table's 5e-5 s is for the observer started from 0, whose peaking the remedies remove.
    "ofc_remedies_eps0.001": {"output_feedback": True, "step": 2e-4,
                              "ctrl": {"eps": 0.001, "observer_init_from_y": True}},
    # Output feedback exactly as published (eps = 0.01, observer from 0) at the step the step table
    # gives for it: ~15x the cost of the others, so only on request (--controller ofc_published).
    "ofc_published": {"output_feedback": True, "step": 1e-4, "ctrl": {"eps": 0.01}},
}
DEFAULT = ["sfc", "ofc_remedies", "ofc_eps0.1"]


def estimate_limits(dist: Path, stop_time: float) -> dict[str, float]:
    """xi_hat_limit1..4: twice the peaks of |xi_i| of state feedback on the nominal plant (what a
    designer who knows only the nominal model computes; as the main job does)."""
    sfc = CONTROLLERS["sfc"]
    r = cosimulate(Case(step=sfc["step"], stop_time=stop_time, output_feedback=False,
                        plant_fmu=dist / "FlexibleJointPlant.fmu", controller_fmu=dist / "SmcHgoController.fmu"))
    return limits_of(r)


def configurations(dist: Path, stop_time: float, names=None, step_divisor: float = 1.0) -> dict:
    """The controller configurations to run (DEFAULT if names is None), steps divided by step_divisor."""
    names = list(DEFAULT) if names is None else list(dict.fromkeys(names))
    unknown = [n for n in names if n not in CONTROLLERS]
    if unknown:
        raise ValueError(f"unknown controller(s) {unknown}; known: {list(CONTROLLERS)}")
    limits = estimate_limits(dist, stop_time)
    out = {}
    for name in names:
        config = {**CONTROLLERS[name], "ctrl": dict(CONTROLLERS[name]["ctrl"])}
        config["step"] = config["step"] / step_divisor
        if config["ctrl"].get("observer_init_from_y"):
            config["ctrl"].update(limits)
        out[name] = config
    return out


# Dask's nanny starts its workers with MALLOC_TRIM_THRESHOLD_=65536, which also fixes glibc's mmap
# threshold at 128 KiB: every run's few MB of trace and every numpy temporary of a metric is then
# mapped, faulted in and unmapped again, on every run. The embedded cluster's workers keep freed
# memory for the next run instead (a cluster of the user's: see docs/campaign.md).
WORKER_MALLOC = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": str(64 << 20),
                 "distributed.nanny.pre-spawn-environ.MALLOC_MMAP_THRESHOLD_": str(32 << 20)}


@contextmanager
def client_for(workers: int, scheduler: str | None, connect_timeout: float = 10.0):
    """A client of the given scheduler, or of an embedded LocalCluster with ``workers`` processes."""
    if scheduler:
        try:
            client = Client(scheduler, timeout=connect_timeout)
        except (OSError, TimeoutError) as e:
            raise ConnectionError(f"cannot reach the Dask scheduler {scheduler} within {connect_timeout:g} s: {e}") from e
        with client:
            yield client
        return
    if workers < 1:
        raise ValueError(f"--workers must be >= 1, got {workers}")
    with dask.config.set(WORKER_MALLOC), LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.CRITICAL) as cluster, Client(cluster) as client:
        yield client


def batches(items: list, workers: int, per_worker: int = 16, largest: int = 64) -> list[list]:
    """``items`` in consecutive batches, one Dask task each: about ``per_worker`` batches per worker (so
    that a lost worker costs little and the progress bar moves), at most ``largest`` runs in one."""
    size = max(1, min(largest, -(-len(items) // max(1, workers * per_worker))))
    return [items[i:i + size] for i in range(0, len(items), size)]


def simulate_batch(batch: list, stop_time: float, plant_fmu: bytes, controller_fmu: bytes, master: str) -> list:
    """The rows of a batch of (index, set, controller name, configuration)."""
    return [simulate(i, params, name, config, stop_time, plant_fmu, controller_fmu, master)
            for i, params, name, config in batch]


def run(sets: list[dict], configs: dict, stop_time: float, dist: Path, workers: int = 2,
        scheduler: str | None = None, show_progress: bool = True, connect_timeout: float = 10.0,
        master: str = "native", journal_dir: Path | None = None):
    """Co-simulate every set with every configuration. Returns (rows in (set, controller) order, info).

    ``master``: "native" (the Rust master) or "fmpy", the same rows. ``journal_dir``: keep every
    finished row there (`journal.Journal`) and skip those a previous, interrupted run of the same
    arguments finished; the job removes it (`forget`) once its files are written."""
    blobs = {k: (dist / f"{m}.fmu").read_bytes() for k, m in
             (("plant_fmu", "FlexibleJointPlant"), ("controller_fmu", "SmcHgoController"))}
    tasks = [(i, name) for i in range(len(sets)) for name in configs]
    book = None
    if journal_dir is not None:
        book = Journal(journal_dir, digest(sets, configs, stop_time, blobs["plant_fmu"], blobs["controller_fmu"]))
    done = book.done if book else {}
    todo = [(i, sets[i], name, configs[name]) for i, name in tasks if Journal.task([i, name]) not in done]
    resumed = len(tasks) - len(todo)
    if book:
        print(f"journal {book.path}: {resumed} of {len(tasks)} runs done before, {len(todo)} to run", flush=True)
    t0 = time.perf_counter()
    try:
        with client_for(workers, scheduler, connect_timeout) as client:
            n_workers = len(client.scheduler_info(n_workers=-1)["workers"])
            t1 = time.perf_counter()
            rows = dict(done)
            if todo:
                fmus = {k: client.scatter(v, broadcast=True) for k, v in blobs.items()}
                futures = client.map(simulate_batch, batches(todo, n_workers), stop_time=stop_time, master=master,
                                     pure=False, **fmus)
                with tqdm(total=len(tasks), initial=resumed, unit="run", disable=not show_progress,
                          desc="co-simulations", smoothing=0.1) as bar:
                    for future in as_completed(futures):  # each batch kept as soon as it arrives
                        batch = future.result()
                        for row in batch:
                            key = [row["index"], row["controller"]]
                            rows[Journal.task(key)] = row
                            if book:
                                book.record(key, row)
                        bar.update(len(batch))
            t2 = time.perf_counter()
    finally:
        if book:
            book.close()
    ordered = [rows[Journal.task([i, name])] for i, name in tasks]
    info = {"workers": n_workers, "scheduler": scheduler or "embedded LocalCluster", "master": master,
            "wall_time_s": time.perf_counter() - t0, "compute_time_s": t2 - t1, "runs": len(tasks)}
    return ordered, info


def forget(journal_dir: Path):
    """Remove the journals of a finished run (call once its results are written): the folder is its
    output folder's, which one run writes at a time."""
    for path in Path(journal_dir).glob("*.jsonl"):
        path.unlink()
    if Path(journal_dir).is_dir() and not any(Path(journal_dir).iterdir()):
        Path(journal_dir).rmdir()
