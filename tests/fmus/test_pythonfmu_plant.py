"""The PythonFMU plant of the benchmark (python/sfjrm_cosim/pyfmu/) against the scipy reference and our FMU's interface.

Open loop over 0..5 s with a staircase tau and tau_d (changes every 0.5 s, on every step grid used, so
holding the inputs over a step is exact) and the built-in disturbance, against `reference.solve`
(DOP853, rtol 1e-11). Tolerances as in test_plant_open_loop.py: an RK4 with substeps <= 1e-3 s is off
by ~1e-10 here; a missing substep (one RK4 step over 25 ms) is off by ~1e-5 rad.
"""

import math
import xml.etree.ElementTree as ET
from dataclasses import replace

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave

import reference as ref
from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate
from plant_io import OUTPUTS, STATE, XI

STOP = 5.0
PIECE = 0.5
TOL = {"theta1": 1e-7, "omega1": 5e-7, "theta2": 1e-6, "omega2": 1e-5}
RUN = {"d_amplitude": 0.02, "d_frequency": 3.0}


@pytest.fixture(scope="module")
def python_fmu(tmp_path_factory):
    from sfjrm_cosim.pyfmu.build import build

    return build(tmp_path_factory.mktemp("pythonfmu"))


@pytest.fixture(scope="module")
def python_md(python_fmu):
    return fmpy.read_model_description(str(python_fmu))


def test_variables_are_those_of_our_plant(python_md, repo_root):
    """Every variable of modelDescription/FlexibleJointPlant.xml the master or a user sets or reads
    in co-simulation (the PythonFMU is co-simulation only, so without the model-exchange derivatives
    der(...)): same name, causality, variability and start value."""
    ours = ET.parse(repo_root / "modelDescription" / "FlexibleJointPlant.xml").getroot()
    theirs = {v.name: v for v in python_md.modelVariables}
    variables = [sv for sv in ours.iter("ScalarVariable") if sv.find("Real") is None
                 or sv.find("Real").get("derivative") is None]
    assert len(variables) == len(theirs) == 24
    for sv in variables:
        name = sv.get("name")
        assert name in theirs, f"{name} missing from the PythonFMU"
        v = theirs[name]
        assert (v.causality, v.variability) == (sv.get("causality"), sv.get("variability")), name
        start = sv.find("Real").get("start")
        if start is None:
            assert v.start is None, name
        else:
            assert float(v.start) == float(start), f"{name}: start {v.start} vs {start}"


def staircase(levels):
    return lambda t: levels[min(int(np.floor(t / PIECE + 1e-9)), len(levels) - 1)]


def run_open_loop(fmu_path, md, workdir, h, starts, tau, tau_d):
    """setReal(tau, tau_d) at each communication point, doStep; returns the grid and the outputs."""
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = fmpy.extract(str(fmu_path), str(workdir))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="pyplant")
    slave.instantiate()
    try:
        slave.setupExperiment(startTime=0.0)
        slave.setReal([vr[n] for n in starts], list(starts.values()))
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        n = int(round(STOP / h))
        t = np.arange(n + 1) * h
        out = np.empty((n + 1, len(OUTPUTS)))
        out_vr = [vr[name] for name in OUTPUTS]
        out[0] = slave.getReal(out_vr)
        for k in range(n):
            slave.setReal([vr["tau"], vr["tau_d"]], [tau(t[k]), tau_d(t[k])])
            slave.doStep(currentCommunicationPoint=t[k], communicationStepSize=h)
            out[k + 1] = slave.getReal(out_vr)
        slave.terminate()
    finally:
        slave.freeInstance()
    return t, out


@pytest.mark.parametrize("h, max_step", [(1e-3, 1e-3), (2.5e-2, 1e-3), (1e-2, 4e-3)],
                         ids=["h=1e-3", "h=2.5e-2 (25 substeps)", "h=1e-2 max_step=4e-3 (3 substeps)"])
def test_open_loop_matches_reference(python_fmu, python_md, tmp_path, h, max_step):
    rng = np.random.default_rng(21)
    pieces = int(STOP / PIECE) + 1
    tau, tau_d = staircase(rng.uniform(-0.1, 0.1, pieces)), staircase(rng.uniform(-0.03, 0.03, pieces))
    t, out = run_open_loop(python_fmu, python_md, tmp_path, h, {**RUN, "max_step": max_step}, tau, tau_d)
    params = ref.Params(**RUN)
    z_ref = ref.solve(params, ref.PAPER_X0, t, tau, tau_d, breakpoints=np.arange(PIECE, STOP, PIECE))
    for k, name in enumerate(STATE):
        err = np.abs(out[:, k] - z_ref[:, k])
        assert err.max() <= TOL[name], f"{name}: |PythonFMU - reference| = {err.max():.3g} at t = {t[err.argmax()]}"
    # The outputs follow eqs 12-15 and d = tau_d + A sin(w t) (tau_d as set before the step).
    z = out[:, :4]
    xi = ref.xi(z.T, params).T
    scale = 1e-12 * ref.xi_rounding_scale(z.T, params).T + 1e-300
    for k, name in enumerate(XI):
        assert np.all(np.abs(out[:, 4 + k] - xi[:, k]) <= scale[:, k]), name
    tau_d_before = np.array([tau_d(max(s - h, 0.0)) for s in t])
    tau_d_before[0] = 0.0
    d = tau_d_before + RUN["d_amplitude"] * np.sin(RUN["d_frequency"] * t)
    assert np.allclose(out[:, 8], d, rtol=0, atol=1e-15)


def test_closed_loop_in_the_master_agrees_with_our_plant(python_fmu, plant_fmu):
    """Swapped into the project's master in place of the Rust plant (state feedback, h = 1e-3, 1 s):
    the same trajectory to rounding (both are RK4 in one 1 ms substep per step)."""
    case = Case(step=1e-3, stop_time=1.0, output_feedback=False, plant_fmu=plant_fmu,
                controller_fmu=plant_fmu.parent / "SmcHgoController.fmu")
    ours = cosimulate(case)
    theirs = cosimulate(replace(case, plant_fmu=python_fmu))
    assert abs(ours.theta1).max() > 0.05  # the loop moves
    for name in ("theta1", "omega2", "xi4", "u"):
        scale = max(abs(ours[name]).max(), 1.0)
        assert np.abs(theirs[name] - ours[name]).max() <= 1e-9 * scale, name
    assert math.isclose(theirs.time[-1], 1.0)
