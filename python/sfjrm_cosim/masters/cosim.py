"""The co-simulation master: FlexibleJointPlant and SmcHgoController connected as the spec says,
stepped by fmpy's FMU2Slave at fixed or listed communication steps, optionally with an
EncoderSensor between the plant's theta1 and the controller's y, and a reference to track.

At each communication point t: read the plant's outputs (and, optionally, the derivatives of theta1
of orders 1..3); with a sensor, set its theta and read its theta_measured; set the controller's y
(theta1 or the measurement, and its input derivatives) and, in state feedback, xi1..xi4, and the
reference r(t) and its derivatives; read u and set the plant's tau; record; then doStep every FMU
over [t, t + h]. This is the Gauss-Seidel order plant -> (sensor ->) controller -> plant that the
spec describes; the plant has no direct feedthrough, so without a sensor it is also what a Jacobi
master computes with the same values.
"""

from __future__ import annotations

import shutil
import tempfile
from ctypes import c_double, c_uint32
from functools import partial
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from sfjrm_cosim.trajectory import INPUTS as REFERENCE_INPUTS

from sfjrm_cosim.masters.case import COLUMNS, CONTROLLER_OUTPUTS, PLANT_OUTPUTS, XI, Case


class Fmi3Slave:
    """fmpy's FMU3Slave under the FMI 2.0 names the loop calls: getReal is fmi3GetFloat64, and the
    experiment's times, which FMI 2.0 passes to fmi2SetupExperiment, go to
    fmi3EnterInitializationMode."""

    def __init__(self, md, unzip_dir: str, name: str):
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzip_dir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.experiment = {}

    def setupExperiment(self, startTime, stopTime):
        self.experiment = dict(startTime=startTime, stopTime=stopTime)

    def enterInitializationMode(self):
        self.fmu.enterInitializationMode(**self.experiment)

    def exitInitializationMode(self):
        self.fmu.exitInitializationMode()

    def getReal(self, vr):
        return self.fmu.getFloat64(vr)

    def setReal(self, vr, values):
        self.fmu.setFloat64(vr, values)

    def setBoolean(self, vr, values):
        self.fmu.setBoolean(vr, values)

    def setInteger(self, vr, values):
        self.fmu.setInt32(vr, values)

    def doStep(self, currentCommunicationPoint, communicationStepSize):
        event, terminate, early, last = self.fmu.doStep(currentCommunicationPoint, communicationStepSize)
        if event or terminate or early:
            raise RuntimeError(f"fmi3DoStep at t = {currentCommunicationPoint}: eventHandlingNeeded = {event}, "
                               f"terminateSimulation = {terminate}, earlyReturn = {early}, which this master "
                               "does not handle")

    def terminate(self):
        self.fmu.terminate()

    def freeInstance(self):
        self.fmu.freeInstance()


# FMI 3.0's type names as FMI 2.0's, for Unit.set.
FMI2_TYPE = {"Float64": "Real", "Int32": "Integer"}


class Unit:
    """One FMU, extracted and instantiated, with access by variable name: FMI 2.0 or FMI 3.0, as its
    model description says (``fmi``). ``logger``: fmi2CallbackFunctions for an FMI 2.0 archive (an
    FMI 3.0 one logs through fmpy's default)."""

    def __init__(self, fmu: Path, name: str, logger=None):
        self.md = read_model_description(str(fmu))
        self.fmi = 3 if self.md.fmiVersion.startswith("3") else 2
        self.dir = extract(str(fmu), tempfile.mkdtemp(prefix=f"{name}_"))
        self.vars = {v.name: v for v in self.md.modelVariables}
        if self.fmi == 3:
            for v in self.vars.values():
                v.type = FMI2_TYPE.get(v.type, v.type)
            self.slave = Fmi3Slave(self.md, self.dir, name)
            return
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate(**({"callbacks": logger} if logger else {}))

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def set(self, values: dict):
        for name, value in values.items():
            var = self.vars[name]
            if var.type == "Boolean":
                self.slave.setBoolean([var.valueReference], [bool(value)])
            elif var.type == "Integer":
                self.slave.setInteger([var.valueReference], [int(value)])
            else:
                self.slave.setReal([var.valueReference], [float(value)])

    def _bound_call(self, names, fmi2_function, fmi3_function):
        """(values, call): a ctypes buffer for the Float64 (Real) variables ``names`` and fmpy's function
        (its status checked by fmpy) bound to the instance, their value references and that buffer, the
        arrays made once instead of at every call as fmpy's getReal/setReal make them."""
        n = len(names)
        refs, values = (c_uint32 * n)(*self.vr(names)), (c_double * n)()
        if self.fmi == 3:
            return values, partial(getattr(self.slave.fmu, fmi3_function), self.slave.fmu.component, refs, n, values, n)
        return values, partial(getattr(self.slave, fmi2_function), self.slave.component, refs, n, values)

    def reader(self, names):
        """A function that returns the current values of ``names`` (fmi2GetReal or fmi3GetFloat64) in one
        buffer, reused by every call: read it before the next one."""
        values, get = self._bound_call(names, "fmi2GetReal", "fmi3GetFloat64")

        def read():
            get()
            return values
        return read

    def writer(self, names):
        """A function that sets ``names`` to a sequence of as many values (fmi2SetReal or fmi3SetFloat64)."""
        values, put = self._bound_call(names, "fmi2SetReal", "fmi3SetFloat64")

        def write(new):
            values[:] = new
            put()
        return write

    def close(self):
        release(self.slave, self.dir)


