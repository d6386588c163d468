"""Smoke test of the paper reproduction (`python -m sfjrm_cosim paper --quick`: 1 s, 20x larger steps):
it runs through both interfaces of the FMUs, writes every figure and a summary with one row per claim of
the paper and a verdict per interface, computed from that interface's runs. The reproduction itself
(`cargo xtask paper`, a few minutes) is not part of the default run."""

import json
import pickle
import re
from pathlib import Path

import pytest

from sfjrm_cosim.jobs.paper import claims, job, robustness, runner, summary
from sfjrm_cosim.jobs.paper.claims import Analysis
from sfjrm_cosim.jobs.paper.scenarios import families

FIGURES = ["fig04_sfc_output", "fig05_sfc_states", "fig06_u_sgn", "fig07_u_sat", "fig08_ofc_no_clamp",
           "fig09_ofc_clamp", "fig10_x2", "fig11_x3", "fig12_x4", "fig13_e1", "fig14_e2", "fig15_e3", "fig16_e4",
           "fig09b_ofc_clamp_remedies", "figA_clamp100", "figA_x0_normal_form", "figA_boundary_layer",
           "figA_disturbance", "figA_convergence"]
VERDICT = re.compile(r"^(holds|does not hold|does not hold; holds with .+|n/a \(.+\))$")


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
    assert rows[-1][0] == robustness.NAME and rows[-1][3] == f"not measured: run `{robustness.COMMAND}` (without --quick)"
    for row in rows[:-1]:
        assert len(row) == 7 and VERDICT.match(row[3]) and VERDICT.match(row[5]), row  # co-simulation, ME
        assert re.search(r"\d", row[2]), row  # a measured number behind every claim
        assert bool(row[6]) == (row[3] != row[5]), row  # a reason exactly where the verdicts differ
    sgn = rows[1]
    assert sgn[5] == runner.SGN_NA and sgn[3] != sgn[5] and "Filippov" in sgn[6]


def test_summary_names_the_choices_and_checks_convergence(quick_run):
    _, text = quick_run
    assert "Quick mode" in text
    assert text.splitlines()[2].startswith("Written by `python -m sfjrm_cosim paper --quick` in ")
    choices = {row[0] for row in section(text, "Choices the paper leaves open")}
    assert {"boundary-layer width phi of sat(s/phi)", "clamp level", "x(0)", "disturbance"} <= choices
    conv = section(text, "Each co-simulation at h against the continuous-time loop (Model Exchange)")
    assert len(conv) >= 30
    assert {r[0] for r in conv if r[2] == runner.SGN_NA} == {"sfc_sgn"}
    assert all(r[8] in ("agrees", "does NOT agree") or r[8].startswith("theta1, x2..x4 agree") for r in conv
               if not r[2].startswith("n/a"))
    fine = section(text, "The sampled loop at h / 10 (Figs. 6-7: sgn and sat)")
    assert {r[0] for r in fine} == {"sfc", "sfc_sgn"}
    assert all(float(r[2]) == pytest.approx(float(r[1]) / 10) for r in fine)


def test_replot_reuses_the_saved_runs_and_the_robustness_row_reads_the_sweep(quick_run, sweep_file):
    """One replot (figures and summary again from the saved runs, no FMU run) with a sweep's summary: the
    figures are drawn again, every claim computed from the runs is judged as before, and the robustness
    row now reads the sweep."""
    out, text = quick_run
    (out / "fig04_sfc_output.png").unlink()
    job.run(out, out, replot=True, sweep_summary=sweep_file)  # no FMUs needed: dist is not used
    assert (out / "fig04_sfc_output.png").is_file()
    before, after = section(text, "Claims"), section((out / "summary.md").read_text(), "Claims")
    assert after[:-1] == before[:-1] and before[-1][0] == after[-1][0] == robustness.NAME
    row = after[-1]
    assert "L = 5 / 50 / 400" in row[2] and "L >= 135" in row[2]
    assert row[3] == ("state feedback: does not hold with L = 5; holds with L >= 50 (cost: median peak \\|u\\| 3.5 "
                      "N.m (max 7), time in the clamp 1 %, chattering 0.02 N.m); output feedback with the remedies: "
                      "does not hold with L = 5; does not hold up to L = 400")


def test_replot_without_saved_runs_says_how_to_get_them(tmp_path):
    with pytest.raises(SystemExit, match="--save-runs"):
        job.run(tmp_path, tmp_path, replot=True)


