"""Runs the scenarios through the FMUs and the project's master in a process pool (at most 2
workers), each at its step h and at h / 10. A worker returns a trace (the rows at multiples of h:
all of them up to TRACE_DENSE_UNTIL, then every TRACE_SPACING) and the measures that need every
communication point (peaks, chattering)."""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sfjrm_cosim import metrics
from sfjrm_cosim.master import Case, cosimulate
from sfjrm_cosim.paper.scenarios import Scenario

TRACE_DENSE_UNTIL = 0.2  # s: the peaking transient, kept at every point
TRACE_SPACING = 1e-4  # s
REACHING_BAND = 0.05  # rad/s3: |s| at which the sliding phase starts (the default boundary layer)
HIGH_PASS_WINDOW = 0.05  # s
REFINE = 10


@dataclass
class Outcome:
    scenario: Scenario
    refine: int
    step: float
    seconds: float
    trace: np.ndarray | None = None
    peaks: dict = field(default_factory=dict)
    chatter: dict = field(default_factory=dict)
    reference_error: float | None = None
    error: str | None = None


def trace_indices(n_rows: int, refine: int, step: float) -> np.ndarray:
    """Rows at multiples of the base step h = refine * (run step), dense then every TRACE_SPACING."""
    base = np.arange(0, n_rows, refine)
    j = base // refine
    stride = max(1, int(round(TRACE_SPACING / step)))
    keep = (j * step <= TRACE_DENSE_UNTIL + 1e-12) | (j % stride == 0) | (base == base[-1])
    return base[keep]


def chattering(r) -> dict:
    """Chattering of u over the sliding phase: from the first |s| <= REACHING_BAND to the end."""
    t_reach = metrics.first_time_within(r.time, r.s, REACHING_BAND)
    if not np.isfinite(t_reach) or t_reach >= r.time[-1] - 1e-9:
        return {"t_reach": np.inf, "tv_rate": np.nan, "hp_rms": np.nan}
    w = r.time >= t_reach
    return {"t_reach": t_reach, "tv_rate": metrics.total_variation_rate(r.time[w], r.u[w]),
            "hp_rms": metrics.high_pass_rms(r.time[w], r.u[w], HIGH_PASS_WINDOW)}


def case_of(s: Scenario, refine: int, stop_time: float, limits: dict | None, dist: Path) -> Case:
    ctrl = dict(s.ctrl)
    if s.needs_limits:
        ctrl.update(limits or {})
    return Case(step=s.step / refine, stop_time=stop_time, output_feedback=s.output_feedback, plant=dict(s.plant),
                ctrl=ctrl, plant_fmu=dist / "FlexibleJointPlant.fmu", controller_fmu=dist / "SmcHgoController.fmu")


def simulate(s: Scenario, refine: int, stop_time: float, limits: dict | None, dist: Path,
             reference: bool) -> Outcome:
    """One co-simulation (in a worker process)."""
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
    out.peaks = {"u": float(np.abs(r.u).max()), "theta1": float(np.abs(r.theta1).max()),
                 **{f"xi_hat{i}": float(np.abs(r[f"xi_hat{i}"]).max()) for i in range(1, 5)},
                 **{f"xi{i}": float(np.abs(r[f"xi{i}"]).max()) for i in range(1, 5)}}
    out.chatter = chattering(r)
    if reference and refine == 1:
        from sfjrm_cosim.closed_loop_reference import loop_spec, solve  # scipy; imported only where used

        ref = solve(loop_spec(plant=case.plant, ctrl={"output_feedback": s.output_feedback, **case.ctrl},
                              stop_time=stop_time))
        out.reference_error = float(np.abs(out.trace.theta1 - ref.theta1(out.trace.time)).max())
    out.seconds = time.perf_counter() - t0
    return out


def run_all(scenarios: list[Scenario], stop_time: float, dist: Path, workers: int = 2, reference: bool = True,
            limits_from: str = "sfc", limit_factor: float = 2.0, log=print):
    """Every scenario at h and h / REFINE. Those needing estimate limits are submitted once the run
    `limits_from` at h is done. Returns ({(key, refine): Outcome}, limits)."""
    from sfjrm_cosim.closed_loop_job import estimate_limits

    results: dict = {}
    limits: dict = {}
    waiting = [s for s in scenarios if s.needs_limits]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        def submit(s, refine):
            return pool.submit(simulate, s, refine, stop_time, limits, dist, reference and s.reference)

        # Long runs first so that the two workers finish together.
        order = sorted(((s, k) for s in scenarios if not s.needs_limits for k in (1, REFINE)),
                       key=lambda sk: -sk[1] / sk[0].step)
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
                pending |= {submit(s, k) for s in waiting for k in (1, REFINE)}
    return results, limits


def describe(o: Outcome) -> str:
    head = f"{o.scenario.key:24s} h = {o.step:<8.3g}"
    if o.error:
        return f"{head} FAILED ({o.error}) after {o.seconds:.1f} s"
    ref = f"; vs reference {o.reference_error:.2e} rad" if o.reference_error is not None else ""
    return (f"{head} max |theta1| {o.peaks['theta1']:8.4g} rad, max |u| {o.peaks['u']:9.4g} N.m, "
            f"theta1(end) {o.trace.theta1[-1]: .2e} rad{ref} ({o.seconds:.1f} s)")
