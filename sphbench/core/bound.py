"""A compiled kernel bound to one caller's argument types, called past numba's per-call typing.

numba's dispatcher types every argument at every call before it picks the compiled version. For a named tuple
(``sphbench.core.records``) that costs about 1.8 us a record (measured: an empty kernel of one ten-array record,
2.3 us through the dispatcher against 0.5 us through its compiled entry point; numba 0.68), so an evaluation's
three kernels paid about 11 us of typing, 3-4 % of an evaluation at 2 000 particles. ``Bound`` types the
arguments once, at its first call, and calls that version's entry point from then on.

That entry point converts the arguments as the first call's types say and does not check them again, so a
``Bound`` is only for a caller that fixes its arguments' types: the solver builds every argument itself, one
scene's way every time, from a state it makes a C-ordered float64 array (``Solver._build``).
"""

from __future__ import annotations


class Bound:
    """``dispatcher`` (a numba ``njit`` function) called with the argument types of its first call."""

    def __init__(self, dispatcher):
        self.dispatcher = dispatcher
        self._entry = None
        self.signature = None   # the numba types of the first call's arguments

    def __call__(self, *args):
        if self._entry is None:
            self.signature = tuple(self.dispatcher.typeof_pyval(a) for a in args)
            self._entry = self.dispatcher.compile(self.signature)   # from numba's cache where it holds it
        return self._entry(*args)
