"""What the controller runs on: the encoder (counts per revolution, noise), the sample period T (the
controller's step, the sensor's period), the clamp u_max, and the uncertainty +-U on M, L, K, I, J.

``continuous`` is the paper's own measurement: no encoder, y = theta1 at every communication point of
a small step (the paper's open claim, docs/design.md)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from sfjrm_cosim import descriptions
from sfjrm_cosim.jobs.sensor_study import grid

CONTINUOUS_STEP = 2e-4
"""s: the step of the continuous measurement, the converged step of eps = 0.001 with the remedies
(docs/results/campaign_convergence.md)."""


@dataclass(frozen=True)
class Hardware:
    name: str
    counts_per_rev: int = 0
    """0: no quantization."""
    noise_std: float = 0.0
    sample_period: float = grid.SAMPLE_PERIOD
    u_max: float = descriptions.defaults("SmcHgoController", ("u_max",))["u_max"]
    """The clamp [N.m]; the controller's start value (the paper's Fig. 9) unless given."""
    uncertainty: float = 0.2
    """U: M, L, K, I, J uniform within +-U of the nominal values."""
    continuous: bool = False

    @property
    def step(self) -> float:
        """The communication step: the sample period, or the small step of the continuous measurement."""
        return CONTINUOUS_STEP if self.continuous else self.sample_period

    def sensor_values(self, seed: int) -> dict | None:
        """The EncoderSensor's start values (None: no sensor, y = theta1)."""
        if self.continuous:
            return None
        return {"counts_per_rev": self.counts_per_rev, "noise_std": self.noise_std, "noise_seed": seed,
                "sample_period": self.sample_period}

    def label(self) -> str:
        if self.continuous:
            return f"continuous measurement (h = {self.step:g} s)"
        parts = [f"{self.counts_per_rev} counts/rev" if self.counts_per_rev else "",
                 f"noise {self.noise_std:g} rad" if self.noise_std else ""]
        what = ", ".join(p for p in parts if p) or "ideal"
        return f"{what}, T = {self.sample_period:g} s"

    def as_dict(self) -> dict:
        return asdict(self)


SENSORS = {s.name: Hardware(s.name, counts_per_rev=s.counts_per_rev, noise_std=s.noise_std) for s in grid.SENSORS}
"""The sensor study's seven sensors, at its 1 kHz."""
CONTINUOUS = Hardware("continuous", continuous=True)


def check(h: Hardware, settling_time: float | None = None) -> Hardware:
    """``h`` if it is a request that can be met; else a ValueError that says what is wrong.
    ``settling_time``: the nominal state-feedback loop's, which the sample period must be well below."""
    if not isinstance(h.counts_per_rev, int) or isinstance(h.counts_per_rev, bool) or h.counts_per_rev < 0:
        raise ValueError(f"counts_per_rev must be a whole number >= 1 (or left out: no quantization), "
                         f"got {h.counts_per_rev!r}")
    if h.counts_per_rev and h.counts_per_rev < 4:
        raise ValueError(f"counts_per_rev = {h.counts_per_rev}: an encoder needs at least 4 counts per revolution")
    if not (math.isfinite(h.noise_std) and h.noise_std >= 0):
        raise ValueError(f"noise_std must be >= 0 rad and finite, got {h.noise_std!r}")
    if not (math.isfinite(h.sample_period) and h.sample_period > 0):
        raise ValueError(f"the sample period T must be > 0 s, got {h.sample_period!r}")
    if not (math.isfinite(h.u_max) and h.u_max > 0):
        raise ValueError(f"u_max must be > 0 N.m, got {h.u_max!r}")
    if not (math.isfinite(h.uncertainty) and 0 <= h.uncertainty < 1):
        raise ValueError(f"the uncertainty U must be in [0, 1) (a fraction: 0.2 is +-20 %), got {h.uncertainty!r}")
    if settling_time is not None and h.sample_period >= settling_time / 10:
        raise ValueError(f"the sample period T = {h.sample_period:g} s is not well below the nominal loop's settling "
                         f"time of {settling_time:.3g} s (it must be below a tenth of it): no controller setting can "
                         f"regulate at that rate")
    return h
