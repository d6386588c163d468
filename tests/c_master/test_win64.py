"""The win64 binaries in each archive: what they import and export, and how they run under Wine.

- Archives: every FMU (in dist/ and inside the SSP) carries binaries/linux64/<id>.so and
  binaries/win64/<id>.dll, and model.png; the SSP holds the same FMU bytes as dist/; no archive
  carries the test-only bcryptprimitives.dll stand-in.
- Imports: each DLL imports only DLLs that every Windows 10+ has (allow-list below, read with
  `x86_64-w64-mingw32-objdump -p`); the check flags a DLL linked against libgcc_s_seh-1.dll.
- Exports: the DLL's export table is exactly the .so's dynamic functions (`nm -D`), which
  test_exports.py checks against the FMI 2.0 and FMI 3.0 APIs.
- Under Wine (one prefix per session, WINEDEBUG=-all): the C master tests/c_master/cosim_driver.c,
  built with mingw-w64, runs the closed loop from the DLLs in both feedback modes with FMU states
  saved, serialized, restored and refused calls; its theta1 and u are compared with the same master
  built with gcc on the .so files. The C hostile subset tests/c_master/hostile_subset.c runs against
  both platforms' libraries: 0 crashes, 0 hangs (a timeout per run). The libm probe
  tests/win64/libm_probe.rs measures, in ulps, how the math functions the models call differ
  between the two platforms, which bounds and explains the closed loop's difference.

The tools come from Debian's packages gcc-mingw-w64-x86-64 and wine (`cargo xtask test` installs them); the
tests fail, with what to install, when they are missing.
"""

import math
import os
import re
import shutil
import struct
import subprocess
import zipfile
from collections import defaultdict
from fractions import Fraction
from pathlib import Path

import pytest

from fmu_binaries import unzip_all
from exports import EXPORTED, FUNCTION_TYPES, dynamic_symbols
from test_memory import closed_loop_args, final_values, me_loop_args, unpacked

TESTS = Path(__file__).resolve().parents[1]
REPO = TESTS.parent
FMUS = ("FlexibleJointPlant", "SmcHgoController", "EncoderSensor")
SSP = "SfjrmClosedLoop.ssp"
# Each SSP and the FMUs it holds.
SSPS = {SSP: FMUS[:2], "SfjrmClosedLoopEncoder.ssp": FMUS}
STAND_IN = "bcryptprimitives.dll"
MINGW_GCC = "x86_64-w64-mingw32-gcc"
MINGW_OBJDUMP = "x86_64-w64-mingw32-objdump"
RUST_TARGET = "x86_64-pc-windows-gnu"

# DLLs every Windows 10 and later has (the API sets are resolved by the loader).
SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "ucrtbase.dll", "advapi32.dll",
               "bcryptprimitives.dll", "ws2_32.dll", "userenv.dll", "user32.dll", "shell32.dll",
               "ole32.dll", "oleaut32.dll", "secur32.dll", "crypt32.dll", "bcrypt.dll"}
SYSTEM_PREFIXES = ("api-ms-win-core-", "api-ms-win-crt-")

# The paper's default case over its full 10 s, both modes (the memory tests run 2 s).
STOP_TIME = 10.0
WINE_TIMEOUT = 120.0  # seconds for one program under Wine (the prefix is made beforehand)
HOSTILE_CASES = ("null", "state", "step", "values", "pointers", "corrupt")
PROBE_N = 100_000


def _tool(name, package):
    path = shutil.which(name)
    if path is None:
        pytest.fail(f"{name} is needed: install Debian's {package} (`cargo xtask test` installs it)", pytrace=False)
    return path


@pytest.fixture(scope="session")
def mingw():
    return _tool(MINGW_GCC, "gcc-mingw-w64-x86-64")


@pytest.fixture(scope="session")
def objdump():
    return _tool(MINGW_OBJDUMP, "binutils-mingw-w64-x86-64")


