"""`python -m sfjrm_cosim bench`: the Python part of the benchmark, and the report (results/bench.md, .json).

Closed loops in the project's fmpy master (`cosim.run_units`, the loop of `cosimulate`), each case run
`runs` times untimed (its wall time: steps per second) and `runs` times with the raw ctypes calls timed
(`bench_probe`), all interleaved so that a change of the machine's load hits every case alike. The
share of the wall time spent inside our FMUs is given three ways:

- native estimate: for each FMI call the loop makes, its count per step times the ns per call that
  the native benchmark measured through the C ABI (bench_native.json), over the untimed wall time;
- around ctypes: the time measured around the raw ctypes calls (ctypes' conversions of arguments and
  results + our code; timer overhead subtracted), over the untimed wall time. ctypes' share is the
  importer's cost, not ours, so this is an upper bound;
- less ctypes alone: the same, each call less the same ctypes call on an empty C function
  (`python/sfjrm_cosim/jobs/bench/c/noop_fmi.c`), measured in every repetition.

The PythonFMU plant (`python/sfjrm_cosim/pyfmu/`, built with `pythonfmu build` into target/pythonfmu) runs in the
same closed loops in place of ours (state feedback, h = 1e-3 and 1e-2, the same controller); its doStep
and ours are timed around the same raw ctypes call, so both include ctypes' call overhead (and the
PythonFMU's own C++ wrapper and the Python interpreter on its side); the ratio is also given with the
empty doStep's time taken off both sides.
"""

from __future__ import annotations

import datetime
import importlib.metadata
import os
import platform
import shutil
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from sfjrm_cosim import ROOT
from sfjrm_cosim.jobs.bench import master as bench_master
from sfjrm_cosim.jobs.bench import probe as bench_probe
from sfjrm_cosim.jobs.bench import report as bench_report
from sfjrm_cosim.jobs.bench import rust_results as bench_rust_results
from sfjrm_cosim import DIST
from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import Unit, run_units
from sfjrm_cosim.provenance import Origin

COMMAND = ".venv/bin/python -m sfjrm_cosim bench --native results/bench_native.json"


def cases(steps: int, dist: Path):
    """The representative closed loops, each `steps` communication steps long."""
    fmus = {"plant_fmu": dist / "FlexibleJointPlant.fmu", "controller_fmu": dist / "SmcHgoController.fmu"}
    return [
        ("SFC, h = 1e-3", Case(step=1e-3, stop_time=steps * 1e-3, output_feedback=False, **fmus)),
        # eps = 0.1: the observer (which runs in state feedback too) trusts h = 1e-2, so no warning.
        ("SFC eps = 0.1, h = 1e-2", Case(step=1e-2, stop_time=steps * 1e-2, output_feedback=False,
                                         ctrl={"eps": 0.1}, **fmus)),
        ("OFC eps = 0.01, h = 1e-4", Case(step=1e-4, stop_time=steps * 1e-4, ctrl={"eps": 0.01}, **fmus)),
        ("OFC eps = 0.001, h = 1e-4", Case(step=1e-4, stop_time=steps * 1e-4, ctrl={"eps": 0.001}, **fmus)),
    ]


# The closed loops run again with the PythonFMU plant in place of ours (same controller, same inputs).
PLANT_SWAPPED = ("SFC, h = 1e-3", "SFC eps = 0.1, h = 1e-2")


def run_once(case: Case, sink=None) -> float:
    """Wall time [s] of the master's loop (set-up, initialization, all steps; not extraction/freeing)."""
    plant = Unit(case.plant_fmu, "plant")
    ctrl = Unit(case.controller_fmu, "controller")
    try:
        if sink is not None:
            bench_probe.probe(plant.slave, plant.md.modelName, sink)
            bench_probe.probe(ctrl.slave, ctrl.md.modelName, sink)
        t0 = time.perf_counter()
        run_units(case, plant, ctrl)
        return time.perf_counter() - t0
    finally:
        plant.close()
        ctrl.close()


