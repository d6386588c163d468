"""FMU-state pointers of the wrong kind, serialized bytes damaged or too long for the buffer,
frees (NULL, double), an instance given to the other standard's functions."""

import ctypes as C

from ..common import CONT, CS, ERROR, EVENT, ME, OK, WARNING, expect, trace
from ..suite import case


@case("misc[foreign FMU state pointers]", isolate=True)
def _(ctx):
    """An instance, zeroed memory or garbage passed as an FMU state: refused (best-effort tag check);
    bytes that are not a serialized state; a buffer too small."""
    c, name = ctx.new(ctx.STEP)
    other, _ = ctx.new(ctx.STEP)
    garbage = C.create_string_buffer(b"\x01" * 64)
    size = C.c_size_t()
    for ptr in (other, C.addressof(C.create_string_buffer(64)), C.addressof(garbage)):
        ctx.refused(c, name, ctx.name("set_fmu_state"), lambda: ctx.set_fmu_state(c, ptr))
        ctx.refused(c, name, ctx.name("serialized_size"), lambda: ctx.serialized_size(c, ptr, C.byref(size)))
        ctx.refused(c, name, ctx.name("serialize"), lambda: ctx.serialize(c, ptr, garbage, 64))
        slot = C.c_void_p(ptr)
        ctx.refused(c, name, ctx.name("free_fmu_state"), lambda: ctx.free_fmu_state(c, C.byref(slot)))
    # bytes that are not a serialized state
    for n in (64, 0):
        ctx.refused(c, name, ctx.name("deserialize"), lambda: ctx.deserialize(c, garbage, n, C.byref(C.c_void_p())))
    # a buffer too small for the serialized state
    st = C.c_void_p()
    expect(ctx.get_fmu_state(c, C.byref(st)), OK, ctx.name("get_fmu_state"))
    ctx.refused(c, name, ctx.name("serialize"), lambda: ctx.serialize(c, st, garbage, 8))
    expect(ctx.free_fmu_state(c, C.byref(st)), OK, ctx.name("free_fmu_state"))
    ctx.free(other)
    expect(ctx.do_step(c, 0.0, 1e-3), (OK, WARNING), ctx.name("do_step"))
    ctx.free(c)


@case("fmu_state[buffers, garbage, round trip]")
def _(ctx):
    """Serialize into buffers too small, deserialize damaged bytes: refused, the instance unchanged;
    the exact bytes round-trip (restored, the instance serializes to them)."""
    c, name = ctx.new(ctx.STEP)
    expect(ctx.do_step(c, 0.0, 1e-3), (OK, WARNING), ctx.name("do_step"))
    ctx.fingerprint(c)  # outputs refreshed first, as every fingerprint below does
    st, blob = ctx.taken(c)
    for n in (0, 1, 8, len(blob) - 1):
        small = C.create_string_buffer(max(n, 1))
        ctx.refused(c, name, ctx.name("serialize"), lambda: ctx.serialize(c, st, small, n))
    damaged = {"truncated": blob[:len(blob) // 2], "one byte short": blob[:-1], "empty": b"",
               "garbage": bytes(range(256)) * 2, "zeros": bytes(len(blob)),
               "flipped": blob[:20] + bytes([blob[20] ^ 0x10]) + blob[21:], "extended": blob + b"\0"}
    for label, bad in damaged.items():
        out = C.c_void_p()
        trace(f"{ctx.name('deserialize')}({label})")
        ctx.refused(c, name, ctx.name("deserialize"),
                    lambda: ctx.deserialize(c, C.create_string_buffer(bad, max(len(bad), 1)), len(bad), C.byref(out)))
        assert not out.value, f"{ctx.name('deserialize')}({label}) refused but wrote a state"
    expect(ctx.do_step(c, 1e-3, 1e-3), (OK, WARNING), ctx.name("do_step"))
    st2 = C.c_void_p()
    expect(ctx.deserialize(c, C.create_string_buffer(blob, len(blob)), len(blob), C.byref(st2)), OK,
           ctx.name("deserialize"))
    assert ctx.serialized(c, st2) == blob, "a deserialized state serializes to other bytes"
    expect(ctx.set_fmu_state(c, st2), OK, ctx.name("set_fmu_state"))
    assert ctx.fingerprint(c) == blob, "restored, the instance serializes to other bytes"
    got, _, last = ctx.step(c, 1e-3, 1e-3)
    expect(got, (OK, WARNING), f"{ctx.name('do_step')} after the restore")
    assert last in (None, 2e-3), last
    for s in (st, st2):
        expect(ctx.free_fmu_state(c, C.byref(s)), OK, ctx.name("free_fmu_state"))
        assert not s.value, f"{ctx.name('free_fmu_state')} did not set *FMUstate to NULL"
    ctx.free(c)


# ---- frees

@case("free[NULL]")
def _(ctx):
    ctx.free_instance(None)
    c, _ = ctx.new(ctx.STEP)
    ctx.free(c)


@case("free[double free of an instance, best-effort]", isolate=True)
def _(ctx):
    """BEST-EFFORT: reads freed memory. The runtime clears its magic tag before freeing, so a second
    free of a just-freed pointer is ignored while the allocator keeps that memory mapped (glibc
    malloc does for blocks below its mmap threshold; the block is not reused here because nothing
    is allocated in between)."""
    for kind, state in ((CS, ctx.STEP), (ME, CONT)):
        c, _ = ctx.new(state, kind=kind)
        ctx.free_instance(c)
        ctx.free_instance(c)
    c2, _ = ctx.new(ctx.STEP)  # the library and the allocator still work
    ctx.free(c2)


@case("free[double free of an FMU state, best-effort]", isolate=True)
def _(ctx):
    """BEST-EFFORT as above: a copy of a freed FMU-state pointer is refused with a message."""
    free_state, set_state = ctx.name("free_fmu_state"), ctx.name("set_fmu_state")
    c, name = ctx.new(ctx.STEP)
    st = C.c_void_p()
    expect(ctx.get_fmu_state(c, C.byref(st)), OK, ctx.name("get_fmu_state"))
    copy = C.c_void_p(st.value)
    expect(ctx.free_fmu_state(c, C.byref(st)), OK, free_state)
    assert not st.value, f"{free_state} did not set *FMUstate to NULL"
    expect(ctx.free_fmu_state(c, C.byref(st)), OK, f"{free_state}(&NULL) after the free")
    for function, call in ((free_state, lambda: ctx.free_fmu_state(c, C.byref(copy))),
                           (set_state, lambda: ctx.set_fmu_state(c, copy))):
        seen = len(ctx.log)
        expect(call(), ERROR, f"{function} of the freed pointer")
        ctx.expect_logged(name, function, seen)
    expect(ctx.do_step(c, 0.0, 1e-3), (OK, WARNING), ctx.name("do_step"))
    ctx.free(c)


# ---- the other standard

@case("other_standard[every function taking an instance]")
def _(ctx):
    """An instance of one standard given to every function of the other that takes an instance (the
    library exports both): each refuses it and says why through the instance's own logger, the
    instance is left as it was."""
    for kind, state in ((CS, ctx.STEP), (ME, EVENT)):
        c, name = ctx.new(state, kind=kind)
        ctx.refuses_the_other_standard(c, name)
        ctx.free(c)
