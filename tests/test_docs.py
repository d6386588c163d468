"""The docs quote no stale numbers, and link nothing outside the repository.

Measured figures in README.md and docs/ come from the results files in docs/results/ (copied there
from results/ by `cargo xtask publish`), either as a quoted block between
`<!-- quoted from docs/results/FILE (COMMAND) -->` and `<!-- end of quote -->`, whose every line must
stand verbatim in FILE, or as a link whose text holds numbers, e.g. `[7.281 s](docs/results/FILE)`,
whose every number must stand in FILE. The main job's output, which the README quotes, is run again
here and compared with its results file.
"""

import re
import subprocess
import sys
from pathlib import Path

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


def test_main_job_output_is_what_the_readme_quotes(tmp_path):
    """`python -m sfjrm_cosim closed-loop` now prints what docs/results/closed_loop.txt holds."""
    run = subprocess.run([sys.executable, "-m", "sfjrm_cosim", "closed-loop", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    fresh = tmp_path / "closed_loop.txt"
    assert fresh.is_file(), sorted(p.name for p in tmp_path.iterdir())
    printed = [line.strip() for line in run.stdout.splitlines()]
    body = comparable(fresh.read_text())
    assert len(body) >= 3 and all(line.strip() in printed for line in body), "the results file is not what the job prints"
    assert body == comparable((RESULTS / "closed_loop.txt").read_text()), \
        "docs/results/closed_loop.txt is stale: run `cargo xtask run` then `cargo xtask publish`"
