"""Smoke test of the paper reproduction (`python -m sfjrm_cosim paper --quick`: 1 s, 20x larger steps):
it runs through the FMUs, writes every figure and a summary with one row per claim of the paper.
The reproduction itself (`cargo xtask paper`, ~10 min) is not part of the default run."""

import json
import re
from pathlib import Path

import pytest

from sfjrm_cosim.paper import claims, job, robustness

FIGURES = ["fig04_sfc_output", "fig05_sfc_states", "fig06_u_sgn", "fig07_u_sat", "fig08_ofc_no_clamp",
           "fig09_ofc_clamp", "fig10_x2", "fig11_x3", "fig12_x4", "fig13_e1", "fig14_e2", "fig15_e3", "fig16_e4",
           "fig09b_ofc_clamp_remedies", "figA_clamp100", "figA_x0_normal_form", "figA_boundary_layer",
           "figA_disturbance", "figA_convergence"]
VERDICT = re.compile(r"^(holds|does not hold|does not hold; holds with .+)$")


@pytest.fixture(scope="module")
def quick_run(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    dist = Path(request.config.getoption("--dist-dir")).resolve()
    md = job.run(out, dist, quick=True, workers=2, save_runs=True, sweep_summary=out / "no_sweep.json")
    return out, md.read_text()


@pytest.fixture
def sweep_file(tmp_path):
    """A sweep's summary.json whose claim fails at L = 5 and holds from L = 50."""
    def entry(value, fraction, low, peak_u, clamp, chatter):
        return {"value": value, "fraction": fraction, "ci95": [low, 1.0], "median_peak_u": peak_u,
                "max_peak_u": 2 * peak_u, "mean_clamp_fraction": clamp, "median_hp_rms": chatter}
    summary = {"n": 300, "values": [5, 50, 400], "theory": {"sup": 135.2}, "controllers": {
        "sfc": {"values": [entry(5, 0.37, 0.31, 9.3, 0.2, 0.002), entry(50, 0.99, 0.971, 3.5, 0.01, 0.02),
                           entry(400, 1.0, 0.988, 7.0, 0.05, 0.1)]},
        "ofc_remedies": {"values": [entry(5, 0.43, 0.37, 2.4, 0.0, 0.003), entry(50, 0.9, 0.86, 3.0, 0.0, 0.02),
                                    entry(400, 0.95, 0.92, 6.0, 0.01, 0.2)]}}}
    path = tmp_path / "summary.json"
    path.write_text(json.dumps(summary))
    return path


def section(text, title):
    body = text.split(f"## {title}", 1)[1].split("\n## ", 1)[0]
    rows = [ln for ln in body.splitlines() if ln.startswith("| ")]
    return [[c.strip() for c in ln.strip("|").split(" | ")] for ln in rows[1:]]  # without the header


def test_every_figure_is_written(quick_run):
    out, _ = quick_run
    for name in FIGURES:
        png = out / f"{name}.png"
        assert png.is_file() and png.stat().st_size > 10_000, name


def test_one_row_per_claim_with_a_verdict(quick_run):
    _, text = quick_run
    rows = section(text, "Claims")
    expected = [c.__name__ for c in (claims.sfc_settles, claims.sat_removes_chattering, claims.peaking_grows,
                                     claims.deviation_grows, *claims.CLAMP_CLAIMS)]
    assert len(rows) == len(expected) + 1
    assert rows[-1][0] == robustness.NAME and rows[-1][3] == f"not measured: run `{robustness.COMMAND}`"
    for row in rows[:-1]:
        assert len(row) == 5 and VERDICT.match(row[3]), row
        assert row[4] == "same" or VERDICT.match(row[4]), row  # the verdict from the h / 10 runs
        assert re.search(r"\d", row[2]), row  # a measured number behind every claim


def test_summary_names_the_choices_and_checks_convergence(quick_run):
    _, text = quick_run
    assert "Quick mode" in text
    assert text.splitlines()[2].startswith("Written by `python -m sfjrm_cosim paper --quick` in ")
    choices = {row[0] for row in section(text, "Choices the paper leaves open")}
    assert {"boundary-layer width phi of sat(s/phi)", "clamp level", "x(0)", "disturbance"} <= choices
    conv = section(text, "Convergence: each run at h and at h / 10")
    assert len(conv) >= 30 and all(float(r[2]) == pytest.approx(float(r[1]) / 10) for r in conv)


def test_replot_reuses_the_saved_runs(quick_run):
    out, text = quick_run
    (out / "fig04_sfc_output.png").unlink()
    job.run(out, out, replot=True, sweep_summary=out / "no_sweep.json")  # no FMUs needed: dist is not used
    assert (out / "fig04_sfc_output.png").is_file()
    assert section((out / "summary.md").read_text(), "Claims") == section(text, "Claims")


def test_replot_without_saved_runs_says_how_to_get_them(tmp_path):
    with pytest.raises(SystemExit, match="--save-runs"):
        job.run(tmp_path, tmp_path, replot=True)


def test_refuses_more_than_two_workers(tmp_path):
    with pytest.raises(SystemExit, match="1 or 2"):
        job.run(tmp_path, tmp_path, workers=3)


def test_the_robustness_row_reads_the_sweep(quick_run, sweep_file):
    out, _ = quick_run
    job.run(out, out, replot=True, sweep_summary=sweep_file)
    row = section((out / "summary.md").read_text(), "Claims")[-1]
    assert row[0] == robustness.NAME and "L = 5 / 50 / 400" in row[2] and "L >= 135" in row[2]
    assert row[3] == ("state feedback: does not hold with L = 5; holds with L >= 50 (cost: median peak \\|u\\| 3.5 "
                      "N.m (max 7), time in the clamp 1 %, chattering 0.02 N.m); output feedback with the remedies: "
                      "does not hold with L = 5; does not hold up to L = 400")


def test_without_a_sweep_the_row_says_how_to_measure_it(tmp_path):
    row = robustness.row(tmp_path / "absent.json")
    assert row[2] == row[3] == "not measured: run `cargo xtask campaign --sweep disturbance_bound=5,10,20,50,100,200,400`"


def test_a_claim_that_fails_again_at_a_larger_bound_says_where():
    def e(value, fraction, low):
        return {"value": value, "fraction": fraction, "ci95": [low, 1.0], "median_peak_u": 1.45, "max_peak_u": 3.94,
                "mean_clamp_fraction": 0.0, "median_hp_rms": 0.0062}
    assert robustness.judged([e(5, 0.41, 0.36), e(50, 1.0, 0.988), e(100, 1.0, 0.988), e(200, 0.93, 0.9)]) == (
        "does not hold with L = 5; holds with L >= 50 (cost: median peak |u| 1.45 N.m (max 3.94), time in the clamp "
        "0 %, chattering 0.0062 N.m); holds up to L = 100, not at L = 200")
