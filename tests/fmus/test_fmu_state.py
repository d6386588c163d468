"""FMU states of both FMUs (canGetAndSetFMUstate, canSerializeFMUstate), through fmpy's FMU2Slave.

- Roll back and redo: fmi2GetFMUstate after some steps, go on, fmi2SetFMUstate, redo the same
  steps: the outputs (and the plant's output derivatives, the controller's step statuses) are the
  same bits. The controller runs in output feedback at eps = 0.001 with a step larger than it
  trusts, so it has warned before the state is taken and must not warn again after a roll back.
- A state serialized from one instance and deserialized into a fresh one (only instantiated)
  continues identically; a previous state passed to fmi2GetFMUstate or fmi2DeSerializeFMUstate is
  reused (the same pointer, new content); fmi2FreeFMUstate sets it to NULL, freeing NULL is fine.
- Damaged bytes (truncated, a flipped byte, another format version or magic, the other model's
  state) and pointers that are not a live state of the FMU (freed, another FMU's, an instance, a
  plain buffer) are refused with fmi2Error and a logged message naming the function, and change
  nothing.
"""

import math
from ctypes import addressof, byref, c_double

import numpy as np
import pytest
from fmpy.fmi2 import fmi2FMUstate, fmi2OK, fmi2Warning

from controller_io import OUTPUTS as CONTROLLER_OUTPUTS
from plant_io import OUTPUTS as PLANT_OUTPUTS
from refusals import expect_refused

PLANT_H = 1e-2
CONTROLLER_H = 1e-3  # > 0.1 eps^(4/5) = 4e-4 s at eps = 0.001: the controller warns once
DERIVATIVES = [(name, k) for name in PLANT_OUTPUTS for k in (1, 2, 3) if (name, k) != ("xi4", 3)]
MAGIC = b"SFJRMFS\0"


def bits(values):
    return np.asarray(values, dtype=np.float64).tobytes()


# --- the two models as a master drives them -----------------------------------------------------

class Run:
    """An instance of one FMU (made by its make_* fixture) as a master drives it: start(), then run(ks),
    the steps ks with the inputs of each step set before it (inputs(k))."""

    def __init__(self, make, name=None):
        self.x = make(name=name)

    def begin(self, steps):
        """start(), then the steps 0 .. steps - 1 (their outputs unread)."""
        self.start()
        self.run(range(steps))


class PlantRun(Run):
    h = PLANT_H

    def start(self):
        self.x.initialize(d_amplitude=0.05, theta1_start=0.2)
        self.inputs(0)

    def inputs(self, k):
        t = k * self.h
        self.x.set(tau=0.3 * math.sin(5 * t))
        if k % 2 == 1:
            self.x.set_input_derivatives("tau", [1.5 * math.cos(5 * t), -7.5 * math.sin(5 * t)])

    def run(self, ks):
        """doStep for each k, then read everything and set the inputs of the next step."""
        vrs = [self.x.vr[n] for n, _ in DERIVATIVES]
        orders = [k for _, k in DERIVATIVES]
        out = []
        for k in ks:
            self.x.step(k * self.h, self.h)
            out.append(bits(self.x.get(*PLANT_OUTPUTS)) + bits(self.x.fmu.getRealOutputDerivatives(vrs, orders)))
            self.inputs(k + 1)
        return out


class ControllerRun(Run):
    h = CONTROLLER_H

    def start(self):
        self.x.initialize(eps=0.001, y=0.1)
        assert self.x.value("output_feedback")
        self.inputs(0)

    def inputs(self, k):
        t = k * self.h
        self.x.set(y=0.1 * math.cos(3 * t))
        if k % 3 == 2:
            self.x.set_input_derivatives("y", [-0.3 * math.sin(3 * t), -0.9 * math.cos(3 * t)])

    def run(self, ks):
        out = []
        for k in ks:
            status = self.x.step(k * self.h, self.h)
            out.append((status, bits(self.x.get(*CONTROLLER_OUTPUTS))))
            self.inputs(k + 1)
        return out


class SensorRun(Run):
    """The encoder with quantization and noise, sampled every 1 ms at steps of 0.4 ms (samples taken at
    communication points and inside steps, held over several), with input derivatives now and then."""

    h = 4e-4

    def start(self):
        self.x.initialize(counts_per_rev=2048, noise_std=1e-3, noise_seed=7, sample_period=1e-3)
        self.inputs(0)

    def inputs(self, k):
        t = k * self.h
        self.x.set(theta=0.5 * math.sin(4 * t))
        if k % 3 == 1:
            self.x.set_input_derivatives("theta", [2.0 * math.cos(4 * t)])

    def run(self, ks):
        out = []
        for k in ks:
            self.x.step(k * self.h, self.h)
            out.append(bits(self.x.get("theta_measured")))
            self.inputs(k + 1)
        return out


