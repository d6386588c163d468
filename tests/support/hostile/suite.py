"""The hostile suite's register: every case once, with the standards it runs for.

A case is a function of a Ctx (fmi2.Ctx2 or fmi3.Ctx3: the neutral calls of its standard). It
raises AssertionError (the FMU broke its contract) or returns None. Isolated cases run alone in
their child process (tests/fmus/test_hostile.py)."""

import importlib

CASES = {}  # name -> (function, isolate, standards)


def case(name, isolate=False, fmi=(2, 3)):
    def register(f):
        assert name not in CASES, name
        CASES[name] = (f, isolate, tuple(fmi))
        return f
    return register


def cases(fmi):
    """{name: (function, isolate)} of the cases that run for FMI `fmi`.0 (2 or 3)."""
    for module in ("states", "null", "model_exchange", "values", "fmu_states", "fmi2_only", "fmi3_only"):
        # they register their cases
        importlib.import_module(f".cases.{module}", __package__)
    return {name: (f, isolate) for name, (f, isolate, standards) in CASES.items() if fmi in standards}


def ctx_class(fmi):
    if fmi == 2:
        from .fmi2 import Ctx2
        return Ctx2
    from .fmi3 import Ctx3
    return Ctx3
