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

import tempfile
import time as clock
from ctypes import POINTER, c_double, c_uint, cast
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model
from scipy.integrate import solve_ivp

from sfjrm_cosim import DIST
from sfjrm_cosim.masters.case import CONTROLLER_OUTPUTS, COLUMNS, PLANT_OUTPUTS, XI, fmi3_archive
from sfjrm_cosim.masters.cosim import REFERENCE_INPUTS, release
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
    fmi: int = 2  # 3: the FMI 3.0 archives beside the given ones (DIR/fmi3/<Model>.fmu), as master.Case

    def __post_init__(self):
        if self.fmi not in (2, 3):
            raise ValueError(f"fmi must be 2 or 3, got {self.fmi!r}")
        if self.fmi == 3:
            self.plant_fmu, self.controller_fmu = fmi3_archive(self.plant_fmu), fmi3_archive(self.controller_fmu)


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
    """One FMU extracted and instantiated for Model Exchange, FMI 2.0 or FMI 3.0 as its model
    description says (``fmi``), with raw ctypes access for speed: ``set_time``, ``set_states``,
    ``get_reals``, ``set_reals``, ``get_derivatives`` and ``get_indicators`` are the C functions of
    that standard, called as (component, ...) with FMI 2.0's arguments. ``logger``:
    fmi2CallbackFunctions for an FMI 2.0 archive (an FMI 3.0 one logs through fmpy's default)."""

    def __init__(self, fmu: Path, name: str, logger=None):
        self.md = read_model_description(str(fmu))
        if self.md.modelExchange is None:
            raise ValueError(f"{fmu} has no <ModelExchange>")
        self.fmi = 3 if self.md.fmiVersion.startswith("3") else 2
        self.dir = extract(str(fmu), tempfile.mkdtemp(prefix=f"{name}_me_"))
        self.vars = {v.name: v for v in self.md.modelVariables}
        kind = FMU3Model if self.fmi == 3 else FMU2Model
        self.fmu = kind(guid=self.md.guid, unzipDirectory=self.dir,
                        modelIdentifier=self.md.modelExchange.modelIdentifier, instanceName=name)
        self.fmu.instantiate(**({"callbacks": logger} if logger and self.fmi == 2 else {}))
        f = self.fmu
        if self.fmi == 3:
            self.set_time, self.set_states = f.fmi3SetTime, f.fmi3SetContinuousStates
            self.get_reals = lambda c, vr, n, values: f.fmi3GetFloat64(c, vr, n, values, n)
            self.set_reals = lambda c, vr, n, values: f.fmi3SetFloat64(c, vr, n, values, n)
            self.get_derivatives, self.get_indicators = f.fmi3GetContinuousStateDerivatives, f.fmi3GetEventIndicators
        else:
            self.set_time, self.set_states = f.fmi2SetTime, f.fmi2SetContinuousStates
            self.get_reals, self.set_reals = f.fmi2GetReal, f.fmi2SetReal
            self.get_derivatives, self.get_indicators = f.fmi2GetDerivatives, f.fmi2GetEventIndicators
        self.nx = self.md.numberOfContinuousStates
        self.nz = self.md.numberOfEventIndicators
        self.x = (c_double * self.nx)()
        self.dx = (c_double * self.nx)()
        self.z = (c_double * max(self.nz, 1))()

    def settle_events(self):
        """Event iteration (fmi2NewDiscreteStates / fmi3UpdateDiscreteStates until no more is
        needed), then continuous-time mode."""
        update = self.fmu.updateDiscreteStates if self.fmi == 3 else self.fmu.newDiscreteStates
        while update()[0]:
            pass
        self.fmu.enterContinuousTimeMode()

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def vr_array(self, names):
        return (c_uint * len(names))(*self.vr(names))

    def set(self, values: dict):
        for name, value in values.items():
            var = self.vars[name]
            if var.type == "Boolean":
                self.fmu.setBoolean([var.valueReference], [bool(value)])
            elif var.type in ("Integer", "Int32"):
                (self.fmu.setInt32 if self.fmi == 3 else self.fmu.setInteger)([var.valueReference], [int(value)])
            else:
                (self.fmu.setFloat64 if self.fmi == 3 else self.fmu.setReal)([var.valueReference], [float(value)])

    def get(self, names) -> list[float]:
        vr = self.vr(names)
        return list(self.fmu.getFloat64(vr) if self.fmi == 3 else self.fmu.getReal(vr))

    def set_floats(self, names, values):
        vr = self.vr(names)
        (self.fmu.setFloat64 if self.fmi == 3 else self.fmu.setReal)(vr, list(values))

    def nominals(self):
        x = (c_double * self.nx)()
        self.fmu.getNominalsOfContinuousStates(x, self.nx)
        return np.array(x)

    def states(self):
        x = (c_double * self.nx)()
        self.fmu.getContinuousStates(x, self.nx)
        return np.array(x)

    def close(self):
        release(self.fmu, self.dir)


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
        p, c = self.plant, self.ctrl
        pc, cc = p.fmu.component, c.fmu.component
        x = np.ascontiguousarray(x, dtype=float)
        ptr = x.ctypes.data_as(DOUBLE_P)
        self._check(p.set_time(pc, t), "plant: set time")
        self._check(c.set_time(cc, t), "controller: set time")
        self._check(p.set_states(pc, ptr, self.np), "plant: set continuous states")
        ctrl_ptr = cast(x.ctypes.data + 8 * self.np, DOUBLE_P)
        self._check(c.set_states(cc, ctrl_ptr, self.n - self.np), "controller: set continuous states")
        n = len(self.feed)
        self._check(p.get_reals(pc, self.feed, n, self.feed_values), "plant: get theta1")
        self._check(c.set_reals(cc, self.feed_in, n, self.feed_values), "controller: set y")
        if self.reference is not None:
            self.ref_values[:] = self.reference.at(t)
            self._check(c.set_reals(cc, self.ref_vr, len(self.ref_vr), self.ref_values), "controller: set reference")
        self._check(c.get_reals(cc, self.u_vr, 1, self.u), "controller: get u")
        self._check(p.set_reals(pc, self.tau_vr, 1, self.u), "plant: set tau")
        self._at = key

    def rhs(self, t, x):
        self.exchange(t, x)
        self.evaluations += 1
        p, c = self.plant, self.ctrl
        self._check(p.get_derivatives(p.fmu.component, p.dx, p.nx), "plant: get derivatives")
        self._check(c.get_derivatives(c.fmu.component, c.dx, c.nx), "controller: get derivatives")
        return np.concatenate([np.frombuffer(p.dx), np.frombuffer(c.dx)])

    def indicators(self, t, x):
        key = (t, x.tobytes())
        if key != self._z_at:
            self.exchange(t, x)
            c = self.ctrl
            self._check(c.get_indicators(c.fmu.component, c.z, c.nz), "controller: get event indicators")
            self._z = np.frombuffer(c.z).copy()
            self._z_at = key
        return self._z

    def outputs(self, t, x):
        """One row of COLUMNS at (t, x)."""
        self.exchange(t, x)
        p, c = self.plant, self.ctrl
        self._check(p.get_reals(p.fmu.component, self.p_out, len(self.p_out), self.p_values), "plant: get outputs")
        self._check(c.get_reals(c.fmu.component, self.c_out, len(self.c_out), self.c_values),
                    "controller: get outputs")
        r = self.reference.at(t)[0] if self.reference is not None else 0.0
        return [t, *self.p_values, *self.c_values, r, self.p_values[0]]

    def event(self, t, x):
        """The FMUs through event mode at (t, x), back to continuous-time mode."""
        self.exchange(t, x)
        for unit in (self.plant, self.ctrl):
            unit.fmu.enterEventMode()
            unit.settle_events()


def initialize(case: MECase, plant: MEUnit, ctrl: MEUnit):
    """Both instances set up and initialized, in continuous-time mode; the controller leaves
    initialization after it has read y (and xi) from the initialized plant, as in co-simulation."""
    ctrl_values = {"output_feedback": case.output_feedback, **case.ctrl}
    for unit, values in ((plant, case.plant), (ctrl, ctrl_values)):
        if unit.fmi == 2:
            unit.fmu.setupExperiment(startTime=0.0, stopTime=case.stop_time)
        unit.set(values)
        if unit.fmi == 2:
            unit.fmu.enterInitializationMode()
        else:
            # FMI 3.0 sets start and stop time on entering initialization mode (after the start values,
            # as FMI 2.0's order of calls has them too).
            unit.fmu.enterInitializationMode(startTime=0.0, stopTime=case.stop_time)
    plant.fmu.exitInitializationMode()
    names = ["theta1"] + ([] if case.output_feedback else XI)
    ctrl.set_floats(["y"] + names[1:], plant.get(names))
    if case.reference is not None:
        ctrl.set_floats(REFERENCE_INPUTS, case.reference.at(0.0))
    ctrl.fmu.exitInitializationMode()
    for unit in (plant, ctrl):
        unit.settle_events()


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
