"""The layout of the package python/sfjrm_cosim: few modules at the top, the masters in masters/, one
package per job in jobs/ (each registering its subcommand in its cli.py), and imports that go one way:
the top helpers import neither masters nor jobs, the masters import no job, no two job packages (and
no two modules) import each other in a cycle. Read from the source (ast), imports inside functions
included; nothing needs the FMUs."""

import ast
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PACKAGE = REPO / "python" / "sfjrm_cosim"
NAME = "sfjrm_cosim"
MAX_TOP_MODULES = 8
SUBPACKAGES = {"masters", "jobs", "pyfmu"}
SUBCOMMANDS = ["closed-loop", "run", "step-table", "plant", "bench", "paper", "campaign", "sensor", "design"]
"""The subcommands in the order of --help."""


def modules() -> dict[str, Path]:
    """Dotted name -> file of every module of the package."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join((NAME, *parts))] = path
    return out


def imports(name: str, path: Path, known) -> set[str]:
    """The package's modules that module ``name`` imports (at its top or in a function)."""
    is_package = path.name == "__init__.py"
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = name.split(".")[: len(name.split(".")) - node.level + (1 if is_package else 0)]
                base = ".".join(anchor + ([base] if base else []))
            # `from X import Y`: the module X.Y if there is one, else a name in X
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        else:
            continue
        for target in targets:
            while target and target not in known:  # `import a.b.c` of a name: the module that holds it
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def graph():
    known = modules()
    return {name: imports(name, path, known) for name, path in known.items()}


def unit(module: str) -> str:
    """What a module belongs to: a top module is its own unit, masters and pyfmu are one each, and so
    is each job package (jobs.campaign, ...) and module (jobs.args) under jobs/."""
    parts = module.split(".")[1:]
    if not parts:
        return NAME
    if parts[0] == "jobs" and len(parts) > 1:
        return "jobs." + parts[1]
    return parts[0]


def rank(u: str) -> int:
    """Imports go from a higher rank to a lower or the same one."""
    return {"__main__": 3, "masters": 1}.get(u, 2 if u.split(".")[0] == "jobs" else 0)


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one node (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_the_package_top_holds_few_modules_and_three_subpackages():
    top = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(top) <= MAX_TOP_MODULES, f"{len(top)} modules at the top of {PACKAGE}: {top}"
    packages = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").is_file()}
    assert packages == SUBPACKAGES, packages


def test_no_module_imports_itself_back():
    assert cycles(graph()) == []


def test_imports_go_one_way():
    """Top helpers <- masters <- jobs <- __main__, and no cycle between two job packages."""
    units = {}
    backwards = []
    for module, targets in graph().items():
        for target in targets:
            a, b = unit(module), unit(target)
            if a == b:
                continue
            units.setdefault(a, set()).add(b)
            if rank(b) > rank(a):
                backwards.append(f"{module} -> {target}")
    assert backwards == []
    assert cycles(units) == []
    assert "jobs.campaign" in units["jobs.design"]  # the check sees the imports between jobs


def test_every_job_package_registers_its_subcommand_in_its_cli():
    from sfjrm_cosim import jobs

    listed = set(jobs.JOBS)
    packages = {p.name for p in (PACKAGE / "jobs").iterdir() if (p / "__init__.py").is_file()}
    assert listed == packages, f"jobs/__init__.py lists {sorted(listed)}, jobs/ holds {sorted(packages)}"
    import argparse

    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="job")
    for cli in jobs.clis():
        before = set(sub.choices)
        cli.register(sub)
        (added,) = set(sub.choices) - before
        assert parser.parse_args([added]).run.__module__ == cli.__name__, cli.__name__
    assert list(sub.choices) == SUBCOMMANDS


def test_the_command_line_is_built_without_any_job_s_dependencies():
    """`--help` imports the jobs' cli modules only: no job module, no scipy, Dask, fmpy or matplotlib."""
    probe = ("import sys\n"
             "from sfjrm_cosim.__main__ import main\n"
             "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
             "jobs = [m for m in sys.modules if m.startswith('sfjrm_cosim.jobs.') and m.count('.') == 3"
             " and not m.endswith(('.cli', '.args'))]\n"
             "heavy = [m for m in ('scipy', 'distributed', 'fmpy', 'matplotlib') if m in sys.modules]\n"
             "print(jobs, heavy, file=sys.stderr)\n"
             "sys.exit(1 if jobs or heavy else 0)\n")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
