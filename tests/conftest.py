"""Fixtures for the tests of the FMUs (FlexibleJointPlant, SmcHgoController, EncoderSensor).

Run from the repository root after `cargo xtask dist`:

    .venv/bin/python -m pytest tests [--steps=1e-2,1e-3,1e-4] [--dist-dir=dist]

Closed loop (tests/masters/test_closed_loop.py), one case of your choice against the continuous reference:

    .venv/bin/python -m pytest tests/masters/test_closed_loop.py -k cli [--cl-scenario=ofc|sfc] [--cl-step=1e-4]
        [--cl-stop-time=10] [--cl-tol=3e-2] [--plant NAME=VALUE ...] [--ctrl NAME=VALUE ...]
"""

import json
import os
import sys
from pathlib import Path

import fmpy
import pytest

from controller_io import Controller
from instances import MODELS, instances
from plant_io import Plant
from sensor_io import Sensor
from sfjrm_cosim import fmu_log

REPO = Path(__file__).resolve().parent.parent


def pytest_addoption(parser):
    parser.addoption("--steps", default="1e-2,1e-3,1e-4",
                     help="comma-separated communication step sizes for the open-loop runs")
    parser.addoption("--dist-dir", default=str(REPO / "dist"),
                     help="directory holding the packed FMUs (default: <repo>/dist)")
    group = parser.getgroup("closed loop", "the case of test_closed_loop.py -k cli")
    group.addoption("--cl-step", type=float, default=1e-4, help="communication step [s] (default 1e-4)")
    group.addoption("--cl-stop-time", type=float, default=10.0, help="stop time [s] (default 10)")
    group.addoption("--cl-scenario", choices=("ofc", "sfc"), default="ofc",
                    help="ofc: output feedback (y only); sfc: state feedback (xi1..xi4 connected)")
    group.addoption("--cl-tol", type=float, default=3e-2,
                    help="bound on max |theta1 - reference| over the run [rad] (default 3e-2)")
    group.addoption("--plant", action="append", default=[], metavar="NAME=VALUE",
                    help="plant start value, repeatable (e.g. --plant K=0.36 --plant d_amplitude=0.05)")
    group.addoption("--ctrl", action="append", default=[], metavar="NAME=VALUE",
                    help="controller start value, repeatable (e.g. --ctrl eps=0.001 --ctrl observer_init_from_y=true)")


def pytest_configure(config):
    # Also registered here, for runs that do not pick up tests/pytest.ini (e.g. plain `pytest` at the root).
    config.addinivalue_line("markers", "slow: runs cargo to pack the FMUs again (part of the default run)")
    # The jobs run here record their own command lines, not that of a `cargo xtask` around pytest.
    os.environ.pop("SFJRM_COSIM_LAUNCHER", None)


def pytest_generate_tests(metafunc):
    if "comm_step" in metafunc.fixturenames:
        steps = [float(s) for s in metafunc.config.getoption("--steps").split(",") if s.strip()]
        metafunc.parametrize("comm_step", steps, ids=[f"h={h:g}" for h in steps], scope="module")


@pytest.fixture(scope="session")
def repo_root():
    return REPO


def parse_assignments(items, option):
    """["eps=0.001", "saturate=false", "y_extrapolation_order=0"] -> {"eps": 0.001, "saturate": False, ...}."""
    values = {}
    for item in items:
        name, sep, text = item.partition("=")
        name, text = name.strip(), text.strip()
        if not sep or not name or not text:
            raise pytest.UsageError(f"{option} expects NAME=VALUE, got {item!r}")
        if text.lower() in ("true", "false"):
            values[name] = text.lower() == "true"
        else:
            try:
                values[name] = int(text)
            except ValueError:
                try:
                    values[name] = float(text)
                except ValueError:
                    raise pytest.UsageError(f"{option} {item!r}: {text!r} is not a number or true/false") from None
    return values


@pytest.fixture(scope="session")
def cli_closed_loop(request):
    """The closed-loop case given by --cl-step, --cl-stop-time, --cl-scenario, --cl-tol, --plant, --ctrl."""
    opt = request.config.getoption
    return {
        "step": opt("--cl-step"),
        "stop_time": opt("--cl-stop-time"),
        "output_feedback": opt("--cl-scenario") == "ofc",
        "plant": parse_assignments(opt("--plant"), "--plant"),
        "ctrl": parse_assignments(opt("--ctrl"), "--ctrl"),
        "tol": opt("--cl-tol"),
    }


def packed_fmu(request, model):
    """dist/<model>.fmu (or --dist-dir), failing the test with what to do when it is missing."""
    path = Path(request.config.getoption("--dist-dir")).resolve() / f"{model}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo xtask dist` in {REPO} first", pytrace=False)
    return path


@pytest.fixture(scope="session")
def dist_dir(plant_fmu, controller_fmu, sensor_fmu):
    """The folder of the packed archives (FMI 2.0; FMI 3.0 under fmi3/), each checked to exist."""
    return plant_fmu.parent


@pytest.fixture(scope="session")
def plant_fmu(request):
    return packed_fmu(request, MODELS["plant"])


@pytest.fixture(scope="session")
def controller_fmu(request):
    return packed_fmu(request, MODELS["controller"])


