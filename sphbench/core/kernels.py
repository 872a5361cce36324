"""Smoothing kernels: truncated renormalised Gaussian and Wendland C2 (2D).

Both are written in terms of the smoothing length ``eps`` (thesis: eps = kappa dx, kappa = 1.33) and
``q = r / eps``. The numba functions return W(r) and F(r) = (1/r) dW/dr, so that the gradient with
respect to the first particle is ``grad_i W(x_i - x_j) = F(r) (x_i - x_j)``; F is negative inside the
support, so the gradient points from i towards j.

Normalisation (CASES.md section 1), both exact in 2D:
- Gaussian truncated at q = 3: W = (exp(-q^2) - exp(-9)) / (pi eps^2 (1 - 10 exp(-9))) and
  F = -2 exp(-q^2) / (eps^2 pi eps^2 (1 - 10 exp(-9))). The thesis's eq. 2.19 (-2x/eps^2 W) differs from the
  true gradient by the truncation constant; we use the true gradient.
- Wendland C2, support q = 2: W = 7/(64 pi eps^2) (2 - q)^4 (1 + 2q), F = -10 * 7/(64 pi) (2 - q)^3 / eps^4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

GAUSSIAN = 0
WENDLAND = 1

_E9 = math.exp(-9.0)
_GAUSS_NORM = 1.0 / (math.pi * (1.0 - 10.0 * _E9))
_WENDLAND_BETA = 7.0 / (64.0 * math.pi)


@nb.njit(cache=True, inline="always")
def support_factor(kind):
    """Support radius in units of eps."""
    return 3.0 if kind == GAUSSIAN else 2.0


@nb.njit(cache=True, inline="always")
def kernel_w(r, eps, kind):
    """Kernel value W(r); zero outside the support."""
    q = r / eps
    if kind == GAUSSIAN:
        if q >= 3.0:
            return 0.0
        return (math.exp(-q * q) - _E9) * _GAUSS_NORM / (eps * eps)
    if q >= 2.0:
        return 0.0
    s = 2.0 - q
    return _WENDLAND_BETA / (eps * eps) * s * s * s * s * (1.0 + 2.0 * q)


@nb.njit(cache=True, inline="always")
def kernel_f(r, eps, kind):
    """F(r) = (1/r) dW/dr, finite at r = 0; zero outside the support."""
    q = r / eps
    if kind == GAUSSIAN:
        if q >= 3.0:
            return 0.0
        return -2.0 * math.exp(-q * q) * _GAUSS_NORM / (eps * eps * eps * eps)
    if q >= 2.0:
        return 0.0
    s = 2.0 - q
    return -10.0 * _WENDLAND_BETA * s * s * s / (eps * eps * eps * eps)


@nb.njit(cache=True)
def _w_array(r, eps, kind):
    out = np.empty_like(r)
    for k in range(r.size):
        out.flat[k] = kernel_w(r.flat[k], eps, kind)
    return out


@nb.njit(cache=True)
def _f_array(r, eps, kind):
    out = np.empty_like(r)
    for k in range(r.size):
        out.flat[k] = kernel_f(r.flat[k], eps, kind)
    return out


@dataclass(frozen=True)
class Kernel:
    """A kernel choice, with vectorised evaluation for probes, tests and plots."""

    name: str

    def __post_init__(self):
        if self.name not in KERNELS:
            raise ValueError(f"kernel must be one of {sorted(KERNELS)}, got {self.name!r}")

    @property
    def kind(self) -> int:
        return KERNELS[self.name]

    @property
    def support_factor(self) -> float:
        """Support radius divided by eps (3 for the Gaussian, 2 for Wendland)."""
        return 3.0 if self.kind == GAUSSIAN else 2.0

    def support(self, eps: float) -> float:
        return self.support_factor * eps

    def w(self, r, eps: float) -> np.ndarray:
        return _w_array(np.asarray(r, dtype=np.float64), float(eps), self.kind)

    def gradient(self, dx, dy, eps: float):
        """grad W at the offset (dx, dy) = x_i - x_j, returned as (gx, gy)."""
        dx = np.asarray(dx, dtype=np.float64)
        dy = np.asarray(dy, dtype=np.float64)
        f = _f_array(np.atleast_1d(np.hypot(dx, dy)), float(eps), self.kind).reshape(np.shape(dx))
        return f * dx, f * dy


KERNELS = {"gaussian": GAUSSIAN, "wendland": WENDLAND}
