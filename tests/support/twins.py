"""Twin instances for the bad-call tests of each FMU: two instances with the same history, one of which
then gets refused calls; it must evolve bit for bit like its twin afterwards (refused = no effect)."""

import math

import controller_io
import plant_io
import sensor_io


class PlantTwins:
    """Initialized with d_amplitude = 0.02, inputs set, one step of H taken: at t = H."""

    H = 0.01
    outputs = plant_io.OUTPUTS
    # For the calls with one valid and one unknown value reference: an output to read, and an input
    # with a value to try and the value the twins' history left in it.
    output, input, trial, value = "theta1", "tau", 0.5, 0.05

    @classmethod
    def pair(cls, make_plant):
        pair = [make_plant(), make_plant()]
        for p in pair:
            p.initialize(d_amplitude=0.02)
            p.set(tau=0.05, tau_d=-0.01)
            p.step(0.0, cls.H)
        return pair

    @classmethod
    def assert_same(cls, plant, twin, t, steps=3):
        assert list(plant.get(*cls.outputs)) == list(twin.get(*cls.outputs))
        for _ in range(steps):
            for p in (plant, twin):
                p.set(tau=0.03 * math.sin(t), tau_d=0.0)
                p.step(t, cls.H)
            t += cls.H
            assert list(plant.get(*cls.outputs)) == list(twin.get(*cls.outputs)), f"diverged at t = {t}"


def y_at(t):
    """A smooth measured link angle to feed the controller's observer."""
    return 0.1 * math.cos(3.0 * t)


class ControllerTwins:
    """Initialized (output feedback unless told) with y = y_at(0), one step of H taken: at t = H."""

    H = 1e-3
    outputs = controller_io.OUTPUTS
    read_back = controller_io.OUTPUTS + ("beta", "b")
    output, input, trial, value = "u", "y", 0.7, y_at(0.0)

    @classmethod
    def pair(cls, make_controller, **start):
        pair = [make_controller(), make_controller()]
        for c in pair:
            c.initialize(**{"y": y_at(0.0), **start})
            c.step(0.0, cls.H)
        return pair

    @classmethod
    def values(cls, c):
        return list(c.get(*cls.read_back))

    @classmethod
    def assert_same(cls, c, twin, t, steps=3):
        assert cls.values(c) == cls.values(twin)
        for _ in range(steps):
            for x in (c, twin):
                x.set(y=y_at(t), xi1=0.01 * t)
                x.step(t, cls.H)
            t += cls.H
            assert cls.values(c) == cls.values(twin), f"diverged at t = {t}"


def theta_at(t):
    """A link angle to feed the encoder."""
    return 0.4 * math.sin(5.0 * t) - 0.1


class SensorTwins:
    """Initialized with quantization and noise on, theta = theta_at(0), one step of H taken: at t = H
    (H is shorter than the sample period, so the twins also hold a sample between steps)."""

    H = 4e-4
    START = {"counts_per_rev": 1024, "noise_std": 1e-3, "noise_seed": 9}
    outputs = sensor_io.OUTPUTS
    output, input, trial, value = "theta_measured", "theta", 0.7, theta_at(0.0)

    @classmethod
    def pair(cls, make_sensor):
        pair = [make_sensor(), make_sensor()]
        for s in pair:
            s.initialize(**{"theta": theta_at(0.0), **cls.START})
            s.step(0.0, cls.H)
        return pair

    @classmethod
    def assert_same(cls, s, twin, t, steps=6):
        assert list(s.get(*cls.outputs)) == list(twin.get(*cls.outputs))
        for _ in range(steps):
            for x in (s, twin):
                x.set(theta=theta_at(t))
                x.step(t, cls.H)
            t += cls.H
            assert list(s.get(*cls.outputs)) == list(twin.get(*cls.outputs)), f"diverged at t = {t}"


TWINS = {"plant": PlantTwins, "controller": ControllerTwins, "sensor": SensorTwins}
