"""Hostile-caller tests: both FMUs' shared libraries called directly through ctypes with NULL
pointers, calls in forbidden states, wrong types, unknown value references, non-finite values,
bad steps, bad communication points, unknown log categories and double frees, in co-simulation and
in model exchange (every function of each interface in every state where the standard forbids it,
those of the other interface everywhere; nx/ni other than the model's; non-finite states and times;
time set before the last accepted time; FMU states of one interface offered to the other), for
FMI 2.0 (dist/<Model>.fmu) and FMI 3.0 (dist/fmi3/<Model>.fmu). One suite, tests/support/hostile/:
the cases written once (cases/) against one small wrapper per standard (fmi2.py, fmi3.py: the
ctypes signatures, the state tables, the neutral calls), each run for both standards where it
applies; the cases of one standard beside them (cases/fmi2_only.py: fmi2Instantiate's refusals;
cases/fmi3_only.py: fmi3Instantiate*'s, nValues other than nValueReferences).

Every case runs in a child process (python -m hostile.driver), so that a crash (a signal) or a hang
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

from hostile import fmi2, fmi3, suite

HERE = Path(__file__).resolve().parents[1] / "support"
FMUS = ("FlexibleJointPlant", "SmcHgoController", "EncoderSensor")
BATCH_TIMEOUT = 30.0  # seconds for a child running several cases
CASE_TIMEOUT = 10.0   # seconds for a child running one case

# Known contract violations: {(model or None for both, case): reason}. Each is xfail(strict=True).
KNOWN_BUGS = {}


def suite_cases(fmi):
    """The names of the cases that run for FMI `fmi`.0."""
    return list(suite.cases(fmi))


def _isolated(name, fmi):
    return suite.cases(fmi)[name][1] or name.split("[")[0].endswith("null")


def _run_child(unzip_dir, names, timeout):
    """Runs names in one child; returns (results by case, the case it died in, how, last call)."""
    proc = subprocess.Popen([sys.executable, "-m", "hostile.driver", str(unzip_dir), *names],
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
    """Every case of the suite that runs for the standard (on the FMI 3.0 archive dist/fmi3/<model>.fmu
    for FMI 3.0), the batched ones in one child, the isolated ones each in its own."""
    dist = Path(request.config.getoption("--dist-dir")).resolve()
    fmu = (dist / "fmi3" if fmi == 3 else dist) / f"{model}.fmu"
    if not fmu.is_file():
        pytest.fail(f"{fmu} does not exist: run `cargo xtask dist` first", pytrace=False)
    unzip_dir = Path(fmpy.extract(str(fmu), str(tmp_path_factory.mktemp(f"hostile{fmi}_{model}"))))
    names = suite_cases(fmi)
    results = run_cases(unzip_dir, [n for n in names if not _isolated(n, fmi)], BATCH_TIMEOUT)
    for n in names:
        if _isolated(n, fmi):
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


@pytest.mark.parametrize("case", suite_cases(2))
def test_hostile(hostile_results, case, request):
    _check(hostile_results, case, request)


@pytest.mark.parametrize("case", suite_cases(3))
def test_hostile_fmi3(hostile_results3, case, request):
    _check(hostile_results3, case, request)


def test_state_table_covers_every_function():
    """Both tables used by the state cases name every function that takes an instance: the 34 of
    the co-simulation API and the 10 of model exchange, less fmi2GetTypesPlatform, fmi2GetVersion
    and fmi2Instantiate; each interface allows the other's functions in no state."""
    from exports import FMI2_CS_FUNCTIONS
    every = (FMI2_CS_FUNCTIONS | set(fmi2.ME_FUNCTIONS)) - set(fmi2.NO_INSTANCE)
    assert len(fmi2.ME_FUNCTIONS) == 10
    assert set(fmi2.ALLOWED_CS) == every and set(fmi2.ALLOWED_ME) == every
    assert all(not fmi2.ALLOWED_CS[f] for f in fmi2.ME_FUNCTIONS)
    assert all(not fmi2.ALLOWED_ME[f] for f in fmi2.CS_FUNCTIONS)
    assert set(fmi2.SIGNATURES) == every | {"fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate"}
    assert fmi2.Ctx2.count_state_calls() > 0


def test_fmi3_tables_cover_every_function():
    """The FMI 3.0 suite names every one of the 75 functions of fmi3Functions.h (test_exports'
    list): the state tables hold those that take an instance, but fmi3FreeInstance and the
    functions for what the FMUs do not have (refused in every state); each interface allows the
    other's functions in no state."""
    from exports import FMI3_FUNCTIONS

    t = fmi3
    assert set(t.SIGNATURES) == FMI3_FUNCTIONS
    assert set(t.ALLOWED_CS) | set(t.UNSUPPORTED) | set(t.NO_INSTANCE) | {"fmi3FreeInstance"} == FMI3_FUNCTIONS
    assert set(t.ALLOWED_CS) == set(t.ALLOWED_ME)
    assert not set(t.ALLOWED_CS) & set(t.UNSUPPORTED)
    assert all(not t.ALLOWED_CS[f] for f in t.ME_ONLY) and all(not t.ALLOWED_ME[f] for f in t.CS_ONLY)
    assert t.Ctx3.count_state_calls() > 0


def test_every_case_runs_for_a_standard():
    """Each case of the register runs for FMI 2.0, FMI 3.0 or both; the cases written once run for both."""
    suite.cases(2)
    assert all(standards and set(standards) <= {2, 3} for _, _, standards in suite.CASES.values())
    shared = [n for n, (_, _, standards) in suite.CASES.items() if set(standards) == {2, 3}]
    assert len(shared) >= 35, shared
