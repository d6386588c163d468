"""NULL pointers: a NULL instance, one NULL argument of each function, NULL arrays of length 0
(legal) or huge, NULL model-exchange arrays and outputs."""

import ctypes as C

from ..common import CONT, CS, ERROR, EVENT, ME, OK, WARNING, expect, trace
from ..suite import case


@case("null[instance]", isolate=True)
def _(ctx):
    """Every function that takes an instance, with instance NULL: Error (no logger to tell)."""
    for function, call in ctx.null_instance_calls().items():
        trace(f"{function}(NULL, ...)")
        expect(call(), ERROR, f"{function}(NULL, ...)")
    ctx.free_instance(None)  # ignored, no crash


def _null_value_arguments(ctx, c):
    """(function, what, call) of the debug logging, the getters and the setters with one NULL
    pointer argument each (n = 1)."""
    o, i = ctx.real_output, ctx.real_input
    bvr = ctx.bool_var["vr"] if ctx.bool_var else o
    ivr = ctx.int_var["vr"] if ctx.int_var else o
    logging = ctx.name("set_debug_logging")
    cases = [(logging, "categories[] NULL, n = 1", lambda: ctx.set_debug_logging(c, 1, 1, None)),
             (logging, "categories[0] NULL", lambda: ctx.set_debug_logging(c, 1, 1, (C.c_char_p * 1)()))]
    for ty, vr in (("Real", o), ("Integer", ivr), ("Boolean", bvr), ("String", o)):
        for io, f in (("Get", ctx.get), ("Set", ctx.set)):
            v = i if (io, ty) == ("Set", "Real") else vr
            room = (C.c_char_p * 1)(b"x") if ty == "String" else ctx.values(ty, 0)
            cases += [(ctx.fname(io, ty), "value references[] NULL", lambda f=f, ty=ty, room=room: f(ty, c, None, 1, room)),
                      (ctx.fname(io, ty), "values[] NULL", lambda f=f, ty=ty, v=v: f(ty, c, ctx.vrs(v), 1, None))]
    return cases


def _null_fmu_state_arguments(ctx, c):
    """((function, what, call) of the FMU-state functions with one NULL pointer argument each, the
    live FMU state they use)."""
    live = C.c_void_p()
    assert ctx.get_fmu_state(c, C.byref(live)) == OK
    blob = ctx.serialized(c, live)
    buf = C.create_string_buffer(blob, len(blob))
    size, out, n = C.c_size_t(), C.c_void_p(), ctx.name
    return [
        (n("get_fmu_state"), "FMU state* NULL", lambda: ctx.get_fmu_state(c, None)),
        (n("set_fmu_state"), "FMU state NULL", lambda: ctx.set_fmu_state(c, None)),
        (n("free_fmu_state"), "FMU state* NULL", lambda: ctx.free_fmu_state(c, None)),
        (n("serialized_size"), "FMU state NULL", lambda: ctx.serialized_size(c, None, C.byref(size))),
        (n("serialized_size"), "size* NULL", lambda: ctx.serialized_size(c, live, None)),
        (n("serialize"), "FMU state NULL", lambda: ctx.serialize(c, None, buf, len(blob))),
        (n("serialize"), "serializedState[] NULL", lambda: ctx.serialize(c, live, None, len(blob))),
        (n("deserialize"), "serializedState[] NULL", lambda: ctx.deserialize(c, None, len(blob), C.byref(out))),
        (n("deserialize"), "FMU state* NULL", lambda: ctx.deserialize(c, buf, len(blob), None)),
    ], live


def _null_arguments_case(kind, state):
    def run(ctx):
        st = ctx.STEP if state is None else state
        c, name = ctx.new(st, kind=kind)
        fmu_state_cases, live = _null_fmu_state_arguments(ctx, c)
        for function, what, call in _null_value_arguments(ctx, c) + ctx.null_argument_calls(c, kind) + fmu_state_cases:
            trace(f"{function} with {what}")
            try:
                ctx.refused(c, name, function, call)
            except AssertionError as e:
                raise AssertionError(f"{function} with {what}: {e}") from None
        expect(ctx.free_fmu_state(c, C.byref(live)), OK, ctx.name("free_fmu_state"))
        if kind == CS:
            got, flags, last = ctx.step(c, 0.0, 1e-3)
            expect(got, (OK, WARNING), f"{ctx.name('do_step')} after the refusals")
            assert flags in (None, [False] * 3) and last in (None, 1e-3), (flags, last)
        else:
            expect(ctx.enter_continuous_time_mode(c), OK, f"{ctx.name('enter_continuous_time_mode')} after the refusals")
            ctx.integrator_step(c, 1e-3)
        ctx.free(c)
    return run


