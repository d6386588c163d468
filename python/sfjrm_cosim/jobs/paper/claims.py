"""The paper's claims of section 5, each measured on the runs of one interface, and the verdict logic.

`Analysis` gives the measures (on the co-simulations at their chosen step h, at h / 10, or on the
Model Exchange runs: the continuous-time loop); the claim functions return a Claim with the numbers,
the runs they come from and whether it holds; `verdict` words it, naming the changes under which a
failing claim holds."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sfjrm_cosim import metrics
from sfjrm_cosim.metrics import SETTLE_BAND
from sfjrm_cosim.jobs.paper.runner import ME, SGN_NA
from sfjrm_cosim.jobs.paper.scenarios import EPS_CLAMP, EPS_NO_CLAMP

STATE_BAND = 0.01  # settled / converged: within 1 % of the state-feedback run's peak of that state
FEW_SECONDS = 5.0  # s: "a few seconds" read as at most 5 s (half the 10 s the paper plots)
INDISTINGUISHABLE = 5e-3  # rad: 5 % of theta1(0), about a line width on the paper's scale
CHATTER_RATIO = 10.0  # sat removes chattering: its high-pass RMS of u (step-independent) is 10x lower than sgn's


def verdict(holds: bool | None, restored_by=(), na: str | None = None) -> str:
    """'holds', 'does not hold; holds with <changes>' or 'does not hold'; ``na`` (why the claim could
    not be judged on these runs) when given."""
    if na:
        return na
    if holds:
        return "holds"
    restored_by = list(restored_by)
    if restored_by:
        return "does not hold; holds with " + " / ".join(restored_by)
    return "does not hold"


def strictly_decreasing(values) -> bool:
    """Each value smaller than the one before (inf = never: not smaller than inf)."""
    v = [float(x) for x in values]
    return all(np.isfinite(b) and b < a for a, b in zip(v, v[1:]))


def faster_or_never_out(values) -> bool:
    """Convergence times, each smaller than the one before, except where both are 0 (the error was
    within its band from the start in both runs: nothing to compare)."""
    v = [float(x) for x in values]
    return all((a == 0.0 and b == 0.0) or (np.isfinite(b) and b < a) for a, b in zip(v, v[1:]))


def strictly_increasing(values) -> bool:
    """Each value larger than the one before, all finite (inf = a failed run: nothing measured)."""
    v = [float(x) for x in values]
    return all(np.isfinite(v)) and all(b > a for a, b in zip(v, v[1:]))


def fmt_time(t: float) -> str:
    return f"{t:.3g} s" if np.isfinite(t) else "not by the end"


@dataclass
class Claim:
    name: str
    figure: str
    measured: str
    holds: bool | None
    keys: tuple = ()  # the scenarios measured
    na: str | None = None  # not judged on these runs, and why


def not_applicable(a: "Analysis", keys) -> str | None:
    """Why a claim cannot be judged on a's runs of ``keys`` (sgn in Model Exchange), else None."""
    nas = {a.outcome(k).na for k in keys if (k, a.refine) in a.results and a.outcome(k).na}
    return "; ".join(sorted(nas)) or None


