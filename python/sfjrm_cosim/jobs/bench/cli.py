"""`python -m sfjrm_cosim bench`: the benchmark's command line."""

from pathlib import Path

from sfjrm_cosim import DIST, ROOT


def register(subparsers):
    p = subparsers.add_parser("bench", help="closed-loop throughput in the fmpy master, the PythonFMU plant, the report")
    p.add_argument("--native", type=Path, help="the native benchmark's results (results/bench_native.json)")
    p.add_argument("--master", type=Path, dest="master_results",
                   help="the native master's benchmark (results/bench_master.json)")
    p.add_argument("--out-dir", type=Path, default=ROOT / "results", help="where bench.md and bench.json go")
    p.add_argument("--runs", type=int, default=9, help="repetitions of each loop (default 9)")
    p.add_argument("--steps", type=int, default=20_000, help="communication steps per loop (default 20000)")
    p.add_argument("--dist", type=Path, default=DIST)
    p.add_argument("--build-dir", type=Path, default=ROOT / "target" / "pythonfmu",
                   help="where `pythonfmu build` puts the PythonFMU plant")
    p.set_defaults(run=run)


def run(args, origin, error):
    from sfjrm_cosim.jobs.bench import job  # needs pythonfmu

    if args.runs < 1 or args.steps < 1:
        error("--runs and --steps must be >= 1")
    job.run(args.native, args.out_dir, args.runs, args.steps, args.dist, args.build_dir, origin=origin,
            master_path=args.master_results)