case("null[arguments, co-simulation]", isolate=True)(_null_arguments_case(CS, None))
case("null[arguments, model exchange]", isolate=True)(_null_arguments_case(ME, EVENT))


@case("null[n=0 is legal]")
def _(ctx):
    """nvr = 0 (FMI 3.0: and nValues = 0) with NULL arrays, after a step where every one is allowed."""
    c, name = ctx.new(ctx.STEP)
    for function, call in ctx.zero_length_calls(c):
        trace(f"{function}(c, NULL, 0, NULL)")
        seen = len(ctx.log)
        got = call()
        errors = [r for r in ctx.messages(name, seen) if r[1] >= ERROR]
        assert got == OK, f"{function}(c, NULL, 0, NULL) returned {got}, expected OK: {errors}"
    # freeing with *FMUstate == NULL is ignored (FMI 2.0: "the call is ignored").
    st = C.c_void_p()
    expect(ctx.free_fmu_state(c, C.byref(st)), OK, f"{ctx.name('free_fmu_state')}(c, &NULL)")
    expect(ctx.do_step(c, 0.0, 1e-3), (OK, WARNING), ctx.name("do_step"))
    ctx.free(c)


@case("null[huge n]")
def _(ctx):
    """n far beyond any array with NULL arrays: refused, not read."""
    c, name = ctx.new(ctx.STEP)
    for n in (2**31, 2**62, 2**64 - 1):
        for function, call in ctx.huge_n_calls(c, n):
            try:
                ctx.refused(c, name, function, call)
            except AssertionError as e:
                raise AssertionError(f"n = {n}: {e}") from None
    ctx.free(c)


@case("null[model exchange arrays and outputs]", isolate=True)
def _(ctx):
    """NULL arrays with n > 0 (and impossibly large n), NULL Boolean outputs of the completed
    integrator step, each NULL output of the discrete-state update."""
    nx, ni = ctx.md.nx, ctx.md.ni
    c, name = ctx.new(CONT, kind=ME)
    b = ctx.boolean(0)
    for op in ("set_continuous_states", "get_derivatives", "get_continuous_states", "get_nominals",
               "get_event_indicators"):
        function, f = ctx.name(op), getattr(ctx, op)
        for n in ((ni,) if op == "get_event_indicators" else (nx,)) + (2**31, 2**64 - 1):
            if n:  # NULL with n = 0 is legal (below)
                trace(f"{function}(c, NULL, {n})")
                ctx.me_refused(c, name, function, lambda: f(c, None, n))
    function = ctx.name("completed_integrator_step")
    for label, args in [("enterEventMode NULL", (None, C.byref(b))), ("terminateSimulation NULL", (C.byref(b), None)),
                        ("both NULL", (None, None))]:
        trace(f"{function} with {label}")
        ctx.me_refused(c, name, function, lambda: ctx.completed_integrator_step(c, 1, *args))
    if ni == 0:  # a model without event indicators: NULL with n = 0 is what a master passes
        expect(ctx.get_event_indicators(c, None, 0), OK, f"{ctx.name('get_event_indicators')}(c, NULL, 0)")
    expect(ctx.enter_event_mode(c), OK, ctx.name("enter_event_mode"))
    for call in ctx.update_discrete_states_null_calls(c):
        ctx.me_refused(c, name, ctx.name("update_discrete_states"), call)
    got, flags, _ = ctx.update_discrete_states(c)
    expect(got, OK, ctx.name("update_discrete_states"))
    timed = ctx.md.identifier == "EncoderSensor"  # the encoder's samples are time events
    assert [int(f) for f in flags] == [0] * 4 + [int(timed)], flags
    ctx.free(c)
