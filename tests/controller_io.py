"""Access to instantiated SmcHgoController FMU2Slaves by variable name, and pytest fixtures for them.

Test modules import the fixtures they use (``from controller_io import controller_fmu, ...``); the
instances log through the process-wide sink of fmu_log, like the plant's.
"""

import itertools
import math
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2True

from sfjrm_cosim import fmu_log
from plant_io import set_input_derivatives

CONTROLLER_FMU = "SmcHgoController.fmu"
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


class Controller:
    """An FMU2Slave with value references and types looked up by name from its model description."""

    def __init__(self, fmu, model_description, log_sink):
        self.fmu = fmu
        self.name = fmu.instanceName
        self.var = {v.name: v for v in model_description.modelVariables}
        self.vr = {n: v.valueReference for n, v in self.var.items()}
        self._log_sink = log_sink

    def log(self, status=None):
        return self._log_sink.of(self.name, status)

    def type_of(self, name):
        return self.var[name].type

    def get(self, *names):
        """Values of Real variables, as a numpy array."""
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def value(self, name):
        """One variable of any type, read with the getter of its type."""
        kind = self.type_of(name)
        if kind == "Boolean":
            return bool(self.fmu.getBoolean([self.vr[name]])[0])
        if kind == "Integer":
            return self.fmu.getInteger([self.vr[name]])[0]
        return self.fmu.getReal([self.vr[name]])[0]

    def set(self, **values):
        """Set variables of any type, each with the setter of its type (one call per variable)."""
        for name, value in values.items():
            kind = self.type_of(name)
            if kind == "Boolean":
                self.fmu.setBoolean([self.vr[name]], [bool(value)])
            elif kind == "Integer":
                self.fmu.setInteger([self.vr[name]], [int(value)])
            else:
                self.fmu.setReal([self.vr[name]], [float(value)])

    def set_input_derivatives(self, name, derivatives):
        set_input_derivatives(self.fmu, self.vr[name], derivatives)

    def setup(self, start_time=0.0, **start_values):
        """setupExperiment, start values, enterInitializationMode: the instance is left in initialization mode."""
        self.fmu.setupExperiment(startTime=start_time)
        self.set(**start_values)
        self.fmu.enterInitializationMode()

    def initialize(self, start_time=0.0, **start_values):
        self.setup(start_time, **start_values)
        self.fmu.exitInitializationMode()

    def step(self, t, h):
        """doStep; returns the status (fmi2OK or fmi2Warning; worse raises FMICallException)."""
        return self.fmu.fmi2DoStep(self.fmu.component, t, h, fmi2True)


@pytest.fixture(scope="session")
def controller_fmu(request):
    path = Path(request.config.getoption("--dist-dir")).resolve() / CONTROLLER_FMU
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo xtask dist` first", pytrace=False)
    return path


@pytest.fixture(scope="session")
def controller_md(controller_fmu):
    return fmpy.read_model_description(str(controller_fmu))


@pytest.fixture(scope="session")
def controller_dir(controller_fmu, tmp_path_factory):
    return Path(fmpy.extract(str(controller_fmu), str(tmp_path_factory.mktemp("controller_fmu"))))


_instance_numbers = itertools.count(1)


@pytest.fixture
def make_controller(controller_md, controller_dir):
    """Factory of instantiated controllers whose log messages are captured (all categories on).

    make_controller(name=None) -> Controller; every instance is terminated and freed at teardown.
    """
    sink = fmu_log.sink()
    created = []

    def make(name=None):
        fmu = FMU2Slave(guid=controller_md.guid,
                        modelIdentifier=controller_md.coSimulation.modelIdentifier,
                        unzipDirectory=str(controller_dir),
                        instanceName=name or f"controller{next(_instance_numbers)}")
        try:
            fmu.instantiate(callbacks=sink.callbacks, loggingOn=True)
        except Exception:
            fmu.freeLibrary()
            raise
        controller = Controller(fmu, controller_md, sink)
        created.append(controller)
        return controller

    yield make

    for controller in reversed(created):
        try:
            controller.fmu.terminate()
        except FMICallException:
            pass  # e.g. still in initialization mode after a refused exit
        controller.fmu.freeInstance()


@pytest.fixture
def controller(make_controller):
    return make_controller()
