"""`python -m sfjrm_cosim design`: the design's command line (the hardware it asks for: `request`)."""

from pathlib import Path

from sfjrm_cosim import DIST, ROOT
from sfjrm_cosim.jobs.args import add_cluster_options


def register(subparsers):
    p = subparsers.add_parser("design", help="the controller settings that work with an encoder, sample rate and "
                                             "uncertainty: searched on Dask, verified on fresh sets (results/design/)")
    p.add_argument("--sensor", action="append", metavar="NAME",
                   help="a sensor of the sensor study (ideal, enc16, enc12, enc10, noise1e-5, noise1e-4, noise1e-3), "
                        "all (those seven) or continuous (the paper's measurement: no encoder, h = 2e-4 s); repeatable")
    p.add_argument("--counts-per-rev", type=int, help="your encoder's counts per revolution (instead of --sensor)")
    p.add_argument("--noise-std", type=float, help="your encoder's noise [rad] (instead of --sensor)")
    p.add_argument("--name", default="custom", help="the folder of --counts-per-rev/--noise-std's design (custom)")
    p.add_argument("--sample-period", type=float, help="T [s]: the sensor's period and the controller's step (1e-3)")
    p.add_argument("--u-max", type=float, help="the clamp [N.m] (10)")
    p.add_argument("--uncertainty", type=float, help="U: M, L, K, I, J within +-U of nominal (0.2)")
    p.add_argument("--space", action="append", metavar="NAME=LOW:HIGH|NAME=V1,V2,...|NAME=V",
                   help="a searched range (log-uniform), a set of values, or a fixed value, for eps, "
                        "disturbance_bound, boundary_layer, limit_factor, surface_pole (repeatable)")
    p.add_argument("--grid", type=int, metavar="K", help="instead of the search: every point of the space, "
                                                         "K log-spaced values per range")
    p.add_argument("--generations", type=int, default=12, help="differential evolution's generations (12)")
    p.add_argument("--population", type=int, default=6, help="its population per dimension (6)")
    p.add_argument("--search-sets", type=int, default=100, help="parameter sets each setting is scored on (100)")
    p.add_argument("--verify-sets", type=int, default=1000, help="fresh sets of the verification (1000)")
    p.add_argument("--sensitivity-points", type=int, default=7, help="values per parameter around the best (7; 0: none)")
    p.add_argument("--seed", type=int, default=1, help="the search's seed and sets; the verification's are seed + 1000")
    add_cluster_options(p)
    p.add_argument("--out-dir", type=Path, default=ROOT / "results" / "design")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--replot", action="store_true",
                   help="instead: redraw every OUT_DIR/<hardware>/ (figures, summary.md) and the table from "
                        "its summary.json and trials.csv, running nothing")
    p.add_argument("--dist", type=Path, default=DIST)
    p.set_defaults(run=run)


def run(args, origin, error):
    from sfjrm_cosim.jobs.design import job, request  # needs dask.distributed and scipy

    if args.replot:
        from sfjrm_cosim.jobs.design import report

        print(f"redrew {report.replot(args.out_dir)} design(s) in {args.out_dir}")
        return
    try:
        job.run(request.hardwares(args), args.out_dir, args.dist, args.space, seed=args.seed,
                search_sets=args.search_sets, verify_sets=args.verify_sets, generations=args.generations,
                population=args.population, grid_per_range=args.grid, sensitivity_points=args.sensitivity_points,
                workers=args.workers, scheduler=args.scheduler, connect_timeout=args.connect_timeout,
                show_progress=not args.no_progress, origin=origin)
    except ValueError as e:
        error(str(e))
    except KeyboardInterrupt:
        raise SystemExit("design: interrupted; the settings evaluated so far are kept in the journal "
                         "(OUT_DIR/<hardware>/.journal/): the same command resumes from them") from None

