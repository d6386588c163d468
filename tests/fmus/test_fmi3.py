"""The FMI 3.0 archives dist/fmi3/<Model>.fmu against their FMI 2.0 twins and the standard.

- the description: fmpy's validation (schema and rules) is clean; its instantiation token is the
  UUID v5 of the description text, recomputed here; it has the FMI 2.0 description's variables with
  the same value references, types, causalities, variabilities, starts and units, derivatives named
  by value reference, plus `time` and one Float64 per event indicator;
- fmpy simulates each FMU alone in co-simulation and model exchange, with the FMI 2.0 archive's
  numbers bit for bit (fmpy runs the same loop and solver for both standards);
- the package's masters on the FMI 3.0 archives (`Case(fmi=3)`, `MECase(fmi=3)`) equal their FMI 2.0
  runs bit for bit: the co-simulated loop in output and state feedback at fixed and variable steps,
  tracking through the encoder, and the Model Exchange loop (the same solver steps and events);
- model exchange: the right-hand sides, event indicators and outputs of FMI 3.0 and FMI 2.0
  instances agree bit for bit at the same states, inputs and times, and the event indicators'
  variables read what fmi3GetEventIndicators gives;
- refused calls (wrong state, NULL pointers, unknown value references, counts that differ,
  non-finite values, what the FMU does not have) return fmi3Error with a message and leave the
  instance usable; an FMU state taken, serialized and restored continues bit for bit.
"""

import re
import shutil
import tempfile
import uuid
import zipfile
from xml.etree import ElementTree
from ctypes import byref, c_bool, c_double, c_int32, c_size_t, c_uint32
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu

from package_checks import fmutool_check
from sfjrm_cosim import descriptions
from sfjrm_cosim.masters import case, cosim
from sfjrm_cosim.masters.model_exchange import MECase, simulate
from sfjrm_cosim.trajectory import RestToRest

MODELS = ("FlexibleJointPlant", "SmcHgoController", "EncoderSensor")
OK, ERROR = 0, 3


@pytest.fixture(scope="module")
def dist(request):
    d = Path(request.config.getoption("--dist-dir")).resolve()
    for m in MODELS:
        for f in (d / f"{m}.fmu", d / "fmi3" / f"{m}.fmu"):
            if not f.is_file():
                pytest.fail(f"{f} does not exist: run `cargo xtask dist` first", pytrace=False)
    return d


def fmi3_fmu(dist, model):
    return dist / "fmi3" / f"{model}.fmu"


# --- the description ---------------------------------------------------------------------------


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validation_is_clean(dist, model):
    assert validate_fmu(str(fmi3_fmu(dist, model))) == []


@pytest.mark.parametrize("model", MODELS)
def test_fmutool_check_passes(dist, model):
    """fmu-manipulation-toolbox's conformity and semantic checks, on the FMI 3.0 rules."""
    code, out = fmutool_check(fmi3_fmu(dist, model))
    assert code == 0, out
    assert "This FMU seems to be compliant with FMI-3.0." in out, out
    assert "No semantic error against the FMI-3 standard." in out, out
    assert not [line for line in out.splitlines() if line.startswith(("ERROR", "CRITICAL"))], out


@pytest.mark.parametrize("model", MODELS)
def test_the_token_is_derived_from_the_description(dist, model):
    with zipfile.ZipFile(fmi3_fmu(dist, model)) as z:
        text = z.read("modelDescription.xml").decode()
        names = set(z.namelist())
    token = re.search(r'instantiationToken="(\{[0-9a-f-]{36}\})"', text).group(1)
    namespace = uuid.uuid5(uuid.NAMESPACE_DNS, "sfjrm.fmu.models")
    unfilled = text.replace(f'instantiationToken="{token}"', 'instantiationToken="@TOKEN@"')
    assert token == "{%s}" % uuid.uuid5(namespace, unfilled)
    md2 = read_model_description(str(dist / f"{model}.fmu"))
    assert token != md2.guid
    assert {"modelDescription.xml", "documentation/index.html", "terminalsAndIcons/icon.png"} <= names


