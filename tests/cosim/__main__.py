"""Command line of the co-simulation jobs: ``python -m cosim plant [--stop-time T] [--step H]``."""

import argparse
from pathlib import Path

from cosim import plant_job

ROOT = Path(__file__).resolve().parents[2]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m cosim", description=__doc__)
    sub = parser.add_subparsers(dest="job", required=True)
    plant = sub.add_parser("plant", help="open-loop simulation of the plant FMU from the paper's x(0)")
    plant.add_argument("--fmu", type=Path, default=ROOT / "dist" / "FlexibleJointPlant.fmu")
    plant.add_argument("--out", type=Path, default=ROOT / "results")
    plant.add_argument("--stop-time", type=float, default=10.0)
    plant.add_argument("--step", type=float, default=1e-3, help="communication step size [s]")
    args = parser.parse_args(argv)
    if args.job == "plant":
        plant_job.run(args.fmu, args.out, args.stop_time, args.step)


if __name__ == "__main__":
    main()
