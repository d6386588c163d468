"""The FMI 2.0 calls of each function the cases need by name (fmi2.Ctx2 hands them out): a valid
call in any state, a NULL instance, one NULL argument, NULL arrays of length 0 or huge, wrong
values of the fmi2-only functions."""

import ctypes as C

from .common import reals
from .fmi2 import INSTANCE_FUNCTIONS, EventInfo, c_bool, c_state, ints, vrs


def valid_call(ctx, c, function):
    """A valid call of every instance function (valid pointers, sensible values), to test states."""
    L = ctx.lib
    o, i = ctx.real_output, ctx.real_input
    out_d, out_i, out_s = reals(0.0), ints(0), (C.c_char_p * 1)()
    nx, ni = ctx.md.nx, ctx.md.ni
    st = c_state()

    def int_args():
        return (vrs(ctx.int_var["vr"]), 1) if ctx.int_var else (vrs(0), 0)

    def bool_args():
        return (vrs(ctx.bool_var["vr"]), 1) if ctx.bool_var else (vrs(0), 0)

    calls = {
        "fmi2SetDebugLogging": lambda: L.fmi2SetDebugLogging(c, 1, 1, (C.c_char_p * 1)(b"logStatusError")),
        "fmi2SetupExperiment": lambda: L.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
        "fmi2EnterInitializationMode": lambda: L.fmi2EnterInitializationMode(c),
        "fmi2ExitInitializationMode": lambda: L.fmi2ExitInitializationMode(c),
        "fmi2Terminate": lambda: L.fmi2Terminate(c),
        "fmi2Reset": lambda: L.fmi2Reset(c),
        "fmi2GetReal": lambda: L.fmi2GetReal(c, vrs(o), 1, out_d),
        "fmi2GetInteger": lambda: L.fmi2GetInteger(c, *int_args(), out_i),
        "fmi2GetBoolean": lambda: L.fmi2GetBoolean(c, *bool_args(), out_i),
        "fmi2GetString": lambda: L.fmi2GetString(c, vrs(0), 0, out_s),
        "fmi2SetReal": lambda: L.fmi2SetReal(c, vrs(i), 1, reals(0.0)),
        "fmi2SetInteger": lambda: L.fmi2SetInteger(c, *int_args(), ints(3)),
        "fmi2SetBoolean": lambda: L.fmi2SetBoolean(c, *bool_args(), ints(1)),
        "fmi2SetString": lambda: L.fmi2SetString(c, vrs(0), 0, (C.c_char_p * 1)(b"x")),
        "fmi2GetFMUstate": lambda: L.fmi2GetFMUstate(c, C.byref(st)),
        "fmi2GetDirectionalDerivative": lambda: L.fmi2GetDirectionalDerivative(
            c, vrs(o), 1, vrs(i), 1, reals(1.0), out_d),
        "fmi2SetRealInputDerivatives": lambda: L.fmi2SetRealInputDerivatives(c, vrs(i), 1, ints(1), reals(0.0)),
        "fmi2GetRealOutputDerivatives": lambda: L.fmi2GetRealOutputDerivatives(c, vrs(o), 1, ints(1), out_d),
        "fmi2DoStep": lambda: L.fmi2DoStep(c, 0.0, 1e-3, 1),
        "fmi2CancelStep": lambda: L.fmi2CancelStep(c),
        "fmi2GetStatus": lambda: L.fmi2GetStatus(c, 0, out_i),
        "fmi2GetRealStatus": lambda: L.fmi2GetRealStatus(c, 2, out_d),
        "fmi2GetIntegerStatus": lambda: L.fmi2GetIntegerStatus(c, 0, out_i),
        "fmi2GetBooleanStatus": lambda: L.fmi2GetBooleanStatus(c, 3, out_i),
        "fmi2GetStringStatus": lambda: L.fmi2GetStringStatus(c, 0, out_s),
        "fmi2EnterEventMode": lambda: L.fmi2EnterEventMode(c),
        "fmi2NewDiscreteStates": lambda: L.fmi2NewDiscreteStates(c, C.byref(EventInfo())),
        "fmi2EnterContinuousTimeMode": lambda: L.fmi2EnterContinuousTimeMode(c),
        "fmi2CompletedIntegratorStep": lambda: L.fmi2CompletedIntegratorStep(
            c, 1, C.byref(c_bool()), C.byref(c_bool())),
        "fmi2SetTime": lambda: L.fmi2SetTime(c, 1e-3),
        "fmi2SetContinuousStates": lambda: L.fmi2SetContinuousStates(c, reals(*[0.1] * nx), nx),
        "fmi2GetDerivatives": lambda: L.fmi2GetDerivatives(c, reals(*[0.0] * nx), nx),
        "fmi2GetEventIndicators": lambda: L.fmi2GetEventIndicators(c, reals(*[0.0] * max(1, ni)), ni),
        "fmi2GetContinuousStates": lambda: L.fmi2GetContinuousStates(c, reals(*[0.0] * nx), nx),
        "fmi2GetNominalsOfContinuousStates": lambda: L.fmi2GetNominalsOfContinuousStates(
            c, reals(*[0.0] * nx), nx),
    }
    # The FMU-state functions are allowed in every reachable state; they get a live state.
    return calls[function]