def native_cost(entries, fmu, function, n, case: Case, h: float):
    """(ns, entry case, what did not match) of the native entry for one call, or Nones."""
    if not entries:
        return None, None, ""
    group = {"fmi2DoStep": "doStep", "fmi2GetReal": "getReal", "fmi2SetReal": "setReal"}.get(function)
    if group is None:
        return None, None, f"no native group for {function}"
    wanted = {"n": n} if n is not None else {}
    step_h = h if group == "doStep" else None
    if group == "doStep" and fmu == "SmcHgoController":
        wanted = {"output_feedback": case.output_feedback, "eps": float(case.ctrl.get("eps", 0.01)),
                  "y_extrapolation_order": 3, "derivatives": case.derivatives}
    entry, unmatched = bench_rust_results.find(entries, group, fmu, step_h, **wanted)
    if entry is None:
        return None, None, "; ".join(unmatched)
    return float(entry["ffi_ns"]), entry["case"], "; ".join(unmatched)


def summarize(name, case, walls, probed, probed_walls, overhead, entries, noop):
    """One closed-loop case: medians over runs of the wall time, of each call's cost, and the shares."""
    steps = len(case.steps())
    h = float(case.step)
    wall = float(np.median(walls))
    calls, native_total, native_complete = [], 0.0, bool(entries)
    keys = sorted({k for sink in probed for k in sink}, key=str)
    inside_ns = net_ns = 0.0
    for fmu, function, n in keys:
        durations = [np.asarray(sink[(fmu, function, n)], dtype=float) - overhead for sink in probed]
        count = len(durations[0]) / steps
        # The median per call, not the mean: a preemption inside one call must not count as the FMU's.
        ctypes_ns = float(np.median([np.median(d) for d in durations]))
        inside_ns += count * ctypes_ns
        noop_ns = float(np.median(noop[(function, n)]))
        net_ns += count * (ctypes_ns - noop_ns)
        ns, native_case, unmatched = native_cost(entries, fmu, function, n, case, h)
        if ns is None:
            native_complete = False
        else:
            native_total += count * ns
        calls.append({"fmu": fmu, "function": function, "n": n, "per_step": count,
                      "ctypes_ns": ctypes_ns, "noop_ns": noop_ns,
                      "native_ns": ns, "native_case": native_case, "native_unmatched": unmatched})
    inside = inside_ns * steps * 1e-9
    return {
        "case": name, "h": h, "steps": steps, "stop_time": case.stop_time, "output_feedback": case.output_feedback,
        "ctrl": case.ctrl, "wall_s": wall, "wall_s_runs": list(map(float, walls)),
        "probed_wall_s": float(np.median(probed_walls)),
        "steps_per_s": steps / wall, "ns_per_step": wall / steps * 1e9,
        "inside_ctypes_s": inside, "share_ctypes": inside / wall,
        "share_net": net_ns * steps * 1e-9 / wall,
        "share_native": native_total * steps * 1e-9 / wall if native_complete else None,
        "calls": calls,
    }


def compare(name, ours, case, walls, probed, overhead, entries, noop):
    """Our plant's doStep against the PythonFMU's, in the same closed loop (`ours` and `name` runs)."""
    def do_step_ns(variant, fmu):
        return float(np.median([np.median(np.asarray(s[(fmu, "fmi2DoStep", None)], float) - overhead)
                                for s in probed[variant]]))

    h = float(case.step)
    n_steps = len(case.steps())
    mine, theirs = do_step_ns(ours, "FlexibleJointPlant"), do_step_ns(name, "FlexibleJointPlantPy")
    native, native_case, unmatched = native_cost(entries, "FlexibleJointPlant", "fmi2DoStep", None, case, h)
    # ctypes' own cost of one doStep call: the empty C function of the same signature.
    ctypes_ns = float(np.median(noop[("fmi2DoStep", None)]))
    return {
        "case": name, "h": h, "steps": n_steps, "ours_ns": mine, "python_ns": theirs, "ratio": theirs / mine,
        "native_ns": native, "native_case": native_case if not unmatched else None, "ctypes_call_ns": ctypes_ns,
        "ratio_without_ctypes": (theirs - ctypes_ns) / (mine - ctypes_ns) if mine > ctypes_ns else None,
        "ours_steps_per_s": n_steps / float(np.median(walls[ours])),
        "python_steps_per_s": n_steps / float(np.median(walls[name])),
    }


