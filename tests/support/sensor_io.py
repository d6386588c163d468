"""Access to instantiated EncoderSensor FMU2Slaves by variable name (the fixtures sensor_fmu, sensor_md,
make_sensor, sensor ... are in conftest.py), and the sensor's reading written from the interface spec."""

import math
from fractions import Fraction

from instances import TypedInstance

OUTPUTS = ("theta_measured",)


def quantum(counts_per_rev):
    return 2.0 * math.pi / counts_per_rev


def quantized(theta, counts_per_rev):
    """q floor(theta / q) as the spec defines it, with the floor taken in exact rational arithmetic: the
    largest integer n whose double-precision product n q is <= theta (so theta = n q reads n q)."""
    if counts_per_rev == 0:
        return theta
    q = quantum(counts_per_rev)
    n = math.floor(Fraction(theta) / Fraction(q))
    return max(m * q for m in (n - 1, n, n + 1) if m * q <= theta)


class Sensor(TypedInstance):
    """Integer parameters counts_per_rev and noise_seed, Real ones otherwise: each set with the setter of
    its type."""

    def read(self, theta):
        """The master's Gauss-Seidel order at a communication point: set theta, read theta_measured."""
        self.fmu.setReal([self.vr["theta"]], [theta])
        return self.fmu.getReal([self.vr["theta_measured"]])[0]
