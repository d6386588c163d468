"""Memory safety of both FMUs under valgrind memcheck, driven by the C master tests/c_master/cosim_driver.c.

- closed-loop (output feedback, and state feedback): no invalid access, no use of uninitialised
  values, and the same final theta1 as the same driver run natively (bit-identical printout) and as
  the fmpy master sfjrm_cosim.masters.cosim (to 1e-12). The run exercises get/serialize/deserialize/set FMU state
  mid-run and refused calls (unknown value reference, NaN, doStep in the wrong state).
- cycles: many instantiate ... free cycles of each FMU (with FMU states) leak nothing
  ("definitely lost" and "indirectly lost" both 0 bytes).
- me-loop: both FMUs instantiated for model exchange, the closed loop integrated by fixed-step RK4
  (event iterations, nominals, event indicators, FMU states through bytes mid-run, refused calls:
  NaN state, nx/ni other than the model's, time NaN and before the accepted time, NULL arrays,
  fmi2DoStep, calls in the wrong mode): no memcheck error, nothing lost, and the final theta1 and
  xi_hat1 bit-identical natively, under valgrind and in tests/c_master/test_threads.py's Python integrator of
  the same loop through ctypes.
- fmi3 closed loop: the closed loop above through the FMI 3.0 functions (500 steps, FMU states through
  bytes, 14 refused calls): bit for bit the FMI 2.0 run's final values, no memcheck error, nothing lost.
- the hostile suite (tests/support/hostile/), through FMI 2.0 and FMI 3.0, under memcheck.

valgrind is required: the tests fail (they do not skip) when it is missing.
"""

import re
import shutil
import struct
import subprocess
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import pytest

from fmu_binaries import unzip_all, unzip_both

TESTS = Path(__file__).resolve().parents[1]
SOURCE = TESTS / "c_master" / "cosim_driver.c"
STOP_TIME = 2.0
STEP = 1e-4
CYCLES = 1000
VALGRIND = ["valgrind", "--tool=memcheck", "--error-exitcode=99", "--leak-check=full",
            "--errors-for-leak-kinds=definite,indirect", "--track-origins=yes"]

PLANT_VARS = ["theta1", "omega1", "theta2", "omega2", "xi1", "xi2", "xi3", "xi4", "d", "tau"]
CTRL_VARS = ["u", "u_smc", "s", "xi_hat1", "xi_hat2", "xi_hat3", "xi_hat4", "y", "xi1", "xi2", "xi3",
             "xi4", "output_feedback"]


def unpacked(request, tmp_path_factory, unzip, folder):
    """unzip (fmu_binaries' unzip_both or unzip_all) of the archives in --dist-dir into a new folder;
    an archive that is not there fails the test, saying so."""
    try:
        return unzip(request.config.getoption("--dist-dir"), tmp_path_factory.mktemp(folder))
    except FileNotFoundError as e:
        pytest.fail(str(e), pytrace=False)


@pytest.fixture(scope="module")
def fmus(request, tmp_path_factory):
    return unpacked(request, tmp_path_factory, unzip_both, "mem_fmus")


@pytest.fixture(scope="module")
def all_fmus(request, tmp_path_factory):
    """The plant, the controller and the encoder."""
    return unpacked(request, tmp_path_factory, unzip_all, "mem_all_fmus")


@pytest.fixture(scope="module")
def driver(tmp_path_factory):
    if shutil.which("gcc") is None:
        pytest.fail("gcc is needed to build tests/c_master/cosim_driver.c", pytrace=False)
    exe = tmp_path_factory.mktemp("driver") / "cosim_driver"
    subprocess.run(["gcc", "-O1", "-g", "-Wall", "-Wextra", "-Werror", "-o", str(exe), str(SOURCE),
                    "-ldl", "-lm"], check=True)
    return exe


@pytest.fixture(scope="module")
def valgrind():
    if shutil.which("valgrind") is None:
        pytest.fail("valgrind is not installed: install it (e.g. `apt-get install valgrind`) to run "
                    "the memory tests", pytrace=False)
    return VALGRIND


def common_args(plant, ctrl):
    args = [f"plant.so={plant.so}", f"plant.guid={plant.guid}", f"plant.uri={plant.uri}",
            f"ctrl.so={ctrl.so}", f"ctrl.guid={ctrl.guid}", f"ctrl.uri={ctrl.uri}",
            f"p.unknown_vr={plant.unknown_vr}", f"c.unknown_vr={ctrl.unknown_vr}"]
    args += [f"p.{n}={plant.vr[n]}" for n in PLANT_VARS]
    args += [f"c.{n}={ctrl.vr[n]}" for n in CTRL_VARS]
    return args


