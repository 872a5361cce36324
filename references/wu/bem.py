r"""Boundary-element kernels for the self-similar wedge-impact solver (:mod:`references.wu.jet`).

Laplace's equation in the quarter plane ``xi < 0, eta > 0`` of the similarity variables, with
mirror conditions ``dPhi/dxi = 0`` on the wall ``xi = 0`` and ``dPhi/deta = 0`` on the symmetry
line ``eta = 0``, is solved with the four-image Green's function

    G(z, z0) = sum_k ln|z - p_k(z0)|,   p_k in {z0, -conj(z0), conj(z0), -z0}   (z = xi + i eta),

so that only the rest of the boundary (free surface, jet cut, far arc) is discretised. Green's
identity for an interior point ``z0``, with ``sigma = dPhi/dn`` and ``n`` the outward normal, is

    2 pi Phi(z0) = sum over panels of  integral [Phi dG/dn - G sigma] ds.

It also holds on the wall and the symmetry line (two images coincide there and the wall is
interior to the four-fold domain), which is how the wall pressure is obtained.

Elements: straight panels, ``Phi`` linear between the two end nodes, ``sigma`` constant per
panel. All panel integrals are exact (closed forms through one complex logarithm per panel and
image). With the panel ``z = P1 + s t``, ``0 <= s <= L``, ``a = (P1 - z0)/t``, ``b = a + L`` and
``l = log(b/a)`` (principal branch; ``a + s`` runs on a horizontal line, so it is continuous):

* ``integral ln|z - z0| ds       = Re(b) ln|b| - Re(a) ln|a| - Im(a) Im(l) - L``
* ``integral dG/dn ds            = Im(l)``                       (``n = -i t``: domain on the left)
* ``integral (s/L) dG/dn ds      = -Im(a l) / L``
* ``d/dz0 of integral [Phi n/(z-z0) - sigma log(z-z0)] ds`` (the gradient) from
  ``integral ds/(a+s)^2 = 1/a - 1/b`` and ``integral s ds/(a+s)^2 = l - L/b``.

For a collocation point at the midpoint of its own panel the double-layer integrals take their
interior limits (``pi`` and ``pi/2``), so the collocation equations read ``2 pi Phi_i = ...``
like the interior ones. Collocation is at panel midpoints, never at corners.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["image_points", "influence", "evaluate", "panel_geometry"]

TWO_PI = 2.0 * np.pi


def image_points(z0: np.ndarray) -> tuple[np.ndarray, ...]:
    """The four images of ``z0`` used by the Green's function (the first is ``z0`` itself)."""
    z0 = np.asarray(z0, dtype=complex)
    return (z0, -np.conj(z0), np.conj(z0), -z0)


def panel_geometry(p1: np.ndarray, p2: np.ndarray):
    """Length, unit tangent (complex), outward normal ``-i t``, midpoint of straight panels."""
    d = p2 - p1
    length = np.abs(d)
    if np.any(length <= 0.0):
        raise ValueError("panel of zero length")
    t = d / length
    return length, t, -1j * t, 0.5 * (p1 + p2)


@nb.njit(cache=True)
def _image(x: float, y: float, k: int):
    if k == 0:
        return x, y
    if k == 1:
        return -x, y
    if k == 2:
        return x, -y
    return -x, -y


@nb.njit(cache=True, inline="always")
def _panel_integrals(px, py, x1, y1, tx, ty, lj):
    """Exact integrals over one straight panel (start (x1, y1), unit tangent (tx, ty), length lj) seen from
    (px, py), in the panel's frame: the point's abscissas xa, xb of the panel's ends and its offset y, the
    log distances la, lb to them, the subtended angle d0, the single layer s and the linear double layer d1."""
    dx = x1 - px
    dy = y1 - py
    xa = dx * tx + dy * ty
    y = dy * tx - dx * ty
    xb = xa + lj
    la = 0.5 * math.log(xa * xa + y * y)
    lb = 0.5 * math.log(xb * xb + y * y)
    d0 = math.atan2(-y * lj, xa * xb + y * y)
    s = xb * lb - xa * la - y * d0 - lj
    d1 = -(xa * d0 + y * (lb - la)) / lj
    return xa, y, xb, la, lb, d0, s, d1


