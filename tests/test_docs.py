"""The docs quote no stale numbers, and link nothing outside the repository.

Measured figures in README.md and docs/ come from the results files in docs/results/ (copied there
from results/ by `cargo xtask publish`), either as a quoted block between
`<!-- quoted from docs/results/FILE (COMMAND) -->` and `<!-- end of quote -->`, whose every line must
stand verbatim in FILE, or as a link whose text holds numbers, e.g. `[7.281 s](docs/results/FILE)`,
whose every number must stand in FILE. The main job's output, which the README quotes, is run again
here and compared with its results file: the same text, each figure within its printed digits, the
solver statistics of its Model Exchange lines within a band (they depend on the CPU, COUNT_BAND).
"""

import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "docs" / "results"
DOCS = [REPO / "README.md", *sorted(p for p in (REPO / "docs").rglob("*.md") if RESULTS not in p.parents)]

QUOTE = re.compile(r"<!-- quoted from (\S+) \((.+?)\) -->\n(.*?)<!-- end of quote -->", re.S)
LINK = re.compile(r"(?<!!)\[([^\]\[\n]*)\]\(([^)\s]+)\)|!\[[^\]\[\n]*\]\(([^)\s]+)\)")
NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?(?![\w])")


def quotes():
    for doc in DOCS:
        for m in QUOTE.finditer(doc.read_text()):
            yield doc, m.group(1), m.group(3)


def links():
    """(doc, link text or None for an image, target) for every markdown link and image."""
    for doc in DOCS:
        text = QUOTE.sub("", doc.read_text())  # quoted blocks are checked line by line instead
        text = re.sub(r"```.*?```", "", text, flags=re.S)  # code blocks hold no links
        for m in LINK.finditer(text):
            yield (doc, m.group(1), m.group(2)) if m.group(2) else (doc, None, m.group(3))


def local(target: str) -> bool:
    return not re.match(r"[a-z]+:", target) and not target.startswith("#")


def resolve(doc: Path, target: str) -> Path:
    return (doc.parent / target.split("#")[0]).resolve()


def test_docs_found():
    assert (REPO / "README.md") in DOCS and len(DOCS) >= 8, [str(d) for d in DOCS]


def test_quoted_blocks_stand_verbatim_in_their_results_files():
    found = list(quotes())
    assert len(found) >= 6, f"only {len(found)} quoted blocks found"
    for doc, source, block in found:
        path = (REPO / source).resolve()
        assert RESULTS in path.parents and path.is_file(), f"{doc.name}: quotes {source}, not a file in docs/results"
        lines = {line.strip() for line in path.read_text().splitlines()}
        body = [line.strip() for line in block.splitlines() if line.strip() and not line.startswith("```")]
        assert body, f"{doc.name}: empty quote of {source}"
        missing = [line for line in body if line not in lines]
        assert not missing, f"{doc.name}: lines quoted from {source} that it does not hold: {missing[:3]}"


def test_numbers_in_links_to_results_files_stand_in_those_files():
    checked = 0
    for doc, text, target in links():
        if text is None or not local(target) or RESULTS not in resolve(doc, target).parents:
            continue
        numbers = NUMBER.findall(text)
        if not numbers:
            continue
        path = resolve(doc, target)
        held = set(NUMBER.findall(path.read_text()))
        missing = [n for n in numbers if n not in held]
        assert not missing, f"{doc.name}: [{text}]({target}): {missing} not in {path.name}"
        checked += 1
    assert checked >= 3, f"only {checked} linked figures found"


def test_every_relative_link_resolves_inside_the_repository():
    count = 0
    for doc, _, target in links():
        if not local(target):
            continue
        path = resolve(doc, target)
        assert REPO == path or REPO in path.parents, f"{doc.name}: {target} points outside the repository"
        assert path.exists(), f"{doc.name}: {target} does not exist"
        count += 1
    assert count >= 20


def test_readme_is_short():
    size = len((REPO / "README.md").read_bytes())
    assert size <= 12 * 1024, f"README.md is {size} bytes"


def test_each_results_file_names_the_command_that_writes_it():
    files = sorted([*RESULTS.glob("*.md"), *RESULTS.glob("*.txt")])
    assert len(files) >= 5, files
    for path in files:
        if path.name == "README.md":
            continue
        head = "\n".join(path.read_text().splitlines()[:6])
        assert re.search(r"`(cargo xtask|\.venv/bin/python|python -m|pytest)[^`]*`", head), \
            f"{path.name} does not say which command wrote it"


def comparable(text: str):
    """The lines of the main job's results file that do not depend on where or when it ran."""
    return [line for line in text.splitlines()
            if line.strip() and not re.match(r"(wrote |written |wall time)", line.strip(), re.I)]


