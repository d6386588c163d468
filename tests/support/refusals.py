"""Checks shared by the bad-call tests: a refused call returns fmi2Error and logs an Error naming
the function and the variable."""

import re

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error


def mentions(message, word):
    """word occurs in message as a whole identifier or number (tau does not match tau_d)."""
    return re.search(rf"(?<!\w){re.escape(word)}(?!\w)", message) is not None


def expect_refused(instance, call, function, variable=None):
    """call() fails with fmi2Error and instance logs an Error message naming function (and variable).

    instance is anything with a log() method returning its LogRecords (Plant, Controller).
    Returns the new Error messages that name them.
    """
    seen = len(instance.log())
    with pytest.raises(FMICallException) as failure:
        call()
    assert failure.value.function == function, f"raised by {failure.value.function}, not {function}"
    assert failure.value.status == fmi2Error, f"{function} returned status {failure.value.status}, not fmi2Error"
    new = instance.log()[seen:]
    named = [r for r in new if r.status == fmi2Error and mentions(r.message, function)
             and (variable is None or mentions(r.message, variable))]
    what = function + (f" and {variable!r}" if variable else "")
    assert named, f"no Error message naming {what}; new messages:\n" + "\n".join(map(str, new))
    return named
