"""Twin instances for the bad-call tests of each FMU: two instances with the same history, one of which
then gets refused calls; it must evolve bit for bit like its twin afterwards (refused = no effect)."""

import math

import controller_io
import plant_io
import sensor_io


class Twins:
    """What the twins of each FMU share: the pair made and started alike (start(), then one step of H
    from 0), and the check that they stay the same (values()) over STEPS more steps, each with the
    inputs of drive()."""

    STEPS = 3

    @classmethod
    def values(cls, x):
        return list(x.get(*cls.outputs))

    @classmethod
    def pair(cls, make, **start):
        pair = [make(), make()]
        for x in pair:
            cls.start(x, **start)
            x.step(0.0, cls.H)
        return pair

    @classmethod
    def assert_same(cls, x, twin, t, steps=None):
        assert cls.values(x) == cls.values(twin)
        for _ in range(cls.STEPS if steps is None else steps):
            for y in (x, twin):
                cls.drive(y, t)
                y.step(t, cls.H)
            t += cls.H
            assert cls.values(x) == cls.values(twin), f"diverged at t = {t}"


class PlantTwins(Twins):
    """Initialized with d_amplitude = 0.02, inputs set, one step of H taken: at t = H."""

    H = 0.01
    outputs = plant_io.OUTPUTS
    # For the calls with one valid and one unknown value reference: an output to read, and an input
    # with a value to try and the value the twins' history left in it.
    output, input, trial, value = "theta1", "tau", 0.5, 0.05

    @staticmethod
    def start(p):
        p.initialize(d_amplitude=0.02)
        p.set(tau=0.05, tau_d=-0.01)

    @staticmethod
    def drive(p, t):
        p.set(tau=0.03 * math.sin(t), tau_d=0.0)


def y_at(t):
    """A smooth measured link angle to feed the controller's observer."""
    return 0.1 * math.cos(3.0 * t)


class ControllerTwins(Twins):
    """Initialized (output feedback unless told) with y = y_at(0), one step of H taken: at t = H."""

    H = 1e-3
    outputs = controller_io.OUTPUTS
    read_back = controller_io.OUTPUTS + ("beta", "b")
    output, input, trial, value = "u", "y", 0.7, y_at(0.0)

    @staticmethod
    def start(c, **start):
        c.initialize(**{"y": y_at(0.0), **start})

    @classmethod
    def values(cls, c):
        return list(c.get(*cls.read_back))

    @staticmethod
    def drive(c, t):
        c.set(y=y_at(t), xi1=0.01 * t)


def theta_at(t):
    """A link angle to feed the encoder."""
    return 0.4 * math.sin(5.0 * t) - 0.1


class SensorTwins(Twins):
    """Initialized with quantization and noise on, theta = theta_at(0), one step of H taken: at t = H
    (H is shorter than the sample period, so the twins also hold a sample between steps)."""

    H = 4e-4
    STEPS = 6
    START = {"counts_per_rev": 1024, "noise_std": 1e-3, "noise_seed": 9}
    outputs = sensor_io.OUTPUTS
    output, input, trial, value = "theta_measured", "theta", 0.7, theta_at(0.0)

    @classmethod
    def start(cls, s):
        s.initialize(**{"theta": theta_at(0.0), **cls.START})

    @staticmethod
    def drive(s, t):
        s.set(theta=theta_at(t))


TWINS = {"plant": PlantTwins, "controller": ControllerTwins, "sensor": SensorTwins}
