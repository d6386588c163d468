"""The Model Exchange master: FlexibleJointPlant and SmcHgoController as Model Exchange FMUs, their
8 continuous states integrated as one ODE by a stiff solver of scipy (LSODA by default, which
switches to BDF where the problem is stiff; Radau or BDF on request), with event location at the
controller's event indicators. This is the paper's continuous-time loop: u is a continuous function
of the states (no hold) and the observer sees y = theta1 itself (no reconstruction).

Right-hand side at (t, x), x = (plant theta1, omega1, theta2, omega2, controller xi_hat1..xi_hat4):
fmi2SetTime and fmi2SetContinuousStates on both; the plant's theta1 (and, in state feedback, xi1..xi4)
to the controller's y (and xi1..xi4); the controller's u to the plant's tau; fmi2GetDerivatives of
both. The plant has no direct feedthrough and the controller's u does not depend on y, so there is
no algebraic loop.

Events. The controller's right-hand side has kinks where |s| = boundary_layer, |u_smc| = u_max and
|xi_hat_i| = xi_hat_limit_i, each marked by an event indicator that changes sign there. A high-order
method that steps over a kink loses its error control, so each kink ends a piece of the integration
(a terminal event of solve_ivp), the end point is recomputed by an integrator step to the event
time (not taken from the lower-order dense output), the FMUs pass through event mode, and the
integration restarts there. An indicator that crossed in one direction can next cross only in the
other, so each indicator, once it has crossed, watches only that direction: the root just located
cannot fire again at the restart point, whichever side of it rounding put the state on.

sgn (boundary_layer = 0) makes the vector field discontinuous at s = 0: the continuous loop slides
on s = 0 (a Filippov solution), which an event-locating solver can only follow by an event at every
crossing (chattering at the solver's resolution). The master stops with an error after
``max_events`` events; use boundary_layer > 0.
"""

from __future__ import annotations

import shutil
import tempfile
import time as clock
from ctypes import POINTER, c_double, c_uint, cast
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model
from scipy.integrate import solve_ivp

from sfjrm_cosim import DIST
from sfjrm_cosim.master import CONTROLLER_OUTPUTS, COLUMNS, PLANT_OUTPUTS, REFERENCE_INPUTS, XI
from sfjrm_cosim.trajectory import RestToRest

DOUBLE_P = POINTER(c_double)


@dataclass
class MECase:
    """One continuous-time closed loop through the Model Exchange FMUs.

    ``plant`` and ``ctrl`` are start values by name; ``output_feedback`` False connects xi1..xi4.
    ``reference``: a trajectory to track, set on the controller at every evaluation (its fifth
    derivative jumps at the ends of the move, so the integration restarts there); None regulates.
    ``rtol`` and ``atol`` are the solver's; the solver works on each state divided by its nominal
    (fmi2GetNominalsOfContinuousStates: 1 for the plant, eps^-(i-1) for xi_hat_i), to which atol
    applies.

    Why LSODA. The observer's states carry its estimation error only as a difference: y - xi_hat1,
    multiplied by alpha4 / eps^4 = 1e12 at eps = 0.001, so the rounding of xi_hat1 (about 5e-17 at
    |y| ~ 0.3 rad) is a noise of about 5e-5 rad/s4 on xi_hat4'. It is physically nothing, but Radau's
    Newton iteration cannot converge below it: once the observer has converged, Radau at rtol 1e-9
    crawled at steps of about 1e-5 s (the remedies case at eps = 0.001 had not passed t = 0.86 s
    after a minute), BDF took 16 s for the 10 s, LSODA 0.6 s with theta1 within 2.3e-9 rad of the
    reference.
    """

    stop_time: float = 10.0
    output_feedback: bool = True
    plant: dict[str, float] = field(default_factory=dict)
    ctrl: dict[str, float | bool | int] = field(default_factory=dict)
    method: str = "LSODA"
    rtol: float = 1e-9
    atol: float = 1e-11
    output_interval: float = 1e-3
    output_times: tuple[float, ...] | np.ndarray | None = None  # increasing, from 0 to stop_time; replaces output_interval
    max_events: int = 20000
    max_rhs: int = 0  # > 0: stop with BudgetExceeded after that many right-hand sides
    reference: RestToRest | None = None
    plant_fmu: Path = DIST / "FlexibleJointPlant.fmu"
    controller_fmu: Path = DIST / "SmcHgoController.fmu"