@pytest.fixture
def driven(request, model):
    """A factory of driven instances of each FMU in turn (conftest's model): driven() -> PlantRun,
    ControllerRun or SensorRun."""
    run = {"plant": PlantRun, "controller": ControllerRun, "sensor": SensorRun}[model]
    make = request.getfixturevalue(f"make_{model}")
    return lambda name=None: run(make, name)


def warnings(x):
    return len(x.log(fmi2Warning))


# --- capabilities -------------------------------------------------------------------------------

def test_every_fmu_declares_fmu_states(plant_md, controller_md, sensor_md):
    for md in (plant_md, controller_md, sensor_md):
        assert md.coSimulation.canGetAndSetFMUstate
        assert md.coSimulation.canSerializeFMUstate


# --- roll back and redo -------------------------------------------------------------------------

def test_roll_back_and_redo_is_bit_identical(driven):
    a = driven()
    a.begin(5)
    state = a.x.fmu.getFMUstate()
    original = a.run(range(5, 15))
    for _ in range(2):  # the state stays valid after it is set
        a.x.fmu.setFMUstate(state)
        assert a.run(range(5, 15)) == original
    a.x.fmu.freeFMUstate(state)
    assert state.value is None


def test_controller_does_not_warn_again_after_a_roll_back(make_controller):
    c = ControllerRun(make_controller)
    c.start()
    first = c.run(range(3))
    assert first[0][0] == fmi2Warning and warnings(c.x) == 1
    state = c.x.fmu.getFMUstate()
    original = c.run(range(3, 10))
    assert all(status == fmi2OK for status, _ in original)
    c.x.fmu.setFMUstate(state)
    assert c.run(range(3, 10)) == original
    assert warnings(c.x) == 1
    c.x.fmu.freeFMUstate(state)


def test_a_state_from_before_initialization_brings_back_instantiated(make_plant):
    p = PlantRun(make_plant)
    state = p.x.fmu.getFMUstate()
    p.start()
    p.run(range(3))
    p.x.fmu.setFMUstate(state)
    p.x.set(K=0.4)  # a fixed parameter: settable again
    p.x.initialize()
    assert p.x.get("xi3")[0] == pytest.approx(-9.8 * 2 * math.sin(0.1) - 0.8 * 0.1)
    p.x.fmu.freeFMUstate(state)


# --- serialization ------------------------------------------------------------------------------

def test_serialized_state_continues_in_a_fresh_instance(driven):
    a = driven()
    a.begin(5)
    data = state_of(a.x)
    original = a.run(range(5, 15))
    assert data[:8] == MAGIC
    assert a.x.fmu.guid.encode() in data[:64]

    fresh = driven()  # instantiated only: no setupExperiment, no initialization
    restored = fresh.x.fmu.deSerializeFMUstate(data)
    fresh.x.fmu.setFMUstate(restored)
    assert fresh.run(range(5, 15)) == original
    assert warnings(fresh.x) == 0, "the controller's warned flag travels with the state"
    assert fresh.x.fmu.serializeFMUstate(restored) == data
    fresh.x.fmu.freeFMUstate(restored)


def test_previous_states_are_reused(driven):
    a = driven()
    a.begin(2)
    state = a.x.fmu.getFMUstate()
    pointer = state.value
    early = a.x.fmu.serializeFMUstate(state)
    after_early = a.run(range(2, 4))
    a.x.fmu.fmi2GetFMUstate(a.x.fmu.component, byref(state))  # overwrite with the state at step 4
    assert state.value == pointer
    late = a.x.fmu.serializeFMUstate(state)
    after_late = a.run(range(4, 6))
    a.x.fmu.setFMUstate(state)
    assert a.run(range(4, 6)) == after_late
    assert a.x.fmu.deSerializeFMUstate(early, state).value == pointer
    a.x.fmu.setFMUstate(state)
    assert a.run(range(2, 4)) == after_early
    assert late != early
    a.x.fmu.freeFMUstate(state)
    assert state.value is None
    a.x.fmu.freeFMUstate(state)  # freeing NULL is fine


def patched(data, at, value):
    return data[:at] + bytes([value]) + data[at + 1:]


