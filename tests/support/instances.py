"""What the test wrappers of the FMUs share (plant_io.Plant, controller_io.Controller, sensor_io.Sensor): an
instantiated FMU2Slave with access by variable name and its log messages, and the factory behind the
make_plant / make_controller / make_sensor fixtures of conftest.py."""

import itertools
from ctypes import c_double, c_int, c_uint

import fmpy
import numpy as np
from fmpy.fmi2 import FMU2Slave

# Each FMU by the prefix of its fixtures (plant_fmu, make_plant, ...) -> its model identifier.
MODELS = {"plant": "FlexibleJointPlant", "controller": "SmcHgoController", "sensor": "EncoderSensor"}
_numbers = {}  # instance-name prefix -> its counter


def set_input_derivatives(fmu, vr, derivatives):
    """Set der^k(vr) = derivatives[k-1] for k = 1..len(derivatives) (FMI 2.0 values, not / k!)."""
    n = len(derivatives)
    vrs = (c_uint * n)(*([vr] * n))
    orders = (c_int * n)(*range(1, n + 1))
    values = (c_double * n)(*derivatives)
    fmu.fmi2SetRealInputDerivatives(fmu.component, vrs, n, orders, values)


class Instance:
    """An FMU2Slave with its variables and value references looked up by name from its model description."""

    def __init__(self, fmu, model_description, log_sink):
        self.fmu = fmu
        self.name = fmu.instanceName
        self.var = {v.name: v for v in model_description.modelVariables}
        self.vr = {n: v.valueReference for n, v in self.var.items()}
        self._log_sink = log_sink

    def log(self, status=None):
        return self._log_sink.of(self.name, status)

    def get(self, *names):
        """Values of Real variables, as a numpy array."""
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def set_input_derivatives(self, name, derivatives):
        set_input_derivatives(self.fmu, self.vr[name], derivatives)


def instances(md, unzip_dir, log_sink, wrap, prefix):
    """Generator for a fixture: yields make(guid=None, name=None, logging_on=True) -> wrap(FMU2Slave, md,
    log_sink), each instance named name or PREFIX<n> (unique in the session, used to find its messages
    in the log); at teardown every instance made is terminated (where allowed) and freed."""
    numbers = _numbers.setdefault(prefix, itertools.count(1))
    created = []

    def make(guid=None, name=None, logging_on=True):
        fmu = FMU2Slave(guid=md.guid if guid is None else guid,
                        modelIdentifier=md.coSimulation.modelIdentifier,
                        unzipDirectory=str(unzip_dir),
                        instanceName=name or f"{prefix}{next(numbers)}")
        try:
            fmu.instantiate(callbacks=log_sink.callbacks, loggingOn=logging_on)
        except Exception:
            fmu.freeLibrary()
            raise
        instance = wrap(fmu, md, log_sink)
        created.append(instance)
        return instance

    yield make

    for instance in reversed(created):
        try:
            instance.fmu.terminate()
        except fmpy.fmi1.FMICallException:
            pass  # e.g. never initialized, or still in initialization mode after a refused exit
        instance.fmu.freeInstance()
