"""Command line of the co-simulation jobs: `python -m sfjrm_cosim JOB ...` or `sfjrm-cosim JOB ...`
(the console script), from any directory; the defaults read dist/ (or $SFJRM_DIST) and write
results/ of the repository (see sfjrm_cosim.ROOT). Each job that writes a results table records in it its command
line and wall time (sfjrm_cosim.provenance).

    python -m sfjrm_cosim closed-loop [--step H] [--stop-time T]   the main job (results/closed_loop.*)
    python -m sfjrm_cosim run [--step H[,H2,...]] [--stop-time T] [--scenario ofc|sfc] [--derivatives]
                              [--interface cs|me] [--plant NAME=VALUE ...] [--ctrl NAME=VALUE ...]
                              [--reference R0:R1:START:DURATION] [--sensor NAME=VALUE ...] [--fmi 2|3]
                              [--out FILE.csv]      one loop; --interface me: Model Exchange, no step
    python -m sfjrm_cosim step-table [--tolerance TOL] [--eps EPS ...]  error vs step per eps (results/step_table.md)
    python -m sfjrm_cosim plant [--step H] [--stop-time T]         the plant alone, open loop
    python -m sfjrm_cosim bench [--native FILE.json] [--master FILE.json] [--out-dir DIR] [--runs N] [--steps N]
                                                                    fmpy closed-loop throughput, share inside our
                                                                    FMUs, PythonFMU plant; results/bench.{md,json}
    python -m sfjrm_cosim paper [--out-dir DIR] [--quick] [--workers N] [--save-runs] [--replot]
                              [--sweep-summary FILE]              the paper's section 5 (results/paper/)
    python -m sfjrm_cosim campaign [--n 1000] [--seed 1] [--workers 2] [--scheduler tcp://host:port]
                              [--out-dir results/campaign] [--stop-time 10] [--controller NAME ...]
                              [--check-convergence K] [--sweep disturbance_bound=5,10,...]
                              [--master native|fmpy] [--no-progress]
                                                                    Monte-Carlo robustness on Dask
                                                                    (an interrupted run resumes)
    python -m sfjrm_cosim sensor [--seed 1] [--workers 2] [--scheduler tcp://host:port] [--out-dir results/sensor]
                              [--master native|fmpy]             which eps each encoder allows, on Dask
    python -m sfjrm_cosim design (--sensor NAME|all|continuous ... | --counts-per-rev N --noise-std S)
                              [--sample-period T] [--u-max U] [--uncertainty U] [--space NAME=LOW:HIGH ...]
                              [--grid K] [--search-sets 100] [--verify-sets 1000] [--seed 1] [--workers 2]
                                                                    the controller settings that work with
                                                                    that hardware (results/design/)
"""

import argparse
from pathlib import Path

from fmpy.fmi1 import FMICallException

from sfjrm_cosim import ROOT, closed_loop_job, plant_job, provenance
from sfjrm_cosim import DIST, DIST_ENV
from sfjrm_cosim.case import MASTERS, Case
from sfjrm_cosim.master import cosimulate, write_csv



def value(text: str):
    """A start value from the command line: true/false, an integer, or a real."""
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        return int(text)
    except ValueError:
        return float(text)


def assignments(pairs):
    out = {}
    for pair in pairs or []:
        name, sep, text = pair.partition("=")
        if not sep:
            raise SystemExit(f"expected NAME=VALUE, got {pair!r}")
        out[name.strip()] = value(text.strip())
    return out


def steps(text: str):
    parts = [float(p) for p in text.split(",") if p.strip()]
    return parts[0] if len(parts) == 1 else parts


