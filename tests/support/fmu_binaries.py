"""Shared by tests/c_master/test_memory.py, tests/c_master/test_threads.py and tests/c_master/test_win64.py: the packaged FMUs unzipped, with their
GUID, library and value references read from each modelDescription.xml."""

import xml.etree.ElementTree as ET
from pathlib import Path

import fmpy

PLANT_FMU = "FlexibleJointPlant.fmu"
CONTROLLER_FMU = "SmcHgoController.fmu"
SENSOR_FMU = "EncoderSensor.fmu"


class Unzipped:
    """One FMU unzipped into a directory: guid, identifier, so, uri, vr[name], types[name], nx (the
    number of continuous states, model exchange)."""

    def __init__(self, fmu: Path, into: Path):
        self.fmu = Path(fmu)
        self.dir = Path(fmpy.extract(str(fmu), str(into)))
        root = ET.parse(self.dir / "modelDescription.xml").getroot()
        self.guid = root.get("guid")
        self.identifier = root.find("CoSimulation").get("modelIdentifier")
        self.so = self.dir / "binaries" / "linux64" / f"{self.identifier}.so"
        self.uri = (self.dir / "resources").as_uri()
        self.nx = len(root.find("ModelStructure").findall("Derivatives/Unknown"))
        self.ni = int(root.get("numberOfEventIndicators", "0"))
        self.vr, self.types = {}, {}
        for sv in root.iter("ScalarVariable"):
            name = sv.get("name")
            self.vr[name] = int(sv.get("valueReference"))
            self.types[name] = next(ch.tag for ch in sv if ch.tag in ("Real", "Integer", "Boolean", "String"))
        # A value reference the model does not declare (of any type).
        self.unknown_vr = max(self.vr.values()) + 1000


def unzip_both(dist_dir: Path, tmp: Path):
    """The plant and the controller (the closed loop)."""
    return unzip(dist_dir, tmp, ((PLANT_FMU, "plant"), (CONTROLLER_FMU, "ctrl")))


def unzip_all(dist_dir: Path, tmp: Path):
    """The plant, the controller and the encoder."""
    return unzip(dist_dir, tmp, ((PLANT_FMU, "plant"), (CONTROLLER_FMU, "ctrl"), (SENSOR_FMU, "sensor")))


def unzip(dist_dir: Path, tmp: Path, fmus):
    dist_dir = Path(dist_dir).resolve()
    out = []
    for name, sub in fmus:
        path = dist_dir / name
        if not path.is_file():
            raise FileNotFoundError(f"{path} does not exist: run `cargo xtask dist` first")
        out.append(Unzipped(path, tmp / sub))
    return tuple(out)
