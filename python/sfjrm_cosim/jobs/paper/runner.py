"""Runs the scenarios through the FMUs in a process pool (at most 2 workers): each co-simulated at its
step h by the project's master (and at h / 10 where the scenario asks for it: the sampled loop's
measures as h shrinks), and as the continuous-time loop by the Model Exchange master (not sgn). A
worker returns a trace (the rows at multiples of h: all of them up to TRACE_DENSE_UNTIL, then every
TRACE_SPACING; the Model Exchange run at the same times) and the measures that need every point
(peaks, chattering). The continuous-time reference (masters.reference), where the scenario asks
for it, is solved with the Model Exchange run and compared with both interfaces' traces."""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sfjrm_cosim import metrics
from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate
from sfjrm_cosim.metrics import chattering
from sfjrm_cosim.jobs.paper.scenarios import Scenario

TRACE_DENSE_UNTIL = 0.2  # s: the peaking transient, kept at every point
TRACE_SPACING = 1e-4  # s
REFINE = 10
ME = "me"  # the key of a Model Exchange run, in place of a refinement of the step
SGN_NA = "n/a (sgn: Filippov sliding)"
# The Model Exchange runs' solver settings: model_exchange's (LSODA, rtol 1e-9, atol 1e-11; see MECase for why
# not Radau), and a budget of right-hand sides per run as a guard: a run over it is n/a, never a verdict.
ME_RTOL, ME_ATOL = 1e-9, 1e-11
ME_MAX_RHS = 300_000


@dataclass
class Outcome:
    """One run: refine 1 or REFINE (co-simulation at step h / refine) or ME (Model Exchange; ``step`` is
    then the scenario's h, the spacing of its trace). ``na``: not run, and why."""
    scenario: Scenario
    refine: int | str
    step: float
    seconds: float
    trace: np.ndarray | None = None
    peaks: dict = field(default_factory=dict)
    chatter: dict = field(default_factory=dict)
    reference_error: float | None = None
    error: str | None = None
    na: str | None = None
    reference_theta1: np.ndarray | None = None  # the reference at the trace's times (ME runs)
    solver: str = ""  # what the ME integration cost (model_exchange.Stats.line)

    @property
    def ok(self) -> bool:
        return self.error is None and self.na is None


def trace_indices(n_rows: int, refine: int, step: float) -> np.ndarray:
    """Rows at multiples of the base step h = refine * (run step), dense then every TRACE_SPACING."""
    base = np.arange(0, n_rows, refine)
    j = base // refine
    stride = max(1, int(round(TRACE_SPACING / step)))
    keep = (j * step <= TRACE_DENSE_UNTIL + 1e-12) | (j % stride == 0) | (base == base[-1])
    return base[keep]


def trace_times(stop_time: float, step: float) -> np.ndarray:
    """The times of a co-simulation's trace at step h (trace_indices of refine 1), for the ME run."""
    n = int(round(stop_time / step))
    j = np.arange(n + 1)
    stride = max(1, int(round(TRACE_SPACING / step)))
    keep = (j * step <= TRACE_DENSE_UNTIL + 1e-12) | (j % stride == 0) | (j == n)
    return j[keep] * step


def measures(out: Outcome, r) -> None:
    out.peaks = {"u": float(np.abs(r.u).max()), "theta1": float(np.abs(r.theta1).max()),
                 **{f"xi_hat{i}": float(np.abs(r[f"xi_hat{i}"]).max()) for i in range(1, 5)},
                 **{f"xi{i}": float(np.abs(r[f"xi{i}"]).max()) for i in range(1, 5)}}
    out.chatter = chattering(r)


def case_of(s: Scenario, refine: int, stop_time: float, limits: dict | None, dist: Path) -> Case:
    ctrl = dict(s.ctrl)
    if s.needs_limits:
        ctrl.update(limits or {})
    return Case(step=s.step / refine, stop_time=stop_time, output_feedback=s.output_feedback, plant=dict(s.plant),
                ctrl=ctrl, plant_fmu=dist / "FlexibleJointPlant.fmu", controller_fmu=dist / "SmcHgoController.fmu")


def simulate(s: Scenario, refine: int | str, stop_time: float, limits: dict | None, dist: Path,
             reference: bool) -> Outcome:
    """One run (in a worker process): a co-simulation at h / refine, or refine ME: the Model Exchange
    run, with the continuous-time reference when ``reference``."""
    if refine == ME:
        return simulate_me(s, stop_time, limits, dist, reference)
    t0 = time.perf_counter()
    case = case_of(s, refine, stop_time, limits, dist)
    out = Outcome(s, refine, case.step, 0.0)
    try:
        r = cosimulate(case)
    except Exception as exc:  # noqa: BLE001 - a refused step (non-finite state) is a result to report
        out.error = f"{type(exc).__name__}: {exc}"
        out.seconds = time.perf_counter() - t0
        return out
    out.trace = r[trace_indices(len(r), refine, s.step)].copy()
    measures(out, r)
    out.seconds = time.perf_counter() - t0
    return out


