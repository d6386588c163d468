"""`python -m sfjrm_cosim bench` end to end on short loops (1 run, 200 steps) and the fixture native file: it
writes both files, and the calls it timed are exactly those the master's loop makes. Bad input stops
it with a clear message. No timing is asserted."""

import json
import math

import pytest

from sfjrm_cosim.__main__ import main

FIXTURE = "fixtures/bench_native_sample.json"
MASTER_FIXTURE = "fixtures/bench_master_sample.json"
STEPS = 200


@pytest.fixture(scope="module")
def report(repo_root, plant_fmu, tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    main(["bench", "--native", str(repo_root / "tests" / FIXTURE), "--master", str(repo_root / "tests" / MASTER_FIXTURE),
          "--out-dir", str(out), "--runs", "1",
          "--steps", str(STEPS), "--dist", str(plant_fmu.parent), "--build-dir", str(out / "pythonfmu")])
    return out


def test_writes_markdown_and_json(report):
    data = json.loads((report / "bench.json").read_text())
    md = (report / "bench.md").read_text()
    assert data["native"]["data"]["machine"]["cpu"] == "fixture" and "cpu: fixture" in md
    assert md.splitlines()[2].startswith("Written by `python -m sfjrm_cosim bench --native ")
    assert data["command"].startswith("python -m sfjrm_cosim bench --native ") and data["written_by"] in md
    assert {t["verdict"] for t in data["targets"]} <= {"met", "not met", "not measured"}
    assert len(data["python"]["closed_loop"]) == 4 and len(data["python"]["pythonfmu"]) == 2
    for case in data["python"]["closed_loop"]:
        assert case["case"] in md and case["steps"] == STEPS
        # Shares and timings are measured, not asserted: each was taken and is a number.
        assert math.isfinite(case["share_ctypes"]) and math.isfinite(case["share_native"])
        for call in case["calls"]:  # both timings of every call were taken
            assert math.isfinite(call["noop_ns"]) and math.isfinite(call["ctypes_ns"])
    assert (report / "pythonfmu" / "FlexibleJointPlantPy.fmu").is_file()


def test_the_native_master_is_judged_from_its_file_and_timed_against_fmpy(report):
    """The fixture's worst ratio (1.6, over the 1.5 limit) and its one allocation are "not met"; the fmpy
    master is timed against the native one on the three cases of the Rust benchmark."""
    data = json.loads((report / "bench.json").read_text())
    md = (report / "bench.md").read_text()
    by = {t["target"]: t for t in data["targets"] if t["source"] == "master"}
    ratio = by["native master per communication step over the FMUs' own calls (worst case)"]
    assert ratio["measured"] == 1.6 and ratio["verdict"] == "not met" and "FMI 3.0 tracking" in ratio["note"]
    alloc = by["heap allocations in the native master's loop"]
    assert alloc["measured"] == 1 and alloc["verdict"] == "not met"
    fmpy = by["fmpy master per communication step over the native master (smallest)"]
    timed = data["master"]["python"]
    assert [e["case"] for e in timed] == ["sfc h=1e-3", "ofc_remedies eps=0.01 h=5e-4", "tracking through the encoder h=1e-3"]
    assert fmpy["measured"] == min(e["fmpy_over_native"] for e in timed)
    steps = {"sfc h=1e-3": 10_000, "ofc_remedies eps=0.01 h=5e-4": 20_000, "tracking through the encoder h=1e-3": 10_000}
    for e in timed:  # measured, not asserted: each timing was taken
        assert math.isfinite(e["fmpy_ns_per_step"]) and math.isfinite(e["native_ns_per_step"])
        assert e["steps"] == steps[e["case"]] and f"| {e['case']} | {e['steps']} |" in md
    for e in data["master"]["campaign"]:  # where a campaign run's time goes: both parts taken
        assert math.isfinite(e["cosimulate_ms"]) and math.isfinite(e["measures_ms"]) and f"| {e['controller']} |" in md
    assert [e["controller"] for e in data["master"]["campaign"]] == ["sfc", "ofc_remedies", "ofc_eps0.1"]
    assert "## The native master (`master/`)" in md and "| 3.0 | tracking through the encoder h=1e-3 | 10000 | 1200 | 750 | 1.600 | 1 |" in md


def test_fmi3_rows_stand_beside_the_fmi2_rows(report):
    """The fixture's FMI 3.0 figures reach both files: each C ABI target has its FMI 3.0 twin right after it,
    and the markdown has the table of the cases measured through both ABIs."""
    data = json.loads((report / "bench.json").read_text())
    md = (report / "bench.md").read_text()
    targets = [t["target"] for t in data["targets"]]
    twins = [i for i, t in enumerate(targets) if t.startswith("FMI 3.0: ")]
    assert len(twins) == 9 and all(not targets[i - 1].startswith("FMI 3.0: ") for i in twins)
    plant = next(t for t in data["targets"] if t["target"] == "FMI 3.0: plant doStep, h = 1e-3")
    assert plant["measured"] == 260.0 and plant["verdict"] == "met"
    assert "| FMI 3.0: plant doStep, h = 1e-3 | <= 300 ns | 260 ns | met | h=1e-3; FMI 2.0 250 ns |" in md
    assert "### FMI 3.0 beside FMI 2.0" in md
    assert "| modelExchange | FlexibleJointPlant | RHS | - | 30 | 32 | 1.07 | 28 | 1.14 | True |" in md
    assert any("FMI 3.0" in line for line in data["python"]["method"])


def test_timed_calls_are_the_loops_calls(report):
    """Per run: each FMU steps STEPS times; outputs are read and inputs set at every communication point
    (STEPS + 1) plus once before the controller leaves initialization (plant outputs, controller y/xi)."""
    data = json.loads((report / "bench.json").read_text())
    for case in data["python"]["closed_loop"]:
        counts = {(c["fmu"], c["function"], c["n"]): round(c["per_step"] * STEPS) for c in case["calls"]}
        expected = {
            ("FlexibleJointPlant", "fmi2DoStep", None): STEPS,
            ("SmcHgoController", "fmi2DoStep", None): STEPS,
            ("FlexibleJointPlant", "fmi2GetReal", 9): STEPS + 2,
            ("SmcHgoController", "fmi2GetReal", 7): STEPS + 1,
            ("FlexibleJointPlant", "fmi2SetReal", 1): STEPS + 1,  # tau
        }
        ctrl_reals = case["ctrl"].get("eps") is not None  # eps is set as a start value before initialization
        expected[("SmcHgoController", "fmi2SetReal", 1)] = STEPS + 2 + int(ctrl_reals)  # y (+ eps)
        if not case["output_feedback"]:
            expected[("SmcHgoController", "fmi2SetReal", 4)] = STEPS + 2  # xi1..xi4
        assert counts == expected, case["case"]


def test_missing_fmus_and_bad_native_file_stop_with_a_message(tmp_path, repo_root):
    with pytest.raises(SystemExit, match="does not exist: run `cargo xtask dist` first"):
        main(["bench", "--dist", str(tmp_path), "--out-dir", str(tmp_path), "--runs", "1", "--steps", "10"])
    bad = tmp_path / "bench_native.json"
    bad.write_text('{"schema": 1}')
    with pytest.raises(SystemExit, match="entries"):
        main(["bench", "--native", str(bad), "--out-dir", str(tmp_path), "--runs", "1", "--steps", "10"])
    with pytest.raises(SystemExit) as exit_info:
        main(["bench", "--runs", "0"])
    assert exit_info.value.code == 2
    assert not (tmp_path / "bench.md").exists()
