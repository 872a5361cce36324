r"""Numerical core of :mod:`references.wu.jet`: the self-similar liquid-wedge impact on a wall.

Formulation (similarity plane ``z = xi + i eta = (x + i y)/(u0 t)``, liquid in ``xi < 0``,
upper half ``eta > 0``, wall ``xi = 0``; ``beta`` is the wedge half-angle, the thesis's alpha):

* ``Phi`` harmonic, mirror conditions on the wall and the symmetry line (four-image BEM of
  :mod:`references.wu.bem`: straight panels, linear ``Phi``, constant flux, exact integrals);
* the free surface is fixed in the similarity plane. It is parameterised by its tangent angle
  ``theta(s)``, a clamped cubic spline against the arc length ``s`` from the jet cut, and
  integrated from the cut point ``J = (-h_c, eta_c)`` to the far point ``F`` where the
  free-flight line ``eta = (1 - xi) tan(beta)`` meets the circle ``|z - 1| = R``;
* the dynamic condition is imposed exactly as Dirichlet data. With ``Psi = Phi - (|z|^2+1)/2``,
  ``Psi + |grad Psi|^2/2 = 0`` and ``dPsi/dn = 0`` on the surface give ``Psi = -q^2/2`` and
  ``|dq/ds| = 1``: the relative speed ``q`` is the arc length from the (virtual) jet tip. At the
  far end of the integrated surface the free flight holds, ``q_end = |z(s_F) - 1|`` (``~ R``), so
  ``Phi = (|z|^2 + 1 - (q_end - s_F + s)^2)/2`` (tying ``q`` to the integrated end rather than to
  ``F`` keeps the closure error out of the far-field potential);
* the jet is cut at ``eta = eta_c`` with ``Phi = Phi(J)`` across the cut (a uniform jet, which
  is an exact free-surface solution with a straight taper: the part cut off is ballistic);
* on the far arc ``|z - 1| = R`` the Robin condition of the leading far-field mode
  ``Phi - xi ~ A rho^(-lambda) cos(lambda psi)``, ``lambda = pi/(2 beta)``, about ``(1, 0)``;
* unknowns: the spline values of ``theta`` (the last one fixed to the free-flight direction),
  ``log h_c`` and ``s_F``; equations: the kinematic condition ``dPhi/dn = r.n`` at every
  free-surface panel midpoint, weighted by the square root of the panel length, and the
  closure ``z(s_F) = F``. Levenberg-Marquardt (MINPACK through scipy) with the exact Jacobian
  of the discrete equations: the derivatives of every influence coefficient with respect to the
  panel ends and the collocation points are in closed form (:func:`references.wu.bem.influence_gradients`),
  so one Jacobian costs a few residual evaluations and carries no finite-difference noise (a
  difference quotient would be swamped by round-off on the smallest panels at high angles).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.linalg import lu_factor, lu_solve
from scipy.optimize import brentq, least_squares, minimize_scalar

from .bem import evaluate, influence, influence_gradients, panel_geometry

GL_X, GL_W = np.polynomial.legendre.leggauss(6)


class SolverError(RuntimeError):
    """The free-surface iteration did not converge (or left the admissible shapes)."""


# ------------------------------------------------------------------------------------------
# controls
# ------------------------------------------------------------------------------------------
@dataclass
class Controls:
    """Problem (beta, R, eta_c) and discretisation controls (all sizes scale with 1/resolution)."""

    beta: float
    R: float
    eta_c: float
    resolution: float = 1.0
    turn_per_panel: float = 0.06  # tangent turning per panel (rad)
    wall_factor: float = 0.8  # panel <= factor * distance to the wall (its image)
    sym_factor: float = 0.8  # panel <= factor * distance to the symmetry line
    cut_corner_factor: float = 0.25  # first panel at J <= factor * h_c
    growth: float = 0.08  # panel size grows at most this much per unit arc length
    knot_factor: float = 3.0  # spline knot spacing / panel size
    cut_panels: float = 8.0  # panels across the cut (times resolution)
    closure_weight: float = 30.0

    @property
    def lam(self) -> float:
        return math.pi / (2.0 * self.beta)

    @property
    def far_point(self) -> complex:
        return 1.0 + self.R * np.exp(1j * (math.pi - self.beta))

    @property
    def theta_far(self) -> float:
        return -math.pi - self.beta


# ------------------------------------------------------------------------------------------
# shape of the free surface
# ------------------------------------------------------------------------------------------
@dataclass
class Shape:
    """Free surface: tangent-angle spline ``theta(s)`` from the cut point J, plus h_c and s_F."""

    beta: float
    eta_c: float
    R: float
    knots: np.ndarray
    theta: np.ndarray
    h_c: float
    s_f: float

    def spline(self) -> CubicSpline:
        return CubicSpline(self.knots, self.theta, bc_type=((1, 0.0), (1, 0.0)))

    def curve(self, s: np.ndarray) -> np.ndarray:
        """Points of the surface at the sorted arc lengths ``s`` (starting at 0)."""
        return _integrate_curve(self.spline(), np.asarray(s, float), complex(-self.h_c, self.eta_c))


def _integrate_curve(spl: CubicSpline, s_nodes: np.ndarray, start: complex) -> np.ndarray:
    ds = np.diff(s_nodes)
    mid = 0.5 * (s_nodes[1:] + s_nodes[:-1])
    sg = mid[:, None] + 0.5 * ds[:, None] * GL_X[None, :]
    steps = (np.exp(1j * spl(sg)) * GL_W[None, :]).sum(axis=1) * 0.5 * ds
    return start + np.concatenate(([0.0], np.cumsum(steps)))


# ------------------------------------------------------------------------------------------
# layout of nodes and knots along the free surface
# ------------------------------------------------------------------------------------------
@dataclass
class Layout:
    """Panel nodes and spline knots along the free surface, in arc length from the cut.

    Positions below ``s_split`` are absolute; those above are fractions of ``s_F - s_split``,
    so that they follow ``s_F`` smoothly during the iteration.
    """

    s_split: float
    node_abs: np.ndarray
    node_rel: np.ndarray
    knot_abs: np.ndarray
    knot_rel: np.ndarray
    cut_u: np.ndarray  # cut nodes as fractions of h_c, from the wall (0) to J (1)
    n_arc: int

    def nodes(self, s_f: float) -> np.ndarray:
        return np.concatenate((self.node_abs, self.s_split + (s_f - self.s_split) * self.node_rel))

    def knots(self, s_f: float) -> np.ndarray:
        return np.concatenate((self.knot_abs, self.s_split + (s_f - self.s_split) * self.knot_rel))

    @property
    def n_knots(self) -> int:
        return self.knot_abs.size + self.knot_rel.size

    @property
    def n_fs_panels(self) -> int:
        return self.node_abs.size + self.node_rel.size - 1


def _points_from_size(s_grid: np.ndarray, size: np.ndarray, s_end: float) -> np.ndarray:
    """Points ``0 = s_0 < ... < s_n = s_end`` spaced by the size function."""
    dens = 1.0 / size
    cum = np.concatenate(([0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(s_grid))))
    total = np.interp(s_end, s_grid, cum)
    n = max(2, int(math.ceil(total)))
    pts = np.interp(np.linspace(0.0, total, n + 1), cum, s_grid)
    pts[0], pts[-1] = 0.0, s_end
    return pts


def _limit_growth(s: np.ndarray, size: np.ndarray, slope: float) -> np.ndarray:
    """``min_j (size_j + slope |s - s_j|)`` on a sorted grid (two sweeps)."""
    out = size.copy()
    for i in range(1, out.size):
        out[i] = min(out[i], out[i - 1] + slope * (s[i] - s[i - 1]))
    for i in range(out.size - 2, -1, -1):
        out[i] = min(out[i], out[i + 1] + slope * (s[i + 1] - s[i]))
    return out


def make_layout(shape: Shape, ctl: Controls) -> Layout:
    """Panel and knot layout adapted to a (previous or guessed) free-surface shape."""
    res = ctl.resolution
    s_f = shape.s_f
    s = np.linspace(0.0, s_f, 20001)
    spl = shape.spline()
    kappa = np.abs(spl(s, 1))
    z = shape.curve(s)
    size = ctl.turn_per_panel / res / np.maximum(kappa, 1e-12)
    size = np.minimum(size, ctl.wall_factor / res * np.maximum(np.abs(z.real), 1e-3 * shape.h_c))
    size = np.minimum(size, ctl.sym_factor / res * np.maximum(z.imag, 1e-3 * shape.h_c))
    size[0] = min(size[0], ctl.cut_corner_factor * shape.h_c / res)
    size = _limit_growth(s, size, ctl.growth / res)
    nodes = _points_from_size(s, size, s_f)
    ksize = _limit_growth(s, ctl.knot_factor * size, ctl.knot_factor * ctl.growth / res)
    knots = _points_from_size(s, ksize, s_f)
    curved = np.nonzero(kappa * (1.0 + np.abs(z)) > 0.05)[0]
    s_split = float(s[curved[-1]]) if curved.size else 0.5 * s_f
    s_split = min(max(s_split, 0.3 * s_f), 0.7 * s_f)
    na = int(np.searchsorted(nodes, s_split))
    ka = int(np.searchsorted(knots, s_split))
    n_cut = max(4, int(round(ctl.cut_panels * res)))
    u = np.sin(0.5 * np.pi * np.linspace(0.0, 1.0, n_cut + 1))
    last = float(nodes[-1] - nodes[-2])
    n_arc = max(6, int(math.ceil(shape.beta * ctl.R / last)))
    return Layout(s_split, nodes[:na], (nodes[na:] - s_split) / (s_f - s_split), knots[:ka],
                  (knots[ka:] - s_split) / (s_f - s_split), u, n_arc)


# ------------------------------------------------------------------------------------------
# the discrete problem on a fixed layout
# ------------------------------------------------------------------------------------------
@dataclass
class State:
    """Boundary of the computational domain for one unknown vector, and its BEM solution.

    Nodes run W (wall end of the cut) -> J (cut corner) -> F (far point) -> E (symmetry line);
    panel ``j`` joins nodes ``j`` and ``j + 1``: cut panels ``[0, i_j)``, free-surface panels
    ``[i_j, i_f)``, arc panels ``[i_f, n)``.
    """

    shape: Shape
    nodes: np.ndarray
    s_fs: np.ndarray
    fs_end: complex
    i_j: int
    i_f: int
    phi: np.ndarray = None  # nodal potential
    sigma: np.ndarray = None  # panel flux dPhi/dn
    extra: dict = None

    @property
    def q_end(self) -> float:
        """Relative speed at the far end of the surface: the free-flight value ``|z - 1|``."""
        return abs(self.fs_end - 1.0)

    @property
    def q(self) -> np.ndarray:
        """Relative speed at the surface nodes: ``q_end - (s_F - s)`` (the arc-length law)."""
        return self.q_end - (self.shape.s_f - self.s_fs)

    @property
    def p1(self) -> np.ndarray:
        return self.nodes[:-1]

    @property
    def p2(self) -> np.ndarray:
        return self.nodes[1:]


class Problem:
    """Residual and exact Jacobian of the free-surface equations on a fixed :class:`Layout`."""

    def __init__(self, layout: Layout, ctl: Controls):
        self.layout = layout
        self.ctl = ctl
        self._cache: tuple[bytes, State] | None = None

    # --- unknowns <-> shape -----------------------------------------------------------------
    def unpack(self, x: np.ndarray) -> Shape:
        k = self.layout.n_knots
        theta = np.concatenate((x[: k - 1], [self.ctl.theta_far]))
        h_c = math.exp(x[k - 1])
        s_f = x[k] * self.ctl.R
        return Shape(self.ctl.beta, self.ctl.eta_c, self.ctl.R, self.layout.knots(s_f), theta, h_c, s_f)

    def pack(self, shape: Shape) -> np.ndarray:
        theta = shape.spline()(self.layout.knots(shape.s_f))
        return np.concatenate((theta[:-1], [math.log(shape.h_c), shape.s_f / self.ctl.R]))

    def admissible(self, x: np.ndarray) -> bool:
        k = self.layout.n_knots
        s_f = x[k] * self.ctl.R
        return bool(np.all(np.isfinite(x)) and s_f > self.layout.s_split * 1.0001 and abs(x[k - 1]) < 30)

    # --- geometry -----------------------------------------------------------------------------
    def geometry(self, x: np.ndarray):
        """Boundary nodes, arc length of the surface nodes, s_F and the integrated surface end."""
        shape = self.unpack(x)
        lay, ctl = self.layout, self.ctl
        s_fs = lay.nodes(shape.s_f)
        fs = _integrate_curve(shape.spline(), s_fs, complex(-shape.h_c, shape.eta_c))
        cut = -shape.h_c * lay.cut_u + 1j * shape.eta_c
        ang = np.linspace(math.pi - ctl.beta, math.pi, lay.n_arc + 1)
        arc = 1.0 + ctl.R * np.exp(1j * ang)
        nodes = np.concatenate((cut[:-1], fs[:-1], arc))  # F taken exactly on the arc
        return shape, nodes, s_fs, complex(fs[-1])

    def state(self, x: np.ndarray) -> State:
        key = np.asarray(x, float).tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        shape, nodes, s_fs, fs_end = self.geometry(x)
        n_cut = self.layout.cut_u.size - 1
        st = State(shape, nodes, s_fs, fs_end, i_j=n_cut, i_f=n_cut + s_fs.size - 1)
        solve_bem(st, self.ctl)
        self._cache = (key, st)
        return st

    # --- residual ---------------------------------------------------------------------------
    def residual(self, x: np.ndarray) -> np.ndarray:
        size = self.layout.n_fs_panels + 2
        if not self.admissible(x):
            return np.full(size, 1e3)
        try:
            st = self.state(x)
        except (np.linalg.LinAlgError, ValueError, FloatingPointError):
            return np.full(size, 1e3)
        e = st.extra
        fs = slice(st.i_j, st.i_f)
        wn = e["wn"][fs]
        close = self.ctl.closure_weight * (st.fs_end - self.ctl.far_point)
        out = np.concatenate((wn * np.sqrt(e["length"][fs]), [close.real, close.imag]))
        return out if np.all(np.isfinite(out)) else np.full(size, 1e3)

    # --- Jacobian ---------------------------------------------------------------------------
    def geometry_derivatives(self, x: np.ndarray, step: float = 1e-6):
        """Central differences of the (cheap, smooth) geometry with respect to every unknown."""
        _, nodes, s_fs, _ = self.geometry(x)
        dz = np.empty((nodes.size, x.size), dtype=complex)
        ds = np.empty((s_fs.size, x.size))
        dend = np.empty(x.size, dtype=complex)
        for k in range(x.size):
            h = step * max(1.0, abs(x[k]))
            xp, xm = x.copy(), x.copy()
            xp[k] += h
            xm[k] -= h
            _, n_p, s_p, e_p = self.geometry(xp)
            _, n_m, s_m, e_m = self.geometry(xm)
            dz[:, k] = (n_p - n_m) / (2 * h)
            ds[:, k] = (s_p - s_m) / (2 * h)
            dend[k] = (e_p - e_m) / (2 * h)
        return dz, ds, dend

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        if not self.admissible(x):
            return np.zeros((self.layout.n_fs_panels + 2, x.size))
        st = self.state(x)
        e = st.extra
        ctl = self.ctl
        dz, ds, dend = self.geometry_derivatives(x)
        n = st.p1.size
        nm = st.i_f  # panels that move: cut and free surface (arc panels are fixed)
        L, t, nrm, mid = e["length"], e["t"], e["n"], e["mid"]
        phi, sigma = st.phi, st.sigma
        dP1, dP2 = dz[:-1], dz[1:]
        dmid = 0.5 * (dP1 + dP2)
        dd = dP2 - dP1
        dL = (np.conj(t)[:, None] * dd).real
        dt = (dd - t[:, None] * dL) / L[:, None]
        dn = -1j * dt
        # data: Phi on the surface nodes and (constant) on the cut
        q = st.q
        zf = st.nodes[st.i_j : st.i_f + 1]
        k_sf = self.layout.n_knots  # index of s_F / R in x
        ds_f = np.zeros(x.size)
        ds_f[k_sf] = ctl.R
        dq_end = (np.conj(st.fs_end - 1.0) * dend).real / st.q_end
        dq = dq_end[None, :] + ds - ds_f[None, :]
        dphi_fs = (np.conj(zf)[:, None] * dz[st.i_j : st.i_f + 1]).real - q[:, None] * dq
        dphi = np.zeros((st.nodes.size, x.size))
        dphi[st.i_j : st.i_f + 1] = dphi_fs
        dphi[: st.i_j] = dphi_fs[0]
        # gradients of the influence coefficients (rows: all collocation points; columns: moving panels)
        # (the collocation points of the moving panels see every panel; only moving panels have dP != 0)
        gs, gd0, gd1 = influence_gradients(mid, st.p1, st.p2, np.arange(n))
        dE = np.zeros((n, x.size))
        for g, w in ((gs, sigma), (gd0, -phi[:-1]), (gd1, -(phi[1:] - phi[:-1]))):
            g0w = (g[0] * w[None, :]).sum(axis=1)
            dE += (np.conj(g0w)[:, None] * dmid).real
            dE += (np.conj(g[1][:, :nm]) @ (w[:nm, None] * dP1[:nm])).real
            dE += (np.conj(g[2][:, :nm]) @ (w[:nm, None] * dP2[:nm])).real
        S, D0, D1 = e["S"], e["D0"], e["D1"]
        i_d = e["i_d"]
        # explicit change of sigma = y/L on the Dirichlet panels at fixed y
        dE += S[:, i_d] @ (-(sigma[i_d] / L[i_d])[:, None] * dL[i_d])
        # change of the known nodal data
        dE -= D0 @ dphi[:-1] + D1 @ (dphi[1:] - dphi[:-1])
        dE += math.pi * (dphi[:-1] + dphi[1:])
        # the first arc panel's Robin flux uses the (known) value at F
        dE += np.outer(S[:, st.i_f], -0.5 * e["b"][st.i_f] * dphi[st.i_f])
        dy = -lu_solve(e["lu"], dE)
        fs = slice(st.i_j, st.i_f)
        dsig = dy[fs] / L[fs, None] - (sigma[fs] / L[fs])[:, None] * dL[fs]
        dmn = (dmid[fs] * np.conj(nrm[fs])[:, None] + mid[fs, None] * np.conj(dn[fs])).real
        dwn = dsig - dmn
        wn = e["wn"][fs]
        sq = np.sqrt(L[fs])
        jac = np.empty((self.layout.n_fs_panels + 2, x.size))
        jac[:-2] = sq[:, None] * dwn + (wn / (2 * sq))[:, None] * dL[fs]
        jac[-2] = ctl.closure_weight * dend.real
        jac[-1] = ctl.closure_weight * dend.imag
        return jac


def solve_bem(st: State, ctl: Controls) -> None:
    """Solve the mixed boundary-value problem for the state's boundary (fills phi, sigma, extra)."""
    nodes = st.nodes
    p1, p2 = st.p1, st.p2
    n = p1.size
    nn = nodes.size
    length, t, nrm, mid = panel_geometry(p1, p2)
    S, D0, D1 = influence(mid, p1, p2, np.arange(n))
    known = np.zeros(nn, dtype=bool)
    known[: st.i_f + 1] = True
    q = st.q
    zf = nodes[st.i_j : st.i_f + 1]
    zm1 = np.abs(zf - 1.0)
    phi_fs = 0.5 * (zm1 - q) * (zm1 + q) + zf.real  # (|z|^2 + 1 - q^2)/2 without cancellation
    phi_known = np.zeros(nn)
    phi_known[st.i_j : st.i_f + 1] = phi_fs
    phi_known[: st.i_j] = phi_fs[0]
    # Robin condition on the arc panels: sigma = n_xi - (lam/rho)(Phi_mid - xi_mid)
    is_arc = np.arange(n) >= st.i_f
    rho = np.abs(mid - 1.0)
    b = np.where(is_arc, ctl.lam / rho, 0.0)
    a = np.where(is_arc, nrm.real + b * mid.real, 0.0)
    i_d = np.nonzero(~is_arc)[0]
    i_u = np.nonzero(~known)[0]  # arc nodes after F; each ends arc panel i_u - 1
    # collocation equations: sum_j S_ij sigma_j - sum_j [(D0-D1)_ij phi_j + D1_ij phi_j+1]
    #                        + pi (phi_i + phi_i+1) = 0
    # unknowns: y_j = sigma_j L_j on the Dirichlet panels, then phi at the unknown nodes
    A = np.empty((n, i_d.size + i_u.size))
    A[:, : i_d.size] = S[:, i_d] / length[i_d][None, :]
    prev = i_u - 1
    nxt = i_u
    has_next = nxt <= n - 1
    col = -D1[:, prev]
    col[:, has_next] -= (D0 - D1)[:, nxt[has_next]]
    col[prev, np.arange(i_u.size)] += math.pi
    col[nxt[has_next], np.nonzero(has_next)[0]] += math.pi
    col -= 0.5 * S[:, prev] * b[prev][None, :]
    col[:, has_next] -= 0.5 * S[:, nxt[has_next]] * b[nxt[has_next]][None, :]
    A[:, i_d.size :] = col
    s_known = a.copy()
    arc_idx = np.nonzero(is_arc)[0]
    s_known[arc_idx] -= 0.5 * b[arc_idx] * (phi_known[arc_idx] + phi_known[arc_idx + 1])
    pk = phi_known
    rhs = (-(S[:, is_arc] @ s_known[is_arc]) + ((D0 - D1) * pk[:-1][None, :] + D1 * pk[1:][None, :]).sum(axis=1)
           - math.pi * (pk[:-1] + pk[1:]))
    lu = lu_factor(A, check_finite=False)
    y = lu_solve(lu, rhs, check_finite=False)
    phi = phi_known.copy()
    phi[i_u] = y[i_d.size :]
    sigma = np.empty(n)
    sigma[i_d] = y[: i_d.size] / length[i_d]
    sigma[is_arc] = a[is_arc] - 0.5 * b[is_arc] * (phi[:-1][is_arc] + phi[1:][is_arc])
    st.phi, st.sigma = phi, sigma
    wn = sigma - (mid * np.conj(nrm)).real
    st.extra = dict(S=S, D0=D0, D1=D1, lu=lu, i_d=i_d, length=length, t=t, n=nrm, mid=mid, wn=wn, b=b)