def release(fmu, unzip_dir: str):
    """Terminate the instance ``fmu`` (where it is allowed), free it and remove its extracted archive."""
    try:
        fmu.terminate()
    except Exception:  # noqa: BLE001 - terminate is refused after an error; free anyway
        pass
    fmu.freeInstance()
    shutil.rmtree(unzip_dir, ignore_errors=True)


def cosimulate(case: Case, logger=None) -> np.ndarray:
    """Run the closed loop; returns a structured array with one row per communication point.
    ``logger``: fmi2CallbackFunctions for every instance (e.g. ``fmu_log.sink().callbacks``; the
    native master keeps the messages itself and attaches them to its error)."""
    if case.master == "native":
        from sfjrm_cosim.masters import native
        return native.cosimulate(case)
    units = [Unit(case.plant_fmu, "plant", logger), Unit(case.controller_fmu, "controller", logger)]
    try:
        if case.sensor is not None:
            units.append(Unit(case.sensor_fmu, "sensor", logger))
        return run_units(case, *units)
    finally:
        for unit in units:
            unit.close()


def run_units(case: Case, plant: Unit, ctrl: Unit, sensor: Unit | None = None) -> np.ndarray:
    """The loop of `cosimulate` on instantiated units (set up, initialized, stepped; not freed)."""
    steps = case.steps()
    stop = float(case.times()[-1])
    ctrl_values = {"output_feedback": case.output_feedback, **case.ctrl}
    units = [(plant, case.plant), (ctrl, ctrl_values)]
    if sensor is not None:
        units.append((sensor, case.sensor))
    for unit, values in units:
        unit.slave.setupExperiment(startTime=0.0, stopTime=stop * (1 + 1e-12) + 1e-12)
        unit.set(values)
        unit.slave.enterInitializationMode()

    plant_outputs, ctrl_outputs = plant.reader(PLANT_OUTPUTS), ctrl.reader(CONTROLLER_OUTPUTS)
    set_y, set_xi, set_tau = ctrl.writer(["y"]), ctrl.writer(XI), plant.writer(["tau"])
    set_ref = ctrl.writer(REFERENCE_INPUTS)
    vr_theta1 = plant.vr(["theta1"]) * 3
    vr_y3 = ctrl.vr(["y"]) * 3
    xi_index = [PLANT_OUTPUTS.index(n) for n in XI]
    orders = [1, 2, 3]
    if sensor is not None:
        set_theta, measured = sensor.writer(["theta"]), sensor.reader(["theta_measured"])

    def measure(theta1):
        """y as the controller gets it: theta1, or the sensor's reading of it now."""
        if sensor is None:
            return theta1
        set_theta([theta1])
        return measured()[0]

    def set_reference(t):
        r = case.reference.at(t) if case.reference is not None else None
        if r is not None:
            set_ref(r)
        return 0.0 if r is None else r[0]

    rows = np.empty((len(steps) + 1, len(COLUMNS)))
    n_p, n_c = len(PLANT_OUTPUTS), len(CONTROLLER_OUTPUTS)

    def exchange(t, k):
        """Plant outputs -> (sensor ->) controller inputs -> u -> plant input; record row k."""
        p = plant_outputs()
        zero = case.inputs_start_at_zero and k == 0
        p_in = np.zeros(n_p) if zero else p
        y = measure(p_in[0])
        set_y([y])
        if case.derivatives and not zero:
            ctrl.slave.setRealInputDerivatives(vr_y3, orders, plant.slave.getRealOutputDerivatives(vr_theta1, orders))
        if not case.output_feedback:
            set_xi([p_in[i] for i in xi_index])
        r = set_reference(t)
        c = ctrl_outputs()
        set_tau([0.0 if zero else c[0]])
        rows[k, 0] = t
        rows[k, 1 : 1 + n_p] = p
        rows[k, 1 + n_p : 1 + n_p + n_c] = c
        rows[k, -2:] = (r, y)

    plant.slave.exitInitializationMode()
    # The controller reads y (and xi) before it leaves initialization: observer_init_from_y uses it.
    p0 = list(plant_outputs())
    if case.inputs_start_at_zero:
        p0 = np.zeros(n_p)
    if sensor is not None:
        set_theta([p0[0]])
        sensor.slave.exitInitializationMode()
    set_y([measure(p0[0])])
    if not case.output_feedback:
        set_xi([p0[i] for i in xi_index])
    set_reference(0.0)
    ctrl.slave.exitInitializationMode()

    times = case.times()
    stepped = [plant, ctrl] + ([sensor] if sensor is not None else [])
    for k, h in enumerate(steps):
        exchange(times[k], k)
        for unit in stepped:
            unit.slave.doStep(currentCommunicationPoint=times[k], communicationStepSize=h)
    # The last row: outputs at the stop time (u as the controller computes it there).
    exchange(times[-1], len(steps))
    return np.rec.fromarrays(rows.T, names=COLUMNS)


def write_csv(path: Path, result: np.ndarray):
    """Every connected and monitored variable, one row per communication point."""
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, np.column_stack([result[c] for c in result.dtype.names]), delimiter=",",
               header=",".join(result.dtype.names), comments="", fmt="%.17g")
