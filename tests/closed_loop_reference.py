"""Independent monolithic reference of the closed loop plant + SMC + high-gain observer, continuous in time.

Written from the paper (Ullah et al. 2021) and the interface spec, not from the FMUs' code.

Plant, eqs 3-6, state z = (theta1, omega1, theta2, omega2), with the plant's (true) parameters and the
disturbance torque d(t) = d_amplitude sin(d_frequency t) at the motor shaft:

    theta1' = omega1
    omega1' = -(M g L / I) sin(theta1) - (K / I) (theta1 - theta2)
    theta2' = omega2
    omega2' = (K / J) (theta1 - theta2) + (u + d) / J

Controller, with its own NOMINAL parameters (they may differ from the plant's):

    xi      = T(z) with the plant's parameters (eqs 12-15)      state feedback
            = xi_hat, each estimate clipped to +-xi_hat_limit_i when that limit is > 0    output feedback
    s       = c1 xi1 + c2 xi2 + c3 xi3 + xi4                                             (eq 25)
    u_smc   = (-c1 xi2 - c2 xi3 - c3 xi4 - F(xi) - beta sat(s / phi)) / b,  beta = L + k  (eq 28)
    u       = clamp(u_smc, -u_max, u_max) if saturate else u_smc
    F(xi)   = -(M g L / I) sin(xi1) (K/J - xi2^2) - (K/I + K/J + (M g L / I) cos(xi1)) xi3   (eq 21)
    b       = K / (I J)
    xi_hat' = A xi_hat + B (F(xi_hat) + b u) + H (y - xi_hat1),  H = (a1/eps, a2/eps^2, a3/eps^3, a4/eps^4)
              driven by y = theta1 and the applied (clamped) u                       (eqs 35-38)

u is a continuous function of the state here: there is no sampling and no reconstruction of y.

Numerics. The 8 states (plant and observer) form one ODE solved with scipy's Radau (rtol 1e-10). The
right-hand side is only piecewise smooth: it has kinks where |s| = phi (sat), |u_smc| = u_max (the
clamp) and |xi_hat_i| = xi_hat_limit_i (the estimate limits). Stepping over a kink ruins the error
control of a high-order method (naive Radau at rtol 1e-10 takes many minutes), so the trajectory is
integrated piece by piece: on each piece the branch of every clip is fixed, which makes the vector field
smooth (analytic), and terminal events on the kink surfaces end the piece. Each event function only
fires in the direction that leaves the current branch (towards the other side of its kink), so the
event that just ended a piece cannot fire again at the restart point; the new branch is the one on the
side the trajectory crossed to, and the vector field is continuous across the kink, so the restart
needs no reinitialization. The end point of each piece is recomputed by an ordinary step to the event
time (not taken from the dense output), so restarts keep the accuracy of the integrator.

sgn (boundary_layer = 0) makes the vector field discontinuous at s = 0 and the continuous loop slides
on s = 0 (a Filippov solution), which this reference does not model: it refuses such cases.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.integrate import solve_ivp

PLANT_DEFAULTS = {
    "M": 1.0, "L": 1.0, "g": 9.8, "K": 0.3, "I": 0.5, "J": 0.008,
    "theta1_start": 0.1, "omega1_start": 0.0, "theta2_start": 0.0, "omega2_start": 0.0,
    "d_amplitude": 0.0, "d_frequency": 2.0,
}
"""Table 1 of the paper, the paper's x(0) and no disturbance (spec defaults)."""

CTRL_DEFAULTS = {
    "M": 1.0, "L": 1.0, "g": 9.8, "K": 0.3, "I": 0.5, "J": 0.008,
    "c1": 6.0, "c2": 11.0, "c3": 6.0, "reaching_gain": 10.0, "disturbance_bound": 5.0,
    "boundary_layer": 0.05, "saturate": True, "u_max": 10.0, "output_feedback": True, "eps": 0.01,
    "alpha1": 4.0, "alpha2": 6.0, "alpha3": 4.0, "alpha4": 1.0,
    "xi_hat1_start": 0.0, "xi_hat2_start": 0.0, "xi_hat3_start": 0.0, "xi_hat4_start": 0.0,
    "observer_init_from_y": False,
    "xi_hat_limit1": 0.0, "xi_hat_limit2": 0.0, "xi_hat_limit3": 0.0, "xi_hat_limit4": 0.0,
}
"""Controller defaults of the spec (Tables 1 and 2 of the paper, clamp +-10 as in Fig. 9)."""

CTRL_SAMPLING_ONLY = {"y_extrapolation_order"}
"""Controller parameters that only concern how a sampled controller sees y inside a step: the
continuous-time loop has no steps, so they do not change the reference."""