class Analysis:
    """Measures on the runs of one interface, keyed by scenario key: refine 1, the co-simulations at
    their chosen step h; refine 10, the same at h / 10; refine ME, the Model Exchange runs."""

    def __init__(self, results: dict, stop_time: float, refine: int | str = 1):
        self.results = results
        self.stop_time = stop_time
        self.refine = refine

    def on(self, refine) -> "Analysis":
        """The same measures on the runs ``refine``."""
        return Analysis(self.results, self.stop_time, refine)

    @property
    def me(self) -> bool:
        return self.refine == ME

    def ok(self, key, refine=None) -> bool:
        o = self.results.get((key, refine or self.refine))
        return o is not None and o.ok

    def trace(self, key, refine=None):
        return self.results[(key, refine or self.refine)].trace

    def outcome(self, key, refine=None):
        return self.results[(key, refine or self.refine)]

    def peak(self, key, name) -> float:
        return self.outcome(key).peaks[name] if self.ok(key) else np.inf

    def delta(self, key, signal="theta1", against="sfc") -> float:
        """max |signal(key) - signal(against)| over 0..stop_time."""
        if not (self.ok(key) and self.ok(against)):
            return np.inf
        a, b = self.trace(key), self.trace(against)
        return metrics.max_difference(a.time, a[signal], b.time, b[signal])

    def band(self, i: int, sfc="sfc") -> float:
        """1 % of the SFC run's peak of xi_i; NaN when that run failed (nothing is then within it)."""
        return STATE_BAND * self.outcome(sfc).peaks[f"xi{i}"] if self.ok(sfc) else np.nan

    def settling(self, key, i=1, sfc="sfc") -> float:
        """Time after which xi_i stays within its band (theta1: SETTLE_BAND)."""
        if not self.ok(key):
            return np.inf
        r = self.trace(key)
        band = SETTLE_BAND if i == 1 else self.band(i, sfc)
        return metrics.settling_time(r.time, r[f"xi{i}"], band)

    def convergence(self, key, i, sfc="sfc") -> float:
        """Time after which e_i = xi_i - xi_hat_i stays within 1 % of the SFC peak of xi_i."""
        if not self.ok(key):
            return np.inf
        r = self.trace(key)
        return metrics.settling_time(r.time, r[f"xi{i}"] - r[f"xi_hat{i}"], self.band(i, sfc))


def sfc_settles(a: Analysis, key="sfc") -> Claim:
    times = [a.settling(key, i, key) for i in range(1, 5)]
    measured = (f"theta1 within {SETTLE_BAND:g} rad from {fmt_time(times[0])}; x2, x3, x4 within 1 % of their "
                f"peaks from " + ", ".join(fmt_time(t) for t in times[1:]))
    return Claim(f"SFC stabilizes the output and the states after a few seconds (criterion: within {FEW_SECONDS:g} s)",
                 "4, 5", measured, all(t <= FEW_SECONDS for t in times), (key,))


def sat_removes_chattering(a: Analysis) -> Claim:
    """The verdict uses the high-pass RMS of u, which does not depend on the step (the total variation
    rate of sgn's u grows as 1/h: reported, not judged). Judged on the co-simulations (at h and h / 10
    both); not on Model Exchange (sgn does not run there)."""
    name = "sgn makes u chatter; sat removes the chattering"
    keys = ("sfc", "sfc_sgn")
    if a.me:
        na = not_applicable(a, keys) or SGN_NA
        return Claim(name, "6, 7", f"{na}: sgn is not run as the continuous loop", None, keys, na)
    if not all(a.ok(k, r) for k in keys for r in (1, 10)):
        return Claim(name, "6, 7", "a run failed: nothing measured", False, keys)
    sgn = [a.outcome("sfc_sgn", k).chatter for k in (1, 10)]
    sat = [a.outcome("sfc", k).chatter for k in (1, 10)]
    hs = [a.outcome("sfc", k).step for k in (1, 10)]
    measured = ("high-pass RMS of u in the sliding phase (u less its 0.05 s moving average), sgn: "
                + ", ".join(f"{c['hp_rms']:.3g} N.m at h = {h:g}" for c, h in zip(sgn, hs))
                + "; sat: " + ", ".join(f"{c['hp_rms']:.2g}" for c in sat) + " N.m"
                + "; total variation of u per second, sgn: " + ", ".join(f"{c['tv_rate']:.4g}" for c in sgn)
                + " N.m/s (it grows as 1/h), sat: " + ", ".join(f"{c['tv_rate']:.3g}" for c in sat) + " N.m/s")
    holds = all(g["hp_rms"] >= CHATTER_RATIO * s["hp_rms"] for g, s in zip(sgn, sat))
    return Claim(name, "6, 7", measured, holds, keys)


def _keys(family, eps_values):
    return [f"{family}_eps{e:g}" for e in eps_values]


