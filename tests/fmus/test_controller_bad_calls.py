"""Bad calls to SmcHgoController: each returns fmi2Error, logs an Error naming the function and the
variable, changes nothing, and leaves the instance as usable as a twin that never got the bad call.
Also the one warning the controller gives: a communication step too large for its reconstruction of y.
The bad calls both FMUs refuse alike are in test_bad_calls.py.

The step-size rule (interface spec, "Coupling"): for a reconstruction of y of order p (the parameter
y_extrapolation_order, or the highest order of input derivatives of y set for that step) the
largest trusted step is 0.1 eps^(4/(p+2)); a larger step gets ONE warning per instance
(logStatusWarning, fmi2Warning from that doStep) that names the trusted step.
"""

import math
import re

import pytest
from fmpy.fmi2 import fmi2OK, fmi2Warning

from refusals import expect_refused
from twins import ControllerTwins, y_at

H = ControllerTwins.H
twins = ControllerTwins.pair
outputs = ControllerTwins.values
assert_same_as_twin = ControllerTwins.assert_same
POSITIVE = ("M", "L", "g", "K", "I", "J", "eps")
NON_NEGATIVE = ("reaching_gain", "disturbance_bound", "u_max", "boundary_layer",
                "xi_hat_limit1", "xi_hat_limit2", "xi_hat_limit3", "xi_hat_limit4")


@pytest.fixture(scope="module")
def start(controller_md):
    def parse(v):
        if v.type == "Boolean":
            return v.start in ("true", "1")
        return int(v.start) if v.type == "Integer" else float(v.start)
    return {v.name: parse(v) for v in controller_md.modelVariables if v.start is not None}


def setter(c, name):
    return {"Real": "fmi2SetReal", "Integer": "fmi2SetInteger", "Boolean": "fmi2SetBoolean"}[c.type_of(name)]


def refused_before_init_then_usable(make_controller, start, name, value, **init):
    c, twin = make_controller(), make_controller()
    expect_refused(c, lambda: c.set(**{name: value}), setter(c, name), name)
    for x in (c, twin):
        x.initialize(y=y_at(0.0), **init)
    assert c.value(name) == start[name]
    assert_same_as_twin(c, twin, 0.0)


# --- parameter ranges -------------------------------------------------------------------------

@pytest.mark.parametrize("value", [0.0, -1.0])
@pytest.mark.parametrize("name", POSITIVE)
def test_non_positive_parameter(make_controller, start, name, value):
    refused_before_init_then_usable(make_controller, start, name, value)


@pytest.mark.parametrize("name", NON_NEGATIVE)
def test_negative_gain_or_limit(make_controller, start, name):
    refused_before_init_then_usable(make_controller, start, name, -1.0)


@pytest.mark.parametrize("name", NON_NEGATIVE)
def test_zero_gain_or_limit_is_accepted(controller, name):
    """Control for the two tests above: 0 is in range for these (u_max = 0 only without the clamp)."""
    controller.set(**{name: 0.0})
    controller.initialize(y=0.1, **({"saturate": False} if name == "u_max" else {}))
    assert controller.value(name) == 0.0
    controller.step(0.0, H)
    assert all(math.isfinite(x) for x in outputs(controller))


@pytest.mark.parametrize("value", [4, -1, 2 ** 31 - 1])
def test_extrapolation_order_out_of_range(make_controller, start, value):
    refused_before_init_then_usable(make_controller, start, "y_extrapolation_order", value)


@pytest.mark.parametrize("value", [0, 1, 2, 3])
def test_extrapolation_order_in_range_is_accepted(controller, value):
    controller.set(y_extrapolation_order=value)
    controller.initialize(y=0.1)
    assert controller.value("y_extrapolation_order") == value


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("name", ["eps", "u_max", "c1"])
def test_non_finite_parameter(make_controller, start, name, value):
    refused_before_init_then_usable(make_controller, start, name, value)


# --- who may be set when ----------------------------------------------------------------------

@pytest.mark.parametrize("phase", ["instantiated", "initialization", "stepping"])
@pytest.mark.parametrize("name", ["beta", "b"])
def test_calculated_parameter_cannot_be_set(make_controller, name, phase):
    c, twin = make_controller(), make_controller()
    if phase == "stepping":
        c, twin = twins(make_controller)
    elif phase == "initialization":
        for x in (c, twin):
            x.setup(y=0.1)
    before = c.get(name)[0] if phase != "instantiated" else None
    expect_refused(c, lambda: c.set(**{name: 42.0}), "fmi2SetReal", name)
    if before is not None:
        assert c.get(name)[0] == before
    if phase != "stepping":
        for x in (c, twin):
            if phase == "instantiated":
                x.setup(y=0.1)
            x.fmu.exitInitializationMode()
    assert_same_as_twin(c, twin, H if phase == "stepping" else 0.0)


