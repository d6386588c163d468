"""`python -m sfjrm_cosim paper`: the paper reproduction's command line."""

from pathlib import Path

from sfjrm_cosim import DIST, ROOT


def register(subparsers):
    p = subparsers.add_parser("paper", help="the paper's section 5: every figure, its claims and their verdicts")
    p.add_argument("--out-dir", type=Path, default=ROOT / "results" / "paper")
    p.add_argument("--quick", action="store_true", help="smoke test: 1 s, 20x larger steps (not the reproduction)")
    p.add_argument("--workers", type=int, default=2, help="worker processes, 1 or 2 (default 2)")
    p.add_argument("--dist", type=Path, default=DIST)
    p.add_argument("--save-runs", action="store_true",
                   help="keep every run (every trace) in DIR/runs.pkl for --replot")
    p.add_argument("--replot", action="store_true", help="redraw figures and summary from the runs kept by --save-runs")
    p.add_argument("--sweep-summary", type=Path,
                   help="judge the robustness claim by this campaign sweep's summary.json instead of "
                        "running the sweep (OUT_DIR/robustness/sweep/)")
    p.set_defaults(run=run)


def run(args, origin, error):
    from sfjrm_cosim.jobs.paper import job  # needs scipy (the continuous-time reference)

    job.run(args.out_dir, args.dist, quick=args.quick, workers=args.workers, replot=args.replot,
            save_runs=args.save_runs, origin=origin, sweep_summary=args.sweep_summary)
