"""The error every invalid scene or scheme parameter raises, and the checks that raise it."""

from __future__ import annotations

import math


class SceneError(ValueError):
    """An invalid scene or scheme parameter."""


def require(condition: bool, message: str):
    if not condition:
        raise SceneError(message)


def require_finite_positive(name, value):
    require(isinstance(value, (int, float)) and math.isfinite(value) and value > 0,
            f"{name} must be a finite number > 0, got {value!r}")
