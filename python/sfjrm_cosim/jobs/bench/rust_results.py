"""The Rust benchmark's results file (`results/bench_native.json`, written by `benches/native/`, which
dlopens the packaged .so and calls it through the C ABI): loading, checking its shape, and finding the
entry for a call.

Shape (schema 1): {"schema": 1, "machine": {...}, "entries": [{"group", "fmu", "case", "h", "ffi_ns",
"direct_ns", "ratio", "runs", ...}]}; ratio = ffi_ns / direct_ns, h and direct_ns may be null. An entry
measured through the FMI 3.0 C ABI too has `fmi3_ns` (ns per call through `fmi3*`), `fmi3_ratio`
(fmi3_ns / direct_ns) and `fmi3_same_outputs` (its outputs equal the FMI 2.0 side's bit for bit).

What a controller entry was measured with is read from its extra fields when present
(`output_feedback`, `eps`, `y_extrapolation_order`, `derivatives`, `n`), else from its `case` text:
"sfc"/"state" or "ofc"/"output feedback", "eps=0.001", "order=2" or "y_extrapolation_order=2",
"deriv..." for input derivatives, and for get/set the number of values ("all 7 outputs", "1 value").
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

REQUIRED = ("group", "fmu", "case", "ffi_ns")
# The controller's defaults (modelDescription/SmcHgoController.xml): what an entry means when it
# does not say otherwise.
DEFAULTS = {"output_feedback": True, "eps": 0.01, "y_extrapolation_order": 3, "derivatives": False}
COUNTS = {  # how many values "all" means, per FMU and group
    ("FlexibleJointPlant", "getReal"): 9, ("FlexibleJointPlant", "setReal"): 2,
    ("SmcHgoController", "getReal"): 7, ("SmcHgoController", "setReal"): 5,
}


class NativeFileError(ValueError):
    """The native results file exists but is not of the expected shape."""


def load(path: Path | None):
    """(data, None) for a valid file, (None, reason) when there is none; NativeFileError if malformed."""
    if path is None:
        return None, "no native results file given (--native)"
    path = Path(path)
    if not path.is_file():
        return None, f"native results file {path} not found"
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise NativeFileError(f"{path}: not valid JSON ({err})") from None
    if not isinstance(data, dict) or data.get("schema") != 1:
        raise NativeFileError(f"{path}: expected an object with \"schema\": 1, got {str(data)[:80]!r}")
    entries = data.get("entries")
    if not isinstance(entries, list):
        raise NativeFileError(f"{path}: \"entries\" must be a list")
    for i, entry in enumerate(entries):
        missing = [k for k in REQUIRED if not isinstance(entry, dict) or k not in entry]
        if missing:
            raise NativeFileError(f"{path}: entry {i} lacks {', '.join(missing)}")
        for key in ("ffi_ns", "direct_ns", "ratio", "h", "fmi3_ns", "fmi3_ratio"):
            value = entry.get(key)
            if value is not None and (not isinstance(value, (int, float)) or not math.isfinite(value)):
                raise NativeFileError(f"{path}: entry {i} ({entry['case']!r}): {key} = {value!r} is not a number")
    return data, None


def attributes(entry: dict) -> dict:
    """What the entry was measured with: its explicit fields, else what its case text says."""
    case = str(entry.get("case", "")).lower()
    out = {}
    if "output_feedback" in entry:
        out["output_feedback"] = bool(entry["output_feedback"])
    elif re.search(r"\bsfc\b|state", case):
        out["output_feedback"] = False
    elif re.search(r"\bofc\b|output feedback|output-feedback", case):
        out["output_feedback"] = True
    if "eps" in entry:
        out["eps"] = float(entry["eps"])
    elif m := re.search(r"eps\s*=\s*([0-9.]+(?:e[+-]?\d+)?)", case):
        out["eps"] = float(m.group(1))
    if "y_extrapolation_order" in entry:
        out["y_extrapolation_order"] = int(entry["y_extrapolation_order"])
    elif m := re.search(r"order\s*=?\s*(\d)", case):
        out["y_extrapolation_order"] = int(m.group(1))
    if "derivatives" in entry:
        out["derivatives"] = bool(entry["derivatives"])
    elif "deriv" in case:
        out["derivatives"] = True
    if "n" in entry:
        out["n"] = int(entry["n"])
    elif m := re.search(r"(\d+)\s+(?:outputs?|inputs?|values?|variables?)", case):
        out["n"] = int(m.group(1))
    elif "all" in case and (entry.get("fmu"), entry.get("group")) in COUNTS:
        out["n"] = COUNTS[(entry["fmu"], entry["group"])]
    return out


def _same(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=0.0)


def find(entries, group: str, fmu: str, h: float | None = None, **wanted):
    """The entry for one call: (entry, [what did not match]) or (None, [reason]).

    group, fmu and h must match. Then each wanted attribute (output_feedback, eps, derivatives,
    y_extrapolation_order, n) narrows the candidates, an entry that does not state it counting as the
    default; an attribute no candidate has is skipped and named in the list (n: the nearest count).
    """
    candidates = [e for e in entries if e["group"] == group and e["fmu"] == fmu
                  and (h is None or (e.get("h") is not None and _same(float(e["h"]), h)))]
    if not candidates:
        return None, [f"no {group} entry for {fmu}" + ("" if h is None else f" at h = {h:g}")]
    unmatched = []
    for key, value in wanted.items():
        if key == "n":
            continue

        def fits(e, key=key, value=value):
            got = attributes(e).get(key, DEFAULTS.get(key))
            return got == value or (isinstance(got, float) and isinstance(value, float) and _same(got, value))

        narrowed = [e for e in candidates if fits(e)]
        if narrowed:
            candidates = narrowed
        else:
            unmatched.append(f"{key} = {value}")
    if "n" in wanted:
        n = wanted["n"]
        counted = [e for e in candidates if "n" in attributes(e)]
        if counted:
            best = min(counted, key=lambda e: abs(attributes(e)["n"] - n))
            if attributes(best)["n"] != n:
                unmatched.append(f"n = {n} (entry has {attributes(best)['n']})")
            return best, unmatched
        unmatched.append(f"n = {n} (entries give no count)")
    return candidates[0], unmatched
