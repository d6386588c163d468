"""The main job: the paper's default closed loop (eps = 0.01, clamp +-10, 10 s) co-simulated through
the two FMUs: state feedback, output feedback as the paper specifies it (observer started at 0), and
output feedback with the standard remedies for peaking (observer started at the first measurement,
estimates saturated to twice the state-feedback run's peaks); and the same three as the continuous-time
loop of the paper, through both FMUs as Model Exchange FMUs (sfjrm_cosim.masters.model_exchange: no hold of u, no
reconstruction of y). Then the tracking run of sfjrm_cosim.jobs.closed_loop.tracking (a rest-to-rest move, state
feedback and output feedback with an ideal sensor and with a 12-bit encoder). Writes
results/closed_loop.csv (every variable of each run, prefixed by its name, every output_interval),
results/closed_loop.png, results/tracking.{csv,png}, and prints one line each; results/closed_loop.txt
holds the lines it prints, the same text, under a line with the command and its wall time."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate  # noqa: E402
from sfjrm_cosim.masters.model_exchange import MECase, simulate  # noqa: E402
from sfjrm_cosim.metrics import estimate_limits, settling_time  # noqa: E402
from sfjrm_cosim.provenance import Origin  # noqa: E402
from sfjrm_cosim.jobs.closed_loop import tracking  # noqa: E402

XI = ["xi1", "xi2", "xi3", "xi4"]
UNITS = ["rad", "rad/s", "rad/s$^2$", "rad/s$^3$"]


def shown(path: Path) -> str:
    """A path as the job prints it: relative to the working directory when inside it (results/...
    from the repository root, as `cargo xtask run` runs it), else absolute."""
    path = path.resolve()
    return str(path.relative_to(Path.cwd())) if path.is_relative_to(Path.cwd()) else str(path)


def summary(name, r, sfc):
    settle = settling_time(r.time, r.theta1, 1e-3)
    settles = f"at {settle:6.3f} s" if np.isfinite(settle) else "not by the end"
    return (f"{name:13s} settles (|theta1| < 1e-3 rad) {settles}; "
            f"max |theta1| {np.abs(r.theta1).max():.4f} rad; max |u| {np.abs(r.u).max():6.3f} N.m; "
            f"max |theta1 - theta1_SFC| {np.abs(r.theta1 - sfc.theta1).max():.4f} rad; "
            f"theta1(end) {r.theta1[-1]: .3e} rad")


def run(out: Path, step: float, stop_time: float, output_interval: float = 1e-3, origin: Origin | None = None):
    origin = Origin.of(origin, "closed-loop")
    out.mkdir(parents=True, exist_ok=True)
    sfc = cosimulate(Case(step=step, stop_time=stop_time, output_feedback=False))
    limits = estimate_limits(sfc)
    remedies = {"observer_init_from_y": True, **limits}
    runs = {
        "sfc": sfc,
        "ofc_paper": cosimulate(Case(step=step, stop_time=stop_time)),
        "ofc_remedies": cosimulate(Case(step=step, stop_time=stop_time, ctrl=remedies)),
    }
    me = dict(stop_time=stop_time, output_interval=output_interval)
    continuous = {
        "sfc_me": simulate(MECase(output_feedback=False, **me)),
        "ofc_paper_me": simulate(MECase(**me)),
        "ofc_remedies_me": simulate(MECase(ctrl=remedies, **me)),
    }

    columns = ["time"] + [f"{name}_{c}" for name, r in runs.items() for c in r.dtype.names if c != "time"]
    data = np.column_stack([sfc.time] + [r[c] for r in runs.values() for c in r.dtype.names if c != "time"])
    every = max(1, int(round(output_interval / step)))
    data = data[::every]
    for name, (r, _) in continuous.items():
        columns += [f"{name}_{c}" for c in r.dtype.names if c != "time"]
        data = np.column_stack([data] + [r[c] for c in r.dtype.names if c != "time"])
    csv = out / "closed_loop.csv"
    np.savetxt(csv, data, delimiter=",", header=",".join(columns), comments="", fmt="%.10g")

    labels = {"sfc": "state feedback", "ofc_paper": "output feedback, as published",
              "ofc_remedies": "output feedback, init from y + estimate limits"}
    styles = {"sfc": dict(color="k", lw=1.6), "ofc_paper": dict(color="tab:red", lw=1.0),
              "ofc_remedies": dict(color="tab:blue", lw=1.0, ls="--")}
    fig, axes = plt.subplots(3, 2, figsize=(12, 10))
    for name, r in runs.items():
        axes[0, 0].plot(r.time, r.theta1, label=labels[name], **styles[name])
        axes[0, 1].plot(r.time, r.u, label=labels[name], **styles[name])
    for name, (r, _) in continuous.items():
        style = dict(styles[name[:-3]], lw=2.4, alpha=0.35, ls="-")
        label = f"{labels[name[:-3]]}, continuous time (ME)"
        axes[0, 0].plot(r.time, r.theta1, label=label, **style)
        axes[0, 1].plot(r.time, r.u, label=label, **style)
    axes[0, 0].set_ylabel(r"$\theta_1$ [rad]")
    axes[0, 1].set_ylabel("u [N.m]")
    for i, (x, unit) in enumerate(zip(XI, UNITS)):
        ax = axes.flat[2 + i]
        for name in ("ofc_paper", "ofc_remedies"):
            r = runs[name]
            ax.plot(r.time, r[x] - r[f"xi_hat{i + 1}"], label=labels[name], **styles[name])
        ax.set_yscale("symlog", linthresh=1e-3 * 10 ** i)
        ax.set_xlim(0, 0.6)
        ax.set_ylabel(rf"$e_{i + 1} = \xi_{i + 1} - \hat\xi_{i + 1}$ [{unit}]")
        ax.set_title(f"estimation error e{i + 1}, first 0.6 s", fontsize=9)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(loc="upper right", fontsize=8)
    axes[1, 0].legend(loc="upper right", fontsize=8)
    fig.suptitle(f"SFJRM closed loop, eps = 0.01, |u| <= 10 N.m, co-simulated at h = {step:g} s "
                 f"(y extrapolated with order 3)\nwide pale lines: the same loops in continuous time (both FMUs as Model Exchange)")
    fig.tight_layout()
    png = out / "closed_loop.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)

    txt = out / "closed_loop.txt"
    lines = [summary(name, r, sfc) for name, r in runs.items()]
    sfc_me = continuous["sfc_me"][0]
    for name, (r, stats) in continuous.items():
        cs = runs[name[:-3]]
        gap = np.abs(r.theta1 - cs.theta1[::every]).max()
        lines.append(f"{summary(name, r, sfc_me)}; max |theta1 - theta1_CS| {gap:.2e} rad; "
                     f"{stats.steps} solver steps, {stats.rhs} right-hand sides, {stats.events} event"
                     + ("" if stats.events == 1 else "s"))
    lines.append("estimate limits (2x the state-feedback peaks): "
                 + ", ".join(f"{k} = {v:.3g}" for k, v in limits.items()))
    tracking_lines, written = tracking.run(out, stop_time)
    lines += tracking_lines
    lines.append(f"wrote {shown(csv)}, {shown(png)}, " + ", ".join(shown(p) for p in written) + f" and {shown(txt)}")
    txt.write_text("\n".join([origin.line(), *lines]) + "\n")
    for line in lines:
        print(line)
