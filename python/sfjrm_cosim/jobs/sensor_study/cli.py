"""`python -m sfjrm_cosim sensor`: the sensor study's command line."""

from pathlib import Path

from sfjrm_cosim import DIST, ROOT
from sfjrm_cosim.jobs.args import add_cluster_options
from sfjrm_cosim.masters.case import MASTERS


def register(subparsers):
    p = subparsers.add_parser("sensor", help="which eps each encoder allows: eps x sensors on Dask (results/sensor/)")
    p.add_argument("--seed", type=int, default=1, help="the noise seeds follow from it (default 1)")
    add_cluster_options(p)
    p.add_argument("--out-dir", type=Path, default=ROOT / "results" / "sensor")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--dist", type=Path, default=DIST)
    p.add_argument("--master", choices=MASTERS, default="native",
                   help="the co-simulation master: native (Rust, default) or fmpy (the reference); the same results")
    p.set_defaults(run=run)


def run(args, origin, error):
    from sfjrm_cosim.jobs.sensor_study import job  # needs dask.distributed and scipy

    if args.workers < 1:
        error("--workers must be >= 1")
    job.run(args.out_dir, args.dist, args.seed, args.workers, args.scheduler, not args.no_progress,
            args.connect_timeout, origin=origin, master=args.master)
