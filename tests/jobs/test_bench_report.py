"""The benchmark report builder on a fixture native file (tests/fixtures/bench_native_sample.json, made-up
numbers in the native benchmark's shape) and a made-up Python part: every verdict follows from the
numbers and the limits, the native entries are found by what they were measured with, and a missing or
malformed native file is reported or refused. No timing happens here."""

import copy
import json

import numpy as np
import pytest

from sfjrm_cosim.jobs.bench import report as bench_report
from sfjrm_cosim.jobs.bench import rust_results as bench_rust_results

FIXTURE = "fixtures/bench_native_sample.json"


@pytest.fixture
def native(repo_root):
    data, reason = bench_rust_results.load(repo_root / "tests" / FIXTURE)
    assert reason is None
    return data


@pytest.fixture
def python_part():
    """A made-up Python part with the fields the report reads."""
    loop = {"case": "c", "steps": 10, "wall_s": 1e-3, "steps_per_s": 1e4, "ns_per_step": 1e5,
            "share_native": 0.04, "share_ctypes": 0.3, "share_net": 0.08, "calls": []}
    comparison = {"case": "p", "h": 1e-3, "steps": 10, "ours_ns": 800.0, "python_ns": 8000.0, "ratio": 10.0,
                  "ctypes_call_ns": 550.0, "ratio_without_ctypes": 29.8, "ours_steps_per_s": 1.0,
                  "python_steps_per_s": 1.0}
    return {"runs": 1, "timer_overhead_ns": 40.0, "closed_loop": [loop, {**loop, "share_native": 0.12}],
            "pythonfmu": [comparison, {**comparison, "ratio": 60.0, "ratio_without_ctypes": 80.0}],
            "method": ["m"]}


def report_of(native, python_part, file="f", reason=None):
    """The report the job writes of the native data `native` (None: none, for `reason`) and the
    Python part."""
    return {"date": "d", "command": "c", "machine": {"python": {}, "native": None},
            "native": {"file": file, "data": native, "reason": reason}, "python": python_part,
            "targets": bench_report.targets(native, python_part)}


def verdict_of(rows, start):
    (row,) = [r for r in rows if r["target"].startswith(start)]
    return row


def test_each_verdict_follows_from_its_number(native, python_part):
    rows = bench_report.targets(native, python_part)
    for row in rows:
        if row["measured"] is None:
            assert row["verdict"] == "not measured"
        elif row["at_most"]:
            assert row["verdict"] == ("met" if row["measured"] <= row["limit"] else "not met"), row
        else:
            assert row["verdict"] == ("met" if row["measured"] >= row["limit"] else "not met"), row
    step_ratios = [e["ratio"] for e in native["entries"] if e["ratio"] is not None and e["group"] == "doStep"]
    median = verdict_of(rows, "FFI overhead over the direct call, doStep (median")
    assert median["measured"] == pytest.approx(100 * (np.median(step_ratios) - 1)) and median["verdict"] == "met"
    worst = verdict_of(rows, "FFI overhead over the direct call, doStep (worst")
    assert worst["measured"] == pytest.approx(100 * (max(step_ratios) - 1)) and worst["verdict"] == "met"
    # The fixture's get/set entries have no floor: not measured, not "met".
    assert verdict_of(rows, "FFI overhead over the direct call, get/set")["verdict"] == "not measured"
    assert verdict_of(rows, "plant doStep")["measured"] == 250.0
    # The controller target is the output-feedback, eps = 0.001, order 3 entry at h = 1e-3 (not order 0,
    # not the one with input derivatives, not h = 1e-4).
    assert verdict_of(rows, "controller doStep")["measured"] == 480.0
    shares = [r for r in rows if r["target"].startswith("our FMUs' share")]
    assert [s["measured"] for s in shares] == [pytest.approx(12.0), pytest.approx(30.0), pytest.approx(8.0)]
    assert [s["verdict"] for s in shares] == ["not met", "not met", "met"]  # the largest case decides
    ratios = [r for r in rows if r["target"].startswith("faster than the PythonFMU")]
    assert [r["measured"] for r in ratios] == [10.0, 29.8, 52.0]  # the smallest ratio
    assert [r["verdict"] for r in ratios] == ["not met", "not met", "met"]
    assert "through the C ABI" in ratios[2]["target"] and "2e-14" in ratios[2]["note"]
    allocations = verdict_of(rows, "heap allocations on the doStep")
    assert allocations["measured"] == 0 and allocations["verdict"] == "met"
    assert "doStep: 0 in 1000 calls" in allocations["note"] and "modelExchange" not in allocations["note"]
    rhs_allocations = verdict_of(rows, "heap allocations on the Model Exchange")
    assert rhs_allocations["measured"] == 0 and rhs_allocations["verdict"] == "met"
    assert rhs_allocations["note"].startswith("modelExchange: 0 in 4000 calls")


