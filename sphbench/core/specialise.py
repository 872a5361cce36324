"""Functions whose body the types of their arguments choose, at compile time, for the CPU and for CUDA.

A scene passes ``None`` for an input it does not use (``records.Terms``). numba prunes ``if x is not None`` only
where x is a function's own argument, not a field of a record, so a function of a record picks its body by the
record's type instead: ``by_types(typing)`` registers ``typing(*arg_types)``, which returns the implementation
for those types (a closure whose flags numba folds away), as a numba overload. On the CPU the overload is
inlined into numba's IR, so the caller's fastmath flags govern its arithmetic (bitwise the same as writing it
in place); numba-cuda compiles it as a device function of the kernel.
"""

from __future__ import annotations

import functools
import importlib.util

from numba import types
from numba.extending import overload

# numba-cuda is optional (the light install leaves it out); its simulator runs the CPU's compiled functions
_CUDA = importlib.util.find_spec("numba_cuda") is not None


def by_types(typing):
    """The function that ``typing`` (a function of numba types returning an implementation) compiles to."""
    @functools.wraps(typing)
    def stub(*args):
        raise TypeError(f"{typing.__name__} is called from compiled code only")

    overload(stub, inline="always", target="cpu")(typing)
    if _CUDA:
        overload(stub, target="cuda")(typing)
    return stub


def given(record_type, name: str) -> bool:
    """Does this record type (a numba NamedTuple) hold field ``name``, not None?"""
    return not isinstance(record_type.types[record_type.fields.index(name)], types.NoneType)
