"""Bad calls every FMU refuses alike, each FMU in turn: the call returns fmi2Error, logs an Error naming
the function and the variable (or value reference), changes nothing, and leaves the instance as usable
as a twin instance that never got the bad call. What only one FMU has is in test_plant_bad_calls.py
and test_controller_bad_calls.py."""

import math

import pytest

from refusals import expect_refused
from twins import TWINS


def unknown_vr(md):
    """A value reference the model does not declare (of any type)."""
    return max(v.valueReference for v in md.modelVariables) + 1000


def test_get_unknown_value_reference(request, model):
    twins = TWINS[model]
    x, twin = twins.pair(request.getfixturevalue(f"make_{model}"))
    unknown = unknown_vr(request.getfixturevalue(f"{model}_md"))
    expect_refused(x, lambda: x.fmu.getReal([x.vr[twins.output], unknown]), "fmi2GetReal", str(unknown))
    twins.assert_same(x, twin, twins.H)


def test_set_unknown_value_reference(request, model):
    twins = TWINS[model]
    x, twin = twins.pair(request.getfixturevalue(f"make_{model}"))
    unknown = unknown_vr(request.getfixturevalue(f"{model}_md"))
    expect_refused(x, lambda: x.fmu.setReal([x.vr[twins.input], unknown], [twins.trial, 1.0]),
                   "fmi2SetReal", str(unknown))
    assert x.get(twins.input)[0] == twins.value, "a refused call must not set the valid part of it"
    twins.assert_same(x, twin, twins.H)


@pytest.mark.parametrize("model, name", [(m, name) for m, twins in TWINS.items() for name in twins.outputs])
def test_output_cannot_be_set(request, model, name):
    twins = TWINS[model]
    x, twin = twins.pair(request.getfixturevalue(f"make_{model}"))
    before = x.get(name)[0]
    expect_refused(x, lambda: x.set(**{name: before + 0.5}), "fmi2SetReal", name)
    assert x.get(name)[0] == before
    twins.assert_same(x, twin, twins.H)


NAN, INF = [math.nan, "nan"], [math.inf, "inf"]
NON_FINITE = {  # the inputs (and the plant's tunable parameters) and the values tried on each
    "plant": (["tau", "tau_d", "d_amplitude", "d_frequency"], [NAN, INF, [-math.inf, "-inf"]]),
    "controller": (["y", "xi4"], [NAN, INF]),
    "sensor": (["theta"], [NAN, INF, [-math.inf, "-inf"]]),
}


@pytest.mark.parametrize("model, name, value", [
    pytest.param(m, name, value, id=f"{m}-{name}-{value_id}")
    for m, (names, values) in NON_FINITE.items() for name in names for value, value_id in values])
def test_non_finite_input_or_tunable(request, model, name, value):
    twins = TWINS[model]
    x, twin = twins.pair(request.getfixturevalue(f"make_{model}"))
    before = x.get(name)[0]
    expect_refused(x, lambda: x.set(**{name: value}), "fmi2SetReal", name)
    assert x.get(name)[0] == before
    twins.assert_same(x, twin, twins.H)
