"""The benchmark report: the targets of issue #6 with their verdicts, `results/bench.md` and
`results/bench.json`, built from the native results (or their absence) and the Python part.

A verdict follows from the numbers only: "met" when the measured value is within the limit, "not met"
when it is not, "not measured" when the number is absent. Benchmarks report; they never fail a test.

The targets measured through the C ABI are given twice, through FMI 2.0 and, on the same cases of the
same native file (`fmi3_ns`, `fmi3_ratio`), through FMI 3.0: the FMI 3.0 row follows its FMI 2.0 twin,
with the same limit and verdict logic, its target prefixed "FMI 3.0: ".
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from sfjrm_cosim.jobs.bench import rust_results as bench_rust_results

PLANT, CONTROLLER = "FlexibleJointPlant", "SmcHgoController"
PYTHON_PLANT = "FlexibleJointPlantPy"  # the PythonFMU plant's entries in the native file
MODEL_EXCHANGE = "modelExchange"  # the native group of one right-hand-side evaluation
RHS = "fmi2SetTime + fmi2SetContinuousStates + fmi2GetDerivatives"
RHS3 = "fmi3SetTime + fmi3SetContinuousStates + fmi3GetContinuousStateDerivatives"
FMI3 = "FMI 3.0: "  # the prefix of the targets measured through the FMI 3.0 C ABI


def fmi3_view(entries):
    """The native entries that have an FMI 3.0 side, as entries of that side: its ns per call as ffi_ns
    and its ratio over the model alone as ratio, the FMI 2.0 figure kept as fmi2_ns."""
    return [{**e, "ffi_ns": e["fmi3_ns"], "ratio": e.get("fmi3_ratio"), "fmi2_ns": e["ffi_ns"],
             "calls": e.get("calls_fmi3", e.get("calls"))}
            for e in entries if e.get("fmi3_ns") is not None]


def _row(target, limit, measured, unit, source, at_most=True, note=""):
    if measured is None:
        verdict = "not measured"
    else:
        verdict = "met" if (measured <= limit if at_most else measured >= limit) else "not met"
    return {"target": target, "limit": limit, "at_most": at_most, "measured": measured, "unit": unit,
            "verdict": verdict, "source": source, "note": note}


def _strict(entries, group, fmu, h, **wanted):
    """ffi_ns of the entry that matches everything asked, else (None, why)."""
    entry, unmatched = bench_rust_results.find(entries, group, fmu, h, **wanted)
    if entry is None or unmatched:
        return None, "; ".join(unmatched)
    return entry, ""


def targets(native: dict | None, python: dict | None) -> list[dict]:
    entries = native["entries"] if native else []
    # Each target of the C ABI twice: through FMI 2.0 and, on the same cases, through FMI 3.0, its row
    # right after the FMI 2.0 one (same limit, same verdict logic).
    rows = [row for pair in zip(_abi_rows(entries, fmi3=False), _abi_rows(fmi3_view(entries), fmi3=True))
            for row in pair]

    comparisons = (python or {}).get("pythonfmu", [])
    for key, how in (("ratio", "in the fmpy master, both timed around ctypes"),
                     ("ratio_without_ctypes", "less ctypes' own cost of the call (empty C function) on both sides")):
        ratios = [c[key] for c in comparisons if c.get(key) is not None]
        rows.append(_row(f"faster than the PythonFMU plant per doStep, {how} (smallest ratio)", 50.0,
                         min(ratios, default=None), "x", "python", at_most=False))

    rows.append(_c_abi_comparison(native))

    loops = (python or {}).get("closed_loop", [])
    for key, how in (("share_native", "native per-call costs x call counts"),
                     ("share_ctypes", "time around the raw ctypes calls (upper bound)"),
                     ("share_net", "time around the raw ctypes calls less ctypes' own cost")):
        shares = [c[key] for c in loops if c.get(key) is not None]
        rows.append(_row(f"our FMUs' share of the fmpy closed loop's wall time, {how} (largest case)", 10.0,
                         None if not shares else 100.0 * max(shares), "%", "python"))

    alloc = (native or {}).get("allocations")
    calls = (native or {}).get("allocations_calls", {})
    for label, groups in (("the doStep / get / set path", lambda k: k != MODEL_EXCHANGE),
                          (f"the Model Exchange right-hand side ({RHS})", lambda k: k == MODEL_EXCHANGE)):
        target = f"heap allocations on {label}"
        counted = {k: v for k, v in alloc.items() if groups(k)} if isinstance(alloc, dict) else {}
        if counted and native.get("allocation_counter_works") is False:
            rows.append(_row(target, 0, None, "allocations", "native",
                             note="the benchmark's counting allocator did not count its own test allocation"))
        elif counted:
            total = sum(int(v) for v in counted.values())
            note = ", ".join(f"{k}: {v}" + (f" in {calls[k]} calls" if k in calls else "") for k, v in counted.items())
            rows.append(_row(target, 0, total, "allocations", "native",
                             note=note + " (runtime and model drivers in the benchmark binary; the C ABI: Rust test)"))
        else:
            rows.append(_row(target, 0, None, "allocations", "native",
                             note="not in the native file: checked by the Rust test with a counting allocator"))
    return rows


def _abi_rows(entries, fmi3):
    """The targets measured through one C ABI, in order: the overhead over the model alone (doStep median
    and worst case, get/set), the drivers' identical outputs, the plant and controller doStep, the Model
    Exchange right-hand side. `entries` are those of that ABI (`fmi3_view` for FMI 3.0)."""
    prefix = FMI3 if fmi3 else ""
    rows = []

    # The overhead of the C ABI over the model alone: doStep (median and worst case) and get/set apart,
    # since the floor of a get/set is a bare field access, the floor of a doStep the model's arithmetic.
    steps = [e for e in entries if e.get("ratio") is not None and e["group"] == "doStep"]
    accessors = [e for e in entries if e.get("ratio") is not None
                 and e["group"] not in ("doStep", "closedLoop", MODEL_EXCHANGE)]
    median = None if not steps else 100.0 * (float(np.median([e["ratio"] for e in steps])) - 1.0)
    rows.append(_row(f"{prefix}FFI overhead over the direct call, doStep (median over the cases)", 10.0, median, "%",
                     "native", note=f"{len(steps)} doStep cases" if steps else ""))
    for label, group in (("doStep (worst case)", steps), ("get/set and derivatives (worst entry)", accessors)):
        worst = max(group, key=lambda e: e["ratio"], default=None)
        note = "" if worst is None else (
            f"{worst['fmu']} {worst['group']} {worst['case']}: {fmt(worst['ffi_ns'])} ns against "
            f"{fmt(worst['direct_ns'])} ns")
        rows.append(_row(f"{prefix}FFI overhead over the direct call, {label}", 10.0,
                         None if worst is None else 100.0 * (worst["ratio"] - 1.0), "%", "native", note=note))

    # The comparisons mean something only if the drivers did the same work: their outputs, compared
    # bit for bit after each case by the native benchmark.
    # Through FMI 3.0: the same calls as through FMI 2.0 give the same outputs (checked by the benchmark).
    key, what = (("fmi3_same_outputs", "the FMI 3.0 C ABI gives the FMI 2.0 C ABI's outputs bit for bit") if fmi3
                 else ("same_outputs", "the C ABI, runtime and model drivers give bit-identical outputs"))
    checked = [e for e in entries if key in e]
    differ = [e for e in checked if not e[key]]
    rows.append(_row(f"{prefix}{what} (cases that differ)", 0,
                     len(differ) if checked else None, "cases", "native",
                     note=(f"{len(checked)} cases compared" + ("; differ: " + ", ".join(
                         f"{e['fmu']} {e['group']} {e['case']}" for e in differ) if differ else ""))
                     if checked else "no output comparison in the native file"))

    def beside(entry):
        """The note's FMI 2.0 figure of an FMI 3.0 entry."""
        return f"; FMI 2.0 {fmt(entry['fmi2_ns'])} ns" if fmi3 else ""

    plant, why = _strict(entries, "doStep", PLANT, 1e-3)
    rows.append(_row(f"{prefix}plant doStep, h = 1e-3", 300.0, plant and plant["ffi_ns"], "ns", "native",
                     note=plant["case"] + beside(plant) if plant else why))
    ctrl, why = _strict(entries, "doStep", CONTROLLER, 1e-3, output_feedback=True, eps=0.001,
                        y_extrapolation_order=3, derivatives=False)
    rows.append(_row(f"{prefix}controller doStep, output feedback, eps = 0.001, h = 1e-3", 500.0,
                     ctrl and ctrl["ffi_ns"], "ns", "native", note=ctrl["case"] + beside(ctrl) if ctrl else why))

    rows += _model_exchange(entries, fmi3)
    if fmi3 and not entries:
        for row in rows:
            row["note"] = "no FMI 3.0 side in the native file (no --plant3/--controller3)"
    return rows


