"""Bad calls to FlexibleJointPlant: each returns fmi2Error, logs an Error naming the function (and the
variable), changes nothing, and leaves the instance as usable as a twin instance that never got the bad
call. The bad calls both FMUs refuse alike are in test_bad_calls.py."""

import math
import re
import subprocess
import sys
import uuid
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi2 import fmi2Error

import reference as ref
from plant_io import STATE
from refusals import expect_refused, mentions
from twins import PlantTwins

H = PlantTwins.H
twins = PlantTwins.pair
assert_same_as_twin = PlantTwins.assert_same
PHYSICAL = ("M", "L", "g", "K", "I", "J", "max_step")


@pytest.fixture(scope="module")
def start(plant_md):
    return {v.name: float(v.start) for v in plant_md.modelVariables if v.start is not None}


def refused_before_init_then_usable(make_plant, start, name, value):
    plant, twin = make_plant(), make_plant()
    expect_refused(plant, lambda: plant.set(**{name: value}), "fmi2SetReal", name)
    for p in (plant, twin):
        p.initialize()
    assert plant.get(name)[0] == start[name]
    assert_same_as_twin(plant, twin, 0.0)


@pytest.mark.parametrize("value", [math.nan, math.inf], ids=["nan", "inf"])
@pytest.mark.parametrize("name", ["M", "K", "J", "theta1_start", "omega2_start", "max_step"])
def test_non_finite_parameter_before_init(make_plant, start, name, value):
    refused_before_init_then_usable(make_plant, start, name, value)


@pytest.mark.parametrize("value", [0.0, -1.0])
@pytest.mark.parametrize("name", PHYSICAL)
def test_non_physical_parameter_before_init(make_plant, start, name, value):
    refused_before_init_then_usable(make_plant, start, name, value)


@pytest.mark.parametrize("name", ["K", "M", "J", "theta1_start", "max_step"])
def test_fixed_parameter_after_initialization(make_plant, start, name):
    plant, twin = twins(make_plant)
    expect_refused(plant, lambda: plant.set(**{name: 1.25 * start[name]}), "fmi2SetReal", name)
    assert plant.get(name)[0] == start[name]
    assert_same_as_twin(plant, twin, H)


def test_tunable_parameter_after_initialization_is_accepted(make_plant):
    """Control for the test above: the refusal is specific to fixed parameters."""
    plant, twin = twins(make_plant)
    plant.set(d_amplitude=0.05)
    assert plant.get("d_amplitude")[0] == 0.05
    assert plant.get("d")[0] == pytest.approx(-0.01 + 0.05 * math.sin(2.0 * H), rel=1e-12)
    plant.step(H, H)
    twin.step(H, H)
    assert plant.get("omega2")[0] != twin.get("omega2")[0]


def test_do_step_before_initialization(make_plant):
    plant, twin = make_plant(), make_plant()
    expect_refused(plant, lambda: plant.step(0.0, H), "fmi2DoStep")
    for p in (plant, twin):
        p.initialize()
    assert_same_as_twin(plant, twin, 0.0)


@pytest.mark.parametrize("h", [-H, 0.0, math.nan, math.inf], ids=["negative", "zero", "nan", "inf"])
def test_do_step_with_bad_step_size(make_plant, h):
    plant, twin = twins(make_plant)
    expect_refused(plant, lambda: plant.step(H, h), "fmi2DoStep")
    assert_same_as_twin(plant, twin, H)


@pytest.mark.parametrize("t", [0.0, 2 * H, H + 1e-6, math.nan], ids=["repeat", "skip", "gap", "nan"])
def test_do_step_not_at_end_of_previous_step(make_plant, t):
    plant, twin = twins(make_plant)
    expect_refused(plant, lambda: plant.step(t, H), "fmi2DoStep")
    assert_same_as_twin(plant, twin, H)


@pytest.mark.parametrize("wrong", ["{" + str(uuid.uuid4()) + "}", "{bad-%d-%x-guid}"], ids=["uuid", "percent"])
def test_instantiate_with_wrong_guid(make_plant, log_sink, wrong):
    name = "wrong-guid-" + uuid.uuid4().hex[:8]
    with pytest.raises(Exception, match="Failed to instantiate"):
        make_plant(guid=wrong, name=name)
    errors = log_sink.of(name, fmi2Error)
    assert any(mentions(r.message, "fmi2Instantiate") for r in errors), \
        "no Error message naming fmi2Instantiate:\n" + "\n".join(map(str, log_sink.of(name)))
    # Messages go through printf-style formatting (fmpy's proxy, like most importers): a message that
    # quotes the caller's GUID must show it verbatim, not with its "%d" expanded.
    quoting = [r.message for r in errors if "bad-" in r.message]
    assert all(wrong in m for m in quoting), quoting
    plant = make_plant()  # a fresh instance in the same process works
    plant.initialize()
    plant.step(0.0, H)
    z_ref = ref.solve(ref.Params(), ref.PAPER_X0, [0.0, H], lambda t: 0.0, lambda t: 0.0)[-1]
    assert np.allclose(plant.get(*STATE), z_ref, rtol=0, atol=1e-9)


def test_process_survives_all_bad_calls(request):
    """The bad calls above and those of test_bad_calls.py, run in a child process: it must end normally,
    not by a signal."""
    here = Path(__file__)
    run = subprocess.run(
        [sys.executable, "-m", "pytest", str(here), str(here.parent / "test_bad_calls.py"), "-q", "-p", "no:cacheprovider",
         "-k", "not process_survives", "--dist-dir", request.config.getoption("--dist-dir")],
        cwd=here.parent, capture_output=True, text=True, timeout=600)
    tail = (run.stdout + run.stderr)[-3000:]
    assert run.returncode in (0, 1), f"child pytest ended with {run.returncode}:\n{tail}"
    assert re.search(r"\d+ (passed|failed)", run.stdout), tail
