"""OUT/summary.md of the sensor study: the tables, the best eps per sensor, the theory's exponent and
what the numbers mean for the paper's eps."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from sfjrm_cosim.jobs.sensor_study import analysis, grid

TABLES = [("rms_error", "RMS of theta1 - r [rad]"), ("rms_du", "RMS of the increments of u per sample [N.m]"),
          ("rms_u", "RMS of u [N.m]"), ("rms_e4", "RMS of e4 = xi4 - xi_hat4 [rad/s3]"),
          ("peak_e1", "peak of e1 = xi1 - xi_hat1 [rad]"), ("peak_e4", "peak of e4 [rad/s3]")]

GOOD = 2.0
"""A paper eps is "good" with a sensor when u does not chatter and its RMS of theta1 - r is within
this factor of the best eps's for that sensor."""


def fmt(x, spec=".2e") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def verdict(rows, scenario: str, sensor: str, eps: float) -> str:
    """good / works / chatters / fails (see `analysis.usable`, `analysis.quiet` and GOOD)."""
    i, j = [s.name for s in grid.SENSORS].index(sensor), grid.EPS.index(eps)
    if not math.isfinite(analysis.table(rows, scenario, "rms_error")[i, j]):
        return "fails"
    t = analysis.table(rows, scenario, "rms_error", keep=analysis.quiet)
    if not math.isfinite(t[i, j]):
        return "chatters"
    return "good" if t[i, j] <= GOOD * np.nanmin(t[i]) else "works"


def lines(summary: dict) -> list[str]:
    """What the job prints: the best eps per sensor and the exponents."""
    out = []
    for name, r in summary["results"].items():
        best = r["best"]["rms_error"]
        out.append(f"{name:10s} best eps for RMS(theta1 - r): "
                   + ", ".join(f"{s.name} {fmt(best[s.name], 'g')}" for s in grid.SENSORS))
        th = r["theory"]
        free = th["free"]
        out.append(f"{name:10s} best eps for e4 ~ sigma^{th['exponent']:.3f} (theory 1/4); fitted rms e4 = "
                   f"{free['a']:.3g} eps + {free['b']:.3g} sigma / eps^{free['m']:.2f}, "
                   f"so best eps ~ sigma^{1 / (1 + free['m']):.3f}")
    return out


