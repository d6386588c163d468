"""The controller's own parameters the design searches, and how a setting becomes start values.

A setting gives every one of ``NAMES``: eps (the observer, eqs 35-38), disturbance_bound (L of eq 24;
beta = L + reaching_gain), boundary_layer (phi of sat(s / phi), eq 29), limit_factor (the estimate
limits xi_hat_limit_i = factor x the peaks of |xi_i| of state feedback on the nominal model, the
peaking remedy) and surface_pole (lambda of the sliding surface c = (s + lambda)^3: c3 = 3 lambda,
c2 = 3 lambda^2, c1 = lambda^3; None keeps the paper's c = 6, 11, 6 = (s + 1)(s + 2)(s + 3)).

The observer's alpha stays the paper's (s + 1)^4: a single observer pole a would give
alpha = (s + a)^4, which is eps / a, already searched.

A search space gives each name a range (searched log-uniformly), a list of values (searched as a
discrete set) or one value (fixed); ``NAME=LOW:HIGH``, ``NAME=V1,V2,...`` and ``NAME=V`` on the
command line, ``NAME=paper`` fixing the paper's value (for surface_pole: its c = 6, 11, 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sfjrm_cosim import descriptions
from sfjrm_cosim.jobs.args import named, positive

NAMES = ("eps", "disturbance_bound", "boundary_layer", "limit_factor", "surface_pole")
UNITS = {"eps": "s", "disturbance_bound": "rad/s4", "boundary_layer": "rad/s3", "limit_factor": "",
         "surface_pole": "1/s"}
PAPER = {**descriptions.defaults("SmcHgoController", ("eps", "disturbance_bound", "boundary_layer")),
         "limit_factor": 2.0, "surface_pole": None}
"""The paper's setting (Table 2, the controller's start values), with the remedies' limits at twice the
peaks (the campaign's)."""
PAPER_SURFACE = descriptions.defaults("SmcHgoController", ("c1", "c2", "c3"))


@dataclass(frozen=True)
class Parameter:
    """One searched name: a range ``(low, high)`` (log-uniform) or a tuple of ``values``."""

    name: str
    low: float | None = None
    high: float | None = None
    values: tuple[float, ...] = ()

    @property
    def discrete(self) -> bool:
        return bool(self.values)

    def bounds(self) -> tuple[float, float]:
        """The coordinate's bounds: log10 of the range, or the indices of the values."""
        if self.discrete:
            return 0.0, float(len(self.values) - 1)
        return math.log10(self.low), math.log10(self.high)

    def value(self, x: float) -> float:
        """The parameter's value at coordinate x (rounded to 4 significant digits: a setting a user types)."""
        if self.discrete:
            return self.values[int(round(min(max(x, 0), len(self.values) - 1)))]
        lo, hi = self.bounds()
        return float(f"{10 ** min(max(x, lo), hi):.4g}")

    def grid(self, n: int) -> list[float]:
        """n values over the range (log-spaced), or the values."""
        if self.discrete:
            return list(self.values)
        lo, hi = self.bounds()
        return [float(f"{10 ** (lo + (hi - lo) * i / (n - 1)):.4g}") for i in range(n)]

    def text(self) -> str:
        if self.discrete:
            return f"{self.name} in {{{', '.join(f'{v:g}' for v in self.values)}}}"
        return f"{self.name} in [{self.low:g}, {self.high:g}] (log-uniform)"


DEFAULT_SPACE = (
    Parameter("eps", 1e-3, 0.2),
    Parameter("disturbance_bound", 1.0, 1000.0),
    Parameter("boundary_layer", 0.01, 10.0),
    Parameter("limit_factor", 1.2, 8.0),
    Parameter("surface_pole", 0.3, 10.0),
)


def _number(name, text):
    v = positive(text, f"--space {name}", "the values")
    if name == "limit_factor" and v < 1:
        raise ValueError(f"--space limit_factor: a limit below the state-feedback peaks (factor {v:g} < 1) "
                         "clips the estimates the controller needs")
    return v


def parse(texts) -> tuple[tuple[Parameter, ...], dict]:
    """The search space and the fixed values from ``NAME=LOW:HIGH | NAME=V1,V2,... | NAME=V`` texts, over
    the default space (a name given replaces its default range). A ValueError names what is wrong,
    including an empty space (every name fixed)."""
    space = {p.name: p for p in DEFAULT_SPACE}
    fixed: dict = {}
    for text in texts or []:
        name, rest = named(text, "--space", "NAME=LOW:HIGH, NAME=V1,V2,... or NAME=V", NAMES, "the design searches")
        if rest.strip() == "paper":
            fixed[name] = PAPER[name]
            space.pop(name, None)
        elif ":" in rest:
            parts = rest.split(":")
            if len(parts) != 2:
                raise ValueError(f"--space {name}: expected LOW:HIGH, got {rest!r}")
            low, high = (_number(name, p) for p in parts)
            if not low < high:
                raise ValueError(f"--space {name}: the range {low:g}:{high:g} is empty (LOW must be below HIGH)")
            space[name] = Parameter(name, low, high)
            fixed.pop(name, None)
        else:
            values = sorted({_number(name, p) for p in rest.split(",") if p.strip()})
            if not values:
                raise ValueError(f"--space {name}: no value given")
            if len(values) == 1:
                fixed[name] = values[0]
                space.pop(name, None)
            else:
                space[name] = Parameter(name, values=tuple(values))
                fixed.pop(name, None)
    free = tuple(space[n] for n in NAMES if n in space)
    if not free:
        raise ValueError("the search space is empty: every parameter is fixed (give one a range LOW:HIGH or values)")
    return free, fixed


def setting(space, fixed: dict, x) -> dict:
    """The setting at coordinates ``x`` of ``space``: every name, the unsearched ones fixed (or the paper's)."""
    out = {**PAPER, **fixed}
    for p, xi in zip(space, x):
        out[p.name] = p.value(xi)
    return out


def coordinates(space, s: dict) -> list[float]:
    """The coordinates of setting ``s`` in ``space`` (the inverse of ``setting`` on its values)."""
    out = []
    for p in space:
        v = s[p.name]
        out.append(float(p.values.index(v)) if p.discrete else math.log10(v))
    return out


def surface(pole: float | None) -> dict:
    """c1, c2, c3 of (s + pole)^3 (the paper's 6, 11, 6 for None)."""
    if pole is None:
        return dict(PAPER_SURFACE)
    return {"c1": pole**3, "c2": 3 * pole**2, "c3": 3 * pole}


def key(s: dict) -> tuple:
    """A setting as a hashable key (the evaluations' cache)."""
    return tuple(s[n] for n in NAMES)


def text(s: dict) -> str:
    """eps = 0.01, L = 5, phi = 0.05, limits 2x, c = 6, 11, 6."""
    c = surface(s["surface_pole"])
    pole = "the paper's" if s["surface_pole"] is None else f"(s + {s['surface_pole']:g})^3"
    return (f"eps = {s['eps']:g}, L = {s['disturbance_bound']:g}, phi = {s['boundary_layer']:g}, "
            f"limits {s['limit_factor']:g}x, c = {c['c1']:.3g}, {c['c2']:.3g}, {c['c3']:.3g} ({pole})")
