"""The jobs of `python -m sfjrm_cosim`, one package each. Each package's ``cli`` module adds the job's
subcommand (``register(subparsers)``) and sets the function that runs it (``args.run(args, origin,
error)``); the job's own modules are imported only when it runs. ``JOBS`` lists the packages in the
order of ``--help``; ``args`` holds what their command lines share.

Jobs import the masters (`sfjrm_cosim.masters`) and the helpers at the package's top; a job may use
another's modules (the paper, the sensor study, the design and the benchmark the campaign's, the design
the sensor study's), never in a cycle (tests/jobs/test_layout.py)."""

import importlib

JOBS = ("closed_loop", "run", "step_table", "plant", "bench", "paper", "campaign", "sensor_study", "design")


def clis():
    """The ``cli`` module of each job, in the order of JOBS."""
    return [importlib.import_module(f"{__name__}.{name}.cli") for name in JOBS]
