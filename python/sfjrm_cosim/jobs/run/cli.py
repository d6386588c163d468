"""`python -m sfjrm_cosim run`: one closed-loop co-simulation (or Model Exchange run) from the command
line, written to a CSV, and one line printed about it."""

from pathlib import Path

from sfjrm_cosim import DIST, ROOT
from sfjrm_cosim.jobs.args import assignments, move, require_archives, steps


def register(subparsers):
    p = subparsers.add_parser("run", help="one closed-loop co-simulation, written to a CSV")
    p.add_argument("--step", type=steps, default=1e-4, help="a step [s], or a comma-separated list used in turn")
    p.add_argument("--stop-time", type=float, default=10.0)
    p.add_argument("--scenario", choices=["ofc", "sfc"], default="ofc", help="output or state feedback")
    p.add_argument("--derivatives", action="store_true", help="pass the plant's derivatives of theta1 to the controller")
    p.add_argument("--interface", choices=["cs", "me"], default="cs",
                   help="cs: co-simulation at --step (default); me: both FMUs as Model Exchange, one ODE "
                        "solved by scipy's Radau (the continuous-time loop; --step and --derivatives do not apply)")
    p.add_argument("--plant", action="append", metavar="NAME=VALUE", help="plant start value (repeatable)")
    p.add_argument("--ctrl", action="append", metavar="NAME=VALUE", help="controller start value (repeatable)")
    p.add_argument("--fmi", type=int, choices=[2, 3], default=2,
                   help="the FMI 2.0 archives (default) or the FMI 3.0 ones in DIST/fmi3/ (no --derivatives)")
    p.add_argument("--reference", type=move, metavar="R0:R1:START:DURATION",
                   help="track a rest-to-rest move from R0 to R1 rad starting at START s, taking DURATION s")
    p.add_argument("--sensor", action="append", metavar="NAME=VALUE",
                   help="place an EncoderSensor between theta1 and y with this start value (repeatable, e.g. "
                        "--sensor counts_per_rev=4096 --sensor noise_std=1e-4; co-simulation only)")
    p.add_argument("--out", type=Path, default=ROOT / "results" / "run.csv")
    p.add_argument("--dist", type=Path, default=DIST)
    p.set_defaults(run=run)


def run(args, origin, error):
    require_archives(args.dist, error)
    from fmpy.fmi1 import FMICallException

    from sfjrm_cosim.masters.case import Case
    from sfjrm_cosim.masters.cosim import cosimulate, write_csv

    fmus = dict(plant_fmu=args.dist / "FlexibleJointPlant.fmu", controller_fmu=args.dist / "SmcHgoController.fmu")
    common = dict(stop_time=args.stop_time, output_feedback=args.scenario == "ofc",
                  plant=assignments(args.plant), ctrl=assignments(args.ctrl), reference=args.reference,
                  fmi=args.fmi, **fmus)
    cost = ""
    if args.interface == "me":
        from sfjrm_cosim.masters.model_exchange import MECase, simulate

        if args.sensor:
            error("--sensor is for co-simulation (the Model Exchange master has no sensor)")
        result, stats = simulate(MECase(**common))
        cost = f" (model exchange{', FMI 3.0' if args.fmi == 3 else ''}: {stats.line()})"
    else:
        sensor = assignments(args.sensor) if args.sensor else None
        try:
            result = cosimulate(Case(step=args.step, derivatives=args.derivatives, sensor=sensor,
                                     sensor_fmu=args.dist / "EncoderSensor.fmu", **common))
        except ValueError as e:
            error(str(e))
        except FMICallException as e:  # the FMU logged why, above
            raise SystemExit(f"run: {e}") from None
    write_csv(args.out, result)
    print(f"{args.scenario}{cost}: {len(result)} points to t = {result.time[-1]:g} s; "
          f"theta1(end) = {result.theta1[-1]:.4e} rad, max |theta1| = {abs(result.theta1).max():.4f} rad, "
          f"max |u| = {abs(result.u).max():.3f} N.m; wrote {args.out}")
