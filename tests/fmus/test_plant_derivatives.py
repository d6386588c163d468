"""fmi2GetRealOutputDerivatives of FlexibleJointPlant (maxOutputDerivativeOrder = 3).

The interface spec's chain of exact derivatives, with a = M g L / I, b = K/(I J), u = tau + d and
F, F' of eq 21 on the plant's own xi and parameters:

    theta1, xi1   -> omega1, xi3, xi4
    omega1, xi2   -> xi3, xi4, F + b u
    xi3           -> xi4, F + b u, F' + b u'
    xi4           -> F + b u, F' + b u'                      (orders 1, 2 only)
    theta2        -> omega2, omega2', omega2''
    omega2        -> omega2', omega2'', omega2'''
    d             -> d', d'', d'''    (tau_d's input derivatives plus the sinusoid's)

    omega2'   = (K/J)(theta1 - theta2) + u/J
    omega2''  = (K/J)(omega1 - omega2) + u'/J
    omega2''' = (K/J)(xi3 - omega2') + u''/J
    F  = -a sin(xi1)(K/J - xi2^2) - (K/I + K/J + a cos(xi1)) xi3
    F' = -a cos(xi1) xi2 (K/J - xi2^2) + 3 a sin(xi1) xi2 xi3 - (K/I + K/J + a cos(xi1)) xi4

Checked two ways on one trajectory (plant parameters off the defaults, a cubic tau(t) and tau_d(t)
passed as values plus input derivatives of orders 1..3 at every communication point, and a
sinusoidal disturbance):

(a) against these formulas evaluated from the plant's outputs at the same instant, to 1e-12 relative
    to the sum of the magnitudes of the terms (rounding only);
(b) against central differences of the plant's own sampled outputs (h = 1e-4, max_step = 1e-4).
    D_k(H) is the second-order central difference of order k with spacing H (1, 5 and 10 steps for
    k = 1, 2, 3); its truncation error is c_k H^2 y^(k+2) (c = 1/6, 1/12, 1/4), estimated by
    Richardson as (D_k(2H) - D_k(H))/3. The tolerance is |D_k(2H) - D_k(H)| (three times that
    estimate) plus the rounding noise of the samples, taken as 64 ulp of the largest |y| in the
    stencil, amplified by the stencil (1/H, 4/H^2, 3/H^3). RK4's own error at 1e-4 substeps is a
    smooth function of time, (omega h)^4 ~ 1e-13 relative with omega ~ 6 rad/s, far below both.

Orders the plant does not give (xi4 of order 3, any order 0 or 4, inputs, parameters, unknown value
references) are refused with fmi2Error, a message naming the function and the variable, and no effect.
Input derivatives apply to the next step only.
"""

import math

import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave

from plant_io import OUTPUTS, Plant
from refusals import expect_refused

H = 1e-4
N = 5000
PARAMS = {"M": 1.2, "L": 0.9, "g": 9.81, "K": 0.36, "I": 0.45, "J": 0.0096}
START = {"theta1_start": -0.2, "omega1_start": 0.3, "theta2_start": 0.05, "omega2_start": -0.4,
         "d_amplitude": 0.03, "d_frequency": 3.0, "max_step": H}
# tau(t) and tau_d(t) as Taylor coefficients at t = 0 (value, 1st, 2nd, 3rd derivative)
TAU = (0.05, -0.04, 0.03, -0.02)
TAU_D = (-0.01, 0.02, -0.015, 0.01)
ORDERS = {name: (1, 2, 3) for name in OUTPUTS}
ORDERS["xi4"] = (1, 2)
PAIRS = [(name, k) for name in OUTPUTS for k in ORDERS[name]]
ULP = np.finfo(float).eps


def poly(c, t, k=0):
    """k-th derivative at t of the cubic with Taylor coefficients c at 0."""
    c = list(c[k:]) + [0.0] * k
    return c[0] + c[1] * t + c[2] * t * t / 2 + c[3] * t ** 3 / 6


