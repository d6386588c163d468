"""The hostile cases of FMI 2.0 only: fmi2Instantiate's refusals (its callbacks structure, fmuType)."""

import ctypes as C

from ..common import ERROR, tried, trace
from ..fmi2 import LOGGER, STEP_FINISHED, Callbacks
from ..suite import case


@case("fmi2_instantiate[refused]", fmi=(2,))
def _(ctx):
    tried(8)  # the eight refused fmi2Instantiate calls below (the setups count themselves)
    L = ctx.lib
    no_logger = Callbacks(LOGGER(), ctx._alloc, ctx._free, STEP_FINISHED(), None)
    assert not ctx.instantiate(callbacks=C.byref(no_logger)), "no logger: not NULL"
    assert not ctx.instantiate(callbacks=None), "NULL callbacks: not NULL"
    for label, kwargs in [("wrong GUID", {"guid": "{00000000-0000-0000-0000-000000000000}"}),
                          ("NULL GUID", {"guid": False}),
                          ("empty GUID", {"guid": ""}),
                          ("fmuType = 7", {"kind": 7}),
                          ("empty instance name", {"name": ""})]:
        trace(f"fmi2Instantiate with {label}")
        seen = len(ctx.log)
        c = ctx.instantiate(**kwargs)
        if c:
            L.fmi2FreeInstance(c)
        assert not c, f"fmi2Instantiate with {label}: not NULL"
        new = [r for r in ctx.log[seen:] if r[1] == ERROR and "fmi2Instantiate" in r[3]]
        assert new, f"fmi2Instantiate with {label}: no Error message naming it; {ctx.log[seen:]}"
    # NULL instance name
    seen = len(ctx.log)
    c = ctx.instantiate(None)
    assert not c, "NULL instance name: not NULL"
    assert [r for r in ctx.log[seen:] if r[1] == ERROR and "fmi2Instantiate" in r[3]], (
        f"NULL instance name: no Error message naming fmi2Instantiate; {ctx.log[seen:]}")
    # and the library still works
    c, _ = ctx.new(ctx.STEP)
    ctx.free(c)
