"""The sweep's files: sweep.csv (one row per set, value and controller), summary.json, summary.md and
sweep.png (stabilized fraction with its interval, chattering and time at the clamp against the value)."""

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sfjrm_cosim.jobs.campaign.report import write_csv  # noqa: E402
from sfjrm_cosim.jobs.campaign.sweep import holding_range, loop_gain, resolution  # noqa: E402


def _g(x, unit=""):
    return f"{x:.3g}{unit}" if math.isfinite(x) else ("not by the end" if unit == " s" else "n/a")


def smallest_text(s, controller) -> str:
    """'L >= X', 'L >= X (holds up to Y, not at Z)' or 'none up to MAX'."""
    r = holding_range(s["controllers"][controller]["values"])
    if r is None:
        return f"none up to {max(s['values']):g}"
    low, high, again = r
    return f"{s['parameter']} >= {low:g}" + ("" if again is None else f" (holds up to {high:g}, not at {again:g})")


def resolution_text(n: int, target: dict) -> str:
    r = resolution(n)
    head = (f"With {n} sets the half-width of a 95 % interval is at most {r['half_width_at_half']:.3f} (at {n // 2} / {n}); the "
            f"claim (>= {100 * target['fraction']:g} % stabilized, lower bound >= {100 * target['ci95_low']:g} %) ")
    if r["needed"] is None:
        return head + "cannot hold: even all sets stabilized leave the lower bound below it."
    lo, hi = r["ci95_at_needed"]
    return head + f"needs >= {r['needed']} / {n} stabilized (interval ({lo:.3f}, {hi:.3f}))."


def markdown(s) -> str:
    name, t = s["parameter"], s["theory"]
    lines = [f"# Sweep of {name}", "", *([s["written_by"] + ".", ""] if s.get("written_by") else []),
             f"{s['n']} parameter sets (seed {s['seed']}, the campaign's sets, the same for every value) and the "
             f"nominal plant, {s['stop_time']:g} s from theta1 = 0.1 rad at rest; {s['runs']} co-simulations on "
             f"{s['workers']} worker(s) ({s['scheduler']}): wall time {s['wall_time_s']:.1f} s (tasks: "
             f"{s['compute_time_s']:.1f} s).", "", f"Criterion: {s['criterion']}.", "",
             resolution_text(s["n"], s["target"]), "",
             "Per value: time at the clamp = mean over the runs of the fraction of the time abs(u) = u_max; "
             "chattering = median over the runs of the high-pass RMS of u in the sliding phase (u less its 0.05 s "
             "moving average, from the first abs(s) <= 0.05; the paper job's measure); nominal settling = time "
             "after which abs(theta1) <= 1e-3 rad on the nominal plant (the paper job's); beta h / phi = how far the "
             "held u moves s over one step h relative to s inside the boundary layer phi: above about 2 the sampled "
             "loop over-corrects s at every step, and the chattering and the verdicts are set by h (the campaign's "
             "steps are checked at h / 10 with the controller's L = 5, `campaign --check-convergence`).", ""]
    for controller, c in s["controllers"].items():
        cfg = c["config"]
        ctrl = ", ".join(f"{k} = {v:.3g}" if isinstance(v, float) else f"{k} = {v}" for k, v in cfg["ctrl"].items())
        lines += [f"## {controller}: {'output' if cfg['output_feedback'] else 'state'} feedback, h = {cfg['step']:g} s"
                  + (f", {ctrl}" if ctrl else ""), "",
                  f"| {name} | beta | stabilized | fraction (95 % CI, Clopper-Pearson) | FMU errors | median peak abs(u) "
                  "[N.m] | max peak abs(u) [N.m] | time at the clamp | chattering [N.m] | nominal settling | beta h / phi |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for e in c["values"]:
            lines.append(f"| {e['value']:g} | {e['value'] + s['reaching_gain']:g} | {e['stabilized']} / {e['runs']} | "
                         f"{e['fraction']:.3f} ({e['ci95'][0]:.3f}, {e['ci95'][1]:.3f}) | {e['failed_runs']} | "
                         f"{_g(e['median_peak_u'])} | {_g(e['max_peak_u'])} | {100 * e['mean_clamp_fraction']:.2g} % | "
                         f"{_g(e['median_hp_rms'])} | {_g(e['nominal_settling_time'], ' s')} | "
                         f"{loop_gain(cfg, e['value']):.2g} |")
        lines += ["", f"Smallest {name} with >= {100 * s['target']['fraction']:g} % stabilized and the interval's lower "
                  f"bound >= {100 * s['target']['ci95_low']:g} %: {smallest_text(s, controller)}.", ""]
    lines += ["## The theory's bound", "",
              f"L >= sup abs(Y_L) = {t['sup']:.3g} rad/s4 ({t['method']}; python/sfjrm_cosim/jobs/campaign/theory.py). "
              "The sup is at " + ", ".join(f"{k} = {v:.4g}" for k, v in t["params"].items())
              + f", t = {t['time']:g} s, xi = (" + ", ".join(f"{x:.3g}" for x in t["xi"]) + "). Measured smallest: "
              + "; ".join(f"{k}: {smallest_text(s, k)}" for k in s["controllers"]) + ".", "",
              "Files: sweep.csv (one row per set, value and controller), summary.json, sweep.png.", ""]
    return "\n".join(lines)


def figure(path: Path, s):
    fig, axes = plt.subplots(1, 3, figsize=(13.5, 3.8))
    for controller, c in s["controllers"].items():
        v = [e["value"] for e in c["values"]]
        f = [e["fraction"] for e in c["values"]]
        err = [[e["fraction"] - e["ci95"][0] for e in c["values"]], [e["ci95"][1] - e["fraction"] for e in c["values"]]]
        axes[0].errorbar(v, f, yerr=err, marker="o", capsize=3, label=controller)
        axes[1].plot(v, [e["median_hp_rms"] for e in c["values"]], marker="o", label=controller)
        axes[2].plot(v, [100 * e["mean_clamp_fraction"] for e in c["values"]], marker="o", label=controller)
    axes[0].axhline(s["target"]["fraction"], color="k", ls=":", lw=1)
    axes[0].axvline(s["theory"]["sup"], color="k", ls="--", lw=1, label="theory: sup abs(Y)")
    axes[0].set_ylabel("stabilized fraction (95 % CI)")
    axes[1].set_ylabel("chattering: high-pass RMS of u [N.m]")
    axes[1].set_yscale("log")
    axes[2].set_ylabel("time at the clamp [%]")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlabel(f"{s['parameter']} L [rad/s4]")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write(out: Path, drawn, s) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "sweep.csv", drawn)
    (out / "summary.json").write_text(json.dumps(s, indent=2, default=float) + "\n")
    (out / "summary.md").write_text(markdown(s))
    figure(out / "sweep.png", s)
    return s

