"""Wrong types, unknown value references, non-finite values, bad steps and communication points,
unknown log categories."""

import ctypes as C
import math

from ..common import CS, ERROR, EVENT, INIT, INST, ME, OK, WARNING, expect, reals
from ..suite import case


@case("values[wrong type, unknown vr]")
def _(ctx):
    c, name = ctx.new(ctx.STEP)
    get, put, v, vrs = ctx.get, ctx.set, ctx.values, ctx.vrs
    r, rn, i, o = ctx.real_param, ctx.real_param_name, ctx.real_input, ctx.real_output
    unknown = ctx.md.unknown_vr()
    out_derivatives = ctx.get_output_derivatives
    checks = [
        ("Get", "Integer", rn, lambda: get("Integer", c, vrs(r), 1, v("Integer", 0))),
        ("Get", "Boolean", rn, lambda: get("Boolean", c, vrs(r), 1, v("Boolean", 0))),
        ("Set", "Boolean", ctx.real_input_name, lambda: put("Boolean", c, vrs(i), 1, v("Boolean", 1))),
        ("Set", "Integer", ctx.real_input_name, lambda: put("Integer", c, vrs(i), 1, v("Integer", 1))),
        ("Get", "String", None, lambda: get("String", c, vrs(r), 1, (C.c_char_p * 1)())),
        ("Set", "String", None, lambda: put("String", c, vrs(i), 1, (C.c_char_p * 1)(b"1"))),
        ("Get", "Real", str(unknown), lambda: get("Real", c, vrs(unknown), 1, reals(0))),
        ("Set", "Real", str(unknown), lambda: put("Real", c, vrs(unknown), 1, reals(0))),
        ("Get", "Real", str(unknown), lambda: get("Real", c, vrs(o, unknown), 2, reals(0, 0))),
        ("Set", "Real", str(unknown), lambda: put("Real", c, vrs(i, unknown), 2, reals(0.5, 0))),
        ("Get", "Integer", str(unknown), lambda: get("Integer", c, vrs(unknown), 1, v("Integer", 0))),
        ("Set", "Boolean", str(unknown), lambda: put("Boolean", c, vrs(unknown), 1, v("Boolean", 0))),
        ("Get", "Real", "4294967295", lambda: get("Real", c, vrs(2**32 - 1), 1, reals(0))),
        ("Set", "Real", ctx.md.first("Real", "output")["name"], lambda: put("Real", c, vrs(o), 1, reals(1.0))),
    ]
    if ctx.bool_var:
        bv = ctx.bool_var
        checks += [("Get", "Real", bv["name"], lambda: get("Real", c, vrs(bv["vr"]), 1, reals(0))),
                   ("Set", "Integer", bv["name"], lambda: put("Integer", c, vrs(bv["vr"]), 1, v("Integer", 1)))]
    if ctx.int_var:
        iv = ctx.int_var
        checks += [("Get", "Boolean", iv["name"], lambda: get("Boolean", c, vrs(iv["vr"]), 1, v("Boolean", 0))),
                   ("Set", "Real", iv["name"], lambda: put("Real", c, vrs(iv["vr"]), 1, reals(1.0)))]
    checks = [(ctx.fname(io, ty), word, call) for io, ty, word, call in checks]
    if ctx.time_var:  # FMI 3.0: the independent variable
        checks.append((ctx.fname("Set", "Real"), "cannot be set",
                       lambda: put("Real", c, vrs(ctx.time_var["vr"]), 1, reals(1.0))))
    function = ctx.name("get_output_derivatives")
    checks += [(function, str(unknown), lambda: out_derivatives(c, vrs(unknown), 1, v("Integer", 1), reals(0))),
               (function, "order", lambda: out_derivatives(c, vrs(o), 1, v("Integer", 99), reals(0)))]
    checks += ctx.wrong_value_calls(c)  # the standard's own functions
    for function, word, call in checks:
        ctx.refused(c, name, function, call, also=word)
    expect(ctx.do_step(c, 0.0, 1e-3), (OK, WARNING), ctx.name("do_step"))
    ctx.free(c)


@case("values[non-finite]")
def _(ctx):
    set_real, i, p = ctx.fname("Set", "Real"), ctx.vrs(ctx.real_input), ctx.vrs(ctx.real_param)
    for kind, states in ((CS, (INST, INIT, ctx.STEP)), (ME, (INST, INIT, EVENT))):
        for state in states:
            c, name = ctx.new(state, kind=kind)
            for x in (math.nan, math.inf, -math.inf):
                ctx.refused(c, name, set_real, lambda: ctx.set("Real", c, i, 1, reals(x)), also=ctx.real_input_name)
                if state in (INST, INIT):  # fixed parameters are only settable before initialization ends
                    ctx.refused(c, name, set_real, lambda: ctx.set("Real", c, p, 1, reals(x)),
                                also=ctx.real_param_name)
                if kind == CS and ctx.has("set_input_derivatives"):
                    ctx.refused(c, name, ctx.name("set_input_derivatives"),
                                lambda: ctx.set_input_derivatives(c, i, 1, ctx.values("Integer", 1), reals(x)),
                                also=ctx.real_input_name)
                if state == INST:
                    for start, stop in ((x, None), (0.0, x)):
                        ctx.refused(c, name, ctx.name("setup"), lambda: ctx.setup(c, start, stop))
            if state == INST:  # a stop time before the start time
                ctx.refused(c, name, ctx.name("setup"), lambda: ctx.setup(c, 1.0, 0.5))
                expect(ctx.enter_init(c), OK, f"{ctx.name('enter_init')} after the refusals")
            ctx.free(c)