class BudgetExceeded(RuntimeError):
    """More right-hand sides than MECase.max_rhs; ``t``: how far the integration got."""

    def __init__(self, rhs: int, t: float):
        super().__init__(f"more than {rhs} right-hand sides by t = {t:.4g} s")
        self.rhs, self.t = rhs, t


@dataclass
class Stats:
    """What the integration cost: accepted solver steps, right-hand-side evaluations (each one
    evaluation of both FMUs, the solver's finite-difference Jacobians included), events and
    wall time."""

    steps: int = 0
    rhs: int = 0
    events: int = 0
    seconds: float = 0.0

    def line(self):
        events = f"{self.events} event" + ("" if self.events == 1 else "s")
        return f"{self.steps} solver steps, {self.rhs} right-hand sides, {events}, {self.seconds:.2f} s"


class MEUnit:
    """One FMU extracted and instantiated for Model Exchange, with raw ctypes access for speed."""

    def __init__(self, fmu: Path, name: str, logger=None):
        self.md = read_model_description(str(fmu))
        if self.md.modelExchange is None:
            raise ValueError(f"{fmu} has no <ModelExchange>")
        self.dir = extract(str(fmu), tempfile.mkdtemp(prefix=f"{name}_me_"))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Model(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.modelExchange.modelIdentifier, instanceName=name)
        self.fmu.instantiate(**({"callbacks": logger} if logger else {}))
        self.nx = self.md.numberOfContinuousStates
        self.nz = self.md.numberOfEventIndicators
        self.x = (c_double * self.nx)()
        self.dx = (c_double * self.nx)()
        self.z = (c_double * max(self.nz, 1))()

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def vr_array(self, names):
        return (c_uint * len(names))(*self.vr(names))

    def set(self, values: dict):
        for name, value in values.items():
            var = self.vars[name]
            if var.type == "Boolean":
                self.fmu.setBoolean([var.valueReference], [bool(value)])
            elif var.type == "Integer":
                self.fmu.setInteger([var.valueReference], [int(value)])
            else:
                self.fmu.setReal([var.valueReference], [float(value)])

    def nominals(self):
        x = (c_double * self.nx)()
        self.fmu.getNominalsOfContinuousStates(x, self.nx)
        return np.array(x)

    def states(self):
        x = (c_double * self.nx)()
        self.fmu.getContinuousStates(x, self.nx)
        return np.array(x)

    def close(self):
        try:
            self.fmu.terminate()
        except Exception:  # noqa: BLE001 - terminate is refused after an error; free anyway
            pass
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