@pytest.mark.parametrize("model", MODELS)
def test_the_fmi3_description_has_the_fmi2_variables(dist, model):
    md2 = read_model_description(str(dist / f"{model}.fmu"))
    md3 = read_model_description(str(fmi3_fmu(dist, model)))
    assert md3.fmiVersion == "3.0"
    v3 = {v.name: v for v in md3.modelVariables}
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    for v in md2.modelVariables:
        w = v3.pop(v.name)
        assert (w.valueReference, w.type, w.causality, w.variability) == (
            v.valueReference, types[v.type], v.causality, v.variability), v.name
        assert (w.start, w.unit, w.min, w.max, w.nominal) == (v.start, v.unit, v.min, v.max, v.nominal), v.name
        if v.derivative is not None:
            assert w.derivative.valueReference == v.derivative.valueReference, v.name
    n = md2.numberOfEventIndicators
    assert sorted(v3) == sorted(["time"] + [f"event_indicator_{k}" for k in range(1, n + 1)])
    assert v3["time"].causality == "independent"
    assert [u.variable.name for u in md3.eventIndicators] == [f"event_indicator_{k}" for k in range(1, n + 1)]
    vr2 = lambda unknowns: [(u.variable.valueReference, sorted(d.valueReference for d in u.dependencies or []))
                            for u in unknowns]
    assert vr2(md3.outputs) == vr2(md2.outputs)
    assert vr2(md3.derivatives) == vr2(md2.derivatives)
    assert vr2(md3.initialUnknowns) == vr2(md2.initialUnknowns)
    with zipfile.ZipFile(fmi3_fmu(dist, model)) as z:
        root = ElementTree.fromstring(z.read("modelDescription.xml"))
    cs, me = root.find("CoSimulation").attrib, root.find("ModelExchange").attrib
    for a in ("canGetAndSetFMUState", "canSerializeFMUState"):
        assert cs[a] == me[a] == "true", a
    assert cs["canHandleVariableCommunicationStepSize"] == "true"
    assert int(cs["maxOutputDerivativeOrder"]) == md2.coSimulation.maxOutputDerivativeOrder
    assert cs["providesIntermediateUpdate"] == cs["hasEventMode"] == me["needsCompletedIntegratorStep"] == "false"
    assert "canInterpolateInputs" not in cs  # FMI 3.0 has no input derivatives
    assert md3.defaultExperiment.stopTime == md2.defaultExperiment.stopTime


# --- each FMU alone ----------------------------------------------------------------------------


@pytest.mark.parametrize("model", MODELS)
def test_the_jobs_defaults_are_the_start_values_of_the_fmi3_archive(dist, model):
    """The package's defaults (read from modelDescription/) against what fmpy reads from the FMI 3.0
    archive, whose description build.rs generates: every parameter's start value, as its type."""
    md = read_model_description(str(fmi3_fmu(dist, model)))
    packed = {v.name: v.start for v in md.modelVariables if v.causality == "parameter" and v.start is not None}
    ours = descriptions.start_values(model)
    assert set(ours) == set(packed)
    for name, value in ours.items():
        if isinstance(value, bool):
            assert packed[name] in ("true", "false") and value == (packed[name] == "true"), name
        else:
            assert value == type(value)(packed[name]), name


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_fmpy_simulates_each_fmu_alone(dist, model, fmi_type):
    start = {"FlexibleJointPlant": {"tau_d": 0.1}, "SmcHgoController": {"y": 0.1},
             "EncoderSensor": {"theta": 0.3, "counts_per_rev": 100}}[model]
    kw = dict(fmi_type=fmi_type, stop_time=0.5, output_interval=1e-3, start_values=start)
    r3 = simulate_fmu(str(fmi3_fmu(dist, model)), **kw)
    r2 = simulate_fmu(str(dist / f"{model}.fmu"), **kw)
    assert r3.dtype.names == r2.dtype.names and len(r3) == len(r2) > 100
    assert any(np.any(r2[n] != 0) for n in r2.dtype.names[1:]), "the run should exercise the model"
    for n in r2.dtype.names:
        assert np.array_equal(r3[n], r2[n]), n


# --- the closed loop through the package's masters, FMI 3.0 against FMI 2.0 ----------------------


def fmus(dist):
    return dict(plant_fmu=dist / "FlexibleJointPlant.fmu", controller_fmu=dist / "SmcHgoController.fmu",
                sensor_fmu=dist / "EncoderSensor.fmu")


