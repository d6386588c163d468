"""Every job that writes a results table records how it was made: the command line and its wall time
(sfjrm_cosim.provenance), and the main job writes the lines it prints into results/closed_loop.txt."""

import re
from pathlib import Path

import pytest

from sfjrm_cosim import provenance
from sfjrm_cosim.__main__ import main

WRITTEN_BY = re.compile(r"^Written by (`cargo xtask [^`]+` \()?`(python -m sfjrm_cosim|sfjrm-cosim) [^`]+`\)? "
                        r"in \d+(\.\d s| min \d+ s| h \d+ min) on \d{4}-\d\d-\d\d \d\d:\d\d UTC$")


def test_the_main_job_writes_what_it_prints(request, tmp_path, capsys, monkeypatch):
    monkeypatch.delenv(provenance.LAUNCHER, raising=False)
    dist = Path(request.config.getoption("--dist-dir")).resolve()
    if not (dist / "FlexibleJointPlant.fmu").is_file():
        pytest.fail(f"{dist} holds no FMUs: run `cargo xtask dist` first", pytrace=False)
    argv = ["closed-loop", "--step", "1e-3", "--stop-time", "0.2", "--out", str(tmp_path)]
    main(argv)
    printed = capsys.readouterr().out
    first, rest = (tmp_path / "closed_loop.txt").read_text().split("\n", 1)
    assert rest == printed  # the same text, byte for byte
    lines = printed.splitlines()
    # the three co-simulated runs, the same three in continuous time, the limits, the four tracking
    # runs, what it wrote
    assert len(lines) == 12 and lines[0].startswith("sfc ") and lines[3].startswith("sfc_me ")
    assert lines[7].startswith("tracking_sfc ") and lines[9].startswith("tracking_ofc_encoder12 ")
    assert WRITTEN_BY.match(first), first
    assert first.startswith("Written by `python -m sfjrm_cosim " + " ".join(argv) + "` in ")


def test_the_line_names_the_launcher_when_there_is_one(monkeypatch):
    monkeypatch.setenv(provenance.LAUNCHER, "cargo xtask paper --quick")
    line = provenance.Origin(provenance.command(["paper", "--quick"])).line()
    assert line.startswith("Written by `cargo xtask paper --quick` (`python -m sfjrm_cosim paper --quick`) in ")
    assert WRITTEN_BY.match(line), line


@pytest.mark.parametrize("seconds, text", [(0.04, "0.0 s"), (41.25, "41.2 s"), (59.94, "59.9 s"), (60.2, "1 min 0 s"),
                                           (663.4, "11 min 3 s"), (7500, "2 h 5 min")])
def test_durations(seconds, text):
    assert provenance.duration(seconds) == text


def test_command_lines_are_quoted_for_a_shell():
    assert provenance.command(["run", "--plant", "K=0.36", "--out", "a b.csv"]) \
        == "python -m sfjrm_cosim run --plant K=0.36 --out 'a b.csv'"
