r"""Fully nonlinear (exact, irrotational Euler) solitary wave: two independent solvers.

Dimensionless throughout: ``g = h = 1`` (lengths in ``h``, speeds in ``sqrt(g h)``), the bed
at ``y = -1``, the still-water level at ``y = 0``, the crest at ``x = 0``, the wave travelling
toward ``+x`` into fluid at rest. :mod:`references.soliton` wraps these in dimensional units.

Solver 1: Babenko equation, Petviashvili iteration (Clamond & Dutykh)
---------------------------------------------------------------------
The fluid is the conformal image of the strip ``-1 < Im zeta < 0``; on the surface
``zeta = xi`` (real) and the elevation ``eta(xi)`` satisfies Babenko's equation

    (F^2 C - 1) eta = 1/2 C(eta^2) + eta C(eta),        C = k coth k  (Fourier symbol),

with ``F = c/sqrt(g h)``. It is solved on a periodic grid of half-length
``L = 17 ln(10)/kappa`` (``kappa``: tail decay rate, ``tan kappa = F^2 kappa``, so the
elevation at the domain edge is ~1e-17 a) by Petviashvili's iteration (exponent 2), the
amplitude being imposed by rescaling after each step and ``F^2`` being updated from the exact
integral identity ``(F^2 - 1) M = 3 V`` (mass ``M``, potential energy ``V``). Sources:
D. Dutykh & D. Clamond, "Efficient computation of steady solitary gravity waves",
Wave Motion 51 (2014) 86-99 (arXiv:1302.1812); D. Clamond & D. Dutykh, Comput. Fluids 84
(2013) 35-38. Implemented here from the equations, not from their scripts.

The conformal map is known in closed form from the surface spectrum
``eta = m + sum_{k>0} 2 e_k cos(k xi)`` (``m`` = grid mean):

    z(zeta) = (1 + m) zeta + i m + i sum_{k>0} e_k A_k [exp(-i k zeta) - exp(-2k) exp(i k zeta)],
    A_k = 2 / (1 - exp(-2k)),

(``Im z = eta`` on ``Im zeta = 0``, ``Im z = -1`` on ``Im zeta = -1``), and the complex
velocity in the frame where the fluid is at rest far away is ``u - i v = F - F / z'(zeta)``.
Interior velocities are evaluated by solving ``z(zeta) = x + i y`` by Newton's method on the
(truncated, round-off-level) series: exact up to round-off, no near-surface loss.

Solver 2: Tanaka-type log-hodograph iteration (Tanaka 1986, Phys. Fluids 29, 650)
---------------------------------------------------------------------------------
In the frame of the wave and with the complex potential ``W = Phi + i Psi`` scaled by ``c h``,
``Omega = ln(dW/dz) = tau - i theta`` is analytic in ``0 < Psi < 1`` with ``theta = 0`` on the
bed. On the surface ``theta_hat = -i tanh(k) tau_hat`` and Bernoulli's law integrated along the
surface gives ``q^3 = q_c^3 - (3/F^2) int_0^Phi sin(theta)``, ``F^2 = 3 int_0^inf sin(theta) /
(q_c^3 - 1)``. The crest speed ``q_c`` (``omega = 1 - q_c^2``) is the parameter; a prescribed
amplitude is reached by a secant iteration on ``q_c`` (warm started). Spectral (FFT) kernel
and quadratures on a uniform grid in ``Phi``. It shares nothing with solver 1 but the physics.

Accuracy (verified by the test-suite, ``tests/test_soliton.py``)
----------------------------------------------------------------
* Babenko: Petviashvili increment < 1e-15, residual of the Babenko equation <= 1e-12 (1e-13
  typically); the grid (2^12 .. 2^16 points) is doubled, warm-started by spectral
  interpolation, until the top quarter of the spectrum is below 1e-14 of its peak.
* The two solvers agree on ``F`` to < 1e-13 from a/h = 0.1 to 0.8 (Tanaka with 8192 points up
  to 0.6, 16384 at 0.7-0.75, 32768 at 0.8; its uniform grid loses accuracy as the crest
  sharpens: 3e-6 at 0.80 with 8192 points), and on the profile to 1e-11 a; Tanaka's mass
  satisfies the identity ``(F^2 - 1) M = 3 V`` (which it does not use) to 1e-11.
* ``F^2`` minus Grimshaw's series is ``c4 eps^4`` with ``c4 ~ -0.034`` down to eps = 1e-3
  (at 1e-3 the difference is 3.4e-14): the exact wave is right to round-off at small eps too.
* Interior field: on the surface it reproduces the surface formula to 1e-13 (a/h <= 0.6),
  its depth average is the mass flux ``F eta/(1 + eta)`` to 1e-15, under the crest and on
  the bed it matches Tanaka's independent analytic continuation to 1e-13 (7e-13 at 0.75).
  The series is truncated where the spectrum reaches round-off (|e_k| < 2e-15 max|e_k|).
* :meth:`BabenkoSolution.fine_surface` (spectral interpolation to 4x the grid) feeds quintic
  splines whose error between nodes is ~5e-15 h (on the raw grid it would be ~5e-11 h).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.interpolate import make_interp_spline
from scipy.optimize import brentq

__all__ = [
    "tail_decay_rate",
    "BabenkoSolution",
    "TanakaSolution",
    "solve_babenko",
    "solve_tanaka",
    "grimshaw_froude2",
]

#: largest a/h accepted by the exact solvers (96 % of the highest solitary wave a/h ~ 0.8332)
EXACT_MAX_AMPLITUDE = 0.80


def grimshaw_froude2(eps: float) -> float:
    """Third-order ``F^2 = 1 + eps - eps^2/20 - 3 eps^3/70`` (Grimshaw 1971 / Fenton 1972)."""
    return 1.0 + eps - eps**2 / 20.0 - 3.0 * eps**3 / 70.0


def tail_decay_rate(froude2: float) -> float:
    """Decay rate ``kappa`` (1/h) of the exact wave's tails, ``eta ~ exp(-kappa |x|/h)``.

    Root in (0, pi/2) of ``tan(kappa) = F^2 kappa`` (linearised Euler equations about the
    uniform flow at the supercritical speed ``F``).
    """
    if not froude2 > 1.0:
        raise ValueError(f"froude2 must be > 1 (supercritical), got {froude2}")
    return brentq(lambda k: math.sin(k) - froude2 * k * math.cos(k), 1e-14, 0.5 * math.pi - 1e-14,
                  xtol=1e-16, rtol=1e-15)


def _even_antiderivative_spectral(f_hat_r, k, n):
    """Periodic antiderivative (mean-free part) of a zero-mean function from its rfft."""
    ik = np.zeros_like(f_hat_r)
    ik[1:] = f_hat_r[1:] / (1j * k[1:])
    return np.fft.irfft(ik, n=n)


# ====================================================================================
# Solver 1: Babenko / Petviashvili
# ====================================================================================
@dataclass(frozen=True, eq=False)
class BabenkoSolution:
    """Converged Babenko solution (dimensionless, ``g = h = 1``)."""

    eps: float  #: amplitude a/h
    froude: float  #: F = c / sqrt(g h)
    kappa: float  #: tail decay rate (1/h)
    half_length: float  #: L, half-length of the periodic conformal domain (h)
    n: int  #: number of grid points
    xi: np.ndarray  #: conformal abscissa on the surface, crest at xi = 0
    eta: np.ndarray  #: surface elevation at xi
    x: np.ndarray  #: physical abscissa of the surface points
    x_xi: np.ndarray  #: dx/dxi = 1 + C(eta)
    eta_xi: np.ndarray  #: d eta / d xi
    iterations: int
    increment: float  #: last Petviashvili increment (max norm)
    residual: float  #: max |Babenko residual|
    spectral_tail: float  #: max |eta_hat| over the top quarter of the spectrum / max |eta_hat|
    mean: float  #: grid mean of eta
    modes: np.ndarray = field(repr=False)  #: e_k (real cosine half-amplitudes), k = 1..
    wavenumbers: np.ndarray = field(repr=False)

    # --- surface quantities ----------------------------------------------------------
    @property
    def surface_u(self) -> np.ndarray:
        """Horizontal velocity on the surface (lab frame, fluid at rest far away)."""
        J = self.x_xi**2 + self.eta_xi**2
        return self.froude * (1.0 - self.x_xi / J)

    @property
    def surface_v(self) -> np.ndarray:
        """Vertical velocity on the surface (lab frame)."""
        J = self.x_xi**2 + self.eta_xi**2
        return -self.froude * self.eta_xi / J

    @property
    def eta_x(self) -> np.ndarray:
        """Surface slope d eta / dx at the grid points."""
        return self.eta_xi / self.x_xi

    @property
    def dxi(self) -> float:
        return 2.0 * self.half_length / self.n

    @property
    def mass(self) -> float:
        """Excess mass ``int eta dx`` (h^2) -- spectrally exact trapezoidal rule."""
        return float(np.sum(self.eta * self.x_xi) * self.dxi)

    @property
    def potential_energy(self) -> float:
        """``V = 1/2 int eta^2 dx`` (rho g h^3)."""
        return float(0.5 * np.sum(self.eta**2 * self.x_xi) * self.dxi)

    def cumulative_volume(self) -> np.ndarray:
        """``Q(xi) = int_0^x(xi) eta dx`` at the grid points (odd in xi)."""
        q = self.eta * self.x_xi
        n, L = self.n, self.half_length
        k = np.fft.rfftfreq(n, d=2 * L / n) * 2 * np.pi
        qm = q.mean()
        qh = np.fft.rfft(q - qm)
        Q = qm * self.xi + _even_antiderivative_spectral(qh, k, n)
        return Q - Q[n // 2]

    def fine_surface(self, factor: int = 4):
        """Surface on a ``factor`` times finer conformal grid (exact spectral interpolation).

        Returns ``(x, eta, eta_x, Q)`` with ``Q = int_0^x eta dx``; used to build splines whose
        interpolation error (~dxi^6) is then at round-off.
        """
        n, L = self.n, self.half_length
        nf = factor * n
        kf = np.fft.rfftfreq(nf, d=2 * L / nf) * 2 * np.pi
        xi_f = (np.arange(nf) - nf // 2) * (2 * L / nf)
        # spectrum about the grid origin (index 0 <-> xi = 0 after ifftshift)
        eh = np.fft.rfft(np.fft.ifftshift(self.eta))
        ehf = np.zeros(nf // 2 + 1, dtype=complex)
        ehf[: eh.size] = eh * factor
        ehf[eh.size - 1] *= 0.5  # split the old Nyquist mode
        C = np.ones_like(kf)
        C[1:] = kf[1:] / np.tanh(kf[1:])

        def grid(hat):
            return np.fft.fftshift(np.fft.irfft(hat, n=nf))

        eta = grid(ehf)
        x_xi = 1.0 + grid(C * ehf)
        eta_xi = grid(1j * kf * ehf)
        xper = np.zeros_like(ehf)
        xper[1:] = -1j * ehf[1:] / np.tanh(kf[1:])
        x = (1.0 + self.mean) * xi_f + grid(xper)
        q = eta * x_xi
        qm = q.mean()
        qh = np.fft.rfft(np.fft.ifftshift(q - qm))
        Qh = np.zeros_like(qh)
        Qh[1:] = qh[1:] / (1j * kf[1:])
        Q = qm * xi_f + grid(Qh)
        Q -= Q[nf // 2]
        return x, eta, eta_xi / x_xi, Q

    # --- conformal map and interior field ---------------------------------------------
    def _truncated(self, tol: float = 2e-15):
        """Modes above the round-off floor of the spectrum (|e_k| > tol max|e|)."""
        e, k = self.modes, self.wavenumbers
        A = 2.0 / (-np.expm1(-2.0 * k))
        keep = np.nonzero(np.abs(e) > tol * np.abs(e).max())[0]
        kmax = keep.max() + 1 if keep.size else 1
        return e[:kmax], k[:kmax], A[:kmax]

    def map(self, zeta):
        """Conformal map ``z(zeta)`` and derivative ``z'(zeta)``, ``-1 <= Im zeta <= 0``."""
        zeta = np.asarray(zeta, dtype=complex)
        e, k, A = self._trunc
        m = self.mean
        shape = zeta.shape
        zf = zeta.ravel()
        z = np.empty_like(zf)
        dz = np.empty_like(zf)
        chunk = max(1, 1_000_000 // max(1, k.size))
        ea = e * A
        # one complex GEMM per chunk: [em | ep] @ [[ea, ea k], [-ea, ea k]]
        W = np.zeros((2 * k.size, 2), dtype=complex)
        W[: k.size, 0], W[k.size:, 0] = ea, -ea
        W[: k.size, 1] = W[k.size:, 1] = ea * k
        dk = float(k[0])  # k_j = (j + 1) dk: powers by cumulative products (error ~ j ulp)
        for i0 in range(0, zf.size, chunk):
            zc = zf[i0:i0 + chunk, None]
            E = np.empty((zc.shape[0], 2 * k.size), dtype=complex)
            E[:, : k.size] = np.exp(-1j * dk * zc)
            E[:, k.size:] = np.exp(1j * dk * zc - 2.0 * dk)
            np.cumprod(E[:, : k.size], axis=1, out=E[:, : k.size])  # exp(-i k zeta), <= 1
            np.cumprod(E[:, k.size:], axis=1, out=E[:, k.size:])  # exp(i k zeta - 2k), <= e^-k
            r = E @ W
            z[i0:i0 + chunk] = (1 + m) * zf[i0:i0 + chunk] + 1j * m + 1j * r[:, 0]
            dz[i0:i0 + chunk] = (1 + m) + r[:, 1]
        return z.reshape(shape), dz.reshape(shape)

    def _cached(self, key, make):
        """``make()``, computed once and kept under ``key`` (the instance is frozen: set past its guard)."""
        value = self.__dict__.get(key)
        if value is None:
            value = make()
            object.__setattr__(self, key, value)
        return value

    @property
    def _trunc(self):
        return self._cached("_trunc_cache", self._truncated)

    @property
    def _xi_of_x(self):
        return self._cached("_xi_of_x_cache", lambda: make_interp_spline(self.x, self.xi, k=5))  # initial guess only

    @property
    def _eta_of_x(self):
        def spline():
            xf, ef, _, _ = self.fine_surface(4)  # round-off-level interpolation
            return make_interp_spline(xf, ef, k=5)
        return self._cached("_eta_of_x_cache", spline)

    def inverse_map(self, x, y, tol: float = 1e-14, maxiter: int = 30):
        """``zeta`` with ``z(zeta) = x + i y`` (y from the still-water level, bed at -1).

        Points above the free surface are moved down onto it (``y -> eta(x)``).
        """
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        x, y = np.broadcast_arrays(x, y)
        xl = self.x[0] + 1e-9
        xr = self.x[-1] - 1e-9
        xc = np.clip(x, xl, xr)
        # far outside the domain the wave is below round-off: the map is the identity there
        etas = self._eta_of_x(xc)
        ys = np.minimum(y, etas)
        xi0 = self._xi_of_x(xc) + (x - xc)
        beta0 = (ys + 1.0) / (1.0 + etas) - 1.0
        zeta = (xi0 + 1j * beta0).ravel()
        target = (x + 1j * ys).ravel()
        active = np.arange(zeta.size)
        for _ in range(maxiter):
            z, dz = self.map(zeta[active])
            step = (z - target[active]) / dz
            zn = zeta[active] - step
            zeta[active] = zn.real + 1j * np.clip(zn.imag, -1.0, 0.0)
            # quadratic convergence: a step below 1e-8 leaves an error ~1e-16 after it
            active = active[np.abs(step) > max(tol, 1e-8) * (1.0 + np.abs(zn))]
            if active.size == 0:
                break
        return zeta.reshape(x.shape)

    def _inside(self, x):
        """Points inside the computed window; outside it the wave is below 1e-17 a and the
        flow is at rest (the periodic series must not be evaluated there)."""
        return (x > self.x[0]) & (x < self.x[-1])

    def velocity(self, x, y):
        """Velocity ``(u, v)`` (units of sqrt(g h)) at ``(x, y)`` (y from still water)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        shape = x.shape
        x, y = x.ravel(), y.ravel()
        u = np.zeros(x.size)
        v = np.zeros(x.size)
        m = self._inside(x)
        if np.any(m):
            zeta = self.inverse_map(x[m], y[m])
            _, dz = self.map(zeta)
            w = self.froude - self.froude / dz
            u[m], v[m] = w.real, -w.imag
        return u.reshape(shape), v.reshape(shape)

    def pressure(self, x, y):
        """Pressure (units rho g h, gauge) from the steady Bernoulli law in the wave frame;
        points above the surface are evaluated on it."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        shape = x.shape
        x, y = x.ravel(), y.ravel()
        p = -np.minimum(y, 0.0)  # hydrostatic outside the window
        m = self._inside(x)
        if np.any(m):
            zeta = self.inverse_map(x[m], y[m])
            z, dz = self.map(zeta)
            p[m] = 0.5 * self.froude**2 * (1.0 - 1.0 / np.abs(dz) ** 2) - z.imag
        return p.reshape(shape)


def _babenko_iterate(eps, n, half_length, eta0=None, tol=1e-15, maxiter=20000):
    dxi = 2.0 * half_length / n
    xi = (np.arange(n) - n // 2) * dxi
    k = np.fft.rfftfreq(n, d=dxi) * 2.0 * np.pi
    C = np.ones_like(k)
    C[1:] = k[1:] / np.tanh(k[1:])
    if eta0 is None:
        kap = tail_decay_rate(grimshaw_froude2(eps))
        eta = eps / np.cosh(0.5 * kap * xi) ** 2
    else:
        eta = eta0
    inc = np.inf
    it = 0
    for it in range(1, maxiter + 1):
        eh = np.fft.rfft(eta)
        Ceta = np.fft.irfft(C * eh, n=n)
        M0 = np.sum(eta * (1.0 + Ceta))
        V0 = 0.5 * np.sum(eta**2 * (1.0 + Ceta))
        F2 = 1.0 + 3.0 * V0 / M0
        Lop = F2 * C - 1.0
        Nh = 0.5 * C * np.fft.rfft(eta**2) + np.fft.rfft(eta * Ceta)
        # Parseval with rfft weights (interior modes count twice)
        wgt = np.full(k.size, 2.0)
        wgt[0] = 1.0
        if n % 2 == 0:
            wgt[-1] = 1.0
        s1 = np.sum(wgt * (np.conj(eh) * Lop * eh).real)
        s2 = np.sum(wgt * (np.conj(eh) * Nh).real)
        new = np.fft.irfft((s1 / s2) ** 2 * Nh / Lop, n=n)
        new *= eps / new[n // 2]
        inc = float(np.max(np.abs(new - eta)))
        eta = new
        if inc < tol:
            break
    return eta, F2, xi, k, C, it, inc


@lru_cache(maxsize=64)
def solve_babenko(eps: float, n: int | None = None, tol: float = 1e-15) -> BabenkoSolution:
    """Exact solitary wave of amplitude ``eps = a/h`` by the Babenko-Petviashvili method.

    ``n`` (grid points, power of two) is chosen automatically when None: 2^12 (2^13 above
    a/h = 0.6, 2^14 above 0.72), then doubled -- warm-started by spectral interpolation --
    until the top quarter of the spectrum is below 1e-14 of its peak (at most 2^16).
    Cached (lru_cache): call with the same arguments to reuse a solution.
    """
    eps = float(eps)
    if not (0.0 < eps <= EXACT_MAX_AMPLITUDE):
        raise ValueError(f"eps (a/h) must be in (0, {EXACT_MAX_AMPLITUDE}], got {eps}")
    F2_guess = grimshaw_froude2(eps)
    # a smaller guess of F^2 gives a smaller kappa, hence a (safely) longer domain
    kap_guess = tail_decay_rate(F2_guess)
    half_length = 17.0 * math.log(10.0) / kap_guess
    auto = n is None
    n_try = n if n is not None else 4096
    if auto and eps > 0.6:
        n_try = 8192
    if auto and eps > 0.72:
        n_try = 16384
    eta0 = None
    while True:
        eta, F2, xi, k, C, it, inc = _babenko_iterate(eps, n_try, half_length, eta0=eta0, tol=tol)
        eh = np.fft.rfft(eta)
        spec = np.abs(eh)
        tail = float(spec[(3 * spec.size) // 4:].max() / spec.max())
        if not auto or tail < 1e-14 or n_try >= 2**16:
            break
        # refine: spectral interpolation of the current solution onto twice as many points
        n_try *= 2
        eta0 = _regrid(eta, n_try)
    n_final = n_try
    eh = np.fft.rfft(eta)
    Ceta = np.fft.irfft(C * eh, n=n_final)
    eta_xi = np.fft.irfft(1j * k * eh, n=n_final)
    lhs = np.fft.irfft((F2 * C - 1.0) * eh, n=n_final)
    rhs = 0.5 * np.fft.irfft(C * np.fft.rfft(eta**2), n=n_final) + eta * Ceta
    res = float(np.max(np.abs(lhs - rhs)))
    m = float(eta.mean())
    xper = np.concatenate(([0.0], -1j * eh[1:] / np.tanh(k[1:])))
    x = (1.0 + m) * xi + np.fft.irfft(xper, n=n_final)
    # cosine coefficients about xi = 0 (grid origin at index n/2)
    phase = np.exp(-1j * k * xi[0])
    e = (eh * phase / n_final).real[1:]
    if n_final % 2 == 0:
        e = e[:-1]  # drop the Nyquist mode (round-off level)
    spec = np.abs(eh)
    return BabenkoSolution(
        eps=eps,
        froude=math.sqrt(F2),
        kappa=tail_decay_rate(F2),
        half_length=half_length,
        n=n_final,
        xi=xi,
        eta=eta,
        x=x,
        x_xi=1.0 + Ceta,
        eta_xi=eta_xi,
        iterations=it,
        increment=inc,
        residual=res,
        spectral_tail=float(spec[(3 * spec.size) // 4:].max() / spec.max()),
        mean=m,
        modes=e,
        wavenumbers=k[1: 1 + e.size],
    )


def _regrid(eta, n_new):
    """Spectral interpolation of a periodic grid function (origin at index n/2) to n_new points."""
    n = eta.size
    eh = np.fft.rfft(np.fft.ifftshift(eta))  # origin moved to index 0
    out = np.zeros(n_new // 2 + 1, dtype=complex)
    out[: eh.size] = eh
    if n % 2 == 0:
        out[eh.size - 1] *= 0.5
    return np.fft.fftshift(np.fft.irfft(out, n=n_new) * (n_new / n))


# ====================================================================================
# Solver 2: Tanaka-type hodograph iteration
# ====================================================================================
@dataclass(frozen=True, eq=False)
class TanakaSolution:
    """Converged Tanaka-type solution (dimensionless, ``g = h = 1``, wave toward +x)."""

    q_crest: float  #: crest speed in the wave frame / c
    eps: float  #: amplitude a/h from the surface geometry
    eps_bernoulli: float  #: amplitude from the crest Bernoulli relation omega F^2 / 2
    froude: float
    n: int
    half_length: float
    phi: np.ndarray = field(repr=False)  #: potential grid (units c h), wave-frame, crest at 0
    tau: np.ndarray = field(repr=False)  #: ln q on the surface
    theta: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)  #: lab abscissa of the surface points (wave toward +x)
    eta: np.ndarray = field(repr=False)
    iterations: int = 0
    increment: float = 0.0

    @property
    def surface_u(self) -> np.ndarray:
        q = np.exp(self.tau)
        return self.froude * (1.0 - q * np.cos(self.theta))

    @property
    def surface_v(self) -> np.ndarray:
        q = np.exp(self.tau)
        return self.froude * q * np.sin(self.theta)

    def _tau_cos_coeffs(self):
        n = self.n
        k = np.fft.rfftfreq(n, d=2 * self.half_length / n) * 2 * np.pi
        th = np.fft.rfft(self.tau) / n * np.exp(-1j * k * self.phi[0])
        c = 2.0 * th.real
        c[0] *= 0.5
        if n % 2 == 0:
            c = c[:-1]
            k = k[:-1]
        return c, k

    def crest_line(self, n_gauss: int = 64):
        """Velocity under the crest: heights y (from still water) and lab u there.

        On the symmetry line ``W = i Psi``: ``Omega = sum tau_k cosh(k Psi)/cosh(k)`` (real, the
        velocity is horizontal) and ``y + 1 = int_0^Psi exp(-Omega) dPsi`` (Gauss-Legendre).
        """
        c, k = self._tau_cos_coeffs()
        keep = np.abs(c) > 1e-18
        c, k = c[keep], k[keep]
        xg, wg = np.polynomial.legendre.leggauss(n_gauss)

        def omega(psi):
            psi = np.atleast_1d(psi)
            return (c[None, :] * np.exp(k[None, :] * (psi[:, None] - 1.0))
                    * (1.0 + np.exp(-2.0 * k[None, :] * psi[:, None]))
                    / (1.0 + np.exp(-2.0 * k[None, :]))).sum(axis=1)

        psis = np.linspace(0.0, 1.0, 21)
        ys = np.empty_like(psis)
        for j, p in enumerate(psis):
            if p == 0:
                ys[j] = 0.0
                continue
            pts = 0.5 * p * (xg + 1.0)
            ys[j] = 0.5 * p * np.sum(wg * np.exp(-omega(pts)))
        q = np.exp(omega(psis))
        return ys - 1.0, self.froude * (1.0 - q)

    def bed_line(self):
        """Bed velocity: abscissae x (lab, wave toward +x) and lab u on the bed ``Psi = 0``."""
        c, k = self._tau_cos_coeffs()
        n = self.n
        # Omega(Phi, 0) = sum c_k cos(k Phi)/cosh(k), sampled on the grid
        ob = np.fft.irfft(self._cos_to_rfft(c / np.cosh(k), k), n=n)
        g = np.exp(-ob)  # dx/dPhi on the bed (wave frame, flow toward +x)
        kk = np.fft.rfftfreq(n, d=2 * self.half_length / n) * 2 * np.pi
        gm = g.mean()
        xb = gm * self.phi + _even_antiderivative_spectral(np.fft.rfft(g - gm), kk, n)
        xb -= xb[n // 2]
        return -xb, self.froude * (1.0 - np.exp(ob))

    def _cos_to_rfft(self, c, k):
        n = self.n
        out = np.zeros(n // 2 + 1, dtype=complex)
        coef = 0.5 * c.copy()
        coef[0] = c[0]
        out[: coef.size] = coef * n * np.exp(1j * k * self.phi[0])
        return out


def _tanaka_fixed_qc(qc, n, half_length, tau0=None, tol=1e-14, maxiter=20000):
    d = 2.0 * half_length / n
    phi = (np.arange(n) - n // 2) * d
    k = np.fft.rfftfreq(n, d=d) * 2.0 * np.pi
    T = np.tanh(k)
    i0 = n // 2
    om = 1.0 - qc * qc
    if tau0 is None:
        tau = math.log(qc) / np.cosh(math.sqrt(3.0 * om / 8.0) * phi) ** 2
    else:
        tau = tau0
    F2 = 1.0 + 0.5 * om
    inc = np.inf
    it = 0
    for it in range(1, maxiter + 1):
        th = np.fft.irfft(-1j * T * np.fft.rfft(tau), n=n)
        S = _even_antiderivative_spectral(np.fft.rfft(np.sin(th)), k, n)
        S = S - S[i0]  # int_0^Phi sin(theta); even, S[0] = int_0^L
        F2new = 3.0 * S[0] / (qc**3 - 1.0)
        tau_new = np.log(qc**3 - (3.0 / F2new) * S) / 3.0
        inc = max(float(np.max(np.abs(tau_new - tau))), abs(F2new - F2))
        tau, F2 = tau_new, F2new
        if inc < tol:
            break
    th = np.fft.irfft(-1j * T * np.fft.rfft(tau), n=n)
    return phi, k, tau, th, F2, it, inc


def _tanaka_geometry(phi, k, tau, th, n):
    q = np.exp(tau)
    i0 = n // 2
    Y = _even_antiderivative_spectral(np.fft.rfft(np.sin(th) / q), k, n)  # sin/q is odd
    eta = Y - Y[0]  # the far field (domain edge) is the still-water level
    gx = np.cos(th) / q
    gm = gx.mean()
    X = gm * phi + _even_antiderivative_spectral(np.fft.rfft(gx - gm), k, n)
    X -= X[i0]
    return -X, eta  # mirror: wave travelling toward +x


@lru_cache(maxsize=64)
def solve_tanaka(eps: float | None = None, q_crest: float | None = None, n: int = 8192,
                 tol: float = 1e-14) -> TanakaSolution:
    """Exact solitary wave by the Tanaka-type iteration, for ``q_crest`` or amplitude ``eps``.

    Give exactly one of ``q_crest`` (crest speed in the wave frame over c, in (0, 1)) or
    ``eps`` (a/h, in (0, 0.8]); with ``eps`` a secant iteration on ``q_crest`` matches the
    amplitude to 1e-13. Cached (lru_cache).
    """
    if (eps is None) == (q_crest is None):
        raise ValueError("give exactly one of eps (a/h) and q_crest")
    if q_crest is not None:
        q_crest = float(q_crest)
        if not 0.0 < q_crest < 1.0:
            raise ValueError(f"q_crest must be in (0, 1), got {q_crest}")
        om = 1.0 - q_crest**2
        eps_est = 0.5 * om * (1.0 + 0.5 * om)
        kap = tail_decay_rate(1.0 + eps_est)
        L = 17.0 * math.log(10.0) / kap
        phi, k, tau, th, F2, it, inc = _tanaka_fixed_qc(q_crest, n, L, tol=tol)
        xs, eta = _tanaka_geometry(phi, k, tau, th, n)
        return TanakaSolution(q_crest=q_crest, eps=float(eta[n // 2]), eps_bernoulli=0.5 * om * F2,
                              froude=math.sqrt(F2), n=n, half_length=L, phi=phi, tau=tau, theta=th,
                              x=xs, eta=eta, iterations=it, increment=inc)
    eps = float(eps)
    if not (0.0 < eps <= EXACT_MAX_AMPLITUDE):
        raise ValueError(f"eps (a/h) must be in (0, {EXACT_MAX_AMPLITUDE}], got {eps}")
    F2g = grimshaw_froude2(eps)
    L = 17.0 * math.log(10.0) / tail_decay_rate(F2g)

    def amp(qc, tau0):
        phi, k, tau, th, F2, it, inc = _tanaka_fixed_qc(qc, n, L, tau0=tau0, tol=tol)
        return 0.5 * (1.0 - qc * qc) * F2, (phi, k, tau, th, F2, it, inc)

    q0 = math.sqrt(max(1.0 - 2.0 * eps / F2g, 1e-6))
    q1 = math.sqrt(max(1.0 - 2.0 * eps / (1.0 + eps), 1e-6))
    if abs(q1 - q0) < 1e-6:
        q1 = q0 * (1 - 1e-4)
    a0, s0 = amp(q0, None)
    a1, s1 = amp(q1, s0[2])
    total_it = s0[5] + s1[5]
    for _ in range(40):
        if abs(a1 - eps) < 1e-13 or a1 == a0:
            break
        q2 = q1 - (a1 - eps) * (q1 - q0) / (a1 - a0)
        q2 = min(max(q2, 1e-3), 1 - 1e-9)
        q0, a0, s0 = q1, a1, s1
        q1 = q2
        a1, s1 = amp(q1, s0[2])
        total_it += s1[5]
    phi, k, tau, th, F2, it, inc = s1
    xs, eta = _tanaka_geometry(phi, k, tau, th, n)
    return TanakaSolution(q_crest=q1, eps=float(eta[n // 2]), eps_bernoulli=a1,
                          froude=math.sqrt(F2), n=n, half_length=L, phi=phi, tau=tau, theta=th, x=xs, eta=eta,
                          iterations=total_it, increment=inc)
