"""Co-simulation jobs of the FlexibleJointPlant and SmcHgoController FMUs (fmpy based).

``ROOT`` is the repository this package sits in (``ROOT/python/sfjrm_cosim/``), derived from this
file's location: it holds ``dist/`` (the packed FMUs, ``DIST``), ``results/`` and ``target/``, the
jobs' default inputs and outputs. That holds for the editable install ``cargo xtask venv`` makes
(``pip install -e python/``) and for a run from the source tree; a copy installed elsewhere (a
non-editable ``pip install``) needs the paths given on the command line (``--dist``, ``--out``,
``--out-dir``).
"""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DIST = ROOT / "dist"