STATE = ["theta1", "omega1", "theta2", "omega2", "xi_hat1", "xi_hat2", "xi_hat3", "xi_hat4"]
COLUMNS = ["time", *STATE, "xi1", "xi2", "xi3", "xi4", "d", "u", "u_smc", "s"]
BOOLEAN = {"saturate", "output_feedback", "observer_init_from_y"}


@dataclass(frozen=True)
class LoopSpec:
    """A closed-loop case, hashable (for caching): parameter overrides as sorted tuples."""

    plant: tuple = ()
    ctrl: tuple = ()
    stop_time: float = 10.0

    def plant_params(self):
        return {**PLANT_DEFAULTS, **dict(self.plant)}

    def ctrl_params(self):
        return {**CTRL_DEFAULTS, **dict(self.ctrl)}


def loop_spec(plant=None, ctrl=None, stop_time=10.0) -> LoopSpec:
    """Validated, normalized case: unknown names raise KeyError (a typo must not pass silently)."""
    plant = dict(plant or {})
    ctrl = {k: v for k, v in dict(ctrl or {}).items() if k not in CTRL_SAMPLING_ONLY}
    for given, known, what in ((plant, PLANT_DEFAULTS, "plant"), (ctrl, CTRL_DEFAULTS, "controller")):
        unknown = sorted(set(given) - set(known))
        if unknown:
            raise KeyError(f"the reference does not model {what} parameter(s) {unknown}")
    norm = lambda d: tuple(sorted((k, bool(v) if k in BOOLEAN else float(v)) for k, v in d.items()))
    return LoopSpec(norm(plant), norm(ctrl), float(stop_time))


# --- the model ---------------------------------------------------------------------------------------