# ------------------------------------------------------------------------------------------
# iteration
# ------------------------------------------------------------------------------------------
def iterate(shape: Shape, ctl: Controls, *, tol: float = 1e-10, max_nfev: int = 200):
    """Re-mesh for ``shape`` and converge the free surface on that mesh.

    Returns ``(shape, layout, info)``; ``info['cost']`` is half the squared weighted residual.
    """
    layout = make_layout(shape, ctl)
    prob = Problem(layout, ctl)
    x0 = prob.pack(shape)
    t0 = time.perf_counter()
    sol = least_squares(prob.residual, x0, jac=prob.jacobian, method="lm", xtol=tol, ftol=tol, gtol=tol,
                        x_scale="jac", max_nfev=max_nfev)
    new = prob.unpack(sol.x)
    info = dict(cost=float(sol.cost), nfev=int(sol.nfev), njev=int(sol.njev or 0), status=int(sol.status),
                time=time.perf_counter() - t0, n_unknowns=int(x0.size), n_panels=int(layout.n_fs_panels))
    return new, layout, info


# ------------------------------------------------------------------------------------------
# initial guesses and continuation
# ------------------------------------------------------------------------------------------
def initial_shape(ctl: Controls, h_c: float, width: float, n: int = 200) -> Shape:
    """A vertical jet of thickness h_c from the cut, a tanh turn of ``width``, the free-flight line."""
    beta = ctl.beta
    th_far = ctl.theta_far
    f = ctl.far_point

    def theta_of(s, s_r):
        return -0.5 * math.pi + (th_far + 0.5 * math.pi) * 0.5 * (1.0 + np.tanh((s - s_r) / width))

    def end_offset(s_r):
        s = np.linspace(0.0, s_r + 12 * width, 4001)
        th = theta_of(s, s_r)
        z_end = complex(-h_c, ctl.eta_c) + (np.exp(1j * 0.5 * (th[1:] + th[:-1])) * np.diff(s)).sum()
        return ((z_end - 1.0) * np.exp(-1j * (math.pi - beta))).imag, z_end

    s_r = brentq(lambda sr: end_offset(sr)[0], 1e-3, ctl.eta_c + 10.0)
    _, z_end = end_offset(s_r)
    s_f = s_r + 12 * width + abs(f - z_end)
    knots = np.concatenate((np.linspace(0.0, s_r + 6 * width, n), np.geomspace(s_r + 6 * width, s_f, 30)[1:]))
    th = theta_of(knots, s_r)
    th[-1] = th_far
    return Shape(beta, ctl.eta_c, ctl.R, knots, th, h_c, s_f)


