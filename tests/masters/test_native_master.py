"""The native master (master/, Rust; `sfjrm_native` in the venv) against the fmpy master, the
reference: the same array bit for bit on every kind of case, the same rows in the campaign and the
sensor study, a foreign FMU (the PythonFMU plant), the command `sfjrm-master`, and clear errors for a
missing, damaged or mismatched archive and for an FMU's Error status."""

import dataclasses
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from sfjrm_cosim.jobs.campaign.runner import run_case
from sfjrm_cosim.masters.case import COLUMNS, Case
from sfjrm_cosim.masters.cosim import cosimulate
from sfjrm_cosim.metrics import estimate_limits
from sfjrm_cosim.trajectory import RestToRest

import sfjrm_native

PERTURBED = {"M": 1.13, "L": 0.91, "K": 0.27, "I": 0.55, "J": 0.0071, "d_amplitude": 0.03, "d_frequency": 4.2}


@pytest.fixture(scope="module")
def limits(dist_dir):
    """The remedies' estimate limits, as the main job computes them (on the reference master)."""
    return estimate_limits(cosimulate(Case(step=1e-3, output_feedback=False, plant_fmu=dist_dir / "FlexibleJointPlant.fmu",
                                           controller_fmu=dist_dir / "SmcHgoController.fmu")))


def cases(limits):
    # The FMI 3.0 tracking move lasts 1.7 s: its duration**k are inexact (pow rounds), as the
    # default move's 2**k are not.
    encoder = {"counts_per_rev": 4096, "noise_std": 1e-4, "noise_seed": 3}
    return {
        "state feedback": Case(step=1e-3, output_feedback=False),
        "output feedback as published": Case(step=1e-4, stop_time=3.0, ctrl={"eps": 0.01}),
        "output feedback with the remedies": Case(step=5e-4, ctrl={"eps": 0.01, "observer_init_from_y": True, **limits}),
        "input derivatives": Case(step=1e-3, stop_time=3.0, derivatives=True, ctrl={"eps": 0.1}),
        "inputs start at zero": Case(step=1e-3, stop_time=3.0, inputs_start_at_zero=True, ctrl={"eps": 0.1}),
        "cyclic steps": Case(step=[1e-3, 5e-4, 2.5e-4], stop_time=3.3, ctrl={"eps": 0.1}),
        "tracking through the encoder": Case(step=1e-3, stop_time=4.0, reference=RestToRest(), sensor=encoder,
                                             ctrl={"eps": 0.05}),
        "FMI 3.0 state feedback": Case(step=1e-3, stop_time=3.0, fmi=3, output_feedback=False),
        "FMI 3.0 tracking through the encoder": Case(step=1e-3, stop_time=4.0, fmi=3, reference=RestToRest(0.2, -0.3, 0.13, 1.7),
                                                     sensor={"counts_per_rev": 4096.0}, ctrl={"eps": 0.05}),
        "perturbed plant of the campaign": Case(step=1e-3, output_feedback=False, plant=PERTURBED,
                                                ctrl={"disturbance_bound": 50}),
    }


CASE_NAMES = list(cases({}))


def in_dist(case: Case, dist_dir) -> Case:
    """The case on the archives of ``dist_dir`` (FMI 3.0 ones under fmi3/)."""
    fmus = {k: dist_dir / f"{m}.fmu" for k, m in (("plant_fmu", "FlexibleJointPlant"),
                                                   ("controller_fmu", "SmcHgoController"), ("sensor_fmu", "EncoderSensor"))}
    if case.fmi == 3:
        fmus = {k: p.parent / "fmi3" / p.name for k, p in fmus.items()}
    return dataclasses.replace(case, fmi=2, **fmus)


def table(r) -> np.ndarray:
    return np.column_stack([r[c] for c in COLUMNS])


@pytest.mark.parametrize("name", CASE_NAMES)
def test_both_masters_give_the_same_array_bit_for_bit(name, limits, dist_dir):
    case = in_dist(cases(limits)[name], dist_dir)
    reference = cosimulate(case)
    native = cosimulate(dataclasses.replace(case, master="native"))
    assert native.dtype.names == reference.dtype.names == tuple(COLUMNS)
    a, b = table(reference), table(native)
    assert a.shape == b.shape
    # Bit for bit: the same bytes (a NaN or -0.0 included), not merely equal values.
    assert a.tobytes() == b.tobytes(), f"{name}: first difference at row {np.argwhere(a != b)[0][0]}"
    # The case did what it says: a closed loop that moved (not a trace of zeros).
    assert np.max(np.abs(a[:, 1])) > 1e-3


