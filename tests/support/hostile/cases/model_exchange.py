"""Model exchange: nx, ni other than the model's, non-finite states and times, the time set before
the last accepted time, FMU states round-tripped and offered to the other interface."""

import ctypes as C
import math
from contextlib import contextmanager

from ..common import CONT, EVENT, INST, ME, OK, WARNING, expect, reals
from ..suite import case


@contextmanager
def _continuous_time(ctx):
    """A fresh model-exchange instance in continuous-time mode, (c, name); after the block, a completed
    integrator step to 1e-3 (it is still usable), and it is freed."""
    c, name = ctx.new(CONT, kind=ME)
    yield c, name
    ctx.integrator_step(c, 1e-3)
    ctx.free(c)


@case("me_values[nx, ni other than the model's]")
def _(ctx):
    nx, ni = ctx.md.nx, ctx.md.ni
    with _continuous_time(ctx) as (c, name):
        room = reals(*[0.25] * (4 * nx + 8))  # any length below fits: only the count is wrong
        for n in sorted({0, nx - 1, nx + 1, 2 * nx} - {nx, -1}):
            for op in ("set_continuous_states", "get_derivatives", "get_continuous_states", "get_nominals"):
                f = getattr(ctx, op)
                ctx.me_refused(c, name, ctx.name(op), lambda: f(c, room, n), also="nx")
        for n in sorted({0, ni - 1, ni + 1, ni + 5} - {ni, -1}):
            ctx.me_refused(c, name, ctx.name("get_event_indicators"), lambda: ctx.get_event_indicators(c, room, n),
                           also="ni")


@case("me_values[non-finite states]")
def _(ctx):
    nx = ctx.md.nx
    with _continuous_time(ctx) as (c, name):
        x = reals(*[0.0] * nx)
        expect(ctx.get_continuous_states(c, x, nx), OK, ctx.name("get_continuous_states"))
        for i in range(nx):
            for bad in (math.nan, math.inf, -math.inf):
                y = reals(*x)
                y[i] = bad
                ctx.me_refused(c, name, ctx.name("set_continuous_states"),
                               lambda: ctx.set_continuous_states(c, y, nx), also="not finite")


@case("me_time[non-finite, backwards]")
def _(ctx):
    """Setting the time: finite, and not before the last accepted time (the end of initialization,
    an event, a completed integrator step); a solver may go back within its step."""
    set_time = ctx.name("set_time")
    c, name = ctx.new(EVENT, kind=ME)
    for t in (math.nan, math.inf, -math.inf):
        ctx.me_refused(c, name, set_time, lambda: ctx.set_time(c, t), also="not finite")
    ctx.me_refused(c, name, set_time, lambda: ctx.set_time(c, -1e-3), also="before")
    expect(ctx.enter_continuous_time_mode(c), OK, ctx.name("enter_continuous_time_mode"))
    for t in (1e-2, 5e-3, 0.0):  # a rejected step and its retries, back to the accepted time
        expect(ctx.set_time(c, t), OK, f"{set_time}({t})")
    for t in (-1e-6, -1.0, math.nan):
        ctx.me_refused(c, name, set_time, lambda: ctx.set_time(c, t))
    ctx.integrator_step(c, 5e-3)  # accepted: 5e-3
    ctx.me_refused(c, name, set_time, lambda: ctx.set_time(c, 4e-3), also="before")
    if ctx.time_var:  # FMI 3.0: the independent variable reads the last set time
        t = reals(0.0)
        expect(ctx.get("Real", c, ctx.vrs(ctx.time_var["vr"]), 1, t), OK, f"{ctx.fname('Get', 'Real')}(time)")
        assert t[0] == 5e-3, f"the time variable reads {t[0]}, the last set time is 5e-3"
    expect(ctx.set_time(c, 6e-3), OK, f"{set_time}(6e-3)")
    expect(ctx.set_time(c, 5e-3), OK, f"{set_time}(5e-3), back to the accepted time")
    expect(ctx.set_time(c, 6e-3), OK, f"{set_time}(6e-3)")
    expect(ctx.enter_event_mode(c), OK, ctx.name("enter_event_mode"))  # accepted: 6e-3
    ctx.me_refused(c, name, set_time, lambda: ctx.set_time(c, 5.5e-3), also="before")
    got, flags, next_time = ctx.update_discrete_states(c)
    expect(got, OK, ctx.name("update_discrete_states"))
    # The plant and the controller have no time events; the encoder's next sample is one.
    timed = int(ctx.md.identifier == "EncoderSensor")
    assert [int(f) for f in flags] == [0] * 4 + [timed], f"{ctx.name('update_discrete_states')}: {flags}; time events expected: {timed}"
    if timed:
        assert next_time == 7e-3, next_time  # the sample after 6e-3 (period 1e-3)
    expect(ctx.enter_continuous_time_mode(c), OK, ctx.name("enter_continuous_time_mode"))
    ctx.me_refused(c, name, set_time, lambda: ctx.set_time(c, 5.9e-3), also="before")
    ctx.integrator_step(c, 7e-3, t0=6e-3)
    ctx.free(c)
    # the floor after initialization is the start time
    c, name = ctx.new(INST, kind=ME)
    expect(ctx.enter_init(c, start=1.0), OK, f"{ctx.name('enter_init')} (start 1)")
    expect(ctx.exit_init(c), (OK, WARNING), ctx.name("exit_init"))
    ctx.me_refused(c, name, set_time, lambda: ctx.set_time(c, 0.5), also="before")
    expect(ctx.set_time(c, 1.0), OK, f"{set_time}(1.0)")
    ctx.free(c)