def _model_exchange(entries, fmi3=False):
    """One evaluation of the right-hand side per FMU through the C ABI (<= 40 ns each) and its overhead
    over the model alone (<= 10 %, the worst FMU); the controller in output feedback (its default)
    decides, its state-feedback entry is shown in the native table. Through FMI 3.0 (`fmi3`) the same with
    the FMI 3.0 calls and the FMI 2.0 figure in the note."""
    prefix, calls = (FMI3, RHS3) if fmi3 else ("", RHS)
    rhs = [e for e in entries if e["group"] == MODEL_EXCHANGE]
    rows = []
    chosen = []
    for fmu, wanted in ((PLANT, {}), (CONTROLLER, {"output_feedback": True})):
        entry, unmatched = bench_rust_results.find(rhs, MODEL_EXCHANGE, fmu, **wanted)
        entry = None if unmatched else entry
        if entry is not None:
            chosen.append(entry)
        what = "" if fmu == PLANT else ", output feedback"
        rows.append(_row(f"{prefix}Model Exchange, one right-hand-side evaluation ({calls}) through the C ABI, "
                         f"{fmu}{what}", 40.0, entry and entry["ffi_ns"], "ns", "native",
                         note=f"{entry['case']}; the model alone {fmt(entry.get('direct_ns'))} ns"
                         + (f"; FMI 2.0 {fmt(entry['fmi2_ns'])} ns" if fmi3 else "")
                         if entry else (unmatched[0] if unmatched else f"no {MODEL_EXCHANGE} entry")))
    with_floor = [e for e in chosen if e.get("ratio") is not None]
    worst = max(with_floor, key=lambda e: e["ratio"], default=None)
    rows.append(_row(f"{prefix}FFI overhead over the direct call, Model Exchange right-hand side (worst FMU)", 10.0,
                     None if worst is None else 100.0 * (worst["ratio"] - 1.0), "%", "native",
                     note="" if worst is None else (
                         f"{worst['fmu']} {worst['case']}: {fmt(worst['ffi_ns'])} ns against "
                         f"{fmt(worst['direct_ns'])} ns (model set_continuous_states + derivatives)")))
    return rows


