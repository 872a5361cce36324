"""Parameter checks shared by the reference solutions: a ValueError that names the parameter, its unit and
the allowed range."""

from __future__ import annotations

import math


NOT_A_NUMBER = "not a number"
NOT_FINITE = "not finite"


def as_real(value) -> tuple[float, str]:
    """``value`` as a float and "" where it is a finite real number; else (nan or the float, NOT_A_NUMBER or
    NOT_FINITE): a bool is no number, though ``float`` takes it. Each caller words its own error."""
    if isinstance(value, bool):
        return math.nan, NOT_A_NUMBER
    try:
        v = float(value)
    except (TypeError, ValueError):
        return math.nan, NOT_A_NUMBER
    return v, ("" if math.isfinite(v) else NOT_FINITE)


def real(name: str, value, unit: str, *, gt: float | None = None, ge: float | None = None,
         le: float | None = None, lt: float | None = None) -> float:
    """``value`` as a finite float within the given bounds, or ValueError naming ``name`` and the range."""
    v, problem = as_real(value)
    if problem == NOT_A_NUMBER:
        raise ValueError(f"{name} must be a real number ({unit}), got {value!r}")
    if problem:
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