def test_model_exchange_rows_follow_from_their_entries(native, python_part):
    """One right-hand-side evaluation per FMU through the C ABI (<= 40 ns) and the worst FMU's overhead
    over the model alone (<= 10 %); the controller's output-feedback entry decides, not its state-feedback
    one (ratio 2 in the fixture); the model-exchange entries are not get/set entries."""
    rows = bench_report.targets(native, python_part)
    plant = verdict_of(rows, "Model Exchange, one right-hand-side evaluation (fmi2SetTime + "
                             "fmi2SetContinuousStates + fmi2GetDerivatives) through the C ABI, FlexibleJointPlant")
    assert plant["measured"] == 30.0 and plant["limit"] == 40.0 and plant["verdict"] == "met"
    ctrl = verdict_of(rows, "Model Exchange, one right-hand-side evaluation (fmi2SetTime + "
                            "fmi2SetContinuousStates + fmi2GetDerivatives) through the C ABI, SmcHgoController")
    assert ctrl["measured"] == 36.0 and ctrl["note"].startswith("RHS OFC eps=0.01")
    overhead = verdict_of(rows, "FFI overhead over the direct call, Model Exchange")
    assert overhead["measured"] == pytest.approx(100 * (1.0714 - 1)) and overhead["verdict"] == "met"
    assert "FlexibleJointPlant RHS: 30 ns against 28 ns" in overhead["note"]
    assert "modelExchange" not in verdict_of(rows, "FFI overhead over the direct call, get/set")["note"]
    slow = copy.deepcopy(native)
    for e in slow["entries"]:
        if e["group"] == "modelExchange" and e.get("output_feedback") is True:
            e["ffi_ns"], e["direct_ns"], e["ratio"] = 45.0, 30.0, 1.5
    slow["allocations"]["modelExchange"] = 2
    rows = bench_report.targets(slow, python_part)
    assert verdict_of(rows, "Model Exchange, one right-hand-side evaluation (fmi2SetTime + fmi2SetContinuousStates + "
                            "fmi2GetDerivatives) through the C ABI, SmcHgoController")["verdict"] == "not met"
    overhead = verdict_of(rows, "FFI overhead over the direct call, Model Exchange")
    assert overhead["measured"] == pytest.approx(50.0) and overhead["verdict"] == "not met"
    assert verdict_of(rows, "heap allocations on the Model Exchange")["measured"] == 2
    assert verdict_of(rows, "heap allocations on the doStep")["measured"] == 0
    bare = copy.deepcopy(native)
    bare["entries"] = [e for e in bare["entries"] if e["group"] != "modelExchange"]
    rows = bench_report.targets(bare, python_part)
    assert verdict_of(rows, "FFI overhead over the direct call, Model Exchange")["verdict"] == "not measured"
    assert {r["verdict"] for r in rows if r["target"].startswith("Model Exchange")} == {"not measured"}


def test_verdicts_flip_with_the_numbers(native, python_part):
    slow = copy.deepcopy(native)
    for e in slow["entries"]:
        if e["group"] == "doStep" and e["fmu"] == "FlexibleJointPlant" and e["h"] == 1e-3:
            e["ffi_ns"], e["ratio"] = 301.0, 1.2
    fast = copy.deepcopy(python_part)
    for c in fast["closed_loop"]:
        c["share_native"], c["share_ctypes"], c["share_net"] = 0.05, 0.1, 0.02
    for c in fast["pythonfmu"]:
        c["ratio"], c["ratio_without_ctypes"] = 50.0, 51.0
    slow["allocations"] = {"doStep": 0, "getReal": 0, "setReal": 1}
    python_plant = next(e for e in slow["entries"] if e["fmu"] == "FlexibleJointPlantPy" and e["h"] == 1e-2)
    python_plant["pythonfmu_over_ours"] = 49.0
    slow["entries"][0]["same_outputs"] = False
    getter = next(e for e in slow["entries"] if e["group"] == "getReal")
    getter["direct_ns"], getter["ratio"] = getter["ffi_ns"] / 3.0, 3.0
    rows = bench_report.targets(slow, fast)
    assert verdict_of(rows, "plant doStep")["verdict"] == "not met"
    worst = verdict_of(rows, "FFI overhead over the direct call, doStep (worst")
    assert worst["measured"] == pytest.approx(20.0) and worst["verdict"] == "not met"
    same = verdict_of(rows, "the C ABI, runtime and model drivers")
    assert same["measured"] == 1 and same["verdict"] == "not met"
    accessors = verdict_of(rows, "FFI overhead over the direct call, get/set")
    assert accessors["measured"] == pytest.approx(200.0) and accessors["verdict"] == "not met"
    assert all(r["verdict"] == "met" for r in rows if r["target"].startswith("our FMUs' share"))
    assert all(r["verdict"] == "met" for r in rows if r["target"].startswith("faster than")
               and "C ABI" not in r["target"])
    c_abi = verdict_of(rows, "faster than the PythonFMU plant per doStep, through the C ABI")
    assert c_abi["measured"] == 49.0 and c_abi["verdict"] == "not met"
    assert verdict_of(rows, "heap allocations on the doStep")["measured"] == 1
    assert verdict_of(rows, "heap allocations on the doStep")["verdict"] == "not met"