@pytest.fixture(scope="session")
def wine(tmp_path_factory):
    """(wine command, environment): a fresh prefix for the session, removed with its server after."""
    path = shutil.which("wine") or shutil.which("wine64") or (
        "/usr/lib/wine/wine64" if Path("/usr/lib/wine/wine64").is_file() else None)
    if path is None:
        pytest.fail("wine is needed: install Debian's wine and wine64 (`cargo xtask test` installs it)", pytrace=False)
    env = dict(os.environ, WINEPREFIX=str(tmp_path_factory.mktemp("wineprefix")), WINEDEBUG="-all",
               WINEDLLOVERRIDES="mscoree,mshtml=")  # no Mono/Gecko installer prompts
    env.pop("DISPLAY", None)
    # A persistent server, and the prefix made with Wine's helper processes (services.exe, ...) writing
    # to a file: a helper started by a program's run would inherit the program's stdout and hold it open
    # until it exits, long after the program (subprocess.run waits for that end of file).
    server = shutil.which("wineserver") or "/usr/lib/wine/wineserver64"
    subprocess.run([server, "-p"], env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, timeout=60, check=True)
    log = Path(env["WINEPREFIX"]).parent / "wineboot.log"
    with log.open("w") as out:
        boot = subprocess.run([path, "wineboot", "--init"], env=env, stdin=subprocess.DEVNULL, stdout=out,
                              stderr=subprocess.STDOUT, timeout=300)
    assert boot.returncode == 0, log.read_text()[-3000:]
    yield path, env
    subprocess.run([server, "-k"], env=env, capture_output=True, timeout=60)


def win_path(path):
    """A Linux path as Wine's Z: drive names it."""
    return "Z:" + str(Path(path).resolve()).replace("/", "\\")


@pytest.fixture(scope="session")
def fmus(request, tmp_path_factory):
    return unpacked(request, tmp_path_factory, unzip_all, "win64_fmus")


def dll(unzipped):
    return unzipped.dir / "binaries" / "win64" / f"{unzipped.identifier}.dll"


CFLAGS = ["-O1", "-Wall", "-Wextra", "-Werror"]


@pytest.fixture(scope="session")
def programs(mingw, tmp_path_factory):
    """The test programs, built for both platforms: {name: (linux executable, windows .exe)}, the
    .exe files in one directory with the bcryptprimitives.dll stand-in beside them. Wine 8.0 lacks
    that DLL; Rust's std imports its ProcessPrng (the libm probe does; the FMU DLLs do not, see
    test_dll_imports_only_system_dlls)."""
    if shutil.which("gcc") is None:
        pytest.fail("gcc is needed", pytrace=False)
    out = tmp_path_factory.mktemp("win64_programs")
    built = {}
    for name in ("cosim_driver", "hostile_subset", "sensor_driver"):
        src = TESTS / "c_master" / f"{name}.c"
        subprocess.run(["gcc", *CFLAGS, "-o", str(out / name), str(src), "-ldl", "-lm"], check=True)
        subprocess.run([mingw, *CFLAGS, "-D__USE_MINGW_ANSI_STDIO=1", "-o", str(out / f"{name}.exe"),
                        str(src)], check=True)
        built[name] = (out / name, out / f"{name}.exe")
    subprocess.run([mingw, *CFLAGS, "-shared", "-o", str(out / STAND_IN),
                    str(TESTS / "win64" / "bcryptprimitives.c"), "-ladvapi32"], check=True)
    probe = TESTS / "win64" / "libm_probe.rs"
    rustc = shutil.which("rustc") or str(Path.home() / ".cargo" / "bin" / "rustc")
    subprocess.run([rustc, "-O", "--edition", "2024", "-o", str(out / "libm_probe"), str(probe)], check=True)
    subprocess.run([rustc, "-O", "--edition", "2024", "--target", RUST_TARGET, "-C", f"linker={mingw}",
                    "-C", "link-arg=-static-libgcc", "-o", str(out / "libm_probe.exe"), str(probe)],
                   check=True)
    built["libm_probe"] = (out / "libm_probe", out / "libm_probe.exe")
    return built


