"""The aarch64-linux binaries of the FMI 3.0 archives: what they are, import and export, and how they run
under QEMU against the x86_64-linux ones.

- Archives: every FMI 3.0 archive (dist/fmi3/) carries binaries/aarch64-linux/<id>.so, a 64-bit ARM
  ELF shared object; the FMI 2.0 archives, which have no name for the platform, do not.
- Exports: the dynamic functions (`aarch64-linux-gnu-nm -D`) are exactly the x86_64 library's, which
  test_exports.py checks against the FMI 2.0 and FMI 3.0 APIs.
- Imports: libc, libm, libgcc_s and the dynamic loader only (`aarch64-linux-gnu-readelf -d`), no
  run path.
- Under qemu-aarch64 (user mode, with Debian's aarch64 C library): the FMI 3.0 C master
  tests/c_master/fmi3_master.c, built natively and with aarch64-linux-gnu-gcc (-ffp-contract=off on
  both), runs the closed loop through the fmi3* functions on each platform's library: state feedback,
  output feedback with the peaking remedies, tracking a move through the encoder (quantized and
  noisy), and the Model Exchange loop (RK4 over both FMUs' states). The two runs' trajectories are
  compared sample by sample; the native run is first checked against the package's fmpy master
  (the same loop, bit for bit), so the comparison is of the loop the package runs. The libm probe
  tests/win64/libm_probe.rs, built for both, measures how the two C libraries' math functions differ.
  The hostile subset tests/c_master/hostile_subset.c runs against the aarch64 libraries under QEMU.
- results/aarch64.md holds the comparison (`cargo xtask publish` copies it to docs/results/).

The tools come from Debian's gcc-aarch64-linux-gnu and qemu-user and rustup's aarch64-unknown-linux-gnu
standard library (`cargo xtask test` installs them); the tests fail, with what to install, when they
are missing.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import struct
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from collections import defaultdict
from pathlib import Path

import fmpy
import numpy as np
import pytest

from fmu_binaries import unzip_all
from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate
from sfjrm_cosim.trajectory import RestToRest
from exports import dynamic_symbols
from test_win64 import CFLAGS, HOSTILE_CASES, PROBE_N, Results, _tool, ulps

TESTS = Path(__file__).resolve().parents[1]
REPO = TESTS.parent
FMUS = ("FlexibleJointPlant", "SmcHgoController", "EncoderSensor")
LABELS = {"FlexibleJointPlant": ("plant", "p"), "SmcHgoController": ("ctrl", "c"), "EncoderSensor": ("sensor", "s")}
FOLDER, X86_FOLDER = "aarch64-linux", "x86_64-linux"
CROSS_GCC, CROSS_NM, CROSS_READELF = "aarch64-linux-gnu-gcc", "aarch64-linux-gnu-nm", "aarch64-linux-gnu-readelf"
RUST_TARGET = "aarch64-unknown-linux-gnu"
SYSROOT = Path("/usr/aarch64-linux-gnu")
ALLOWED_IMPORTS = {"libc.so.6", "libm.so.6", "libgcc_s.so.1", "ld-linux-aarch64.so.1"}
EM_AARCH64 = 183
QEMU_TIMEOUT = 300.0
MOVE = RestToRest(r0=0.0, r1=1.0, start=0.5, duration=2.0)
LIMITS = {"xi_hat_limit1": 0.804, "xi_hat_limit2": 1.23, "xi_hat_limit3": 4.03, "xi_hat_limit4": 9.38}
"""The main job's estimate limits (twice the state-feedback peaks), as fixed inputs here."""

