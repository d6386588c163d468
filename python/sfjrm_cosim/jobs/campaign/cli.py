"""`python -m sfjrm_cosim campaign`: the robustness campaign's command line."""

from pathlib import Path

from sfjrm_cosim import DIST, ROOT
from sfjrm_cosim.masters.case import MASTERS


def register(subparsers):
    p = subparsers.add_parser("campaign", help="Monte-Carlo robustness campaign on Dask (results/campaign/)")
    p.add_argument("--n", type=int, help="number of parameter sets (default 1000)")
    p.add_argument("--seed", type=int, default=1, help="seed of numpy's default_rng (default 1)")
    p.add_argument("--workers", type=int, default=2, help="worker processes of the embedded LocalCluster (default 2)")
    p.add_argument("--scheduler", metavar="tcp://host:port", help="use this existing Dask cluster instead")
    p.add_argument("--out-dir", type=Path, default=ROOT / "results" / "campaign")
    p.add_argument("--stop-time", type=float, default=10.0)
    p.add_argument("--controller", action="append", metavar="NAME",
                   help="configurations to run (repeatable): sfc, ofc_remedies, ofc_eps0.1 (the default three), ofc_published")
    p.add_argument("--check-convergence", type=int, default=0, metavar="K",
                   help="instead: the first K sets at each step h and at h/10 (convergence.md)")
    p.add_argument("--sweep", metavar="NAME=V1,V2,...",
                   help="instead: the sets at every value of a controller parameter (disturbance_bound), "
                        "sfc and ofc_remedies by default, into OUT_DIR/sweep/")
    p.add_argument("--connect-timeout", type=float, default=10.0, help="seconds to reach --scheduler (default 10)")
    p.add_argument("--dist", type=Path, default=DIST)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--master", choices=MASTERS, default="native",
                   help="the co-simulation master: native (Rust, default) or fmpy (the reference); the same results")
    p.set_defaults(run=run)


def run(args, origin, error):
    from sfjrm_cosim.jobs.campaign import job  # needs dask.distributed and scipy

    if args.n is None:
        from sfjrm_cosim.jobs.campaign.sweep import DEFAULT_N

        args.n = DEFAULT_N if args.sweep else 1000
    if args.n < 1 or args.workers < 1 or args.check_convergence < 0:
        error("--n and --workers must be >= 1, --check-convergence >= 0")
    try:
        job.run(args.n, args.seed, args.workers, args.scheduler, args.out_dir, args.stop_time, args.dist,
                args.controller, args.check_convergence, show_progress=not args.no_progress,
                connect_timeout=args.connect_timeout, origin=origin, sweep_text=args.sweep, master=args.master)
    except ValueError as e:
        error(str(e))
    except KeyboardInterrupt:
        raise SystemExit("campaign: interrupted; the runs finished so far are kept in the journal "
                         "(OUT_DIR/.journal/): the same command resumes from them") from None