def run_wine(wine, exe, args, timeout=WINE_TIMEOUT):
    path, env = wine
    return subprocess.run([path, str(exe), *args], env=env, capture_output=True, text=True,
                          timeout=timeout, cwd=exe.parent)


# --- archives -----------------------------------------------------------------------------------

def _archives(dist):
    """{label: zipfile member names} of every FMU in dist/ and inside the SSPs."""
    out = {}
    for name, models in SSPS.items():
        with zipfile.ZipFile(dist / name) as ssp:
            out[name] = ssp.namelist()
            for model in models:
                with zipfile.ZipFile(ssp.open(f"resources/{model}.fmu")) as z:
                    out[f"{name}:resources/{model}.fmu"] = z.namelist()
                assert ssp.read(f"resources/{model}.fmu") == (dist / f"{model}.fmu").read_bytes(), (
                    f"the {name}'s {model}.fmu is not dist/{model}.fmu")
    for model in FMUS:
        with zipfile.ZipFile(dist / f"{model}.fmu") as z:
            out[f"{model}.fmu"] = z.namelist()
    return out


@pytest.fixture(scope="session")
def dist(request):
    d = Path(request.config.getoption("--dist-dir")).resolve()
    if not (d / SSP).is_file():
        pytest.fail(f"{d / SSP} does not exist: run `cargo xtask dist` first", pytrace=False)
    return d


def test_every_archive_carries_both_platforms_and_the_icon(dist):
    archives = _archives(dist)
    for label, names in archives.items():
        if label in SSPS:
            continue
        model = label.rsplit("/", 1)[-1].removesuffix(".fmu")
        binaries = sorted(n for n in names if n.startswith("binaries/"))
        assert binaries == [f"binaries/linux64/{model}.so", f"binaries/win64/{model}.dll"], (label, binaries)
        assert "model.png" in names, label
    for model in FMUS:
        with zipfile.ZipFile(dist / f"{model}.fmu") as z:
            png = z.read("model.png")
        assert png.startswith(b"\x89PNG\r\n\x1a\n"), model
        width, height = struct.unpack(">II", png[16:24])
        assert (width, height) == (128, 128), (model, width, height)


def test_no_archive_carries_the_test_only_stand_in(dist):
    for label, names in _archives(dist).items():
        hits = [n for n in names if n.lower().rsplit("/", 1)[-1] == STAND_IN]
        assert not hits, f"{label} carries {hits}"
        dlls = [n for n in names if n.lower().endswith(".dll")]
        assert all(re.fullmatch(r"binaries/win64/\w+\.dll", n) for n in dlls), (label, dlls)


# --- imports and exports ------------------------------------------------------------------------

def imported_dlls(objdump, path):
    out = subprocess.run([objdump, "-p", str(path)], check=True, capture_output=True, text=True).stdout
    return sorted({m.group(1).lower() for m in re.finditer(r"^\s*DLL Name: (\S+)", out, re.M)})


def not_on_every_windows(dlls):
    return [d for d in dlls if d not in SYSTEM_DLLS and not d.startswith(SYSTEM_PREFIXES)]


@pytest.mark.parametrize("model", FMUS)
def test_dll_imports_only_system_dlls(model, fmus, objdump):
    unzipped = {u.identifier: u for u in fmus}[model]
    dlls = imported_dlls(objdump, dll(unzipped))
    assert "kernel32.dll" in dlls, dlls
    assert not not_on_every_windows(dlls), f"{model}.dll imports {not_on_every_windows(dlls)} (all: {dlls})"
    print(f"{model}.dll imports {', '.join(dlls)}")


