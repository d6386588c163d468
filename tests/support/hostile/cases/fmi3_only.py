"""The hostile cases of FMI 3.0 only: fmi3Instantiate*'s refusals (tokens, names, no logger, the
scheduled execution these FMUs do not have) and nValues other than nValueReferences."""

import ctypes as C
import math

from ..common import CS, ERROR, ME, OK, WARNING, expect, reals, tried, trace
from ..fmi3 import LOGGER3, b3, vrs3
from ..suite import case


@case("fmi3_instantiate[refused]", fmi=(3,))
def _(ctx):
    """NULL, wrong (the FMI 2.0 GUID), empty token; NULL and empty names: NULL and an Error message
    naming the function; a NULL logMessage (allowed in FMI 3.0) gives a working instance, and a
    refusal without a logger returns NULL quietly; fmi3InstantiateScheduledExecution: NULL."""
    L = ctx.lib
    fmi2_guid = "{00000000-0000-0000-0000-000000000000}"
    for kind, function in ((CS, "fmi3InstantiateCoSimulation"), (ME, "fmi3InstantiateModelExchange")):
        for label, kwargs in [("wrong token", {"guid": fmi2_guid}), ("NULL token", {"guid": False}),
                              ("empty token", {"guid": ""}), ("empty instance name", {"name": ""}),
                              ("NULL instance name", {"name": None})]:
            trace(f"{function} with {label}")
            seen = len(ctx.log)
            tried()
            c = ctx.instantiate(kind=kind, **kwargs)
            if c:
                ctx.free(c)
            assert not c, f"{function} with {label}: not NULL"
            new = [r for r in ctx.log[seen:] if r[1] == ERROR and function in r[3]]
            assert new, f"{function} with {label}: no Error message naming it; {ctx.log[seen:]}"
            tried()
            assert not ctx.instantiate(kind=kind, callbacks=None, **{"guid": fmi2_guid, **kwargs}), (
                f"{function} with {label} and no logger: not NULL")
        tried()
        c = ctx.instantiate(kind=kind, callbacks=None)
        assert c, f"{function} with logMessage NULL returned NULL"
        expect(ctx.enter_init(c, stop=math.nan), ERROR, "fmi3EnterInitializationMode(stop NaN) without a logger")
        expect(ctx.enter_init(c), OK, "fmi3EnterInitializationMode")
        expect(L.fmi3ExitInitializationMode(c), (OK, WARNING), "fmi3ExitInitializationMode")
        ctx.free(c)
    for logger in (ctx._logger3, LOGGER3()):
        seen = len(ctx.log)
        tried()
        c = L.fmi3InstantiateScheduledExecution(b"s", ctx.md.guid.encode(), None, 0, 1, ctx.env("s"), logger,
                                                None, None, None)
        assert not c, "fmi3InstantiateScheduledExecution: not NULL"
        if logger is ctx._logger3:
            assert [r for r in ctx.log[seen:] if r[1] == ERROR and "fmi3InstantiateScheduledExecution" in r[3]], (
                ctx.log[seen:])
    c, _ = ctx.new(ctx.STEP)  # the library still works
    ctx.free(c)


@case("fmi3_values[nValues other than nValueReferences]", fmi=(3,))
def _(ctx):
    """The variables are scalars: nValues must equal nValueReferences; the arrays are long enough."""
    c, name = ctx.new(ctx.STEP)
    L = ctx.lib
    o, i = ctx.real_output, ctx.real_input
    room = reals(*[0.0] * 8)
    checks = []
    for nvr, n in ((1, 0), (1, 2), (2, 1), (0, 1), (1, 2**64 - 1)):
        two = vrs3(o, o)
        for io in ("Get", "Set"):
            vr = two if io == "Get" else vrs3(i, i)
            checks.append((f"fmi3{io}Float64", f"nValues = {n}",
                           lambda f=getattr(L, f"fmi3{io}Float64"), vr=vr, nvr=nvr, n=n: f(c, vr, nvr, room, n)))
        checks.append(("fmi3GetInt32", f"nValues = {n}",
                       lambda nvr=nvr, n=n: L.fmi3GetInt32(c, two, nvr, (C.c_int32 * 8)(), n)))
        checks.append(("fmi3SetBoolean", f"nValues = {n}", lambda nvr=nvr, n=n: L.fmi3SetBoolean(c, two, nvr, b3(*[0] * 8), n)))
        checks.append(("fmi3GetOutputDerivatives", f"nValues = {n}",
                       lambda nvr=nvr, n=n: L.fmi3GetOutputDerivatives(c, two, nvr, (C.c_int32 * 2)(1, 1), room, n)))
    for function, word, call in checks:
        ctx.refused(c, name, function, call, also=word)
    expect(ctx.do_step(c, 0.0, 1e-3), (OK, WARNING), "fmi3DoStep")
    ctx.free(c)