class Loop:
    """The two instances connected, evaluated at (t, x) with as few ctypes calls as it takes."""

    def __init__(self, plant: MEUnit, ctrl: MEUnit, output_feedback: bool, reference: RestToRest | None = None):
        self.plant, self.ctrl, self.ofc = plant, ctrl, output_feedback
        self.reference = reference
        self.ref_vr = ctrl.vr_array(REFERENCE_INPUTS)
        self.ref_values = (c_double * len(REFERENCE_INPUTS))()
        self.np = plant.nx
        self.n = plant.nx + ctrl.nx
        self.feed = plant.vr_array(["theta1"] + ([] if output_feedback else XI))
        self.feed_in = ctrl.vr_array(["y"] + ([] if output_feedback else XI))
        self.feed_values = (c_double * len(self.feed))()
        self.u_vr = ctrl.vr_array(["u"])
        self.tau_vr = plant.vr_array(["tau"])
        self.u = (c_double * 1)()
        self.p_out = plant.vr_array(PLANT_OUTPUTS)
        self.c_out = ctrl.vr_array(CONTROLLER_OUTPUTS)
        self.p_values = (c_double * len(PLANT_OUTPUTS))()
        self.c_values = (c_double * len(CONTROLLER_OUTPUTS))()
        self.evaluations = 0
        self._at = None  # (t, x bytes) of the last exchange
        self._z_at = None

    def _check(self, status, what):
        if status > 1:  # fmi2Discard or worse (the FMU logged why)
            raise RuntimeError(f"{what} returned status {status}")

    def exchange(self, t: float, x: np.ndarray):
        """Set time and states of both, and connect the outputs to the inputs at (t, x)."""
        key = (t, x.tobytes())
        if key == self._at:
            return
        p, c = self.plant.fmu, self.ctrl.fmu
        x = np.ascontiguousarray(x, dtype=float)
        ptr = x.ctypes.data_as(DOUBLE_P)
        self._check(p.fmi2SetTime(p.component, t), "plant fmi2SetTime")
        self._check(c.fmi2SetTime(c.component, t), "controller fmi2SetTime")
        self._check(p.fmi2SetContinuousStates(p.component, ptr, self.np), "plant fmi2SetContinuousStates")
        ctrl_ptr = cast(x.ctypes.data + 8 * self.np, DOUBLE_P)
        self._check(c.fmi2SetContinuousStates(c.component, ctrl_ptr, self.n - self.np),
                    "controller fmi2SetContinuousStates")
        n = len(self.feed)
        self._check(p.fmi2GetReal(p.component, self.feed, n, self.feed_values), "plant fmi2GetReal")
        self._check(c.fmi2SetReal(c.component, self.feed_in, n, self.feed_values), "controller fmi2SetReal")
        if self.reference is not None:
            self.ref_values[:] = self.reference.at(t)
            self._check(c.fmi2SetReal(c.component, self.ref_vr, len(self.ref_vr), self.ref_values),
                        "controller fmi2SetReal(reference)")
        self._check(c.fmi2GetReal(c.component, self.u_vr, 1, self.u), "controller fmi2GetReal(u)")
        self._check(p.fmi2SetReal(p.component, self.tau_vr, 1, self.u), "plant fmi2SetReal(tau)")
        self._at = key

    def rhs(self, t, x):
        self.exchange(t, x)
        self.evaluations += 1
        p, c = self.plant, self.ctrl
        self._check(p.fmu.fmi2GetDerivatives(p.fmu.component, p.dx, p.nx), "plant fmi2GetDerivatives")
        self._check(c.fmu.fmi2GetDerivatives(c.fmu.component, c.dx, c.nx), "controller fmi2GetDerivatives")
        return np.concatenate([np.frombuffer(p.dx), np.frombuffer(c.dx)])

    def indicators(self, t, x):
        key = (t, x.tobytes())
        if key != self._z_at:
            self.exchange(t, x)
            c = self.ctrl
            self._check(c.fmu.fmi2GetEventIndicators(c.fmu.component, c.z, c.nz), "fmi2GetEventIndicators")
            self._z = np.frombuffer(c.z).copy()
            self._z_at = key
        return self._z

    def outputs(self, t, x):
        """One row of COLUMNS at (t, x)."""
        self.exchange(t, x)
        p, c = self.plant.fmu, self.ctrl.fmu
        self._check(p.fmi2GetReal(p.component, self.p_out, len(self.p_out), self.p_values), "plant fmi2GetReal")
        self._check(c.fmi2GetReal(c.component, self.c_out, len(self.c_out), self.c_values), "controller fmi2GetReal")
        r = self.reference.at(t)[0] if self.reference is not None else 0.0
        return [t, *self.p_values, *self.c_values, r, self.p_values[0]]

    def event(self, t, x):
        """The FMUs through event mode at (t, x), back to continuous-time mode."""
        self.exchange(t, x)
        for unit in (self.plant, self.ctrl):
            unit.fmu.enterEventMode()
            while unit.fmu.newDiscreteStates()[0]:
                pass
            unit.fmu.enterContinuousTimeMode()


def initialize(case: MECase, plant: MEUnit, ctrl: MEUnit):
    """Both instances set up and initialized, in continuous-time mode; the controller leaves
    initialization after it has read y (and xi) from the initialized plant, as in co-simulation."""
    ctrl_values = {"output_feedback": case.output_feedback, **case.ctrl}
    for unit, values in ((plant, case.plant), (ctrl, ctrl_values)):
        unit.fmu.setupExperiment(startTime=0.0, stopTime=case.stop_time)
        unit.set(values)
        unit.fmu.enterInitializationMode()
    plant.fmu.exitInitializationMode()
    names = ["theta1"] + ([] if case.output_feedback else XI)
    values = plant.fmu.getReal(plant.vr(names))
    ctrl.fmu.setReal(ctrl.vr(["y"] + names[1:]), values)
    if case.reference is not None:
        ctrl.fmu.setReal(ctrl.vr(REFERENCE_INPUTS), case.reference.at(0.0))
    ctrl.fmu.exitInitializationMode()
    for unit in (plant, ctrl):
        while unit.fmu.newDiscreteStates()[0]:
            pass
        unit.fmu.enterContinuousTimeMode()


def simulate(case: MECase, logger=None) -> tuple[np.ndarray, Stats]:
    """The loop over [0, stop_time]: a record array with COLUMNS every output_interval (and at
    stop_time), and what it cost."""
    plant = MEUnit(case.plant_fmu, "plant", logger)
    ctrl = MEUnit(case.controller_fmu, "controller", logger)
    try:
        initialize(case, plant, ctrl)
        return integrate(case, Loop(plant, ctrl, case.output_feedback, case.reference))
    finally:
        plant.close()
        ctrl.close()