def closed_loop_args(plant, ctrl, feedback):
    return ["mode=closed-loop", f"stop={STOP_TIME!r}", f"h={STEP!r}", f"feedback={feedback}",
            *common_args(plant, ctrl)]


def me_loop_args(plant, ctrl, n, h, theta1_start, eps):
    """The C master's model-exchange loop: n RK4 steps of h from theta1_start, the controller at eps."""
    return ["mode=me-loop", f"n={n}", f"h={h!r}", f"theta1_start={theta1_start!r}", f"eps={eps!r}",
            f"c.ni={ctrl.ni}", *common_args(plant, ctrl),
            f"p.theta1_start={plant.vr['theta1_start']}", f"c.eps={ctrl.vr['eps']}", f"c.u={ctrl.vr['u']}"]


def cycles_args(plant, ctrl, n):
    return ["mode=cycles", f"n={n}", *common_args(plant, ctrl),
            f"p.param={plant.vr['theta1_start']}", "p.param_value=0.1",
            f"p.input={plant.vr['tau']}", f"p.output={plant.vr['theta1']}",
            f"c.param={ctrl.vr['eps']}", "c.param_value=0.01",
            f"c.input={ctrl.vr['y']}", f"c.output={ctrl.vr['u']}"]


def run(cmd, timeout=300):
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    return proc


def final_values(stdout):
    """{"theta1": (text, hex), "u": ..., "xi_hat1": ...} from the driver's printout."""
    values = {}
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[0] in ("theta1", "u", "xi_hat1"):
            values[parts[0]] = (parts[1], parts[2])
    return values


def memcheck_errors(stderr):
    m = re.search(r"ERROR SUMMARY: (\d+) errors", stderr)
    assert m, f"no valgrind ERROR SUMMARY in:\n{stderr[-3000:]}"
    return int(m.group(1))


def leak_summary(stderr):
    """{"definitely lost": bytes, "indirectly lost": ..., "possibly lost": ..., "still reachable": ...}."""
    out = {}
    for kind in ("definitely lost", "indirectly lost", "possibly lost", "still reachable"):
        m = re.search(rf"{kind}: ([\d,]+) bytes in ([\d,]+) blocks", stderr)
        if m:
            out[kind] = int(m.group(1).replace(",", ""))
    return out


def lost(stderr):
    """leak_summary; where valgrind says that all heap blocks were freed (it then gives no summary),
    0 bytes definitely and indirectly lost."""
    leaks = leak_summary(stderr)
    if "All heap blocks were freed -- no leaks are possible" in stderr:
        leaks = {"definitely lost": 0, "indirectly lost": 0}
    return leaks


def assert_clean(vg):
    """valgrind's run vg: no memcheck error, exit status 0, nothing definitely or indirectly lost."""
    assert memcheck_errors(vg.stderr) == 0 and vg.returncode == 0, vg.stderr[-6000:]
    leaks = lost(vg.stderr)
    assert leaks.get("definitely lost") == 0 and leaks.get("indirectly lost") == 0, (leaks, vg.stderr[-3000:])


def fmpy_final(plant, ctrl, output_feedback):
    from sfjrm_cosim.masters.cosim import Case, cosimulate

    rows = cosimulate(Case(step=STEP, stop_time=STOP_TIME, output_feedback=output_feedback,
                           plant_fmu=plant.fmu, controller_fmu=ctrl.fmu))
    return float(rows["theta1"][-1]), float(rows["u"][-1])


@pytest.mark.parametrize("feedback", ["output", "state"])
def test_closed_loop_memcheck_clean_and_same_result(feedback, fmus, driver, valgrind):
    plant, ctrl = fmus
    args = closed_loop_args(plant, ctrl, feedback)

    native = run([str(driver), *args])
    assert native.returncode == 0, native.stderr[-3000:]
    assert "state-restore ok" in native.stdout
    assert re.search(r"^refused 12$", native.stdout, re.M), native.stdout
    want = final_values(native.stdout)
    assert set(want) == {"theta1", "u", "xi_hat1"}, native.stdout

    vg = run([*valgrind, str(driver), *args])
    errors = memcheck_errors(vg.stderr)
    assert vg.returncode != 99 and errors == 0, vg.stderr[-6000:]
    assert vg.returncode == 0, vg.stderr[-3000:]
    assert "ERROR SUMMARY: 0 errors" in vg.stderr
    for bad in ("Invalid read", "Invalid write", "uninitialised", "Invalid free", "Mismatched free"):
        assert bad not in vg.stderr, vg.stderr[-6000:]
    # Bit-identical under valgrind and natively.
    assert final_values(vg.stdout) == want, (vg.stdout, native.stdout)

    theta1, u = fmpy_final(plant, ctrl, feedback == "output")
    assert abs(float(want["theta1"][0]) - theta1) <= 1e-12, (want, theta1)
    assert abs(float(want["u"][0]) - u) <= 1e-12, (want, u)


