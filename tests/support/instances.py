"""What the test wrappers of the FMUs share (plant_io.Plant, controller_io.Controller, sensor_io.Sensor): an
instantiated FMU2Slave with access by variable name and its log messages (Instance; TypedInstance for the
FMUs whose variables are not all Real), and the factory behind the make_plant / make_controller /
make_sensor fixtures of conftest.py."""

import itertools
from ctypes import c_double, c_int, c_uint

import fmpy
import numpy as np
from fmpy.fmi2 import FMU2Slave, fmi2True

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


class TypedInstance(Instance):
    """An Instance whose variables have several types, each set with the setter of its type; the
    experiment set up and the steps taken through the raw calls (controller_io, sensor_io)."""

    def type_of(self, name):
        return self.var[name].type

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
