"""Thin access layer over an instantiated FlexibleJointPlant FMU2Slave, by variable name."""

from ctypes import c_double, c_int, c_uint

import numpy as np

STATE = ("theta1", "omega1", "theta2", "omega2")
XI = ("xi1", "xi2", "xi3", "xi4")
OUTPUTS = STATE + XI + ("d",)


def set_input_derivatives(fmu, vr, derivatives):
    """Set der^k(vr) = derivatives[k-1] for k = 1..len(derivatives) (FMI 2.0 values, not / k!)."""
    n = len(derivatives)
    vrs = (c_uint * n)(*([vr] * n))
    orders = (c_int * n)(*range(1, n + 1))
    values = (c_double * n)(*derivatives)
    fmu.fmi2SetRealInputDerivatives(fmu.component, vrs, n, orders, values)


class Plant:
    """An FMU2Slave with value references looked up by name from its model description."""

    def __init__(self, fmu, model_description, log_sink):
        self.fmu = fmu
        self.name = fmu.instanceName
        self.vr = {v.name: v.valueReference for v in model_description.modelVariables}
        self._log_sink = log_sink

    def log(self, status=None):
        return self._log_sink.of(self.name, status)

    def get(self, *names):
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def set(self, **values):
        self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def set_input_derivatives(self, name, derivatives):
        set_input_derivatives(self.fmu, self.vr[name], derivatives)

    def initialize(self, start_time=0.0, **start_values):
        self.fmu.setupExperiment(startTime=start_time)
        if start_values:
            self.set(**start_values)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def step(self, t, h):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

