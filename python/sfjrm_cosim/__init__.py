"""Co-simulation jobs of the FlexibleJointPlant and SmcHgoController FMUs (fmpy based).

``DIST`` is where the jobs find the packed FMUs by default: the folder ``$SFJRM_DIST`` names, if set,
else ``ROOT/dist``. ``ROOT`` is the repository this package sits in (``ROOT/python/sfjrm_cosim/``),
derived from this file's location: it holds ``dist/``, ``results/`` and ``target/``, the jobs' default
inputs and outputs. That holds for the editable install ``cargo xtask venv`` makes
(``pip install -e python/``) and for a run from the source tree; a copy installed elsewhere (a
non-editable ``pip install``) needs ``$SFJRM_DIST`` (and ``$SFJRM_MODEL_DESCRIPTIONS``, see
``descriptions``) or the paths on the command line (``--dist``, ``--out``, ``--out-dir``).
"""

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: The environment variable that names the folder of the packed FMUs.
DIST_ENV = "SFJRM_DIST"
DIST = Path(os.environ.get(DIST_ENV) or ROOT / "dist")
