"""The start values of the models' parameters, read from their model descriptions (the single source
of the variables, ``modelDescription/<Model>.xml``): the defaults that the jobs and the
continuous-time reference use, so that no second copy can drift from what the FMUs start with.

The folder is ``$SFJRM_MODEL_DESCRIPTIONS`` if set, else the repository's ``modelDescription/``.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path

from sfjrm_cosim import ROOT

ENV = "SFJRM_MODEL_DESCRIPTIONS"
TYPES = {"Real": float, "Integer": int, "Boolean": lambda text: text == "true"}


def folder() -> Path:
    return Path(os.environ.get(ENV) or ROOT / "modelDescription")


@cache
def start_values(model: str) -> dict[str, float | int | bool]:
    """Every parameter of ``model`` that has a start value, by name, as its type's Python value."""
    path = folder() / f"{model}.xml"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no model description of {model} (set {ENV} to the folder that holds it)")
    out = {}
    for variable in ET.parse(path).getroot().iter("ScalarVariable"):
        if variable.get("causality") != "parameter":
            continue
        for element in variable:
            if element.tag in TYPES and element.get("start") is not None:
                out[variable.get("name")] = TYPES[element.tag](element.get("start"))
    return out


def defaults(model: str, names) -> dict[str, float | int | bool]:
    """The start values of ``names`` (a KeyError names one the description lacks)."""
    values = start_values(model)
    missing = [n for n in names if n not in values]
    if missing:
        raise KeyError(f"{model}'s model description has no parameter start value for {missing}")
    return {n: values[n] for n in names}
