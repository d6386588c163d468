"""`python -m sfjrm_cosim sensor`: every eps of `grid.EPS` with every sensor of `grid.SENSORS`, in
regulation and in tracking, on Dask (an embedded LocalCluster by default, or ``--scheduler``), then
the tables, the best eps per sensor, the theory's exponent, heat maps and curves, and
OUT/summary.md. Results depend only on ``seed`` (not on the workers or their order)."""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path

from distributed import progress

from sfjrm_cosim.jobs.campaign.driver import client_for
from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate
from sfjrm_cosim.metrics import estimate_limits
from sfjrm_cosim.provenance import Origin, finite
from sfjrm_cosim.jobs.sensor_study import analysis, figures, grid, report, task

FMUS = {"plant_fmu": "FlexibleJointPlant", "controller_fmu": "SmcHgoController", "sensor_fmu": "EncoderSensor"}


def remedies(dist: Path, scenario: grid.Scenario) -> dict:
    """Observer started at y, estimates limited to twice the peaks of xi1..xi4 of state feedback on the
    nominal plant in this scenario (what a designer who knows only the nominal model computes, as the
    main job and the campaign do)."""
    plant = {k: v for k, v in scenario.plant if k not in dict(grid.PLANT)}
    r = cosimulate(Case(step=grid.STEP, stop_time=scenario.stop_time, output_feedback=False, plant=plant,
                        reference=scenario.reference, plant_fmu=dist / "FlexibleJointPlant.fmu",
                        controller_fmu=dist / "SmcHgoController.fmu"))
    return {"observer_init_from_y": True, **estimate_limits(r)}


def run(out: Path, dist: Path, seed: int = 1, workers: int = 2, scheduler: str | None = None,
        show_progress: bool = True, connect_timeout: float = 10.0, origin: Origin | None = None,
        master: str = "native") -> dict:
    origin = Origin.of(origin, "sensor")
    for name in FMUS.values():
        if not (dist / f"{name}.fmu").is_file():
            raise SystemExit(f"sensor: {dist / name}.fmu not found (run `cargo xtask dist` first)")
    out.mkdir(parents=True, exist_ok=True)
    ctrl = {s.name: remedies(dist, s) for s in grid.SCENARIOS}
    tasks = grid.tasks(seed)
    blobs = {k: (dist / f"{m}.fmu").read_bytes() for k, m in FMUS.items()}
    t0 = time.perf_counter()
    try:
        with client_for(workers, scheduler, connect_timeout) as client:
            n_workers = len(client.scheduler_info(n_workers=-1)["workers"])
            fmus = {k: client.scatter(v, broadcast=True) for k, v in blobs.items()}
            futures = client.map(task.run, tasks, [ctrl[t.scenario] for t in tasks], pure=False, master=master,
                                 **fmus)
            if show_progress:
                progress(futures)
            rows = client.gather(futures)
    except ConnectionError as e:
        raise SystemExit(f"sensor: {e}") from None
    info = {"runs": len(rows), "workers": n_workers, "scheduler": scheduler or "embedded LocalCluster",
            "wall_time_s": time.perf_counter() - t0, "seed": seed}

    write_runs(out / "runs.csv", rows)
    results = {s.name: {"theory": analysis.theory(rows, s.name),
                        "best": {m: analysis.best_eps(rows, s.name, m) for m in analysis.CONTROL_MEASURES},
                        "limits": ctrl[s.name]} for s in grid.SCENARIOS}
    pngs = figures.draw(out, rows, results)
    summary = {"written_by": origin.line(), **info, "results": results}
    (out / "summary.json").write_text(json.dumps(finite(summary), indent=1, allow_nan=False) + "\n")
    report.write(out / "summary.md", rows, summary, pngs)
    for line in report.lines(summary):
        print(line)
    print(f"{info['runs']} runs on {n_workers} worker(s) in {info['wall_time_s']:.1f} s; wrote {out}/summary.md")
    return summary


def write_runs(path: Path, rows):
    columns = ["index", "scenario", "sensor", "eps", "noise_seed", *task.MEASURES, "error"]
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{row[k]:.6g}" if isinstance(row[k], float) else row[k]) for k in columns})
