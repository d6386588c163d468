"""The closed loop in a second, independent importer: libcosim 0.11.2 (libcosimpy 0.0.6, which loads
FMUs with FMI Library), in both feedback modes, against fmpy runs of the same FMUs.

How libcosim's fixed-step algorithm couples the FMUs (libcosim src/cosim/algorithm/
fixed_step_algorithm.cpp and slave_simulator.cpp; the FMI calls were also traced through the FMUs'
logFmiCalls messages):

* Time is integer nanoseconds. Step k is fmi2DoStep(t_k, h_k) with t_k = (k * step_ns) / 1e9 and
  h_k = t_{k+1} - t_k, both computed in double, so h_k varies in its last bits (1e-4 s = 100000 ns
  gives h = 0.0001, 0.00009999999999999996, ...); fmi2SetupExperiment gets startTime = 0 and no stop
  time. The test's own replica uses exactly these numbers.
* Stepping is Jacobi: at each step every FMU first gets the input values queued for it, then all FMUs
  do their doStep over [t_k, t_k+1] (in any order, possibly in parallel), then each reads its own
  outputs, and only then are connected outputs copied to the queued inputs for the next step. So an
  input over [t_k, t_k+1] is the connected output as read right after the previous doStep: for the
  plant, tau = u as the controller computed it at t_k with the xi it had been given at t_k-1.
* Initialization: fmi2SetupExperiment + fmi2EnterInitializationMode for each FMU, outputs read; then
  (number of FMUs) = 2 rounds of "set queued inputs, read outputs, transfer" in initialization mode;
  then "set queued inputs, fmi2ExitInitializationMode, read outputs, transfer". The first step thus
  uses outputs read right after fmi2ExitInitializationMode, which are also the observer's samples at
  step 0. Start values given with cosim_execution_set_*_initial_value reach the FMUs before any
  output is read in initialization.

Consequence for the comparison: in output feedback neither FMU has direct feedthrough on a
connected path (the plant has none, and u depends on xi1..xi4 only, which are not connected), so the
Jacobi values equal what the fmpy master's Gauss-Seidel order plant -> controller -> plant computes,
and libcosim is compared with sfjrm_cosim.masters.cosim.cosimulate directly. In state feedback u depends at once on
the connected xi1..xi4: libcosim's plant gets u one step late (u(xi(t_k-1)) over [t_k, t_k+1]), so
libcosim is compared with a Jacobi replica written here on fmpy's FMU2Slave (same FMUs, same call
order and time grid), and the Gauss-Seidel master is shown to differ from it.

Tolerance 1e-9 (max abs difference over the run of theta1 [rad] and u [N.m]): the two importers run
the same binaries on the same values, so only the time grids' last-bit differences (k * 1e-4 versus
k * 100000 / 1e9) can separate them. libcosim runs in a child process (libcosim_run.py), since it
ends its host process on some failed loads (a slave that failed to load segfaults
cosim_execution_add_slave; the runner checks for it and reports the error instead).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi2 import fmi2True

from controller_io import nominal_u
from sfjrm_cosim.masters.case import CONTROLLER_OUTPUTS, PLANT_OUTPUTS, XI, Case
from sfjrm_cosim.masters.cosim import Unit, cosimulate

HERE = Path(__file__).resolve().parents[1] / "support"
STEP_NS = 100_000  # 1e-4 s, exact in ns
STOP = 2.0
STEPS = int(round(STOP * 1e9 / STEP_NS))
TOL = 1e-9
PLANT_START = {"d_amplitude": 0.02}
COLUMNS = ["time"] + PLANT_OUTPUTS + CONTROLLER_OUTPUTS
CAUSALITY = {0: "input", 1: "parameter", 2: "output", 3: "calculatedParameter", 4: "local", 5: "independent"}
VARIABILITY = {0: "constant", 1: "fixed", 2: "tunable", 3: "discrete", 4: "continuous"}
TYPE = {0: "Real", 1: "Integer", 2: "String", 3: "Boolean"}


def run_child(config, tmp):
    """libcosim_run.py on config in a child process: (completed process, report or None)."""
    cfg, out = tmp / "config.json", tmp / "samples.npy"
    cfg.write_text(json.dumps(config))
    env = dict(os.environ, TMPDIR=str(tmp))  # libcosim unpacks the FMUs there
    run = subprocess.run([sys.executable, str(HERE / "libcosim_run.py"), str(cfg), str(out)],
                         capture_output=True, text=True, timeout=600, env=env, cwd=tmp)
    lines = [line for line in run.stdout.splitlines() if line.startswith("RESULT ")]
    return run, (json.loads(lines[-1][len("RESULT "):]) if lines else None)


def run_libcosim(plant_fmu, controller_fmu, output_feedback, tmp, steps=STEPS, controller=None):
    """libcosim_run.py in a child process; returns (samples, report); report["log"] is what the child
    printed (libcosim's log, with the FMUs' messages, goes to stdout)."""
    try:
        import libcosimpy  # noqa: F401
    except ImportError as e:
        pytest.fail(f"libcosimpy is not installed ({e}); it is pinned in tests/requirements.txt", pytrace=False)
    config = {"plant_fmu": str(plant_fmu), "controller_fmu": str(controller_fmu), "step_ns": STEP_NS,
              "steps": steps, "output_feedback": output_feedback, "plant": PLANT_START,
              "controller": controller or {}}
    run, report = run_child(config, tmp)
    if run.returncode != 0 or not report or not report["ok"]:
        pytest.fail(f"libcosim child ended with {run.returncode} "
                    f"({'signal ' + str(-run.returncode) if run.returncode < 0 else 'exit code'}); "
                    f"report: {report}\noutput:\n{(run.stdout + run.stderr)[-4000:]}", pytrace=False)
    report["log"] = run.stdout + "\n" + run.stderr
    return np.load(tmp / "samples.npy"), report


def jacobi_cosimulate(plant_fmu, controller_fmu, output_feedback):
    """libcosim's fixed-step coupling (see the module docstring) replayed on fmpy's FMU2Slave.

    Returns rows like libcosim's observer: the outputs read after fmi2ExitInitializationMode (row 0)
    and after each doStep (row k + 1), on the grid t_k = k * STEP_NS / 1e9.
    """
    plant, ctrl = Unit(plant_fmu, "plant_jacobi"), Unit(controller_fmu, "controller_jacobi")
    try:
        plant.set(PLANT_START)
        ctrl.set({"output_feedback": output_feedback})
        vr_p, vr_c = plant.vr(PLANT_OUTPUTS), ctrl.vr(CONTROLLER_OUTPUTS)
        xi_index = [PLANT_OUTPUTS.index(n) for n in XI]
        ctrl_in = ctrl.vr(["y"] + (XI if not output_feedback else []))
        plant_in = plant.vr(["tau"])

        def transfer(p, c):
            """Connected outputs -> the inputs queued for each FMU."""
            to_ctrl = [p[0]] + ([p[i] for i in xi_index] if not output_feedback else [])
            return to_ctrl, [c[0]]

        def read():
            return plant.slave.getReal(vr_p), ctrl.slave.getReal(vr_c)

        def put(queued):
            if queued is not None:
                ctrl.slave.setReal(ctrl_in, queued[0])
                plant.slave.setReal(plant_in, queued[1])

        for unit in (plant, ctrl):
            unit.slave.setupExperiment(startTime=0.0)
            unit.slave.enterInitializationMode()
        queued = None
        for _ in range(2):  # one round per FMU
            put(queued)
            queued = transfer(*read())
        put(queued)
        for unit in (plant, ctrl):
            unit.slave.exitInitializationMode()
        rows = np.empty((STEPS + 1, len(COLUMNS)))
        times = np.arange(STEPS + 1, dtype=np.int64) * STEP_NS / 1e9
        p, c = read()
        rows[0] = [times[0], *p, *c]
        queued = transfer(p, c)
        for k in range(STEPS):
            put(queued)
            h = times[k + 1] - times[k]
            for unit in (plant, ctrl):
                unit.slave.doStep(currentCommunicationPoint=times[k], communicationStepSize=h,
                                  noSetFMUStatePriorToCurrentPoint=fmi2True)
            p, c = read()
            rows[k + 1] = [times[k + 1], *p, *c]
            queued = transfer(p, c)
        return np.rec.fromarrays(rows.T, names=COLUMNS)
    finally:
        plant.close()
        ctrl.close()


def max_diff(a, b, name):
    assert len(a[name]) == len(b[name]), f"{name}: {len(a[name])} vs {len(b[name])} samples"
    return float(np.max(np.abs(np.asarray(a[name]) - np.asarray(b[name]))))


def assert_agree(a, b, what):
    diffs = {n: max_diff(a, b, n) for n in ("theta1", "u")}
    assert all(d <= TOL for d in diffs.values()), f"{what}: max |difference| {diffs} > {TOL:g}"


def co_simulate_all(output_feedback, plant_fmu, controller_fmu, tmp):
    libcosim, report = run_libcosim(plant_fmu, controller_fmu, output_feedback, tmp)
    jacobi = jacobi_cosimulate(plant_fmu, controller_fmu, output_feedback)
    master = cosimulate(Case(step=STEP_NS / 1e9, stop_time=STOP, output_feedback=output_feedback,
                             plant=PLANT_START, plant_fmu=plant_fmu, controller_fmu=controller_fmu))
    return {"libcosim": libcosim, "report": report, "jacobi": jacobi, "master": master}


@pytest.fixture(scope="module")
def ofc(plant_fmu, controller_fmu, tmp_path_factory):
    """Output feedback: libcosim, the Jacobi replica and the fmpy master."""
    return co_simulate_all(True, plant_fmu, controller_fmu, tmp_path_factory.mktemp("libcosim_ofc"))


@pytest.fixture(scope="module")
def sfc(plant_fmu, controller_fmu, tmp_path_factory):
    """State feedback (output_feedback = false, xi1..xi4 connected)."""
    return co_simulate_all(False, plant_fmu, controller_fmu, tmp_path_factory.mktemp("libcosim_sfc"))


@pytest.fixture(params=["ofc", "sfc"])
def runs(request):
    return request.getfixturevalue(request.param)


def test_libcosim_samples_every_communication_point(runs):
    lc = runs["libcosim"]
    k = np.arange(STEPS + 1)
    assert np.array_equal(lc["step"], k), "observer steps are not 0..N"
    assert np.array_equal(lc["time_ns"], k * STEP_NS), "observer times are not k * step"
    assert lc["theta1"][0] == 0.1, "row 0 is not the initial state (theta1_start = 0.1)"
    assert np.all(np.isfinite(np.column_stack([lc[n] for n in PLANT_OUTPUTS + CONTROLLER_OUTPUTS])))
    assert runs["report"]["final_time_ns"] == STEPS * STEP_NS


def test_libcosim_matches_the_jacobi_replica(runs):
    assert_agree(runs["libcosim"], runs["jacobi"], "libcosim vs the Jacobi replica on fmpy")


def test_output_feedback_libcosim_matches_the_fmpy_master(ofc):
    assert_agree(ofc["libcosim"], ofc["master"], "libcosim vs sfjrm_cosim.masters.cosim.cosimulate (OFC)")


def test_state_feedback_coupling_order_matters(sfc):
    """In state feedback the Gauss-Seidel master is not libcosim's Jacobi scheme: u comes a step
    later in libcosim. Shows the replica above is needed and that the comparison can tell them apart."""
    du = max_diff(sfc["libcosim"], sfc["master"], "u")
    dtheta = max_diff(sfc["libcosim"], sfc["master"], "theta1")
    assert du > 1e3 * TOL and dtheta > 10 * TOL, f"libcosim SFC equals Gauss-Seidel: du {du:g}, dtheta1 {dtheta:g}"


def test_state_feedback_u_reaches_libcosim_one_step_late(sfc):
    """libcosim's u sampled at t_k+1 (and applied over [t_k+1, t_k+2]) is eq 28 on the plant's xi at
    t_k (the spec's formula with the default parameters), not on its xi at t_k+1."""
    lc = sfc["libcosim"]
    xi = np.column_stack([lc[n] for n in XI])
    late = np.array([nominal_u(x)[0] for x in xi[:-1]])
    now = np.array([nominal_u(x)[0] for x in xi[1:]])
    u = lc["u"][1:]
    scale = np.maximum(1.0, np.abs(u))
    assert np.max(np.abs(u - late) / scale) <= 1e-12, "u(t_k+1) is not eq 28 on xi(t_k)"
    assert np.max(np.abs(u - now) / scale) > 1e-6, "u(t_k+1) is eq 28 on xi(t_k+1): no delay"


def test_libcosim_reads_the_model_descriptions_as_fmpy_does(runs, plant_md, controller_md):
    report = runs["report"]
    for md, found in ((plant_md, report["plant_variables"]), (controller_md, report["controller_variables"])):
        assert sorted(found) == sorted(v.name for v in md.modelVariables)
        for v in md.modelVariables:
            vr, kind, causality, variability = found[v.name]
            assert (vr, TYPE[kind], CAUSALITY[causality], VARIABILITY[variability]) == \
                (v.valueReference, v.type, v.causality, v.variability), v.name


def test_libcosim_run_logs_no_fmu_warning_or_error(runs):
    bad = [line for line in runs["report"]["log"].splitlines()
           if "FMI status=" in line and "status=ok" not in line]
    assert bad == [], "\n".join(bad)


def test_libcosim_shows_the_controller_step_warning(plant_fmu, controller_fmu, tmp_path):
    """Control for the test above: a step too large for eps (1e-4 > 0.1 eps^2 = 1e-7 with y held)
    gives the controller's one warning, and libcosim passes it to its log."""
    _, report = run_libcosim(plant_fmu, controller_fmu, True, tmp_path, steps=10,
                             controller={"eps": 1e-3, "y_extrapolation_order": 0})
    warned = [line for line in report["log"].splitlines() if "FMI status=warning" in line]
    assert len(warned) == 1, report["log"][-3000:]
    assert "1.000e-7" in warned[0] or "1e-07" in warned[0], warned[0]


def test_runner_reports_a_failed_load(controller_fmu, tmp_path):
    """The harness can fail: an FMU libcosim cannot load is reported (exit 2, libcosim's reason),
    and the child does not die by a signal."""
    broken = tmp_path / "broken.fmu"
    broken.write_bytes(b"not a zip archive")
    run, report = run_child({"plant_fmu": str(broken), "controller_fmu": str(controller_fmu), "step_ns": STEP_NS,
                             "steps": 1, "output_feedback": True}, tmp_path)
    assert run.returncode == 2, (run.returncode, run.stdout[-2000:], run.stderr[-2000:])
    assert report and not report["ok"] and "zip" in report["error"].lower(), report