def write(path: Path, rows, summary: dict, pngs):
    res = summary["results"]
    md = ["# Which eps an encoder allows: the sensor study", "", summary["written_by"], "",
          f"{summary['runs']} co-simulations on {summary['workers']} Dask worker(s) ({summary['scheduler']}), "
          f"{summary['wall_time_s']:.1f} s, seed {summary['seed']} (each sensor's noise seed follows from it; "
          "every eps of a sensor sees the same noise).", "",
          "The loop: FlexibleJointPlant -> EncoderSensor -> SmcHgoController in output feedback with the peaking "
          "remedies, co-simulated at h = 1 ms, the sensor's sample period (a 1 kHz drive: u computed once per "
          "sample and held; the observer sees the samples extrapolated with order 3). The plant is the paper's "
          "robustness case (K +20 %, disturbance 0.05 sin(2 t) N.m), the controller's model the nominal one. "
          "Regulation: from the paper's x(0), measured over 5-10 s. Tracking: from rest, 0 -> 1 rad in 2 s from "
          "t = 0.5 s, measured over 0.5-6 s. A run counts as failed (-) when an FMU stopped it or the link left "
          "0.5 rad of r in the window.", ""]
    for png in pngs:
        md += [f"![{png.stem}]({png.name})", ""]

    md += ["## Best eps per sensor", "",
           "The eps with the smallest measure among the runs whose u does not chatter (for RMS theta1 - r and "
           "RMS du), and the refined minimum of the RMS of e4 over all usable runs (see the theory below).", "",
           "| sensor | measurement error sigma [rad] | regulation: RMS theta1 | regulation: RMS du | regulation: e4 (refined) "
           "| tracking: RMS theta1 - r | tracking: RMS du | tracking: e4 (refined) | fitted eps* for e4 (tracking) |",
           "|---|---|---|---|---|---|---|---|---|"]
    for s in grid.SENSORS:
        reg, trk = res["regulation"], res["tracking"]
        md.append(f"| {s.label} | {fmt(s.noise_equivalent, '.2g') if s.noise_equivalent else '0'} "
                  f"| {fmt(reg['best']['rms_error'][s.name], 'g')} | {fmt(reg['best']['rms_du'][s.name], 'g')} "
                  f"| {fmt(reg['theory']['best_e4'][s.name], '.3g')} "
                  f"| {fmt(trk['best']['rms_error'][s.name], 'g')} | {fmt(trk['best']['rms_du'][s.name], 'g')} "
                  f"| {fmt(trk['theory']['best_e4'][s.name], '.3g')} | {fmt(trk['theory']['predicted'][s.name], '.3g')} |")
    md += ["", "For the quantized encoders sigma is q / sqrt(12), the error of an angle spread uniformly within "
           "one count; the fit's eps* uses it, although a quantizer's error is neither white nor independent "
           "of the angle (at rest it is a constant).", ""]

    md += ["## The theory: best eps ~ sigma^(1/4)", ""]
    for name, r in res.items():
        th = r["theory"]
        steps = ", ".join(f"{x:.3f}" for x in th["local_exponents"])
        md.append(f"- **{name}:** the best eps for the RMS of e4 scales as sigma^{th['exponent']:.3f} over the "
                  f"three noise levels (theory: 0.25, {fmt(abs(th['exponent'] - 0.25) / 0.25 * 100, '.0f')} % off); "
                  f"from one noise level to the next the exponent is {steps}. "
                  f"The model rms e4 = a eps + b sigma / eps^3 fitted to all {th['model']['runs']} usable noisy runs: "
                  f"a = {th['model']['a']:.3g}, b = {th['model']['b']:.3g}, RMS log residual "
                  f"{th['model']['rms_log_residual']:.2f} (a factor {math.exp(th['model']['rms_log_residual']):.2f}). "
                  f"With the power free, rms e4 = {th['free']['a']:.3g} eps + {th['free']['b']:.3g} sigma / "
                  f"eps^{th['free']['m']:.2f} (a factor {math.exp(th['free']['rms_log_residual']):.2f}): the best eps "
                  f"then scales as sigma^{1 / (1 + th['free']['m']):.3f}, and the last column above is its minimum.")
    md += [""]

    md += ["## What it means for the paper's eps", "",
           f"fails: stopped, or the link left 0.5 rad of r; chatters: u changes by more than {analysis.CHATTER:g} N.m "
           "RMS from one 1 ms sample to the next (1 % of the clamp), a noise torque the motor would feel; good: "
           f"neither, with an RMS of theta1 - r within {GOOD:g}x of the best quiet eps for that sensor; works: "
           "neither, but worse.", "",
           "| eps | " + " | ".join(s.label for s in grid.SENSORS) + " |", "|---|" + "---|" * len(grid.SENSORS)]
    for eps in grid.PAPER_EPS:
        cells = [f"{verdict(rows, 'regulation', s.name, eps)} / {verdict(rows, 'tracking', s.name, eps)}"
                 for s in grid.SENSORS]
        md.append(f"| {eps:g} | " + " | ".join(cells) + " |")
    md += ["", "Each cell: regulation / tracking.", ""]

    for name in (s.name for s in grid.SCENARIOS):
        for measure, title in TABLES:
            t = analysis.table(rows, name, measure)
            md += [f"## {name}: {title}", "", "| sensor | " + " | ".join(f"eps {e:g}" for e in grid.EPS) + " |",
                   "|---|" + "---|" * len(grid.EPS)]
            for i, s in enumerate(grid.SENSORS):
                md.append(f"| {s.label} | " + " | ".join(fmt(v) for v in t[i]) + " |")
            md.append("")
    failed = [r for r in rows if r["error"]]
    md += [f"Runs stopped by an FMU or with non-finite values: {len(failed)}"
           + (": " + "; ".join(f"{r['scenario']} {r['sensor']} eps {r['eps']:g}" for r in failed) if failed else "."),
           "", "Every run's measures: `runs.csv`; the numbers above: `summary.json`."]
    path.write_text("\n".join(md) + "\n")
