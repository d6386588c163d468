"""`python -m sfjrm_cosim design`: for each hardware asked for, the search (or the exhaustive grid),
the paper's setting at each eps of the sensor study, the sensitivity around the best, and the
verification of three settings on fresh sets: the recommended one, the paper's, and the paper's with
the eps the sensor study's rule picks. Writes OUT/<hardware>/ and OUT/summary.md (every hardware
designed into OUT so far). An interrupted design resumes from its journal (OUT/<hardware>/.journal/).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

from tqdm import tqdm

from sfjrm_cosim.jobs.campaign import sampling
from sfjrm_cosim.jobs.campaign.driver import client_for, forget
from sfjrm_cosim.jobs.campaign.journal import Journal, digest
from sfjrm_cosim.jobs.design import evaluate, hardware, objective, report, search, space, verify
from sfjrm_cosim.jobs.design.hardware import Hardware
from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate
from sfjrm_cosim.metrics import settling_time
from sfjrm_cosim.provenance import Origin
from sfjrm_cosim.jobs.sensor_study import grid

VERIFY_SEED_OFFSET = 1000
"""The verification sets are drawn with seed + 1000: never the search's sets."""
POLISH_ROUNDS = 4
"""At most this many sensitivity rounds, each through the best of the one before (a coordinate search)."""
NOISE_STRIDE = 1_000_000
"""The encoder's noise seed of set i: seed x 1e6 + i (search) or (seed + 1000) x 1e6 + i (verification)."""


def nominal_settling_time(dist: Path, hw: Hardware) -> float:
    """The settling time (into the campaign's 0.01 rad) of the paper's state feedback on the nominal
    model at a fine step: the time scale the sample period must be well below."""
    r = cosimulate(Case(step=1e-3, stop_time=evaluate.STOP_TIME, output_feedback=False, ctrl={"u_max": hw.u_max},
                        plant_fmu=dist / "FlexibleJointPlant.fmu", controller_fmu=dist / "SmcHgoController.fmu",
                        master="native"))
    return settling_time(r.time, r.theta1, 0.01)


def best_eps(trials: list[dict], u_max: float) -> float:
    """The sensor study's rule on this hardware: among the paper's setting at each eps of its grid,
    the eps of the smallest RMS tracking error whose u does not chatter in tracking (NaN if none)."""
    quiet = [t for t in trials if math.isfinite(t["tracking_rms_error"])
             and t["tracking_rms_du"] <= objective.MAX_DU * u_max]
    return min(quiet, key=lambda t: t["tracking_rms_error"])["setting"]["eps"] if quiet else math.nan


def design(client, n_workers: int, hw: Hardware, free, fixed: dict, out: Path, blobs: dict, *, seed: int,
           search_sets: int, verify_sets: int, generations: int, population: int, grid_per_range: int | None,
           sensitivity_points: int, show_progress: bool, origin: Origin) -> dict:
    """Design for one hardware into ``out``; its summary."""
    t0 = time.perf_counter()
    sets = sampling.draw(search_sets, seed, hw.uncertainty)
    fresh = sampling.draw(verify_sets, seed + VERIFY_SEED_OFFSET, hw.uncertainty)
    what = {"hardware": hw.as_dict(), "space": [p.__dict__ for p in free], "fixed": fixed, "seed": seed,
            "sets": search_sets, "generations": generations, "population": population, "grid": grid_per_range,
            "criteria": [objective.MAX_DU, objective.MAX_CLAMP]}
    book = Journal(out / ".journal", digest(what, *blobs.values()))
    points = search.grid_points(free, fixed, grid_per_range) if grid_per_range else None
    total = len(grid.EPS) + (len(points) if points else search.budget(free, generations, population))
    bar = tqdm(total=total, unit="setting", desc=f"design {hw.name}", disable=not show_progress, smoothing=0.1)
    try:
        ev = search.Evaluator(client, hw, sets, seed * NOISE_STRIDE, blobs, bar, book)
        paper = ev.evaluate([{**space.PAPER, "eps": e} for e in grid.EPS])
        if points:
            ev.evaluate(points)
            method = {"method": "grid", "points": len(points), "grid_per_range": grid_per_range}
            candidates = [ev.cache[space.key(p)] for p in points]
        else:
            de = search.differential_evolution_search(ev, free, fixed, seed, generations, population)
            method = {"method": "differential evolution", **{k: de[k] for k in ("nit", "nfev", "message")}}
            candidates = [t for t in ev.trials if t not in paper]
        recommended = min(candidates, key=lambda t: t["score"])
        if min(paper, key=lambda t: t["score"])["score"] < recommended["score"]:
            recommended = min(paper, key=lambda t: t["score"])  # the paper's setting at some eps beat the search
        sens, rounds = {}, 0
        while sensitivity_points:
            # the sensitivity around the best, which is also a coordinate search: a better point on one
            # of its lines becomes the best and the lines are drawn again through it
            rounds += 1
            bar.total += sensitivity_points * len(free)
            sens = search.sensitivity(ev, free, recommended["setting"], sensitivity_points)
            better = min((t for ts in sens.values() for t in ts), key=lambda t: t["score"])
            if better["score"] >= recommended["score"] or rounds == POLISH_ROUNDS:
                break
            recommended = better
        bar.close()
        eps = best_eps(paper, hw.u_max)
        settings = {"recommended": recommended["setting"], "paper": dict(space.PAPER)}
        if math.isfinite(eps) and eps != space.PAPER["eps"]:
            settings["paper_best_eps"] = {**space.PAPER, "eps": eps}
        vbar = tqdm(total=len(settings) * verify_sets, unit="run", desc=f"verify {hw.name}", disable=not show_progress)
        checked = verify.verify(client, ev.fmus, hw, settings, fresh, (seed + VERIFY_SEED_OFFSET) * NOISE_STRIDE,
                                n_workers, vbar)
        vbar.close()
    finally:
        book.close()
    summary = {"written_by": origin.line(), "hardware": hw.as_dict(), "label": hw.label(),
               "space": [p.text() for p in free], "fixed": fixed, "seed": seed,
               "verify_seed": seed + VERIFY_SEED_OFFSET, "search_sets": search_sets, "verify_sets": verify_sets,
               "search": {**method, "evaluations": len(ev.trials), "resumed": ev.resumed, "polish_rounds": rounds,
                          "generations": generations, "population": population},
               "criteria": {"max_du": objective.MAX_DU * hw.u_max, "max_clamp": objective.MAX_CLAMP},
               "recommended": recommended, "paper_eps_scan": paper, "paper_best_eps": eps,
               "verification": {k: {**{f: v for f, v in m.items() if f != "rows"},
                                    "settling_percentiles": verify.settling_percentiles(m["rows"]),
                                    "holds": verify.holds(m)} for k, m in checked.items()},
               "sensitivity": sens, "wall_time_s": time.perf_counter() - t0}
    report.write_hardware(out, summary, ev.trials, {k: m["rows"] for k, m in checked.items()})
    forget(out / ".journal")
    return summary