def test_the_import_check_flags_a_shared_libgcc(mingw, objdump, tmp_path):
    """The check above can fail: a DLL linked with -shared-libgcc that calls into libgcc imports
    libgcc_s_seh-1.dll."""
    src = tmp_path / "divides.c"
    src.write_text("__int128 divide(__int128 a, __int128 b) { return a / b; }\n")  # libgcc's __divti3
    out = tmp_path / "divides.dll"
    subprocess.run([mingw, "-shared", "-shared-libgcc", "-o", str(out), str(src)], check=True)
    dlls = imported_dlls(objdump, out)
    assert "libgcc_s_seh-1.dll" in not_on_every_windows(dlls), dlls


def exported_functions(objdump, path):
    """The names of the DLL's export table (objdump -p: "[Ordinal/Name Pointer] Table")."""
    out = subprocess.run([objdump, "-p", str(path)], check=True, capture_output=True, text=True).stdout
    table = out.split("[Ordinal/Name Pointer] Table", 1)
    assert len(table) == 2, "no export table"
    names = []
    for line in table[1].splitlines()[1:]:
        m = re.match(r"\s*\[\s*\d+\]\s+(\S+)$", line)
        if not m:
            break
        names.append(m.group(1))
    return names


@pytest.mark.parametrize("model", FMUS)
def test_dll_exports_exactly_what_the_so_exports(model, fmus, objdump):
    nm = shutil.which("nm")
    if nm is None:
        pytest.fail("nm (binutils) is needed", pytrace=False)
    unzipped = {u.identifier: u for u in fmus}[model]
    so = {name for kind, name in dynamic_symbols(nm, unzipped.so) if kind in FUNCTION_TYPES}
    exports = exported_functions(objdump, dll(unzipped))
    assert len(exports) == len(set(exports)), exports
    assert set(exports) == so, (f"only in the DLL: {sorted(set(exports) - so)}; "
                                f"only in the .so: {sorted(so - set(exports))}")
    assert so == EXPORTED


# --- under Wine ---------------------------------------------------------------------------------

def _wine_args(args, fmus):
    plant, ctrl = fmus[:2]
    swap = {f"plant.so={plant.so}": f"plant.so={win_path(dll(plant))}",
            f"ctrl.so={ctrl.so}": f"ctrl.so={win_path(dll(ctrl))}"}
    out = [swap.get(a, a) for a in args]
    assert out != args
    return out


def ulps(a, b):
    """The distance of two finite doubles in units in the last place."""
    def ordered(x):
        i = struct.unpack("<q", struct.pack("<d", x))[0]
        return i if i >= 0 else -(i & 0x7FFFFFFFFFFFFFFF)
    return abs(ordered(a) - ordered(b))


def _on_both_platforms(programs, wine, fmus, args, refused, what=""):
    """The final values (linux64, win64) of the C master run with args on the .so files and, under
    Wine, on the DLLs; each run exits 0, restores its FMU states and counts refused calls refused."""
    native, exe = programs["cosim_driver"]
    lin = subprocess.run([str(native), *args], capture_output=True, text=True, timeout=300)
    win = run_wine(wine, exe, _wine_args(args, fmus))
    for label, proc in (("linux64", lin), ("win64 under Wine", win)):
        assert proc.returncode == 0, f"{what}{label}: {proc.stdout}{proc.stderr[-3000:]}"
        assert "state-restore ok" in proc.stdout, (label, proc.stdout)
        assert re.search(rf"^refused {refused}$", proc.stdout, re.M), (label, proc.stdout)
    return final_values(lin.stdout), final_values(win.stdout)


@pytest.fixture(scope="session")
def closed_loop_runs(fmus, programs, wine):
    """{feedback: (linux64 values, win64 values)} from the same C master; see the test below."""
    runs = {}
    for feedback in ("output", "state"):
        args = closed_loop_args(*fmus[:2], feedback)
        args = [f"stop={STOP_TIME!r}" if a.startswith("stop=") else a for a in args]
        runs[feedback] = _on_both_platforms(programs, wine, fmus, args, 12, f"{feedback} feedback, ")
    return runs


