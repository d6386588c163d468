"""The plant as a Model Exchange FMU, integrated by fmpy's CVode, against the scipy reference (eqs 3-6).

The inputs are those of the co-simulation open-loop tests (a piecewise-linear tau, a staircase tau_d),
fed as fmpy's Model Exchange loop feeds inputs: it sets them at its output points only (its right-hand
side callback does not), so the FMU sees them held over each output interval. The table makes every
output point an input event, so that CVode restarts there instead of stepping over the jump of the
held input; the reference integrates the same held inputs, piece by piece. The built-in sinusoidal
disturbance is not held: the FMU evaluates it at the time the solver sets. Over 10 s, theta1 within
1e-7 rad of the reference (CVode at rtol 1e-10; fmpy takes atol = rtol x the nominals), while a wrong
right-hand side (a missing input, the disturbance at the wrong time, a sign) misses it by orders of
magnitude.
"""

from ctypes import c_double

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi2 import FMU2Model

import reference as ref
from plant_io import STATE
from signals import default_inputs

STOP = 10.0
H = 1e-2
TOL = {"theta1": 1e-7, "omega1": 5e-7, "theta2": 1e-6, "omega2": 1e-5}
RUNS = {
    "default": {"d_amplitude": 0.02},
    "other": {"M": 1.2, "L": 0.9, "g": 9.81, "K": 0.36, "I": 0.45, "J": 0.0096, "d_amplitude": 0.03,
              "d_frequency": 3.0, "theta1_start": -0.2, "omega1_start": 0.3, "theta2_start": 0.05,
              "omega2_start": -0.4},
}


@pytest.fixture(scope="module")
def held():
    """(fmpy input table, tau, tau_d, grid): the open-loop inputs held over each output interval."""
    inputs = default_inputs(stop_time=STOP)
    grid = np.linspace(0.0, STOP, round(STOP / H) + 1)
    tau, tau_d = inputs.tau(grid), inputs.tau_d(grid)
    rows = [(grid[0], tau[0], tau_d[0])]
    for k in range(1, grid.size):
        rows += [(grid[k], tau[k - 1], tau_d[k - 1]), (grid[k], tau[k], tau_d[k])]
    table = np.array(rows, dtype=[("time", np.float64), ("tau", np.float64), ("tau_d", np.float64)])

    def piece(t):
        return min(int(np.floor(t / H + 1e-9)), grid.size - 1)

    return table, (lambda t: tau[piece(t)]), (lambda t: tau_d[piece(t)]), grid


@pytest.mark.parametrize("case", sorted(RUNS))
def test_cvode_matches_the_reference(plant_fmu, held, case):
    table, tau, tau_d, grid = held
    start = RUNS[case]
    result = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                          stop_time=STOP, output_interval=H, start_values=start, input=table,
                          output=list(STATE))
    t = result["time"]
    names = set(ref.Params.__dataclass_fields__)
    params = ref.Params(**{k: v for k, v in start.items() if k in names})
    z0 = [start.get(f"{n}_start", x) for n, x in zip(STATE, ref.PAPER_X0)]
    z_ref = ref.solve(params, z0, t, tau, tau_d, breakpoints=grid)
    for k, name in enumerate(STATE):
        err = np.abs(result[name] - z_ref[:, k])
        i = int(np.argmax(err))
        assert err[i] <= TOL[name], f"{name}: |ME - reference| = {err[i]:.3g} at t = {t[i]:.6g} > {TOL[name]:g}"
    assert t[-1] == pytest.approx(STOP)


@pytest.fixture
def plant_me(plant_md, plant_dir, log_sink):
    """An instantiated Model Exchange plant (fmpy's FMU2Model), freed at teardown."""
    fmu = FMU2Model(guid=plant_md.guid, modelIdentifier=plant_md.modelExchange.modelIdentifier,
                    unzipDirectory=str(plant_dir), instanceName="plant_me")
    fmu.instantiate(callbacks=log_sink.callbacks)
    yield fmu
    fmu.terminate()
    fmu.freeInstance()


def test_derivative_variables_are_the_right_hand_side(plant_me, plant_md):
    """der(x) read by fmi2GetReal equals fmi2GetDerivatives, and both equal eqs 3-6 at the state set."""
    vr = {v.name: v.valueReference for v in plant_md.modelVariables}
    plant_me.setupExperiment(startTime=0.0)
    plant_me.setReal([vr["d_amplitude"]], [0.02])
    plant_me.enterInitializationMode()
    plant_me.exitInitializationMode()
    plant_me.enterContinuousTimeMode()
    z = [0.3, -0.2, 0.1, 0.5]
    plant_me.setTime(0.7)
    plant_me.setContinuousStates((c_double * 4)(*z), 4)
    plant_me.setReal([vr["tau"], vr["tau_d"]], [0.05, -0.01])
    dx = (c_double * 4)()
    plant_me.getDerivatives(dx, 4)
    want = ref.rhs(0.7, np.array(z), ref.Params(d_amplitude=0.02), lambda _: 0.05, lambda _: -0.01)
    assert list(dx) == pytest.approx(list(want), rel=1e-14, abs=1e-15)
    assert plant_me.getReal([vr[f"der({n})"] for n in STATE]) == list(dx)
    assert plant_me.getReal([vr[n] for n in STATE]) == z