def test_a_foreign_fmu_runs_on_both_masters_alike(tmp_path_factory, dist_dir):
    """The PythonFMU plant (pythonfmu's FMI 2.0 binary, a Python model) in place of ours."""
    from sfjrm_cosim.pyfmu.build import build

    python_plant = build(tmp_path_factory.mktemp("pythonfmu"))
    case = Case(step=1e-2, stop_time=1.0, output_feedback=False, plant_fmu=python_plant,
                controller_fmu=dist_dir / "SmcHgoController.fmu")
    a, b = table(cosimulate(case)), table(cosimulate(dataclasses.replace(case, master="native")))
    assert a.tobytes() == b.tobytes()
    assert 0 < np.max(np.abs(a[:, 1])) < 1.0


def test_campaign_and_sensor_rows_are_the_same_on_both_masters(dist_dir):
    from sfjrm_cosim.jobs.campaign import driver, sampling
    from sfjrm_cosim.jobs.sensor_study import grid, task
    from sfjrm_cosim.jobs.sensor_study.job import remedies

    configs = driver.configurations(dist_dir, 10.0)
    blobs = {k: (dist_dir / f"{m}.fmu").read_bytes() for k, m in
             (("plant_fmu", "FlexibleJointPlant"), ("controller_fmu", "SmcHgoController"))}
    batch = [(i, s, name, configs[name]) for i, s in enumerate(sampling.draw(3, 1)) for name in configs]
    fmpy_rows = driver.simulate_batch(batch, 10.0, master="fmpy", **blobs)
    assert driver.simulate_batch(batch, 10.0, master="native", **blobs) == fmpy_rows
    assert any(r["stabilized"] for r in fmpy_rows) and all(r["error"] == "" for r in fmpy_rows)

    t = next(t for t in grid.tasks(1) if t.sensor != "ideal" and t.scenario == "tracking")
    ctrl = remedies(dist_dir, grid.scenario(t.scenario))
    blobs["sensor_fmu"] = (dist_dir / "EncoderSensor.fmu").read_bytes()
    assert task.run(t, ctrl, master="native", **blobs) == task.run(t, ctrl, master="fmpy", **blobs)


def test_an_fmu_error_reads_the_same_on_both_masters(dist_dir):
    """A value the plant refuses: the run fails with fmpy's exception text and the FMU's own message."""
    case = Case(step=1e-3, stop_time=1.0, plant={"K": -1.0}, plant_fmu=dist_dir / "FlexibleJointPlant.fmu",
                controller_fmu=dist_dir / "SmcHgoController.fmu")
    r_fmpy, error_fmpy = run_case(case)
    r_native, error_native = run_case(dataclasses.replace(case, master="native"))
    assert r_fmpy is None and r_native is None
    assert error_native == error_fmpy
    assert error_native.startswith("FMICallException: fmi2")
    assert "[plant|Error|" in error_native and "K" in error_native
    with pytest.raises(FMICallException) as raised:
        cosimulate(dataclasses.replace(case, master="native"))
    assert raised.value.logged and all("|Error|" in m for m in raised.value.logged)