@pytest.mark.parametrize("feedback", ["output", "state"])
def test_closed_loop_under_wine_matches_linux64(feedback, closed_loop_runs, request):
    """theta1 and u at 10 s of the paper's default case. The platforms' libm differ in sin and cos
    by a few ulps near their zeros and in exp and powf by at most 1 ulp (test_libm_differences):
    where the loop's trajectory meets such an argument the two runs part by rounding-sized amounts,
    which the stable loop keeps small. Bound: 1e-12 rad on theta1, 1e-9 N.m on u (the closed-loop
    tests' tolerances are 1e-3 and above)."""
    lin, win = closed_loop_runs[feedback]
    assert set(lin) == set(win) == {"theta1", "u", "xi_hat1"}, (lin, win)
    rows = []
    for name in ("theta1", "u"):
        a, b = float(lin[name][0]), float(win[name][0])
        assert math.isfinite(a) and math.isfinite(b), (name, a, b)
        rows.append(f"| {feedback} | {name} | {lin[name][1]} | {win[name][1]} | {abs(a - b):.3g} | {ulps(a, b)} |")
    theta_lin, theta_win = float(lin["theta1"][0]), float(win["theta1"][0])
    u_lin, u_win = float(lin["u"][0]), float(win["u"][0])
    assert abs(theta_lin - theta_win) <= 1e-12, rows
    assert abs(u_lin - u_win) <= 1e-9, rows
    RESULTS.record(request, "closed_loop", rows)


def test_model_exchange_loop_under_wine_matches_linux64(fmus, programs, wine, request):
    """The C master's model-exchange loop (both FMUs instantiated for model exchange, classical RK4
    over their 8 states, event iterations, FMU states through bytes mid-run, 13 refused calls), the
    same master built for each platform: theta1 and xi_hat1 at the end within 1e-12 of linux64 (the
    loop from the paper's x(0) stays near theta1 = 0.1, where the platforms' sin and cos agree)."""
    from test_threads import ME_STEP, ME_STEPS

    args = me_loop_args(*fmus[:2], ME_STEPS, ME_STEP, 0.1, 0.01)
    a, b = _on_both_platforms(programs, wine, fmus, args, 13)
    assert set(a) == set(b) == {"theta1", "xi_hat1"}, (a, b)
    rows = []
    for name in ("theta1", "xi_hat1"):
        x, y = float(a[name][0]), float(b[name][0])
        rows.append(f"| model exchange | {name} | {a[name][1]} | {b[name][1]} | {abs(x - y):.3g} | {ulps(x, y)} |")
        assert math.isfinite(x) and abs(x - y) <= 1e-12, rows
    RESULTS.record(request, "closed_loop", rows)


class Results:
    """Rows that one module's tests record, by key (record(request, key, rows)), for its file
    results/<name>: the autouse fixture fixture() writes lines(rows by key) at the end of scope,
    unless that gives None."""

    def __init__(self, name, scope, lines):
        self.name, self.scope, self.lines = name, scope, lines
        self._key = pytest.StashKey[dict]()

    def record(self, request, key, rows):
        request.config.stash.setdefault(self._key, {}).setdefault(key, []).extend(rows)

    def fixture(self):
        @pytest.fixture(scope=self.scope, autouse=True)
        def write_results(request):
            yield
            text = self.lines(request.config.stash.get(self._key, {}))
            if text is not None:
                results = REPO / "results"
                results.mkdir(exist_ok=True)
                (results / self.name).write_text("\n".join(text))
        return write_results


def _win64_md(store):
    if not store:
        return None
    lines = ["# win64 under Wine against linux64",
             "", "Written by `pytest tests/c_master/test_win64.py` (tests/c_master/test_win64.py).", ""]
    if "closed_loop" in store:
        lines += [f"The C master, the paper's default case (eps = 0.01): co-simulation at h = 1e-4 s to t = "
                  f"{STOP_TIME:g} s; model exchange (RK4, the steps of tests/c_master/test_threads.py) to its end:", "",
                  "| feedback | value | linux64 | win64 (Wine) | abs. difference | ulps |",
                  "|---|---|---|---|---|---|", *store["closed_loop"], ""]
    if "libm" in store:
        lines += [f"The libm probe, {PROBE_N} arguments per function:", "",
                  "| function | arguments | differing | max ulps | at x | glibc ulps there | mingw-w64 ulps there |",
                  "|---|---|---|---|---|---|---|", *store["libm"], ""]
    return lines


