"""What the jobs' command lines share: start values as NAME=VALUE (`value`, `assignments`), one step
or a list of them (`steps`), a rest-to-rest move (`move`), a parameter's values as NAME=... with
positive numbers (`named`, `positive`), the options of a job's Dask cluster (`add_cluster_options`),
and the check that the FMU archives a job needs are there (`require_archives`)."""

import argparse
import math

from sfjrm_cosim import DIST_ENV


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


def named(text: str, option: str, forms: str, known, known_as: str) -> tuple[str, str]:
    """NAME=REST of the option `option` -> (NAME stripped, REST); a ValueError where there is no "="
    (naming the `forms` expected) or NAME is not one of `known` (listed after `known_as`)."""
    name, sep, rest = text.partition("=")
    name = name.strip()
    if not sep:
        raise ValueError(f"{option}: expected {forms}, got {text!r}")
    if name not in known:
        raise ValueError(f"{option}: unknown parameter {name!r}; {known_as} {', '.join(known)}")
    return name, rest


def positive(text: str, where: str, what: str) -> float:
    """The number `text`, positive and finite; else a ValueError that starts with `where` and says
    that `what` must be."""
    try:
        v = float(text)
    except ValueError:
        raise ValueError(f"{where}: {text.strip()!r} is not a number") from None
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{where}: {what} must be positive and finite, got {text.strip()}")
    return v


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


def require_archives(dist, error):
    """Stop by ``error`` (the parser's) when the plant's or the controller's archive is not in ``dist``."""
    missing = [p for p in (dist / f"{m}.fmu" for m in ("FlexibleJointPlant", "SmcHgoController")) if not p.is_file()]
    if missing:
        error(f"no FMU archive at {missing[0]}: pack them with `cargo xtask dist`, or name their folder "
              f"with --dist DIR or ${DIST_ENV}")


def add_cluster_options(p):
    """--workers, --scheduler and --connect-timeout: the Dask cluster a job's runs go to."""
    p.add_argument("--workers", type=int, default=2, help="worker processes of the embedded LocalCluster (default 2)")
    p.add_argument("--scheduler", metavar="tcp://host:port", help="use this existing Dask cluster instead")
    p.add_argument("--connect-timeout", type=float, default=10.0, help="seconds to reach --scheduler (default 10)")
