"""The Rust master (``sfjrm_native``, built into the venv by ``cargo xtask venv``) behind the same
`Case`: the same FMI calls in the same order as `cosim.run_units`, so the same array bit for bit,
at the FMUs' own speed.

A failed FMI call raises fmpy's ``FMICallException`` with the message fmpy gives ("fmi2DoStep failed
with status 3 (error).") and the FMU's logged messages in ``logged``, so that a study's rows read the
same on either master; anything else the master refuses raises ``sfjrm_native.MasterError``.
"""

from __future__ import annotations

import atexit

import numpy as np
from fmpy.fmi1 import FMICallException

from sfjrm_cosim.masters.case import COLUMNS, Case

try:
    import sfjrm_native
except ImportError as e:  # pragma: no cover - the venv always has it
    raise ImportError("the native master is not installed: run `cargo xtask venv` (it builds sfjrm_native "
                      "from master/python with maturin)") from e

atexit.register(sfjrm_native.forget_archives)


def _starts(values: dict | None):
    return None if values is None else list(values.items())


def cosimulate(case: Case) -> np.ndarray:
    """`cosim.cosimulate` on the Rust master: the same record array."""
    steps = [float(case.step)] if np.ndim(case.step) == 0 else [float(h) for h in case.step]
    ref = case.reference
    rows = np.empty((len(case.steps()) + 1, len(COLUMNS)))
    try:
        sfjrm_native.cosimulate(
            rows, str(case.plant_fmu), str(case.controller_fmu), None if case.sensor is None else str(case.sensor_fmu),
            steps, float(case.stop_time), bool(case.output_feedback), bool(case.derivatives),
            bool(case.inputs_start_at_zero), _starts(case.plant), _starts(case.ctrl), _starts(case.sensor),
            None if ref is None else (float(ref.r0), float(ref.r1), float(ref.start), float(ref.duration)))
    except sfjrm_native.MasterError as e:
        function = getattr(e, "function", None)
        if function is None or e.status is None:
            raise
        error = FMICallException(function, e.status)
        error.logged = list(e.logged)
        raise error from None
    # The rows as records of COLUMNS, without a copy.
    return rows.view(RECORD)[:, 0].view(np.recarray)


RECORD = np.dtype([(name, np.float64) for name in COLUMNS])
