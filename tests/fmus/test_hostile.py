"""Hostile-caller tests: both FMUs' shared libraries called directly through ctypes with NULL
pointers, calls in forbidden states, wrong types, unknown value references, non-finite values,
bad steps, bad communication points, unknown log categories and double frees, in co-simulation and
in model exchange (every function of each interface in every state where the standard forbids it,
those of the other interface everywhere; nx/ni other than the model's; non-finite states and times;
time set before the last accepted time; FMU states of one interface offered to the other)
(tests/support/hostile_driver.py holds the cases and the FMI 2.0 state tables they are derived from). The
same for the FMI 3.0 entry points of the FMI 3.0 archives dist/fmi3/<Model>.fmu (tests/support/hostile_fmi3.py:
the FMI 3.0 state tables, fmi3Instantiate* with NULL or wrong tokens and no logger, nValues other
than nValueReferences, fmi3DoStep's NULL outputs and lastSuccessfulTime, serialization into buffers
too small, damaged bytes, and the functions for what the FMUs do not have).

Every case runs in a child process (tests/support/hostile_driver.py), so that a crash (a signal) or a hang
(a timeout) fails that case instead of killing pytest. Cases where a crash is unlikely share a
child; a case that could crash (NULL pointers, double frees) or hang (step sizes) gets its own.
When a shared child dies, the case it was running is failed with the last call it announced and
the remaining cases run in a new child.

Each case asserts the contract of README.md ("How the FMUs behave towards a master"): fmi2Error
(fmi3Error),
an Error message through the logger naming the function, no change to the instance (its
serialized FMU state is the same bytes before and after), and a later allowed call succeeds.

    pytest tests/fmus/test_hostile.py --dist-dir dist
"""

import json
import signal
import subprocess
import sys
from pathlib import Path

import fmpy
import pytest

import hostile_driver as driver
import hostile_fmi3

HERE = Path(__file__).resolve().parents[1] / "support"
FMUS = ("FlexibleJointPlant", "SmcHgoController", "EncoderSensor")
BATCH_TIMEOUT = 30.0  # seconds for a child running several cases
CASE_TIMEOUT = 10.0   # seconds for a child running one case

# Known contract violations: {(model or None for both, case): reason}. Each is xfail(strict=True).
KNOWN_BUGS = {}


def _isolated(name, cases=driver.CASES):
    return cases[name][1] or name.split("[")[0].endswith("null")


def _run_child(unzip_dir, names, timeout):
    """Runs names in one child; returns (results by case, the case it died in, how, last call)."""
    proc = subprocess.Popen([sys.executable, str(HERE / "hostile_driver.py"), str(unzip_dir), *names],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=HERE)
    try:
        out, err = proc.communicate(timeout=timeout)
        how = None if proc.returncode == 0 else (
            f"killed by signal {signal.Signals(-proc.returncode).name}" if proc.returncode < 0
            else f"exited with status {proc.returncode}")
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        how = f"hung (no answer within {timeout:g} s, killed)"
    results = {}
    for line in out.splitlines():
        if line.startswith("{"):
            r = json.loads(line)
            results[r["case"]] = r
    lines = err.splitlines()
    started = [ln[6:] for ln in lines if ln.startswith("START ")]
    last_start = max((k for k, ln in enumerate(lines) if ln.startswith("START ")), default=-1)
    calls = [ln[5:] for ln in lines[last_start + 1:] if ln.startswith("CALL ")]
    died_in = started[-1] if how and started and started[-1] not in results else None
    if how and died_in is None:
        died_in = next((n for n in names if n not in results), None)
    tail = err.strip().splitlines()[-5:]
    return results, died_in, how, (calls[-1] if calls else None), tail


def run_cases(unzip_dir, names, timeout):
    """All of names, restarting after a crash or a hang; {case: result dict}."""
    results, pending = {}, list(names)
    while pending:
        got, died_in, how, last_call, tail = _run_child(unzip_dir, pending, timeout)
        results.update(got)
        if how is None:
            break
        if died_in is None:  # died before the first case: report it on all of them
            for n in pending:
                results.setdefault(n, {"case": n, "ok": False, "calls": 0,
                                       "detail": f"the child {how} before any case: {tail}"})
            break
        results[died_in] = {"case": died_in, "ok": False, "calls": 0,
                            "detail": f"CRASH/HANG: the child {how} in this case"
                                      + (f", during: {last_call}" if last_call else "")
                                      + f"; stderr tail: {tail}"}
        pending = [n for n in pending if n not in results]
    return results


