"""Work-around for fmpy 0.3.32: simulate_fmu(set_input_derivatives=True) with other than 9 Real inputs.

fmpy.simulation.Input allocates a fixed buffer of 9 derivative values per group of continuous inputs
and assigns the len(inputs) derivatives to all of it, which raises "ValueError: Can only assign
sequence of same size" unless there are exactly 9 inputs. The patch resizes that buffer to one value
per input; it changes nothing else and is a no-op where the buffer already has the right size.
"""

from contextlib import contextmanager

import pytest
from fmpy.simulation import Input

_original_init = Input.__init__


def _init_with_sized_derivatives(self, *args, **kwargs):
    _original_init(self, *args, **kwargs)
    if self.t is None:
        return
    self.continuous = [
        info._replace(derivatives=(info.values._type_ * len(info.vrs))())
        if len(info.derivatives) != len(info.vrs) else info
        for info in self.continuous
    ]


@contextmanager
def input_derivatives_fixed():
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(Input, "__init__", _init_with_sized_derivatives)
        yield
