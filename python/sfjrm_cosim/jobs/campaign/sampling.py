"""The parameter sets of the campaign, all drawn up front from one seed.

Plant parameters M, L, K, I, J: uniform within +-20 % of the controller's nominal values (Table 1).
The built-in matched disturbance d = d_amplitude sin(d_frequency t) at the motor shaft: amplitude
uniform in [0, 0.05] N.m, the torque the controller's disturbance_bound = 5 rad/s4 is sized for
(spec: Y = b d = 75 x 0.05 = 3.75 <= 5 with the nominal b), angular frequency uniform in
[0.5, 10] rad/s. g and the initial state stay at the paper's values.
"""

import numpy as np

from sfjrm_cosim import descriptions

NOMINAL = descriptions.defaults("SmcHgoController", ("M", "L", "K", "I", "J"))
"""The controller's nominal model (its start values, Table 1)."""
RELATIVE_SPREAD = 0.2
DISTURBANCE = {"d_amplitude": (0.0, 0.05), "d_frequency": (0.5, 10.0)}
NAMES = list(NOMINAL) + list(DISTURBANCE)


def ranges(spread: float = RELATIVE_SPREAD):
    """(low, high) of every drawn parameter, by name (M, L, K, I, J within +-``spread``)."""
    out = {n: (v * (1 - spread), v * (1 + spread)) for n, v in NOMINAL.items()}
    out.update(DISTURBANCE)
    return out


def draw(n: int, seed: int, spread: float = RELATIVE_SPREAD) -> list[dict[str, float]]:
    """n parameter sets (plant start values by name), reproducible from seed; M, L, K, I, J within
    +-``spread`` (the design's uncertainty U; the campaign's 20 % by default)."""
    if n < 1:
        raise ValueError(f"the number of parameter sets must be >= 1, got {n}")
    rng = np.random.default_rng(seed)
    bounds = ranges(spread)
    low = np.array([bounds[k][0] for k in NAMES])
    high = np.array([bounds[k][1] for k in NAMES])
    values = rng.uniform(low, high, size=(n, len(NAMES)))
    return [dict(zip(NAMES, map(float, row))) for row in values]