FMI3_STOP = 0.05  # 500 steps of STEP


@pytest.mark.parametrize("feedback", ["output", "state"])
def test_fmi3_closed_loop_memcheck_clean_and_equal_to_fmi2(feedback, fmus, all_fmus3, driver, valgrind):
    """The C master's closed loop (FMU states through bytes mid-run, refused calls) through the FMI 3.0
    functions of the FMI 3.0 archives' libraries (`api=fmi3`: the same loop code, adapters to fmi3*;
    two refusals more, nValues other than nValueReferences and fmi3DoStep without lastSuccessfulTime):
    theta1, u and xi_hat1 bit for bit those of the FMI 2.0 functions; under memcheck 0 errors, nothing
    lost, the same bits."""
    plant, ctrl = fmus
    args2 = [a if not a.startswith("stop=") else f"stop={FMI3_STOP!r}" for a in closed_loop_args(plant, ctrl, feedback)]
    fmi3 = {}
    for label, model in (("plant", "FlexibleJointPlant"), ("ctrl", "SmcHgoController")):
        root = ElementTree.parse(all_fmus3[model] / "modelDescription.xml").getroot()
        so = all_fmus3[model] / "binaries" / "x86_64-linux" / f"{model}.so"
        fmi3.update({f"{label}.guid": root.get("instantiationToken"), f"{label}.so": str(so)})
    args3 = [f"{a.split('=', 1)[0]}={fmi3[a.split('=', 1)[0]]}" if a.split("=", 1)[0] in fmi3 else a
             for a in args2] + ["api=fmi3"]
    assert args3 != args2 + ["api=fmi3"]

    native2 = run([str(driver), *args2])
    native3 = run([str(driver), *args3])
    for native, refused in ((native2, 12), (native3, 14)):
        assert native.returncode == 0, native.stderr[-3000:]
        assert "state-restore ok" in native.stdout
        assert re.search(rf"^refused {refused}$", native.stdout, re.M), native.stdout
    want = final_values(native2.stdout)
    assert set(want) == {"theta1", "u", "xi_hat1"}, native2.stdout
    assert final_values(native3.stdout) == want, (native3.stdout, native2.stdout)  # "%a": bit for bit

    vg = run([*valgrind, str(driver), *args3])
    assert_clean(vg)
    assert final_values(vg.stdout) == want, (vg.stdout, native2.stdout)


def test_cycles_leak_nothing(fmus, driver, valgrind):
    plant, ctrl = fmus
    args = cycles_args(plant, ctrl, CYCLES)
    native = run([str(driver), *args])
    assert native.returncode == 0, native.stderr[-3000:]

    vg = run([*valgrind, str(driver), *args], timeout=600)
    assert f"cycles {CYCLES}" in vg.stdout, vg.stderr[-3000:]
    assert memcheck_errors(vg.stderr) == 0, vg.stderr[-6000:]
    assert vg.returncode == 0, vg.stderr[-6000:]
    leaks = lost(vg.stderr)
    assert leaks.get("definitely lost") == 0, (leaks, vg.stderr[-6000:])
    assert leaks.get("indirectly lost") == 0, (leaks, vg.stderr[-6000:])
    print(f"valgrind leak summary after {CYCLES} cycles of each FMU: {leaks}")


# --- the hostile-caller suite under memcheck ---------------------------------------------------------

# Cases that, by design, hand the FMU pointers to memory that is not (or no longer) what the FMU
# expects: its best-effort check reads the magic tag there, which memcheck rightly reports.
BY_DESIGN_INVALID_READS = {"misc[foreign FMU state pointers]", "free[double free of an instance, best-effort]",
                           "free[double free of an FMU state, best-effort]"}


@pytest.fixture(scope="module")
def all_fmus3(request, tmp_path_factory):
    """The FMI 3.0 archives of the three FMUs, unzipped: {model: directory}."""
    dist = Path(request.config.getoption("--dist-dir")).resolve() / "fmi3"
    out = {}
    for model in ("FlexibleJointPlant", "SmcHgoController", "EncoderSensor"):
        fmu = dist / f"{model}.fmu"
        if not fmu.is_file():
            pytest.fail(f"{fmu} does not exist: run `cargo xtask dist` first", pytrace=False)
        out[model] = tmp_path_factory.mktemp(f"mem3_{model}")
        with zipfile.ZipFile(fmu) as z:
            z.extractall(out[model])
    return out