def set_inputs(plant, t):
    plant.set(tau=poly(TAU, t), tau_d=poly(TAU_D, t))
    plant.set_input_derivatives("tau", [poly(TAU, t, k) for k in (1, 2, 3)])
    plant.set_input_derivatives("tau_d", [poly(TAU_D, t, k) for k in (1, 2, 3)])


def new_plant(plant_md, plant_dir, log_sink, name):
    fmu = FMU2Slave(guid=plant_md.guid, modelIdentifier=plant_md.coSimulation.modelIdentifier,
                    unzipDirectory=str(plant_dir), instanceName=name)
    fmu.instantiate(callbacks=log_sink.callbacks, loggingOn=True)
    return Plant(fmu, plant_md, log_sink)


@pytest.fixture(scope="module")
def trajectory(plant_md, plant_dir, log_sink):
    """Outputs y[k, i] and output derivatives dy[k, j] (j over PAIRS) at t_k = k H, k = 0..N."""
    plant = new_plant(plant_md, plant_dir, log_sink, "derivatives-trajectory")
    try:
        plant.initialize(**PARAMS, **START)
        vrs = [plant.vr[n] for n, _ in PAIRS]
        orders = [k for _, k in PAIRS]
        t = np.arange(N + 1) * H
        y = np.empty((N + 1, len(OUTPUTS)))
        dy = np.empty((N + 1, len(PAIRS)))
        for k in range(N + 1):
            set_inputs(plant, t[k])
            y[k] = plant.get(*OUTPUTS)
            dy[k] = plant.fmu.getRealOutputDerivatives(vrs, orders)
            if k < N:
                plant.step(t[k], H)
        return t, y, dy
    finally:
        plant.fmu.terminate()
        plant.fmu.freeInstance()


def expected_derivatives(t, out):
    """{(name, order): (value, scale)} from the formulas above; scale = sum of |terms|."""
    p = PARAMS
    a, b = p["M"] * p["g"] * p["L"] / p["I"], p["K"] / (p["I"] * p["J"])
    kI, kJ = p["K"] / p["I"], p["K"] / p["J"]
    A, w = START["d_amplitude"], START["d_frequency"]
    o = dict(zip(OUTPUTS, out))
    x1, x2, x3, x4 = o["xi1"], o["xi2"], o["xi3"], o["xi4"]

    def total(*terms):
        """A sum of plain terms and of (value, scale) pairs: (value, scale)."""
        pairs = [x if isinstance(x, tuple) else (x, abs(x)) for x in terms]
        return sum(v for v, _ in pairs), sum(sc for _, sc in pairs)

    d1 = total(poly(TAU_D, t, 1), A * w * math.cos(w * t))
    d2 = total(poly(TAU_D, t, 2), -A * w * w * math.sin(w * t))
    d3 = total(poly(TAU_D, t, 3), -A * w ** 3 * math.cos(w * t))
    u0 = total(poly(TAU, t), o["d"])
    u1 = total(poly(TAU, t, 1), d1)
    u2 = total(poly(TAU, t, 2), d2)
    damping = kI + kJ + a * math.cos(x1)
    F_terms = (-a * math.sin(x1) * (kJ - x2 * x2), -damping * x3)
    Fdot_terms = (-a * math.cos(x1) * x2 * (kJ - x2 * x2), 3 * a * math.sin(x1) * x2 * x3, -damping * x4)
    scaled = lambda c, x: (c * x[0], abs(c) * x[1])  # noqa: E731
    jerk_rate = total(*F_terms, scaled(b, u0))
    jerk_accel = total(*Fdot_terms, scaled(b, u1))
    w2d = total(kJ * o["theta1"], -kJ * o["theta2"], scaled(1 / p["J"], u0))
    w2dd = total(kJ * o["omega1"], -kJ * o["omega2"], scaled(1 / p["J"], u1))
    w2ddd = total(kJ * x3, scaled(-kJ, w2d), scaled(1 / p["J"], u2))
    exact = lambda x: (x, abs(x))  # noqa: E731 - an output itself
    chains = {
        "theta1": (exact(o["omega1"]), exact(x3), exact(x4)),
        "xi1": (exact(x2), exact(x3), exact(x4)),
        "omega1": (exact(x3), exact(x4), jerk_rate),
        "xi2": (exact(x3), exact(x4), jerk_rate),
        "xi3": (exact(x4), jerk_rate, jerk_accel),
        "xi4": (jerk_rate, jerk_accel),
        "theta2": (exact(o["omega2"]), w2d, w2dd),
        "omega2": (w2d, w2dd, w2ddd),
        "d": (d1, d2, d3),
    }
    return {(name, k): chains[name][k - 1] for name, k in PAIRS}


