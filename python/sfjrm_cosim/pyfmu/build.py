"""Pack the PythonFMU plant with `pythonfmu build` (nothing built is committed)."""

import subprocess
import sys
from pathlib import Path

SOURCE = Path(__file__).resolve().parent / "flexible_joint_plant.py"
MODEL_IDENTIFIER = "FlexibleJointPlantPy"


def build(dest_dir: Path) -> Path:
    """Run `python -m pythonfmu build -f SOURCE -d dest_dir`; returns the .fmu path."""
    dest_dir = Path(dest_dir)
    dest_dir.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "pythonfmu", "build", "-f", str(SOURCE), "-d", str(dest_dir)]
    done = subprocess.run(cmd, capture_output=True, text=True)
    fmu = dest_dir / f"{MODEL_IDENTIFIER}.fmu"
    if done.returncode != 0 or not fmu.is_file():
        raise RuntimeError(f"`{' '.join(cmd)}` failed (exit {done.returncode}):\n{done.stdout}{done.stderr}")
    return fmu
