"""`cargo xtask new-model NAME` in a copy of the repository: the scaffold builds, packs (FMI 2.0 and
3.0), passes fmpy's validation and `fmutool -check` as it is, and simulates its first-order lag as
the closed form y(t) = u + (y_start - u) exp(-t / tau) in co-simulation and model exchange."""

import os
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from package_checks import fmutool_check

NAME = "FirstOrderLag"


@pytest.fixture(scope="module")
def scaffold(repo_root, tmp_path_factory):
    """A copy of the repository's tracked and new files, the model added and packed for linux64."""
    copy = tmp_path_factory.mktemp("scaffold") / "repo"
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=repo_root,
                           capture_output=True, check=True).stdout.decode().split("\0")
    for name in filter(None, files):
        source = repo_root / name
        if source.is_file():
            (copy / name).parent.mkdir(parents=True, exist_ok=True)
            (copy / name).write_bytes(source.read_bytes())
    env = dict(os.environ, CARGO_TARGET_DIR=str(copy.parent / "target"))
    new = subprocess.run(["cargo", "xtask", "new-model", NAME], cwd=copy, env=env,
                         capture_output=True, text=True, timeout=900)
    assert new.returncode == 0, new.stderr
    dist = copy / "dist"
    packed = subprocess.run(["cargo", "xtask", "dist", "--platform", "linux64", "--out-dir", str(dist)],
                            cwd=copy, env=env, capture_output=True, text=True, timeout=1800)
    assert packed.returncode == 0, packed.stderr
    return copy, new, dist


def test_the_scaffold_writes_the_model_in_its_places(scaffold):
    copy, new, _ = scaffold
    for path in [f"modelDescription/{NAME}.xml", f"modelDescription/doc/{NAME}.html",
                 "src/models/first_order_lag/mod.rs", "fmus/first_order_lag/Cargo.toml",
                 "fmus/first_order_lag/src/lib.rs"]:
        assert (copy / path).is_file(), path
        assert f"wrote {copy / path}" in new.stderr
    assert "    first_order_lag,\n}" in (copy / "src/models/mod.rs").read_text()


@pytest.mark.parametrize("standard", ["2.0", "3.0"])
def test_the_scaffold_packs_and_passes_the_validators(scaffold, standard):
    _, _, dist = scaffold
    fmu = dist / (f"{NAME}.fmu" if standard == "2.0" else f"fmi3/{NAME}.fmu")
    assert validate_fmu(str(fmu)) == []
    code, out = fmutool_check(fmu)
    major = standard[0]
    assert code == 0, out
    assert f"This FMU seems to be compliant with FMI-{standard}." in out, out
    assert f"No semantic error against the FMI-{major} standard." in out, out
    assert not [line for line in out.splitlines() if line.startswith(("ERROR", "CRITICAL"))], out


@pytest.mark.parametrize("standard", ["2.0", "3.0"])
@pytest.mark.parametrize("fmi_type, tolerance", [("CoSimulation", 1e-12), ("ModelExchange", 1e-3)])
def test_the_scaffold_simulates_the_closed_form_of_its_lag(scaffold, standard, fmi_type, tolerance):
    _, _, dist = scaffold
    fmu = dist / (f"{NAME}.fmu" if standard == "2.0" else f"fmi3/{NAME}.fmu")
    tau, y_start, u = 0.5, 2.0, 1.0
    signal = np.array([(0.0, u), (5.0, u)], dtype=[("time", float), ("u", float)])
    result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=5.0, output_interval=0.01,
                          start_values={"tau": tau, "y_start": y_start}, input=signal)
    closed_form = u + (y_start - u) * np.exp(-result["time"] / tau)
    assert np.max(np.abs(result["y"] - closed_form)) < tolerance
