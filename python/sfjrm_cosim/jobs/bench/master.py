"""The native master in the benchmark: its loop against the FMUs' own calls (the Rust benchmark
`master/benches/closed_loop.rs`, results/bench_master.json), and the fmpy master against the native one
on the same cases, per communication step, runs interleaved in this process."""

from __future__ import annotations

import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate
from sfjrm_cosim.trajectory import RestToRest

COMMAND = "cargo bench -p sfjrm_master --bench closed_loop -- dist --out results/bench_master.json"
NATIVE_LIMIT = 1.5  # the native master per step over the FMUs' own calls, at most
FMPY_LIMIT = 50.0  # the fmpy master per step over the native master, at least


def cases(dist: Path) -> list[tuple[str, Case]]:
    """The cases of master/benches/closed_loop.rs, by its names, 10 s each."""
    fmus = {"plant_fmu": dist / "FlexibleJointPlant.fmu", "controller_fmu": dist / "SmcHgoController.fmu",
            "sensor_fmu": dist / "EncoderSensor.fmu"}
    return [
        ("sfc h=1e-3", Case(step=1e-3, output_feedback=False, **fmus)),
        ("ofc_remedies eps=0.01 h=5e-4", Case(step=5e-4, ctrl={"eps": 0.01, "observer_init_from_y": True}, **fmus)),
        ("tracking through the encoder h=1e-3", Case(step=1e-3, ctrl={"eps": 0.05}, reference=RestToRest(),
                                                     sensor={"counts_per_rev": 4096}, **fmus)),
    ]


def measure(dist: Path, runs: int) -> list[dict]:
    """Wall time per communication step of `cosimulate` on each master (whole runs: extraction by the
    fmpy master, instantiation, the loop, freeing), medians over ``runs`` interleaved runs."""
    out = []
    for name, case in cases(dist):
        native = replace(case, master="native")
        walls = {"fmpy": [], "native": []}
        cosimulate(native)  # the native master opens each archive once per process: not in the timing
        for _ in range(runs):
            for master, c in (("fmpy", case), ("native", native)):
                t0 = time.perf_counter()
                cosimulate(c)
                walls[master].append(time.perf_counter() - t0)
        steps = len(case.steps())
        fmpy_ns, native_ns = (float(np.median(walls[m])) / steps * 1e9 for m in ("fmpy", "native"))
        out.append({"case": name, "steps": steps, "runs": runs, "fmpy_ns_per_step": fmpy_ns,
                    "native_ns_per_step": native_ns, "fmpy_over_native": fmpy_ns / native_ns})
    return out


def campaign_runs(dist: Path, runs: int) -> list[dict]:
    """Where a campaign run's time goes, per configuration of the campaign: the co-simulation on the
    native master (`cosimulate`) and the measures taken of its trace (`metrics.evaluate`,
    `effort.measures`), medians over ``runs`` parameter sets of the campaign, in this process."""
    from sfjrm_cosim.jobs.campaign import driver, effort, metrics, sampling

    configs = driver.configurations(dist, 10.0)
    out = []
    for name, config in configs.items():
        simulate, measure = [], []
        for params in sampling.draw(runs, 1):
            case = Case(step=config["step"], output_feedback=config["output_feedback"], plant=dict(params),
                        ctrl=dict(config["ctrl"]), plant_fmu=dist / "FlexibleJointPlant.fmu",
                        controller_fmu=dist / "SmcHgoController.fmu", master="native")
            t0 = time.perf_counter()
            r = cosimulate(case)
            t1 = time.perf_counter()
            metrics.evaluate(r.time, r.theta1, r.u)
            effort.measures(r, config)
            t2 = time.perf_counter()
            simulate.append(t1 - t0)
            measure.append(t2 - t1)
        out.append({"controller": name, "steps": len(case.steps()), "runs": runs,
                    "cosimulate_ms": 1e3 * float(np.median(simulate)), "measures_ms": 1e3 * float(np.median(measure))})
    return out


def load(path: Path | None) -> tuple[list | None, str]:
    """The Rust benchmark's entries, or None and why not."""
    if path is None or not Path(path).is_file():
        return None, f"no {path}: run `{COMMAND}`"
    return json.loads(Path(path).read_text()), ""


