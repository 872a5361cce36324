"""Equations of state: Tait (thesis eq. 2.16) and its linearisation (eq. 2.26, used with delta-SPH).

No background pressure: P = 0 at rho = rho0, so a free surface sits at P = 0.

The numba helpers take the EOS as plain scalars (rho0, c0, gamma, linear) so that the right-hand side can
call them in its loops. ``hydrostatic_density`` integrates dP = -rho dphi exactly along a potential
difference dphi = (g - a) . dx; the ghost densities (walls) and the Rusanov hydrostatic correction share it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def power(base, exponent):
    """base ** exponent, by repeated squaring when the exponent is a whole number up to 16 (Tait's gamma = 7
    and the sound speed's (gamma - 1)/2 = 3): the per-particle passes then call no pow (measured: two pows a
    slot were most of the assembly's time), within a few ulp of it."""
    if exponent == math.floor(exponent) and 0.0 <= exponent <= 16.0:
        k = int(exponent)
        result = 1.0
        while k > 0:
            if k & 1:
                result *= base
            base *= base
            k >>= 1
        return result
    return base ** exponent


@nb.njit(cache=True, inline="always")
def pressure(rho, rho0, c0, gamma, linear):
    if linear:
        return c0 * c0 * (rho - rho0)
    return rho0 * c0 * c0 / gamma * (power(rho / rho0, gamma) - 1.0)


@nb.njit(cache=True, inline="always")
def density(p, rho0, c0, gamma, linear):
    """Inverse of ``pressure``; NaN where the Tait EOS has no solution (p <= -rho0 c0^2 / gamma)."""
    if linear:
        return rho0 + p / (c0 * c0)
    base = 1.0 + gamma * p / (rho0 * c0 * c0)
    if base <= 0.0:
        return math.nan
    return rho0 * base ** (1.0 / gamma)


@nb.njit(cache=True, inline="always")
def sound_speed(rho, rho0, c0, gamma, linear):
    """c = sqrt(dP/drho) = c0 (rho/rho0)^((gamma-1)/2) for Tait, c0 for the linear EOS."""
    if linear:
        return c0
    return c0 * power(rho / rho0, 0.5 * (gamma - 1.0))


@nb.njit(cache=True, inline="always")
def hydrostatic_density(rho, dphi, rho0, c0, gamma, linear):
    """Density a distance along which the body-force potential drops by ``dphi`` = f . dx away.

    Exact integral of c(rho)^2 drho = rho f . dx: Tait gives rho^(gamma-1) linear in dphi (with rho0^(gamma-1)
    in the second term, CASES.md on eq. 2.40), the linear EOS an exponential.
    """
    if linear:
        return rho * math.exp(dphi / (c0 * c0))
    c2 = c0 * c0 * power(rho / rho0, gamma - 1.0)
    base = 1.0 + (gamma - 1.0) * dphi / c2
    if base <= 0.0:
        return 0.0
    return rho * base ** (1.0 / (gamma - 1.0))


@nb.njit(cache=True, inline="always")
def jump_series(gamma, linear):
    """(k2, k3): the series of ``hydrostatic_jump``, rho x (1 + k2 x + k3 x^2), for one EOS (once per particle,
    not per pair). Tait: (1 + (gamma-1) x)^(1/(gamma-1)) - 1 = x + (2-gamma) x^2/2 + (2-gamma)(3-2gamma) x^3/6;
    the linear EOS: exp(x) - 1 = x + x^2/2 + x^3/6."""
    if linear:
        return 0.5, 1.0 / 6.0
    a = 2.0 - gamma
    return 0.5 * a, a * (3.0 - 2.0 * gamma) / 6.0


@nb.njit(cache=True, inline="always")
def hydrostatic_jump(rho, dphi, inv_c2, series):
    """hydrostatic_density(rho, dphi) - rho for a pair of neighbours, given 1/c(rho)^2 and ``jump_series``.

    Between neighbours x = dphi / c^2 is of order 1e-3 (c0 is ten times the flow speed), so the third-order
    series of the exact integral has a relative error of about 39 x^3 for gamma = 7 (4e-8 at x = 1e-3)
    and avoids two powers per pair; with the reciprocal and the coefficients given it divides nothing.
    """
    x = dphi * inv_c2
    return rho * x * (1.0 + x * (series[0] + x * series[1]))


@nb.njit(cache=True, inline="always")
def internal_energy(rho, rho0, c0, gamma, linear):
    """Specific internal energy e(rho) = int_rho0^rho P(s)/s^2 ds (J/kg), zero at rho0."""
    if linear:
        return c0 * c0 * (math.log(rho / rho0) + rho0 / rho - 1.0)
    b = rho0 * c0 * c0 / gamma
    return b * ((power(rho / rho0, gamma - 1.0) - 1.0) / (rho0 * (gamma - 1.0)) + 1.0 / rho - 1.0 / rho0)


@dataclass(frozen=True)
class EquationOfState:
    """One fluid's EOS: Tait with reference density rho0, sound speed c0 and exponent gamma, or linear."""

    rho0: float = 1000.0
    c0: float = 30.0
    gamma: float = 7.0
    linear: bool = False

    def __post_init__(self):
        for name, low in (("rho0", 0.0), ("c0", 0.0)):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > low):
                raise ValueError(f"{name} must be finite and > {low:g}, got {value!r}")
        if not (math.isfinite(self.gamma) and self.gamma >= 1.0):
            raise ValueError(f"gamma must be >= 1, got {self.gamma!r}")

    @property
    def args(self):
        """The scalars the numba helpers take, in order. Tait with gamma = 1 is the linear law."""
        return float(self.rho0), float(self.c0), float(self.gamma), bool(self.linear or self.gamma == 1.0)

    def pressure(self, rho):
        return _vectorised(pressure, rho, self.args)

    def density(self, p):
        return _vectorised(density, p, self.args)

    def sound_speed(self, rho):
        return _vectorised(sound_speed, rho, self.args)

    def internal_energy(self, rho):
        return _vectorised(internal_energy, rho, self.args)


def _vectorised(fn, values, args):
    """Apply a scalar numba helper elementwise (for set-up, probes and tests, not for hot loops)."""
    arr = np.asarray(values, dtype=np.float64)
    out = np.vectorize(lambda v: fn(v, *args), otypes=[np.float64])(arr)
    return out if arr.ndim else float(out)