def null_instance_calls(ctx):
    """{function: its call with instance NULL} of every function that takes an instance."""
    L = ctx.lib
    n, d, i = None, reals(0.0), ints(0)
    nx = ctx.md.nx
    x = reals(*[0.0] * max(nx, ctx.md.ni, 1))
    v = vrs(ctx.real_output)
    st = c_state()
    size = C.c_size_t()
    calls = {
        "fmi2SetDebugLogging": lambda: L.fmi2SetDebugLogging(n, 1, 0, None),
        "fmi2SetupExperiment": lambda: L.fmi2SetupExperiment(n, 0, 0.0, 0.0, 0, 0.0),
        "fmi2GetReal": lambda: L.fmi2GetReal(n, v, 1, d),
        "fmi2GetInteger": lambda: L.fmi2GetInteger(n, v, 1, i),
        "fmi2GetBoolean": lambda: L.fmi2GetBoolean(n, v, 1, i),
        "fmi2GetString": lambda: L.fmi2GetString(n, v, 1, (C.c_char_p * 1)()),
        "fmi2SetReal": lambda: L.fmi2SetReal(n, v, 1, d),
        "fmi2SetInteger": lambda: L.fmi2SetInteger(n, v, 1, i),
        "fmi2SetBoolean": lambda: L.fmi2SetBoolean(n, v, 1, i),
        "fmi2SetString": lambda: L.fmi2SetString(n, v, 1, (C.c_char_p * 1)(b"x")),
        "fmi2GetFMUstate": lambda: L.fmi2GetFMUstate(n, C.byref(st)),
        "fmi2SetFMUstate": lambda: L.fmi2SetFMUstate(n, None),
        "fmi2FreeFMUstate": lambda: L.fmi2FreeFMUstate(n, C.byref(st)),
        "fmi2SerializedFMUstateSize": lambda: L.fmi2SerializedFMUstateSize(n, None, C.byref(size)),
        "fmi2SerializeFMUstate": lambda: L.fmi2SerializeFMUstate(n, None, C.create_string_buffer(8), 8),
        "fmi2DeSerializeFMUstate": lambda: L.fmi2DeSerializeFMUstate(n, C.create_string_buffer(8), 8, C.byref(st)),
        "fmi2GetDirectionalDerivative": lambda: L.fmi2GetDirectionalDerivative(n, v, 1, v, 1, d, d),
        "fmi2SetRealInputDerivatives": lambda: L.fmi2SetRealInputDerivatives(n, v, 1, ints(1), d),
        "fmi2GetRealOutputDerivatives": lambda: L.fmi2GetRealOutputDerivatives(n, v, 1, ints(1), d),
        "fmi2DoStep": lambda: L.fmi2DoStep(n, 0.0, 1e-3, 1),
        "fmi2GetStatus": lambda: L.fmi2GetStatus(n, 0, i),
        "fmi2GetRealStatus": lambda: L.fmi2GetRealStatus(n, 2, d),
        "fmi2GetIntegerStatus": lambda: L.fmi2GetIntegerStatus(n, 0, i),
        "fmi2GetBooleanStatus": lambda: L.fmi2GetBooleanStatus(n, 3, i),
        "fmi2GetStringStatus": lambda: L.fmi2GetStringStatus(n, 0, (C.c_char_p * 1)()),
        "fmi2NewDiscreteStates": lambda: L.fmi2NewDiscreteStates(n, C.byref(EventInfo())),
        "fmi2CompletedIntegratorStep": lambda: L.fmi2CompletedIntegratorStep(n, 1, C.byref(c_bool()),
                                                                             C.byref(c_bool())),
        "fmi2SetTime": lambda: L.fmi2SetTime(n, 0.0),
        "fmi2GetEventIndicators": lambda: L.fmi2GetEventIndicators(n, x, ctx.md.ni),
        **{f: (lambda f=getattr(L, f): f(n)) for f in (
            "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset",
            "fmi2CancelStep", "fmi2EnterEventMode", "fmi2EnterContinuousTimeMode")},
        **{f: (lambda f=getattr(L, f): f(n, x, nx)) for f in (
            "fmi2SetContinuousStates", "fmi2GetDerivatives", "fmi2GetContinuousStates",
            "fmi2GetNominalsOfContinuousStates")},
    }
    assert sorted(calls) == INSTANCE_FUNCTIONS
    return dict(sorted(calls.items()))


