r"""Fully nonlinear run-up of a solitary wave on a vertical wall (head-on collision).

By symmetry, reflection of a solitary wave at a vertical wall is the head-on collision of
two equal, opposite solitary waves; the wall is the symmetry line. Dimensionless
(``g = h = 1``), potential flow over a flat bed, periodic in ``x``.

Time-dependent conformal mapping
--------------------------------
The fluid is the image of the strip ``-d(t) < Im zeta < 0`` (``zeta = alpha + i beta``) by
``z(zeta, t)``, with ``z - zeta`` periodic. On the surface (``beta = 0``) the unknowns are the
elevation ``Y(alpha, t)`` and the potential ``Phi(alpha, t)``; with ``T = -i coth(k d)``
(Fourier symbol, ``k != 0``):

* ``X = alpha + T[Y]``, ``d = 1 + mean(Y)`` (the bed ``beta = -d`` maps onto ``y = -1``);
* surface stream function ``Psi = T^-1[Phi]`` (symbol ``i tanh(k d)``; ``psi = 0`` on the bed);
* kinematic condition ``Im(Z_t conj(Z_alpha)) = -Psi_alpha``: ``G = z_t/z_zeta`` is analytic,
  ``Im G = I = -Psi_alpha/J`` on the surface (``J = X_alpha^2 + Y_alpha^2``) and ``Im G = d'``
  on the bed, so ``d' = mean(I)`` and ``Re G = R = T[I - mean(I)]``;
* ``Y_t = R Y_alpha + I X_alpha``;
* Bernoulli (p = 0): ``Phi_t = R Phi_alpha - (Phi_alpha^2 - Psi_alpha^2)/(2 J) - Y``.

(Derived for this project following the description in the project notes, section 7.2; the
formulation is the finite-depth version of Dyachenko-Zakharov-type conformal variables.)
The linearisation gives ``omega^2 = k tanh k``. Pseudo-spectral in ``alpha``, classical RK4
in time with the filter ``exp(-36 (k/k_max)^36)`` after each step.

Initial data: two exact (Babenko) solitary waves of amplitude ``eps`` at ``x = -+X0``
moving toward each other, ``X0 = 28/kappa`` (the tails overlap below 1e-12 eps), period
``4 X0``: ``eta = eta_1(x + X0) + eta_1(x - X0)``, ``phi = phi_1(x + X0) - phi_1(x - X0)``
(``phi_1`` odd: the potential jumps cancel, the sum is periodic); the conformal parametrisation
``Y(alpha) = eta(alpha + T[Y])`` is found by fixed-point iteration to round-off.

The run-up is the maximum over time of the elevation at the wall ``alpha = 0``, located by
cubic Hermite interpolation of ``(Y, Y_t)`` between time steps. Two runs (``dt`` and
``dt/2``) are Richardson-extrapolated (RK4: error ``~dt^4``), which also estimates the error.

Accuracy (tests/test_soliton.py and runs made for this module)
--------------------------------------------------------------
Spatially converged (doubling N from the default changes R by ~1e-12 at eps = 0.1 and by
4e-9 at 0.3); the time error is fourth order (observed ratios 16.2, 16.4 on halving dt at
eps = 0.1; 17 at 0.05 from dt = 0.4); mass and energy are conserved to ~1e-8 relative; the
Richardson-extrapolated run-up is good to ~1e-8 h with the defaults (the reported
``error_estimate``, that of the finer un-extrapolated run, is ~1e-7). Reference values
computed with it: R/h = 0.1013279188 (eps = 0.05), 0.2055528 (0.1), 0.31300846 (0.15),
0.66021326 (0.3), 0.92372236 (0.4).
Against theory: ``R/h - 2 eps - eps^2/2`` is positive and ``~0.55-0.71 eps^3`` for eps = 0.1 down
to 0.0125, rising toward Su & Mirie's ``3/4 eps^3`` as eps -> 0 (the non-dispersive value is
``-1/4 eps^3``); Su & Mirie's series is within 0.1 % at eps = 0.1 and 0.76 % at 0.3, as the
project notes report from an independent computation. Accepted for ``0 < eps <= 0.4``: at
eps = 0.5 (N = 4096) the end-of-run spectrum was not resolved (top-quarter tail 1e-4, energy
error 1e-3), so larger amplitudes are refused rather than answered inaccurately.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.interpolate import CubicHermiteSpline, make_interp_spline
from scipy.optimize import brentq

from . import exact as _exact

__all__ = ["CollisionRunup", "head_on_collision", "COLLISION_MAX_AMPLITUDE"]

#: largest a/h for which the collision solver is validated
COLLISION_MAX_AMPLITUDE = 0.4


@dataclass(frozen=True, eq=False)
class CollisionRunup:
    """Result of :func:`head_on_collision` (dimensionless: lengths in h, times in sqrt(h/g))."""

    eps: float  #: amplitude a/h of each wave
    runup: float  #: maximum elevation at the wall R/h (Richardson-extrapolated)
    error_estimate: float  #: |R(dt/2) - R(dt)| / 15
    t_max: float  #: time of the maximum (from the start, waves at -+X0)
    half_separation: float  #: X0, initial distance of each crest from the wall
    n: int  #: grid points
    dt: float  #: the larger of the two time steps
    energy_drift: float  #: relative energy change over the fine run
    mass_drift: float  #: absolute mass change over the fine run
    spectral_tail: float  #: max of the top-quarter spectrum / peak, at the end of the fine run
    wall_time: np.ndarray = field(repr=False)  #: times of the wall record (fine run)
    wall_elevation: np.ndarray = field(repr=False)  #: elevation at the wall (fine run)
    #: maximum pressure at the wall's foot / (rho g h), gauge (Richardson-extrapolated; see :func:`foot_pressure`)
    foot_pressure_max: float = math.nan
    foot_pressure: np.ndarray = field(default=None, repr=False)  #: foot pressure / (rho g h) (fine run)


class _Flow:
    """Periodic conformal-mapping solver state and operators."""

    def __init__(self, n: int, length: float):
        self.n = n
        self.length = length
        self.da = length / n
        self.alpha = (np.arange(n) - n // 2) * self.da
        self.k = np.fft.rfftfreq(n, d=self.da) * 2.0 * np.pi
        self.filter = np.exp(-36.0 * (self.k / self.k[-1]) ** 36)

    def coth(self, d):
        c = np.zeros_like(self.k)
        c[1:] = 1.0 / np.tanh(self.k[1:] * d)
        return c

    def x_of(self, Y):
        d = 1.0 + Y.mean()
        return self.alpha + np.fft.irfft(-1j * self.coth(d) * np.fft.rfft(Y), n=self.n)

    def rhs(self, Y, Phi):
        n, k = self.n, self.k
        d = 1.0 + Y.mean()
        ct = self.coth(d)
        Yh = np.fft.rfft(Y)
        Ph = np.fft.rfft(Phi)
        Xa = 1.0 + np.fft.irfft(k * ct * Yh, n=n)
        Ya = np.fft.irfft(1j * k * Yh, n=n)
        Pa = np.fft.irfft(1j * k * Ph, n=n)
        Qa = np.fft.irfft(-k * np.tanh(k * d) * Ph, n=n)  # Psi_alpha
        J = Xa * Xa + Ya * Ya
        I = -Qa / J
        R = np.fft.irfft(-1j * ct * np.fft.rfft(I - I.mean()), n=n)
        return R * Ya + I * Xa, Pa * R - (Pa * Pa - Qa * Qa) / (2.0 * J) - Y

    def foot_pressure(self, Y, Phi, Yt, Phit, i0):
        """Gauge pressure / (rho g h) at the bed under alpha = 0 (the wall's foot, fixed at x = 0, y = -1 by
        symmetry). There the velocity vanishes (u = 0 by symmetry, v = 0 on the bed), so Bernoulli gives
        p = 1 - d phi_bed / dt, with phi_bed = sum_k Phi_k / cosh(k d) (Neumann bed at beta = -d) and
        d/dt at the moving beta = -d(t): Phi_t,k / cosh(k d) - Phi_k k tanh(k d) d' / cosh(k d)
        (d_beta phi = 0 there), d' = mean(Y_t)."""
        d = 1.0 + Y.mean()
        dd = Yt.mean()
        sech = 1.0 / np.cosh(self.k * d)
        rate = np.fft.irfft(sech * (np.fft.rfft(Phit) - np.fft.rfft(Phi) * self.k * np.tanh(self.k * d) * dd),
                            n=self.n)
        return 1.0 - float(rate[i0])

    def invariants(self, Y, Phi):
        """(energy, mass): E = -1/2 int Phi dPsi + 1/2 int Y^2 dX, M = int Y dX."""
        n, k = self.n, self.k
        d = 1.0 + Y.mean()
        Xa = 1.0 + np.fft.irfft(k * self.coth(d) * np.fft.rfft(Y), n=n)
        Qa = np.fft.irfft(-k * np.tanh(k * d) * np.fft.rfft(Phi), n=n)
        E = -0.5 * np.sum(Phi * Qa) * self.da + 0.5 * np.sum(Y * Y * Xa) * self.da
        return E, float(np.sum(Y * Xa) * self.da)

    def smooth(self, f):
        return np.fft.irfft(self.filter * np.fft.rfft(f), n=self.n)

    def tail(self, f):
        s = np.abs(np.fft.rfft(f))
        return float(s[(3 * s.size) // 4:].max() / s.max())


def _initial_state(eps, n, X0):
    b = _exact.solve_babenko(eps)
    x1, eta1, _, _ = b.fine_surface(4)
    nf = x1.size
    xi = (np.arange(nf) - nf // 2) * (2.0 * b.half_length / nf)
    phi1 = b.froude * (x1 - xi)  # lab-frame surface potential, flat in the tails
    phi1 = phi1 - phi1[nf // 2]
    P = 0.5 * (phi1[-1] - phi1[0])
    sp = make_interp_spline(x1, np.column_stack([eta1, phi1]), k=5)
    xl, xr = float(x1[0]), float(x1[-1])
    length = 4.0 * X0
    flow = _Flow(n, length)

    def single(x):
        inside = (x > xl) & (x < xr)
        v = sp(np.clip(x, xl, xr))
        e = np.where(inside, v[:, 0], 0.0)
        p = np.where(x >= xr, P, np.where(x <= xl, -P, v[:, 1]))
        return e, p

    def pair(x):
        xw = (x + 0.5 * length) % length - 0.5 * length
        e1, p1 = single(xw + X0)  # right-moving wave centred at -X0
        e2, p2 = single(xw - X0)  # left-moving wave centred at +X0 (mirror image)
        return e1 + e2, p1 - p2

    Y = pair(flow.alpha)[0]
    for _ in range(200):
        Yn = pair(flow.x_of(Y))[0]
        inc = float(np.max(np.abs(Yn - Y)))
        Y = Yn
        if inc < 1e-15:
            break
    Phi = pair(flow.x_of(Y))[1]
    return flow, Y, Phi, b.froude


@lru_cache(maxsize=64)
def _run(eps, n, dt, X0):
    flow, Y, Phi, F = _initial_state(eps, n, X0)
    E0, M0 = flow.invariants(Y, Phi)
    i0 = n // 2
    t_end = X0 / F + 40.0  # generous: the run stops soon after the maximum
    nsteps = int(math.ceil(t_end / dt))
    ts = [0.0]
    ys = [float(Y[i0])]
    yts = []
    feet = []
    t = 0.0
    k1 = flow.rhs(Y, Phi)
    for _ in range(nsteps):
        yts.append(float(k1[0][i0]))
        feet.append(flow.foot_pressure(Y, Phi, k1[0], k1[1], i0))
        k2 = flow.rhs(Y + 0.5 * dt * k1[0], Phi + 0.5 * dt * k1[1])
        k3 = flow.rhs(Y + 0.5 * dt * k2[0], Phi + 0.5 * dt * k2[1])
        k4 = flow.rhs(Y + dt * k3[0], Phi + dt * k3[1])
        Y = flow.smooth(Y + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]))
        Phi = flow.smooth(Phi + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]))
        if not np.all(np.isfinite(Y)) or np.max(np.abs(Y)) > 3.0:
            raise RuntimeError(f"collision run blew up at t = {t:.3f} (eps = {eps}, n = {n}, "
                               f"dt = {dt}): reduce dt (advective limit ~1/(k_max u_max))")
        t += dt
        ts.append(t)
        ys.append(float(Y[i0]))
        k1 = flow.rhs(Y, Phi)
        if ys[-1] < 0.7 * max(ys) and max(ys) > 1.5 * eps:
            break
    yts.append(float(k1[0][i0]))
    feet.append(flow.foot_pressure(Y, Phi, k1[0], k1[1], i0))
    E1, M1 = flow.invariants(Y, Phi)
    ts_a, ys_a, yts_a, feet_a = np.array(ts), np.array(ys), np.array(yts), np.array(feet)
    j = int(np.argmax(ys_a))
    if j == 0 or j == ys_a.size - 1:
        raise RuntimeError("no maximum of the wall elevation found")
    R, t_max = None, None
    for jj in (j - 1, j):  # the interval where Y_t changes sign: cubic Hermite, O(dt^4)
        if yts_a[jj] >= 0.0 >= yts_a[jj + 1]:
            cs = CubicHermiteSpline(ts_a[jj:jj + 2], ys_a[jj:jj + 2], yts_a[jj:jj + 2])
            tm = brentq(lambda s: float(cs(s, 1)), ts_a[jj], ts_a[jj + 1], xtol=1e-14)
            if R is None or float(cs(tm)) > R:
                R, t_max = float(cs(tm)), tm
    if R is None:  # derivative signs inconsistent at round-off: parabola through 3 samples
        c = np.polyfit(ts_a[j - 1:j + 2] - ts_a[j], ys_a[j - 1:j + 2], 2)
        t_max = ts_a[j] - c[1] / (2.0 * c[0])
        R = float(np.polyval(c, t_max - ts_a[j]))
    jp = int(np.argmax(feet_a))
    if 0 < jp < feet_a.size - 1:   # parabola through the three samples about the largest
        c = np.polyfit(ts_a[jp - 1:jp + 2] - ts_a[jp], feet_a[jp - 1:jp + 2], 2)
        p_max = float(np.polyval(c, -c[1] / (2.0 * c[0]))) if c[0] < 0 else float(feet_a[jp])
    else:
        p_max = float(feet_a[jp])
    return (R, t_max, (E1 - E0) / E0, M1 - M0, flow.tail(Y), ts_a, ys_a, p_max, feet_a)


