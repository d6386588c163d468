"""The packed FlexibleJointPlant.fmu: fmutool rejects a broken copy of it, and packing is reproducible
(both FMUs and the SSP). The checks of both FMUs are in test_fmu_package.py."""

import re
import shutil
import subprocess
import time
import zipfile
from pathlib import Path

import pytest

from package_checks import fmutool_check


def rewrite_model_description(src, dst, edit):
    """Copy the FMU src to dst with modelDescription.xml replaced by edit(text)."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == "modelDescription.xml":
                data = edit(data.decode("utf-8")).encode("utf-8")
            zout.writestr(info, data)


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
    return {str(p.relative_to(out_dir)): p.read_bytes() for p in sorted(out_dir.rglob("*")) if p.is_file()}


@pytest.mark.slow
def test_packing_twice_gives_identical_bytes(request, repo_root, tmp_path):
    """A packing now, into a new directory, gives the bytes of the archives packed before it (--dist-dir,
    by `cargo xtask test` or `cargo xtask dist`): a wall-clock timestamp would differ (zip stores them at
    2 s resolution), and so would any unsorted or machine-dependent entry."""
    packed = Path(request.config.getoption("--dist-dir")).resolve()
    first = {str(p.relative_to(packed)): p.read_bytes() for p in sorted(packed.rglob("*"))
             if p.is_file() and p.suffix in (".fmu", ".ssp")}
    newest = max(p.stat().st_mtime for p in packed.rglob("*.fmu"))
    time.sleep(max(0.0, newest + 2.1 - time.time()))  # at least one zip timestamp tick since the first packing
    second = _pack(repo_root, tmp_path / "again")
    assert {"FlexibleJointPlant.fmu", "SmcHgoController.fmu", "EncoderSensor.fmu", "SfjrmClosedLoop.ssp",
            "SfjrmClosedLoopEncoder.ssp", "fmi3/FlexibleJointPlant.fmu", "fmi3/SmcHgoController.fmu",
            "fmi3/EncoderSensor.fmu"} <= set(first)
    assert sorted(first) == sorted(second)
    for name in first:
        assert first[name] == second[name], (
            f"{name} differs between two packings (or {packed} was packed for other platforms or from other "
            "sources: run `cargo xtask dist` again)")