def peaking_grows(a: Analysis) -> Claim:
    keys = _keys("no_clamp", EPS_NO_CLAMP)
    u = [a.peak(k, "u") for k in keys]
    x4 = [a.peak(k, "xi_hat4") for k in keys]
    measured = ("eps " + " / ".join(f"{e:g}" for e in EPS_NO_CLAMP) + ": peak |u| "
                + " / ".join(f"{v:.3g}" for v in u) + " N.m, peak |xi_hat4| "
                + " / ".join(f"{v:.3g}" for v in x4) + " rad/s3")
    return Claim("without the clamp, peaking grows as eps shrinks", "8", measured,
                 strictly_increasing(u) and strictly_increasing(x4), tuple(keys))


def deviation_grows(a: Analysis) -> Claim:
    keys = _keys("no_clamp", EPS_NO_CLAMP)
    d = [a.delta(k) for k in keys]
    measured = "max |theta1_OFC - theta1_SFC|, eps " + " / ".join(f"{e:g}" for e in EPS_NO_CLAMP) + ": " + \
        " / ".join(f"{v:.3g}" for v in d) + " rad"
    return Claim("without the clamp, OFC deviates more from SFC as eps shrinks", "8", measured,
                 strictly_increasing(d), ("sfc", *keys))


def approaches(a: Analysis, family="clamp10") -> Claim:
    keys = _keys(family, EPS_CLAMP)
    d = [a.delta(k) for k in keys]
    measured = "max |theta1_OFC - theta1_SFC|, eps " + " / ".join(f"{e:g}" for e in EPS_CLAMP) + ": " + \
        " / ".join(f"{v:.3g}" for v in d) + " rad"
    return Claim("with the clamp, OFC approaches SFC as eps shrinks", "9", measured, strictly_decreasing(d),
                 ("sfc", *keys))


def indistinguishable(a: Analysis, family="clamp10") -> Claim:
    d = a.delta(f"{family}_eps0.001")
    return Claim("with the clamp, OFC is nearly indistinguishable from SFC at eps = 0.001", "9",
                 f"max |theta1_OFC - theta1_SFC| = {d:.3g} rad (criterion <= {INDISTINGUISHABLE:g} rad)",
                 d <= INDISTINGUISHABLE, ("sfc", f"{family}_eps0.001"))


def states_approach(a: Analysis, family="clamp10") -> Claim:
    keys = _keys(family, EPS_CLAMP)
    parts, holds = [], True
    for i, unit in ((2, "rad/s"), (3, "rad/s2"), (4, "rad/s3")):
        d = [a.delta(k, f"xi{i}") for k in keys]
        holds &= strictly_decreasing(d)
        parts.append(f"x{i}: " + " / ".join(f"{v:.3g}" for v in d) + f" {unit}")
    return Claim("with the clamp, the states x2..x4 under OFC approach those under SFC as eps shrinks", "10-12",
                 "max |x_i,OFC - x_i,SFC|, eps " + " / ".join(f"{e:g}" for e in EPS_CLAMP) + ": " + "; ".join(parts),
                 holds, ("sfc", *keys))


def errors_converge_faster(a: Analysis, family="clamp10") -> Claim:
    keys = _keys(family, EPS_CLAMP)
    parts, holds = [], True
    for i in range(1, 5):
        t = [a.convergence(k, i) for k in keys]
        holds &= faster_or_never_out(t)
        parts.append(f"e{i}: " + " / ".join(fmt_time(v) for v in t))
    return Claim("the estimation errors e1..e4 converge faster for smaller eps", "13-16",
                 "time after which |e_i| stays within 1 % of the SFC peak of x_i (0: within it from the start), eps "
                 + " / ".join(f"{e:g}" for e in EPS_CLAMP) + ": " + "; ".join(parts), holds, ("sfc", *keys))


CLAMP_CLAIMS = [approaches, indistinguishable, states_approach, errors_converge_faster]


def judged(fn, a: Analysis, *args) -> Claim:
    """fn(a, *args), or, when one of its runs was not made on these runs' interface, that claim as n/a."""
    c = fn(a, *args)
    na = not_applicable(a, c.keys)
    if na and not c.na:
        return Claim(c.name, c.figure, f"{na}: not measured", None, c.keys, na)
    return c


def all_claims(a: Analysis) -> list[Claim]:
    return [judged(f, a) for f in (sfc_settles, sat_removes_chattering, peaking_grows, deviation_grows,
                                   *CLAMP_CLAIMS)]