@nb.njit(cache=True)
def _influence_kernel(zx, zy, p1x, p1y, tx, ty, length, self_panel, S, D0, D1):
    m = zx.size
    n = p1x.size
    for i in range(m):
        for k in range(4):
            px, py = _image(zx[i], zy[i], k)
            for j in range(n):
                lj = length[j]
                if k == 0 and self_panel[i] == j:
                    S[i, j] += lj * (math.log(0.5 * lj) - 1.0)
                    D0[i, j] += math.pi
                    D1[i, j] += 0.5 * math.pi
                    continue
                _, _, _, _, _, d0, s, d1 = _panel_integrals(px, py, p1x[j], p1y[j], tx[j], ty[j], lj)
                S[i, j] += s
                D0[i, j] += d0
                D1[i, j] += d1


@nb.njit(cache=True)
def _evaluate_kernel(zx, zy, p1x, p1y, tx, ty, length, phi1, phi2, sigma, want_grad, phi_out, grad_out):
    m = zx.size
    n = p1x.size
    for i in range(m):
        acc = 0.0
        gacc = 0.0 + 0.0j
        for k in range(4):
            px, py = _image(zx[i], zy[i], k)
            fp = 0.0 + 0.0j
            for j in range(n):
                lj = length[j]
                xa, y, xb, la, lb, d0, s, d1 = _panel_integrals(px, py, p1x[j], p1y[j], tx[j], ty[j], lj)
                acc += (d0 - d1) * phi1[j] + d1 * phi2[j] - s * sigma[j]
                if want_grad:
                    a = complex(xa, y)
                    b = complex(xb, y)
                    lr = complex(lb - la, d0)
                    slope = (phi2[j] - phi1[j]) / lj
                    dl = phi1[j] * (1.0 / a - 1.0 / b) + slope * (lr - lj / b)
                    fp += (-1j * dl + sigma[j] * lr) * complex(tx[j], -ty[j])
            g = fp.conjugate()
            if k == 0:
                gacc += g
            elif k == 1:
                gacc -= g.conjugate()
            elif k == 2:
                gacc += g.conjugate()
            else:
                gacc -= g
        phi_out[i] = acc / TWO_PI
        grad_out[i] = gacc / TWO_PI


def influence(zc: np.ndarray, p1: np.ndarray, p2: np.ndarray, self_panel: np.ndarray | None = None):
    """Influence matrices of all panels (with images) at the points ``zc``.

    Returns ``(S, D0, D1)``, each of shape ``(len(zc), n_panels)``: for panel ``j`` with nodal
    values ``Phi1, Phi2`` and flux ``sigma_j``, the contribution to ``2 pi Phi(zc_i)`` is
    ``(D0 - D1) Phi1 + D1 Phi2 - S sigma``. ``self_panel[i] = j`` marks that ``zc_i`` is the
    midpoint of panel ``j`` (interior limits used for the direct image), or ``-1``.
    """
    zc = np.ascontiguousarray(np.atleast_1d(np.asarray(zc, dtype=complex)))
    p1 = np.asarray(p1, dtype=complex)
    length, t, _, _ = panel_geometry(p1, np.asarray(p2, dtype=complex))
    if self_panel is None:
        self_panel = np.full(zc.size, -1, dtype=np.int64)
    S = np.zeros((zc.size, p1.size))
    D0 = np.zeros_like(S)
    D1 = np.zeros_like(S)
    _influence_kernel(zc.real.copy(), zc.imag.copy(), p1.real.copy(), p1.imag.copy(), t.real.copy(), t.imag.copy(),
                      length, np.asarray(self_panel, dtype=np.int64), S, D0, D1)
    return S, D0, D1


def evaluate(z0, p1, p2, phi1, phi2, sigma, *, gradient: bool = True):
    """Potential (and gradient) at interior points ``z0`` from a boundary solution.

    ``phi1, phi2`` are the nodal values at the start and end of each panel, ``sigma`` the
    panel fluxes. Returns ``Phi`` (real array) and, if ``gradient``, ``grad Phi`` as a complex
    array ``Phi_xi + i Phi_eta``. Points must not lie on a panel.
    """
    z0 = np.atleast_1d(np.asarray(z0, dtype=complex)).ravel()
    p1 = np.asarray(p1, dtype=complex)
    length, t, _, _ = panel_geometry(p1, np.asarray(p2, dtype=complex))
    phi = np.empty(z0.size)
    grad = np.zeros(z0.size, dtype=complex)
    _evaluate_kernel(z0.real.copy(), z0.imag.copy(), p1.real.copy(), p1.imag.copy(), t.real.copy(), t.imag.copy(),
                     length, np.asarray(phi1, float), np.asarray(phi2, float), np.asarray(sigma, float), bool(gradient),
                     phi, grad)
    if gradient:
        return phi, grad
    return phi