def remap_shape(shape: Shape, ctl: Controls) -> Shape:
    """Carry a shape over to another cut height ``ctl.eta_c`` and radius ``ctl.R`` (same angle).

    The old surface is cut (or extended along the jet's tangent) at the new cut height and
    extended (or shortened) along the free-flight line to the new far point. The old knots are
    kept (shifted), so no detail of the jet root is lost.
    """
    spl = shape.spline()
    s_old = np.linspace(0.0, shape.s_f, 8001)
    z_old = shape.curve(s_old)
    th0 = float(spl(0.0))
    if ctl.eta_c <= shape.eta_c:
        k = int(np.nonzero(z_old.imag <= ctl.eta_c)[0][0])
        if k == 0:
            offset, h_new = 0.0, shape.h_c
        else:
            f = (z_old[k - 1].imag - ctl.eta_c) / (z_old[k - 1].imag - z_old[k].imag)
            offset = -(s_old[k - 1] + f * (s_old[k] - s_old[k - 1]))
            h_new = -float((z_old[k - 1] + f * (z_old[k] - z_old[k - 1])).real)
    else:
        dz = np.exp(1j * th0)  # pointing down the jet
        offset = (ctl.eta_c - shape.eta_c) / (-dz.imag)
        h_new = -float((complex(-shape.h_c, shape.eta_c) - offset * dz).real)
    h_new = max(h_new, 1e-6)
    s_f_new = shape.s_f + offset + (ctl.R - shape.R)
    knots = shape.knots[:-1] + offset  # the last knot (the far end) is re-placed below
    theta = shape.theta[:-1].copy()
    keep = (knots > 0.0) & (knots < s_f_new)
    knots, theta = knots[keep], theta[keep]
    head_s, head_t = [0.0], [float(spl(-offset)) if offset < 0 else th0]
    if offset > 0:
        head_s.append(0.5 * offset)
        head_t.append(th0)
    tail_s, tail_t = [], []
    last = knots[-1] if knots.size else head_s[-1]
    if s_f_new > last * 1.5 + 1.0:
        extra = np.geomspace(last, s_f_new, 8)[1:-1]
        tail_s, tail_t = list(extra), [ctl.theta_far] * extra.size
    new_knots = np.concatenate((head_s, knots, tail_s, [s_f_new]))
    new_theta = np.concatenate((head_t, theta, tail_t, [ctl.theta_far]))
    order = np.argsort(new_knots)
    new_knots, new_theta = new_knots[order], new_theta[order]
    good = np.concatenate(([True], np.diff(new_knots) > 1e-9))
    return Shape(shape.beta, ctl.eta_c, ctl.R, new_knots[good], new_theta[good], h_new, s_f_new)