@case("me_fmu_state[round trip]")
def _(ctx):
    """An FMU state taken in continuous-time mode: restored (live and through its bytes), the
    instance has the same x, dx, z, mode and accepted time; the bytes re-serialize identically."""
    nx = ctx.md.nx
    set_state = ctx.name("set_fmu_state")
    c, name = ctx.new(CONT, kind=ME)
    ctx.integrator_step(c, 1e-3)
    want = ctx.me_vectors(c)
    ctx.fingerprint(c)  # outputs refreshed first, as every fingerprint below does
    st, blob = ctx.taken(c)
    ctx.integrator_step(c, 2e-3, t0=1e-3)
    expect(ctx.set_continuous_states(c, reals(*[0.3] * nx), nx), OK, ctx.name("set_continuous_states"))
    expect(ctx.enter_event_mode(c), OK, ctx.name("enter_event_mode"))
    expect(ctx.set_fmu_state(c, st), OK, set_state)
    assert ctx.me_vectors(c) == want, f"{set_state}: x, dx or z differ from the snapshot's"
    assert ctx.fingerprint(c) == blob, f"{set_state}: the instance serializes differently from the snapshot"
    # continuous-time mode and the accepted time 1e-3 came back
    ctx.me_refused(c, name, ctx.name("set_time"), lambda: ctx.set_time(c, 0.5e-3), also="before")
    ctx.me_refused(c, name, ctx.name("update_discrete_states"), lambda: ctx.update_discrete_states(c)[0],
                   also="not allowed")
    ctx.integrator_step(c, 3e-3, t0=1e-3)
    st2 = C.c_void_p()
    expect(ctx.deserialize(c, C.create_string_buffer(blob, len(blob)), len(blob), C.byref(st2)), OK,
           ctx.name("deserialize"))
    assert ctx.serialized(c, st2) == blob, "a deserialized state serializes to other bytes"
    expect(ctx.set_fmu_state(c, st2), OK, f"{set_state} of the deserialized state")
    assert ctx.me_vectors(c) == want, "the deserialized state restores other x, dx or z"
    # an event-mode state comes back in event mode
    expect(ctx.enter_event_mode(c), OK, ctx.name("enter_event_mode"))
    ev, _ = ctx.taken(c)
    expect(ctx.enter_continuous_time_mode(c), OK, ctx.name("enter_continuous_time_mode"))
    expect(ctx.set_fmu_state(c, ev), OK, f"{set_state} (event mode)")
    expect(ctx.update_discrete_states(c)[0], OK, f"{ctx.name('update_discrete_states')} after the restore")
    for s_ in (st, st2, ev):
        expect(ctx.free_fmu_state(c, C.byref(s_)), OK, ctx.name("free_fmu_state"))
    ctx.free(c)


@case("me_fmu_state[other interface]")
def _(ctx):
    """A state taken in event or continuous-time mode is refused by a co-simulation instance, one
    taken after a step by a model-exchange instance: live and serialized."""
    set_state, deser = ctx.name("set_fmu_state"), ctx.name("deserialize")
    me, me_name = ctx.new(EVENT, kind=ME)
    cs, cs_name = ctx.new(ctx.STEP)
    expect(ctx.do_step(cs, 0.0, 1e-3), (OK, WARNING), ctx.name("do_step"))
    me_event, me_event_blob = ctx.taken(me)
    expect(ctx.enter_continuous_time_mode(me), OK, ctx.name("enter_continuous_time_mode"))
    ctx.integrator_step(me, 1e-3)
    me_cont, me_cont_blob = ctx.taken(me)
    cs_st, cs_blob = ctx.taken(cs)
    for st, blob in ((me_event, me_event_blob), (me_cont, me_cont_blob)):
        ctx.refused(cs, cs_name, set_state, lambda: ctx.set_fmu_state(cs, st), also="model exchange")
        ctx.refused(cs, cs_name, deser, lambda: ctx.deserialized(cs, blob), also="model exchange")
    ctx.me_refused(me, me_name, set_state, lambda: ctx.set_fmu_state(me, cs_st), also="co-simulation")
    ctx.me_refused(me, me_name, deser, lambda: ctx.deserialized(me, cs_blob), also="co-simulation")
    # each still takes its own
    expect(ctx.set_fmu_state(cs, cs_st), OK, f"{set_state} (own)")
    expect(ctx.set_fmu_state(me, me_event), OK, f"{set_state} (own)")
    for c, s_ in ((me, me_event), (me, me_cont), (cs, cs_st)):
        expect(ctx.free_fmu_state(c, C.byref(s_)), OK, ctx.name("free_fmu_state"))
    expect(ctx.do_step(cs, 1e-3, 1e-3), (OK, WARNING), ctx.name("do_step"))
    ctx.free(me)
    ctx.free(cs)


@case("instantiate[model exchange]")
def _(ctx):
    """A model-exchange instance: the co-simulation step is refused by it."""
    c, name = ctx.new(EVENT, kind=ME)
    ctx.refused(c, name, ctx.name("do_step"), lambda: ctx.do_step(c, 0.0, 1e-3), also="model exchange")
    ctx.free(c)