class _Model:
    """Right-hand side, Jacobian and kink functions of the 8-state loop for one fixed branch.

    The branch is a tuple (ms, mu, m1, m2, m3, m4) of -1/0/+1: ms selects sat(s/phi) = s/phi (0) or
    +-1; mu selects u = u_smc (0) or +-u_max; m_i selects xi_i = xi_hat_i (0) or +-xi_hat_limit_i
    (output feedback only).
    """

    def __init__(self, spec: LoopSpec):
        p, c = spec.plant_params(), spec.ctrl_params()
        self.p, self.c = p, c
        # plant (true parameters)
        self.a = p["M"] * p["g"] * p["L"] / p["I"]
        self.kI = p["K"] / p["I"]
        self.kJ = p["K"] / p["J"]
        self.invJ = 1.0 / p["J"]
        self.dA, self.dW = p["d_amplitude"], p["d_frequency"]
        # controller (nominal parameters)
        self.an = c["M"] * c["g"] * c["L"] / c["I"]
        self.kIn = c["K"] / c["I"]
        self.kJn = c["K"] / c["J"]
        self.bn = c["K"] / (c["I"] * c["J"])
        self.c1, self.c2, self.c3 = c["c1"], c["c2"], c["c3"]
        self.beta = c["disturbance_bound"] + c["reaching_gain"]
        self.phi = c["boundary_layer"]
        if self.phi <= 0.0:
            raise ValueError("boundary_layer = 0 (sgn) is not modelled by the reference: the continuous "
                             "loop slides on s = 0 (Filippov), which piecewise-smooth integration cannot follow")
        self.saturate = bool(c["saturate"])
        self.umax = c["u_max"]
        self.ofc = bool(c["output_feedback"])
        eps = c["eps"]
        self.h = [c["alpha1"] / eps, c["alpha2"] / eps**2, c["alpha3"] / eps**3, c["alpha4"] / eps**4]
        self.lim = [c[f"xi_hat_limit{i}"] for i in range(1, 5)] if self.ofc else [0.0] * 4

    # -- pieces of the formulas
    def F(self, x1, x2, x3):
        """eq 21 with the nominal parameters."""
        return -self.an * math.sin(x1) * (self.kJn - x2 * x2) - (self.kIn + self.kJn + self.an * math.cos(x1)) * x3

    def dF(self, x1, x2, x3):
        an = self.an
        return (-an * math.cos(x1) * (self.kJn - x2 * x2) + an * math.sin(x1) * x3,
                2.0 * an * math.sin(x1) * x2,
                -(self.kIn + self.kJn + an * math.cos(x1)))

    def T(self, z1, z2, z3, z4):
        """eqs 12-15 with the plant's parameters."""
        return (z1, z2, -self.a * math.sin(z1) - self.kI * (z1 - z3),
                -self.a * math.cos(z1) * z2 - self.kI * (z2 - z4))

    def xi_used(self, y, br):
        """(xi used by the SMC, d xi / d state as 4 rows of 8) in branch br."""
        if not self.ofc:
            z1, z2, z3, z4 = y[0], y[1], y[2], y[3]
            a, kI = self.a, self.kI
            x = self.T(z1, z2, z3, z4)
            dx = ((1, 0, 0, 0, 0, 0, 0, 0), (0, 1, 0, 0, 0, 0, 0, 0),
                  (-a * math.cos(z1) - kI, 0, kI, 0, 0, 0, 0, 0),
                  (a * math.sin(z1) * z2, -a * math.cos(z1) - kI, 0, kI, 0, 0, 0, 0))
            return x, dx
        x, dx = [], []
        for i in range(4):
            m = br[2 + i]
            x.append(y[4 + i] if m == 0 else m * self.lim[i])
            row = [0.0] * 8
            row[4 + i] = 1.0 if m == 0 else 0.0
            dx.append(row)
        return x, dx

    def control(self, y, br):
        """s, sat value, u_smc, u in branch br."""
        x, _ = self.xi_used(y, br)
        s = self.c1 * x[0] + self.c2 * x[1] + self.c3 * x[2] + x[3]
        sw = s / self.phi if br[0] == 0 else float(br[0])
        u_smc = (-self.c1 * x[1] - self.c2 * x[2] - self.c3 * x[3] - self.F(x[0], x[1], x[2]) - self.beta * sw) / self.bn
        u = u_smc if br[1] == 0 else br[1] * self.umax
        return s, sw, u_smc, u

    def rhs(self, t, y, br):
        y = y.tolist()
        z1, z2, z3, z4, h1, h2, h3, h4 = y
        _, _, _, u = self.control(y, br)
        d = self.dA * math.sin(self.dW * t)
        e = z1 - h1
        g = self.h
        return np.array([
            z2,
            -self.a * math.sin(z1) - self.kI * (z1 - z3),
            z4,
            self.kJ * (z1 - z3) + (u + d) * self.invJ,
            h2 + g[0] * e,
            h3 + g[1] * e,
            h4 + g[2] * e,
            self.F(h1, h2, h3) + self.bn * u + g[3] * e,
        ])

    def jac(self, t, y, br):
        y = y.tolist()
        z1, h1, h2, h3 = y[0], y[4], y[5], y[6]
        x, dx = self.xi_used(y, br)
        du = np.zeros(8)
        if br[1] == 0:
            k = self.beta / self.phi if br[0] == 0 else 0.0
            f1, f2, f3 = self.dF(x[0], x[1], x[2])
            dudx = (-f1 - k * self.c1, -self.c1 - f2 - k * self.c2, -self.c2 - f3 - k * self.c3, -self.c3 - k)
            du = np.asarray(dudx) @ np.asarray(dx, dtype=float) / self.bn
        J = np.zeros((8, 8))
        J[0, 1] = 1.0
        J[1, 0] = -self.a * math.cos(z1) - self.kI
        J[1, 2] = self.kI
        J[2, 3] = 1.0
        J[3, 0] = self.kJ
        J[3, 2] = -self.kJ
        J[3] += du * self.invJ
        g = self.h
        for i in range(4):
            J[4 + i, 0] += g[i]
            J[4 + i, 4] -= g[i]
            if i < 3:
                J[4 + i, 5 + i] += 1.0
        J[7, 4:7] += self.dF(h1, h2, h3)
        J[7] += self.bn * du
        return J

    # -- branches and kinks
    def branch_at(self, y):
        """The branch that holds at state y (ties resolved to the unclipped side)."""
        y = list(y)
        lims = []
        for i in range(4):
            L, v = self.lim[i], y[4 + i]
            lims.append(0 if L <= 0 or abs(v) <= L else int(math.copysign(1, v)))
        br = [0, 0, *lims]
        s, _, _, _ = self.control(y, tuple(br))
        br[0] = 0 if abs(s) <= self.phi else int(math.copysign(1, s))
        _, _, u_smc, _ = self.control(y, tuple(br))
        br[1] = 0 if (not self.saturate or abs(u_smc) <= self.umax) else int(math.copysign(1, u_smc))
        return tuple(br)

    def events(self, br):
        """Terminal events that leave branch br, each with the branch it leads to."""
        out = []

        def add(fun, direction, slot, new_mode):
            fun.terminal, fun.direction = True, direction
            nb = list(br)
            nb[slot] = new_mode
            out.append((fun, tuple(nb)))

        def kinks(value, width, slot):
            """value(y) has kinks at +-width; the branch mode of slot is br[slot]."""
            m = br[slot]
            if m == 0:
                add(lambda t, y: value(y) - width, +1.0, slot, +1)
                add(lambda t, y: value(y) + width, -1.0, slot, -1)
            elif m == 1:
                add(lambda t, y: value(y) - width, -1.0, slot, 0)
            else:
                add(lambda t, y: value(y) + width, +1.0, slot, 0)

        kinks(lambda y: self.control(y.tolist(), br)[0], self.phi, 0)
        if self.saturate:
            kinks(lambda y: self.control(y.tolist(), br)[2], self.umax, 1)
        for i in range(4):
            if self.lim[i] > 0:
                kinks(lambda y, i=i: y[4 + i], self.lim[i], 2 + i)
        return out

    def initial_state(self):
        p, c = self.p, self.c
        z0 = [p["theta1_start"], p["omega1_start"], p["theta2_start"], p["omega2_start"]]
        xh0 = [c[f"xi_hat{i}_start"] for i in range(1, 5)]
        if c["observer_init_from_y"]:
            xh0[0] = z0[0]
        return np.array(z0 + xh0, dtype=float)


