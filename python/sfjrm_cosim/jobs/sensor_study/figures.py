"""The study's figures: heat maps of the measures over (sensor, eps) and their curves against eps."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

from sfjrm_cosim.jobs.sensor_study import analysis, grid  # noqa: E402

HEAT = [("rms_error", "RMS of theta1 - r [rad]"), ("rms_du", "RMS of u increments [N.m]"),
        ("rms_e4", "RMS of e4 = xi4 - xi_hat4 [rad/s3]")]


def draw(out: Path, rows, results) -> list[Path]:
    return [heat_maps(out / "sensor_heat_maps.png", rows), curves(out / "sensor_curves.png", rows, results)]


def heat_maps(path: Path, rows) -> Path:
    fig, axes = plt.subplots(len(grid.SCENARIOS), len(HEAT), figsize=(16, 8.5))
    for i, scenario in enumerate(grid.SCENARIOS):
        for j, (measure, title) in enumerate(HEAT):
            ax = axes[i, j]
            t = analysis.table(rows, scenario.name, measure)
            positive = t[np.isfinite(t) & (t > 0)]
            norm = LogNorm(positive.min(), positive.max()) if positive.size else None
            image = ax.imshow(np.ma.masked_invalid(t), norm=norm, cmap="viridis", aspect="auto")
            for (a, b), v in np.ndenumerate(t):
                ax.text(b, a, "x" if not np.isfinite(v) else f"{v:.1e}", ha="center", va="center", fontsize=6.5,
                        color="w" if np.isfinite(v) and norm and norm(v) < 0.5 else "k")
            ax.set_xticks(range(len(grid.EPS)), [f"{e:g}" for e in grid.EPS], fontsize=8)
            ax.set_yticks(range(len(grid.SENSORS)), [s.label for s in grid.SENSORS], fontsize=8)
            ax.set_xlabel("eps [s]")
            ax.set_title(f"{scenario.name}: {title}", fontsize=9)
            fig.colorbar(image, ax=ax, shrink=0.8)
    fig.suptitle("Sensor study: output feedback with the peaking remedies at 1 kHz (x: the loop left 0.5 rad of r or failed)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def curves(path: Path, rows, results) -> Path:
    fig, axes = plt.subplots(2, len(grid.SCENARIOS), figsize=(13, 9), sharex=True)
    eps_fine = np.geomspace(min(grid.EPS), max(grid.EPS), 200)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for j, scenario in enumerate(grid.SCENARIOS):
        model = results[scenario.name]["theory"]["model"]
        for row_axes, measure, label in ((0, "rms_e4", "RMS of e4 [rad/s3]"), (1, "rms_error", "RMS of theta1 - r [rad]")):
            ax = axes[row_axes, j]
            t = analysis.table(rows, scenario.name, measure)
            for i, s in enumerate(grid.SENSORS):
                ax.loglog(grid.EPS, t[i], "o-", color=colors[i % len(colors)], label=s.label, ms=4)
                if measure == "rms_e4" and s.noise_std > 0:
                    fit = model["a"] * eps_fine + model["b"] * s.noise_std / eps_fine**3
                    ax.loglog(eps_fine, fit, "--", color=colors[i % len(colors)], lw=0.8)
            ax.set_ylabel(label)
            ax.grid(True, which="both", alpha=0.3)
            ax.set_title(f"{scenario.name}" + (" (dashed: a eps + b sigma / eps^3, fitted)" if measure == "rms_e4" else ""),
                         fontsize=9)
        axes[1, j].set_xlabel("eps [s]")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