@pytest.mark.parametrize("output_feedback", [True, False], ids=["ofc", "sfc"])
@pytest.mark.parametrize("step", [1e-4, [1e-4, 3e-4, 2e-4]], ids=["fixed", "variable"])
def test_the_closed_loop_through_fmi3_equals_fmi2_bit_for_bit(dist, output_feedback, step):
    kw = dict(step=step, stop_time=0.6, output_feedback=output_feedback, ctrl={"observer_init_from_y": True},
              **fmus(dist))
    fmi2, fmi3 = cosim.cosimulate(case.Case(fmi=2, **kw)), cosim.cosimulate(case.Case(fmi=3, **kw))
    assert len(fmi3) == len(fmi2) > 2000
    assert np.max(np.abs(fmi2["u"])) > 0.1, "the loop should act"
    for name in fmi2.dtype.names:
        assert np.array_equal(fmi3[name], fmi2[name]), name


def test_tracking_through_the_encoder_in_fmi3_equals_fmi2_bit_for_bit(dist):
    """The three FMUs (plant -> encoder -> controller) with a reference, at 1 kHz."""
    kw = dict(step=1e-3, stop_time=3.0, plant={"theta1_start": 0.0}, reference=RestToRest(),
              sensor={"counts_per_rev": 4096, "noise_std": 1e-4}, ctrl={"eps": 0.1, "observer_init_from_y": True},
              **fmus(dist))
    fmi2, fmi3 = cosim.cosimulate(case.Case(fmi=2, **kw)), cosim.cosimulate(case.Case(fmi=3, **kw))
    assert np.max(np.abs(fmi2["theta1"])) > 0.9 and np.any(fmi2["y"] != fmi2["theta1"])
    for name in fmi2.dtype.names:
        assert np.array_equal(fmi3[name], fmi2[name]), name


@pytest.mark.parametrize("kw", [dict(output_feedback=False),
                                dict(ctrl={"eps": 0.01, "observer_init_from_y": True, "xi_hat_limit2": 1.25}),
                                dict(plant={"theta1_start": 0.0}, reference=RestToRest())],
                         ids=["sfc", "ofc-remedies", "tracking"])
def test_the_model_exchange_loop_through_fmi3_equals_fmi2_bit_for_bit(dist, kw):
    """sfjrm_cosim.masters.model_exchange on both standards: the same solver steps, events and outputs."""
    setting = dict(stop_time=3.0, plant_fmu=dist / "FlexibleJointPlant.fmu",
                   controller_fmu=dist / "SmcHgoController.fmu", **kw)
    (r2, s2), (r3, s3) = simulate(MECase(fmi=2, **setting)), simulate(MECase(fmi=3, **setting))
    assert (s3.steps, s3.rhs, s3.events) == (s2.steps, s2.rhs, s2.events) and s2.steps > 100
    for name in r2.dtype.names:
        assert np.array_equal(r3[name], r2[name]), name


def test_fmi3_refuses_input_derivatives_in_the_master(dist):
    with pytest.raises(ValueError, match="FMI 3.0 does not have"):
        case.Case(fmi=3, derivatives=True, **fmus(dist))
    assert case.fmi3_archive(dist / "fmi3" / "X.fmu") == dist / "fmi3" / "X.fmu"


# --- model exchange: the same right-hand side ----------------------------------------------------


def me_instance(dist, model, fmi):
    fmu = dist / ("fmi3" if fmi == 3 else "") / f"{model}.fmu"
    md = read_model_description(str(fmu))
    d = extract(str(fmu), tempfile.mkdtemp(prefix=f"me{fmi}_"))
    cls = FMU3Model if fmi == 3 else FMU2Model
    inst = cls(guid=md.guid, unzipDirectory=d, modelIdentifier=md.modelExchange.modelIdentifier,
               instanceName=f"me{fmi}")
    inst.instantiate()
    return inst, md, d