# --- the solution ------------------------------------------------------------------------------------

@dataclass
class Solution:
    """The continuous closed loop on [0, stop_time]: evaluate at any times with sol(t)."""

    spec: LoopSpec
    pieces: list = field(default_factory=list)  # (t_start, t_end, branch, OdeSolution)
    events: int = 0
    nfev: int = 0
    njev: int = 0
    seconds: float = 0.0
    rtol: float = 0.0

    def __call__(self, t) -> np.ndarray:
        """Record array with COLUMNS at the times t (within [0, stop_time])."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        model = _Model(self.spec)
        starts = np.array([p[0] for p in self.pieces])
        k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.pieces) - 1)
        y = np.empty((t.size, 8))
        branches = [None] * t.size
        for j in np.unique(k):
            sel = k == j
            y[sel] = self.pieces[j][3](np.clip(t[sel], self.pieces[j][0], self.pieces[j][1])).T
            for i in np.flatnonzero(sel):
                branches[i] = self.pieces[j][2]
        extra = np.empty((t.size, 8))
        for i in range(t.size):
            yi = y[i].tolist()
            s, _, u_smc, u = model.control(yi, branches[i])
            extra[i, :4] = model.T(*yi[:4])
            extra[i, 4] = model.dA * math.sin(model.dW * t[i])
            extra[i, 5:] = (u, u_smc, s)
        return np.rec.fromarrays(np.column_stack([t, y, extra]).T, names=COLUMNS)

    def summary(self):
        return (f"{len(self.pieces)} pieces, {self.events} events, {self.nfev} rhs calls, {self.njev} Jacobians, "
                f"{self.seconds:.2f} s (Radau, rtol {self.rtol:g})")


def solve(spec: LoopSpec, rtol=1e-10, atol=1e-12, max_pieces=20000) -> Solution:
    """Integrate the loop of spec over [0, spec.stop_time] piecewise smooth (see the module docstring)."""
    start = time.perf_counter()
    model = _Model(spec)
    y = model.initial_state()
    t, t_end = 0.0, spec.stop_time
    br = model.branch_at(y)
    sol = Solution(spec, rtol=rtol)
    while t < t_end:
        if len(sol.pieces) >= max_pieces:
            raise RuntimeError(f"more than {max_pieces} smooth pieces by t = {t}: chattering across a kink?")
        evs = model.events(br)
        fun = lambda tt, yy, br=br: model.rhs(tt, yy, br)
        jac = lambda tt, yy, br=br: model.jac(tt, yy, br)
        r = solve_ivp(fun, (t, t_end), y, method="Radau", rtol=rtol, atol=atol, jac=jac,
                      dense_output=True, events=[e for e, _ in evs])
        if r.status < 0:
            raise RuntimeError(f"reference integration failed at t = {t} in branch {br}: {r.message}")
        sol.nfev += r.nfev
        sol.njev += r.njev
        if r.status == 1:  # a kink: which one, and where exactly
            hit = [(te[0], i) for i, te in enumerate(r.t_events) if len(te)]
            t_ev, i_ev = min(hit)
            # Recompute the end point by a step of the integrator rather than from the dense output.
            if r.t.size >= 2 and r.t[-2] < t_ev:
                rr = solve_ivp(fun, (r.t[-2], t_ev), r.y[:, -2], method="Radau", rtol=rtol, atol=atol, jac=jac)
                sol.nfev += rr.nfev
                y_ev = rr.y[:, -1]
            else:
                y_ev = r.y[:, -1]
            sol.pieces.append((t, t_ev, br, r.sol))
            sol.events += 1
            t, y, br = t_ev, y_ev, evs[i_ev][1]
        else:
            sol.pieces.append((t, t_end, br, r.sol))
            t = t_end
    sol.seconds = time.perf_counter() - start
    return sol


@lru_cache(maxsize=None)
def cached(spec: LoopSpec, rtol=1e-10, atol=1e-12) -> Solution:
    """solve(), computed once per case and tolerances in a session."""
    return solve(spec, rtol=rtol, atol=atol)
