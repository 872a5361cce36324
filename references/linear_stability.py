"""Linear (von Neumann) stability of the weakly compressible SPH scheme under classical RK4, on a lattice at rest.

An independent prediction of the largest stable CFL (dt c0 / eps, the solver's convention) that the stability
map bisects for with the solver itself. Linearised about rest (density rho0, no velocity, no gravity, no walls),
on a square lattice of spacing dx with eps = kappa dx, a Fourier mode exp(i k.x) of density and velocity obeys,
with r = x_a - x_b over a particle's lattice neighbours and F(r) = W'(r) / r (negative inside the support):

    d rho / dt = i rho0 G.u - a rho,        du / dt = i (c0^2 / rho0) G rho,
    G(k) = sum_b sin(k.r) F(r) r dx^2                  (the SPH gradient of the mode: the (u_a - u_b) form of
                                                        the continuity equation and the (P_a + P_b) form of the
                                                        pressure gradient give the same G)
    a(k) = the density diffusion's damping rate:
        none       0
        Rusanov    c0 sum_b (1 - cos k.r) |r| |F| dx^2
        delta-SPH  delta c0 eps sum_b Re[2 (1 - e^{-i k.r}) + (1 + e^{-i k.r}) i (L^-1 G).r] |F| dx^2,
                   with the renormalised density gradients of Antuono et al. (L = -sum_b F r (x) r dx^2)

so the longitudinal modes have lambda^2 + a lambda + c0^2 |G|^2 = 0 (the transverse ones lambda = 0). RK4
is stable while |R(lambda dt)| <= 1 for every k, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24. Viscosity, gravity,
walls, free surfaces and the nonlinearity are left out: the prediction is the interior's acoustic and
diffusive limit, which a run meets where its flow is near rest (a tank, the start of a run).

Accuracy: the lattice sums are exact for the truncated kernels; the limit is found on a k-grid of the
Brillouin zone's quarter (symmetric) and refined by bisection to 1e-4 in CFL. Check against the continuous
kernel: without diffusion |lambda| peaks at c0 max_k k W^(k), with W^(k) = exp(-k^2 eps^2 / 4) for the
Gaussian: sqrt(2) exp(-1/2) c0 / eps = 0.858 c0 / eps, so CFL 2 sqrt(2) / 0.858 = 3.30.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

KERNELS = ("gaussian", "wendland")
DIFFUSIONS = ("none", "rusanov", "delta")


def kernel_f(r, eps, kernel):
    """F(r) = W'(r) / r of the truncated renormalised Gaussian (support 3 eps) or Wendland C2 (support 2 eps),
    2D, written from their definitions (CASES.md section 1)."""
    q = np.asarray(r, float) / eps
    if kernel == "gaussian":
        norm = 1.0 / (math.pi * (1.0 - 10.0 * math.exp(-9.0)))
        return np.where(q < 3.0, -2.0 * np.exp(-q * q) * norm / eps ** 4, 0.0)
    if kernel == "wendland":
        return np.where(q < 2.0, -10.0 * 7.0 / (64.0 * math.pi) * np.clip(2.0 - q, 0.0, None) ** 3 / eps ** 4, 0.0)
    raise ValueError(f"kernel: must be one of {', '.join(KERNELS)}, got {kernel!r}")


@dataclass(frozen=True)
class LinearStability:
    cfl_limit: float        # the largest stable dt c0 / eps
    max_frequency: float    # max |Im lambda| eps / c0 (the fastest acoustic mode)
    max_damping: float      # max -Re lambda eps / c0 (the stiffest diffusive mode)


def _rk4_amplification(z):
    return np.abs(1.0 + z + z * z / 2.0 + z ** 3 / 6.0 + z ** 4 / 24.0)


def mode_rates(kx, ky, kernel="gaussian", kappa=1.33, diffusion="rusanov", delta=0.1):
    """(|G| eps, a eps / c0) of the modes with wavevectors (kx, ky) in units of 1/dx: the gradient's size and
    the diffusion's damping rate (module docstring), in units of 1/eps and c0/eps."""
    if diffusion not in DIFFUSIONS:
        raise ValueError(f"diffusion: must be one of {', '.join(DIFFUSIONS)}, got {diffusion!r}")
    if not 0.5 <= kappa <= 3.0:
        raise ValueError(f"kappa: must be in [0.5, 3] (eps = kappa dx), got {kappa!r}")
    eps = kappa   # dx = 1
    reach = int((3.0 if kernel == "gaussian" else 2.0) * kappa) + 1
    i, j = np.meshgrid(np.arange(-reach, reach + 1), np.arange(-reach, reach + 1))
    rx, ry = i.ravel().astype(float), j.ravel().astype(float)
    r = np.hypot(rx, ry)
    fv = np.where(r > 0.0, kernel_f(r, eps, kernel), 0.0)   # F V (V = dx^2 = 1), zero on the particle itself
    theta = np.outer(np.ravel(kx), rx) + np.outer(np.ravel(ky), ry)   # (modes, neighbours)
    gx = np.sin(theta) @ (fv * rx)
    gy = np.sin(theta) @ (fv * ry)
    damping = np.zeros(gx.size)
    if diffusion == "rusanov":
        damping = (1.0 - np.cos(theta)) @ (r * -fv)
    elif diffusion == "delta":
        lmat = -np.array([[fv @ (rx * rx), fv @ (rx * ry)], [fv @ (ry * rx), fv @ (ry * ry)]])
        lgx, lgy = np.linalg.solve(lmat, np.vstack((gx, gy)))
        phase = np.exp(-1j * theta)
        term = 2.0 * (1.0 - phase) + (1.0 + phase) * 1j * (np.outer(lgx, rx) + np.outer(lgy, ry))
        damping = delta * eps * (term @ -fv).real
    return np.hypot(gx, gy) * eps, damping * eps


def eigenvalues(kernel="gaussian", kappa=1.33, diffusion="rusanov", delta=0.1, nk=64):
    """The longitudinal modes' eigenvalues in units of c0 / eps, over an nk x nk grid of k in [0, pi/dx]^2."""
    k = np.linspace(0.0, math.pi, nk)
    kx, ky = np.meshgrid(k, k)
    g, a = mode_rates(kx, ky, kernel, kappa, diffusion, delta)
    root = np.sqrt((a * a - 4.0 * g * g).astype(complex))
    return np.concatenate(((-a + root) / 2.0, (-a - root) / 2.0))


def rk4_cfl_limit(lam) -> float:
    """The largest s such that RK4 keeps every mode of eigenvalue s lam bounded (lam in units of c0 / eps),
    scanned in steps of 0.01 up to 6 and refined by bisection to 1e-4; inf if none up to 6."""
    lam = np.asarray(lam, complex)

    def stable(cfl):
        return bool(np.all(_rk4_amplification(cfl * lam) <= 1.0 + 1e-12))

    first = next((c for c in np.arange(0.01, 6.0, 0.01) if not stable(c)), None)
    if first is None:
        return math.inf
    lo, hi = first - 0.01, first
    while hi - lo > 1e-4:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return float(lo)


def rk4_limit(kernel="gaussian", kappa=1.33, diffusion="rusanov", delta=0.1, nk=64) -> LinearStability:
    """The largest CFL = dt c0 / eps at which RK4 keeps every lattice mode bounded (module docstring)."""
    lam = eigenvalues(kernel, kappa, diffusion, delta, nk)
    return LinearStability(rk4_cfl_limit(lam), float(np.abs(lam.imag).max()), float((-lam.real).max()))