def map_to_angle(shape: Shape, ctl: Controls, scale: float) -> Shape:
    """Initial guess at another wedge angle from a converged shape (continuation in beta).

    Arc lengths are stretched by ``scale`` (about the ratio of the wetted heights), the turning
    of the tangent from the jet (-pi/2) to the far line is stretched to the new far angle and
    the jet thickness divided by ``scale``; then :func:`remap_shape` moves the cut and far point.
    """
    th_far_old = -math.pi - shape.beta
    ratio = (ctl.theta_far + 0.5 * math.pi) / (th_far_old + 0.5 * math.pi)
    theta = -0.5 * math.pi + (shape.theta + 0.5 * math.pi) * ratio
    theta[-1] = ctl.theta_far
    mapped = Shape(ctl.beta, shape.eta_c * scale, shape.R * scale, shape.knots * scale, theta,
                   shape.h_c / scale, shape.s_f * scale)
    return remap_shape(mapped, ctl)


def root_point(shape: Shape) -> tuple[float, complex, float]:
    """Arc length, position and radius of curvature of the sharpest point of the surface."""
    s = np.linspace(0.0, shape.s_f, 40001)
    kap = np.abs(shape.spline()(s, 1))
    i = int(np.argmax(kap))
    return float(s[i]), complex(shape.curve(s[: i + 1])[-1]), float(1.0 / kap[i])