def python_plant_entries(native: dict | None) -> list[dict]:
    """The native file's PythonFMU entries (its doStep beside ours, both through the C ABI)."""
    return [e for e in (native or {}).get("entries", []) if e["fmu"] == PYTHON_PLANT]


def _c_abi_comparison(native):
    """The ratio PythonFMU / ours per doStep as a C importer sees it; states that disagree fail it."""
    target = ("faster than the PythonFMU plant per doStep, through the C ABI from Rust (dlopen), as a C importer "
              "calls it (smallest ratio)")
    entries = [e for e in python_plant_entries(native) if e.get("pythonfmu_over_ours") is not None]
    if not entries:
        status = (native or {}).get("pythonfmu", {})
        why = status.get("reason") or "no PythonFMU entries in the native file"
        return _row(target, 50.0, None, "x", "native", at_most=False, note=why)
    smallest = min(entries, key=lambda e: e["pythonfmu_over_ours"])
    note = "; ".join(f"h = {fmt(e['h'])}: {fmt(e['ffi_ns'])} ns against {fmt(e['ours_ffi_ns'])} ns, states differ "
                     f"by {fmt(e.get('max_state_difference'), 2)}" for e in entries)
    row = _row(target, 50.0, smallest["pythonfmu_over_ours"], "x", "native", at_most=False, note=note)
    disagree = [e for e in entries if e.get("states_agree") is False]
    if disagree:
        row["verdict"] = "not met"
        row["note"] += "; the two plants' states disagree at h = " + ", ".join(fmt(e["h"]) for e in disagree)
    return row