def machine_info():
    cpu = "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {p: importlib.metadata.version(p) for p in ("fmpy", "pythonfmu", "numpy")}
    return {"cpu": cpu, "cores": os.cpu_count(), "platform": platform.platform(), "python": sys.version.split()[0],
            **versions, "load_before": " ".join(f"{x:.2f}" for x in os.getloadavg())}


def run(native_path: Path | None, out_dir: Path, runs: int = 9, steps: int = 20_000, dist: Path = DIST,
        build_dir: Path = ROOT / "target" / "pythonfmu", origin: Origin | None = None,
        master_path: Path | None = None):
    """``master_path``: the native master's benchmark (master/benches/closed_loop.rs), merged in."""
    origin = Origin.of(origin, "bench")
    from sfjrm_cosim.pyfmu.build import build  # pythonfmu is needed only here

    try:
        native, reason = bench_rust_results.load(native_path)
    except bench_rust_results.NativeFileError as err:
        raise SystemExit(f"sfjrm_cosim bench: {err}") from None
    for fmu in ("FlexibleJointPlant.fmu", "SmcHgoController.fmu"):
        if not (dist / fmu).is_file():
            raise SystemExit(f"sfjrm_cosim bench: {dist / fmu} does not exist: run `cargo xtask dist` first")
    entries = native["entries"] if native else []
    info = machine_info()
    python_fmu = build(build_dir)
    overhead = bench_probe.timer_overhead_ns()
    template = Unit(dist / "FlexibleJointPlant.fmu", "template")  # for the argument types fmpy declares
    ctypes_cost = bench_probe.CtypesCost(bench_probe.build_noop(build_dir), template.slave)
    template.slave.freeInstance()  # never initialized: no terminate
    shutil.rmtree(template.dir, ignore_errors=True)

    loops = cases(steps, dist)
    swapped = [(f"{name}, PythonFMU plant", name, replace(case, plant_fmu=python_fmu))
               for name, case in loops if name in PLANT_SWAPPED]
    variants = loops + [(name, case) for name, _, case in swapped]
    walls = {name: [] for name, _ in variants}
    probed = {name: [] for name, _ in variants}
    probed_walls = {name: [] for name, _ in variants}
    noop = {}  # (function, n) -> ns per call of the empty C function, one per repetition
    for _ in range(runs):
        for name, case in variants:
            walls[name].append(run_once(case))
            sink = bench_probe.new_sink()
            probed_walls[name].append(run_once(case, sink))
            probed[name].append(sink)
        called = {(function, n) for sinks in probed.values() for _, function, n in sinks[-1]}
        for function, n in sorted(called, key=str):
            noop.setdefault((function, n), []).append(ctypes_cost.ns(function, n, overhead))

    closed = [summarize(name, case, walls[name], probed[name], probed_walls[name], overhead, entries, noop)
              for name, case in loops]
    comparison = [compare(name, ours, case, walls, probed, overhead, entries, noop) for name, ours, case in swapped]
    master_rust, master_reason = bench_master.load(master_path)
    master = {"file": None if master_path is None else str(master_path), "rust": master_rust, "reason": master_reason,
              "python": bench_master.measure(dist, runs), "campaign": bench_master.campaign_runs(dist, max(runs, 3))}
    info["load_after"] = " ".join(f"{x:.2f}" for x in os.getloadavg())

    python = {
        "runs": runs, "timer_overhead_ns": overhead,
        "ctypes_alone_ns": {f"{f}({'' if n is None else n})": float(np.median(v)) for (f, n), v in noop.items()}, "closed_loop": closed, "pythonfmu": comparison,
        "pythonfmu_source": "python/sfjrm_cosim/pyfmu/flexible_joint_plant.py", "pythonfmu_fmu": str(python_fmu),
        "method": [
            "wall s / steps per s: the master's loop (`run_units`: set-up, initialization, every exchange and "
            "doStep, the recorded rows), untimed, median over the runs; extraction and freeing excluded.",
            "our FMUs, native estimate: sum over the loop's FMI calls of (calls per step x ns per call of the "
            "native entry named in the per-call table) over the untimed time per step. It leaves out the loop's "
            "cache and branch-predictor state, which the native benchmark does not share.",
            "our FMUs, around ctypes: time.perf_counter_ns just around each raw ctypes call (fmpy's "
            "`_functions` table), minus the timer's own overhead; the median per call (robust to a preemption "
            "inside a call) x calls per step, over the untimed time per step. It "
            "includes ctypes' conversion of arguments and results (the importer's cost), so it is an upper bound.",
            "our FMUs, less ctypes alone: the same, each call less the median time of the same ctypes call "
            "(same argument types and lengths) on an empty C function (python/sfjrm_cosim/jobs/bench/c/noop_fmi.c), measured in "
            "every repetition: an estimate of the time inside our code, measured in the loop itself.",
            "PythonFMU: the same closed loop with `python/sfjrm_cosim/pyfmu/flexible_joint_plant.py` (pure Python RK4, "
            "built by `pythonfmu build`) as the plant; both plants' doStep timed around the same raw ctypes "
            "call, so both sides include ctypes' call overhead, the PythonFMU side also its C++ wrapper "
            "and the interpreter; ratio = PythonFMU ns / our ns, medians over the runs. Less ctypes alone: "
            "the empty doStep's time through ctypes taken off both sides, (PythonFMU - empty) / (ours - empty): "
            "about the ratio a C importer would see.",
            "Model Exchange (native group modelExchange): one right-hand-side evaluation, fmi2SetTime + "
            "fmi2SetContinuousStates + fmi2GetDerivatives through the C ABI of an instance in continuous-time mode, "
            "against the model's own set_continuous_states + derivatives (no runtime); the states cycle through 16 "
            "points of the closed loop and the time advances at every evaluation; `cargo xtask bench --callgrind` "
            "counts the instructions of both.",
            "FMI 3.0 (native fmi3_ns, the rows prefixed \"FMI 3.0: \"): the same cases, steps and parameters "
            "through the library of the FMI 3.0 archive (dist/fmi3/<Model>.fmu) and its fmi3* functions "
            "(fmi3InstantiateCoSimulation / fmi3InstantiateModelExchange with the instantiation token, fmi3DoStep, "
            "fmi3GetFloat64 / fmi3SetFloat64, fmi3GetOutputDerivatives, fmi3SetTime + fmi3SetContinuousStates + "
            "fmi3GetContinuousStateDerivatives), a fourth side timed in the same rounds as the FMI 2.0 calls; each "
            "case's outputs equal the FMI 2.0 side's bit for bit (asserted by the benchmark after the timed calls). "
            "The cases with input derivatives have no FMI 3.0 side (FMI 3.0 has none).",
        ],
    }
    report = {
        "schema": 1,
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "command": origin.command,
        "commands": {"all": "cargo xtask bench", "python part": COMMAND + " --out-dir results"},
        "machine": {"python": info, "native": (native or {}).get("machine")},
        "native": {"file": None if native_path is None else str(native_path), "data": native, "reason": reason},
        "python": python,
        "master": master,
    }
    report["targets"] = bench_report.targets(native, python) + bench_master.targets(master_rust, master["python"],
                                                                                    master_reason)
    report["written_by"] = origin.line()
    md, js = bench_report.write(out_dir, report)
    for t in report["targets"]:
        print(f"{t['verdict']:>12}  {t['target']}: {bench_report.fmt(t['measured'])} {t['unit']}")
    print(f"wrote {md} and {js}")
    return report
