"""The dynamic symbol table of each packaged FMU binary: exactly the 34 functions of the FMI 2.0
co-simulation API and the 10 of model exchange, and the 75 functions of FMI 3.0 (every one of
fmi3Functions.h: fmpy binds them all), as global text (T) symbols, and no other function. The same
binary is in the FMI 2.0 and the FMI 3.0 archive.

`nm -D --defined-only` lists the defined symbols of .dynsym only. For these Rust cdylibs it lists
the fmi2* and fmi3* functions and nothing else: no _init/_fini (they are not exported from .dynsym), no
data, no weak symbols. So nothing is excluded below except symbol types that are not functions
(data D/d, bss B/b, read-only R/r, weak objects V/v), which the brief allows to ignore; a weak or
indirect function (W/w/i) or a local text symbol (t) would count as another function and fail.
"""

import shutil
import zipfile
from pathlib import Path

import pytest

from exports import (EXPORTED, FMI2_CS_FUNCTIONS, FMI2_FUNCTIONS, FMI2_ME_FUNCTIONS, FMI3_FUNCTIONS, FMUS,
                     FUNCTION_TYPES, NON_FUNCTION_TYPES, dynamic_symbols)

def test_the_lists_have_34_and_10_functions():
    assert len(FMI2_CS_FUNCTIONS) == 34 and len(FMI2_ME_FUNCTIONS) == 10 and len(FMI2_FUNCTIONS) == 44


def test_the_fmi3_list_is_the_standards_header():
    """FMI3_FUNCTIONS against the function names fmi3Functions.h defines (the copy fmpy ships)."""
    import re

    import fmpy
    header = (Path(fmpy.__file__).parent / "c-code" / "fmi3Functions.h").read_text()
    names = set(re.findall(r"^#define (fmi3[A-Z]\w*) ", header, re.M)) - {"fmi3Version"}
    assert len(FMI3_FUNCTIONS) == 75
    assert names == FMI3_FUNCTIONS, (sorted(names - FMI3_FUNCTIONS), sorted(FMI3_FUNCTIONS - names))


@pytest.fixture(scope="module")
def nm():
    tool = shutil.which("nm")
    if tool is None:
        pytest.skip("nm (binutils) is not installed")
    return tool


@pytest.mark.parametrize("model", FMUS)
def test_exports_exactly_the_fmi2_and_fmi3_apis(model, nm, tmp_path, request):
    fmu = Path(request.config.getoption("--dist-dir")).resolve() / f"{model}.fmu"
    if not fmu.is_file():
        pytest.fail(f"{fmu} does not exist: run `cargo xtask dist` first", pytrace=False)
    member = f"binaries/linux64/{model}.so"
    with zipfile.ZipFile(fmu) as z:
        z.extract(member, tmp_path)
    symbols = dynamic_symbols(nm, tmp_path / member)
    assert symbols, "nm listed no defined dynamic symbols"

    unknown_types = sorted({k for k, _ in symbols} - FUNCTION_TYPES - NON_FUNCTION_TYPES)
    assert not unknown_types, f"unexpected nm symbol types {unknown_types}: {symbols}"

    functions = {name: kind for kind, name in symbols if kind in FUNCTION_TYPES}
    missing = sorted(EXPORTED - functions.keys())
    extra = sorted(functions.keys() - EXPORTED)
    not_text = sorted(n for n in EXPORTED & functions.keys() if functions[n] != "T")
    assert not missing, f"{model}.so does not export {missing}"
    assert not extra, f"{model}.so exports other functions: {extra}"
    assert not not_text, f"not global text (T) symbols: {[(n, functions[n]) for n in not_text]}"


@pytest.mark.parametrize("model", FMUS)
def test_the_fmi3_archive_carries_the_same_binaries(model, request):
    """One binary per model and platform: the FMI 3.0 archive's libraries are the FMI 2.0 archive's
    bytes, under the FMI 3.0 platform folders; beside them only the aarch64-linux library, which FMI 2.0
    has no folder for (test_aarch64.py)."""
    dist = Path(request.config.getoption("--dist-dir")).resolve()
    with zipfile.ZipFile(dist / f"{model}.fmu") as z2, zipfile.ZipFile(dist / "fmi3" / f"{model}.fmu") as z3:
        pairs = [(f"binaries/linux64/{model}.so", f"binaries/x86_64-linux/{model}.so"),
                 (f"binaries/win64/{model}.dll", f"binaries/x86_64-windows/{model}.dll")]
        compared = 0
        for fmi2, fmi3 in pairs:
            if fmi2 in z2.namelist():
                assert z2.read(fmi2) == z3.read(fmi3), fmi3
                compared += 1
        assert compared >= 1
        only3 = {f"binaries/aarch64-linux/{model}.so"}
        assert not [n for n in z3.namelist() if n.startswith("binaries/") and n not in {p[1] for p in pairs} | only3]
