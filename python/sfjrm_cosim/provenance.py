"""How a results file was made: its command line and wall time, written at the top of every summary
so that the numbers quoted from it never need a hand-copied command or time; and ``finite``, which
makes a summary strict JSON.

``cargo xtask run|paper|campaign|bench`` sets ``SFJRM_COSIM_LAUNCHER`` to its own command line; the
line then names both: "Written by `cargo xtask paper --quick` (`python -m sfjrm_cosim paper --quick`)
in 1 min 12 s on 2026-12-15 02:10 UTC".
"""

from __future__ import annotations

import datetime
import math
import os
import shlex
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

LAUNCHER = "SFJRM_COSIM_LAUNCHER"


def command(argv=None) -> str:
    """The job's command line: ``sfjrm-cosim ARGS`` when started by the console script, else
    ``python -m sfjrm_cosim ARGS`` (``argv`` given: the arguments of a call to ``main``)."""
    args = sys.argv[1:] if argv is None else [str(a) for a in argv]
    script = argv is None and Path(sys.argv[0]).name == "sfjrm-cosim"
    return ("sfjrm-cosim" if script else "python -m sfjrm_cosim") + "".join(" " + shlex.quote(a) for a in args)


def duration(seconds: float) -> str:
    """41.2 s, 11 min 3 s, 2 h 5 min."""
    if seconds < 60:
        return f"{seconds:.1f} s"
    whole = int(round(seconds))
    if whole < 3600:
        return f"{whole // 60} min {whole % 60} s"
    return f"{whole // 3600} h {whole % 3600 // 60} min"


@dataclass
class Origin:
    """A job's command line and the moment it started."""

    command: str
    started: float = field(default_factory=time.perf_counter)
    launcher: str | None = field(default_factory=lambda: os.environ.get(LAUNCHER) or None)

    @classmethod
    def of(cls, origin: Origin | None, job: str) -> Origin:
        """``origin``, or one for a job run from Python (not from the command line), started now."""
        return origin if origin is not None else cls(f"python -m sfjrm_cosim {job}")

    def wall(self) -> float:
        return time.perf_counter() - self.started

    def line(self) -> str:
        """Written by `LAUNCHER` (`COMMAND`) in WALL on DATE: the wall time from the start to now."""
        how = f"`{self.launcher}` (`{self.command}`)" if self.launcher else f"`{self.command}`"
        now = datetime.datetime.now(datetime.timezone.utc)
        return f"Written by {how} in {duration(self.wall())} on {now:%Y-%m-%d %H:%M} UTC"


def finite(x):
    """x with inf and NaN as None, recursively (a summary.json that strict JSON readers take)."""
    if isinstance(x, dict):
        return {str(k): finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [finite(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x
