"""Checks shared by the package tests of the FMUs: fmutool's verdict and the zip layout."""

import re
import subprocess
import sys
import zipfile
from pathlib import Path

ANSI = re.compile(r"\x1b\[[0-9;]*m")


def fmutool_check(fmu_path):
    """Run `fmutool -input FMU -check` (fmu-manipulation-toolbox); return (exit code, plain output)."""
    fmutool = Path(sys.executable).parent / "fmutool"
    run = subprocess.run([str(fmutool), "-input", str(fmu_path), "-check"],
                         capture_output=True, text=True, timeout=120)
    return run.returncode, ANSI.sub("", run.stdout + run.stderr)


def assert_zip_layout(fmu_path, model_identifier):
    """modelDescription.xml, the linux64 and win64 libraries, documentation/index.html and model.png;
    sorted entries with one fixed timestamp (a reproducible zip); no absolute or escaping paths; a
    64-bit ELF library and a PE32+ x86-64 DLL."""
    so = f"binaries/linux64/{model_identifier}.so"
    dll = f"binaries/win64/{model_identifier}.dll"
    with zipfile.ZipFile(fmu_path) as z:
        infos = z.infolist()
        names = [i.filename for i in infos]
        for entry in ("modelDescription.xml", so, dll, "documentation/index.html", "model.png"):
            assert entry in names
        assert names == sorted(names), "entries are not sorted"
        assert len(set(names)) == len(names), "duplicate entries"
        assert len({i.date_time for i in infos}) == 1, "entries do not share one fixed timestamp"
        assert all(not n.startswith("/") and "\\" not in n and ".." not in n.split("/") for n in names)
        library = z.read(so)
        assert library[:4] == b"\x7fELF" and library[4] == 2, "not a 64-bit ELF shared object"
        pe = z.read(dll)
        assert pe[:2] == b"MZ", "not a PE file"
        at = int.from_bytes(pe[0x3C:0x40], "little")
        assert pe[at:at + 4] == b"PE\0\0", "no PE signature"
        assert int.from_bytes(pe[at + 4:at + 6], "little") == 0x8664, "not x86-64"
        characteristics = int.from_bytes(pe[at + 22:at + 24], "little")
        assert characteristics & 0x2000, "not a DLL"
        page = z.read("documentation/index.html").decode()
        assert "<html" in page.lower()
        assert "<!--" not in page, "a marker (<!-- GUID -->, <!-- VARIABLES -->) was not filled in"
        assert "<style>" in page
        variables = z.read("modelDescription.xml").decode().count("<ScalarVariable ")
        assert page.count("<tr><td><code>") == variables > 0, "no row per variable in the variable table"
