"""One run of the campaign, as a Dask task: a parameter set co-simulated with one controller
configuration. A run that fails (an FMU error, a refused call) is returned as a failed run with its
message; it never raises.

The FMUs arrive as bytes (scattered once to every worker, so a cluster on other hosts needs no shared
files); each worker process writes them once to its own temporary directory.
"""

import hashlib
import math
import tempfile
from pathlib import Path

from sfjrm_cosim import fmu_log
from sfjrm_cosim.campaign import effort, metrics
from sfjrm_cosim.master import Case, cosimulate

_FILES: dict[str, Path] = {}


def fmu_file(blob: bytes, name: str) -> Path:
    """The FMU's bytes as a file of this process (written once per content)."""
    key = hashlib.sha256(blob).hexdigest()
    if key not in _FILES:
        path = Path(tempfile.mkdtemp(prefix="campaign_fmu_")) / name
        path.write_bytes(blob)
        _FILES[key] = path
    return _FILES[key]


def _fmu_errors(records, start):
    """The error messages the FMUs logged since record ``start`` (then forgets them)."""
    messages = [str(r) for r in records[start:] if r.status >= 2]
    del records[start:]
    return messages


def simulate(index: int, params: dict, controller: str, config: dict, stop_time: float,
             plant_fmu: bytes, controller_fmu: bytes) -> dict:
    """One co-simulation; the row of runs.csv (without the parameters), with the effort measures."""
    sink = fmu_log.sink()
    start = len(sink.records)
    case = Case(step=config["step"], stop_time=stop_time, output_feedback=config["output_feedback"],
                plant=dict(params), ctrl=dict(config.get("ctrl", {})),
                plant_fmu=fmu_file(plant_fmu, "FlexibleJointPlant.fmu"),
                controller_fmu=fmu_file(controller_fmu, "SmcHgoController.fmu"))
    row = {"index": index, "controller": controller}
    try:
        r = cosimulate(case, logger=sink.callbacks)
    except Exception as e:  # noqa: BLE001 - an FMU error is a result of the campaign, not its crash
        logged = _fmu_errors(sink.records, start)
        row.update(metrics.failed())
        row.update(effort.failed())
        row["error"] = " | ".join([f"{type(e).__name__}: {e}"] + logged[-3:])
        return row
    _fmu_errors(sink.records, start)
    row.update(metrics.evaluate(r.time, r.theta1, r.u))
    row.update(effort.measures(r, config) if math.isfinite(row["peak_u"]) else effort.failed())
    row["error"] = "" if all(map(math.isfinite, (row["final_theta1"], row["peak_u"]))) else "non-finite values"
    return row
