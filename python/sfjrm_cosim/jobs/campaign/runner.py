"""One run of the campaign, as a Dask task: a parameter set co-simulated with one controller
configuration. A run that fails (an FMU error, a refused call) is returned as a failed run with its
message; it never raises.

``master``: "native" (the Rust master, the default) or "fmpy"; both give the same rows.

The FMUs arrive as bytes (scattered once to every worker, so a cluster on other hosts needs no shared
files); each worker process writes them once to its own temporary directory.
"""

import hashlib
import math
import tempfile
from pathlib import Path

from sfjrm_cosim import fmu_log
from sfjrm_cosim.jobs.campaign import effort, metrics
from sfjrm_cosim.masters.case import Case
from sfjrm_cosim.masters.cosim import cosimulate

_FILES: dict[str, Path] = {}
_SEEN: dict[int, tuple[bytes, Path]] = {}


def fmu_file(blob: bytes, name: str) -> Path:
    """The FMU's bytes as a file of this process (written once per content; a worker is given the same
    scattered object for every task, which is recognized without hashing it again)."""
    seen = _SEEN.get(id(blob))
    if seen is not None and seen[0] is blob:
        return seen[1]
    key = hashlib.sha256(blob).hexdigest()
    if key not in _FILES:
        path = Path(tempfile.mkdtemp(prefix="campaign_fmu_")) / name
        path.write_bytes(blob)
        _FILES[key] = path
    _SEEN[id(blob)] = (blob, _FILES[key])
    return _FILES[key]


def _fmu_errors(records, start):
    """The error messages the FMUs logged since record ``start`` (then forgets them)."""
    messages = [str(r) for r in records[start:] if r.status >= 2]
    del records[start:]
    return messages


def run_case(case: Case):
    """(the record array, "") or (None, the error: the exception and the last 3 error messages the FMUs
    logged), on the case's master; the same text from either."""
    sink = fmu_log.sink() if case.master == "fmpy" else None
    start = len(sink.records) if sink else 0
    try:
        r = cosimulate(case, logger=sink.callbacks if sink else None)
    except Exception as e:  # noqa: BLE001 - an FMU error is a result of the study, not its crash
        logged = _fmu_errors(sink.records, start) if sink else list(getattr(e, "logged", []))
        return None, " | ".join([f"{type(e).__name__}: {e}"] + logged[-3:])
    if sink:
        _fmu_errors(sink.records, start)
    return r, ""


def simulate(index: int, params: dict, controller: str, config: dict, stop_time: float,
             plant_fmu: bytes, controller_fmu: bytes, master: str = "native") -> dict:
    """One co-simulation; the row of runs.csv (without the parameters), with the effort measures."""
    case = Case(step=config["step"], stop_time=stop_time, output_feedback=config["output_feedback"],
                plant=dict(params), ctrl=dict(config.get("ctrl", {})),
                plant_fmu=fmu_file(plant_fmu, "FlexibleJointPlant.fmu"),
                controller_fmu=fmu_file(controller_fmu, "SmcHgoController.fmu"), master=master)
    row = {"index": index, "controller": controller}
    r, error = run_case(case)
    if r is None:
        row.update(metrics.failed())
        row.update(effort.failed())
        row["error"] = error
        return row
    row.update(metrics.evaluate(r.time, r.theta1, r.u))
    row.update(effort.measures(r, config) if math.isfinite(row["peak_u"]) else effort.failed())
    row["error"] = "" if all(map(math.isfinite, (row["final_theta1"], row["peak_u"]))) else "non-finite values"
    return row
