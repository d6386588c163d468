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

    or, tracking a reference r(t) (spec, beyond the paper), the same law on e = xi - (r, r', r'', r'''):
    s       = c1 e1 + c2 e2 + c3 e3 + e4
    u_smc   = (r'''' - c1 e2 - c2 e3 - c3 e4 - F(xi) - beta sat(s / phi)) / b
    u       = clamp(u_smc, -u_max, u_max) if saturate else u_smc
    F(xi)   = -(M g L / I) sin(xi1) (K/J - xi2^2) - (K/I + K/J + (M g L / I) cos(xi1)) xi3   (eq 21)
    b       = K / (I J)
    xi_hat' = A xi_hat + B (F(xi_hat) + b u) + H (y - xi_hat1),  H = (a1/eps, a2/eps^2, a3/eps^3, a4/eps^4)
              driven by y = theta1 and the applied (clamped) u                       (eqs 35-38)

u is a continuous function of the state here: there is no sampling and no reconstruction of y.

Numerics. The 8 states form one ODE solved with scipy's Radau (rtol 1e-10, atol 1e-12 on z and xi_hat):
the plant state z and the observer's scaled estimation error eta = D(eps)^-1 (T(z) - xi_hat) of the
paper's eqs 46-49 (see _Model). That change of variables is exact; it only removes the rounding that
the gain alpha4 / eps^4 puts on y - xi_hat1 in the raw variables, which stalls the step-size control for
small eps (eps = 1e-3: minutes instead of a second, even at rtol 1e-6).

The right-hand side is only piecewise smooth: it has kinks where |s| = phi (sat), |u_smc| = u_max (the
clamp) and |xi_hat_i| = xi_hat_limit_i (the estimate limits). Stepping over kinks ruins the error
control of a high-order method (naive Radau at rtol 1e-10 takes many minutes per case), so the
trajectory is integrated piece by piece: on each piece the branch of every clip is fixed, which makes the
vector field smooth (analytic), and terminal events on the kink surfaces end the piece. Each event
function only fires in the direction that leaves the current branch (towards the other side of its
kink), so the event that just ended a piece cannot fire again at the restart point, whatever side of the
surface the located root lies on by rounding; the new branch is the one on the side the trajectory
crossed to. The vector field is continuous across the kinks, so a restart needs no reinitialization, and
a graze (touch and return) costs at most two extra zero-length pieces. The end point of each piece is
recomputed by an ordinary integrator step to the event time (not taken from the lower-order dense
output), so restarts keep the accuracy of the integrator. A 10 s case takes about 0.5-2 s.

sgn (boundary_layer = 0) makes the vector field discontinuous at s = 0 and the continuous loop slides
on s = 0 (a Filippov solution), which this reference does not model: it refuses such cases.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache

from sfjrm_cosim import descriptions
from sfjrm_cosim.trajectory import RestToRest

import numpy as np
from scipy.integrate import solve_ivp

PLANT_DEFAULTS = descriptions.defaults("FlexibleJointPlant", (
    "M", "L", "g", "K", "I", "J", "theta1_start", "omega1_start", "theta2_start", "omega2_start",
    "d_amplitude", "d_frequency"))
"""The plant's parameters the reference takes, at their start values in the model description: Table 1
of the paper, the paper's x(0) and no disturbance."""

CTRL_DEFAULTS = descriptions.defaults("SmcHgoController", (
    "M", "L", "g", "K", "I", "J", "c1", "c2", "c3", "reaching_gain", "disturbance_bound",
    "boundary_layer", "saturate", "u_max", "output_feedback", "eps", "alpha1", "alpha2", "alpha3", "alpha4",
    "xi_hat1_start", "xi_hat2_start", "xi_hat3_start", "xi_hat4_start", "observer_init_from_y",
    "xi_hat_limit1", "xi_hat_limit2", "xi_hat_limit3", "xi_hat_limit4"))
"""The controller's parameters the reference takes, at their start values in the model description
(Tables 1 and 2 of the paper, clamp +-10 as in Fig. 9)."""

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
    reference: RestToRest | None = None

    def plant_params(self):
        return {**PLANT_DEFAULTS, **dict(self.plant)}

    def ctrl_params(self):
        return {**CTRL_DEFAULTS, **dict(self.ctrl)}


def loop_spec(plant=None, ctrl=None, stop_time=10.0, reference: RestToRest | None = None) -> LoopSpec:
    """Validated, normalized case: unknown names raise KeyError (a typo must not pass silently).
    ``reference``: the trajectory to track (None: regulation to 0, the paper's case)."""
    plant = dict(plant or {})
    ctrl = {k: v for k, v in dict(ctrl or {}).items() if k not in CTRL_SAMPLING_ONLY}
    for given, known, what in ((plant, PLANT_DEFAULTS, "plant"), (ctrl, CTRL_DEFAULTS, "controller")):
        unknown = sorted(set(given) - set(known))
        if unknown:
            raise KeyError(f"the reference does not model {what} parameter(s) {unknown}")

    def norm(given, defaults):
        """Only what differs from the defaults, typed: equal cases get equal (cache) keys."""
        typed = ((k, bool(v) if k in BOOLEAN else float(v)) for k, v in given.items())
        return tuple(sorted((k, v) for k, v in typed if v != defaults[k]))

    return LoopSpec(norm(plant, PLANT_DEFAULTS), norm(ctrl, CTRL_DEFAULTS), float(stop_time), reference)


# --- the model ---------------------------------------------------------------------------------------

class _Model:
    """Right-hand side and kink functions of the 8-state loop for one fixed branch.

    State y = (z1..z4, eta1..eta4): the plant state and the observer's scaled estimation error
    eta = D(eps)^-1 (T(z) - xi_hat), D = diag(eps^3, eps^2, eps, 1), as in the paper's eqs 46-49 (T with
    the plant's parameters). This is only a change of variables (xi_hat = T(z) - D eta), exact for any
    parameters, but it keeps the integration well conditioned: in the raw variables xi_hat4' contains
    (a4 / eps^4)(y - xi_hat1), whose rounding (1e12 times the rounding of y - xi_hat1 at eps = 1e-3)
    stalls the error control; in eta the fast part is (1/eps) A0 eta (eq 74), of moderate size.

        eta_i' = (eta_{i+1} - alpha_i eta1) / eps                     i = 1, 2, 3
        eta4'  = d/dt T4(z) - F_nom(xi_hat) - b_nom u - alpha4 eta1 / eps

    with d/dt T4(z) from the chain rule on eqs 3-6 (the plant's own jerk rate, disturbance included).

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
        self.eps = eps = c["eps"]
        self.alpha = [c[f"alpha{i}"] for i in range(1, 5)]
        self.D = [eps**3, eps**2, eps, 1.0]
        self.lim = [c[f"xi_hat_limit{i}"] for i in range(1, 5)] if self.ofc else [0.0] * 4
        self.reference = spec.reference

    # -- formulas
    def F(self, x1, x2, x3):
        """eq 21 with the nominal parameters."""
        return -self.an * math.sin(x1) * (self.kJn - x2 * x2) - (self.kIn + self.kJn + self.an * math.cos(x1)) * x3

    def T(self, z1, z2, z3, z4):
        """eqs 12-15 with the plant's parameters."""
        return [z1, z2, -self.a * math.sin(z1) - self.kI * (z1 - z3),
                -self.a * math.cos(z1) * z2 - self.kI * (z2 - z4)]

    def xi_hat(self, y):
        xi = self.T(y[0], y[1], y[2], y[3])
        return xi, [xi[i] - self.D[i] * y[4 + i] for i in range(4)]

    def r(self, t):
        """[r, r', r'', r''', r''''] at t (zeros when regulating)."""
        return self.reference.at(t) if self.reference is not None else [0.0] * 5

    def control(self, t, y, br):
        """(s, u_smc, u, xi, xi_hat) at time t and state y (a list) in branch br."""
        xi, xh = self.xi_hat(y)
        if self.ofc:
            x = [xh[i] if br[2 + i] == 0 else br[2 + i] * self.lim[i] for i in range(4)]
        else:
            x = xi
        r = self.r(t)
        e = [x[i] - r[i] for i in range(4)]
        s = self.c1 * e[0] + self.c2 * e[1] + self.c3 * e[2] + e[3]
        sw = s / self.phi if br[0] == 0 else float(br[0])
        u_smc = (r[4] - self.c1 * e[1] - self.c2 * e[2] - self.c3 * e[3] - self.F(x[0], x[1], x[2])
                 - self.beta * sw) / self.bn
        u = u_smc if br[1] == 0 else br[1] * self.umax
        return s, u_smc, u, xi, xh

    def rhs(self, t, y, br):
        y = y.tolist()
        z1, z2, z3, z4, e1, e2, e3, e4 = y
        _, _, u, _, xh = self.control(t, y, br)
        d = self.dA * math.sin(self.dW * t)
        a, kI = self.a, self.kI
        z2d = -a * math.sin(z1) - kI * (z1 - z3)
        z4d = self.kJ * (z1 - z3) + (u + d) * self.invJ
        jerk_rate = a * math.sin(z1) * z2 * z2 - a * math.cos(z1) * z2d - kI * (z2d - z4d)  # d/dt T4(z)
        al, ie = self.alpha, 1.0 / self.eps
        return np.array([
            z2, z2d, z4, z4d,
            (e2 - al[0] * e1) * ie,
            (e3 - al[1] * e1) * ie,
            (e4 - al[2] * e1) * ie,
            jerk_rate - self.F(xh[0], xh[1], xh[2]) - self.bn * u - al[3] * e1 * ie,
        ])

    # -- branches and kinks
    def branch_at(self, t, y):
        """The branch that holds at time t and state y (ties resolved to the unclipped side)."""
        y = list(y)
        _, xh = self.xi_hat(y)
        lims = [0 if L <= 0 or abs(v) <= L else int(math.copysign(1, v)) for L, v in zip(self.lim, xh)]
        br = [0, 0, *lims]
        s = self.control(t, y, tuple(br))[0]
        br[0] = 0 if abs(s) <= self.phi else int(math.copysign(1, s))
        u_smc = self.control(t, y, tuple(br))[1]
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
            """value(t, y) has kinks at +-width; the branch mode of slot is br[slot]."""
            m = br[slot]
            if m == 0:
                add(lambda t, y: value(t, y) - width, +1.0, slot, +1)
                add(lambda t, y: value(t, y) + width, -1.0, slot, -1)
            elif m == 1:
                add(lambda t, y: value(t, y) - width, -1.0, slot, 0)
            else:
                add(lambda t, y: value(t, y) + width, +1.0, slot, 0)

        kinks(lambda t, y: self.control(t, y.tolist(), br)[0], self.phi, 0)
        if self.saturate:
            kinks(lambda t, y: self.control(t, y.tolist(), br)[1], self.umax, 1)
        for i in range(4):
            if self.lim[i] > 0:
                kinks(lambda t, y, i=i: self.xi_hat(y.tolist())[1][i], self.lim[i], 2 + i)
        return out

    def initial_state(self):
        p, c = self.p, self.c
        z0 = [p["theta1_start"], p["omega1_start"], p["theta2_start"], p["omega2_start"]]
        xh0 = [c[f"xi_hat{i}_start"] for i in range(1, 5)]
        if c["observer_init_from_y"]:
            xh0[0] = z0[0]
        xi0 = self.T(*z0)
        return np.array(z0 + [(xi0[i] - xh0[i]) / self.D[i] for i in range(4)], dtype=float)

    def atol(self, atol):
        """Absolute tolerances: atol on z and on xi_hat (so atol / D_i on eta_i)."""
        return np.array([atol] * 4 + [atol / d for d in self.D])


# --- the solution ------------------------------------------------------------------------------------

@dataclass
class Solution:
    """The continuous closed loop on [0, stop_time]: evaluate at any times with sol(t) or sol.theta1(t)."""

    spec: LoopSpec
    pieces: list = field(default_factory=list)  # (t_start, t_end, branch, OdeSolution)
    events: int = 0
    nfev: int = 0
    njev: int = 0
    seconds: float = 0.0
    rtol: float = 0.0
    atol: float = 0.0

    def _states(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        starts = np.array([p[0] for p in self.pieces])
        k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.pieces) - 1)
        y = np.empty((t.size, 8))
        for j in np.unique(k):
            sel = k == j
            t0, t1, _, dense = self.pieces[j]
            y[sel] = dense(np.clip(t[sel], t0, t1)).T
        return t, k, y

    def theta1(self, t):
        """Link angle at the times t (fast path)."""
        return self._states(t)[2][:, 0]

    def __call__(self, t) -> np.ndarray:
        """Record array with COLUMNS at the times t (within [0, stop_time])."""
        t, k, y = self._states(t)
        model = _Model(self.spec)
        rows = np.empty((t.size, len(COLUMNS)))
        for i in range(t.size):
            yi = y[i].tolist()
            s, u_smc, u, xi, xh = model.control(t[i], yi, self.pieces[k[i]][2])
            rows[i] = [t[i], *yi[:4], *xh, *xi, model.dA * math.sin(model.dW * t[i]), u, u_smc, s]
        return np.rec.fromarrays(rows.T, names=COLUMNS)

    def summary(self):
        return (f"{len(self.pieces)} smooth pieces, {self.nfev} rhs calls, {self.njev} Jacobians, "
                f"{self.seconds:.2f} s (Radau, rtol {self.rtol:g}, atol {self.atol:g})")


def solve(spec: LoopSpec, rtol=1e-10, atol=1e-12, max_pieces=20000) -> Solution:
    """Integrate the loop of spec over [0, spec.stop_time] piecewise smooth (see the module docstring).

    atol applies to z and to xi_hat (scaled to the eta variables)."""
    start = time.perf_counter()
    model = _Model(spec)
    atol_v = model.atol(atol)
    y = model.initial_state()
    t, t_end = 0.0, spec.stop_time
    # The reference's fifth derivative jumps at the ends of its move: pieces end there too.
    breaks = sorted(b for b in (spec.reference.breakpoints if spec.reference else ()) if 0.0 < b < t_end)
    br = model.branch_at(t, y)
    sol = Solution(spec, rtol=rtol, atol=atol)
    while t < t_end:
        if len(sol.pieces) >= max_pieces:
            raise RuntimeError(f"more than {max_pieces} smooth pieces by t = {t}: chattering across a kink?")
        evs = model.events(br)
        fun = lambda tt, yy, br=br: model.rhs(tt, yy, br)
        piece_end = next((b for b in breaks if b > t), t_end)
        r = solve_ivp(fun, (t, piece_end), y, method="Radau", rtol=rtol, atol=atol_v, dense_output=True,
                      events=[e for e, _ in evs])
        if r.status < 0:
            raise RuntimeError(f"reference integration failed at t = {t} in branch {br}: {r.message}")
        sol.nfev += r.nfev
        sol.njev += r.njev
        if r.status == 1:  # a kink: which one, and where exactly
            t_ev, i_ev = min((te[0], i) for i, te in enumerate(r.t_events) if len(te))
            # The end point by a step of the integrator, not from the (lower order) dense output.
            if r.t.size >= 3 and r.t[-2] < t_ev:
                rr = solve_ivp(fun, (r.t[-2], t_ev), r.y[:, -2], method="Radau", rtol=rtol, atol=atol_v)
                sol.nfev += rr.nfev
                y_ev = rr.y[:, -1]
            else:
                y_ev = r.y[:, -1]
            sol.pieces.append((t, t_ev, br, r.sol))
            sol.events += 1
            t, y, br = t_ev, y_ev, evs[i_ev][1]
        else:
            sol.pieces.append((t, piece_end, br, r.sol))
            t, y = piece_end, r.y[:, -1]
    sol.seconds = time.perf_counter() - start
    return sol


SOLVED: list = []
"""(spec, Solution) of every case cached() computed, in order (for timing reports)."""


@lru_cache(maxsize=None)
def cached(spec: LoopSpec, rtol=1e-10, atol=1e-12) -> Solution:
    """solve(), computed once per case and tolerances in a session."""
    sol = solve(spec, rtol=rtol, atol=atol)
    SOLVED.append((spec, sol))
    return sol
