"""Checks shared by the package tests of both FMUs: fmutool's verdict and the zip layout."""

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
    """modelDescription.xml, the linux64 library and documentation/index.html; sorted entries with one
    fixed timestamp (a reproducible zip); no absolute or escaping paths; a 64-bit ELF library."""
    so = f"binaries/linux64/{model_identifier}.so"
    with zipfile.ZipFile(fmu_path) as z:
        infos = z.infolist()
        names = [i.filename for i in infos]
        for entry in ("modelDescription.xml", so, "documentation/index.html"):
            assert entry in names
        assert names == sorted(names), "entries are not sorted"
        assert len(set(names)) == len(names), "duplicate entries"
        assert len({i.date_time for i in infos}) == 1, "entries do not share one fixed timestamp"
        assert all(not n.startswith("/") and "\\" not in n and ".." not in n.split("/") for n in names)
        library = z.read(so)
        assert library[:4] == b"\x7fELF" and library[4] == 2, "not a 64-bit ELF shared object"
        page = z.read("documentation/index.html").decode()
        assert "<html" in page.lower()
        assert "<!--" not in page, "a marker (<!-- GUID -->, STYLE, VARIABLES) was not filled in"
        assert "<style>" in page
        assert page.count("<tr><td><code>") >= 10, "no variable table"
