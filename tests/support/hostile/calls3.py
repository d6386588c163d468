"""The FMI 3.0 calls of each function the cases need by name (fmi3.Ctx3 hands them out): a valid
call in any state (plausible arguments for the functions the FMUs do not have), a NULL instance,
one NULL argument, NULL arrays of length 0 or huge, wrong values of the fmi3-only functions."""

import ctypes as C

from .common import CS, ME, plausible_call, reals
from .fmi3 import ALLOWED_CS, ALWAYS, NO_INSTANCE, SIGNATURES, b3, c_b3, c_state, vrs3

FMU_STATE = ("fmi3SetFMUState", "fmi3FreeFMUState", "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState",
             "fmi3DeserializeFMUState")


def i32(*x):
    return (C.c_int32 * len(x))(*x)


def valid_call(ctx, c, function):
    if function not in ALLOWED_CS:  # what these FMUs do not have: plausible (non-NULL) arguments
        return plausible_call(getattr(ctx.lib, function), c)
    L = ctx.lib
    o, i = ctx.real_output, ctx.real_input
    nx, ni = ctx.md.nx, ctx.md.ni
    st = c_state()
    ivr = ctx.int_var["vr"] if ctx.int_var else None
    bvr = ctx.bool_var["vr"] if ctx.bool_var else None

    def arr(vr):  # (vr[], nvr) of a variable the model may not have
        return (vrs3(vr), 1) if vr is not None else (vrs3(0), 0)

    calls = {
        "fmi3SetDebugLogging": lambda: L.fmi3SetDebugLogging(c, 1, 1, (C.c_char_p * 1)(b"logStatusError")),
        "fmi3EnterInitializationMode": lambda: ctx.enter_init(c),
        "fmi3ExitInitializationMode": lambda: L.fmi3ExitInitializationMode(c),
        "fmi3Terminate": lambda: L.fmi3Terminate(c),
        "fmi3Reset": lambda: L.fmi3Reset(c),
        "fmi3GetFloat64": lambda: L.fmi3GetFloat64(c, vrs3(o), 1, reals(0.0), 1),
        "fmi3GetInt32": lambda: L.fmi3GetInt32(c, *arr(ivr), i32(0), arr(ivr)[1]),
        "fmi3GetBoolean": lambda: L.fmi3GetBoolean(c, *arr(bvr), b3(False), arr(bvr)[1]),
        "fmi3GetString": lambda: L.fmi3GetString(c, vrs3(0), 0, (C.c_char_p * 1)(), 0),
        "fmi3SetFloat64": lambda: L.fmi3SetFloat64(c, vrs3(i), 1, reals(0.0), 1),
        "fmi3SetInt32": lambda: L.fmi3SetInt32(c, *arr(ivr), i32(3), arr(ivr)[1]),
        "fmi3SetBoolean": lambda: L.fmi3SetBoolean(c, *arr(bvr), b3(True), arr(bvr)[1]),
        "fmi3SetString": lambda: L.fmi3SetString(c, vrs3(0), 0, (C.c_char_p * 1)(b"x"), 0),
        "fmi3GetFMUState": lambda: L.fmi3GetFMUState(c, C.byref(st)),
        "fmi3ExitConfigurationMode": lambda: L.fmi3ExitConfigurationMode(c),
        "fmi3EnterEventMode": lambda: L.fmi3EnterEventMode(c),
        "fmi3UpdateDiscreteStates": lambda: L.fmi3UpdateDiscreteStates(
            c, *[C.byref(c_b3()) for _ in range(5)], C.byref(C.c_double())),
        "fmi3DoStep": lambda: ctx.do_step(c, 0.0, 1e-3),
        "fmi3GetOutputDerivatives": lambda: L.fmi3GetOutputDerivatives(c, vrs3(o), 1, i32(1), reals(0.0), 1),
        "fmi3EnterContinuousTimeMode": lambda: L.fmi3EnterContinuousTimeMode(c),
        "fmi3CompletedIntegratorStep": lambda: L.fmi3CompletedIntegratorStep(c, 1, C.byref(c_b3()), C.byref(c_b3())),
        "fmi3SetTime": lambda: L.fmi3SetTime(c, 1e-3),
        "fmi3SetContinuousStates": lambda: L.fmi3SetContinuousStates(c, reals(*[0.1] * nx), nx),
        "fmi3GetContinuousStateDerivatives": lambda: L.fmi3GetContinuousStateDerivatives(c, reals(*[0.0] * nx), nx),
        "fmi3GetEventIndicators": lambda: L.fmi3GetEventIndicators(c, reals(*[0.0] * max(1, ni)), ni),
        "fmi3GetContinuousStates": lambda: L.fmi3GetContinuousStates(c, reals(*[0.0] * nx), nx),
        "fmi3GetNominalsOfContinuousStates": lambda: L.fmi3GetNominalsOfContinuousStates(c, reals(*[0.0] * nx), nx),
        **{f: (lambda f=getattr(L, f): f(c, C.byref(C.c_size_t()))) for f in ALWAYS},
    }
    return calls[function]


