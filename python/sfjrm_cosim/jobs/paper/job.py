"""`python -m sfjrm_cosim paper`: every scenario of the paper's section 5 and the alternatives, co-simulated
at h (Figs. 6-7's state-feedback runs also at h / 10) and run as the continuous-time loop through the
Model Exchange FMUs, in a pool of (at most) 2 processes; then the robustness claim's own measurement,
the campaign's sweep of L on the native master (OUT/robustness/sweep/); writes results/paper/fig*.png
and summary.md."""

from __future__ import annotations

import pickle
import time
from pathlib import Path

from sfjrm_cosim.jobs.paper import figures, robustness, runner, summary
from sfjrm_cosim.jobs.paper.claims import Analysis
from sfjrm_cosim.jobs.paper.scenarios import families
from sfjrm_cosim.provenance import Origin


RUNS = "runs.pkl"  # every run's trace and measures, for --replot


def run(out: Path, dist: Path, quick: bool = False, workers: int = 2, replot: bool = False,
        save_runs: bool = False, origin: Origin | None = None, sweep_summary: Path | None = None):
    """Run everything (or, with replot, reload the runs a job with save_runs left in out) and
    write the figures and the summary. The robustness claim is judged by ``sweep_summary`` (a campaign
    sweep's summary.json) when given, else by the sweep this job runs (not with quick; with replot,
    the one it ran before)."""
    origin = Origin.of(origin, "paper" + (" --quick" if quick else ""))
    if not 1 <= workers <= 2:
        raise SystemExit("--workers must be 1 or 2 (the machine has 2 cores)")
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    if replot:
        if not (out / RUNS).exists():
            raise SystemExit(f"--replot: no {out / RUNS}; run the job with --save-runs first")
        saved = pickle.loads((out / RUNS).read_bytes())
        results, limits, stop, wall, quick = (saved[k] for k in ("results", "limits", "stop", "wall", "quick"))
    else:
        stop = 1.0 if quick else 10.0
        scenarios = [s for fam in families(quick).values() for s in fam]
        results, limits = runner.run_all(scenarios, stop, dist, workers=workers, reference=not quick,
                                         log=lambda line: print(line, flush=True))
        wall = time.perf_counter() - t0
        if save_runs:
            (out / RUNS).write_bytes(pickle.dumps(dict(results=results, limits=limits, stop=stop, wall=wall,
                                                       quick=quick), protocol=5))
        else:
            (out / RUNS).unlink(missing_ok=True)  # runs of an earlier job no longer match the figures
    if sweep_summary is None:
        sweep_summary = out / robustness.OWN_SWEEP
        if not (quick or replot):
            robustness.measure(out, dist, workers, origin)
    a = Analysis(results, stop)
    paths = figures.all_figures(out, a, stop)
    md = summary.write(out / "summary.md", a, limits, origin.line(), wall, workers, quick, sweep_summary)
    print(f"wrote {len(paths)} figures and {md}; the runs took {wall:.0f} s")
    return md