STEP_SIZES = {"0": 0.0, "-0": -0.0, "-1e-3": -1e-3, "nan": math.nan, "inf": math.inf, "-inf": -math.inf,
              "1e300": 1e300, "max": 1.7976931348623157e308}


def _step_case(h):
    def run(ctx):
        c, name = ctx.new(ctx.STEP)
        out = {}

        def call():
            out["r"] = ctx.step(c, 0.0, h)
            return out["r"][0]

        ctx.refused(c, name, ctx.name("do_step"), call)
        if out["r"][1] is not None:  # FMI 3.0: lastSuccessfulTime is the start of the refused step
            assert out["r"][1:] == ([False] * 3, 0.0), out["r"]
        got, flags, last = ctx.step(c, 0.0, 1e-3)
        expect(got, (OK, WARNING), f"{ctx.name('do_step')} after the refusal")
        assert flags in (None, [False] * 3) and last in (None, 1e-3), (flags, last)
        ctx.free(c)
    return run


for _label, _h in STEP_SIZES.items():
    case(f"step[h={_label}]", isolate=True)(_step_case(_h))


@case("step[communication point]")
def _(ctx):
    do_step = ctx.name("do_step")
    c, name = ctx.new(ctx.STEP)
    expect(ctx.do_step(c, 0.0, 1e-3), (OK, WARNING), do_step)
    for t in (0.0, 2e-3, 5e-4, 1.0, -1e-3, math.nan, math.inf, -math.inf):
        ctx.refused(c, name, do_step, lambda: ctx.do_step(c, t, 1e-3))
    expect(ctx.do_step(c, 1e-3, 1e-3), (OK, WARNING), f"{do_step} continuing at 1e-3")
    # past a defined stop time
    c2, name2 = ctx.new(INST)
    expect(ctx.enter_init(c2, 0.0, 1e-2), OK, f"{ctx.name('enter_init')}(stop 1e-2)")
    expect(ctx.exit_init(c2), (OK, WARNING), ctx.name("exit_init"))
    ctx.refused(c2, name2, do_step, lambda: ctx.do_step(c2, 0.0, 1.0), also="stopTime")
    expect(ctx.do_step(c2, 0.0, 1e-2), (OK, WARNING), f"{do_step} up to the stop time")
    ctx.free(c)
    ctx.free(c2)


@case("misc[unknown log category]")
def _(ctx):
    logging, do_step = ctx.name("set_debug_logging"), ctx.name("do_step")
    c, name = ctx.new(ctx.STEP)
    for on in (0, 1):
        for cats in ([b"logNoSuchCategory"], [b"logStatusError", b"nonsense"], [b""]):
            ctx.refused(c, name, logging,
                        lambda: ctx.set_debug_logging(c, on, len(cats), (C.c_char_p * len(cats))(*cats)))
    expect(ctx.set_debug_logging(c, 1, 1, (C.c_char_p * 1)(b"logAll")), OK, f"{logging}(logAll)")
    # switching off only logFmiCalls keeps the error messages
    expect(ctx.set_debug_logging(c, 0, 1, (C.c_char_p * 1)(b"logFmiCalls")), OK, f"{logging}(off, logFmiCalls)")
    ctx.refused(c, name, do_step, lambda: ctx.do_step(c, 0.0, -1.0))
    # every category off (the master's explicit choice): still refused, now without a message
    expect(ctx.set_debug_logging(c, 0, 0, None), OK, f"{logging}(off, all)")
    expect(ctx.do_step(c, 0.0, -1.0), ERROR, f"{do_step}(h = -1) with every category off")
    ctx.free(c)
    # errors are logged without debug logging (loggingOn false)
    name = f"{ctx.md.identifier}_quiet"
    c = ctx.instantiate(name, logging_on=0)
    assert c
    ctx.refused(c, name, do_step, lambda: ctx.do_step(c, 0.0, 1e-3), also="not allowed")
    ctx.refused(c, name, ctx.fname("Set", "Real"),
                lambda: ctx.set("Real", c, ctx.vrs(ctx.real_input), 1, reals(math.nan)), also=ctx.real_input_name)
    ctx.free(c)