# ------------------------------------------------------------------------------------------
# post-processing
# ------------------------------------------------------------------------------------------
def field_state(st: State, z: np.ndarray):
    """Potential and gradient (complex ``u + i v``) at points ``z`` inside the liquid."""
    return evaluate(np.asarray(z, dtype=complex), st.p1, st.p2, st.phi[:-1], st.phi[1:], st.sigma)


def wall_state(st: State, eta: np.ndarray):
    """Potential, ``dPhi/deta`` and pressure coefficient on the wall at heights ``eta``."""
    eta = np.asarray(eta, float)
    phi, grad = field_state(st, 1j * eta)
    v = grad.imag
    return phi, v, 0.5 - phi + eta * v - 0.5 * v * v


def _wall_grid(st: State, eta_top: float, res: float) -> np.ndarray:
    """Wall heights ``0 .. eta_top`` spaced by a fraction of the distance to the boundary."""
    bnd = st.nodes[: st.i_f + 1]
    e = np.linspace(0.0, eta_top, 4001)
    dist = np.min(np.abs(1j * e[:, None] - bnd[None, :]), axis=1)
    size = np.clip(0.15 * dist / res, 2e-4, 0.02 * (1.0 + eta_top) / res)
    return _points_from_size(e, size, eta_top)


def postprocess(shape: Shape, layout: Layout, ctl: Controls) -> dict:
    """Wall pressure, peak, force, jet and the exact identities of the converged solution."""
    prob = Problem(layout, ctl)
    x = prob.pack(shape)
    st = prob.state(x)
    e = st.extra
    L, t, n, mid = e["length"], e["t"], e["n"], e["mid"]
    cut = slice(0, st.i_j)
    fs = slice(st.i_j, st.i_f)
    arc = slice(st.i_f, st.p1.size)
    out: dict = {}
    h_c, eta_c = st.shape.h_c, st.shape.eta_c
    # --- wall: pressure, its integral and the integral of Phi (Gauss-Legendre on an adapted grid)
    eta_top = eta_c - 2.0 * float(L[cut].min())
    grid = _wall_grid(st, eta_top, ctl.resolution)
    gx, gw = np.polynomial.legendre.leggauss(4)
    lo, hi = grid[:-1], grid[1:]
    eg = ((0.5 * (lo + hi))[:, None] + (0.5 * (hi - lo))[:, None] * gx[None, :]).ravel()
    wg = ((0.5 * (hi - lo))[:, None] * gw[None, :]).ravel()
    phi_g, _, cp_g = wall_state(st, eg)
    phi_n, v_n, cp_n = wall_state(st, grid)
    cf = float(cp_g @ wg) + float(cp_n[-1]) * (eta_c - eta_top)
    wall_phi = float(phi_g @ wg) + float(phi_n[-1]) * (eta_c - eta_top)
    out.update(wall_eta=grid, wall_cp=cp_n, wall_phi=phi_n, wall_v=v_n, cf=cf, cp0=float(cp_n[0]),
               cp_top=float(cp_n[-1]), eta_top=eta_top)
    i = int(np.argmax(cp_n))
    if i == 0:
        out.update(peak=float(cp_n[0]), peak_eta=0.0)
    else:
        r = minimize_scalar(lambda s_: -float(wall_state(st, np.array([s_]))[2][0]),
                            bounds=(grid[i - 1], grid[min(i + 1, grid.size - 1)]), method="bounded",
                            options={"xatol": 1e-11})
        out.update(peak=float(-r.fun), peak_eta=float(r.x))
    # --- jet
    q_j = float(st.q[0])
    v_cut = float((st.sigma[cut] * L[cut]).sum() / h_c)
    v_arc = eta_c + math.sqrt(max(q_j * q_j - h_c * h_c, 0.0))
    a_jet = 0.5 * h_c * (v_arc - eta_c)
    s_r, z_r, rc = root_point(st.shape)
    out.update(h_c=h_c, eta_c=eta_c, v_jet=v_arc, v_jet_cut=v_cut, q_j=q_j, a_jet=a_jet, root_s=s_r,
               root_xi=z_r.real, root_eta=z_r.imag, root_radius=rc)
    # --- kinematic residual
    wn = e["wn"]
    q_mid = 0.5 * (st.q[1:] + st.q[:-1])
    out["kinematic_max"] = float(np.abs(wn[fs]).max())
    out["kinematic_rel_max"] = float(np.abs(wn[fs] / q_mid).max())
    out["kinematic_rel_rms"] = float(math.sqrt(((wn[fs] / q_mid) ** 2 * L[fs]).sum() / L[fs].sum()))
    # --- boundary values at panel midpoints for the identities
    phim = 0.5 * (st.phi[:-1] + st.phi[1:])
    phis = (st.phi[1:] - st.phi[:-1]) / L
    grad = st.sigma * n + phis * t
    cp_b = 0.5 - phim + (mid * np.conj(grad)).real - 0.5 * np.abs(grad) ** 2
    phi_p = phim - mid.real  # Phi' = Phi - xi
    u_p = grad - 1.0  # U' = grad Phi - e_xi (velocity in the liquid frame)
    wn_b = ((grad - mid) * np.conj(n)).real
    upn = (u_p * np.conj(n)).real
    e_b = 0.5 * np.abs(u_p) ** 2
    nx = n.real
    # momentum: oint [Phi'_xi w.n + Cp n_xi + 2 Phi' n_xi] ds = 0 over the computational domain
    fs_mom = float((phi_p * nx * L)[fs].sum())
    arc_mom = float(((u_p.real * wn_b + cp_b * nx + 2.0 * phi_p * nx) * L)[arc].sum())
    cut_mom = float((-(st.sigma - eta_c) * L)[cut].sum())
    cf_mom = -2.0 * wall_phi - 2.0 * fs_mom - cut_mom - arc_mom
    cf_mom_far = -2.0 * (wall_phi + fs_mom - a_jet)
    # energy: C_F = iint |grad Phi'|^2 + cut and arc fluxes of energy
    e_int = float(-wall_phi + (phi_p * (st.sigma - nx) * L)[fs].sum() + (phi_p * st.sigma * L)[cut].sum()
                  + (phi_p * (st.sigma - nx) * L)[arc].sum())
    cut_en = float(((e_b * wn_b + cp_b * upn) * L)[cut].sum())
    arc_en = float(((e_b * wn_b + cp_b * upn) * L)[arc].sum())
    cf_en = e_int + cut_en + arc_en
    cf_en_far = float(-wall_phi + (phi_p * (st.sigma - nx) * L)[fs].sum() + (phi_p * st.sigma * L)[cut].sum()
                      + (1.0 + v_arc**2) * a_jet)
    out.update(cf_momentum=cf_mom, cf_momentum_far=cf_mom_far, cf_energy=cf_en, cf_energy_far=cf_en_far,
               momentum_arc_term=arc_mom, energy_arc_term=arc_en, wall_phi_integral=wall_phi)
    # --- area (mass) balance
    poly = np.concatenate(([0.0 + 0.0j], st.nodes, [0.0 + 0.0j]))
    area = 0.5 * float((poly[:-1].real * poly[1:].imag - poly[1:].real * poly[:-1].imag).sum())
    wedge = np.concatenate(([1.0 + 0.0j], st.nodes[st.i_f :], [1.0 + 0.0j]))
    area_ff = 0.5 * float((wedge[:-1].real * wedge[1:].imag - wedge[1:].real * wedge[:-1].imag).sum())
    out.update(area=area, area_free_flight=area_ff, area_balance=area + a_jet - area_ff,
               area_displaced=0.5 * math.tan(ctl.beta))
    # --- arc-length law: the jet speed it implies against the BEM flux through the cut
    out["arc_length_law_residual"] = abs(v_arc - v_cut) / v_arc
    out["state"] = st
    return out


