"""What one closed-loop co-simulation is (`Case`: the archives, the plant's and the controller's
parameters, the steps, the reference, which master runs it) and the columns of its result, shared
by the fmpy master (`sfjrm_cosim.masters.cosim`) and the Rust one (`sfjrm_cosim.masters.native`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sfjrm_cosim import DIST
from sfjrm_cosim.trajectory import RestToRest

PLANT_OUTPUTS = ["theta1", "omega1", "theta2", "omega2", "xi1", "xi2", "xi3", "xi4", "d"]
CONTROLLER_OUTPUTS = ["u", "u_smc", "s", "xi_hat1", "xi_hat2", "xi_hat3", "xi_hat4"]
XI = ["xi1", "xi2", "xi3", "xi4"]
LOOP_SIGNALS = ["theta1_ref", "y"]
"""The reference r(t) the controller is given (0 when regulating) and the y it is given (theta1, or
the sensor's theta_measured)."""
COLUMNS = ["time"] + PLANT_OUTPUTS + CONTROLLER_OUTPUTS + LOOP_SIGNALS
MASTERS = ("fmpy", "native")


@dataclass
class Case:
    """One closed-loop co-simulation.

    ``step`` is a fixed communication step, or a sequence of steps used in turn, cyclically, until
    ``stop_time`` (the last one is shortened to land on it). ``output_feedback`` False connects xi1..xi4 (state feedback).
    ``derivatives`` passes the plant's exact derivatives of theta1 (orders 1..3) to the controller's
    input derivatives of y. ``plant`` and ``ctrl`` are start values by variable name.
    ``inputs_start_at_zero`` keeps the connected inputs (y, xi1..xi4, tau) at 0 at initialization and
    over the first step, as a Jacobi master whose connector values start at 0 does
    (``fmpy.ssp.simulate_ssp``); from the second step on, the values are the same.
    ``reference``: a trajectory to track (its r..r'''' set on the controller at every communication
    point), None to regulate to 0 as the paper does. ``sensor``: start values of an EncoderSensor
    (``sensor_fmu``) placed between theta1 and y, None to connect theta1 to y directly.
    ``fmi``: 2, or 3 for the FMI 3.0 archives beside the given ones (``DIR/fmi3/<Model>.fmu``); the
    master reads each archive's standard from its model description, so FMI 3.0 archives given
    explicitly work with either. FMI 3.0 has no input derivatives: ``derivatives`` needs FMI 2.0.
    ``master``: "fmpy" (the loop of `sfjrm_cosim.masters.cosim`, the reference) or "native" (the Rust
    master of `sfjrm_cosim.masters.native`: the same FMI calls in the same order, the same array bit for bit).
    """

    step: float | list[float] = 1e-4
    stop_time: float = 10.0
    output_feedback: bool = True
    derivatives: bool = False
    plant: dict[str, float] = field(default_factory=dict)
    ctrl: dict[str, float | bool | int] = field(default_factory=dict)
    inputs_start_at_zero: bool = False
    reference: RestToRest | None = None
    sensor: dict[str, float | int] | None = None
    plant_fmu: Path = DIST / "FlexibleJointPlant.fmu"
    controller_fmu: Path = DIST / "SmcHgoController.fmu"
    sensor_fmu: Path = DIST / "EncoderSensor.fmu"
    fmi: int = 2
    master: str = "fmpy"

    def __post_init__(self):
        if self.master not in MASTERS:
            raise ValueError(f"master must be one of {MASTERS}, got {self.master!r}")
        if self.fmi not in (2, 3):
            raise ValueError(f"fmi must be 2 or 3, got {self.fmi!r}")
        if self.fmi == 3:
            if self.derivatives:
                raise ValueError("derivatives = True passes input derivatives of y, which FMI 3.0 does not have: "
                                 "use fmi = 2, or let the controller extrapolate y (y_extrapolation_order)")
            self.plant_fmu, self.controller_fmu, self.sensor_fmu = (
                fmi3_archive(p) for p in (self.plant_fmu, self.controller_fmu, self.sensor_fmu))
        if self.sensor is not None and self.derivatives:
            raise ValueError("derivatives = True passes the plant's derivatives of theta1 as those of y, "
                             "which a sensor's measurement does not have: use one or the other")
        if self.sensor is not None and self.inputs_start_at_zero:
            raise ValueError("inputs_start_at_zero is not modelled with a sensor")

    def steps(self):
        """The communication steps in order."""
        if np.ndim(self.step) == 0:
            n = int(round(self.stop_time / float(self.step)))
            return np.full(n, float(self.step))
        pattern = np.asarray(self.step, dtype=float)
        if np.any(pattern <= 0):
            raise ValueError("communication steps must be > 0")
        reps = int(np.ceil(self.stop_time / pattern.sum()))
        steps = np.tile(pattern, reps)
        ends = np.cumsum(steps)
        n = int(np.searchsorted(ends, self.stop_time * (1 - 1e-12)) + 1)
        steps = steps[:n]
        steps[-1] -= ends[n - 1] - self.stop_time
        return steps

    def times(self):
        """The communication points: k h for a fixed step (no accumulated rounding), else the sums."""
        steps = self.steps()
        if np.ndim(self.step) == 0:
            return np.arange(len(steps) + 1) * float(self.step)
        return np.concatenate([[0.0], np.cumsum(steps)])


def fmi3_archive(path: Path) -> Path:
    """The FMI 3.0 archive of the model whose FMI 2.0 archive is ``path`` (``DIR/fmi3/<Model>.fmu``);
    ``path`` itself when it is one already."""
    path = Path(path)
    return path if path.parent.name == "fmi3" else path.parent / "fmi3" / path.name
