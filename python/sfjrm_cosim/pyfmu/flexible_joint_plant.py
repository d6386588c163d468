"""FlexibleJointPlant written as a PythonFMU: what a user might write instead of the Rust FMU.

The same variables as the master uses from `modelDescription/FlexibleJointPlant.xml` (names,
causality, variability, start values), the same equations (eqs 3-6, the normal form eqs 12-15, the
disturbance d = tau_d + d_amplitude sin(d_frequency t)) and the same integrator: each doStep is split
into equal RK4 substeps no longer than max_step. Inputs are held over a step (no input derivatives).
Plain Python floats and `math`, the fastest way to write a 4-state RK4 in pure Python.

Packed by `pythonfmu build` (see `python/sfjrm_cosim/pyfmu/build.py`); the model identifier is
`FlexibleJointPlantPy`, so that it can be loaded beside the Rust FMU.
"""

import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status

PARAMETERS = {
    "M": 1.0, "L": 1.0, "g": 9.8, "K": 0.3, "I": 0.5, "J": 0.008,
    "theta1_start": 0.1, "omega1_start": 0.0, "theta2_start": 0.0, "omega2_start": 0.0,
}
TUNABLE = {"d_amplitude": 0.0, "d_frequency": 2.0}
MAX_STEP = 1e-3
INPUTS = {"tau": 0.0, "tau_d": 0.0}
STATE_OUTPUTS = ("theta1", "omega1", "theta2", "omega2", "xi1", "xi2", "xi3", "xi4")


class FlexibleJointPlantPy(Fmi2Slave):
    description = "Single-link flexible-joint robot manipulator (eqs 3-6), pure Python"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name, start in PARAMETERS.items():
            setattr(self, name, start)
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.fixed))
        for name, start in TUNABLE.items():
            setattr(self, name, start)
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.tunable))
        self.max_step = MAX_STEP
        self.register_variable(Real("max_step", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed))
        for name, start in INPUTS.items():
            setattr(self, name, start)
            self.register_variable(Real(name, causality=Fmi2Causality.input,
                                        variability=Fmi2Variability.continuous))
        self.time = 0.0
        self.z = None
        self.update_outputs()
        for name in STATE_OUTPUTS:
            self.register_variable(Real(name, causality=Fmi2Causality.output,
                                        variability=Fmi2Variability.continuous))
        # d depends directly on the input tau_d: computed when read.
        self.register_variable(Real("d", causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                                    getter=lambda: self.disturbance(self.time)))

    def setup_experiment(self, start_time, stop_time, tolerance):
        self.time = start_time

    def exit_initialization_mode(self):
        self.z = (self.theta1_start, self.omega1_start, self.theta2_start, self.omega2_start)
        self.update_outputs()

    def state(self):
        if self.z is None:  # before initialization the outputs follow the start values
            return (self.theta1_start, self.omega1_start, self.theta2_start, self.omega2_start)
        return self.z

    def update_outputs(self):
        theta1, omega1, theta2, omega2 = self.state()
        a = self.M * self.g * self.L / self.I
        k_i = self.K / self.I
        self.theta1, self.omega1, self.theta2, self.omega2 = theta1, omega1, theta2, omega2
        self.xi1 = theta1
        self.xi2 = omega1
        self.xi3 = -a * math.sin(theta1) - k_i * (theta1 - theta2)
        self.xi4 = -a * math.cos(theta1) * omega1 - k_i * (omega1 - omega2)

    def disturbance(self, t):
        return self.tau_d + self.d_amplitude * math.sin(self.d_frequency * t)

    def rhs(self, t, z):
        """Eqs 3-6 with the torque tau + d(t) at the motor shaft."""
        theta1, omega1, theta2, omega2 = z
        spring = theta1 - theta2
        torque = self.tau + self.disturbance(t)
        return (
            omega1,
            -(self.M * self.g * self.L / self.I) * math.sin(theta1) - self.K / self.I * spring,
            omega2,
            self.K / self.J * spring + torque / self.J,
        )

    def do_step(self, current_time, step_size):
        n = max(1, math.ceil(step_size / self.max_step - 1e-9))
        dt = step_size / n
        z = self.state()
        for k in range(n):
            t = current_time + k * dt
            k1 = self.rhs(t, z)
            k2 = self.rhs(t + dt / 2, [x + dt / 2 * k for x, k in zip(z, k1)])
            k3 = self.rhs(t + dt / 2, [x + dt / 2 * k for x, k in zip(z, k2)])
            k4 = self.rhs(t + dt, [x + dt * k for x, k in zip(z, k3)])
            z = tuple(x + dt / 6 * (a + 2 * b + 2 * c + d) for x, a, b, c, d in zip(z, k1, k2, k3, k4))
        if not all(math.isfinite(x) for x in z):
            self.log(f"the state became non-finite: {z}", Fmi2Status.error)
            return False
        self.z = z
        self.time = current_time + step_size
        self.update_outputs()
        return True