@pytest.mark.parametrize("fmi", [2, 3], ids=["fmi2", "fmi3"])
@pytest.mark.parametrize("which", [0, 1, 2], ids=["plant", "controller", "sensor"])
def test_hostile_suite_memcheck_clean(which, fmi, all_fmus, all_fmus3, valgrind):
    """Every case of the hostile suite (tests/support/hostile/) that runs for the standard (fmi3: on the FMI
    3.0 archive) but those above, under memcheck: every case passes and memcheck reports no error.
    CPython's own uninitialised-value reports inside libpython are suppressed
    (tests/c_master/cpython.supp: only errors whose top frames are in libpython)."""
    import json
    import sys

    from hostile import suite

    cases = suite.cases(fmi)
    names = [n for n in cases if n not in BY_DESIGN_INVALID_READS]
    unzipped = all_fmus[which].dir if fmi == 2 else all_fmus3[("FlexibleJointPlant", "SmcHgoController",
                                                               "EncoderSensor")[which]]
    support = TESTS / "support"
    run = subprocess.run(
        [*valgrind[:3], f"--suppressions={TESTS / 'c_master' / 'cpython.supp'}", "--errors-for-leak-kinds=none",
         sys.executable, "-m", "hostile.driver", str(unzipped), *names],
        capture_output=True, text=True, timeout=600, cwd=support,
        env={"PYTHONMALLOC": "malloc", "PATH": "/usr/bin:/bin"})
    results = [json.loads(line) for line in run.stdout.splitlines() if line.startswith("{")]
    assert [r["case"] for r in results] == names, run.stderr[-3000:]
    assert all(r["ok"] for r in results), [r for r in results if not r["ok"]]
    summary = re.search(r"ERROR SUMMARY: (\d+) errors", run.stderr)
    assert summary and summary.group(1) == "0" and run.returncode != 99, run.stderr[-6000:]


def test_sensor_driver_memcheck_clean(all_fmus, valgrind, tmp_path):
    """The encoder's C master (tests/c_master/sensor_driver.c: 2000 noisy, quantized samples held over
    four steps, FMU states serialized and restored) under memcheck: 0 errors, nothing lost, the same
    samples as natively."""
    sensor = all_fmus[2]
    exe = tmp_path / "sensor_driver"
    subprocess.run(["gcc", "-O1", "-g", "-Wall", "-Wextra", "-Werror", "-o", str(exe),
                    str(SOURCE.parent / "sensor_driver.c"), "-ldl", "-lm"], check=True)
    names = ("theta", "theta_measured", "counts_per_rev", "noise_std", "noise_seed", "sample_period")
    args = [f"lib={sensor.so}", f"guid={sensor.guid}", "n=2000", "h=0.00025", "counts=4096", "noise=0.001",
            "seed=3", "period=0.001", *(f"vr.{n}={sensor.vr[n]}" for n in names)]
    native = run([str(exe), *args])
    assert native.returncode == 0 and "rollback ok" in native.stdout, native.stderr[-3000:]
    vg = run([*VALGRIND, str(exe), *args], timeout=600)
    assert vg.stdout == native.stdout, "other samples under valgrind"
    assert memcheck_errors(vg.stderr) == 0 and vg.returncode == 0, vg.stderr[-6000:]
    leaks = leak_summary(vg.stderr)  # the library is never unloaded: what it holds stays reachable
    assert leaks.get("definitely lost") == 0 and leaks.get("indirectly lost") == 0, (leaks, vg.stderr[-3000:])


# --- model exchange under memcheck -------------------------------------------------------------------

def test_model_exchange_loop_memcheck_clean_and_same_result(fmus, driver, valgrind):
    from test_threads import ME_STEP, ME_STEPS, Lib, Log, MeLoop

    plant, ctrl = fmus
    theta1_start, eps = 0.1, 0.01
    args = me_loop_args(plant, ctrl, ME_STEPS, ME_STEP, theta1_start, eps)
    native = run([str(driver), *args])
    assert native.returncode == 0, native.stderr[-3000:]
    assert "state-restore ok" in native.stdout
    assert re.search(r"^refused 13$", native.stdout, re.M), native.stdout
    want = final_values(native.stdout)
    assert set(want) == {"theta1", "xi_hat1"}, native.stdout

    vg = run([*valgrind, str(driver), *args])
    assert_clean(vg)
    assert final_values(vg.stdout) == want, (vg.stdout, native.stdout)

    # The same loop and integrator in Python through ctypes, without the detour: the same bits.
    loop = MeLoop(Lib(plant), Lib(ctrl), Log(), "mem", theta1_start, eps)
    try:
        while not loop.advance(ME_STEPS):
            pass
        x = loop.x
    finally:
        loop.close()
    got = {"theta1": x[0], "xi_hat1": x[plant.nx]}
    for name, value in got.items():
        assert struct.pack("<d", float.fromhex(want[name][1])) == struct.pack("<d", value), (name, want[name], value)