def test_derivatives_follow_the_equations(trajectory):
    t, y, dy = trajectory
    rel = 1e-12
    for k in range(0, N + 1, 50):
        want = expected_derivatives(t[k], y[k])
        for j, pair in enumerate(PAIRS):
            value, scale = want[pair]
            assert abs(dy[k, j] - value) <= rel * scale + 1e-300, \
                f"d^{pair[1]} {pair[0]} at t = {t[k]:.4f}: FMU {dy[k, j]!r}, equations {value!r} (scale {scale:.3g})"


STENCILS = {  # order -> (offsets in units of the spacing, weights before dividing by H^order)
    1: ((-1, 1), (-0.5, 0.5)),
    2: ((-1, 0, 1), (1.0, -2.0, 1.0)),
    3: ((-2, -1, 1, 2), (-0.5, 1.0, -1.0, 0.5)),
}
SPACING = {1: 1, 2: 5, 3: 10}  # in communication steps


def central_difference(y, k, order, m):
    offsets, weights = STENCILS[order]
    return sum(wgt * y[k + o * m] for o, wgt in zip(offsets, weights)) / (m * H) ** order


def noise_bound(y, k, order, m):
    offsets, weights = STENCILS[order]
    window = max(abs(y[k + o * m]) for o in offsets)
    return 64 * ULP * window * sum(abs(wgt) for wgt in weights) / (m * H) ** order


def test_derivatives_match_finite_differences_of_the_trajectory(trajectory):
    t, y, dy = trajectory
    reach = 2 * 2 * max(SPACING.values())  # the widest stencil at spacing 2H
    checked = 0
    for k in range(reach, N + 1 - reach, 97):
        for j, (name, order) in enumerate(PAIRS):
            series = y[:, OUTPUTS.index(name)]
            m = SPACING[order]
            fine = central_difference(series, k, order, m)
            coarse = central_difference(series, k, order, 2 * m)
            tol = abs(coarse - fine) + noise_bound(series, k, order, m) + noise_bound(series, k, order, 2 * m)
            assert abs(dy[k, j] - fine) <= tol, (
                f"d^{order} {name} at t = {t[k]:.4f}: FMU {dy[k, j]:.12g}, central difference {fine:.12g} "
                f"(H = {m * H:g}), |diff| {abs(dy[k, j] - fine):.3g} > tol {tol:.3g}")
            # The tolerance is a small fraction of the derivative's size over the run: the check has teeth.
            size = np.max(np.abs(dy[:, j]))
            assert tol <= 1e-3 * size, f"tolerance {tol:.3g} too loose for d^{order} {name} (size {size:.3g})"
            checked += 1
    assert checked > 40 * len(PAIRS)


# --- what the plant does not give -------------------------------------------------------------

def twins(make_plant):
    pair = [make_plant(), make_plant()]
    for p in pair:
        p.initialize(**PARAMS, d_amplitude=0.02)
        p.set(tau=0.05, tau_d=-0.01)
        p.step(0.0, 1e-3)
    return pair


