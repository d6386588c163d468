"""`python -m sfjrm_cosim plant`: the open-loop plant's command line."""

from pathlib import Path

from sfjrm_cosim import DIST, ROOT


def register(subparsers):
    p = subparsers.add_parser("plant", help="the plant alone in open loop from the paper's x(0)")
    p.add_argument("--fmu", type=Path, default=DIST / "FlexibleJointPlant.fmu")
    p.add_argument("--out", type=Path, default=ROOT / "results")
    p.add_argument("--stop-time", type=float, default=10.0)
    p.add_argument("--step", type=float, default=1e-3, help="communication step [s]")
    p.set_defaults(run=run)


def run(args, origin, error):
    from sfjrm_cosim.jobs.plant import job

    job.run(args.fmu, args.out, args.stop_time, args.step)
