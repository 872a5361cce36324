"""The SPH right-hand side: continuity, momentum (sigma = 1 form), density diffusion, artificial viscosity.

Convention (proved by tests/test_physics.py): x_ij = x_i - x_j, grad_i W_ij = F(r) x_ij with F = W'(r)/r < 0,
so
    drho_i/dt = rho_i sum_j (u_i - u_j) . grad_i W_ij V_j + D_i                               (eq. 2.22)
    du_i/dt   = -1/rho_i sum_j (P_i + P_j) grad_i W_ij V_j
                + alpha eps c0 rho0 / rho_i sum_j pi_ij grad_i W_ij V_j + g                   (eqs. 2.15, 2.27)
with pi_ij = u_ij . x_ij / (|x_ij|^2 + 0.01 eps^2), and D_i = sum_j psi_ij n_ij . grad_i W_ij V_j where
n_ij = (x_j - x_i)/r, so n_ij . grad_i W_ij = -r F > 0 (eq. 2.23):
    Rusanov:   psi_ij = max(c_i, c_j) (rho_j - rho_i - Delta rho_ij), Delta rho_ij the hydrostatic density
               difference between the two positions, from the EOS (zero without gravity)       (eq. 2.24)
    delta-SPH: psi_ij = delta c0 eps (2 (rho_j - rho_i)/r - (<grad rho>_i + <grad rho>_j) . n_ij)  (eq. 2.25)

Optional physics is passed as ``None`` when the scene does not use it: numba compiles one specialisation per
combination and prunes the dead branches, so an unused feature costs neither time nor memory.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .eos import hydrostatic_jump
from .kernels import kernel_f
from .neighbours import cell_coords


@nb.njit(cache=True, parallel=True)
def pair_rhs(n_fluid, rank, xs, ys, us, vs, rhos, ps, vols, start, xmin, ymin, size, ncx, ncy, eps, kind,
             radius, gravity, rusanov, delta, viscosity, visibility, budget, rho0, c0, gamma, linear):
    """Time derivatives (drho, du, dv) of the fluid particles, and their energy budget when asked.

    The particle arrays (``xs`` ...) hold fluid particles and ghosts sorted by cell; fluid particle i sits at
    ``rank[i]``. Optional arguments (None when unused):
      gravity    (gx, gy)
      rusanov    sound speeds of all sorted particles (the Rusanov flux)
      delta      (delta * c0 * eps, grad_x, grad_y): renormalised density gradients of all sorted particles
      viscosity  alpha * eps * c0 * rho0
      visibility (fluid zone tags, tags of the sorted particles): the convex-corner visibility rule
      budget     ``order`` (sorted index -> combined index, ghosts >= n_fluid): also return, per fluid
                 particle, the power its pairs put into the fluid's energy E = kinetic + potential + internal:
                 through ghosts (the walls' work), through fluid-fluid viscosity, and through the density
                 diffusion (m P / rho^2 D). Fluid-fluid pressure pairs cancel exactly in E (sigma = 1 form),
                 so dE/dt is the sum of these three.
    """
    drho = np.empty(n_fluid)
    du = np.empty(n_fluid)
    dv = np.empty(n_fluid)
    nb_budget = n_fluid if budget is not None else 0
    p_wall = np.zeros(nb_budget)
    p_visc = np.zeros(nb_budget)
    p_diff = np.zeros(nb_budget)
    r2max = radius * radius
    reg = 0.01 * eps * eps
    for i in nb.prange(n_fluid):
        si = rank[i]
        xi = xs[si]
        yi = ys[si]
        ui = us[si]
        vi = vs[si]
        rhoi = rhos[si]
        pi = ps[si]
        ci2 = 0.0
        if rusanov is not None:
            ci2 = rusanov[si] * rusanov[si]
        cont = 0.0
        diff = 0.0
        ax = 0.0
        ay = 0.0
        vx = 0.0
        vy = 0.0
        cx, cy = cell_coords(xi, yi, xmin, ymin, size, ncx, ncy)
        for oy in range(max(cy - 1, 0), min(cy + 2, ncy)):
            for ox in range(max(cx - 1, 0), min(cx + 2, ncx)):
                c = oy * ncx + ox
                for s in range(start[c], start[c + 1]):
                    if s == si:
                        continue
                    dx = xi - xs[s]
                    dy = yi - ys[s]
                    r2 = dx * dx + dy * dy
                    if r2 >= r2max or r2 == 0.0:
                        continue
                    if visibility is not None:
                        tag = visibility[1][s]
                        if tag >= 0 and tag != visibility[0][i]:
                            continue
                    r = math.sqrt(r2)
                    f = kernel_f(r, eps, kind)
                    vj = vols[s]
                    gwx = f * dx
                    gwy = f * dy
                    dux = ui - us[s]
                    duy = vi - vs[s]
                    cont += (dux * gwx + duy * gwy) * vj
                    pp = (pi + ps[s]) * vj
                    ax -= pp * gwx
                    ay -= pp * gwy
                    pij = 0.0
                    if viscosity is not None:
                        pij = (dux * dx + duy * dy) / (r2 + reg) * vj
                        vx += pij * gwx
                        vy += pij * gwy
                    if budget is not None:
                        voli = vols[si]
                        u_dot_gw = ui * gwx + vi * gwy
                        visc_power = voli * viscosity * pij * u_dot_gw if viscosity is not None else 0.0
                        if budget[s] >= n_fluid:  # a ghost: the wall acts on the fluid
                            p_wall[i] += visc_power - voli * vj * (ps[s] * u_dot_gw + pi * (us[s] * gwx + vs[s] * gwy))
                        else:
                            p_visc[i] += visc_power
                    if rusanov is not None:
                        cij = max(rusanov[si], rusanov[s])
                        jump = rhos[s] - rhoi
                        if gravity is not None:
                            dphi = gravity[0] * (xs[s] - xi) + gravity[1] * (ys[s] - yi)
                            jump -= hydrostatic_jump(rhoi, dphi, ci2, gamma, linear)
                        diff -= cij * jump * r * f * vj
                    if delta is not None:
                        gsum = ((delta[1][si] + delta[1][s]) * dx + (delta[2][si] + delta[2][s]) * dy) / r
                        psi = delta[0] * (2.0 * (rhos[s] - rhoi) / r + gsum)
                        diff -= psi * r * f * vj
        drho[i] = rhoi * cont + diff
        if budget is not None:
            p_diff[i] = vols[si] * pi / rhoi * diff
        ax /= rhoi
        ay /= rhoi
        if viscosity is not None:
            ax += viscosity * vx / rhoi
            ay += viscosity * vy / rhoi
        if gravity is not None:
            ax += gravity[0]
            ay += gravity[1]
        du[i] = ax
        dv[i] = ay
    return drho, du, dv, p_wall, p_visc, p_diff


@nb.njit(cache=True, parallel=True)
def renormalised_density_gradient(n_fluid, rank, xs, ys, rhos, vols, start, xmin, ymin, size, ncx, ncy, eps,
                                  kind, radius, visibility):
    """<grad rho>^L_i = L_i^-1 sum_j (rho_j - rho_i) grad_i W_ij V_j, L_i = sum_j grad_i W_ij (x) x_ji V_j.

    Where L is near singular (an isolated particle) the plain SPH gradient is used instead.
    """
    gx = np.empty(n_fluid)
    gy = np.empty(n_fluid)
    r2max = radius * radius
    for i in nb.prange(n_fluid):
        si = rank[i]
        xi = xs[si]
        yi = ys[si]
        l00 = 0.0
        l01 = 0.0
        l10 = 0.0
        l11 = 0.0
        sx = 0.0
        sy = 0.0
        cx, cy = cell_coords(xi, yi, xmin, ymin, size, ncx, ncy)
        for oy in range(max(cy - 1, 0), min(cy + 2, ncy)):
            for ox in range(max(cx - 1, 0), min(cx + 2, ncx)):
                c = oy * ncx + ox
                for s in range(start[c], start[c + 1]):
                    if s == si:
                        continue
                    dx = xi - xs[s]
                    dy = yi - ys[s]
                    r2 = dx * dx + dy * dy
                    if r2 >= r2max or r2 == 0.0:
                        continue
                    if visibility is not None:
                        tag = visibility[1][s]
                        if tag >= 0 and tag != visibility[0][i]:
                            continue
                    fv = kernel_f(math.sqrt(r2), eps, kind) * vols[s]
                    # grad W = f (dx, dy); x_ji = -(dx, dy)
                    l00 -= fv * dx * dx
                    l01 -= fv * dx * dy
                    l10 -= fv * dy * dx
                    l11 -= fv * dy * dy
                    drho = rhos[s] - rhos[si]
                    sx += drho * fv * dx
                    sy += drho * fv * dy
        det = l00 * l11 - l01 * l10
        if abs(det) > 1e-3:
            gx[i] = (l11 * sx - l01 * sy) / det
            gy[i] = (-l10 * sx + l00 * sy) / det
        else:
            gx[i] = sx
            gy[i] = sy
    return gx, gy


@nb.njit(cache=True, parallel=True)
def kernel_gradient_sum(n_fluid, rank, xs, ys, vols, start, xmin, ymin, size, ncx, ncy, eps, kind, radius):
    """The bare pair loop (sum of grad W V over neighbours, nothing else): the benchmarks' yardstick."""
    gx = np.empty(n_fluid)
    gy = np.empty(n_fluid)
    r2max = radius * radius
    for i in nb.prange(n_fluid):
        si = rank[i]
        xi = xs[si]
        yi = ys[si]
        sx = 0.0
        sy = 0.0
        cx, cy = cell_coords(xi, yi, xmin, ymin, size, ncx, ncy)
        for oy in range(max(cy - 1, 0), min(cy + 2, ncy)):
            for ox in range(max(cx - 1, 0), min(cx + 2, ncx)):
                c = oy * ncx + ox
                for s in range(start[c], start[c + 1]):
                    dx = xi - xs[s]
                    dy = yi - ys[s]
                    r2 = dx * dx + dy * dy
                    if r2 >= r2max or r2 == 0.0:
                        continue
                    fv = kernel_f(math.sqrt(r2), eps, kind) * vols[s]
                    sx += fv * dx
                    sy += fv * dy
        gx[i] = sx
        gy[i] = sy
    return gx, gy
