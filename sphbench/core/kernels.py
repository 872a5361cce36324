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

# The pair loops are compiled with fused multiply-adds allowed (LLVM's "contract" flag): a * b + c rounded
# once, and shorter dependency chains (the beach's pair loop in 0.8 of the time it takes without). Contraction
# only, no reassociation: every sum keeps its order, so a run stays bitwise the same on any thread count;
# its last bits differ from a build without FMA instructions (x86-64 before 2013).
PAIR_FASTMATH = {"contract"}

GAUSSIAN = 0
WENDLAND = 1

_E9 = math.exp(-9.0)
_GAUSS_NORM = 1.0 / (math.pi * (1.0 - 10.0 * _E9))
_WENDLAND_BETA = 7.0 / (64.0 * math.pi)


# exp(-x) for the Gaussian's F, where x = q^2 < 9: exp(-j/64) from a table (libm's, rounded once) times the
# degree-7 Taylor polynomial of exp(-r), 0 <= r = x - j/64 < 1/64 (truncation (1/64)^8 / 8! < 1e-19),
# summed by Estrin's scheme to keep its dependency chains short. Within 2 ulp of libm's exp (measured over
# 1e6 points: mean 0.34 ulp); it spares the pair loop a libm call, and the spilling of every register the
# loop keeps live around it, per pair: measured 7-9 % of the beach's pair loop.
_EXP_STEPS = 64
_EXP_TABLE = np.array([math.exp(-j / _EXP_STEPS) for j in range(9 * _EXP_STEPS + 9)])
_EXP_RANGE = (_EXP_TABLE.size - 1) / _EXP_STEPS


@nb.njit(cache=True, inline="always")
def exp_negative(x):
    """exp(-x) for 0 <= x (the table covers x < 9.125; beyond it, and for NaN, libm's exp)."""
    if x < _EXP_RANGE:
        j = int(x * _EXP_STEPS)
        r = x - j / _EXP_STEPS   # exact: a power-of-two step, and x within a factor 2 of j / 64 (Sterbenz)
        r2 = r * r
        low = (1.0 - r) + r2 * (0.5 - r * (1.0 / 6.0))
        high = (1.0 / 24.0 - r * (1.0 / 120.0)) + r2 * (1.0 / 720.0 - r * (1.0 / 5040.0))
        return _EXP_TABLE[j] * (low + (r2 * r2) * high)
    return math.exp(-x)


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
def gradient_constants(eps, kind):
    """(scale, inverse): the constants of ``gradient_factor`` for a smoothing length, computed once per loop so
    that the pair loops multiply where F's formula divides (eps appears squared and to the fourth power)."""
    inv_eps2 = 1.0 / (eps * eps)
    if kind == GAUSSIAN:
        return -2.0 * _GAUSS_NORM * inv_eps2 * inv_eps2, inv_eps2
    return -10.0 * _WENDLAND_BETA * inv_eps2 * inv_eps2, 1.0 / eps


@nb.njit(cache=True, inline="always")
def gradient_factor(r2, r, constants, kind):
    """F(r) inside the support, from r^2 and r = sqrt(r^2) and ``gradient_constants``: the Gaussian needs only
    r^2 (scale exp(-r^2 / eps^2)), Wendland only r (scale (2 - r / eps)^3). The caller has checked r < support.
    Measured on the beach's pair loop: a sixth faster than dividing by eps twice a pair; round-off differs."""
    scale, inverse = constants
    if kind == GAUSSIAN:
        return scale * exp_negative(r2 * inverse)
    s = 2.0 - r * inverse
    return scale * s * s * s


@nb.njit(cache=True, inline="always")
def kernel_f(r, eps, kind):
    """F(r) = (1/r) dW/dr, finite at r = 0; zero outside the support."""
    if r >= support_factor(kind) * eps:
        return 0.0
    return gradient_factor(r * r, r, gradient_constants(eps, kind), kind)


@nb.njit(cache=True)
def _on_array(r, eps, kind, gradient):
    """``kernel_f`` (``gradient``) or ``kernel_w`` at every distance of ``r``, in its shape."""
    out = np.empty_like(r)
    for k in range(r.size):
        out.flat[k] = kernel_f(r.flat[k], eps, kind) if gradient else kernel_w(r.flat[k], eps, kind)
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
        return _on_array(np.asarray(r, dtype=np.float64), float(eps), self.kind, False)

    def gradient(self, dx, dy, eps: float):
        """grad W at the offset (dx, dy) = x_i - x_j, returned as (gx, gy)."""
        dx = np.asarray(dx, dtype=np.float64)
        dy = np.asarray(dy, dtype=np.float64)
        f = _on_array(np.atleast_1d(np.hypot(dx, dy)), float(eps), self.kind, True).reshape(np.shape(dx))
        return f * dx, f * dy


KERNELS = {"gaussian": GAUSSIAN, "wendland": WENDLAND}
