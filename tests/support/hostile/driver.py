"""Child-process entry point of tests/fmus/test_hostile.py: runs hostile cases on one FMU.

    python -m hostile.driver UNZIP_DIR CASE [CASE ...]     (from tests/support)

prints "START <case>" on stderr before each case (so that the parent knows which case a crash or a
hang interrupted) and one JSON line {"case": ..., "ok": bool, "detail": ..., "calls": ...} per
finished case on stdout. UNZIP_DIR of an FMI 2.0 archive runs the cases through fmi2.Ctx2, of an
FMI 3.0 archive (dist/fmi3/<Model>.fmu) through fmi3.Ctx3 (suite.cases(fmi))."""

import json
import sys

from . import common
from .common import Model
from .suite import cases, ctx_class


def registry(unzip_dir):
    """(the Ctx class, the cases) for the unzipped archive: FMI 2.0 or FMI 3.0."""
    fmi = Model(unzip_dir).fmi
    return ctx_class(fmi), cases(fmi)


def main(argv):
    unzip_dir, names = argv[1], argv[2:]
    context, suite = registry(unzip_dir)
    ctx = context(unzip_dir)
    for name in names:
        print(f"START {name}", file=sys.stderr, flush=True)
        common.TRIED = 0
        f, _ = suite[name]
        try:
            f(ctx)
            result = {"case": name, "ok": True, "detail": ""}
        except AssertionError as e:
            result = {"case": name, "ok": False, "detail": str(e)}
        except Exception as e:  # a bug of the test itself: report it as a failure
            result = {"case": name, "ok": False, "detail": f"{type(e).__name__}: {e}"}
        result["calls"] = common.TRIED
        print(json.dumps(result), flush=True)


if __name__ == "__main__":
    main(sys.argv)