def run(hardwares: list[Hardware], out: Path, dist: Path, space_texts=None, *, seed: int = 1, search_sets: int = 100,
        verify_sets: int = 1000, generations: int = 12, population: int = 6, grid_per_range: int | None = None,
        sensitivity_points: int = 7, workers: int = 2, scheduler: str | None = None, connect_timeout: float = 10.0,
        show_progress: bool = True, origin: Origin | None = None) -> dict:
    """Design for each of ``hardwares``: every check is made before any run."""
    origin = Origin.of(origin, "design")
    free, fixed = space.parse(space_texts)
    if search_sets < 1 or verify_sets < 1:
        raise ValueError("--search-sets and --verify-sets must be >= 1")
    if grid_per_range is None and (generations < 0 or population < 1):
        raise ValueError("--generations must be >= 0 and --population >= 1")
    if grid_per_range is not None and grid_per_range < 2:
        raise ValueError("--grid needs at least 2 values per range")
    if sensitivity_points < 0 or sensitivity_points == 1:
        raise ValueError("--sensitivity-points must be 0 (none) or >= 2")
    names = [h.name for h in hardwares]
    if len(set(names)) != len(names):
        raise ValueError(f"a hardware is asked for twice: {names}")
    for fmu in evaluate.FMUS.values():
        if not (dist / f"{fmu}.fmu").is_file():
            raise SystemExit(f"design: {dist / fmu}.fmu not found (run `cargo xtask dist` first)")
    for h in hardwares:
        hardware.check(h)
    settle = {h.u_max: nominal_settling_time(dist, h) for h in hardwares}
    for h in hardwares:
        hardware.check(h, settle[h.u_max])
    blobs = {k: (dist / f"{m}.fmu").read_bytes() for k, m in evaluate.FMUS.items()}
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    try:
        with client_for(workers, scheduler, connect_timeout) as client:
            n_workers = len(client.scheduler_info(n_workers=-1)["workers"])
            for h in hardwares:
                s = design(client, n_workers, h, free, fixed, out / h.name, blobs, seed=seed,
                           search_sets=search_sets, verify_sets=verify_sets, generations=generations,
                           population=population, grid_per_range=grid_per_range,
                           sensitivity_points=sensitivity_points, show_progress=show_progress, origin=origin)
                results[h.name] = s
                print(report.line(s), flush=True)
    except ConnectionError as e:
        raise SystemExit(f"design: {e}") from None
    table = report.write_table(out)
    print(f"wrote {out}/summary.md ({table} hardware)")
    return results


def load(path: Path) -> dict:
    return json.loads(path.read_text())