class _Counts:
    """Prints how many cases and calls were tried, at the end of the session."""

    def __init__(self):
        self.rows = {}

    def pytest_terminal_summary(self, terminalreporter):
        if not self.rows:
            return
        terminalreporter.section("hostile calls")
        for model, results in self.rows.items():
            by_category = {}
            for name, r in results.items():
                cat = name.split("[")[0]
                n_cases, n_calls = by_category.get(cat, (0, 0))
                by_category[cat] = (n_cases + 1, n_calls + r.get("calls", 0))
            total = sum(r.get("calls", 0) for r in results.values())
            terminalreporter.write_line(
                f"{model}: {len(results)} cases, {total} checked calls; "
                + ", ".join(f"{c}: {n} cases/{k} calls" for c, (n, k) in sorted(by_category.items())))


@pytest.fixture(scope="session")
def hostile_counts(request):
    counts = _Counts()
    request.config.pluginmanager.register(counts, "hostile_counts")
    return counts


def _hostile_results(request, tmp_path_factory, hostile_counts, model, fmi):
    """Every case of the standard's suite (hostile_driver.CASES, or hostile_fmi3.CASES3 on the FMI 3.0
    archive dist/fmi3/<model>.fmu), the batched ones in one child, the isolated ones each in its own."""
    dist = Path(request.config.getoption("--dist-dir")).resolve()
    fmu = (dist / "fmi3" if fmi == 3 else dist) / f"{model}.fmu"
    if not fmu.is_file():
        pytest.fail(f"{fmu} does not exist: run `cargo xtask dist` first", pytrace=False)
    unzip_dir = Path(fmpy.extract(str(fmu), str(tmp_path_factory.mktemp(f"hostile{fmi}_{model}"))))
    cases = driver.CASES if fmi == 2 else hostile_fmi3.CASES3
    names = list(cases)
    results = run_cases(unzip_dir, [n for n in names if not _isolated(n, cases)], BATCH_TIMEOUT)
    for n in names:
        if _isolated(n, cases):
            results.update(run_cases(unzip_dir, [n], CASE_TIMEOUT))
    hostile_counts.rows[model if fmi == 2 else f"{model} (FMI 3.0)"] = results
    return model, results


@pytest.fixture(scope="module", params=FMUS)
def hostile_results(request, tmp_path_factory, hostile_counts):
    return _hostile_results(request, tmp_path_factory, hostile_counts, request.param, 2)


@pytest.fixture(scope="module", params=FMUS)
def hostile_results3(request, tmp_path_factory, hostile_counts):
    return _hostile_results(request, tmp_path_factory, hostile_counts, request.param, 3)


def _check(results, case, request):
    model, results = results
    reason = KNOWN_BUGS.get((model, case)) or KNOWN_BUGS.get((None, case))
    if reason:
        request.applymarker(pytest.mark.xfail(reason=reason, strict=True))
    r = results.get(case)
    assert r is not None, f"{model} {case}: no result"
    assert r["ok"], f"{model} {case}: {r['detail']}"


@pytest.mark.parametrize("case", list(driver.CASES))
def test_hostile(hostile_results, case, request):
    _check(hostile_results, case, request)


@pytest.mark.parametrize("case", list(hostile_fmi3.CASES3))
def test_hostile_fmi3(hostile_results3, case, request):
    _check(hostile_results3, case, request)


def test_state_table_covers_every_function():
    """Both tables used by the state cases name every function that takes an instance: the 34 of
    the co-simulation API and the 10 of model exchange, less fmi2GetTypesPlatform, fmi2GetVersion
    and fmi2Instantiate; each interface allows the other's functions in no state."""
    from exports import FMI2_CS_FUNCTIONS
    every = (FMI2_CS_FUNCTIONS | set(driver.ME_FUNCTIONS)) - {
        "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate"}
    assert len(driver.ME_FUNCTIONS) == 10
    assert set(driver.ALLOWED) == every and set(driver.ALLOWED_ME) == every
    assert all(not driver.ALLOWED[f] for f in driver.ME_FUNCTIONS)
    assert all(not driver.ALLOWED_ME[f] for f in driver.CS_FUNCTIONS)
    assert set(driver.SIGNATURES) == every | {"fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate"}
    assert driver.count_state_calls() > 0


def test_fmi3_tables_cover_every_function():
    """The FMI 3.0 suite names every one of the 75 functions of fmi3Functions.h (test_exports'
    list): the state tables hold those that take an instance, but fmi3FreeInstance and the
    functions for what the FMUs do not have (refused in every state); each interface allows the
    other's functions in no state."""
    from exports import FMI3_FUNCTIONS

    t = hostile_fmi3
    assert set(t.SIGNATURES3) == FMI3_FUNCTIONS
    assert set(t.ALLOWED3) | set(t.UNSUPPORTED3) | set(t.NO_INSTANCE3) | {"fmi3FreeInstance"} == FMI3_FUNCTIONS
    assert set(t.ALLOWED3) == set(t.ALLOWED3_ME)
    assert all(not t.ALLOWED3[f] for f in t.ME_ONLY3) and all(not t.ALLOWED3_ME[f] for f in t.CS_ONLY3)
    assert t.count_state_calls3() > 0