def test_native_entries_are_found_by_what_they_measured(native):
    entries = native["entries"]
    entry, unmatched = bench_rust_results.find(entries, "doStep", "SmcHgoController", 1e-3, output_feedback=False,
                                         eps=0.01, y_extrapolation_order=3, derivatives=False)
    assert entry["case"] == "SFC eps=0.01 h=1e-3" and unmatched == []
    entry, unmatched = bench_rust_results.find(entries, "doStep", "SmcHgoController", 1e-3, output_feedback=True,
                                         eps=0.001, y_extrapolation_order=0, derivatives=False)
    assert entry["case"] == "OFC eps=0.001 order=0 h=1e-3" and unmatched == []
    entry, unmatched = bench_rust_results.find(entries, "doStep", "SmcHgoController", 1e-3, derivatives=True)
    assert entry["case"] == "OFC eps=0.001 derivatives h=1e-3"
    entry, unmatched = bench_rust_results.find(entries, "getReal", "SmcHgoController", n=7)
    assert entry["case"] == "all 7 outputs" and unmatched == []
    entry, unmatched = bench_rust_results.find(entries, "setReal", "SmcHgoController", n=4)
    assert entry["case"] == "all 5 inputs" and unmatched == ["n = 4 (entry has 5)"]
    entry, unmatched = bench_rust_results.find(entries, "doStep", "SmcHgoController", 1e-2, eps=0.1)
    assert entry["case"] == "SFC eps=0.01 h=1e-2" and unmatched == ["eps = 0.1"]  # the nearest, said so
    entry, unmatched = bench_rust_results.find(entries, "doStep", "SmcHgoController", 5e-5)
    assert entry is None and "h = 5e-05" in unmatched[0]


def test_missing_native_file_is_reported_and_the_python_part_shown(tmp_path, python_part):
    data, reason = bench_rust_results.load(tmp_path / "absent.json")
    assert data is None and "not found" in reason
    report = report_of(None, python_part, file=None, reason=reason)
    md_path, json_path = bench_report.write(tmp_path, report)
    md = md_path.read_text()
    assert f"No native results: {reason}" in md and "Only the Python part is shown" in md
    assert "PythonFMU" in md and "| c |" in md
    rows = json.loads(json_path.read_text())["targets"]
    assert verdict_of(rows, "plant doStep")["verdict"] == "not measured"
    assert verdict_of(rows, "faster than the PythonFMU plant per doStep, in the fmpy")["verdict"] == "not met"


def test_python_plant_states_that_disagree_fail_the_target(native, python_part):
    wrong = copy.deepcopy(native)
    for e in wrong["entries"]:
        if e["fmu"] == "FlexibleJointPlantPy" and e["h"] == 1e-2:
            e["max_state_difference"], e["states_agree"] = 0.3, False
    row = verdict_of(bench_report.targets(wrong, python_part), "faster than the PythonFMU plant per doStep, through")
    assert row["measured"] == 52.0 and row["verdict"] == "not met" and "disagree at h = 0.01" in row["note"]


def test_absent_python_plant_and_allocations_are_not_measured_with_the_reason(native, python_part):
    bare = copy.deepcopy(native)
    bare["entries"] = [e for e in bare["entries"] if e["fmu"] != "FlexibleJointPlantPy"]
    bare["pythonfmu"] = {"status": "not measured", "reason": "dlopen libpython3.11.so failed"}
    del bare["allocations"]
    rows = bench_report.targets(bare, python_part)
    row = verdict_of(rows, "faster than the PythonFMU plant per doStep, through")
    assert row["verdict"] == "not measured" and row["note"] == "dlopen libpython3.11.so failed"
    assert verdict_of(rows, "heap allocations on the doStep")["verdict"] == "not measured"
    broken = copy.deepcopy(native)
    broken["allocation_counter_works"] = False
    assert verdict_of(bench_report.targets(broken, python_part), "heap allocations on the doStep")["verdict"] == "not measured"


