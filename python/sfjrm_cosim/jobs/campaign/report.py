"""The campaign's files: runs.csv, summary.json, summary.md, final_theta1.png, peak_u.png and
verdicts.png (verdict against M L / (M L)_nom and b / b_nom, the two numbers of ``mismatch``)."""

import csv
import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.stats import binomtest  # noqa: E402

from sfjrm_cosim.jobs.campaign import metrics, mismatch, sampling  # noqa: E402

METRICS = ["final_theta1", "peak_theta1", "peak_u", "settling_time", "stabilized", "error"]
DERIVED = ["ml_ratio", "b_ratio", "gravity_ratio"]
WORST = 5
GRAVITY_BINS = [0.0, 1.0, 2.0, 3.0, math.inf]
BANDS = [1e-3, 1e-2, 1e-1, 1.0]  # how the verdict depends on the criterion's band


def table(sets, rows):
    """One record per (set, controller): index, controller, parameters, derived ratios, metrics."""
    out = []
    for row in rows:
        p = sets[row["index"]]
        derived = {"ml_ratio": mismatch.ml_ratio(p), "b_ratio": mismatch.b(p) / mismatch.b(sampling.NOMINAL),
                   "gravity_ratio": mismatch.gravity_ratio(p)}
        out.append({"index": row["index"], "controller": row["controller"], **p, **derived,
                    **{k: row[k] for k in METRICS}})
    return out


def write_csv(path: Path, records):
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(records[0]))
        writer.writeheader()
        for r in records:
            writer.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})


def fraction(records):
    k, n = sum(r["stabilized"] for r in records), len(records)
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact")
    return {"stabilized": k, "runs": n, "fraction": k / n, "ci95": [ci.low, ci.high],
            "failed_runs": sum(bool(r["error"]) for r in records)}


def by_gravity_ratio(records):
    out = []
    for lo, hi in zip(GRAVITY_BINS[:-1], GRAVITY_BINS[1:]):
        inside = [r for r in records if lo <= r["gravity_ratio"] < hi]
        out.append({"range": [lo, hi], "runs": len(inside), "stabilized": sum(r["stabilized"] for r in inside)})
    return out


def summarize(records, configs, info, n, seed, stop_time):
    per = {}
    for name in configs:
        rs = [r for r in records if r["controller"] == name]
        worst = sorted(rs, key=lambda r: (-r["final_theta1"], r["index"]))[:WORST]
        per[name] = {**fraction(rs), "config": configs[name], "by_gravity_ratio": by_gravity_ratio(rs),
                     "below_band": {str(b): sum(r["final_theta1"] < b for r in rs) for b in BANDS},
                     "median_final_theta1": float(np.median([r["final_theta1"] for r in rs])),
                     "median_peak_u": float(np.median([r["peak_u"] for r in rs])),
                     "worst": [{k: r[k] for k in ["index", *sampling.NAMES, "ml_ratio", "gravity_ratio",
                                                  "final_theta1", "peak_theta1", "peak_u", "error"]} for r in worst]}
    return {"n": n, "seed": seed, "stop_time": stop_time, "criterion": criterion_text(),
            "ranges": sampling.ranges(), "controllers": per, **info}


def criterion_text():
    return (f"stabilized: the run completed without an FMU error, all values finite, and max |theta1| over "
            f"the last {metrics.WINDOW:g} s < {metrics.BAND:g} rad")


def _fmt(x):
    return f"{x:.3g}" if isinstance(x, float) else str(x)


