"""The packed FMUs, each in turn: validity (fmpy, fmutool), zip layout, the packed description as its
source with the GUID filled in, the GUID, and the binary's version and GUID check. What only one FMU
has is in test_plant_package.py and test_controller_package.py."""

import re
import tomllib
import uuid
import zipfile

import pytest
from fmpy.validation import validate_fmu

from instances import MODELS
from package_checks import assert_zip_layout, fmutool_check


@pytest.fixture
def fmu(request, model):
    return request.getfixturevalue(f"{model}_fmu")


@pytest.fixture
def md(request, model):
    return request.getfixturevalue(f"{model}_md")


@pytest.fixture
def make(request, model):
    return request.getfixturevalue(f"make_{model}")


def test_fmpy_validation_finds_no_problem(fmu):
    assert validate_fmu(str(fmu)) == []


def test_fmutool_check_passes(fmu):
    code, out = fmutool_check(fmu)
    assert code == 0, out
    assert "This FMU seems to be compliant with FMI-2.0." in out, out
    assert "No semantic error against the FMI-2 standard." in out, out
    assert not [line for line in out.splitlines() if line.startswith(("ERROR", "CRITICAL"))], out


def test_zip_layout(fmu, model):
    assert_zip_layout(fmu, MODELS[model])


def test_packed_description_is_the_source_with_its_guid(fmu, md, model, repo_root):
    """modelDescription/<Model>.xml is the single source: packed = source with its GUID and the
    crate's version (Cargo.toml) filled in."""
    source = (repo_root / "modelDescription" / f"{MODELS[model]}.xml").read_text(encoding="utf-8")
    version = tomllib.loads((repo_root / "Cargo.toml").read_text())["workspace"]["package"]["version"]
    with zipfile.ZipFile(fmu) as z:
        packed = z.read("modelDescription.xml").decode("utf-8")
    assert source.count('guid="@GUID@"') == 1
    assert source.count('version="@VERSION@"') == 1
    assert md.guid != "@GUID@"
    assert packed == source.replace('guid="@GUID@"', f'guid="{md.guid}"').replace(
        'version="@VERSION@"', f'version="{version}"')
    assert md.version == version
    assert md.author and md.copyright and md.license


def test_guid_is_a_braced_uuid(md):
    guid = md.guid
    assert re.fullmatch(r"\{[0-9a-fA-F]{8}(-[0-9a-fA-F]{4}){3}-[0-9a-fA-F]{12}\}", guid), guid
    assert str(uuid.UUID(guid)).lower() == guid[1:-1].lower()


def test_binary_reports_fmi_2_0(make):
    instance = make()
    assert instance.fmu.getVersion() == "2.0"
    assert instance.fmu.getTypesPlatform() == "default"


def test_instantiation_checks_the_guid(md, make):
    other = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, md.guid)) + "}"
    assert other != md.guid
    with pytest.raises(Exception, match="Failed to instantiate"):
        make(guid=other)
    assert make().fmu.component  # the right GUID is accepted