def _row(target, limit, measured, unit, at_most, note=""):
    if measured is None:
        verdict = "not measured"
    else:
        verdict = "met" if (measured <= limit if at_most else measured >= limit) else "not met"
    return {"target": target, "limit": limit, "at_most": at_most, "measured": measured, "unit": unit,
            "source": "master", "verdict": verdict, "note": note}


def targets(rust: list | None, python: list, why: str = "") -> list[dict]:
    rows = []
    if rust:
        worst = max(rust, key=lambda e: e["ratio"])
        rows.append(_row("native master per communication step over the FMUs' own calls (worst case)", NATIVE_LIMIT,
                         worst["ratio"], "x", True, f"FMI {worst['fmi']}.0 {worst['case']}: {worst['master_ns_per_step']:.4g} "
                         f"ns against {worst['fmu_calls_ns_per_step']:.4g} ns"))
        total = sum(e["allocations_in_loop"] for e in rust)
        steps = sum(e["steps"] * e["runs"] for e in rust)
        rows.append(_row("heap allocations in the native master's loop", 0, total, "allocations", True,
                         f"{steps} steps (counting allocator of master/benches/closed_loop.rs)"))
    else:
        rows.append(_row("native master per communication step over the FMUs' own calls (worst case)", NATIVE_LIMIT,
                         None, "x", True, why))
    smallest = min(python, key=lambda e: e["fmpy_over_native"]) if python else None
    rows.append(_row("fmpy master per communication step over the native master (smallest)", FMPY_LIMIT,
                     smallest and smallest["fmpy_over_native"], "x", False,
                     smallest and f"{smallest['case']}: {smallest['fmpy_ns_per_step']:.4g} ns against "
                                  f"{smallest['native_ns_per_step']:.4g} ns"))
    return rows


def section(master: dict) -> list[str]:
    """The markdown section of the report."""
    def f(x):
        return f"{x:.4g}"

    out = ["## The native master (`master/`)", ""]
    rust = master.get("rust")
    if rust:
        out += ["Its loop (`Loop::run_into`: the exchange, the row, the doSteps) against the same FMI calls made "
                f"directly on the same initialized instances, medians over {rust[0]['runs']} runs of 10 s "
                f"(`{COMMAND}`):", ""]
        out += ["| FMI | case | steps | master ns/step | FMUs' calls ns/step | ratio | allocations in the loop |",
                "|---|---|---|---|---|---|---|"]
        out += [f"| {e['fmi']}.0 | {e['case']} | {e['steps']} | {f(e['master_ns_per_step'])} | "
                f"{f(e['fmu_calls_ns_per_step'])} | {e['ratio']:.3f} | {e['allocations_in_loop']} |" for e in rust]
    else:
        out += [f"Not measured: {master.get('reason')}."]
    out += ["", "Both masters from Python on the same cases, whole `cosimulate` calls (instantiation, the loop, "
            "freeing; the fmpy master also extracts the archives, the native one opens them once per process), "
            f"medians over {master['python'][0]['runs']} interleaved runs:" if master.get("python") else "", ""]
    out += ["| case | steps | fmpy master ns/step | native master ns/step | fmpy / native |", "|---|---|---|---|---|"]
    out += [f"| {e['case']} | {e['steps']} | {f(e['fmpy_ns_per_step'])} | {f(e['native_ns_per_step'])} | "
            f"{e['fmpy_over_native']:.3g} |" for e in master.get("python", [])]
    if master.get("campaign"):
        c0 = master["campaign"][0]
        out += ["", f"A campaign run, per configuration (medians over {c0['runs']} of the campaign's sets, 10 s, in one "
                "process): the co-simulation on the native master and the measures of its trace.", "",
                "| controller | steps | co-simulation ms | measures ms |", "|---|---|---|---|"]
        out += [f"| {e['controller']} | {e['steps']} | {f(e['cosimulate_ms'])} | {f(e['measures_ms'])} |"
                for e in master["campaign"]]
    return out + [""]