@pytest.mark.parametrize("model", ["FlexibleJointPlant", "SmcHgoController"])
def test_model_exchange_rhs_equals_fmi2_bit_for_bit(dist, model):
    (i2, md2, d2), (i3, md3, d3) = me_instance(dist, model, 2), me_instance(dist, model, 3)
    try:
        vr = {v.name: v.valueReference for v in md2.modelVariables}
        inputs = [v.name for v in md2.modelVariables if v.causality == "input"]
        outputs = [v.name for v in md2.modelVariables if v.causality == "output"]
        nx, nz = len(md2.derivatives), md2.numberOfEventIndicators
        i2.setupExperiment(startTime=0.0)
        i2.enterInitializationMode()
        i3.enterInitializationMode(startTime=0.0)
        for i in (i2, i3):
            i.exitInitializationMode()
        i2.newDiscreteStates()
        i3.updateDiscreteStates()
        i2.enterContinuousTimeMode()
        i3.enterContinuousTimeMode()
        n3 = c_size_t()
        i3.fmi3GetNumberOfContinuousStates(i3.component, byref(n3))
        assert n3.value == nx
        i3.fmi3GetNumberOfEventIndicators(i3.component, byref(n3))
        assert n3.value == nz
        rng = np.random.default_rng(14)
        scale = np.array([float(v.variable.derivative.nominal or 1.0) for v in md2.derivatives])
        for k in range(200):
            t = 0.01 * k
            x = (rng.standard_normal(nx) * scale * 0.3).astype(float)
            u = rng.standard_normal(len(inputs)) * 0.2
            results = []
            for i, get, set_ in ((i2, i2.getReal, i2.setReal), (i3, i3.getFloat64, i3.setFloat64)):
                i.setTime(t)
                i.setContinuousStates((c_double * nx)(*x), nx)
                set_([vr[n] for n in inputs], list(u))
                dx, z = (c_double * nx)(), (c_double * nz)()
                if i is i2:
                    i.getDerivatives(dx, nx)
                    i.getEventIndicators(z, nz)
                else:
                    i.getContinuousStateDerivatives(dx, nx)
                    i.getEventIndicators(z, nz)
                results.append((list(dx), list(z), get([vr[n] for n in outputs])))
            assert results[0] == results[1], f"point {k}"
            ind = i3.getFloat64([ev.variable.valueReference for ev in md3.eventIndicators])
            assert ind == results[1][1]
            assert i3.getFloat64([1000]) == [t]  # the time variable
            i2.completedIntegratorStep()
            i3.completedIntegratorStep()
    finally:
        for i, d in ((i2, d2), (i3, d3)):
            i.terminate()
            i.freeInstance()
            shutil.rmtree(d, ignore_errors=True)


# --- refusals and FMU states -------------------------------------------------------------------


class Logged:
    def __init__(self):
        self.messages = []

    def __call__(self, env, status, category, message):
        self.messages.append((status, message.decode()))

    def last(self):
        return self.messages[-1][1] if self.messages else ""


@pytest.fixture
def plant3(dist):
    fmu = fmi3_fmu(dist, "FlexibleJointPlant")
    md = read_model_description(str(fmu))
    d = extract(str(fmu), tempfile.mkdtemp(prefix="plant3_"))
    inst = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="FlexibleJointPlant", instanceName="p3")
    log = Logged()
    inst.instantiate(logMessage=log)
    yield inst, log, md
    inst.freeInstance()
    shutil.rmtree(d, ignore_errors=True)


def raw(inst, name):
    """The C function with fmpy's argument types, returning the status instead of raising."""
    return inst._functions[name]