# ------------------------------------------------------------------------------------------
# defaults, continuation and the driver
# ------------------------------------------------------------------------------------------
ANCHOR_DEG = 45.0
MAX_STEP_DEG = 5.0
COARSE = 0.5


def estimates(beta: float) -> tuple[float, float]:
    """Rough jet speed and jet-root height (fits of converged solutions; Wagner-like for beta -> 90)."""
    v = math.pi * math.tan(beta) + 0.7 * math.cos(beta)
    root = 0.5 * math.pi * math.tan(beta) + 0.14 * math.sin(2.0 * beta)
    return v, root


def default_cut(beta: float) -> float:
    """Cut height half-way from the estimated jet root to the estimated tip."""
    v, root = estimates(beta)
    return root + 0.5 * (v - root)


def default_radius(beta: float) -> float:
    """Truncation radius: 8 jet lengths, doubled as lambda = pi/(2 beta) falls from 1.5 to 1.125."""
    v, _ = estimates(beta)
    lam = math.pi / (2.0 * beta)
    return 8.0 * v * 2.0 ** max(0.0, (1.5 - lam) / 0.375)


def kinematic_quality(shape: Shape, layout: Layout, ctl: Controls) -> float:
    """Largest relative kinematic residual ``|dPhi/dn - r.n| / q`` on the free surface (inf if invalid)."""
    prob = Problem(layout, ctl)
    x = prob.pack(shape)
    if not prob.admissible(x):
        return math.inf
    try:
        st = prob.state(x)
    except (np.linalg.LinAlgError, ValueError, FloatingPointError):
        return math.inf
    fs = slice(st.i_j, st.i_f)
    q_mid = 0.5 * (st.q[1:] + st.q[:-1])
    val = float(np.max(np.abs(st.extra["wn"][fs] / q_mid)))
    return val if math.isfinite(val) and shape.h_c > 0 and st.q[0] > 0 else math.inf


