"""Parameter checks shared by the reference solutions: a ValueError that names the parameter, its unit and
the allowed range."""

from __future__ import annotations

import math


def real(name: str, value, unit: str, *, gt: float | None = None, ge: float | None = None,
         le: float | None = None, lt: float | None = None) -> float:
    """``value`` as a finite float within the given bounds, or ValueError naming ``name`` and the range."""
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a real number ({unit}), got {value}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number ({unit}), got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite ({unit}), got {value}")
    for ok, op, bound in ((gt is None or v > gt, ">", gt), (ge is None or v >= ge, ">=", ge),
                          (lt is None or v < lt, "<", lt), (le is None or v <= le, "<=", le)):
        if not ok:
            raise ValueError(f"{name} must be {op} {bound:g} ({unit}), got {value}")
    return v


def choice(name: str, value, choices) -> str:
    """``value`` lower-cased if it is one of ``choices``, else ValueError listing them."""
    if not isinstance(value, str) or value.lower() not in choices:
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")
    return value.lower()