def test_markdown_shows_the_python_plant_table(tmp_path, native, python_part):
    report = report_of(native, python_part)
    md = bench_report.markdown(report)
    assert "### The PythonFMU plant through the C ABI" in md
    assert "| 0.001 | 1.3e+04 | 250 | 52 | 2e-14 | True | 60 | 30 |" in md


@pytest.mark.parametrize("text, message", [
    ("{", "not valid JSON"),
    ('{"schema": 2, "entries": []}', "\"schema\": 1"),
    ('{"schema": 1, "entries": {}}', "must be a list"),
    ('{"schema": 1, "entries": [{"group": "doStep", "fmu": "F", "case": "x"}]}', "lacks ffi_ns"),
    ('{"schema": 1, "entries": [{"group": "doStep", "fmu": "F", "case": "x", "ffi_ns": "fast"}]}', "not a number"),
])
def test_malformed_native_file_is_refused_clearly(tmp_path, text, message):
    path = tmp_path / "bench_native.json"
    path.write_text(text)
    with pytest.raises(bench_rust_results.NativeFileError, match=message):
        bench_rust_results.load(path)


def test_identical_driver_outputs_meet_their_row(native, python_part):
    same = copy.deepcopy(native)
    for e in same["entries"]:
        e["same_outputs"] = True
    row = verdict_of(bench_report.targets(same, python_part), "the C ABI, runtime and model drivers")
    assert row["measured"] == 0 and row["verdict"] == "met"


def fmi3_rows(rows):
    return [r for r in rows if r["target"].startswith(bench_report.FMI3)]


def test_fmi3_rows_follow_their_fmi2_twins_with_the_same_limits(native, python_part):
    """Every target of the C ABI has an FMI 3.0 twin right after it, with the same limit, unit and verdict
    logic, computed from the fixture's fmi3_ns and fmi3_ratio of the same cases."""
    rows = bench_report.targets(native, python_part)
    twins = fmi3_rows(rows)
    assert len(twins) == 9
    for twin in twins:
        i = rows.index(twin)
        fmi2 = rows[i - 1]
        assert not fmi2["target"].startswith(bench_report.FMI3)
        assert (fmi2["limit"], fmi2["at_most"], fmi2["unit"], fmi2["source"]) == (
            twin["limit"], twin["at_most"], twin["unit"], twin["source"])
        assert twin["target"].removeprefix(bench_report.FMI3).replace(bench_report.RHS3, bench_report.RHS) == \
            fmi2["target"] or "FMI 3.0 C ABI gives the FMI 2.0" in twin["target"]
    fmi3 = [e for e in native["entries"] if e.get("fmi3_ns") is not None]
    step_ratios = [e["fmi3_ratio"] for e in fmi3 if e["group"] == "doStep"]
    median = verdict_of(rows, "FMI 3.0: FFI overhead over the direct call, doStep (median")
    assert median["measured"] == pytest.approx(100 * (np.median(step_ratios) - 1)) and median["verdict"] == "met"
    assert median["note"] == "9 doStep cases"  # the case with input derivatives has no FMI 3.0 side
    worst = verdict_of(rows, "FMI 3.0: FFI overhead over the direct call, doStep (worst")
    assert worst["measured"] == pytest.approx(100 * (1.1071 - 1)) and worst["verdict"] == "not met"
    assert worst["note"] == "FlexibleJointPlant doStep h=1e-4: 155 ns against 140 ns"
    assert verdict_of(rows, "FFI overhead over the direct call, doStep (worst")["verdict"] == "met"
    assert verdict_of(rows, "FMI 3.0: FFI overhead over the direct call, get/set")["verdict"] == "not measured"
    plant = verdict_of(rows, "FMI 3.0: plant doStep")
    assert plant["measured"] == 260.0 and plant["verdict"] == "met" and plant["note"] == "h=1e-3; FMI 2.0 250 ns"
    ctrl = verdict_of(rows, "FMI 3.0: controller doStep")
    assert ctrl["measured"] == 490.0 and ctrl["note"] == "OFC eps=0.001 order=3 h=1e-3; FMI 2.0 480 ns"
    rhs = verdict_of(rows, "FMI 3.0: Model Exchange, one right-hand-side evaluation (fmi3SetTime + "
                           "fmi3SetContinuousStates + fmi3GetContinuousStateDerivatives) through the C ABI, "
                           "FlexibleJointPlant")
    assert rhs["measured"] == 32.0 and rhs["verdict"] == "met"
    assert rhs["note"] == "RHS; the model alone 28 ns; FMI 2.0 30 ns"
    ctrl_rhs = verdict_of(rows, "FMI 3.0: Model Exchange, one right-hand-side evaluation (fmi3SetTime + "
                                "fmi3SetContinuousStates + fmi3GetContinuousStateDerivatives) through the C ABI, "
                                "SmcHgoController")
    assert ctrl_rhs["measured"] == 37.0 and ctrl_rhs["note"].startswith("RHS OFC eps=0.01")
    overhead = verdict_of(rows, "FMI 3.0: FFI overhead over the direct call, Model Exchange")
    assert overhead["measured"] == pytest.approx(100 * (32 / 28 - 1), abs=1e-2) and overhead["verdict"] == "not met"
    same = verdict_of(rows, "FMI 3.0: the FMI 3.0 C ABI gives the FMI 2.0 C ABI's outputs bit for bit")
    assert same["measured"] == 0 and same["verdict"] == "met" and same["note"] == f"{len(fmi3)} cases compared"


