"""The packed FlexibleJointPlant.fmu: validity, layout, reproducibility and GUID."""

import re
import shutil
import subprocess
import time
import uuid
import zipfile
from pathlib import Path

import pytest
from fmpy.validation import validate_fmu
from package_checks import assert_zip_layout, fmutool_check



def rewrite_model_description(src, dst, edit):
    """Copy the FMU src to dst with modelDescription.xml replaced by edit(text)."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == "modelDescription.xml":
                data = edit(data.decode("utf-8")).encode("utf-8")
            zout.writestr(info, data)


def test_fmpy_validation_finds_no_problem(plant_fmu):
    assert validate_fmu(str(plant_fmu)) == []


def test_fmutool_check_passes(plant_fmu):
    code, out = fmutool_check(plant_fmu)
    assert code == 0, out
    assert "This FMU seems to be compliant with FMI-2.0." in out, out
    assert "No semantic error against the FMI-2 standard." in out, out
    assert not [line for line in out.splitlines() if line.startswith(("ERROR", "CRITICAL"))], out


def test_fmutool_check_rejects_a_broken_copy(plant_fmu, tmp_path):
    """The check above can fail: the same tool flags a schema and a semantic error in a copy."""

    def break_it(text):
        text, n1 = re.subn(r'(name="d_frequency" valueReference="\d+") causality="parameter"',
                           r'\1 causality="sideways"', text)
        text, n2 = re.subn(r'(name="theta1" valueReference="\d+".*?<Real [^>]*?)/>',
                           r'\1 start="0"/>', text, flags=re.S)
        assert n1 == 1 and n2 == 1, "modelDescription.xml does not look as expected"
        return text

    broken = tmp_path / "broken.fmu"
    rewrite_model_description(plant_fmu, broken, break_it)
    code, out = fmutool_check(broken)
    assert code == 7, out  # fmu_manipulation_toolbox ExitCode.CHECK_FAILED
    assert "does not validate with FMI standard" in out, out
    assert "Variable 'theta1': a start value is not allowed" in out, out
    assert "error(s) found" in out, out


def test_zip_layout(plant_fmu):
    assert_zip_layout(plant_fmu, "FlexibleJointPlant")


def test_packed_description_is_the_source_with_its_guid(plant_fmu, plant_md, repo_root):
    """modelDescription/FlexibleJointPlant.xml is the single source: packed = source with its GUID filled in."""
    source = (repo_root / "modelDescription" / "FlexibleJointPlant.xml").read_text(encoding="utf-8")
    with zipfile.ZipFile(plant_fmu) as z:
        packed = z.read("modelDescription.xml").decode("utf-8")
    assert source.count('guid="@GUID@"') == 1
    assert plant_md.guid != "@GUID@"
    assert packed == source.replace('guid="@GUID@"', f'guid="{plant_md.guid}"')


def test_guid_is_a_braced_uuid(plant_md):
    guid = plant_md.guid
    assert re.fullmatch(r"\{[0-9a-fA-F]{8}(-[0-9a-fA-F]{4}){3}-[0-9a-fA-F]{12}\}", guid), guid
    assert str(uuid.UUID(guid)).lower() == guid[1:-1].lower()


def test_binary_reports_fmi_2_0(plant):
    assert plant.fmu.getVersion() == "2.0"
    assert plant.fmu.getTypesPlatform() == "default"


def test_instantiation_checks_the_guid(plant_md, make_plant):
    other = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, plant_md.guid)) + "}"
    assert other != plant_md.guid
    with pytest.raises(Exception, match="Failed to instantiate"):
        make_plant(guid=other)
    assert make_plant().fmu.component  # the right GUID is accepted


def _cargo():
    cargo = shutil.which("cargo") or str(Path.home() / ".cargo" / "bin" / "cargo")
    if not Path(cargo).is_file():
        pytest.fail("cargo not found", pytrace=False)
    return cargo


def _pack(repo_root, out_dir):
    out_dir.mkdir(parents=True)
    run = subprocess.run([_cargo(), "xtask", "dist", "--out-dir", str(out_dir)], cwd=repo_root,
                         capture_output=True, text=True, timeout=1800)
    assert run.returncode == 0, run.stdout + run.stderr
    return {p.name: p.read_bytes() for p in sorted(out_dir.iterdir()) if p.is_file()}


@pytest.mark.slow
def test_packing_twice_gives_identical_bytes(repo_root, tmp_path):
    first = _pack(repo_root, tmp_path / "first")
    time.sleep(2.1)  # zip timestamps have a 2 s resolution: a wall-clock timestamp would now differ
    second = _pack(repo_root, tmp_path / "second")
    assert {"FlexibleJointPlant.fmu", "SmcHgoController.fmu", "SfjrmClosedLoop.ssp"} <= set(first)
    assert sorted(first) == sorted(second)
    for name in first:
        assert first[name] == second[name], f"{name} differs between two packings"