def test_refuses_more_than_two_workers(tmp_path):
    with pytest.raises(SystemExit, match="1 or 2"):
        job.run(tmp_path, tmp_path, workers=3)


def test_without_a_sweep_the_row_says_how_to_measure_it(tmp_path):
    row = robustness.row(tmp_path / "absent.json")
    assert row[2] == row[3] == "not measured: run `cargo xtask paper` (without --quick)"


def test_a_claim_that_fails_again_at_a_larger_bound_says_where():
    def e(value, fraction, low):
        return {"value": value, "fraction": fraction, "ci95": [low, 1.0], "median_peak_u": 1.45, "max_peak_u": 3.94,
                "mean_clamp_fraction": 0.0, "median_hp_rms": 0.0062}
    assert robustness.judged([e(5, 0.41, 0.36), e(50, 1.0, 0.988), e(100, 1.0, 0.988), e(200, 0.93, 0.9)]) == (
        "does not hold with L = 5; holds with L >= 50 (cost: median peak |u| 1.45 N.m (max 3.94), time in the clamp "
        "0 %, chattering 0.0062 N.m); holds up to L = 100, not at L = 200")


def test_the_model_exchange_column_is_computed_from_the_model_exchange_runs(quick_run):
    """The ME verdicts are those of the claims on the ME runs; with the ME runs replaced by the
    co-simulations at h, the two columns agree and no reason is given."""
    out, text = quick_run
    saved = pickle.loads((out / job.RUNS).read_bytes())
    a = Analysis(saved["results"], saved["stop"])
    me = a.on(runner.ME)
    rows = section(text, "Claims")[:-1]
    for row, claim in zip(rows, claims.all_claims(me)):
        assert row[0] == claim.name and row[4] == claim.measured.replace("|", "\\|")
        assert row[5] == summary.decided(claim, me)
    swapped = dict(saved["results"])
    for (key, refine), o in saved["results"].items():
        if refine == runner.ME and not o.na:
            swapped[(key, runner.ME)] = saved["results"][(key, 1)]
    for row in summary.claims_rows(Analysis(swapped, saved["stop"])):
        if row[5] != runner.SGN_NA:
            assert row[5] == row[3] and row[6] == "", row


@pytest.mark.parametrize("key", ["sfc", "no_clamp_eps0.01", "clamp10_eps0.01", "clamp10_eps0.001"])
def test_model_exchange_agrees_with_the_continuous_time_reference(request, key):
    """As published (and state feedback): the ME loop and the independent reference, 1 s, within 1e-4 rad."""
    dist = Path(request.config.getoption("--dist-dir")).resolve()
    s = next(s for fam in families(quick=True).values() for s in fam if s.key == key)
    o = runner.simulate_me(s, 1.0, None, dist, reference=True)
    assert o.ok and o.reference_error is not None and o.reference_error <= 1e-4, (o.error, o.reference_error)


def test_sgn_is_not_run_in_model_exchange(request):
    dist = Path(request.config.getoption("--dist-dir")).resolve()
    s = next(s for s in families(quick=True)["sfc_sgn"])
    o = runner.simulate_me(s, 1.0, None, dist, reference=False)
    assert o.na == runner.SGN_NA and o.trace is None and not o.ok


def test_the_job_measures_the_robustness_row_itself(tmp_path, request):
    """The sweep the paper job runs (here on 6 sets instead of sweep.DEFAULT_N), read back by the row: its
    fractions are the sweep's own, counted from its sweep.csv, at every L of robustness.SWEEP."""
    import csv

    dist = Path(request.config.getoption("--dist-dir")).resolve()
    path = robustness.measure(tmp_path, dist, 2, None, n=6)
    assert path == tmp_path / robustness.OWN_SWEEP and path.is_file()
    row = robustness.row(path)
    with (path.parent / "sweep.csv").open() as f:
        runs = list(csv.DictReader(f))
    values = [5, 10, 20, 50, 100, 200, 400]
    for controller, label in robustness.LABELS.items():
        counted = [sum(r["stabilized"] == "True" for r in runs
                       if r["controller"] == controller and float(r["disturbance_bound"]) == v) / 6 for v in values]
        assert f"{label}: stabilized " + " / ".join(f"{100 * x:.3g} %" for x in counted) in row[2]
    assert row[2].startswith("6 sets within +-20 %") and "robustness/sweep/summary.json" in row[2]
    assert row[3].startswith("state feedback: ") and "not measured" not in row[3]
