"""`python -m sfjrm_cosim closed-loop`: the main job's command line."""

from pathlib import Path

from sfjrm_cosim import DIST, ROOT
from sfjrm_cosim.jobs.args import require_archives


def register(subparsers):
    p = subparsers.add_parser("closed-loop", help="the paper's default case: SFC, OFC as published, OFC with remedies")
    p.add_argument("--step", type=float, default=2e-5, help="communication step [s] (default 2e-5)")
    p.add_argument("--stop-time", type=float, default=10.0)
    p.add_argument("--out", type=Path, default=ROOT / "results")
    p.add_argument("--output-interval", type=float, default=1e-3, help="CSV row spacing [s] (default 1e-3)")
    p.set_defaults(run=run)


def run(args, origin, error):
    require_archives(DIST, error)
    from sfjrm_cosim.jobs.closed_loop import job

    job.run(args.out, args.step, args.stop_time, args.output_interval, origin=origin)