RESULTS = Results("win64.md", "session", _win64_md)
_write_results = RESULTS.fixture()


@pytest.mark.parametrize("platform", ["linux64", "win64"])
@pytest.mark.parametrize("case", HOSTILE_CASES)
@pytest.mark.parametrize("model", FMUS)
def test_hostile_subset(model, case, platform, fmus, programs, wine):
    """0 crashes, 0 hangs, every refusal as the contract says (tests/c_master/hostile_subset.c)."""
    unzipped = {u.identifier: u for u in fmus}[model]
    in_vr = next(unzipped.vr[n] for n in ("tau", "y", "theta") if n in unzipped.vr)
    out_vr = next(unzipped.vr[n] for n in ("theta1", "u", "theta_measured") if n in unzipped.vr)
    param_vr = next(unzipped.vr[n] for n in ("theta1_start", "eps", "sample_period") if n in unzipped.vr)
    common = [f"case={case}", f"guid={unzipped.guid}", f"in={in_vr}", f"out={out_vr}", f"param={param_vr}"]
    native, exe = programs["hostile_subset"]
    try:
        if platform == "linux64":
            proc = subprocess.run([str(native), f"lib={unzipped.so}", *common], capture_output=True,
                                  text=True, timeout=60)
        else:
            proc = run_wine(wine, exe, [f"lib={win_path(dll(unzipped))}", *common], timeout=60)
    except subprocess.TimeoutExpired:
        pytest.fail(f"HANG: {model} {case} on {platform}: no answer within 60 s")
    assert proc.returncode == 0, (f"{model} {case} on {platform}: exit status {proc.returncode:#x} "
                                  f"{proc.stdout[-2000:]} {proc.stderr[-2000:]}")
    m = re.search(rf"^ok {case} (\d+)$", proc.stdout, re.M)
    assert m and int(m.group(1)) > 0, proc.stdout


@pytest.mark.parametrize("case", [
    pytest.param(dict(counts=0, noise=0.01, seed=1, period=1e-3, h=1e-3), id="noise"),
    pytest.param(dict(counts=4096, noise=1e-3, seed=77, period=1e-3, h=2.5e-4), id="quantized-noise-held"),
    pytest.param(dict(counts=1000, noise=0.0, seed=1, period=0.0, h=7e-4), id="every-point"),
])
def test_sensor_samples_under_wine_are_bit_identical(case, fmus, programs, wine):
    """EncoderSensor's samples (the counter-based noise, Box-Muller with the pure-Rust libm, the floor
    quantization) from the same C master (tests/c_master/sensor_driver.c) on the .so and on the DLL
    under Wine: every sample bit for bit; each run also rolls back through serialized bytes."""
    sensor = {u.identifier: u for u in fmus}["EncoderSensor"]
    names = ("theta", "theta_measured", "counts_per_rev", "noise_std", "noise_seed", "sample_period")
    common = [f"guid={sensor.guid}", "n=4000", *(f"{k}={v!r}" for k, v in case.items()),
              *(f"vr.{n}={sensor.vr[n]}" for n in names)]
    native, exe = programs["sensor_driver"]
    lin = subprocess.run([str(native), f"lib={sensor.so}", *common], capture_output=True, text=True, timeout=120)
    win = run_wine(wine, exe, [f"lib={win_path(dll(sensor))}", *common])
    for label, proc in (("linux64", lin), ("win64 under Wine", win)):
        assert proc.returncode == 0, f"{label}: {proc.stdout[-1000:]}{proc.stderr[-3000:]}"
        assert "rollback ok" in proc.stdout, label
    samples = [[float.fromhex(line[2:]) for line in p.stdout.splitlines() if line.startswith("y ")]
               for p in (lin, win)]
    assert len(samples[0]) == 4001 and len(set(samples[0])) > 100
    differing = sum(a.hex() != b.hex() for a, b in zip(*samples))
    assert differing == 0 and samples[0] == samples[1], f"{differing} of 4001 samples differ"