def fmt(x, digits=4):
    if x is None:
        return "-"
    if isinstance(x, bool) or isinstance(x, int):
        return str(x)
    return f"{x:.{digits}g}"


def _table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def _fmi3_section(entries) -> list[str]:
    """The cases measured through both C ABIs, FMI 3.0 beside FMI 2.0."""
    out = ["### FMI 3.0 beside FMI 2.0", ""]
    both = fmi3_view(entries)
    if not both:
        return out + ["Not measured: no FMI 3.0 side in the native file.", ""]
    out += ["The same cases through the library of the FMI 3.0 archive (`dist/fmi3/<Model>.fmu`): "
            "`fmi3DoStep`, `fmi3GetFloat64`, `fmi3SetFloat64`, `fmi3GetOutputDerivatives`, and for Model "
            f"Exchange {RHS3}, timed in the same rounds as the FMI 2.0 calls; the outputs of each case equal "
            "the FMI 2.0 side's bit for bit (checked by the benchmark after the timed calls). FMI 3.0 has no "
            "input derivatives: those cases have no FMI 3.0 side.", ""]
    out += _table(["group", "fmu", "case", "h", "FMI 2.0 ns", "FMI 3.0 ns", "FMI 3.0 / FMI 2.0", "direct ns",
                   "FMI 3.0 ratio", "same outputs"],
                  [[e["group"], e["fmu"], e["case"], fmt(e.get("h")), fmt(e["fmi2_ns"]), fmt(e["ffi_ns"]),
                    fmt(e["ffi_ns"] / e["fmi2_ns"], 3) if e["fmi2_ns"] else "-", fmt(e.get("direct_ns")),
                    fmt(e.get("ratio"), 3), e.get("fmi3_same_outputs", "-")] for e in both])
    out.append("")
    return out


