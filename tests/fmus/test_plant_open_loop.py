"""Open-loop runs of the plant FMU against the scipy reference (eqs 3-6) and the formulas (eqs 12-15).

Tolerances on the states, against the reference solution over 0..10 s:
theta1 1e-7 rad, omega1 5e-7 rad/s, theta2 1e-6 rad, omega2 1e-5 rad/s. An ideal RK4 with 1e-3 substeps
on these inputs is off by about 2e-11, 8e-11, 2e-10, 1.4e-9 and the reference itself by up to 1.5e-10
(omega2 reaches 6 rad/s and its dynamics are the fastest), so the bounds leave three orders of
magnitude of margin while a held input, a held disturbance or a missing substep misses them by far.
"""

import numpy as np
import pytest
from fmpy import simulate_fmu

import reference as ref
from fmpy_compat import input_derivatives_fixed
from plant_io import OUTPUTS, STATE, XI
from signals import default_inputs

STOP = 10.0
TOL = {"theta1": 1e-7, "omega1": 5e-7, "theta2": 1e-6, "omega2": 1e-5}
ROUNDING = 1e-12  # relative, for quantities computed by a closed formula from the outputs
DEFAULT_RUN = {"d_amplitude": 0.02}
OTHER_PLANT = {"M": 1.2, "L": 0.9, "g": 9.81, "K": 0.36, "I": 0.45, "J": 0.0096,
               "d_amplitude": 0.03, "d_frequency": 3.0}
OTHER_START = {"theta1_start": -0.2, "omega1_start": 0.3, "theta2_start": 0.05, "omega2_start": -0.4}


@pytest.fixture(scope="module")
def inputs():
    return default_inputs(stop_time=STOP)


def simulate(fmu_path, h, inputs, start_values):
    with input_derivatives_fixed():
        return simulate_fmu(str(fmu_path), fmi_type="CoSimulation", stop_time=STOP, output_interval=h,
                            start_values=start_values, input=inputs.fmpy_table(),
                            set_input_derivatives=True, output=list(OUTPUTS))


def states(result):
    return np.column_stack([result[n] for n in STATE])


def assert_states_match(t, z_fmu, z_ref):
    for k, name in enumerate(STATE):
        err = np.abs(z_fmu[:, k] - z_ref[:, k])
        i = int(np.argmax(err))
        assert err[i] <= TOL[name], f"{name}: |FMU - reference| = {err[i]:.3g} at t = {t[i]:.6g} > {TOL[name]:g}"


def assert_outputs_follow_formulas(t, z, xi_fmu, d_fmu, params, tau_d):
    """xi = T(z) (eqs 12-15) with the plant's parameters and d = tau_d + A sin(w t), to rounding."""
    xi_expected = ref.xi(z.T, params).T
    bound = ROUNDING * ref.xi_rounding_scale(z.T, params).T + 1e-300
    for k, name in enumerate(XI):
        bad = np.abs(xi_fmu[:, k] - xi_expected[:, k]) > bound[:, k]
        assert not bad.any(), (f"{name} != eq {12 + k} of the outputs at t = {t[bad][:3]}: "
                               f"{xi_fmu[bad, k][:3]} vs {xi_expected[bad, k][:3]}")
    d_expected = ref.disturbance(t, params, tau_d)
    bad = np.abs(d_fmu - d_expected) > ROUNDING * (np.abs(tau_d) + abs(params.d_amplitude)) + 1e-300
    assert not bad.any(), f"d != tau_d + A sin(w t) at t = {t[bad][:3]}: {d_fmu[bad][:3]} vs {d_expected[bad][:3]}"


@pytest.fixture(scope="module")
def default_run(plant_fmu, comm_step, inputs):
    return simulate(plant_fmu, comm_step, inputs, DEFAULT_RUN)