# --- the libm of each platform ------------------------------------------------------------------

# pi to 60 digits: the reference below reduces the worst arguments exactly, in rationals.
PI = Fraction("3.14159265358979323846264338327950288419716939937510582097494")


def _reference(name, x):
    """sin or cos of the double x, correctly rounded: exact reduction by pi/2 in rationals, then
    the Taylor series of the reduced argument (|r| <= pi/4) to far below an ulp."""
    fx = Fraction(x)
    k = round(fx / (PI / 2))
    r = fx - k * (PI / 2)
    func = name.split(".")[-1]
    quadrant = (k + (1 if func == "cos" else 0)) % 4
    use_cos = quadrant % 2 == 1
    term, total, n = (Fraction(1), Fraction(1), 0) if use_cos else (r, r, 1)
    while abs(term) > Fraction(1, 10**40):
        term = -term * r * r / ((n + 1) * (n + 2))
        total += term
        n += 2
    return float(-total if quadrant >= 2 else total)


def test_libm_differences(programs, wine, request):
    """The math functions the models call (Rust's f64 methods: glibc's libm on linux64; on win64
    mingw-w64's libmingwex, linked into the DLL, whose sin and cos use the x87 fsin/fcos/fsincos)
    over PROBE_N arguments each: exp and powf within 1 ulp, sin and cos within 16 ulps; at the worst
    sin/cos argument glibc is within 1 ulp of the correctly rounded value and mingw-w64 is the one off."""
    native, exe = programs["libm_probe"]
    lin = subprocess.run([str(native), str(PROBE_N)], capture_output=True, text=True, timeout=120, check=True)
    win = run_wine(wine, exe, [str(PROBE_N)])
    assert win.returncode == 0, win.stderr[-3000:]
    lin_lines, win_lines = lin.stdout.splitlines(), win.stdout.splitlines()
    assert len(lin_lines) == len(win_lines) == 6 * PROBE_N
    stats = defaultdict(lambda: {"n": 0, "differ": 0, "max": 0, "x": None, "pair": None})
    for a, b in zip(lin_lines, win_lines):
        name, xa, ya = a.split()
        name_b, xb, yb = b.split()
        assert (name, xa) == (name_b, xb), "the probes did not see the same arguments"
        x = struct.unpack(">d", bytes.fromhex(xa))[0]
        y_lin, y_win = (struct.unpack(">d", bytes.fromhex(y))[0] for y in (ya, yb))
        s = stats[name]
        s["n"] += 1
        d = ulps(y_lin, y_win)
        s["differ"] += d > 0
        if d > s["max"]:
            s.update(max=d, x=x, pair=(y_lin, y_win))
    assert set(stats) == {"sin", "cos", "sin_cos.sin", "sin_cos.cos", "exp", "powf"}
    rows = []
    for name, s in stats.items():
        ref_cols = "| | "
        if name in ("exp", "powf"):
            assert s["max"] <= 1, (name, s)
        else:
            assert s["max"] <= 16, (name, s)
            if s["max"] > 1:
                ref = _reference(name, s["x"])
                lin_err, win_err = ulps(s["pair"][0], ref), ulps(s["pair"][1], ref)
                assert lin_err <= 1 < win_err, (name, s, ref)
                ref_cols = f"| {lin_err} | {win_err} "
        rows.append(f"| {name} | {s['n']} | {s['differ']} | {s['max']} | {s['x']!r} {ref_cols}|")
    RESULTS.record(request, "libm", rows)
