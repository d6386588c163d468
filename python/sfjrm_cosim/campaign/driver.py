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

from distributed import Client, LocalCluster, progress

from sfjrm_cosim.campaign.runner import simulate
from sfjrm_cosim.master import Case, cosimulate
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
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.CRITICAL) as cluster, Client(cluster) as client:
        yield client


def run(sets: list[dict], configs: dict, stop_time: float, dist: Path, workers: int = 2,
        scheduler: str | None = None, show_progress: bool = True, connect_timeout: float = 10.0):
    """Co-simulate every set with every configuration. Returns (rows in (set, controller) order, info)."""
    blobs = {k: (dist / f"{m}.fmu").read_bytes() for k, m in
             (("plant_fmu", "FlexibleJointPlant"), ("controller_fmu", "SmcHgoController"))}
    tasks = [(i, name) for i in range(len(sets)) for name in configs]
    t0 = time.perf_counter()
    with client_for(workers, scheduler, connect_timeout) as client:
        n_workers = len(client.scheduler_info(n_workers=-1)["workers"])
        t1 = time.perf_counter()
        fmus = {k: client.scatter(v, broadcast=True) for k, v in blobs.items()}
        futures = client.map(simulate, [i for i, _ in tasks], [sets[i] for i, _ in tasks],
                             [name for _, name in tasks], [configs[name] for _, name in tasks],
                             stop_time=stop_time, pure=False, **fmus)
        if show_progress:
            progress(futures)
        rows = client.gather(futures)
        t2 = time.perf_counter()
    info = {"workers": n_workers, "scheduler": scheduler or "embedded LocalCluster",
            "wall_time_s": time.perf_counter() - t0, "compute_time_s": t2 - t1, "runs": len(tasks)}
    return rows, info