def test_run_covers_the_grid_and_the_input_events(default_run, comm_step, inputs):
    t = default_run["time"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(STOP, abs=1e-9)
    assert np.all(np.diff(t) > 0)
    assert len(t) >= round(STOP / comm_step)
    events = inputs.breakpoints()
    events = events[(events > 0) & (events < STOP)]
    assert np.all(np.min(np.abs(t[:, None] - events[None, :]), axis=0) < 1e-9)


def test_states_match_reference(default_run, inputs):
    t = default_run["time"]
    z_ref = ref.solve(ref.Params(**DEFAULT_RUN), ref.PAPER_X0, t, inputs.tau, inputs.tau_d,
                      inputs.breakpoints())
    assert_states_match(t, states(default_run), z_ref)


def test_outputs_follow_formulas_at_every_point(default_run, inputs):
    t = default_run["time"]
    # Recorded after each step, before the inputs of the next one: tau_d is the value before a jump.
    tau_d = np.where(t == 0.0, inputs.tau_d(0.0), inputs.tau_d_left(t))
    assert_outputs_follow_formulas(t, states(default_run), np.column_stack([default_run[n] for n in XI]),
                                   default_run["d"], ref.Params(**DEFAULT_RUN), tau_d)


def test_outputs_right_after_initialization(default_run, inputs):
    row = default_run[0]
    z0 = np.array(ref.PAPER_X0)
    assert [row[n] for n in STATE] == list(z0)
    params = ref.Params(**DEFAULT_RUN)
    xi0 = ref.xi(z0, params)
    scale = ROUNDING * ref.xi_rounding_scale(z0, params)
    for k, name in enumerate(XI):
        assert abs(row[name] - xi0[k]) <= scale[k], f"{name}(0) = {row[name]!r}, eq {12 + k} gives {xi0[k]!r}"
    assert row["d"] == pytest.approx(inputs.tau_d(0.0), rel=ROUNDING, abs=1e-300)


def test_other_parameters_start_state_and_max_step(plant_fmu, inputs):
    """Non-default plant, initial state and max_step = 1e-4 under communication steps of 0.1 s."""
    result = simulate(plant_fmu, 0.1, inputs, {**OTHER_PLANT, **OTHER_START, "max_step": 1e-4})
    t = result["time"]
    params = ref.Params(**OTHER_PLANT)
    z0 = [OTHER_START[n + "_start"] for n in STATE]
    z = states(result)
    assert list(z[0]) == z0
    z_ref = ref.solve(params, z0, t, inputs.tau, inputs.tau_d, inputs.breakpoints())
    assert_states_match(t, z, z_ref)
    tau_d = np.where(t == 0.0, inputs.tau_d(0.0), inputs.tau_d_left(t))
    assert_outputs_follow_formulas(t, z, np.column_stack([result[n] for n in XI]), result["d"], params, tau_d)


def test_instances_are_independent(make_plant):
    """Two instances with different parameters, stepped alternately, each follow their own reference."""
    runs = [(make_plant(), {}, {}), (make_plant(), OTHER_PLANT, OTHER_START)]
    for plant, params, starts in runs:
        plant.initialize(**params, **starts, tau=0.05)
    t = np.arange(0, 21) * 0.1
    out = [[plant.get(*STATE)] for plant, _, _ in runs]
    for t0, t1 in zip(t[:-1], t[1:]):
        for (plant, _, _), rows in zip(runs, out):
            plant.step(t0, t1 - t0)
            rows.append(plant.get(*STATE))
    for (_, params, starts), rows in zip(runs, out):
        z0 = [starts.get(n + "_start", x) for n, x in zip(STATE, ref.PAPER_X0)]
        z_ref = ref.solve(ref.Params(**params), z0, t, lambda s: 0.05, lambda s: 0.0)
        assert_states_match(t, np.array(rows), z_ref)


def random_grid(rng, stop, breakpoints, h_min=1e-4, h_max=5e-2):
    """Communication points 0 < t_1 < ... = stop: log-uniform random steps, cut at every breakpoint."""
    marks = sorted({float(b) for b in breakpoints if 0.0 < b < stop} | {stop})
    points, t = [], 0.0
    for mark in marks:
        while t < mark:
            h = float(np.exp(rng.uniform(np.log(h_min), np.log(h_max))))
            t = mark if t + h > mark - h_min else t + h
            points.append(t)
    return np.array(points)


def run_master(plant, grid, set_inputs):
    """Fixed sequence per step: set_inputs(t, h), doStep(t, h), record; returns times and outputs."""
    t, rows = 0.0, [plant.get(*OUTPUTS)]
    for t_next in grid:
        h = t_next - t
        set_inputs(t, h)
        plant.step(t, h)
        t = t_next
        rows.append(plant.get(*OUTPUTS))
    return np.concatenate([[0.0], grid]), np.array(rows)


def test_random_step_sizes_match_reference(make_plant, inputs):
    """One run, variable steps from 1e-4 to 5e-2 s (almost none a multiple of max_step = 1e-3)."""
    grid = random_grid(np.random.default_rng(20210508), STOP, inputs.breakpoints())
    plant = make_plant()
    plant.initialize(**DEFAULT_RUN, tau=float(inputs.tau(0.0)), tau_d=float(inputs.tau_d(0.0)))

    def set_inputs(t, h):
        mid = t + h / 2  # identifies the piece of each input the step lies in
        plant.set(tau=float(inputs.tau(t)), tau_d=float(inputs.tau_d(mid)))
        plant.set_input_derivatives("tau", [float(inputs.tau_slope(mid))])
        plant.set_input_derivatives("tau_d", [0.0])

    t, out = run_master(plant, grid, set_inputs)
    steps = np.diff(t)
    assert steps.min() < 2e-4 and steps.max() > 4e-2 and len(t) > 300
    params = ref.Params(**DEFAULT_RUN)
    z_ref = ref.solve(params, ref.PAPER_X0, t, inputs.tau, inputs.tau_d, inputs.breakpoints())
    assert_states_match(t, out[:, :4], z_ref)
    tau_d = np.where(t == 0.0, inputs.tau_d(0.0), inputs.tau_d_left(t))
    assert_outputs_follow_formulas(t, out[:, :4], out[:, 4:8], out[:, 8], params, tau_d)


def test_disturbance_output_follows_tau_d_at_once(plant):
    """d depends directly on tau_d (ModelStructure): setting tau_d changes d before any step."""
    plant.initialize(d_amplitude=0.02, d_frequency=3.0)
    t = 0.0
    for tau_d in [0.01, -0.02, 0.0, 0.015]:
        plant.set(tau_d=tau_d)
        expected = tau_d + 0.02 * np.sin(3.0 * t)
        assert plant.get("d")[0] == pytest.approx(expected, rel=ROUNDING, abs=1e-300), f"at t = {t}"
        plant.step(t, 0.05)
        t += 0.05


def cubic_pieces(seed=12, stop=STOP):
    """tau(t, order): a different cubic on each [k, k+1) s (jumps at the integers), |tau| <= 0.35 N.m."""
    rng = np.random.default_rng(seed)
    polys = [np.polynomial.Polynomial(c) for c in rng.uniform(-1, 1, (int(stop) + 1, 4)) * [0.05, 0.1, 0.1, 0.1]]

    def tau(t, order=0):
        k = min(int(np.floor(t)), len(polys) - 1)
        return float(polys[k].deriv(order)(t - k))

    return tau, np.arange(1.0, stop)


def test_input_derivatives_up_to_order_3(make_plant):
    """With der1..der3 of tau set before each step, a cubic tau is reproduced exactly (Taylor polynomial)."""
    tau, knots = cubic_pieces()
    h = 0.25
    grid = np.arange(1, round(STOP / h) + 1) * h
    plant = make_plant()
    plant.initialize()

    def set_inputs(t, _h):
        plant.set(tau=tau(t), tau_d=0.0)
        plant.set_input_derivatives("tau", [tau(t, 1), tau(t, 2), tau(t, 3)])

    t, out = run_master(plant, grid, set_inputs)
    params = ref.Params()
    z_ref = ref.solve(params, ref.PAPER_X0, t, tau, lambda s: 0.0, knots)
    assert_states_match(t, out[:, :4], z_ref)

    # The test can tell order 3 from order 2: the quadratic Taylor input misses the bound by far.
    def quadratic_taylor(s):
        t0 = h * np.floor(s / h)
        return tau(t0) + tau(t0, 1) * (s - t0) + tau(t0, 2) * (s - t0) ** 2 / 2

    z_quadratic = ref.solve(params, ref.PAPER_X0, t, quadratic_taylor, lambda s: 0.0, t)
    assert np.abs(z_quadratic[:, 0] - z_ref[:, 0]).max() > 10 * TOL["theta1"]
