"""The main job's tracking run (beyond the paper): the rest-to-rest move 0 -> 1 rad in 2 s from t = 0.5 s,
from rest, with a 1 kHz digital controller (h = 1 ms): state feedback, output feedback with the peaking
remedies fed by an ideal sensor (y = theta1 at every sample), and the same fed by a 12-bit encoder
(EncoderSensor, 4096 counts/rev, sampled at 1 kHz), at the paper's default eps = 0.01 and at its
largest, eps = 0.1. Writes results/tracking.csv and
results/tracking.png and returns the lines the main job prints."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate  # noqa: E402
from sfjrm_cosim.metrics import estimate_limits  # noqa: E402
from sfjrm_cosim.trajectory import RestToRest  # noqa: E402

MOVE = RestToRest(r0=0.0, r1=1.0, start=0.5, duration=2.0)
STEP = 1e-3
STOP = 5.0
ENCODER = {"counts_per_rev": 4096, "noise_std": 0.0, "sample_period": 1e-3}
AT_REST = {"theta1_start": 0.0}


def summary(name: str, r, hold_from: float) -> str:
    e = r.theta1 - r.theta1_ref
    held = r.time >= hold_from
    du = np.diff(r.u)
    after = f"{np.abs(e[held]).max():.3e} rad" if held.any() else "-"
    return (f"{name:29s} max |theta1 - r| {np.abs(e).max():.3e} rad; RMS {np.sqrt(np.mean(e**2)):.3e} rad; "
            f"after the move max |theta1 - r| {after}; max |u| {np.abs(r.u).max():6.3f} N.m; "
            f"RMS of u increments {np.sqrt(np.mean(du**2)):.3e} N.m")


def run(out: Path, stop_time: float = STOP) -> tuple[list[str], list[Path]]:
    stop = min(stop_time, STOP)
    common = dict(step=STEP, stop_time=stop, plant=AT_REST, reference=MOVE)
    sfc = cosimulate(Case(output_feedback=False, **common))
    remedies = {"observer_init_from_y": True, **estimate_limits(sfc)}
    runs = {
        "tracking_sfc": sfc,
        "tracking_ofc_ideal": cosimulate(Case(ctrl=remedies, **common)),
        "tracking_ofc_encoder12": cosimulate(Case(ctrl=remedies, sensor=ENCODER, **common)),
        "tracking_ofc_encoder12_eps0.1": cosimulate(Case(ctrl={**remedies, "eps": 0.1}, sensor=ENCODER, **common)),
    }
    labels = {"tracking_sfc": "state feedback", "tracking_ofc_ideal": "output feedback + remedies, ideal sensor",
              "tracking_ofc_encoder12": "output feedback + remedies, 12-bit encoder",
              "tracking_ofc_encoder12_eps0.1": "the same at eps = 0.1"}
    styles = {"tracking_sfc": dict(color="k", lw=1.6), "tracking_ofc_ideal": dict(color="tab:blue", lw=1.0, ls="--"),
              "tracking_ofc_encoder12": dict(color="tab:orange", lw=0.8),
              "tracking_ofc_encoder12_eps0.1": dict(color="tab:green", lw=1.0)}

    csv = out / "tracking.csv"
    columns = ["time"] + [f"{name}_{c}" for name, r in runs.items() for c in r.dtype.names if c != "time"]
    data = np.column_stack([sfc.time] + [r[c] for r in runs.values() for c in r.dtype.names if c != "time"])
    np.savetxt(csv, data, delimiter=",", header=",".join(columns), comments="", fmt="%.10g")

    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    axes[0, 0].plot(sfc.time, sfc.theta1_ref, color="0.6", lw=3, label="reference r")
    for name, r in runs.items():
        axes[0, 0].plot(r.time, r.theta1, label=labels[name], **styles[name])
        axes[0, 1].plot(r.time, r.theta1 - r.theta1_ref, label=labels[name], **styles[name])
        axes[1, 0].plot(r.time, r.u, label=labels[name], **styles[name])
        if name != "tracking_sfc":  # state feedback does not use the estimates
            axes[1, 1].plot(r.time, r.xi4 - r.xi_hat4, label=labels[name], **styles[name])
    axes[0, 0].set_ylabel(r"$\theta_1$ [rad]")
    axes[0, 1].set_ylabel(r"$\theta_1 - r$ [rad]")
    axes[0, 1].set_yscale("symlog", linthresh=1e-4)
    axes[1, 0].set_ylabel("u [N.m]")
    axes[1, 1].set_ylabel(r"$e_4 = \xi_4 - \hat\xi_4$ [rad/s$^3$]")
    axes[1, 1].set_yscale("symlog", linthresh=1e-2)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Tracking 0 -> 1 rad in 2 s (eps = 0.01 unless noted, |u| <= 10 N.m), a 1 kHz controller "
                 "(h = 1 ms); the encoder: 4096 counts/rev sampled at 1 kHz")
    fig.tight_layout()
    png = out / "tracking.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    hold_from = MOVE.start + MOVE.duration
    lines = [summary(name, r, hold_from) for name, r in runs.items()]
    return lines, [csv, png]