# The closed loops, as the package's master runs them (sfjrm_cosim.masters.case.Case through the FMI 3.0
# archives) and the C master every `every` steps.
CS_CASES = {
    "state feedback": dict(case=dict(step=1e-4, stop_time=10.0, output_feedback=False), every=1000),
    "output feedback, remedies": dict(case=dict(step=1e-4, stop_time=10.0,
                                                ctrl={"observer_init_from_y": True, **LIMITS}), every=1000),
    "tracking through the encoder": dict(case=dict(step=1e-3, stop_time=5.0, plant={"theta1_start": 0.0},
                                                   ctrl={"eps": 0.1, "observer_init_from_y": True},
                                                   reference=MOVE,
                                                   sensor={"counts_per_rev": 4096, "noise_std": 1e-4,
                                                           "noise_seed": 7}), every=100),
}
ME_CASE = dict(n=20000, h=1e-4, every=200, ctrl={"eps": 0.05})  # 2 s of the continuous-time loop
THETA1_BOUND, U_BOUND = 1e-12, 1e-9
"""Where the runs part: the bounds of the win64 comparison (test_win64.py), 1e-12 rad on theta1 and
1e-9 N.m on u."""


@pytest.fixture(scope="module")
def cross_gcc():
    return _tool(CROSS_GCC, "gcc-aarch64-linux-gnu")


@pytest.fixture(scope="module")
def qemu():
    path = _tool("qemu-aarch64", "qemu-user")
    if not (SYSROOT / "lib" / "ld-linux-aarch64.so.1").is_file():
        pytest.fail(f"no aarch64 C library in {SYSROOT}: install Debian's libc6-arm64-cross", pytrace=False)
    return path


class Fmu3:
    """One FMI 3.0 archive unzipped: token, value references and types by name, the library of each
    platform, and the FMI 2.0 archive's GUID (for the FMI 2.0 entry points of the same library)."""

    def __init__(self, fmu: Path, fmu2: Path, into: Path):
        self.dir = Path(fmpy.extract(str(fmu), str(into)))
        root = ET.parse(self.dir / "modelDescription.xml").getroot()
        self.identifier = root.find("CoSimulation").get("modelIdentifier")
        self.token = root.get("instantiationToken")
        self.guid = fmpy.read_model_description(str(fmu2)).guid
        self.vr, self.types = {}, {}
        for v in root.find("ModelVariables"):
            self.vr[v.get("name")] = int(v.get("valueReference"))
            self.types[v.get("name")] = v.tag
        self.ni = len(root.findall("ModelStructure/EventIndicator"))
        self.resources = self.dir / "resources"

    def library(self, folder):
        return self.dir / "binaries" / folder / f"{self.identifier}.so"


@pytest.fixture(scope="module")
def fmus3(request, tmp_path_factory):
    dist = Path(request.config.getoption("--dist-dir")).resolve()
    out = tmp_path_factory.mktemp("aarch64_fmus")
    found = {}
    for model in FMUS:
        fmu, fmu2 = dist / "fmi3" / f"{model}.fmu", dist / f"{model}.fmu"
        if not fmu.is_file() or not fmu2.is_file():
            pytest.fail(f"{fmu} or {fmu2} does not exist: run `cargo xtask dist` first", pytrace=False)
        found[model] = Fmu3(fmu, fmu2, out / model)
    return found


@pytest.fixture(scope="module")
def programs(cross_gcc, tmp_path_factory):
    """{name: (x86_64 executable, aarch64 executable)}: the FMI 3.0 C master, the hostile subset and the
    libm probe."""
    if shutil.which("gcc") is None:
        pytest.fail("gcc is needed", pytrace=False)
    out = tmp_path_factory.mktemp("aarch64_programs")
    built = {}
    flags = [*CFLAGS, "-ffp-contract=off"]
    for name in ("fmi3_master", "hostile_subset"):
        src = TESTS / "c_master" / f"{name}.c"
        for compiler, exe in (("gcc", out / name), (cross_gcc, out / f"{name}.aarch64")):
            subprocess.run([compiler, *flags, "-o", str(exe), str(src), "-ldl", "-lm"], check=True)
        built[name] = (out / name, out / f"{name}.aarch64")
    probe = TESTS / "win64" / "libm_probe.rs"
    rustc = shutil.which("rustc") or str(Path.home() / ".cargo" / "bin" / "rustc")
    subprocess.run([rustc, "-O", "--edition", "2024", "-o", str(out / "libm_probe"), str(probe)], check=True)
    cross = subprocess.run([rustc, "-O", "--edition", "2024", "--target", RUST_TARGET, "-C", f"linker={cross_gcc}",
                            "-o", str(out / "libm_probe.aarch64"), str(probe)], capture_output=True, text=True)
    if cross.returncode != 0:
        pytest.fail(f"rustc --target {RUST_TARGET} failed (`rustup target add {RUST_TARGET}`; `cargo xtask test` "
                    f"adds it): {cross.stderr[-2000:]}", pytrace=False)
    built["libm_probe"] = (out / "libm_probe", out / "libm_probe.aarch64")
    return built