def null_instance_calls(ctx):
    """{function: its call with instance NULL} of every function that takes an instance."""
    calls = {f: valid_call(ctx, None, f) for f in sorted(set(SIGNATURES) - set(NO_INSTANCE) - {"fmi3FreeInstance"})
             if f not in FMU_STATE}
    L, st, buf = ctx.lib, c_state(), C.create_string_buffer(64)
    calls.update({
        "fmi3SetFMUState": lambda: L.fmi3SetFMUState(None, None),
        "fmi3FreeFMUState": lambda: L.fmi3FreeFMUState(None, C.byref(st)),
        "fmi3SerializedFMUStateSize": lambda: L.fmi3SerializedFMUStateSize(None, None, C.byref(C.c_size_t())),
        "fmi3SerializeFMUState": lambda: L.fmi3SerializeFMUState(None, None, buf, 64),
        "fmi3DeserializeFMUState": lambda: L.fmi3DeserializeFMUState(None, buf, 64, C.byref(st))})
    return calls


def null_argument_calls(ctx, c, kind):
    """(function, what, call) with one NULL pointer argument each (n > 0 where there is an n) of the
    functions cases/null.py does not call through the neutral ones: the constants' and output
    derivatives' outputs, fmi3DoStep's four outputs."""
    L = ctx.lib
    o = ctx.real_output
    d = reals(0.0)
    cases = []
    if kind == ME:
        cases += [(f, "the output NULL", lambda f=getattr(L, f): f(c, None)) for f in ALWAYS]
    if kind == CS:
        cases += [
            ("fmi3GetOutputDerivatives", "valueReferences[] NULL",
             lambda: L.fmi3GetOutputDerivatives(c, None, 1, i32(1), d, 1)),
            ("fmi3GetOutputDerivatives", "orders[] NULL", lambda: L.fmi3GetOutputDerivatives(c, vrs3(o), 1, None, d, 1)),
            ("fmi3GetOutputDerivatives", "values[] NULL",
             lambda: L.fmi3GetOutputDerivatives(c, vrs3(o), 1, i32(1), None, 1)),
        ]
        for k, label in enumerate(("eventHandlingNeeded", "terminateSimulation", "earlyReturn", "lastSuccessfulTime")):
            def call(k=k):
                outs = [C.byref(c_b3()) for _ in range(3)] + [C.byref(C.c_double())]
                outs[k] = None
                return ctx.step(c, 0.0, 1e-3, outs=outs)[0]
            cases.append(("fmi3DoStep", f"{label} NULL", call))
    return cases


def zero_length_calls(ctx, c):
    """(function, call) with nValueReferences = nValues = 0 and NULL arrays, each allowed in step mode."""
    L = ctx.lib
    return [("fmi3SetDebugLogging", lambda: L.fmi3SetDebugLogging(c, 1, 0, None)),
            *[(f"fmi3{io}{t}", lambda f=getattr(L, f"fmi3{io}{t}"): f(c, None, 0, None, 0))
              for io in ("Get", "Set") for t in ("Float64", "Int32", "Boolean", "String")],
            ("fmi3GetOutputDerivatives", lambda: L.fmi3GetOutputDerivatives(c, None, 0, None, None, 0))]


def huge_n_calls(ctx, c, n):
    """(function, call) with n far beyond any array, NULL arrays."""
    L = ctx.lib
    return [
        ("fmi3GetFloat64", lambda: L.fmi3GetFloat64(c, None, n, None, n)),
        ("fmi3SetFloat64", lambda: L.fmi3SetFloat64(c, None, n, None, n)),
        ("fmi3GetFloat64", lambda: L.fmi3GetFloat64(c, vrs3(ctx.real_output), n, None, n)),
        ("fmi3SetInt32", lambda: L.fmi3SetInt32(c, None, n, None, n)),
        ("fmi3GetBoolean", lambda: L.fmi3GetBoolean(c, None, n, None, n)),
        ("fmi3SetString", lambda: L.fmi3SetString(c, None, n, None, n)),
        ("fmi3SetDebugLogging", lambda: L.fmi3SetDebugLogging(c, 1, n, None)),
        ("fmi3GetOutputDerivatives", lambda: L.fmi3GetOutputDerivatives(c, None, n, None, None, n)),
        ("fmi3SerializeFMUState", lambda: L.fmi3SerializeFMUState(c, None, None, n)),
    ]


def wrong_value_calls(ctx, c):
    """(function, word, call) the neutral ones do not cover: the time variable set, order 0."""
    L, o = ctx.lib, ctx.real_output
    return [
        ("fmi3SetFloat64", "cannot be set", lambda: L.fmi3SetFloat64(c, vrs3(1000), 1, reals(1.0), 1)),  # time
        ("fmi3GetOutputDerivatives", "order", lambda: L.fmi3GetOutputDerivatives(c, vrs3(o), 1, i32(0), reals(0), 1)),
    ]