def snapshot(plant):
    vrs = [plant.vr[n] for n, _ in PAIRS]
    return list(plant.get(*OUTPUTS)) + plant.fmu.getRealOutputDerivatives(vrs, [k for _, k in PAIRS])


def assert_same_as_twin(plant, twin, t=1e-3, steps=3):
    assert snapshot(plant) == snapshot(twin)
    for _ in range(steps):
        for p in (plant, twin):
            p.set(tau=0.03 * math.sin(10 * t))
            p.step(t, 1e-3)
        t += 1e-3
        assert snapshot(plant) == snapshot(twin), f"diverged at t = {t}"


REFUSED = [("xi4", 3)] + [(n, 4) for n in OUTPUTS] + [(n, 0) for n in OUTPUTS] + [("theta1", -1)] \
    + [("tau", 1), ("tau_d", 1), ("M", 1), ("d_amplitude", 1), ("max_step", 2)]


@pytest.mark.parametrize("name, order", REFUSED, ids=[f"{n}-{k}" for n, k in REFUSED])
def test_order_not_given_is_refused(make_plant, name, order):
    plant, twin = twins(make_plant)
    call = lambda: plant.fmu.getRealOutputDerivatives([plant.vr["theta1"], plant.vr[name]], [1, order])  # noqa: E731
    expect_refused(plant, call, "fmi2GetRealOutputDerivatives", name)
    assert_same_as_twin(plant, twin)


def test_unknown_value_reference_is_refused(make_plant, plant_md):
    plant, twin = twins(make_plant)
    unknown = max(v.valueReference for v in plant_md.modelVariables) + 1000
    expect_refused(plant, lambda: plant.fmu.getRealOutputDerivatives([unknown], [1]),
                   "fmi2GetRealOutputDerivatives", str(unknown))
    assert_same_as_twin(plant, twin)


def test_every_order_given_is_accepted(make_plant):
    """Control for the refusals: all of PAIRS in one call, in any order, succeeds."""
    plant, _ = twins(make_plant)
    pairs = list(reversed(PAIRS))
    values = plant.fmu.getRealOutputDerivatives([plant.vr[n] for n, _ in pairs], [k for _, k in pairs])
    assert all(math.isfinite(v) for v in values)


def test_input_derivatives_apply_to_the_next_step_only(make_plant):
    plant, twin = twins(make_plant)
    t = 1e-3
    vrs = [plant.vr["d"], plant.vr["omega2"], plant.vr["omega2"]]
    orders = [1, 2, 3]
    base = np.array(twin.fmu.getRealOutputDerivatives(vrs, orders))
    plant.set_input_derivatives("tau_d", [0.5])
    plant.set_input_derivatives("tau", [0.0, 0.7])
    with_derivs = np.array(plant.fmu.getRealOutputDerivatives(vrs, orders))
    J = PARAMS["J"]
    # d' gains tau_d' = 0.5; omega2'' gains (tau + d)'/J = 0.5/J; omega2''' gains tau''/J = 0.7/J.
    assert with_derivs - base == pytest.approx([0.5, 0.5 / J, 0.7 / J], rel=1e-9)
    for p in (plant, twin):
        p.step(t, 1e-3)
    after = np.array(plant.fmu.getRealOutputDerivatives(vrs, orders))
    after_twin = np.array(twin.fmu.getRealOutputDerivatives(vrs, orders))
    assert after[0] == after_twin[0], "tau_d' still applied after the step it was set for"
    # omega2'' and ''' now differ only through the state the ramped step reached, not by 0.5/J, 0.7/J.
    assert abs(after[1] - after_twin[1]) < 0.05 * 0.5 / J
    assert abs(after[2] - after_twin[2]) < 0.05 * 0.7 / J
    assert plant.get("omega2")[0] != twin.get("omega2")[0], "the ramp had no effect on the step"