def simulate_me(s: Scenario, stop_time: float, limits: dict | None, dist: Path, reference: bool) -> Outcome:
    """The continuous-time loop through the Model Exchange FMUs, its outputs at the times of the
    co-simulation's trace at h; sgn is not run (SGN_NA)."""
    from sfjrm_cosim.masters.model_exchange import BudgetExceeded, MECase, simulate as me_simulate  # scipy; only where used

    t0 = time.perf_counter()
    out = Outcome(s, ME, s.step, 0.0)
    if s.sgn:
        out.na = SGN_NA
        return out
    cs = case_of(s, 1, stop_time, limits, dist)
    case = MECase(stop_time=stop_time, output_feedback=s.output_feedback, plant=cs.plant, ctrl=cs.ctrl,
                  output_times=trace_times(stop_time, s.step), plant_fmu=cs.plant_fmu,
                  controller_fmu=cs.controller_fmu, rtol=ME_RTOL, atol=ME_ATOL, max_rhs=ME_MAX_RHS)
    try:
        r, stats = me_simulate(case)
    except BudgetExceeded as exc:
        out.na = f"n/a (ME: over the job's budget of {exc.rhs} right-hand sides at t = {exc.t:.3g} s)"
        out.seconds = time.perf_counter() - t0
        return out
    except Exception as exc:  # noqa: BLE001 - a failed integration is a result to report
        out.error = f"{type(exc).__name__}: {exc}"
        out.seconds = time.perf_counter() - t0
        return out
    out.trace = r
    out.solver = stats.line()
    measures(out, r)
    if reference:
        from sfjrm_cosim.masters.reference import loop_spec, solve

        ref = solve(loop_spec(plant=cs.plant, ctrl={"output_feedback": s.output_feedback, **cs.ctrl},
                              stop_time=stop_time))
        out.reference_theta1 = ref.theta1(r.time)
        out.reference_error = float(np.abs(r.theta1 - out.reference_theta1).max())
    out.seconds = time.perf_counter() - t0
    return out


def runs_of(s: Scenario) -> list:
    """The runs of a scenario: co-simulation at h, at h / REFINE where asked, Model Exchange."""
    return [1] + ([REFINE] if s.fine else []) + [ME]


def cost(s: Scenario, refine) -> float:
    """A guess of a run's cost, to start the long ones first (ME: by eps, the observer's stiffness)."""
    if refine == ME:
        return 0.0 if s.sgn else 2e4 / (s.eps or 0.1) ** 0.5
    return refine / s.step


def run_all(scenarios: list[Scenario], stop_time: float, dist: Path, workers: int = 2, reference: bool = True,
            limits_from: str = "sfc", limit_factor: float = 2.0, log=print):
    """Every scenario's runs (runs_of). Those needing estimate limits are submitted once the run
    `limits_from` at h is done. The co-simulation at h is compared with the reference the ME run
    solved. Returns ({(key, refine): Outcome}, limits)."""
    from sfjrm_cosim.metrics import estimate_limits

    results: dict = {}
    limits: dict = {}
    waiting = [s for s in scenarios if s.needs_limits]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        def submit(s, refine):
            return pool.submit(simulate, s, refine, stop_time, limits, dist, reference and s.reference)

        # Long runs first so that the two workers finish together.
        order = sorted(((s, k) for s in scenarios if not s.needs_limits for k in runs_of(s)),
                       key=lambda sk: -cost(*sk))
        pending = {submit(s, k) for s, k in order}
        while pending:
            done = next(as_completed(pending))
            pending.remove(done)
            o = done.result()
            results[(o.scenario.key, o.refine)] = o
            log(describe(o))
            if o.scenario.key == limits_from and o.refine == 1 and o.error is None:
                limits.update(estimate_limits(o.trace, limit_factor))
                log("estimate limits (2x the state-feedback peaks): "
                    + ", ".join(f"{k} = {v:.3g}" for k, v in limits.items()))
                pending |= {submit(s, k) for s in waiting for k in runs_of(s)}
    for (key, refine), o in results.items():
        me = results.get((key, ME))
        if refine == 1 and o.ok and me is not None and me.reference_theta1 is not None:
            o.reference_error = float(np.abs(o.trace.theta1 - np.interp(o.trace.time, me.trace.time,
                                                                          me.reference_theta1)).max())
    return results, limits


def describe(o: Outcome) -> str:
    head = f"{o.scenario.key:24s} " + ("ME          " if o.refine == ME else f"h = {o.step:<8.3g}")
    if o.na:
        return f"{head} {o.na}"
    if o.error:
        return f"{head} FAILED ({o.error}) after {o.seconds:.1f} s"
    ref = f"; vs reference {o.reference_error:.2e} rad" if o.reference_error is not None else ""
    return (f"{head} max |theta1| {o.peaks['theta1']:8.4g} rad, max |u| {o.peaks['u']:9.4g} N.m, "
            f"theta1(end) {o.trace.theta1[-1]: .2e} rad{ref} ({o.seconds:.1f} s)")