@nb.njit(cache=True)
def _gradient_kernel(zx, zy, p1, p2, self_panel, gs, gd0, gd1):
    """Gradients of the influence coefficients with respect to the collocation point (0),
    the panel start (1) and the panel end (2), as complex vectors ``d/dx + i d/dy``.

    ``gs``, ``gd0``, ``gd1`` have shape ``(3, m, n)``. Self-panel entries (direct image) carry
    the total derivative of their interior-limit values for a point kept at the midpoint.
    """
    m = zx.size
    n = p1.size
    for i in range(m):
        z0 = complex(zx[i], zy[i])
        for k in range(4):
            if k == 0:
                p = z0
            elif k == 1:
                p = complex(-z0.real, z0.imag)
            elif k == 2:
                p = complex(z0.real, -z0.imag)
            else:
                p = -z0
            for j in range(n):
                d = p2[j] - p1[j]
                lj = abs(d)
                t = d / lj
                if k == 0 and self_panel[i] == j:
                    lg = math.log(0.5 * lj)
                    gs[1, i, j] += -t * lg
                    gs[2, i, j] += t * lg
                    continue
                a1 = p1[j] - p
                a2 = p2[j] - p
                lr = np.log(a2 / a1)
                a = a1 / t
                xa = a.real
                y = a.imag
                xb = xa + lj
                s_val = 0.5 * (xb * math.log(xb * xb + y * y) - xa * math.log(xa * xa + y * y)) - y * lr.imag - lj
                i0 = lr / t
                i1 = (lj - a * lr) / (t * lj)
                g_s1 = -t * (s_val / lj) + (i0 - i1).conjugate()
                g_s2 = t * (s_val / lj) + i1.conjugate()
                g_d01 = -1j * (1.0 / a1).conjugate()
                g_d02 = 1j * (1.0 / a2).conjugate()
                dd = d * d
                g_d11 = -1j * (lr * a2 / dd - 1.0 / d).conjugate()
                g_d12 = -1j * (-a1 * lr / dd + a1 / (d * a2)).conjugate()
                gs[1, i, j] += g_s1
                gs[2, i, j] += g_s2
                gd0[1, i, j] += g_d01
                gd0[2, i, j] += g_d02
                gd1[1, i, j] += g_d11
                gd1[2, i, j] += g_d12
                # gradient with respect to the image point, then mapped back to z0
                ps = -(g_s1 + g_s2)
                p0 = -(g_d01 + g_d02)
                p1g = -(g_d11 + g_d12)
                if k == 1:
                    ps, p0, p1g = -ps.conjugate(), -p0.conjugate(), -p1g.conjugate()
                elif k == 2:
                    ps, p0, p1g = ps.conjugate(), p0.conjugate(), p1g.conjugate()
                elif k == 3:
                    ps, p0, p1g = -ps, -p0, -p1g
                gs[0, i, j] += ps
                gd0[0, i, j] += p0
                gd1[0, i, j] += p1g


def influence_gradients(zc: np.ndarray, p1: np.ndarray, p2: np.ndarray, self_panel: np.ndarray):
    """Gradients of :func:`influence`'s ``S, D0, D1``: three arrays of shape ``(3, m, n)``.

    Index 0: with respect to the point ``zc_i``; 1: the panel start ``p1_j``; 2: the panel end
    ``p2_j``; each a complex number ``d/dx + i d/dy``, so that a displacement ``dz`` changes a
    coefficient by ``Re(conj(g) dz)``.
    """
    zc = np.ascontiguousarray(np.atleast_1d(np.asarray(zc, dtype=complex)))
    m, n = zc.size, np.asarray(p1).size
    gs = np.zeros((3, m, n), dtype=complex)
    gd0 = np.zeros_like(gs)
    gd1 = np.zeros_like(gs)
    _gradient_kernel(zc.real.copy(), zc.imag.copy(), np.asarray(p1, dtype=complex), np.asarray(p2, dtype=complex),
                     np.asarray(self_panel, dtype=np.int64), gs, gd0, gd1)
    return gs, gd0, gd1