@pytest.mark.parametrize("name, value", [
    ("eps", 0.02), ("c1", 7.0), ("u_max", 5.0), ("M", 1.1), ("reaching_gain", 12.0),
    ("saturate", False), ("output_feedback", False), ("observer_init_from_y", True),
    ("y_extrapolation_order", 1),
])
def test_fixed_parameter_after_initialization(make_controller, start, name, value):
    c, twin = twins(make_controller)
    assert value != start[name]
    expect_refused(c, lambda: c.set(**{name: value}), setter(c, name), name)
    assert c.value(name) == start[name]
    assert_same_as_twin(c, twin, H)


def test_fixed_parameter_in_initialization_mode_is_accepted(controller):
    """Control for the test above: the refusal is specific to the time after initialization."""
    controller.setup(y=0.1)
    controller.set(eps=0.02, saturate=False, y_extrapolation_order=1)
    assert (controller.value("eps"), controller.value("saturate"), controller.value("y_extrapolation_order")) \
        == (0.02, False, 1)
    controller.fmu.exitInitializationMode()


@pytest.mark.parametrize("phase", ["initialization", "stepping"])
def test_inputs_can_be_set(controller, phase):
    values = {"y": 0.3, "xi1": 0.2, "xi2": -0.1, "xi3": 0.4, "xi4": -0.5}
    controller.setup()
    if phase == "stepping":
        controller.fmu.exitInitializationMode()
        controller.step(0.0, H)
    controller.set(**values)
    assert list(controller.get(*values)) == list(values.values())


def test_real_setter_on_a_boolean(make_controller):
    c, twin = make_controller(), make_controller()
    expect_refused(c, lambda: c.fmu.setReal([c.vr["saturate"]], [0.0]), "fmi2SetReal", "saturate")
    for x in (c, twin):
        x.initialize(y=0.1)
    assert c.value("saturate") is True
    assert_same_as_twin(c, twin, 0.0)


# --- calculated parameters --------------------------------------------------------------------

NOMINAL = {"K": 0.36, "I": 0.45, "J": 0.0096, "reaching_gain": 7.0, "disturbance_bound": 3.0}


def test_calculated_parameters_in_and_after_initialization(controller):
    b = NOMINAL["K"] / (NOMINAL["I"] * NOMINAL["J"])
    beta = NOMINAL["reaching_gain"] + NOMINAL["disturbance_bound"]
    controller.setup(y=0.1, **NOMINAL)
    assert controller.get("beta", "b") == pytest.approx([beta, b], rel=1e-15), "during initialization"
    controller.fmu.exitInitializationMode()
    assert controller.get("beta", "b") == pytest.approx([beta, b], rel=1e-15), "after initialization"
    controller.step(0.0, H)
    assert controller.get("beta", "b") == pytest.approx([beta, b], rel=1e-15), "after a step"


# --- the clamp needs a positive limit ---------------------------------------------------------

def test_saturation_with_zero_limit_is_refused_at_exit_then_fixed(make_controller):
    c, twin = make_controller(), make_controller()
    c.setup(y=0.1, u_max=0.0)  # saturate = true by default
    expect_refused(c, c.fmu.exitInitializationMode, "fmi2ExitInitializationMode", "u_max")
    # Still in initialization mode: stepping is refused, fixed parameters may still be set.
    expect_refused(c, lambda: c.step(0.0, H), "fmi2DoStep")
    c.set(u_max=2.0)
    c.fmu.exitInitializationMode()
    twin.initialize(y=0.1, u_max=2.0)
    assert c.value("u_max") == 2.0
    assert_same_as_twin(c, twin, 0.0, steps=20)


def test_zero_limit_without_saturation_is_accepted(controller):
    controller.setup(y=0.1, u_max=0.0, saturate=False)
    controller.fmu.exitInitializationMode()
    controller.step(0.0, H)
    assert controller.get("u")[0] == controller.get("u_smc")[0]


def test_saturation_clamps_to_the_corrected_limit(make_controller):
    """After the fix above the limit in force is the corrected one: a large error drives u to it."""
    c = make_controller()
    c.setup(output_feedback=False, u_max=0.0, y=0.0)
    expect_refused(c, c.fmu.exitInitializationMode, "fmi2ExitInitializationMode", "u_max")
    c.set(u_max=2.0)
    c.fmu.exitInitializationMode()
    c.set(xi1=0.5, xi2=0.0, xi3=0.0, xi4=0.0)  # s = 3: far outside the boundary layer
    u, u_smc = c.get("u", "u_smc")
    assert abs(u_smc) > 2.0
    assert u == math.copysign(2.0, u_smc)