def copy_with(src, dest, replace=None, drop=None):
    """A copy of an archive with one member's text replaced, or members dropped."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            if drop and item.filename.startswith(drop):
                continue
            data = zin.read(item.filename)
            if replace and item.filename == "modelDescription.xml":
                data = replace(data.decode()).encode()
            zout.writestr(item, data)
    return dest


def native_error(case: Case) -> str:
    with pytest.raises(sfjrm_native.MasterError) as raised:
        cosimulate(dataclasses.replace(case, master="native"))
    return str(raised.value)


def test_clear_errors_for_bad_archives(tmp_path, dist_dir):
    plant, ctrl = dist_dir / "FlexibleJointPlant.fmu", dist_dir / "SmcHgoController.fmu"
    base = Case(step=1e-2, stop_time=0.1, plant_fmu=plant, controller_fmu=ctrl)

    missing = tmp_path / "absent.fmu"
    assert "absent.fmu: cannot open the archive" in native_error(dataclasses.replace(base, plant_fmu=missing))

    damaged = tmp_path / "damaged.fmu"
    damaged.write_bytes(plant.read_bytes()[:1000])
    assert "damaged.fmu: not a valid FMU (zip) archive" in native_error(dataclasses.replace(base, plant_fmu=damaged))

    no_binary = copy_with(plant, tmp_path / "no_binary.fmu", drop="binaries/")
    assert "has no binary for this platform (binaries/linux64/FlexibleJointPlant.so)" in native_error(
        dataclasses.replace(base, plant_fmu=no_binary))

    # The description's GUID changed: our binary refuses it at fmi2Instantiate and says why.
    other_guid = copy_with(plant, tmp_path / "other_guid.fmu",
                           replace=lambda text: re.sub(r'guid="\{[^}]*\}"', 'guid="{00000000-0000-0000-0000-000000000000}"', text))
    text = native_error(dataclasses.replace(base, plant_fmu=other_guid))
    assert "fmi2Instantiate returned no instance [plant]" in text and "[plant|Error|" in text and "GUID" in text.upper()

    # The same through FMI 3.0: an instantiation token the binary does not know.
    plant3 = dist_dir / "fmi3" / "FlexibleJointPlant.fmu"
    other_token = copy_with(plant3, tmp_path / "other_token.fmu",
                            replace=lambda text: re.sub(r'instantiationToken="\{[^}]*\}"',
                                                        'instantiationToken="{00000000-0000-0000-0000-000000000000}"', text))
    text = native_error(dataclasses.replace(base, plant_fmu=other_token, controller_fmu=dist_dir / "fmi3" / ctrl.name))
    assert "fmi3InstantiateCoSimulation returned no instance [plant]" in text and "[plant|Error|" in text, text

    unparsable = copy_with(ctrl, tmp_path / "unparsable.fmu",
                           replace=lambda text: text.replace('valueReference="', 'valueReference="x', 1))
    text = native_error(dataclasses.replace(base, controller_fmu=unparsable))
    assert re.search(r'unparsable.fmu: modelDescription.xml: line \d+: valueReference "x\d+" is not a number', text), text

    # A start value for a variable the model does not have.
    assert 'has no variable "bogus"' in native_error(dataclasses.replace(base, plant={"bogus": 1.0}))


def test_the_case_refusals_hold_on_the_native_master(dist_dir):
    with pytest.raises(ValueError, match="master must be one of"):
        Case(master="ideal")
    with pytest.raises(ValueError, match="FMI 3.0 does not have"):
        Case(fmi=3, derivatives=True, master="native")
    # FMI 3.0 archives given explicitly with derivatives: the native master refuses them too.
    fmi3 = Case(step=1e-2, stop_time=0.1, derivatives=True, plant_fmu=dist_dir / "fmi3" / "FlexibleJointPlant.fmu",
                controller_fmu=dist_dir / "fmi3" / "SmcHgoController.fmu")
    assert "FMI 3.0 does not have" in native_error(fmi3)


@pytest.fixture(scope="module")
def master_command(repo_root):
    path = repo_root / "target" / "release" / "sfjrm-master"
    if not path.is_file():
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "sfjrm_master", "--bin", "sfjrm-master"],
                       cwd=repo_root, check=True)
    return path


def test_the_command_writes_what_the_fmpy_master_computes(master_command, tmp_path, dist_dir):
    out = tmp_path / "tracking.csv"
    subprocess.run([master_command, "--plant", dist_dir / "FlexibleJointPlant.fmu",
                    "--controller", dist_dir / "SmcHgoController.fmu", "--sensor", dist_dir / "EncoderSensor.fmu",
                    "--step", "1e-3", "--stop-time", "3", "--set", "controller.eps=0.05", "--set", "sensor.counts_per_rev=4096",
                    "--set", "plant.M=1.1", "--reference", "0,1,0.5,2", "--out", out], check=True)
    header = out.read_text().splitlines()[0].split(",")
    assert header == COLUMNS
    written = np.loadtxt(out, delimiter=",", skiprows=1)
    reference = table(cosimulate(Case(step=1e-3, stop_time=3.0, ctrl={"eps": 0.05}, plant={"M": 1.1}, reference=RestToRest(),
                                      sensor={"counts_per_rev": 4096}, plant_fmu=dist_dir / "FlexibleJointPlant.fmu",
                                      controller_fmu=dist_dir / "SmcHgoController.fmu",
                                      sensor_fmu=dist_dir / "EncoderSensor.fmu")))
    # The CSV holds each value's shortest exact decimal: read back, the same doubles.
    assert written.tobytes() == reference.tobytes()


@pytest.mark.parametrize("args, message", [
    (["--set", "plant.M"], "expected UNIT.NAME=VALUE"),
    (["--set", "motor.M=1"], "the unit is plant, controller or sensor"),
    (["--set", "sensor.noise_std=1e-3"], "no --sensor given"),
    (["--set", "plant.M=heavy"], "not true, false or a number"),
    (["--step", "0"], "must be > 0"),
    (["--reference", "0,1,0,0"], "duration must be > 0"),
])
def test_the_command_refuses_bad_arguments_clearly(master_command, dist_dir, args, message):
    done = subprocess.run([master_command, "--plant", dist_dir / "FlexibleJointPlant.fmu",
                           "--controller", dist_dir / "SmcHgoController.fmu", "--stop-time", "0.01", *args],
                          capture_output=True, text=True)
    assert done.returncode == 1 and message in done.stderr, done.stderr


def test_archives_are_opened_once_and_forgotten(tmp_path, dist_dir):
    """A copy of the plant, used and then deleted: the cached archive keeps working until forgotten."""
    plant = shutil.copy(dist_dir / "FlexibleJointPlant.fmu", tmp_path / "plant.fmu")
    case = Case(step=1e-2, stop_time=0.5, output_feedback=False, plant_fmu=plant,
                controller_fmu=dist_dir / "SmcHgoController.fmu", master="native")
    first = table(cosimulate(case))
    plant.unlink()
    assert table(cosimulate(case)).tobytes() == first.tobytes()
    sfjrm_native.forget_archives()
    assert "cannot open the archive" in native_error(case)