def markdown(report: dict) -> str:
    out = ["# Benchmarks", ""]
    written = report.get("written_by") or f"Written {report['date']} by `{report['command']}`"
    out += [f"{written}; medians over repeated runs on this machine "
            f"({report['machine']['python'].get('cpu', '?')}, {report['machine']['python'].get('cores', '?')} cores, "
            f"load average {report['machine']['python'].get('load_before', '?')} before the Python part).", ""]

    out += ["## Targets", ""]
    out += _table(["target", "limit", "measured", "verdict", "note"],
                  [[t["target"], ("<= " if t["at_most"] else ">= ") + f"{fmt(t['limit'])} {t['unit']}",
                    f"{fmt(t['measured'])} {t['unit']}" if t["measured"] is not None else "-", t["verdict"],
                    t["note"]] for t in report["targets"]])
    out.append("")

    out += ["## Native (C ABI of the packaged .so, dlopen from Rust)", ""]
    native = report["native"]
    if native.get("data") is None:
        out += [f"No native results: {native['reason']}. Only the Python part is shown.", ""]
    else:
        data = native["data"]
        machine = data.get("machine", {})
        out += [f"From `{native['file']}` ({', '.join(f'{k}: {v}' for k, v in machine.items())}).", ""]
        out += _table(["group", "fmu", "case", "h", "ffi ns", "direct ns", "ratio", "runs"],
                      [[e["group"], e["fmu"], e["case"], fmt(e.get("h")), fmt(e["ffi_ns"]), fmt(e.get("direct_ns")),
                        fmt(e.get("ratio"), 3), fmt(e.get("runs"))] for e in data["entries"]])
        out.append("")

        out += _fmi3_section(data["entries"])

        py_entries = python_plant_entries(data)
        out += ["### The PythonFMU plant through the C ABI", ""]
        if py_entries:
            out += ["Its `fmi2DoStep` and ours, each library dlopen'ed and called through C function pointers, "
                    "interleaved; both plants warmed up in the closed loop with our controller, then stepped with "
                    "tau held; their states compared after the timed calls.", ""]
            out += _table(["h", "PythonFMU ns", "our plant ns", "ratio", "max state difference", "agree",
                           "simulated s", "runs"],
                          [[fmt(e["h"]), fmt(e["ffi_ns"]), fmt(e.get("ours_ffi_ns")), fmt(e.get("pythonfmu_over_ours"), 3),
                            fmt(e.get("max_state_difference"), 2), e.get("states_agree", "-"),
                            fmt(e.get("simulated_time_s")), fmt(e.get("runs"))] for e in py_entries])
        else:
            out += ["Not measured: " + (data.get("pythonfmu", {}).get("reason") or "no entries") + "."]
        out.append("")

    python = report["python"]
    out += ["## Python: the fmpy closed loop (`python/sfjrm_cosim/masters/cosim.py`)", ""]
    out += [f"{python['runs']} runs of each loop, interleaved; timer overhead {python['timer_overhead_ns']:.0f} ns "
            "per timed interval (subtracted).", ""]
    def pct(x):
        return "-" if x is None else f"{100 * x:.1f} %"

    out += _table(["case", "steps", "wall s", "steps/s", "us/step", "our FMUs, native estimate",
                   "our FMUs, around ctypes", "our FMUs, less ctypes alone"],
                  [[c["case"], c["steps"], fmt(c["wall_s"]), fmt(c["steps_per_s"]), fmt(c["ns_per_step"] / 1e3),
                    pct(c["share_native"]), pct(c["share_ctypes"]), pct(c.get("share_net"))]
                   for c in python["closed_loop"]])
    out.append("")
    out += ["Per call in the loop (ns; around ctypes = median per call in the timed runs, ctypes alone = the "
            "same call on an empty C function, native = the entry of the native file used for the estimate):", ""]
    rows = []
    for c in python["closed_loop"]:
        for k in c["calls"]:
            rows.append([c["case"], k["fmu"], k["function"] + ("" if k["n"] is None else f" ({k['n']})"),
                         fmt(k["per_step"], 3), fmt(k["ctypes_ns"]), fmt(k.get("noop_ns")), fmt(k["native_ns"]),
                         (k["native_case"] or "-") + (f" (nearest: {k['native_unmatched']})"
                                                      if k["native_unmatched"] else "")])
    out += _table(["case", "fmu", "call", "per step", "around ctypes", "ctypes alone", "native", "native entry"],
                  rows)
    out.append("")

    out += ["## Python: the same plant as a PythonFMU, in the same master", ""]
    out += _table(["loop", "h", "steps", "our plant doStep ns", "PythonFMU doStep ns", "ratio",
                   "ctypes alone ns", "ratio less ctypes alone", "loop steps/s, ours",
                   "loop steps/s, PythonFMU"],
                  [[c["case"], fmt(c["h"]), c["steps"], fmt(c["ours_ns"]), fmt(c["python_ns"]), fmt(c["ratio"], 3),
                    fmt(c.get("ctypes_call_ns")), fmt(c.get("ratio_without_ctypes"), 3),
                    fmt(c["ours_steps_per_s"]), fmt(c["python_steps_per_s"])] for c in python["pythonfmu"]])
    out.append("")
    if report.get("master"):
        from sfjrm_cosim.jobs.bench.master import section

        out += section(report["master"])
    out += ["## Method", ""] + [f"- {line}" for line in python["method"]] + [""]
    return "\n".join(out)


def write(out_dir: Path, report: dict) -> tuple[Path, Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    md, js = out_dir / "bench.md", out_dir / "bench.json"
    md.write_text(markdown(report))
    js.write_text(json.dumps(report, indent=1) + "\n")
    return md, js