@lru_cache(maxsize=32)
def head_on_collision(eps: float, n: int | None = None, dt: float | None = None) -> CollisionRunup:
    """Run-up ``R/h`` at a vertical wall for a solitary wave of amplitude ``eps = a/h``.

    ``n`` (grid points) default: 512 for eps <= 0.06, 1024 <= 0.15, 2048 <= 0.2, 4096 <= 0.3,
    8192 above (the end-of-run spectral tail is reported: it stays below ~1e-8);
    ``dt`` default ``min(0.2, 1/omega_max, 1/(1.2 eps k_max), 0.015/eps)``. Two runs, dt and
    dt/2, are Richardson-extrapolated. Cached (lru_cache). ~1-3 s for eps <= 0.1, ~10 s at 0.3,
    ~1 min at 0.4 (one core).
    """
    eps = float(eps)
    if not 0.0 < eps <= COLLISION_MAX_AMPLITUDE:
        raise ValueError(f"eps (a/h) must be in (0, {COLLISION_MAX_AMPLITUDE}] for the "
                         f"collision solver, got {eps}")
    if n is None:
        n = (512 if eps <= 0.06 else 1024 if eps <= 0.15 else 2048 if eps <= 0.2
             else 4096 if eps <= 0.3 else 8192)
    if n < 64 or n & (n - 1):
        raise ValueError(f"n must be a power of two >= 64, got {n}")
    kappa = _exact.solve_babenko(eps).kappa
    X0 = 28.0 / kappa
    kmax = math.pi * n / (4.0 * X0)
    omax = math.sqrt(kmax * math.tanh(kmax))
    if dt is None:
        # gravity-wave and advective (surface speed <~ 1.2 eps) limits of RK4, and accuracy
        dt = min(0.2, 1.0 / omax, 1.0 / (kmax * 1.2 * eps), 0.015 / eps)
    dt = float(dt)
    if not 0.0 < dt <= 2.0 / omax:
        raise ValueError(f"dt must be in (0, {2.0 / omax:.4g}] (RK4 stability), got {dt}")
    R1 = _run(eps, n, dt, X0)
    R2 = _run(eps, n, 0.5 * dt, X0)
    runup = R2[0] + (R2[0] - R1[0]) / 15.0
    return CollisionRunup(
        eps=eps, runup=runup, error_estimate=abs(R2[0] - R1[0]) / 15.0, t_max=R2[1],
        half_separation=X0, n=n, dt=dt, energy_drift=R2[2], mass_drift=R2[3],
        spectral_tail=R2[4], wall_time=R2[5], wall_elevation=R2[6],
        foot_pressure_max=R2[7] + (R2[7] - R1[7]) / 15.0, foot_pressure=R2[8],
    )