def test_refusals_return_fmi3error_and_leave_the_instance_usable(plant3):
    inst, log, md = plant3
    c = inst.component
    vr = (c_uint32 * 1)(30)
    out = (c_double * 1)()
    flags = [c_bool() for _ in range(3)]
    last = c_double()
    step = lambda t, h: raw(inst, "fmi3DoStep")(c, t, h, True, *map(byref, flags), byref(last))

    assert step(0.0, 1e-3) == ERROR and 'fmi3DoStep: not allowed in state "instantiated"' in log.last()
    assert raw(inst, "fmi3ExitConfigurationMode")(c) == ERROR and "not allowed" in log.last()
    assert raw(inst, "fmi3EnterConfigurationMode")(c) == ERROR and "structural parameters" in log.last()
    assert raw(inst, "fmi3GetFloat32")(c, vr, 1, None, 1) == ERROR and "no Float32 variables" in log.last()
    inf = (c_double * 1)(float("inf"))
    assert raw(inst, "fmi3SetFloat64")(c, (c_uint32 * 1)(20), 1, inf, 1) == ERROR and "not finite" in log.last()
    assert raw(inst, "fmi3EnterInitializationMode")(c, False, 0.0, float("nan"), False, 0.0) == ERROR
    assert "startTime NaN is not finite" in log.last()
    inst.enterInitializationMode(startTime=0.0, stopTime=1.0)
    assert raw(inst, "fmi3GetFloat64")(c, None, 1, out, 1) == ERROR and "vr[]" in log.last()
    assert raw(inst, "fmi3GetFloat64")(c, vr, 1, None, 1) == ERROR and "value[]" in log.last()
    assert raw(inst, "fmi3GetFloat64")(c, (c_uint32 * 1)(999), 1, out, 1) == ERROR
    assert "unknown value reference 999" in log.last()
    assert raw(inst, "fmi3GetFloat64")(c, vr, 1, out, 2) == ERROR and "nValues = 2" in log.last()
    assert raw(inst, "fmi3GetInt32")(c, vr, 1, (c_int32 * 1)(), 1) == ERROR and "is Float64, not Int32" in log.last()
    assert raw(inst, "fmi3SetFloat64")(c, (c_uint32 * 1)(1000), 1, (c_double * 1)(1.0), 1) == ERROR
    assert "cannot be set" in log.last()
    inst.exitInitializationMode()
    assert raw(inst, "fmi3DoStep")(c, 0.0, 1e-3, True, None, byref(flags[1]), byref(flags[2]), byref(last)) == ERROR
    assert "eventHandlingNeeded" in log.last()
    assert step(0.0, -1.0) == ERROR and "communicationStepSize" in log.last()
    assert step(0.0, 2.0) == ERROR and "stopTime" in log.last()
    assert raw(inst, "fmi3EnterStepMode")(c) == ERROR
    assert raw(inst, "fmi3SetTime")(c, 0.0) == ERROR and "model exchange function" in log.last()
    assert raw(inst, "fmi3GetFloat64")(None, vr, 1, out, 1) == ERROR
    # Intact: it steps and reads as before.
    assert step(0.0, 1e-3) == OK and last.value == 1e-3
    assert inst.getFloat64([1000]) == [1e-3]
    assert not any("Fatal" in m or s == 4 for s, m in log.messages)


def test_a_wrong_token_is_refused(dist):
    fmu = fmi3_fmu(dist, "SmcHgoController")
    md = read_model_description(str(fmu))
    d = extract(str(fmu), tempfile.mkdtemp(prefix="tok_"))
    try:
        for token, why in ((read_model_description(str(dist / "SmcHgoController.fmu")).guid, "instantiationToken"),):
            inst = FMU3Slave(guid=token, unzipDirectory=d, modelIdentifier="SmcHgoController", instanceName="t")
            log = Logged()
            with pytest.raises(Exception, match="Failed to instantiate"):
                inst.instantiate(logMessage=log)
            assert why in log.last() and md.guid in log.last()
    finally:
        shutil.rmtree(d, ignore_errors=True)


def test_fmu_state_round_trip_continues_bit_for_bit(plant3):
    inst, log, md = plant3
    vr = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    inst.setFloat64([20], [0.7])
    inst.enterInitializationMode(startTime=0.0)
    inst.exitInitializationMode()
    for k in range(10):
        inst.doStep(k * 1e-3, 1e-3)
    state = inst.getFMUState()
    blob = inst.serializeFMUState(state)

    def run(t0):
        rows = []
        for k in range(20):
            inst.doStep(t0 + k * 1e-3, 1e-3)
            rows.append(inst.getFloat64(vr))
        return rows

    first = run(1e-2)
    inst.setFMUState(state)
    assert run(1e-2) == first
    restored = inst.deserializeFMUState(blob)
    inst.setFMUState(restored)
    assert run(1e-2) == first
    inst.freeFMUState(state)
    inst.freeFMUState(restored)
    assert log.messages == [] or all(s < ERROR for s, _ in log.messages)