def markdown(s):
    lines = ["# Robustness campaign", "", *([s["written_by"] + ".", ""] if s.get("written_by") else []),
             f"{s['n']} parameter sets, seed {s['seed']}, {s['stop_time']:g} s from theta1 = 0.1 rad at rest; "
             f"{s['runs']} co-simulations on {s['workers']} worker(s) ({s['scheduler']}): wall time "
             f"{s['wall_time_s']:.1f} s (tasks: {s['compute_time_s']:.1f} s).", "",
             f"Criterion: {s['criterion']}.", "",
             "Ranges (uniform): " + ", ".join(f"{k} in [{lo:.4g}, {hi:.4g}]" for k, (lo, hi) in s["ranges"].items())
             + " (d_frequency in rad/s: d = d_amplitude sin(d_frequency t)); g and the initial state as in the paper.",
             "", "| controller | configuration | stabilized | fraction (95 % CI, Clopper-Pearson) | FMU errors "
             "| median final abs(theta1) [rad] | median peak abs(u) [N.m] |", "|---|---|---|---|---|---|---|"]
    for name, c in s["controllers"].items():
        cfg = c["config"]
        ctrl = ", ".join(f"{k} = {_fmt(v)}" for k, v in cfg["ctrl"].items()) or "defaults"
        lines.append(f"| {name} | {'output' if cfg['output_feedback'] else 'state'} feedback, h = {cfg['step']:g} s, "
                     f"{ctrl} | {c['stabilized']} / {c['runs']} | {c['fraction']:.3f} ({c['ci95'][0]:.3f}, "
                     f"{c['ci95'][1]:.3f}) | {c['failed_runs']} | {c['median_final_theta1']:.3g} | "
                     f"{c['median_peak_u']:.3g} |")
    lines += ["", "Sets whose max abs(theta1) over the last second is below other bands (the criterion's is "
              f"{metrics.BAND:g} rad):", "", "| controller | " + " | ".join(f"< {b:g} rad" for b in BANDS) + " |",
              "|---|" + "---|" * len(BANDS)]
    for name, c in s["controllers"].items():
        lines.append(f"| {name} | " + " | ".join(str(c["below_band"][str(b)]) for b in BANDS) + " |")
    lines += ["", "## Which sets fail", "",
              "The controller cancels the gravity torque with its nominal M L; to leading order the error g (M_p L_p - "
              "M_n L_n) sin theta1, plus the disturbance, must stay below beta / b_n = 0.2 N.m for the sliding mode to "
              "hold (`python/sfjrm_cosim/jobs/campaign/mismatch.py` derives it; a predictor, not a bound: b_p / b_n and the "
              "K, I, J-dependent rest of the model error also count). gravity_ratio = (abs(g dML sin 0.40) + "
              "d_amplitude) / 0.2, at the 0.40 rad that nominal state feedback swings to; stabilized / runs per "
              "range of it:", "",
              "| controller | " + " | ".join(f"[{lo:g}, {hi:g})" for lo, hi in zip(GRAVITY_BINS[:-1], GRAVITY_BINS[1:]))
              + " |", "|---|" + "---|" * (len(GRAVITY_BINS) - 1)]
    for name, c in s["controllers"].items():
        lines.append(f"| {name} | " + " | ".join(f"{b['stabilized']} / {b['runs']}" for b in c["by_gravity_ratio"]) + " |")
    lines += ["", f"## Worst cases (largest final abs(theta1)), {WORST} per controller", ""]
    head = ["index", *sampling.NAMES, "ml_ratio", "gravity_ratio", "final_theta1", "peak_theta1", "peak_u", "error"]
    for name, c in s["controllers"].items():
        lines += [f"### {name}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for w in c["worst"]:
            lines.append("| " + " | ".join(_fmt(w[k]) for k in head) + " |")
        lines.append("")
    lines += ["Files: runs.csv (one row per set and controller), summary.json, final_theta1.png, peak_u.png, "
              "verdicts.png.", ""]
    return "\n".join(lines)


def plots(out: Path, records, names):
    fig, axes = plt.subplots(1, len(names), figsize=(4.5 * len(names), 3.6), sharey=True, squeeze=False)
    finite = [r["final_theta1"] for r in records if math.isfinite(r["final_theta1"]) and r["final_theta1"] > 0]
    lo, hi = (min(finite), max(finite)) if finite else (1e-6, 1.0)
    bins = np.logspace(np.floor(np.log10(lo)), np.ceil(np.log10(hi)), 40)
    for ax, name in zip(axes[0], names):
        values = [r["final_theta1"] for r in records if r["controller"] == name and math.isfinite(r["final_theta1"])]
        ax.hist(values, bins=bins, color="tab:blue")
        ax.axvline(metrics.BAND, color="k", ls="--", lw=1, label=f"criterion {metrics.BAND:g} rad")
        ax.set_xscale("log")
        ax.set_title(name, fontsize=10)
        ax.set_xlabel(r"max $|\theta_1|$ over the last second [rad]")
    axes[0, 0].set_ylabel("parameter sets")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "final_theta1.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, len(names), figsize=(4.5 * len(names), 3.6), sharey=True, squeeze=False)
    finite = [r["peak_u"] for r in records if math.isfinite(r["peak_u"])]
    bins = np.linspace(0.0, max(finite) * 1.02 if finite else 1.0, 41)
    for ax, name in zip(axes[0], names):
        ax.hist([r["peak_u"] for r in records if r["controller"] == name and math.isfinite(r["peak_u"])],
                bins=bins, color="tab:orange")
        ax.set_title(name, fontsize=10)
        ax.set_xlabel(r"peak $|u|$ [N.m]")
    axes[0, 0].set_ylabel("parameter sets")
    fig.tight_layout()
    fig.savefig(out / "peak_u.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, len(names), figsize=(4.5 * len(names), 4.0), sharey=True, squeeze=False)
    for ax, name in zip(axes[0], names):
        rs = [r for r in records if r["controller"] == name]
        for ok, color, label in ((True, "tab:green", "stabilized"), (False, "tab:red", "not stabilized")):
            sel = [r for r in rs if r["stabilized"] == ok]
            ax.scatter([r["ml_ratio"] for r in sel], [r["b_ratio"] for r in sel], s=6, c=color, label=label)
        ml = np.linspace(0.62, 1.46, 200)
        for sign in (-1, 1):  # gravity_ratio = 1 without disturbance
            ax.axvline(1 + sign * mismatch.torque_margin() / (mismatch.G * np.sin(mismatch.NOMINAL_PEAK_THETA1)),
                       color="k", ls=":", lw=1)
        ax.set_xlim(ml[0], ml[-1])
        ax.set_title(name, fontsize=10)
        ax.set_xlabel(r"$M L / (M L)_{nom}$")
    axes[0, 0].set_ylabel(r"$b / b_{nom}$,  b = K / (I J)")
    axes[0, 0].legend(fontsize=8, loc="upper left")
    fig.suptitle("verdict per parameter set (dotted: gravity_ratio = 1 without disturbance)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "verdicts.png", dpi=110)
    plt.close(fig)


def write(out: Path, sets, rows, configs, info, n, seed, stop_time, written_by=None):
    """runs.csv, summary.json, summary.md and the plots; ``written_by``: the line with the command and
    its wall time (provenance.Origin.line), the first of summary.md and "written_by" in summary.json."""
    out.mkdir(parents=True, exist_ok=True)
    records = table(sets, rows)
    write_csv(out / "runs.csv", records)
    s = summarize(records, configs, info, n, seed, stop_time)
    if written_by:
        s = {"written_by": written_by, **s}
    (out / "summary.json").write_text(json.dumps(s, indent=2, default=float) + "\n")
    (out / "summary.md").write_text(markdown(s))
    plots(out, records, list(configs))
    return s
