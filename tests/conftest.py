"""Fixtures for the FlexibleJointPlant FMU tests.

Run from the repository root after `cargo xtask dist`:

    .venv/bin/python -m pytest tests [--steps=1e-2,1e-3,1e-4] [--dist-dir=dist]
"""

import itertools
from pathlib import Path

import fmpy
import pytest
from fmpy.fmi2 import FMU2Slave

import fmu_log
from plant_io import Plant

REPO = Path(__file__).resolve().parent.parent
PLANT_FMU = "FlexibleJointPlant.fmu"


def pytest_addoption(parser):
    parser.addoption("--steps", default="1e-2,1e-3,1e-4",
                     help="comma-separated communication step sizes for the open-loop runs")
    parser.addoption("--dist-dir", default=str(REPO / "dist"),
                     help="directory holding the packed FMUs (default: <repo>/dist)")


def pytest_configure(config):
    # Also registered here, for runs that do not pick up tests/pytest.ini (e.g. plain `pytest` at the root).
    config.addinivalue_line("markers", "slow: runs cargo to pack the FMUs again (part of the default run)")


def pytest_generate_tests(metafunc):
    if "comm_step" in metafunc.fixturenames:
        steps = [float(s) for s in metafunc.config.getoption("--steps").split(",") if s.strip()]
        metafunc.parametrize("comm_step", steps, ids=[f"h={h:g}" for h in steps], scope="module")


@pytest.fixture(scope="session")
def repo_root():
    return REPO


@pytest.fixture(scope="session")
def plant_fmu(request):
    path = Path(request.config.getoption("--dist-dir")).resolve() / PLANT_FMU
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo xtask dist` in {REPO} first", pytrace=False)
    return path


@pytest.fixture(scope="session")
def plant_md(plant_fmu):
    return fmpy.read_model_description(str(plant_fmu))


@pytest.fixture(scope="session")
def plant_dir(plant_fmu, tmp_path_factory):
    """The FMU unzipped once for the session (fmpy.extract)."""
    return Path(fmpy.extract(str(plant_fmu), str(tmp_path_factory.mktemp("plant_fmu"))))


@pytest.fixture(scope="session")
def log_sink():
    return fmu_log.sink()


_instance_numbers = itertools.count(1)


@pytest.fixture
def make_plant(plant_md, plant_dir, log_sink):
    """Factory of instantiated plants (Plant wrapping an FMU2Slave) whose log messages are captured.

    make_plant(guid=None, name=None, logging_on=True) -> Plant. Each instance gets a unique instance name
    (or name), used to find its messages in the log. All instances are terminated and freed at teardown.
    """
    created = []

    def make(guid=None, name=None, logging_on=True):
        fmu = FMU2Slave(guid=plant_md.guid if guid is None else guid,
                        modelIdentifier=plant_md.coSimulation.modelIdentifier,
                        unzipDirectory=str(plant_dir),
                        instanceName=name or f"plant{next(_instance_numbers)}")
        try:
            fmu.instantiate(callbacks=log_sink.callbacks, loggingOn=logging_on)
        except Exception:
            fmu.freeLibrary()
            raise
        plant = Plant(fmu, plant_md, log_sink)
        created.append(plant)
        return plant

    yield make

    for plant in reversed(created):
        try:
            plant.fmu.terminate()
        except fmpy.fmi1.FMICallException:
            pass  # e.g. never initialized: terminate is not allowed there
        plant.fmu.freeInstance()


@pytest.fixture
def plant(make_plant):
    return make_plant()