def null_argument_calls(ctx, c, kind):
    """(function, what, call) with one NULL pointer argument each (n > 0 where there is an n) of the
    functions cases/null.py does not call through the neutral ones: derivatives, status."""
    L = ctx.lib
    o, i = ctx.real_output, ctx.real_input
    d = reals(0.0)
    return [
        ("fmi2GetDirectionalDerivative", "all arrays NULL",
         lambda: L.fmi2GetDirectionalDerivative(c, None, 1, None, 1, None, None)),
        ("fmi2SetRealInputDerivatives", "vr[] NULL", lambda: L.fmi2SetRealInputDerivatives(c, None, 1, ints(1), d)),
        ("fmi2SetRealInputDerivatives", "order[] NULL", lambda: L.fmi2SetRealInputDerivatives(c, vrs(i), 1, None, d)),
        ("fmi2SetRealInputDerivatives", "value[] NULL",
         lambda: L.fmi2SetRealInputDerivatives(c, vrs(i), 1, ints(1), None)),
        ("fmi2GetRealOutputDerivatives", "vr[] NULL", lambda: L.fmi2GetRealOutputDerivatives(c, None, 1, ints(1), d)),
        ("fmi2GetRealOutputDerivatives", "order[] NULL", lambda: L.fmi2GetRealOutputDerivatives(c, vrs(o), 1, None, d)),
        ("fmi2GetRealOutputDerivatives", "value[] NULL",
         lambda: L.fmi2GetRealOutputDerivatives(c, vrs(o), 1, ints(1), None)),
        ("fmi2GetStatus", "value* NULL", lambda: L.fmi2GetStatus(c, 0, None)),
        ("fmi2GetRealStatus", "value* NULL", lambda: L.fmi2GetRealStatus(c, 2, None)),
        ("fmi2GetIntegerStatus", "value* NULL", lambda: L.fmi2GetIntegerStatus(c, 0, None)),
        ("fmi2GetBooleanStatus", "value* NULL", lambda: L.fmi2GetBooleanStatus(c, 3, None)),
        ("fmi2GetStringStatus", "value* NULL", lambda: L.fmi2GetStringStatus(c, 0, None)),
    ]


def zero_length_calls(ctx, c):
    """(function, call) with n = 0 and NULL arrays, each allowed in step complete."""
    L = ctx.lib
    return [("fmi2SetDebugLogging", lambda: L.fmi2SetDebugLogging(c, 1, 0, None)),
            *[(f"fmi2{io}{t}", lambda f=getattr(L, f"fmi2{io}{t}"): f(c, None, 0, None))
              for io in ("Get", "Set") for t in ("Real", "Integer", "Boolean", "String")],
            ("fmi2SetRealInputDerivatives", lambda: L.fmi2SetRealInputDerivatives(c, None, 0, None, None)),
            ("fmi2GetRealOutputDerivatives", lambda: L.fmi2GetRealOutputDerivatives(c, None, 0, None, None))]


def huge_n_calls(ctx, c, n):
    """(function, call) with n far beyond any array, NULL arrays."""
    L, d = ctx.lib, reals(0.0)
    return [
        ("fmi2GetReal", lambda: L.fmi2GetReal(c, None, n, None)),
        ("fmi2SetReal", lambda: L.fmi2SetReal(c, None, n, None)),
        ("fmi2GetReal", lambda: L.fmi2GetReal(c, vrs(ctx.real_output), n, None)),
        ("fmi2SetInteger", lambda: L.fmi2SetInteger(c, None, n, None)),
        ("fmi2GetBoolean", lambda: L.fmi2GetBoolean(c, None, n, None)),
        ("fmi2SetString", lambda: L.fmi2SetString(c, None, n, None)),
        ("fmi2SetDebugLogging", lambda: L.fmi2SetDebugLogging(c, 1, n, None)),
        ("fmi2SetRealInputDerivatives", lambda: L.fmi2SetRealInputDerivatives(c, None, n, None, d)),
        ("fmi2GetRealOutputDerivatives", lambda: L.fmi2GetRealOutputDerivatives(c, None, n, None, d)),
        ("fmi2SerializeFMUstate", lambda: L.fmi2SerializeFMUstate(c, None, None, n)),
    ]


def wrong_value_calls(ctx, c):
    """(function, word, call) of the FMI 2.0 functions the neutral ones do not cover: input
    derivatives of unknown variables or orders, unknown status kinds."""
    L, i = ctx.lib, ctx.real_input
    unknown = ctx.md.unknown_vr()
    return [
        ("fmi2SetRealInputDerivatives", str(unknown),
         lambda: L.fmi2SetRealInputDerivatives(c, vrs(unknown), 1, ints(1), reals(0))),
        ("fmi2SetRealInputDerivatives", "order", lambda: L.fmi2SetRealInputDerivatives(c, vrs(i), 1, ints(0), reals(0))),
        ("fmi2SetRealInputDerivatives", "order", lambda: L.fmi2SetRealInputDerivatives(c, vrs(i), 1, ints(-1), reals(0))),
        ("fmi2GetStatus", "fmi2StatusKind", lambda: L.fmi2GetStatus(c, 99, ints(0))),
        ("fmi2GetRealStatus", "fmi2StatusKind", lambda: L.fmi2GetRealStatus(c, -1, reals(0))),
    ]