@pytest.fixture(scope="session")
def sensor_fmu(request):
    return packed_fmu(request, MODELS["sensor"])


@pytest.fixture(scope="session")
def plant_md(plant_fmu):
    return fmpy.read_model_description(str(plant_fmu))


@pytest.fixture(scope="session")
def controller_md(controller_fmu):
    return fmpy.read_model_description(str(controller_fmu))


@pytest.fixture(scope="session")
def sensor_md(sensor_fmu):
    return fmpy.read_model_description(str(sensor_fmu))


@pytest.fixture(scope="session")
def plant_dir(plant_fmu, tmp_path_factory):
    """The FMU unzipped once for the session (fmpy.extract)."""
    return Path(fmpy.extract(str(plant_fmu), str(tmp_path_factory.mktemp("plant_fmu"))))


@pytest.fixture(scope="session")
def controller_dir(controller_fmu, tmp_path_factory):
    return Path(fmpy.extract(str(controller_fmu), str(tmp_path_factory.mktemp("controller_fmu"))))


@pytest.fixture(scope="session")
def sensor_dir(sensor_fmu, tmp_path_factory):
    return Path(fmpy.extract(str(sensor_fmu), str(tmp_path_factory.mktemp("sensor_fmu"))))


@pytest.fixture(scope="session")
def log_sink():
    return fmu_log.sink()


@pytest.fixture
def make_plant(plant_md, plant_dir, log_sink):
    """Factory of instantiated plants (Plant wrapping an FMU2Slave) whose log messages are captured.

    make_plant(guid=None, name=None, logging_on=True) -> Plant. Each instance gets a unique instance name
    (or name), used to find its messages in the log. All instances are terminated and freed at teardown.
    """
    yield from instances(plant_md, plant_dir, log_sink, Plant, "plant")


@pytest.fixture
def make_controller(controller_md, controller_dir, log_sink):
    """Factory of instantiated controllers (Controller), as make_plant: make_controller(guid=None,
    name=None, logging_on=True) -> Controller, all log categories on by default."""
    yield from instances(controller_md, controller_dir, log_sink, Controller, "controller")


@pytest.fixture
def make_sensor(sensor_md, sensor_dir, log_sink):
    """Factory of instantiated encoders (Sensor), as make_plant."""
    yield from instances(sensor_md, sensor_dir, log_sink, Sensor, "sensor")


@pytest.fixture
def sensor(make_sensor):
    return make_sensor()


@pytest.fixture
def plant(make_plant):
    return make_plant()


@pytest.fixture
def controller(make_controller):
    return make_controller()


@pytest.fixture(params=list(MODELS))
def model(request):
    """Each FMU in turn, by the prefix of its fixtures: "plant" (plant_fmu, plant_md, make_plant, ...),
    "controller" or "sensor"; request.getfixturevalue(f"{model}_fmu") gives the one in use."""
    return request.param


def report_sections():
    """[(title, lines)]: the costs of the Model Exchange loops and the timings of the closed-loop
    reference solutions computed in this process (if any), reported, not asserted."""
    sections = []
    me = sys.modules.get("test_closed_loop_me")
    if me is not None and me.COSTS:
        sections.append(("model exchange loops (sfjrm_cosim.masters.model_exchange)", [f"{name}: {line}" for name, line in me.COSTS]))
    ref = sys.modules.get("sfjrm_cosim.masters.reference")
    if ref is not None and ref.SOLVED:
        lines = [f"{dict(spec.plant)} {dict(spec.ctrl)} 0..{spec.stop_time:g} s: {sol.summary()}"
                 for spec, sol in ref.SOLVED]
        total = sum(sol.seconds for _, sol in ref.SOLVED)
        sections.append(("closed-loop reference solutions", [*lines, f"{len(ref.SOLVED)} cases, {total:.1f} s in all"]))
    return sections


_WORKER_SECTIONS = pytest.StashKey[list]()


def pytest_sessionfinish(session):
    """On a pytest-xdist worker: hand this process's report sections to the controller."""
    workeroutput = getattr(session.config, "workeroutput", None)
    if workeroutput is not None:
        workeroutput["report_sections"] = json.dumps(report_sections())


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    """On the pytest-xdist controller: collect the report sections of a worker that finished."""
    sections = json.loads(getattr(node, "workeroutput", {}).get("report_sections", "[]"))
    node.config.stash.setdefault(_WORKER_SECTIONS, []).extend(sections)


def pytest_terminal_summary(terminalreporter, config):
    """The report sections of this process and of every pytest-xdist worker."""
    for title, lines in [*report_sections(), *config.stash.get(_WORKER_SECTIONS, [])]:
        terminalreporter.section(title)
        for line in lines:
            terminalreporter.write_line(line)


SLOWEST_FIRST = ("test_closed_loop", "test_win64", "test_tracking", "test_memory", "test_campaign_cluster",
                 "test_docs", "test_new_model", "test_threads", "test_paper_job", "test_sensor_study", "test_design", "test_plant_model_exchange")
"""The modules that take longest (`pytest --durations`), run first: `cargo xtask test` hands whole modules
to the pytest-xdist workers (--dist loadfile, each module's fixtures built once), and a long module
started last would leave the other core idle at the end."""


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(SLOWEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.module.__name__ if item.module else "", len(rank)))