def test_fmi3_verdicts_flip_with_their_numbers_and_an_absent_side_is_not_measured(native, python_part):
    slow = copy.deepcopy(native)
    for e in slow["entries"]:
        if e.get("fmi3_ns") is not None and e["group"] == "modelExchange":
            e["fmi3_ns"] = 41.0
        if e["fmu"] == "FlexibleJointPlant" and e["group"] == "doStep" and e["h"] == 1e-3:
            e["fmi3_ns"], e["fmi3_same_outputs"] = 301.0, False
    rows = bench_report.targets(slow, python_part)
    assert verdict_of(rows, "FMI 3.0: plant doStep")["verdict"] == "not met"
    assert verdict_of(rows, "plant doStep")["verdict"] == "met"  # the FMI 2.0 figure is unchanged
    assert {r["verdict"] for r in fmi3_rows(rows) if "one right-hand-side evaluation" in r["target"]} == {"not met"}
    same = verdict_of(rows, "FMI 3.0: the FMI 3.0 C ABI gives")
    assert same["measured"] == 1 and same["verdict"] == "not met"
    assert same["note"].endswith("differ: FlexibleJointPlant doStep h=1e-3")
    bare = copy.deepcopy(native)
    for e in bare["entries"]:
        for key in ("fmi3_ns", "fmi3_ratio", "fmi3_same_outputs", "calls_fmi3"):
            e.pop(key, None)
    rows = bench_report.targets(bare, python_part)
    assert len(fmi3_rows(rows)) == 9
    assert {r["verdict"] for r in fmi3_rows(rows)} == {"not measured"}
    assert {r["note"] for r in fmi3_rows(rows)} == {"no FMI 3.0 side in the native file (no --plant3/--controller3)"}
    assert [r["verdict"] for r in rows if not r["target"].startswith(bench_report.FMI3)] == \
        [r["verdict"] for r in bench_report.targets(native, python_part)
         if not r["target"].startswith(bench_report.FMI3)]


def test_markdown_shows_fmi3_beside_fmi2(native, python_part):
    report = report_of(native, python_part)
    md = bench_report.markdown(report)
    assert "### FMI 3.0 beside FMI 2.0" in md
    assert "| doStep | FlexibleJointPlant | h=1e-3 | 0.001 | 250 | 260 | 1.04 | 240 | 1.08 | True |" in md
    assert "| modelExchange | SmcHgoController | RHS OFC eps=0.01 | - | 36 | 37 | 1.03 | 34 | 1.09 | True |" in md
    assert "| getReal | SmcHgoController | all 7 outputs | - | 40 | 41 | 1.02 | - | - | True |" in md
    assert "OFC eps=0.001 derivatives h=1e-3 | 0.001 | 480" not in md  # no FMI 3.0 side
    assert "| FMI 3.0: plant doStep, h = 1e-3 | <= 300 ns | 260 ns | met | h=1e-3; FMI 2.0 250 ns |" in md
    bare = copy.deepcopy(native)
    for e in bare["entries"]:
        e.pop("fmi3_ns", None)
    md = bench_report.markdown({**report, "native": {"file": "f", "data": bare, "reason": None}})
    assert "### FMI 3.0 beside FMI 2.0\n\nNot measured: no FMI 3.0 side in the native file." in md
