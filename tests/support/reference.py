"""Independent reference model of the flexible-joint plant, written from the paper and the interface spec.

State z = (theta1, omega1, theta2, omega2), paper eqs 3-6 with the matched disturbance d at the motor:

    theta1' = omega1
    omega1' = -(M g L / I) sin(theta1) - (K / I) (theta1 - theta2)
    theta2' = omega2
    omega2' = (K / J) (theta1 - theta2) + (tau + d) / J
    d(t)    = tau_d(t) + d_amplitude sin(d_frequency t)

Normal form xi = T(z), eqs 12-15. Solved with scipy's DOP853 at tight tolerances, restarting at the
breakpoints of the inputs so that the integrator never steps across a kink or a jump.
"""

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

PAPER_X0 = (0.1, 0.0, 0.0, 0.0)
"""The paper's initial state x(0) (Section 5)."""


@dataclass(frozen=True)
class Params:
    """Plant parameters; defaults are the paper's Table 1 and the spec's disturbance defaults."""

    M: float = 1.0
    L: float = 1.0
    g: float = 9.8
    K: float = 0.3
    I: float = 0.5
    J: float = 0.008
    d_amplitude: float = 0.0
    d_frequency: float = 2.0


def disturbance(t, params, tau_d):
    """Total disturbance torque d = tau_d + d_amplitude sin(d_frequency t)."""
    return tau_d + params.d_amplitude * np.sin(params.d_frequency * t)


def rhs(t, z, params, tau_fn, tau_d_fn):
    """Right-hand side of eqs 3-6 with tau = tau_fn(t) and the disturbance d(t) at the motor shaft."""
    p = params
    theta1, omega1, theta2, omega2 = z
    d = disturbance(t, p, tau_d_fn(t))
    return np.array([
        omega1,
        -(p.M * p.g * p.L / p.I) * np.sin(theta1) - (p.K / p.I) * (theta1 - theta2),
        omega2,
        (p.K / p.J) * (theta1 - theta2) + (tau_fn(t) + d) / p.J,
    ])


def _xi_terms(z, params):
    """The terms whose sums are xi1..xi4 (eqs 12-15); z has shape (4,) or (4, n)."""
    p = params
    theta1, omega1, theta2, omega2 = np.asarray(z, dtype=float)
    a = p.M * p.g * p.L / p.I
    return (
        (theta1,),
        (omega1,),
        (-a * np.sin(theta1), -(p.K / p.I) * (theta1 - theta2)),
        (-a * np.cos(theta1) * omega1, -(p.K / p.I) * (omega1 - omega2)),
    )


def xi(z, params):
    """Normal-form state (xi1, xi2, xi3, xi4) of eqs 12-15: link angle, rate, acceleration, jerk."""
    return np.array([sum(terms) for terms in _xi_terms(z, params)])


def xi_rounding_scale(z, params):
    """Sum of the magnitudes of the terms of each xi_k: the size rounding errors of xi_k scale with."""
    return np.array([sum(np.abs(t) for t in terms) for terms in _xi_terms(z, params)])


def solve(params, z0, t_out, tau_fn, tau_d_fn, breakpoints=(), rtol=1e-11, atol=1e-13):
    """States at the times t_out (ascending, from t_out[0]), shape (len(t_out), 4).

    Integration restarts at every breakpoint inside (t_out[0], t_out[-1]). Within a segment [a, b] the
    inputs are evaluated at t clamped to the open interval (a, b), so a jump exactly at a breakpoint is
    seen only by the segment that starts there, whatever side the input functions take at the jump.
    """
    t_out = np.asarray(t_out, dtype=float)
    if np.any(np.diff(t_out) < 0):
        raise ValueError("t_out must be ascending")
    t0, t_end = t_out[0], t_out[-1]
    inner = sorted(b for b in set(breakpoints) if t0 < b < t_end)
    edges = [t0, *inner, t_end]

    z = np.array(z0, dtype=float)
    out = np.empty((t_out.size, 4))
    for a, b in zip(edges[:-1], edges[1:]):
        lo, hi = np.nextafter(a, b), np.nextafter(b, a)

        def f(t, y, lo=lo, hi=hi):
            tc = min(max(t, lo), hi)
            return rhs(t, y, params, lambda _: tau_fn(tc), lambda _: tau_d_fn(tc))

        sol = solve_ivp(f, (a, b), z, method="DOP853", rtol=rtol, atol=atol, dense_output=True)
        if not sol.success:
            raise RuntimeError(f"reference integration failed on [{a}, {b}]: {sol.message}")
        inside = (t_out >= a) & (t_out <= b)
        out[inside] = sol.sol(t_out[inside]).T
        z = sol.y[:, -1]
    return out
