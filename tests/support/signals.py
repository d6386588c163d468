"""Prescribed open-loop inputs: a piecewise-linear tau and a staircase tau_d, as functions and as fmpy input."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class OpenLoopInputs:
    """tau: linear between tau_knots (held outside); tau_d: tau_d_levels[k] on [jumps[k-1], jumps[k])."""

    tau_knots: np.ndarray
    tau_values: np.ndarray
    tau_d_jumps: np.ndarray
    tau_d_levels: np.ndarray  # one more than jumps

    def tau(self, t):
        return np.interp(t, self.tau_knots, self.tau_values)

    def tau_slope(self, t):
        """Slope of the linear piece that contains [t, t + dt) for a small dt > 0."""
        k = np.clip(np.searchsorted(self.tau_knots, t, side="right") - 1, 0, self.tau_knots.size - 2)
        dt = np.diff(self.tau_knots)[k]
        inside = (t >= self.tau_knots[0]) & (t < self.tau_knots[-1])
        return np.where(inside, np.diff(self.tau_values)[k] / dt, 0.0)

    def tau_d(self, t):
        """Right-continuous staircase: the value after a jump at t."""
        return self.tau_d_levels[np.searchsorted(self.tau_d_jumps, t, side="right")]

    def tau_d_left(self, t, eps=1e-9):
        """Left limit of the staircase (the value before a jump at t); eps absorbs rounding of t."""
        return self.tau_d(np.asarray(t) - eps)

    def breakpoints(self):
        return np.union1d(self.tau_knots, self.tau_d_jumps)

    def fmpy_table(self):
        """Structured array for fmpy.simulate_fmu(input=...).

        Every breakpoint is a repeated time (before, after): fmpy treats it as an input event, ends a
        step there, and takes the value and slope after it. A kink of tau that is not an event would
        get the slope of the piece before the kink for the whole following step.
        """
        rows = [(self.tau_knots[0], self.tau(self.tau_knots[0]), self.tau_d(self.tau_knots[0]))]
        for t in self.breakpoints():
            if self.tau_knots[0] < t < self.tau_knots[-1]:
                rows.append((t, self.tau(t), self.tau_d_left(t)))
                rows.append((t, self.tau(t), self.tau_d(t)))
        rows.append((self.tau_knots[-1], self.tau(self.tau_knots[-1]), self.tau_d(self.tau_knots[-1])))
        return np.array(rows, dtype=[("time", np.float64), ("tau", np.float64), ("tau_d", np.float64)])


def default_inputs(seed=3252, stop_time=10.0):
    """tau: knots every 0.5 s, |tau| <= 0.1 N.m; tau_d: jumps every 1 s plus one off any step grid.

    The tables start before t = 0 and end after stop_time, so that neither end is a breakpoint.
    """
    rng = np.random.default_rng(seed)
    knots = np.concatenate([[-0.5], np.arange(0.5, stop_time, 0.5), [stop_time + 0.5]])
    jumps = np.concatenate([np.arange(1.0, stop_time, 1.0), [7.123456]])
    jumps.sort()
    return OpenLoopInputs(
        tau_knots=knots,
        tau_values=rng.uniform(-0.1, 0.1, knots.size),
        tau_d_jumps=jumps,
        tau_d_levels=rng.uniform(-0.03, 0.03, jumps.size + 1),
    )
