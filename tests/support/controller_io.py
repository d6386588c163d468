"""Access to instantiated SmcHgoController FMU2Slaves by variable name (the fixtures controller_fmu,
controller_md, make_controller, controller ... are in conftest.py), and the spec's control law."""

import math

from instances import TypedInstance

XI = ("xi1", "xi2", "xi3", "xi4")
XI_HAT = ("xi_hat1", "xi_hat2", "xi_hat3", "xi_hat4")
OUTPUTS = ("u", "u_smc", "s") + XI_HAT


def nominal_u(xi, c=(6.0, 11.0, 6.0), beta=15.0, phi=0.05, u_max=10.0, M=1.0, L=1.0, g=9.8, K=0.3, I=0.5, J=0.008):
    """Eq 28 with eq 21, sat(s/phi) and the clamp, written from the spec (defaults = the spec's starts)."""
    x1, x2, x3, x4 = xi
    a = M * g * L / I
    F = -a * math.sin(x1) * (K / J - x2 ** 2) - (K / I + K / J + a * math.cos(x1)) * x3
    b = K / (I * J)
    s = c[0] * x1 + c[1] * x2 + c[2] * x3 + x4
    sw = max(-1.0, min(1.0, s / phi))
    u_smc = (-c[0] * x2 - c[1] * x3 - c[2] * x4 - F - beta * sw) / b
    return max(-u_max, min(u_max, u_smc)), u_smc, s


class Controller(TypedInstance):
    """The controller's variables have three types: each is read and set with the accessor of its type."""

    def value(self, name):
        """One variable of any type, read with the getter of its type."""
        kind = self.type_of(name)
        if kind == "Boolean":
            return bool(self.fmu.getBoolean([self.vr[name]])[0])
        if kind == "Integer":
            return self.fmu.getInteger([self.vr[name]])[0]
        return self.fmu.getReal([self.vr[name]])[0]