def damaged(data):
    """(what, bytes) pairs of damaged copies of data."""
    guid_len = int.from_bytes(data[12:16], "little")
    # state (1), time, start time (8 each), stop flag (1), stop time (8), dirty (1), accepted
    # time (8), payload length (8)
    payload = 16 + guid_len + 43
    newer = int.from_bytes(data[8:12], "little") + 1
    return [
        ("truncated", data[:-1]),
        ("truncated", data[:5]),
        ("checksum", patched(data, payload + 3, data[payload + 3] ^ 0x01)),
        ("checksum", patched(data, len(data) - 10, data[len(data) - 10] ^ 0x80)),
        ("version", data[:8] + newer.to_bytes(4, "little") + data[12:]),
        ("magic", b"X" + data[1:]),
        ("more than", data + b"\0"),
    ]


def state_of(x):
    """Serialized current state, without keeping it."""
    s = x.fmu.getFMUstate()
    data = x.fmu.serializeFMUstate(s)
    x.fmu.freeFMUstate(s)
    return data


def test_damaged_bytes_are_refused_and_change_nothing(driven):
    a = driven()
    a.begin(3)
    data = state_of(a.x)
    kept = a.x.fmu.getFMUstate()
    kept_bytes = a.x.fmu.serializeFMUstate(kept)
    before = state_of(a.x)
    for what, bad in damaged(data):
        for previous in (fmi2FMUstate(), kept):
            pointer = previous.value
            [message] = expect_refused(a.x, lambda: a.x.fmu.deSerializeFMUstate(bad, previous),
                                       "fmi2DeSerializeFMUstate")
            assert what in message.message, message
            assert previous.value == pointer
    assert a.x.fmu.serializeFMUstate(kept) == kept_bytes, "the state passed for reuse is untouched"
    assert state_of(a.x) == before, "the instance is untouched"
    a.x.fmu.freeFMUstate(kept)


def test_the_other_models_state_is_refused_by_its_guid(make_plant, make_controller):
    p, c = PlantRun(make_plant), ControllerRun(make_controller)
    p.start()
    c.start()
    for source, target in ((p, c), (c, p)):
        [message] = expect_refused(target.x, lambda: target.x.fmu.deSerializeFMUstate(state_of(source.x)),
                                   "fmi2DeSerializeFMUstate")
        assert source.x.fmu.guid in message.message and "GUID" in message.message


# --- pointers that are not a live state ---------------------------------------------------------

def test_foreign_and_freed_pointers_are_refused(make_plant, make_controller):
    p, c = PlantRun(make_plant), ControllerRun(make_controller)
    p.start()
    c.start()
    plant_state = p.x.fmu.getFMUstate()
    buffer = (c_double * 64)()
    foreign = {
        "another FMU's state": plant_state.value,
        "an instance": c.x.fmu.component,
        "a plain buffer": addressof(buffer),
        "a misaligned pointer": addressof(buffer) + 1,
    }
    before = state_of(c.x)
    for what, pointer in foreign.items():
        s = fmi2FMUstate(pointer)
        [message] = expect_refused(c.x, lambda: c.x.fmu.setFMUstate(s), "fmi2SetFMUstate")
        assert "not a live FMU state of SmcHgoController" in message.message, what
        expect_refused(c.x, lambda: c.x.fmu.serializeFMUstate(s), "fmi2SerializedFMUstateSize")
        expect_refused(c.x, lambda: c.x.fmu.freeFMUstate(s), "fmi2FreeFMUstate")
        assert s.value == pointer, "a refused free does not clear the pointer"
        expect_refused(c.x, lambda: c.x.fmu.fmi2GetFMUstate(c.x.fmu.component, byref(s)), "fmi2GetFMUstate")
        expect_refused(c.x, lambda: c.x.fmu.deSerializeFMUstate(before, s), "fmi2DeSerializeFMUstate")
        assert s.value == pointer
    expect_refused(c.x, lambda: c.x.fmu.setFMUstate(fmi2FMUstate()), "fmi2SetFMUstate")
    assert state_of(c.x) == before
    # A freed state: the pointer given to fmi2FreeFMUstate is set to NULL, a copy of it is refused.
    copy = fmi2FMUstate(plant_state.value)
    p.x.fmu.freeFMUstate(plant_state)
    assert plant_state.value is None
    expect_refused(p.x, lambda: p.x.fmu.setFMUstate(copy), "fmi2SetFMUstate")
    expect_refused(p.x, lambda: p.x.fmu.freeFMUstate(copy), "fmi2FreeFMUstate")