def _converge(shape: Shape, ctl: Controls, reps: int = 2, log=None):
    """``reps`` re-mesh-and-converge passes; returns (shape, layout, info, quality)."""
    layout = None
    info = {}
    for _ in range(reps):
        shape, layout, info = iterate(shape, ctl)
        if log:
            log(f"  beta={math.degrees(ctl.beta):.3f} res={ctl.resolution:g} R={ctl.R:.4g} eta_c={ctl.eta_c:.4g}: "
                f"{info['n_panels']} panels, {info['n_unknowns']} unknowns, cost {info['cost']:.2e}, "
                f"{info['time']:.1f} s")
    return shape, layout, info, kinematic_quality(shape, layout, ctl)


#: largest relative kinematic residual accepted on the coarse continuation path / on the result
COARSE_QUALITY = 0.02
FINAL_QUALITY = 0.01
MAX_TAN_RATIO = 1.25
MIN_STEP_DEG = 0.2


def _path_controls(beta: float) -> Controls:
    """Continuation path: moderate radius and a low cut (robust), coarse panels."""
    v, root = estimates(beta)
    return Controls(beta=beta, R=8.0 * v, eta_c=root + 0.3 * (v - root), resolution=COARSE)


_PATH_CACHE: dict[float, Shape] = {}


