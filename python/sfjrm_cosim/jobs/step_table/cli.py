"""`python -m sfjrm_cosim step-table`: the step table's command line."""

from pathlib import Path

from sfjrm_cosim import ROOT


def register(subparsers):
    p = subparsers.add_parser("step-table", help="error versus communication step for each eps and reconstruction")
    p.add_argument("--tolerance", type=float, default=1e-2, help="max |theta1 error| [rad] (default 1e-2)")
    p.add_argument("--eps", type=float, action="append", help="eps values (repeatable; default 0.1, 0.01, 0.001)")
    p.add_argument("--stop-time", type=float, default=10.0)
    p.add_argument("--out", type=Path, default=ROOT / "results")
    p.set_defaults(run=run)


def run(args, origin, error):
    from sfjrm_cosim.jobs.step_table import job  # needs scipy (the continuous-time reference)

    job.run(args.out, args.tolerance, args.eps or [0.1, 0.01, 0.001], args.stop_time, origin=origin)
