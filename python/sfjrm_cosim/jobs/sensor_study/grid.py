"""What the sensor study runs: every eps with every sensor, in regulation and in tracking.

The loop is the one a real 1 kHz drive runs: plant -> EncoderSensor -> SmcHgoController in output
feedback with the peaking remedies (observer started at the first measurement, estimates limited to
twice the state-feedback loop's peaks), co-simulated at h = 1 ms, the sensor's sample period, so the
controller computes u once per sample and holds it (a sampled-data controller), and its observer sees
the measurements extrapolated with order 3 between samples (the controller's default).

The plant is the paper's robustness case, not the controller's nominal model: joint stiffness +20 %
and a matched disturbance torque 0.05 sin(2 t) N.m. A real arm's model is never exact, and that
model error is what the observer's estimate lags by (the "a eps" of the estimation error
a eps + b noise / eps^3); on an exact model with no disturbance the estimation error would have no
eps-proportional part and the trade-off against noise would not exist.
"""

from __future__ import annotations

from dataclasses import dataclass

from sfjrm_cosim.trajectory import RestToRest

EPS = [0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001]
"""The high-gain parameters of the issue; the paper uses 0.1, 0.01, 0.005 and 0.001."""

PAPER_EPS = [0.1, 0.01, 0.005, 0.001]

SAMPLE_PERIOD = 1e-3
STEP = SAMPLE_PERIOD

PLANT = (("K", 0.36), ("d_amplitude", 0.05), ("d_frequency", 2.0))
"""The plant's start values besides the scenario's: the paper's robustness case."""


@dataclass(frozen=True)
class Sensor:
    name: str
    label: str
    counts_per_rev: int = 0
    noise_std: float = 0.0

    def values(self, seed: int) -> dict:
        """The EncoderSensor's start values."""
        return {"counts_per_rev": self.counts_per_rev, "noise_std": self.noise_std, "noise_seed": seed,
                "sample_period": SAMPLE_PERIOD}

    @property
    def noise_equivalent(self) -> float:
        """The standard deviation of its measurement error: the noise's, or q / sqrt(12) for a
        quantizer (the error of a uniformly distributed angle within one count), 0 for the ideal."""
        if self.counts_per_rev:
            return 2 * 3.141592653589793 / self.counts_per_rev / 12**0.5
        return self.noise_std


SENSORS = [
    Sensor("ideal", "ideal (sampled)"),
    Sensor("enc16", "2^16 counts/rev", counts_per_rev=2**16),
    Sensor("enc12", "2^12 counts/rev", counts_per_rev=2**12),
    Sensor("enc10", "2^10 counts/rev", counts_per_rev=2**10),
    Sensor("noise1e-5", "noise 1e-5 rad", noise_std=1e-5),
    Sensor("noise1e-4", "noise 1e-4 rad", noise_std=1e-4),
    Sensor("noise1e-3", "noise 1e-3 rad", noise_std=1e-3),
]
NOISE_SENSORS = [s for s in SENSORS if s.noise_std > 0]


@dataclass(frozen=True)
class Scenario:
    name: str
    stop_time: float
    window: tuple[float, float]
    """The time window the measures are taken over (after the transient)."""
    plant: tuple = ()
    reference: RestToRest | None = None


SCENARIOS = [
    # The paper's regulation from x(0) = (0.1, 0, 0, 0): measured once the loop has settled.
    Scenario("regulation", stop_time=10.0, window=(5.0, 10.0), plant=PLANT),
    # From rest at 0, the package's rest-to-rest move 0 -> 1 rad in 2 s from t = 0.5 s, then the hold:
    # measured over the move and the hold.
    Scenario("tracking", stop_time=6.0, window=(0.5, 6.0), plant=(*PLANT, ("theta1_start", 0.0)),
             reference=RestToRest(r0=0.0, r1=1.0, start=0.5, duration=2.0)),
]


@dataclass(frozen=True)
class Task:
    """One run: its position in the grid and its noise seed."""

    index: int
    scenario: str
    sensor: str
    eps: float
    seed: int


def tasks(seed: int) -> list[Task]:
    """Every (scenario, sensor, eps). One noise seed per (scenario, sensor), the same for every eps:
    the eps are compared on the same noise (common random numbers), and the seeds follow from
    ``seed`` alone."""
    out = []
    for i, scenario in enumerate(SCENARIOS):
        for j, sensor in enumerate(SENSORS):
            noise_seed = seed * 1000 + i * 100 + j
            for eps in EPS:
                out.append(Task(len(out), scenario.name, sensor.name, eps, noise_seed))
    return out


def scenario(name: str) -> Scenario:
    return next(s for s in SCENARIOS if s.name == name)


def sensor(name: str) -> Sensor:
    return next(s for s in SENSORS if s.name == name)
