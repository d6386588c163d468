"""A rest-to-rest reference for the controller's tracking inputs (theta1_ref, theta1_ref_d1..d4).

r(t) moves from r0 to r1 over [start, start + duration] along the degree-9 polynomial whose first
four derivatives vanish at both ends, and rests before and after:

    r(t) = r0 + (r1 - r0) p(tau),  tau = (t - start) / duration,
    p(tau) = 126 tau^5 - 420 tau^6 + 540 tau^7 - 315 tau^8 + 70 tau^9

so r, r', r'', r''' and r'''' are continuous everywhere (r'''' is what the law feeds forward; its
derivative jumps at the two ends, which a solver must treat as breakpoints).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.polynomial import Polynomial

SMOOTHSTEP9 = Polynomial([0, 0, 0, 0, 0, 126, -420, 540, -315, 70])
"""p(tau): p(0) = 0, p(1) = 1, p^(k)(0) = p^(k)(1) = 0 for k = 1..4."""

INPUTS = ["theta1_ref", "theta1_ref_d1", "theta1_ref_d2", "theta1_ref_d3", "theta1_ref_d4"]
"""The controller's reference inputs, in the order of `RestToRest.at`."""


@dataclass(frozen=True)
class RestToRest:
    """r0 -> r1 (rad) in `duration` s, starting at `start` s; hashable (the reference ODE caches on it)."""

    r0: float = 0.0
    r1: float = 1.0
    start: float = 0.5
    duration: float = 2.0

    def __post_init__(self):
        if not self.duration > 0:
            raise ValueError(f"duration must be > 0 (got {self.duration})")

    @cached_property
    def _derivatives(self):
        """p^(k)(tau) / duration^k for k = 0..4, as polynomials in tau."""
        out, poly = [], SMOOTHSTEP9
        for k in range(5):
            out.append(poly / self.duration**k)
            poly = poly.deriv()
        return out

    @property
    def breakpoints(self) -> tuple[float, float]:
        """Where r''''' jumps: the two ends of the move."""
        return (self.start, self.start + self.duration)

    def at(self, t: float) -> list[float]:
        """[r, r', r'', r''', r''''] at time t."""
        tau = (t - self.start) / self.duration
        if tau <= 0.0:
            return [self.r0, 0.0, 0.0, 0.0, 0.0]
        if tau >= 1.0:
            return [self.r1, 0.0, 0.0, 0.0, 0.0]
        span = self.r1 - self.r0
        values = [span * float(poly(tau)) for poly in self._derivatives]
        values[0] += self.r0
        return values

    def table(self, times) -> np.ndarray:
        """The same at many times: shape (len(times), 5)."""
        return np.array([self.at(float(t)) for t in np.asarray(times, dtype=float)])