def _path_solution(beta_deg: float, log=None) -> tuple[Shape, Controls]:
    """Coarse solution at ``beta_deg`` on the continuation path from the anchor (memoised)."""
    if beta_deg in _PATH_CACHE:
        return _PATH_CACHE[beta_deg], _path_controls(math.radians(beta_deg))
    done = sorted(_PATH_CACHE)
    # start from the memoised path angle closest to the target on the anchor's side, or the anchor
    start = None
    for d in done:
        if min(ANCHOR_DEG, beta_deg) <= d <= max(ANCHOR_DEG, beta_deg):
            if start is None or abs(d - beta_deg) < abs(start - beta_deg):
                start = d
    if start is None:
        beta0 = math.radians(ANCHOR_DEG)
        ctl = _path_controls(beta0)
        shape, _, _, qual = _converge(initial_shape(ctl, h_c=0.25, width=0.25), ctl, log=log)
        if not qual < COARSE_QUALITY:
            raise SolverError(f"the anchor solution at {ANCHOR_DEG} deg did not converge (residual {qual:.2e})")
        _PATH_CACHE[ANCHOR_DEG] = shape
        start = ANCHOR_DEG
    shape, deg = _PATH_CACHE[start], start
    sign = 1.0 if beta_deg > deg else -1.0
    max_step = MAX_STEP_DEG if sign > 0 else 2.0 * MAX_STEP_DEG  # smaller angles are easier
    step = max_step
    while abs(beta_deg - deg) > 1e-12:
        # equal steps to the target, each at most `step` deg and a factor MAX_TAN_RATIO in tan(beta)
        # (a factor 2 going down: smaller angles are easier)
        ratio = MAX_TAN_RATIO if sign > 0 else 2.0
        change = abs(math.log(math.tan(math.radians(beta_deg)) / math.tan(math.radians(deg))))
        n = max(1, math.ceil(max(abs(beta_deg - deg) / step, change / math.log(ratio)) - 1e-9))
        trial = deg + (beta_deg - deg) / n
        beta = math.radians(trial)
        ctl = _path_controls(beta)
        try:
            guess = map_to_angle(shape, ctl, math.tan(beta) / math.tan(shape.beta))
            new, _, _, qual = _converge(guess, ctl, log=log)
        except (ValueError, np.linalg.LinAlgError, FloatingPointError):
            qual = math.inf
        if qual < COARSE_QUALITY:
            shape, deg = new, trial
            _PATH_CACHE[deg] = shape
            step = min(max_step, 1.5 * step)
        else:
            step = 0.5 * abs(trial - deg)
            if step < MIN_STEP_DEG:
                raise SolverError(f"continuation in the wedge angle stalled at {deg:.3f} deg "
                                  f"(residual {qual:.2e} at {trial:.3f} deg)")
    _PATH_CACHE[beta_deg] = shape
    return shape, _path_controls(math.radians(beta_deg))


def run(beta_deg: float, resolution: float, R: float, eta_c: float, *, log=None) -> dict:
    """Solve the self-similar problem; returns the post-processed solution and diagnostics.

    Path: the anchor angle (45 deg) from an analytic guess at the coarse resolution, then
    continuation in the angle (equal steps of at most 5 deg and 25 % in tan(beta) upwards, 10 deg
    and a factor 2 downwards, halved while a step fails), then the requested far radius (doubling)
    and cut at the coarse resolution, and a resolution ladder (doubling) up to the requested one.
    """
    t0 = time.perf_counter()
    shape, ctl = _path_solution(float(beta_deg), log)
    # move to the requested far radius (doubling at most per pass) and cut height, still coarse
    beta = math.radians(beta_deg)
    radius = ctl.R
    while True:
        radius = min(R, 2.0 * radius) if R > radius else max(R, 0.5 * radius)
        ctl = Controls(beta=beta, R=radius, eta_c=eta_c, resolution=min(COARSE, resolution))
        shape, layout, info, qual = _converge(remap_shape(shape, ctl), ctl, log=log)
        if not qual < COARSE_QUALITY:
            raise SolverError(f"moving the far radius to {radius:.4g} / the cut to {eta_c:.4g} failed at "
                              f"{beta_deg} deg (residual {qual:.2e})")
        if radius == R:
            break
    ladder = [COARSE]
    while ladder[-1] * 2.0 < resolution * 1.0001:
        ladder.append(ladder[-1] * 2.0)
    if abs(ladder[-1] - resolution) > 1e-12:
        ladder.append(resolution)
    for res in [r for r in ladder if r > ctl.resolution * 1.0001]:
        ctl = Controls(beta=beta, R=R, eta_c=eta_c, resolution=res)
        shape, layout, info, qual = _converge(remap_shape(shape, ctl), ctl, log=log)
    if not qual < FINAL_QUALITY:
        raise SolverError(f"the free surface did not converge at {beta_deg} deg, resolution {resolution}: "
                          f"largest relative kinematic residual {qual:.2e}")
    post = postprocess(shape, layout, ctl)
    post["info"] = info
    post["shape"] = shape
    post["layout"] = layout
    post["controls"] = ctl
    post["solve_time"] = time.perf_counter() - t0
    return post
