"""Smoothing kernels (sphbench.core.kernels): normalisation, gradient, support, F(0), lattice partition of unity."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from sphbench.core.kernels import (GAUSSIAN, WENDLAND, Kernel, exp_negative, gradient_constants, gradient_factor, kernel_f,
                                   kernel_w, support_factor)

NAMES = ("gaussian", "wendland")
EPS_VALUES = (0.013, 0.7, 2.5)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("eps", EPS_VALUES)
def test_kernel_integrates_to_one_polar(name, eps):
    """2 pi int_0^R W(r) r dr = 1.

    W is a polynomial (Wendland) or exp (Gaussian) on [0, R] with R the support, so adaptive Gauss-Kronrod
    converges to ~1e-14; the tolerance 1e-10 is far above the quadrature error and far below any plausible
    normalisation slip (dropping the truncation constant 10 exp(-9) of the Gaussian changes the integral by
    1.2e-3; a wrong power of eps by orders of magnitude).
    """
    k = Kernel(name)
    support = k.support(eps)
    value, err = quad(lambda r: 2.0 * math.pi * r * float(k.w(r, eps)), 0.0, support, epsabs=1e-14,
                      epsrel=1e-13, limit=200)
    assert err < 1e-11
    assert value == pytest.approx(1.0, abs=1e-10)


@pytest.mark.parametrize("name", NAMES)
def test_kernel_integrates_to_one_cartesian(name):
    """Midpoint rule on a fine Cartesian grid (spacing eps/200), offset so no node sits on the centre.

    For a function with continuous derivatives this rule converges like h^2 or faster; with h = eps/200
    the residual is < 1e-6 (W is C^2 for Wendland; for the truncated Gaussian the kink at the support of
    height ~exp(-9)/eps^3 contributes < 1e-7). Tolerance 1e-6.
    """
    k = Kernel(name)
    eps = 0.3
    support = k.support(eps)
    h = eps / 200.0
    n = int(math.ceil(support / h)) + 1
    c = (np.arange(-n, n) + 0.5) * h + 0.123 * h
    X, Y = np.meshgrid(c, c)
    total = float(k.w(np.hypot(X, Y), eps).sum() * h * h)
    assert total == pytest.approx(1.0, abs=1e-6)


def _grid_offsets(support, n=25):
    """Offsets (dx, dy) inside the support, away from r = 0 and from the support edge."""
    rng = np.random.default_rng(5)
    r = rng.uniform(0.05, 0.97, n) * support
    th = rng.uniform(0.0, 2.0 * math.pi, n)
    return r * np.cos(th), r * np.sin(th)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("eps", (0.05, 1.0))
def test_gradient_matches_central_differences(name, eps):
    """Kernel.gradient == central finite differences of Kernel.w (step h = 1e-5 eps).

    Truncation error h^2/6 |W'''| ~ 2e-11 |W| / eps and round-off ~ 1e-16 |W| / h ~ 1e-11 |W| / eps;
    compared against the gradient scale max|grad W| ~ |W(0)| / eps, an absolute tolerance of 1e-7 of that
    scale is safe and still 10^5 times below a wrong factor (e.g. the thesis's -2x/eps^2 W form of the
    Gaussian gradient is off by 2 exp(-9)/eps^2 ~ 2e-4 relative).
    """
    k = Kernel(name)
    dx, dy = _grid_offsets(k.support(eps))
    h = 1e-5 * eps
    fd_x = (k.w(np.hypot(dx + h, dy), eps) - k.w(np.hypot(dx - h, dy), eps)) / (2 * h)
    fd_y = (k.w(np.hypot(dx, dy + h), eps) - k.w(np.hypot(dx, dy - h), eps)) / (2 * h)
    gx, gy = k.gradient(dx, dy, eps)
    scale = float(k.w(0.0, eps)) / eps
    np.testing.assert_allclose(gx, fd_x, rtol=1e-6, atol=1e-7 * scale)
    np.testing.assert_allclose(gy, fd_y, rtol=1e-6, atol=1e-7 * scale)
    # the gradient w.r.t. x_i points from i towards j: opposite to (dx, dy) = x_i - x_j
    assert np.all(gx * dx + gy * dy < 0.0)


@pytest.mark.parametrize("name", NAMES)
def test_gradient_closed_form(name):
    """Closed forms: the Gaussian gradient is the true one, not -2 x / eps^2 W (they differ by the truncation
    constant); Wendland's is -10 beta (2 - q)^3 q / eps^3."""
    k = Kernel(name)
    eps = 1.0
    r = np.array([0.5, 1.0, 2.0])
    gx, _ = k.gradient(r, np.zeros_like(r), eps)
    if name == "gaussian":
        thesis = -2.0 * r / eps**2 * k.w(r, eps)
        # true gradient = thesis form - 2 r / eps^2 * exp(-9) * norm / eps^2: strictly more negative
        assert np.all(gx < thesis)
        np.testing.assert_allclose(gx - thesis, -2.0 * r * math.exp(-9.0) / (math.pi * (1 - 10 * math.exp(-9.0))),
                                   rtol=1e-9)
    else:
        q = r / eps
        expected = -10.0 * 7.0 / (64.0 * math.pi) * (2 - q) ** 3 * q / eps**3
        np.testing.assert_allclose(gx, expected, rtol=1e-12)


def test_exp_negative_is_within_three_ulp_of_libm():
    """The Gaussian's exp(-x) (a table times a Taylor polynomial) against libm's, over its range and beyond.

    Bar 3 ulp: the table entry is rounded once (0.5 ulp), the polynomial's evaluation a few roundings of terms
    below 1 (about 1 ulp), the product once more (0.5 ulp), and numpy's exp may be 0.5-1 ulp off the true
    value; the truncation is below 1e-19. A polynomial two degrees short is 185 ulp off (computed with numpy
    on these points) and fails; one degree short would add a truncation of up to 4.5e-17 (0.2-0.4 ulp) that
    this bar cannot see, and degree 7 is kept so that the truncation stays far below round-off."""
    x = np.concatenate((np.random.default_rng(7).uniform(0.0, 9.125, 200_000), np.arange(0, 585) / 64.0))
    ours = np.array([exp_negative(v) for v in x])
    ulp = np.abs(ours - np.exp(-x)) / np.spacing(np.exp(-x))
    assert ulp.max() <= 3.0
    beyond = np.array([9.125, 10.0, 50.0, 800.0])
    assert all(exp_negative(v) == math.exp(-v) for v in beyond)
    assert math.isnan(exp_negative(math.nan))


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("eps", EPS_VALUES)
def test_gradient_factor_is_the_closed_form(name, eps):
    """The pair loops' F(r) (``gradient_factor``, no division) against the closed forms written with q = r / eps.

    Bar: 1e-14 relative, plus Wendland's conditioning at the support's edge. The two forms differ by a few
    roundings in a product of under ten factors (a few 1e-16), and the Gaussian's exp argument of at most 9
    carries its rounding into F as 9 x 1e-16. Wendland's s = 2 - q loses the rounding of q (ulp(2) = 4.4e-16)
    relative to s, so cubed it allows 3 x 4.4e-16 / s more. A wrong normalisation, power of eps or kernel is
    off by orders of magnitude more."""
    kind = Kernel(name).kind
    r = np.linspace(0.0, support_factor(kind) * eps, 2001)[:-1]
    q = r / eps
    if kind == GAUSSIAN:
        closed = -2.0 * np.exp(-q * q) / (math.pi * (1.0 - 10.0 * math.exp(-9.0)) * eps**4)
        bar = np.full(r.size, 1e-14)
    else:
        closed = -10.0 * 7.0 / (64.0 * math.pi) * (2.0 - q) ** 3 / eps**4
        bar = 1e-14 + 3.0 * 4.5e-16 / (2.0 - q)
    constants = gradient_constants(eps, kind)
    fast = np.array([gradient_factor(rk * rk, rk, constants, kind) for rk in r])
    assert np.all(np.abs(fast - closed) <= bar * np.abs(closed))


@pytest.mark.parametrize("name,factor", (("gaussian", 3.0), ("wendland", 2.0)))
def test_zero_outside_support(name, factor):
    k = Kernel(name)
    eps = 0.37
    assert k.support_factor == factor
    assert k.support(eps) == pytest.approx(factor * eps)
    assert support_factor(k.kind) == factor
    # exactly at the support W is ~0 (factor * eps / eps may round to just below the factor: W ~ 1e-19 there)
    assert float(k.w(factor * eps, eps)) <= 1e-15 * float(k.w(0.0, eps))
    outside = factor * eps * np.array([1.0 + 1e-12, 1.0 + 1e-9, 1.01, 1.5, 10.0, 1e6])
    assert np.all(k.w(outside, eps) == 0.0)
    gx, gy = k.gradient(outside, 0.3 * outside, eps)
    assert np.all(gx == 0.0) and np.all(gy == 0.0)
    for r in outside:
        assert kernel_w(r, eps, k.kind) == 0.0
        assert kernel_f(r, eps, k.kind) == 0.0
    # ... and strictly positive / strictly decreasing just inside
    inside = factor * eps * np.array([0.0, 0.3, 0.9, 0.999])
    w_in = k.w(inside, eps)
    assert np.all(w_in > 0.0)
    assert np.all(np.diff(w_in) < 0.0)
    # continuity at the support edge: W -> 0 there
    # Gaussian: W(3 eps (1 - d)) ~ 18 d exp(-9) W(0) ~ 2e-12 W(0) for d = 1e-9; Wendland ~ d^4
    assert float(k.w(factor * eps * (1 - 1e-9), eps)) < 1e-10 * float(k.w(0.0, eps))


@pytest.mark.parametrize("name", NAMES)
def test_f_finite_at_zero(name):
    """F(0) = lim W'(r)/r = W''(0): finite, negative, and equal to the second derivative of W at 0."""
    k = Kernel(name)
    eps = 0.8
    f0 = kernel_f(0.0, eps, k.kind)
    assert math.isfinite(f0) and f0 < 0.0
    assert kernel_f(1e-12 * eps, eps, k.kind) == pytest.approx(f0, rel=1e-9)
    h = 1e-4 * eps
    w2 = 2.0 * (kernel_w(h, eps, k.kind) - kernel_w(0.0, eps, k.kind)) / (h * h)
    assert w2 == pytest.approx(f0, rel=1e-3)
    gx, gy = k.gradient(np.zeros(1), np.zeros(1), eps)
    assert gx[0] == 0.0 and gy[0] == 0.0


def test_gradient_accepts_scalars():
    k = Kernel("wendland")
    gx, gy = k.gradient(0.3, -0.2, 1.0)  # Kernel.w accepts scalars, so should the gradient
    ax, ay = k.gradient(np.array([0.3]), np.array([-0.2]), 1.0)
    assert float(gx) == pytest.approx(ax[0]) and float(gy) == pytest.approx(ay[0])


def test_kind_constants_and_bad_name():
    assert Kernel("gaussian").kind == GAUSSIAN
    assert Kernel("wendland").kind == WENDLAND
    with pytest.raises(ValueError, match="kernel must be one of"):
        Kernel("cubic")


# Lattice partition of unity: sum_j W(x - x_j) dx^2 on a square lattice with dx = eps / 1.33.
# By Poisson summation the error is the kernel's Fourier transform at the reciprocal lattice vectors 2 pi/dx.
# Gaussian: exp(-pi^2 eps^2/dx^2) ~ 3e-8 for the untruncated kernel; the truncation kink at q = 3
# (height ~exp(-9)) dominates and gives ~2e-5, so 1e-4 (~exp(-9)).
# Wendland C2: its transform decays only algebraically (k^-5 in 2D); at eps/dx = 1.33 the sum is off by up to ~0.9 %
# (known partition-of-unity error of Wendland at small eps/dx), so 1.5e-2.
LATTICE_TOL = {"gaussian": 1e-4, "wendland": 1.5e-2}


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("offset", ((0.0, 0.0), (0.5, 0.0), (0.5, 0.5), (0.23, 0.71)))
def test_lattice_sum_is_one(name, offset):
    k = Kernel(name)
    eps = 0.04
    dx = eps / 1.33
    n = np.arange(-12, 13) * dx
    X, Y = np.meshgrid(n, n)
    px, py = offset[0] * dx, offset[1] * dx
    total = float((k.w(np.hypot(px - X, py - Y), eps) * dx * dx).sum())
    assert total == pytest.approx(1.0, abs=LATTICE_TOL[name])
    # the gradient sum vanishes by symmetry at a lattice node and at the cell centre
    if offset in ((0.0, 0.0), (0.5, 0.5)):
        gx, gy = k.gradient(px - X, py - Y, eps)
        scale = float(np.abs(gx).sum()) * dx * dx
        assert abs(float(gx.sum()) * dx * dx) < 1e-12 * scale
        assert abs(float(gy.sum()) * dx * dx) < 1e-12 * scale