# --- the step-size warning --------------------------------------------------------------------

def trusted_step(eps, p):
    return 0.1 * eps ** (4.0 / (p + 2))


def numbers_in(message):
    return [float(x) for x in re.findall(r"[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?", message)]


def names_step(message, value):
    return any(math.isclose(x, value, rel_tol=1e-3) for x in numbers_in(message))


def run_steps(c, h, n, derivatives=0, t0=0.0):
    """n steps of h with y = y_at(t) (and its first `derivatives` derivatives); returns the statuses."""
    statuses = []
    t = t0
    for _ in range(n):
        c.set(y=y_at(t))
        if derivatives:
            d = [-0.3 * math.sin(3 * t), -0.9 * math.cos(3 * t), 2.7 * math.sin(3 * t)]
            c.set_input_derivatives("y", d[:derivatives])
        statuses.append(c.step(t, h))
        t += h
    return statuses


def warnings_of(c):
    return c.log(fmi2Warning)


def test_one_warning_over_many_large_steps(make_controller):
    eps, h = 1e-3, 1e-4
    trusted = trusted_step(eps, 0)  # 1e-7
    c = make_controller()
    c.initialize(y=y_at(0.0), eps=eps, y_extrapolation_order=0)
    statuses = run_steps(c, h, 200)
    assert statuses[0] == fmi2Warning, f"first large step returned {statuses[0]}, not fmi2Warning"
    assert statuses[1:] == [fmi2OK] * 199, "later steps must return fmi2OK (the warning is given once)"
    warned = warnings_of(c)
    assert len(warned) == 1, "\n".join(map(str, warned))
    (w,) = warned
    assert w.category == "logStatusWarning"
    assert names_step(w.message, trusted), f"message does not name the trusted step {trusted:g}: {w.message}"
    # Once per instance, not once per process: a second instance warns again.
    other = make_controller()
    other.initialize(y=y_at(0.0), eps=eps, y_extrapolation_order=0)
    assert run_steps(other, h, 3) == [fmi2Warning, fmi2OK, fmi2OK]
    assert len(warnings_of(other)) == 1


def test_no_warning_below_the_threshold(controller):
    eps, h = 0.1, 1e-3
    assert h < trusted_step(eps, 3)
    controller.initialize(y=y_at(0.0), eps=eps, y_extrapolation_order=3)
    assert run_steps(controller, h, 200) == [fmi2OK] * 200
    assert warnings_of(controller) == []


@pytest.mark.parametrize("p", [0, 1, 2, 3])
def test_warning_threshold_for_each_extrapolation_order(make_controller, p):
    eps = 0.01
    trusted = trusted_step(eps, p)
    below, above = make_controller(), make_controller()
    for c in (below, above):
        c.initialize(y=y_at(0.0), eps=eps, y_extrapolation_order=p)
    assert run_steps(below, 0.95 * trusted, 10) == [fmi2OK] * 10
    assert warnings_of(below) == []
    assert run_steps(above, 1.05 * trusted, 10) == [fmi2Warning] + [fmi2OK] * 9
    (w,) = warnings_of(above)
    assert names_step(w.message, trusted), f"expected {trusted:.4g} in: {w.message}"


@pytest.mark.parametrize("order", [1, 2, 3])
def test_input_derivatives_set_the_reconstruction_order(make_controller, order):
    """With y_extrapolation_order = 0, the master's derivatives of y (orders 1..order) decide the rule."""
    eps = 0.01
    trusted = trusted_step(eps, order)
    assert trusted > trusted_step(eps, 0)
    below, above = make_controller(), make_controller()
    for c in (below, above):
        c.initialize(y=y_at(0.0), eps=eps, y_extrapolation_order=0)
    assert run_steps(below, 0.95 * trusted, 10, derivatives=order) == [fmi2OK] * 10, \
        "\n".join(map(str, warnings_of(below)))
    assert run_steps(above, 1.05 * trusted, 10, derivatives=order) == [fmi2Warning] + [fmi2OK] * 9
    (w,) = warnings_of(above)
    assert names_step(w.message, trusted), f"expected {trusted:.4g} in: {w.message}"


def test_hold_without_derivatives_warns_where_derivatives_would_not(controller):
    """Control for the test above: the same step without derivatives falls under the order-0 rule."""
    eps = 0.01
    h = 0.95 * trusted_step(eps, 3)
    controller.initialize(y=y_at(0.0), eps=eps, y_extrapolation_order=0)
    assert run_steps(controller, h, 3) == [fmi2Warning, fmi2OK, fmi2OK]
    (w,) = warnings_of(controller)
    assert names_step(w.message, trusted_step(eps, 0)), w.message
