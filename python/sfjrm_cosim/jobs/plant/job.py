"""The plant alone, in open loop: free motion from the paper's x(0) = (0.1, 0, 0, 0), then a torque
step and the built-in sinusoidal disturbance. Writes a CSV of every output and a PNG plot."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402
from fmpy.util import write_csv  # noqa: E402

OUTPUTS = ["theta1", "omega1", "theta2", "omega2", "xi1", "xi2", "xi3", "xi4", "d"]


def torque_input(stop_time):
    """tau = 0 until 5 s, then a 0.05 N.m step (a repeated time marks the jump); tau_d = 0."""
    t_step = min(5.0, stop_time)
    return np.array(
        [(0.0, 0.0, 0.0), (t_step, 0.0, 0.0), (t_step, 0.05, 0.0), (stop_time, 0.05, 0.0)],
        dtype=[("time", np.float64), ("tau", np.float64), ("tau_d", np.float64)],
    )


def run(fmu: Path, out: Path, stop_time: float, step: float):
    out.mkdir(parents=True, exist_ok=True)
    result = simulate_fmu(
        str(fmu),
        fmi_type="CoSimulation",
        stop_time=stop_time,
        output_interval=step,
        start_values={"d_amplitude": 0.02, "d_frequency": 2.0},
        input=torque_input(stop_time),
        output=OUTPUTS,
    )
    csv = out / "plant_open_loop.csv"
    write_csv(str(csv), result)

    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    t = result["time"]
    axes[0].plot(t, result["theta1"], label=r"$\theta_1$ (link)")
    axes[0].plot(t, result["theta2"], label=r"$\theta_2$ (motor)")
    axes[0].set_ylabel("angle [rad]")
    axes[1].plot(t, result["xi3"], label=r"$\xi_3$ link acceleration [rad/s$^2$]")
    axes[1].plot(t, result["xi4"], label=r"$\xi_4$ link jerk [rad/s$^3$]", alpha=0.7)
    axes[1].set_ylabel("normal form")
    axes[2].plot(t, result["d"], label="d (disturbance)")
    axes[2].step(t, np.where(t >= 5.0, 0.05, 0.0), where="post", label=r"$\tau$", ls="--")
    axes[2].set_ylabel("torque [N.m]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right")
    fig.suptitle(f"FlexibleJointPlant, open loop from x(0) = (0.1, 0, 0, 0), h = {step:g} s")
    fig.tight_layout()
    png = out / "plant_open_loop.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    print(
        f"plant open loop: {len(t)} points to t = {t[-1]:g} s at h = {step:g} s; "
        f"theta1 in [{result['theta1'].min():.4f}, {result['theta1'].max():.4f}] rad; "
        f"wrote {csv} and {png}"
    )
