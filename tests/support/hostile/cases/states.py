"""Every function in every reachable state where the standard's table (fmi2.py, fmi3.py) forbids
it: refused with the words of the standard, the instance unchanged and usable after."""

import ctypes as C

from ..common import CONT, CS, ERR, EVENT, INST, ME, OK, TERMINATED, WARNING, expect
from ..fmi2 import Ctx2
from ..fmi3 import Ctx3
from ..suite import case

STANDARDS = {2: Ctx2, 3: Ctx3}



def _refused_in_state(ctx, c, name, state, kind):
    for function in ctx.forbidden(state, kind):
        ctx.refused(c, name, function, ctx.valid_call(c, function), also=ctx.refusal_words(function, kind))
    for function in ctx.UNSUPPORTED:  # what the FMUs do not have: refused in every state
        ctx.refused(c, name, function, ctx.valid_call(c, function))
    for function in ctx.ALWAYS if kind == ME else ():  # allowed everywhere, constants of the description
        n = C.c_size_t(99)
        expect(getattr(ctx.lib, function)(c, C.byref(n)), OK, function)
        want = ctx.md.ni if "Event" in function else ctx.md.nx
        assert n.value == want, f"{function} in {state}: {n.value}, the description has {want}"


def _state_case(state, kind):
    def run(ctx):
        # ERR is reached with a failing step (Ctx.fail_step: a non-finite state)
        c, name = ctx.new(state, kind=kind)
        try:
            _refused_in_state(ctx, c, name, state, kind)
            # Still usable: the next allowed transitions succeed.
            if state in (TERMINATED, ERR):
                expect(ctx.reset(c), OK, ctx.name("reset"))
            if state in (INST, TERMINATED, ERR):
                expect(ctx.enter_init(c), OK, ctx.name("enter_init"))
            if state not in (ctx.STEP, EVENT, CONT):
                expect(ctx.exit_init(c), (OK, WARNING), ctx.name("exit_init"))
            if kind == CS:
                expect(ctx.do_step(c, 0.0, 1e-3), (OK, WARNING), ctx.name("do_step"))
            else:
                if state != CONT:
                    expect(ctx.enter_continuous_time_mode(c), OK, ctx.name("enter_continuous_time_mode"))
                ctx.integrator_step(c, 1e-3)
                expect(ctx.enter_event_mode(c), OK, ctx.name("enter_event_mode"))
            expect(ctx.terminate(c), OK, ctx.name("terminate"))
        finally:
            ctx.free(c)
    return run


for _kind, _prefix in ((CS, "state"), (ME, "me_state")):
    # the states of both tables, in order (FMI 2.0's step complete beside FMI 3.0's step mode)
    for _s in dict.fromkeys(s for pair in zip(*(STANDARDS[k].REACHABLE[_kind] for k in (2, 3))) for s in pair):
        case(f"{_prefix}[{_s}]", fmi=[k for k in (2, 3) if _s in STANDARDS[k].REACHABLE[_kind]])(
            _state_case(_s, _kind))
