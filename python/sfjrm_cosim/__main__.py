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

from sfjrm_cosim import jobs, provenance


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m sfjrm_cosim", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="job", required=True)
    for cli in jobs.clis():
        cli.register(sub)

    args = parser.parse_args(argv)
    origin = provenance.Origin(provenance.command(argv))
    args.run(args, origin, parser.error)


if __name__ == "__main__":
    main()
