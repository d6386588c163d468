"""What a run costs in control effort, measured in the worker (the trajectory never leaves it): the
fraction of time u sits at the clamp, the chattering of u in the sliding phase (the paper job's
high-pass RMS, ``metrics.chattering``) and the settling time of theta1 into the paper job's band
(``metrics.SETTLE_BAND``, 1e-3 rad). What is not measured (no sliding phase, a failed run) is
None, so that rows compare equal (a NaN never does)."""

import math

from sfjrm_cosim import metrics
from sfjrm_cosim.masters.reference import CTRL_DEFAULTS

def u_max(config) -> float:
    """The clamp of a configuration (inf when it does not saturate)."""
    ctrl = config.get("ctrl", {})
    saturate = ctrl.get("saturate", CTRL_DEFAULTS["saturate"])
    return float(ctrl.get("u_max", CTRL_DEFAULTS["u_max"])) if saturate else math.inf


def measures(r, config) -> dict:
    """The effort measures of one co-simulation result (cosim.cosimulate's record array)."""
    hp_rms = metrics.chattering(r)["hp_rms"]
    return {"clamp_fraction": metrics.clamp_fraction(r.time, r.u, u_max(config)),
            "hp_rms": None if math.isnan(hp_rms) else hp_rms,
            "settling_time_paper": metrics.settling_time(r.time, r.theta1, metrics.SETTLE_BAND)}


def failed() -> dict:
    """The effort measures of a run that did not complete: nothing measured."""
    return {"clamp_fraction": None, "hp_rms": None, "settling_time_paper": math.inf}