def move(text: str):
    """R0:R1:START:DURATION, a rest-to-rest reference (sfjrm_cosim.trajectory.RestToRest)."""
    from sfjrm_cosim.trajectory import RestToRest

    try:
        r0, r1, start, duration = (float(p) for p in text.split(":"))
        return RestToRest(r0=r0, r1=r1, start=start, duration=duration)
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"expected R0:R1:START:DURATION with DURATION > 0, got {text!r} ({e})") from None


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m sfjrm_cosim", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="job", required=True)

    main_job = sub.add_parser("closed-loop", help="the paper's default case: SFC, OFC as published, OFC with remedies")
    main_job.add_argument("--step", type=float, default=2e-5, help="communication step [s] (default 2e-5)")
    main_job.add_argument("--stop-time", type=float, default=10.0)
    main_job.add_argument("--out", type=Path, default=ROOT / "results")
    main_job.add_argument("--output-interval", type=float, default=1e-3, help="CSV row spacing [s] (default 1e-3)")

    run = sub.add_parser("run", help="one closed-loop co-simulation, written to a CSV")
    run.add_argument("--step", type=steps, default=1e-4, help="a step [s], or a comma-separated list used in turn")
    run.add_argument("--stop-time", type=float, default=10.0)
    run.add_argument("--scenario", choices=["ofc", "sfc"], default="ofc", help="output or state feedback")
    run.add_argument("--derivatives", action="store_true", help="pass the plant's derivatives of theta1 to the controller")
    run.add_argument("--interface", choices=["cs", "me"], default="cs",
                     help="cs: co-simulation at --step (default); me: both FMUs as Model Exchange, one ODE "
                          "solved by scipy's Radau (the continuous-time loop; --step and --derivatives do not apply)")
    run.add_argument("--plant", action="append", metavar="NAME=VALUE", help="plant start value (repeatable)")
    run.add_argument("--ctrl", action="append", metavar="NAME=VALUE", help="controller start value (repeatable)")
    run.add_argument("--fmi", type=int, choices=[2, 3], default=2,
                     help="the FMI 2.0 archives (default) or the FMI 3.0 ones in DIST/fmi3/ (no --derivatives)")
    run.add_argument("--reference", type=move, metavar="R0:R1:START:DURATION",
                     help="track a rest-to-rest move from R0 to R1 rad starting at START s, taking DURATION s")
    run.add_argument("--sensor", action="append", metavar="NAME=VALUE",
                     help="place an EncoderSensor between theta1 and y with this start value (repeatable, e.g. "
                          "--sensor counts_per_rev=4096 --sensor noise_std=1e-4; co-simulation only)")
    run.add_argument("--out", type=Path, default=ROOT / "results" / "run.csv")
    run.add_argument("--dist", type=Path, default=DIST)

    table = sub.add_parser("step-table", help="error versus communication step for each eps and reconstruction")
    table.add_argument("--tolerance", type=float, default=1e-2, help="max |theta1 error| [rad] (default 1e-2)")
    table.add_argument("--eps", type=float, action="append", help="eps values (repeatable; default 0.1, 0.01, 0.001)")
    table.add_argument("--stop-time", type=float, default=10.0)
    table.add_argument("--out", type=Path, default=ROOT / "results")

    plant = sub.add_parser("plant", help="the plant alone in open loop from the paper's x(0)")
    plant.add_argument("--fmu", type=Path, default=DIST / "FlexibleJointPlant.fmu")
    plant.add_argument("--out", type=Path, default=ROOT / "results")
    plant.add_argument("--stop-time", type=float, default=10.0)
    plant.add_argument("--step", type=float, default=1e-3, help="communication step [s]")

    bench = sub.add_parser("bench", help="closed-loop throughput in the fmpy master, the PythonFMU plant, the report")
    bench.add_argument("--native", type=Path, help="the native benchmark's results (results/bench_native.json)")
    bench.add_argument("--master", type=Path, dest="master_results",
                       help="the native master's benchmark (results/bench_master.json)")
    bench.add_argument("--out-dir", type=Path, default=ROOT / "results", help="where bench.md and bench.json go")
    bench.add_argument("--runs", type=int, default=9, help="repetitions of each loop (default 9)")
    bench.add_argument("--steps", type=int, default=20_000, help="communication steps per loop (default 20000)")
    bench.add_argument("--dist", type=Path, default=DIST)
    bench.add_argument("--build-dir", type=Path, default=ROOT / "target" / "pythonfmu",
                       help="where `pythonfmu build` puts the PythonFMU plant")

    paper = sub.add_parser("paper", help="the paper's section 5: every figure, its claims and their verdicts")
    paper.add_argument("--out-dir", type=Path, default=ROOT / "results" / "paper")
    paper.add_argument("--quick", action="store_true", help="smoke test: 1 s, 20x larger steps (not the reproduction)")
    paper.add_argument("--workers", type=int, default=2, help="worker processes, 1 or 2 (default 2)")
    paper.add_argument("--dist", type=Path, default=DIST)
    paper.add_argument("--save-runs", action="store_true",
                       help="keep every run (every trace) in DIR/runs.pkl for --replot")
    paper.add_argument("--replot", action="store_true", help="redraw figures and summary from the runs kept by --save-runs")
    paper.add_argument("--sweep-summary", type=Path,
                       help="judge the robustness claim by this campaign sweep's summary.json instead of "
                            "running the sweep (OUT_DIR/robustness/sweep/)")
    camp = sub.add_parser("campaign", help="Monte-Carlo robustness campaign on Dask (results/campaign/)")
    camp.add_argument("--n", type=int, help="number of parameter sets (default 1000)")
    camp.add_argument("--seed", type=int, default=1, help="seed of numpy's default_rng (default 1)")
    camp.add_argument("--workers", type=int, default=2, help="worker processes of the embedded LocalCluster (default 2)")
    camp.add_argument("--scheduler", metavar="tcp://host:port", help="use this existing Dask cluster instead")
    camp.add_argument("--out-dir", type=Path, default=ROOT / "results" / "campaign")
    camp.add_argument("--stop-time", type=float, default=10.0)
    camp.add_argument("--controller", action="append", metavar="NAME",
                      help="configurations to run (repeatable): sfc, ofc_remedies, ofc_eps0.1 (the default three), ofc_published")
    camp.add_argument("--check-convergence", type=int, default=0, metavar="K",
                      help="instead: the first K sets at each step h and at h/10 (convergence.md)")
    camp.add_argument("--sweep", metavar="NAME=V1,V2,...",
                      help="instead: the sets at every value of a controller parameter (disturbance_bound), "
                           "sfc and ofc_remedies by default, into OUT_DIR/sweep/")
    camp.add_argument("--connect-timeout", type=float, default=10.0, help="seconds to reach --scheduler (default 10)")
    camp.add_argument("--dist", type=Path, default=DIST)
    camp.add_argument("--no-progress", action="store_true", help="no progress bar")
    camp.add_argument("--master", choices=MASTERS, default="native",
                      help="the co-simulation master: native (Rust, default) or fmpy (the reference); the same results")

    study = sub.add_parser("sensor", help="which eps each encoder allows: eps x sensors on Dask (results/sensor/)")
    study.add_argument("--seed", type=int, default=1, help="the noise seeds follow from it (default 1)")
    study.add_argument("--workers", type=int, default=2, help="worker processes of the embedded LocalCluster (default 2)")
    study.add_argument("--scheduler", metavar="tcp://host:port", help="use this existing Dask cluster instead")
    study.add_argument("--connect-timeout", type=float, default=10.0, help="seconds to reach --scheduler (default 10)")
    study.add_argument("--out-dir", type=Path, default=ROOT / "results" / "sensor")
    study.add_argument("--no-progress", action="store_true", help="no progress bar")
    study.add_argument("--dist", type=Path, default=DIST)
    study.add_argument("--master", choices=MASTERS, default="native",
                       help="the co-simulation master: native (Rust, default) or fmpy (the reference); the same results")

    des = sub.add_parser("design", help="the controller settings that work with an encoder, sample rate and "
                                        "uncertainty: searched on Dask, verified on fresh sets (results/design/)")
    des.add_argument("--sensor", action="append", metavar="NAME",
                     help="a sensor of the sensor study (ideal, enc16, enc12, enc10, noise1e-5, noise1e-4, noise1e-3), "
                          "all (those seven) or continuous (the paper's measurement: no encoder, h = 2e-4 s); repeatable")
    des.add_argument("--counts-per-rev", type=int, help="your encoder's counts per revolution (instead of --sensor)")
    des.add_argument("--noise-std", type=float, help="your encoder's noise [rad] (instead of --sensor)")
    des.add_argument("--name", default="custom", help="the folder of --counts-per-rev/--noise-std's design (custom)")
    des.add_argument("--sample-period", type=float, help="T [s]: the sensor's period and the controller's step (1e-3)")
    des.add_argument("--u-max", type=float, help="the clamp [N.m] (10)")
    des.add_argument("--uncertainty", type=float, help="U: M, L, K, I, J within +-U of nominal (0.2)")
    des.add_argument("--space", action="append", metavar="NAME=LOW:HIGH|NAME=V1,V2,...|NAME=V",
                     help="a searched range (log-uniform), a set of values, or a fixed value, for eps, "
                          "disturbance_bound, boundary_layer, limit_factor, surface_pole (repeatable)")
    des.add_argument("--grid", type=int, metavar="K", help="instead of the search: every point of the space, "
                                                           "K log-spaced values per range")
    des.add_argument("--generations", type=int, default=12, help="differential evolution's generations (12)")
    des.add_argument("--population", type=int, default=6, help="its population per dimension (6)")
    des.add_argument("--search-sets", type=int, default=100, help="parameter sets each setting is scored on (100)")
    des.add_argument("--verify-sets", type=int, default=1000, help="fresh sets of the verification (1000)")
    des.add_argument("--sensitivity-points", type=int, default=7, help="values per parameter around the best (7; 0: none)")
    des.add_argument("--seed", type=int, default=1, help="the search's seed and sets; the verification's are seed + 1000")
    des.add_argument("--workers", type=int, default=2, help="worker processes of the embedded LocalCluster (default 2)")
    des.add_argument("--scheduler", metavar="tcp://host:port", help="use this existing Dask cluster instead")
    des.add_argument("--connect-timeout", type=float, default=10.0, help="seconds to reach --scheduler (default 10)")
    des.add_argument("--out-dir", type=Path, default=ROOT / "results" / "design")
    des.add_argument("--no-progress", action="store_true", help="no progress bar")
    des.add_argument("--replot", action="store_true",
                     help="instead: redraw every OUT_DIR/<hardware>/ (figures, summary.md) and the table from "
                          "its summary.json and trials.csv, running nothing")
    des.add_argument("--dist", type=Path, default=DIST)

    args = parser.parse_args(argv)
    origin = provenance.Origin(provenance.command(argv))
    if args.job in ("closed-loop", "run"):
        missing = [p for p in (getattr(args, "dist", DIST) / f"{m}.fmu" for m in ("FlexibleJointPlant", "SmcHgoController"))
                   if not p.is_file()]
        if missing:
            parser.error(f"no FMU archive at {missing[0]}: pack them with `cargo xtask dist`, or name their folder "
                         f"with --dist DIR or ${DIST_ENV}")
    if args.job == "closed-loop":
        closed_loop_job.run(args.out, args.step, args.stop_time, args.output_interval, origin=origin)
    elif args.job == "step-table":
        from sfjrm_cosim import step_table_job  # needs scipy (the continuous-time reference)

        step_table_job.run(args.out, args.tolerance, args.eps or [0.1, 0.01, 0.001], args.stop_time, origin=origin)
    elif args.job == "paper":
        from sfjrm_cosim.paper import job as paper_job  # needs scipy (the continuous-time reference)

        paper_job.run(args.out_dir, args.dist, quick=args.quick, workers=args.workers, replot=args.replot,
                       save_runs=args.save_runs, origin=origin, sweep_summary=args.sweep_summary)
    elif args.job == "run":
        fmus = dict(plant_fmu=args.dist / "FlexibleJointPlant.fmu", controller_fmu=args.dist / "SmcHgoController.fmu")
        common = dict(stop_time=args.stop_time, output_feedback=args.scenario == "ofc",
                      plant=assignments(args.plant), ctrl=assignments(args.ctrl), reference=args.reference,
                      fmi=args.fmi, **fmus)
        cost = ""
        if args.interface == "me":
            from sfjrm_cosim.me_master import MECase, simulate

            if args.sensor:
                parser.error("--sensor is for co-simulation (the Model Exchange master has no sensor)")
            result, stats = simulate(MECase(**common))
            cost = f" (model exchange{', FMI 3.0' if args.fmi == 3 else ''}: {stats.line()})"
        else:
            sensor = assignments(args.sensor) if args.sensor else None
            try:
                result = cosimulate(Case(step=args.step, derivatives=args.derivatives, sensor=sensor,
                                         sensor_fmu=args.dist / "EncoderSensor.fmu", **common))
            except ValueError as e:
                parser.error(str(e))
            except FMICallException as e:  # the FMU logged why, above
                raise SystemExit(f"run: {e}") from None
        write_csv(args.out, result)
        print(f"{args.scenario}{cost}: {len(result)} points to t = {result.time[-1]:g} s; "
              f"theta1(end) = {result.theta1[-1]:.4e} rad, max |theta1| = {abs(result.theta1).max():.4f} rad, "
              f"max |u| = {abs(result.u).max():.3f} N.m; wrote {args.out}")
    elif args.job == "bench":
        from sfjrm_cosim.bench import job as bench_job  # needs pythonfmu

        if args.runs < 1 or args.steps < 1:
            parser.error("--runs and --steps must be >= 1")
        bench_job.run(args.native, args.out_dir, args.runs, args.steps, args.dist, args.build_dir, origin=origin,
                      master_path=args.master_results)
    elif args.job == "campaign":
        from sfjrm_cosim.campaign import job  # needs dask.distributed and scipy

        if args.n is None:
            from sfjrm_cosim.campaign.sweep import DEFAULT_N

            args.n = DEFAULT_N if args.sweep else 1000
        if args.n < 1 or args.workers < 1 or args.check_convergence < 0:
            parser.error("--n and --workers must be >= 1, --check-convergence >= 0")
        try:
            job.run(args.n, args.seed, args.workers, args.scheduler, args.out_dir, args.stop_time, args.dist,
                    args.controller, args.check_convergence, show_progress=not args.no_progress,
                    connect_timeout=args.connect_timeout, origin=origin, sweep_text=args.sweep, master=args.master)
        except ValueError as e:
            parser.error(str(e))
        except KeyboardInterrupt:
            raise SystemExit("campaign: interrupted; the runs finished so far are kept in the journal "
                             "(OUT_DIR/.journal/): the same command resumes from them") from None
    elif args.job == "sensor":
        from sfjrm_cosim.sensor_study import job as sensor_job  # needs dask.distributed and scipy

        if args.workers < 1:
            parser.error("--workers must be >= 1")
        sensor_job.run(args.out_dir, args.dist, args.seed, args.workers, args.scheduler, not args.no_progress,
                       args.connect_timeout, origin=origin, master=args.master)
    elif args.job == "design":
        from sfjrm_cosim.design import cli, job as design_job  # needs dask.distributed and scipy

        if args.replot:
            from sfjrm_cosim.design import report as design_report

            print(f"redrew {design_report.replot(args.out_dir)} design(s) in {args.out_dir}")
            return
        try:
            hardwares = cli.hardwares(args)
            design_job.run(hardwares, args.out_dir, args.dist, args.space, seed=args.seed, search_sets=args.search_sets,
                           verify_sets=args.verify_sets, generations=args.generations, population=args.population,
                           grid_per_range=args.grid, sensitivity_points=args.sensitivity_points, workers=args.workers,
                           scheduler=args.scheduler, connect_timeout=args.connect_timeout,
                           show_progress=not args.no_progress, origin=origin)
        except ValueError as e:
            parser.error(str(e))
        except KeyboardInterrupt:
            raise SystemExit("design: interrupted; the settings evaluated so far are kept in the journal "
                             "(OUT_DIR/<hardware>/.journal/): the same command resumes from them") from None
    else:
        plant_job.run(args.fmu, args.out, args.stop_time, args.step)


if __name__ == "__main__":
    main()