def integrate(case: MECase, loop: Loop) -> tuple[np.ndarray, Stats]:
    start = clock.perf_counter()
    stats = Stats()
    x = np.concatenate([loop.plant.states(), loop.ctrl.states()])
    if case.output_times is not None:
        t_out = np.array(case.output_times, dtype=float)
        if t_out.size < 2 or t_out[0] != 0.0 or np.any(np.diff(t_out) <= 0):
            raise ValueError("output_times: increasing from 0")
        t_out[-1] = case.stop_time
    else:
        n_out = int(round(case.stop_time / case.output_interval))
        t_out = np.arange(n_out + 1) * case.output_interval
        t_out[-1] = case.stop_time
    rows = np.empty((t_out.size, len(COLUMNS)))
    written = 0
    crossed = np.zeros(loop.ctrl.nz)  # the direction each indicator last crossed in (0: never)

    def event_function(i):
        def g(t, w):
            return loop.indicators(t, w * nominal)[i]
        g.terminal = True
        return g

    # The solver works on x / nominal: the observer's states span eps^-3 in scale, and an LU
    # factorization of the Newton matrix in the raw variables loses that many digits.
    nominal = np.concatenate([loop.plant.nominals(), loop.ctrl.nominals()])
    atol = case.atol
    x = x / nominal

    def rhs(t, w):
        if case.max_rhs and loop.evaluations >= case.max_rhs:
            raise BudgetExceeded(case.max_rhs, t)
        return loop.rhs(t, w * nominal) / nominal

    def at(t, w):
        return np.asarray(w, dtype=float) * nominal

    # Where the reference's fifth derivative jumps: a piece ends there (no event: the inputs are
    # continuous), so that no step of the solver straddles it.
    breaks = sorted(b for b in (case.reference.breakpoints if case.reference else ()) if 0.0 < b < case.stop_time)
    t = 0.0
    while True:
        events = []
        for i in range(loop.ctrl.nz):
            g = event_function(i)
            g.direction = -crossed[i]
            events.append(g)
        piece_end = next((b for b in breaks if b > t), case.stop_time)
        r = solve_ivp(rhs, (t, piece_end), x, method=case.method, rtol=case.rtol, atol=atol,
                      dense_output=True, events=events)
        if r.status < 0:
            raise RuntimeError(f"integration failed at t = {t}: {r.message}")
        stats.steps += r.t.size - 1
        if r.status == 1:
            t_ev, i_ev = min((te[0], i) for i, te in enumerate(r.t_events) if len(te))
            if r.t.size >= 3 and r.t[-2] < t_ev:
                rr = solve_ivp(rhs, (r.t[-2], t_ev), r.y[:, -2], method=case.method, rtol=case.rtol,
                               atol=atol)
                x_ev = rr.y[:, -1]
            else:
                x_ev = r.y[:, -1]
            t_end = t_ev
        else:
            t_end, x_ev = piece_end, r.y[:, -1]
        # The output points of this piece, from its dense output (the end point exactly).
        last = t_end >= case.stop_time
        k_end = t_out.size if last else int(np.searchsorted(t_out, t_end, side="left"))
        if k_end > written:
            xs = r.sol(t_out[written:k_end]).T  # the dense output, evaluated for all points at once
            if last:
                xs[-1] = x_ev
            for k, xk in zip(range(written, k_end), xs):
                rows[k] = loop.outputs(float(t_out[k]), at(t_out[k], xk))
        written = k_end
        if last:
            break
        if r.status == 0:  # a breakpoint of the reference: continue from there
            t, x = float(t_end), np.asarray(x_ev, dtype=float)
            continue
        before = loop.indicators(r.t[-2], at(r.t[-2], r.y[:, -2]))[i_ev]
        crossed[i_ev] = 1.0 if before < 0 else -1.0
        stats.events += 1
        if stats.events > case.max_events:
            raise RuntimeError(f"more than {case.max_events} events by t = {t_end}: chattering across a kink "
                               "(boundary_layer = 0 slides on s = 0, see the module's documentation)")
        t, x = float(t_end), np.asarray(x_ev, dtype=float)
        loop.event(t, at(t, x))
    stats.rhs = loop.evaluations
    stats.seconds = clock.perf_counter() - start
    return np.rec.fromarrays(rows.T, names=COLUMNS), stats