def run_qemu(qemu, exe, args, timeout=QEMU_TIMEOUT):
    return subprocess.run([qemu, "-L", str(SYSROOT), str(exe), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


NO_FMA = {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4"}
"""glibc on x86_64 picks, per CPU, an FMA or an SSE2 build of its math functions: the same run with the
SSE2 ones, as on a CPU without FMA. (glibc on aarch64 is built with FMA, which every aarch64 CPU has.)"""
X86_VARIANTS = {"x86_64": {}, "x86_64 without FMA": NO_FMA}


def run_native(exe, args, timeout=QEMU_TIMEOUT, env=None):
    return subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          env=None if env is None else {**os.environ, **env})


# --- the archives ---------------------------------------------------------------------------------

@pytest.mark.parametrize("model", FMUS)
def test_every_fmi3_archive_carries_an_aarch64_library(model, fmus3, request):
    so = fmus3[model].library(FOLDER).read_bytes()
    assert so[:4] == b"\x7fELF" and so[4] == 2 and so[5] == 1, "not a 64-bit little-endian ELF"
    assert int.from_bytes(so[16:18], "little") == 3, "not a shared object (ET_DYN)"
    assert int.from_bytes(so[18:20], "little") == EM_AARCH64, "not an AArch64 ELF"
    dist = Path(request.config.getoption("--dist-dir")).resolve()
    with zipfile.ZipFile(dist / f"{model}.fmu") as z2:
        assert not [n for n in z2.namelist() if "aarch64" in n], "an FMI 2.0 archive names no aarch64 platform"


@pytest.mark.parametrize("model", FMUS)
def test_exports_are_the_x86_64_librarys(model, fmus3):
    nm = _tool(CROSS_NM, "binutils-aarch64-linux-gnu")
    arm = {name for kind, name in dynamic_symbols(nm, fmus3[model].library(FOLDER)) if kind in "TtWwi"}
    x86 = {name for kind, name in dynamic_symbols(shutil.which("nm"), fmus3[model].library(X86_FOLDER))
           if kind in "TtWwi"}
    assert len(arm) >= 119 and arm == x86, (sorted(arm - x86), sorted(x86 - arm))


def dynamic_section(readelf, so):
    out = subprocess.run([readelf, "-d", str(so)], capture_output=True, text=True, check=True).stdout
    needed = set(re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", out))
    paths = re.findall(r"\((?:RPATH|RUNPATH)\)", out)
    return needed, paths


def glibc_versions(readelf, so):
    out = subprocess.run([readelf, "-V", str(so)], capture_output=True, text=True, check=True).stdout
    return sorted({tuple(int(p) for p in v.split(".")) for v in re.findall(r"GLIBC_(\d+(?:\.\d+)+)", out)})


@pytest.mark.parametrize("model", FMUS)
def test_imports_only_the_c_library_and_the_loader(model, fmus3, request):
    readelf = _tool(CROSS_READELF, "binutils-aarch64-linux-gnu")
    so = fmus3[model].library(FOLDER)
    needed, paths = dynamic_section(readelf, so)
    assert "libc.so.6" in needed and needed <= ALLOWED_IMPORTS, sorted(needed)
    assert not paths, "a run path in the library"
    # The C library version the library asks for at least (reported: a target's glibc must be as new).
    newest = ".".join(map(str, glibc_versions(readelf, so)[-1]))
    RESULTS.record(request, "imports", [f"| {model} | {', '.join(sorted(needed))} | {newest} |"])


# --- closed loops ---------------------------------------------------------------------------------

def value_args(fmu: Fmu3, prefix: str):
    return [f"{prefix}.{name}={vr}" for name, vr in fmu.vr.items()]


def start_args(fmu: Fmu3, prefix: str, values: dict):
    code = {"Float64": "f", "Int32": "i", "Boolean": "b"}
    out = []
    for name, value in values.items():
        kind = code[fmu.types[name]]
        text = repr(float(value)) if kind == "f" else str(int(value))
        out.append(f"start={prefix}:{kind}:{fmu.vr[name]}:{text}")
    return out


def master_args(fmus3, folder, models, extra):
    args = []
    for model in models:
        label, prefix = LABELS[model]
        f = fmus3[model]
        args += [f"{label}.so={f.library(folder)}", f"{label}.token={f.token}", f"{label}.res={f.resources}",
                 *value_args(f, prefix)]
    return args + extra


def cs_args(fmus3, folder, name, tmp):
    spec = CS_CASES[name]
    c = spec["case"]
    models = FMUS if c.get("sensor") else FMUS[:2]
    h, stop = c["step"], c["stop_time"]
    extra = ["mode=cs", f"h={h!r}", f"stop={stop!r}", f"every={spec['every']}",
             f"feedback={'output' if c.get('output_feedback', True) else 'state'}",
             *start_args(fmus3["FlexibleJointPlant"], "p", c.get("plant", {})),
             *start_args(fmus3["SmcHgoController"], "c", c.get("ctrl", {}))]
    if c.get("sensor"):
        extra += ["sensor=1", *start_args(fmus3["EncoderSensor"], "s", c["sensor"])]
    if c.get("reference"):
        n = int(round(stop / h))
        table = np.array([c["reference"].at(t) for t in np.arange(n + 1) * h], dtype="<f8")
        path = tmp / "reference.bin"
        path.write_bytes(table.tobytes())
        extra.append(f"reference={path}")
    return master_args(fmus3, folder, models, extra)


def me_args(fmus3, folder):
    c = ME_CASE
    extra = ["mode=me", f"n={c['n']}", f"h={c['h']!r}", f"every={c['every']}",
             f"c.ni={fmus3['SmcHgoController'].ni}", *start_args(fmus3["SmcHgoController"], "c", c["ctrl"])]
    return master_args(fmus3, folder, FMUS[:2], extra)


def rows(stdout):
    """{k: (theta1, u, xi_hat1, y or x1)} from the master's "k a b c d" lines (hex floats)."""
    out = {}
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) == 5 and parts[0].isdigit():
            out[int(parts[0])] = tuple(float.fromhex(p) for p in parts[1:])
    return out


@pytest.fixture(scope="module")
def runs(fmus3, programs, qemu, tmp_path_factory):
    """{case: {platform: rows}} of the C master on each platform's library: "aarch64" under QEMU, and the
    X86_VARIANTS natively."""
    native, arm = programs["fmi3_master"]
    out = {}
    cases = {name: (lambda folder, name=name, tmp=tmp_path_factory.mktemp("case"): cs_args(fmus3, folder, name, tmp))
             for name in CS_CASES}
    cases["model exchange"] = lambda folder: me_args(fmus3, folder)
    for name, args in cases.items():
        procs = {label: run_native(native, args(X86_FOLDER), env=env) for label, env in X86_VARIANTS.items()}
        procs["aarch64"] = run_qemu(qemu, arm, args(FOLDER))
        for label, proc in procs.items():
            assert proc.returncode == 0, f"{name}, {label}: {proc.stdout[-2000:]}{proc.stderr[-3000:]}"
        out[name] = {label: rows(proc.stdout) for label, proc in procs.items()}
    return out


@pytest.mark.parametrize("name", list(CS_CASES))
def test_the_c_master_runs_the_packages_loop(name, runs, request):
    """The native C master equals the package's fmpy master on the FMI 3.0 archives (Case(fmi=3)) at every
    printed point, bit for bit: the comparison below is of the loop the package runs."""
    dist = Path(request.config.getoption("--dist-dir")).resolve()
    c = CS_CASES[name]["case"]
    result = cosimulate(Case(**c, fmi=3, plant_fmu=dist / "FlexibleJointPlant.fmu",
                             controller_fmu=dist / "SmcHgoController.fmu", sensor_fmu=dist / "EncoderSensor.fmu"))
    x86 = runs[name]["x86_64"]
    assert len(x86) >= 50 and max(x86) == len(result) - 1
    for k, values in x86.items():
        want = (result.theta1[k], result.u[k], result.xi_hat1[k], result.y[k])
        assert values == want, (name, k, values, want)


@pytest.mark.parametrize("x86_variant", list(X86_VARIANTS))
@pytest.mark.parametrize("name", [*CS_CASES, "model exchange"])
def test_aarch64_under_qemu_matches_x86_64(name, x86_variant, runs, request):
    """theta1, u, xi_hat1 and y (x1 in Model Exchange) at every printed point of the run: bit for bit, or
    apart by at most THETA1_BOUND on theta1 and U_BOUND on u where the two C libraries' libm round a
    result differently (test_libm_differences): against glibc's SSE2 math on x86_64, which rounds a few
    arguments in 10,000 otherwise than glibc on aarch64."""
    x86, a64 = runs[name][x86_variant], runs[name]["aarch64"]
    assert sorted(x86) == sorted(a64) and len(x86) >= 50
    labels = ("theta1", "u", "xi_hat1", "x1" if name == "model exchange" else "y")
    worst = [max(abs(x86[k][i] - a64[k][i]) for k in x86) for i in range(4)]
    worst_ulps = [max(ulps(x86[k][i], a64[k][i]) for k in x86) for i in range(4)]
    differing = sum(x86[k] != a64[k] for k in x86)
    assert all(math.isfinite(v) for k in x86 for v in (*x86[k], *a64[k]))
    end = max(x86)
    RESULTS.record(request, "closed_loop", [
        f"| {name} | {x86_variant} | {len(x86)} | {differing} | " + " | ".join(f"{w:.3g} ({u} ulps)" for w, u in zip(worst, worst_ulps))
        + f" | {x86[end][0].hex()} | {a64[end][0].hex()} |"])
    assert worst[0] <= THETA1_BOUND and worst[1] <= U_BOUND, dict(zip(labels, worst))


# --- the libm of each platform --------------------------------------------------------------------

@pytest.mark.parametrize("x86_variant", list(X86_VARIANTS))
def test_libm_differences(x86_variant, programs, qemu, request):
    """The math functions the models call (Rust's f64 methods: glibc's libm on both platforms) over
    PROBE_N arguments each: where the two libraries round differently, by at most 1 ulp (glibc's sin,
    cos, exp and pow are within an ulp of the exact value on both)."""
    native, arm = programs["libm_probe"]
    x86 = run_native(native, [PROBE_N], timeout=120, env=X86_VARIANTS[x86_variant])
    a64 = run_qemu(qemu, arm, [PROBE_N])
    assert x86.returncode == 0 and a64.returncode == 0, (x86.stderr[-2000:], a64.stderr[-2000:])
    x86_lines, a64_lines = x86.stdout.splitlines(), a64.stdout.splitlines()
    assert len(x86_lines) == len(a64_lines) == 6 * PROBE_N
    stats = defaultdict(lambda: {"n": 0, "differ": 0, "max": 0, "x": None})
    for a, b in zip(x86_lines, a64_lines):
        name, xa, ya = a.split()
        name_b, xb, yb = b.split()
        assert (name, xa) == (name_b, xb), "the probes did not see the same arguments"
        d = ulps(*(struct.unpack(">d", bytes.fromhex(y))[0] for y in (ya, yb)))
        s = stats[name]
        s["n"] += 1
        s["differ"] += d > 0
        if d > s["max"]:
            s.update(max=d, x=struct.unpack(">d", bytes.fromhex(xa))[0])
    assert set(stats) == {"sin", "cos", "sin_cos.sin", "sin_cos.cos", "exp", "powf"}
    RESULTS.record(request, "libm", [f"| {name} | {x86_variant} | {s['n']} | {s['differ']} | {s['max']} | {'-' if s['x'] is None else repr(s['x'])} |"
                                     for name, s in stats.items()])
    assert all(s["max"] <= 1 for s in stats.values()), dict(stats)


# --- hostile calls under QEMU ---------------------------------------------------------------------

@pytest.mark.parametrize("case", HOSTILE_CASES)
@pytest.mark.parametrize("model", FMUS)
def test_hostile_subset_under_qemu(model, case, fmus3, programs, qemu):
    """0 crashes, 0 hangs, every refusal as the contract says (tests/c_master/hostile_subset.c, through
    the FMI 2.0 entry points every library also exports), on the aarch64 library."""
    f = fmus3[model]
    in_vr = next(f.vr[n] for n in ("tau", "y", "theta") if n in f.vr)
    out_vr = next(f.vr[n] for n in ("theta1", "u", "theta_measured") if n in f.vr)
    param_vr = next(f.vr[n] for n in ("theta1_start", "eps", "sample_period") if n in f.vr)
    _, arm = programs["hostile_subset"]
    args = [f"lib={f.library(FOLDER)}", f"case={case}", f"guid={f.guid}", f"in={in_vr}", f"out={out_vr}",
            f"param={param_vr}"]
    try:
        proc = run_qemu(qemu, arm, args, timeout=120)
    except subprocess.TimeoutExpired:
        pytest.fail(f"HANG: {model} {case} under QEMU: no answer within 120 s")
    assert proc.returncode == 0, f"{model} {case}: exit status {proc.returncode:#x} {proc.stdout[-2000:]} {proc.stderr[-2000:]}"
    m = re.search(rf"^ok {case} (\d+)$", proc.stdout, re.M)
    assert m and int(m.group(1)) > 0, proc.stdout


# --- the results file -----------------------------------------------------------------------------

def _aarch64_md(store):
    if "closed_loop" not in store:
        return None
    lines = ["# aarch64-linux under QEMU against x86_64-linux", "",
             "Written by `pytest tests/c_master/test_aarch64.py` (tests/c_master/test_aarch64.py), part of `cargo xtask test`.", "",
             "The FMI 3.0 C master (tests/c_master/fmi3_master.c) through the fmi3* functions of each platform's "
             "library, the aarch64 one under qemu-aarch64, against the x86_64 one with glibc's math as this CPU "
             "selects it and with its SSE2 build (as on a CPU without FMA); every printed point of each run:", "",
             "| run | against | points | points that differ | max abs. difference theta1 | u | xi_hat1 | y (x1 in ME) "
             "| theta1 at the end, x86_64 | aarch64 |",
             "|---|---|---|---|---|---|---|---|---|---|", *sorted(store["closed_loop"]), ""]
    if "libm" in store:
        lines += [f"The libm probe, {PROBE_N} arguments per function, glibc on x86_64 (as this CPU selects it, and "
                  "its SSE2 build, GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4) against glibc on aarch64:", "",
                  "| function | against | arguments | differing | max ulps | at x |", "|---|---|---|---|---|---|",
                  *sorted(store["libm"]), ""]
    if "imports" in store:
        lines += ["The aarch64 libraries' imports and the newest glibc symbol version they need:", "",
                  "| library | NEEDED | newest GLIBC_ |", "|---|---|---|", *sorted(store["imports"]), ""]
    return lines


RESULTS = Results("aarch64.md", "module", _aarch64_md)
_write_results = RESULTS.fixture()