COUNT = re.compile(r"(\d+) (?:solver steps|right-hand sides|events?)\b")
COUNT_BAND = 0.25
"""Solver statistics (the Model Exchange lines' steps, right-hand sides and events) come out of scipy's
LSODA, whose linear algebra is OpenBLAS with a kernel chosen per CPU: the step control, and so the
counts, differ from one CPU to the next (836 steps on one machine where docs/results/closed_loop.txt
says 862; 1788 where it says 1958). They are compared within +-25 % (and +-1), the figures within their
printed digits."""


def printed_unit(number: str) -> float:
    """One unit in the last printed digit of a number as the job prints it: 7.281 -> 1e-3,
    -1.636e-04 -> 1e-7, 862 -> 1."""
    mantissa, _, exponent = number.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (int(exponent or 0) - decimals)


def line_differences(fresh: str, quoted: str):
    """How a freshly printed line of the main job differs from the line of the results file: the text
    around the numbers must be the same (up to the padding of columns); a solver statistic may differ
    by COUNT_BAND; every other number by at most one unit in its last printed digit (a value next to a
    rounding boundary may print either way) or a relative 1e-6, whichever is larger."""
    skeleton = [re.sub(r"\s+", " ", NUMBER.sub("#", line)).strip() for line in (fresh, quoted)]
    if skeleton[0] != skeleton[1]:
        return [f"the text differs: {fresh!r} against {quoted!r}"]
    counts = [{m.start(1) for m in COUNT.finditer(line)} for line in (fresh, quoted)]
    found = []
    pairs = zip(NUMBER.finditer(fresh), NUMBER.finditer(quoted))
    for a, b in pairs:
        x, y = float(a.group()), float(b.group())
        if a.start() in counts[0] and b.start() in counts[1]:
            ok = abs(x - y) <= max(1.0, COUNT_BAND * abs(y))
        else:
            ok = abs(x - y) <= max(printed_unit(b.group()) * (1 + 1e-9), 1e-6 * abs(y))  # 1e-9: the decimal's binary rounding
        if not ok:
            found.append(f"{a.group()} where the file says {b.group()} in {quoted!r}")
    return found


def test_main_job_output_is_what_the_readme_quotes(tmp_path):
    """`python -m sfjrm_cosim closed-loop` now prints what docs/results/closed_loop.txt holds, each
    number within its tolerance (line_differences)."""
    run = subprocess.run([sys.executable, "-m", "sfjrm_cosim", "closed-loop", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    fresh = tmp_path / "closed_loop.txt"
    assert fresh.is_file(), sorted(p.name for p in tmp_path.iterdir())
    printed = [line.strip() for line in run.stdout.splitlines()]
    body = comparable(fresh.read_text())
    assert len(body) >= 3 and all(line.strip() in printed for line in body), "the results file is not what the job prints"
    quoted = comparable((RESULTS / "closed_loop.txt").read_text())
    assert len(body) == len(quoted), f"the job prints {len(body)} lines, docs/results/closed_loop.txt holds {len(quoted)}"
    stale = [d for a, b in zip(body, quoted) for d in line_differences(a, b)]
    assert not stale, ("docs/results/closed_loop.txt is stale (run `cargo xtask run` then `cargo xtask publish`): "
                       + "; ".join(stale[:5]))


@pytest.mark.parametrize("fresh, quoted, differs", [
    ("at  8.189 s; max |u|  3.445 N.m", "at  8.189 s; max |u|  3.445 N.m", False),
    ("at  8.190 s; max |u|  3.445 N.m", "at  8.189 s; max |u|  3.445 N.m", False),  # one unit: a rounding
    ("at  8.191 s; max |u|  3.445 N.m", "at  8.189 s; max |u|  3.445 N.m", True),
    ("at 10.189 s", "at  8.189 s", True),
    ("theta1(end) -1.637e-04 rad", "theta1(end) -1.636e-04 rad", False),
    ("theta1(end) -1.646e-04 rad", "theta1(end) -1.636e-04 rad", True),
    ("theta1(end) -1.636e-05 rad", "theta1(end) -1.636e-04 rad", True),
    ("836 solver steps, 1802 right-hand sides, 1 event", "862 solver steps, 1857 right-hand sides, 1 event", False),
    ("1788 solver steps, 3987 right-hand sides, 12 events", "1958 solver steps, 4400 right-hand sides, 12 events",
     False),
    ("1200 solver steps, 1802 right-hand sides, 1 event", "862 solver steps, 1857 right-hand sides, 1 event", True),
    ("862 solver steps, 1857 right-hand sides, 3 events", "862 solver steps, 1857 right-hand sides, 1 event", True),
    ("settles not by the end", "settles at  8.189 s", True),
    ("tracking_ofc_encoder12_eps0.1 max 1.998e-02", "tracking_ofc_encoder12_eps0.2 max 1.998e-02", True),
])
def test_a_stale_line_is_found_and_a_solvers_rounding_is_not(fresh, quoted, differs):
    """The comparison above fails on a stale number and passes on another CPU's solver statistics
    (the pairs 836/862 and 1788/1958 are two machines' runs of the same job)."""
    assert bool(line_differences(fresh, quoted)) == differs, line_differences(fresh, quoted)
