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

Several phases (``sphbench.core.phases``): each particle's EOS is its phase's row of a table; the diffusion acts only
between particles of one phase; the cohesion term a / rho_i sum_{j same phase} (rho_i^2 + rho_j^2) grad W V_j
acts on a cohesive phase; Chen et al.'s variant replaces P_i + P_j by P_j.

Optional physics is passed as ``None`` when the scene does not use it: numba compiles one specialisation per
combination and prunes the dead branches, so an unused feature costs neither time nor memory (one phase
passes ``multiphase=None``).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb
import numpy as np

from sphbench.core.eos import density, hydrostatic_jump
from sphbench.core.kernels import kernel_f, kernel_w
from sphbench.core.neighbours import neighbour_rows
from sphbench.core.phases import eos_row


# The optional inputs of the compiled kernels, as named records (numba compiles namedtuples like tuples):
DeltaSPH = namedtuple("DeltaSPH", "coefficient grad_x grad_y")
DeltaSPH.__doc__ = "delta c0 eps, and the renormalised density gradient (x, y) of every sorted particle."
Multiphase = namedtuple("Multiphase", "phase cohesion viscosity delta")
Multiphase.__doc__ = ("The phase of every sorted particle; per phase the cohesion coefficient a and delta c0 eps; "
                      "per pair of phases the viscosity coefficient alpha eps c_kl rho_kl.")
Visibility = namedtuple("Visibility", "fluid_tags tags")
Visibility.__doc__ = ("Guilcher's convex-corner rule: the zone tag of every fluid particle, and the tag of every "
                      "sorted particle (-1: seen by all); a tagged ghost is seen only from its own zone.")


@nb.njit(cache=True, inline="always")
def hidden(visibility, i, s):
    """Guilcher's convex-corner rule (``Visibility``): is sorted particle s hidden from fluid particle i?"""
    tag = visibility.tags[s]
    return tag >= 0 and tag != visibility.fluid_tags[i]


@nb.njit(cache=True, parallel=True)
def pair_rhs(n_fluid, rank, xs, ys, us, vs, rhos, ps, vols, start, xmin, ymin, size, ncx, ncy, eps, kind,
             radius, gravity, rusanov, delta, viscosity, visibility, budget, table, multiphase, plain):
    """Time derivatives (drho, du, dv) of the fluid particles, and their energy budget when asked.

    The particle arrays (``xs`` ...) hold fluid particles and ghosts sorted by cell; fluid particle i sits at
    ``rank[i]``. ``table`` holds the phases' EOS rows (``phases.eos_table``; one row for one fluid).
    Optional arguments (None when unused):
      gravity    (gx, gy)
      rusanov    sound speeds of all sorted particles (the Rusanov flux)
      delta      ``DeltaSPH``: delta * c0 * eps and the renormalised density gradients of all sorted particles
      viscosity  alpha * eps * c0 * rho0 (one phase; several phases read their pair coefficients below)
      visibility ``Visibility``: the convex-corner visibility rule
      budget     ``order`` (sorted index -> combined index, ghosts >= n_fluid): also return, per fluid
                 particle, the power its pairs put into the fluid's energy E = kinetic + potential + internal:
                 through ghosts (the walls' work), through fluid-fluid viscosity, and through the density
                 diffusion (m P / rho^2 D). Fluid-fluid pressure pairs cancel exactly in E (sigma = 1 form),
                 so dE/dt is the sum of these three.
      multiphase ``Multiphase`` (phase of the sorted particles, cohesion coefficient a per phase, viscosity
                 coefficient per pair of phases, delta * c0 * eps per phase): density diffusion acts only between particles
                 of one phase (the density jump at an interface is physical), the cohesion term
                 a / rho_i sum_{j same phase} (rho_i^2 + rho_j^2) grad W V_j acts on phases with a > 0
      plain      True: Chen et al.'s plain gradient -1/rho_i sum_j P_j grad W V_j instead of (P_i + P_j)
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
        ki = 0
        cohesion_i = 0.0
        delta_i = 0.0
        if multiphase is not None:
            ki = multiphase.phase[si]
            cohesion_i = multiphase.cohesion[ki]
        if delta is not None:
            delta_i = delta.coefficient if multiphase is None else multiphase.delta[ki]
        visc_scale = 1.0
        if viscosity is not None and multiphase is None:
            visc_scale = viscosity
        gamma_i = table[ki, 2]
        linear_i = table[ki, 3] != 0.0
        ci2 = 0.0
        if rusanov is not None:
            ci2 = rusanov[si] * rusanov[si]
        cont = 0.0
        diff = 0.0
        ax = 0.0
        ay = 0.0
        vx = 0.0
        vy = 0.0
        cox = 0.0
        coy = 0.0
        row_lo, row_hi, col_lo, col_hi = neighbour_rows(xi, yi, xmin, ymin, size, ncx, ncy)
        for row in range(row_lo, row_hi):
            for s in range(start[row * ncx + col_lo], start[row * ncx + col_hi]):
                if s == si:
                    continue
                dx = xi - xs[s]
                dy = yi - ys[s]
                r2 = dx * dx + dy * dy
                if r2 >= r2max or r2 == 0.0:
                    continue
                if visibility is not None and hidden(visibility, i, s):
                    continue
                kj = ki
                if multiphase is not None:
                    kj = multiphase.phase[s]
                r = math.sqrt(r2)
                f = kernel_f(r, eps, kind)
                vj = vols[s]
                gwx = f * dx
                gwy = f * dy
                dux = ui - us[s]
                duy = vi - vs[s]
                cont += (dux * gwx + duy * gwy) * vj
                if plain is not None:
                    pp = ps[s] * vj
                else:
                    pp = (pi + ps[s]) * vj
                ax -= pp * gwx
                ay -= pp * gwy
                if multiphase is not None and cohesion_i > 0.0 and kj == ki:
                    coh = (rhoi * rhoi + rhos[s] * rhos[s]) * vj
                    cox += coh * gwx
                    coy += coh * gwy
                pij = 0.0
                if viscosity is not None:
                    pij = (dux * dx + duy * dy) / (r2 + reg) * vj
                    if multiphase is not None:  # one phase: the coefficient multiplies the sum, below
                        pij *= multiphase.viscosity[ki, kj]
                    vx += pij * gwx
                    vy += pij * gwy
                if budget is not None:
                    voli = vols[si]
                    u_dot_gw = ui * gwx + vi * gwy
                    visc_power = voli * visc_scale * pij * u_dot_gw
                    if budget[s] >= n_fluid:  # a ghost: the wall acts on the fluid
                        p_wall[i] += visc_power - voli * vj * (ps[s] * u_dot_gw + pi * (us[s] * gwx + vs[s] * gwy))
                    else:
                        p_visc[i] += visc_power
                if multiphase is not None and kj != ki:
                    continue  # no density diffusion across an interface: its density jump is physical
                if rusanov is not None:
                    cij = max(rusanov[si], rusanov[s])
                    jump = rhos[s] - rhoi
                    if gravity is not None:
                        dphi = gravity[0] * (xs[s] - xi) + gravity[1] * (ys[s] - yi)
                        jump -= hydrostatic_jump(rhoi, dphi, ci2, gamma_i, linear_i)
                    diff -= cij * jump * r * f * vj
                if delta is not None:
                    gsum = ((delta.grad_x[si] + delta.grad_x[s]) * dx + (delta.grad_y[si] + delta.grad_y[s]) * dy) / r
                    psi = delta_i * (2.0 * (rhos[s] - rhoi) / r + gsum)
                    diff -= psi * r * f * vj
        drho[i] = rhoi * cont + diff
        if budget is not None:
            p_diff[i] = vols[si] * pi / rhoi * diff
        ax /= rhoi
        ay /= rhoi
        if viscosity is not None:
            ax += visc_scale * vx / rhoi
            ay += visc_scale * vy / rhoi
        if multiphase is not None and cohesion_i > 0.0:
            ax += cohesion_i * cox / rhoi
            ay += cohesion_i * coy / rhoi
        if gravity is not None:
            ax += gravity[0]
            ay += gravity[1]
        du[i] = ax
        dv[i] = ay
    return drho, du, dv, p_wall, p_visc, p_diff


@nb.njit(cache=True, parallel=True)
def renormalised_density_gradient(n_fluid, rank, xs, ys, rhos, vols, start, xmin, ymin, size, ncx, ncy, eps,
                                  kind, radius, visibility, phase):
    """<grad rho>^L_i = L_i^-1 sum_j (rho_j - rho_i) grad_i W_ij V_j, L_i = sum_j grad_i W_ij (x) x_ji V_j.

    Where L is near singular (an isolated particle) the plain SPH gradient is used instead. With several
    phases (``phase`` of the sorted particles, else None) the sums run over the particle's own phase.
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
        row_lo, row_hi, col_lo, col_hi = neighbour_rows(xi, yi, xmin, ymin, size, ncx, ncy)
        for row in range(row_lo, row_hi):
            for s in range(start[row * ncx + col_lo], start[row * ncx + col_hi]):
                if s == si:
                    continue
                dx = xi - xs[s]
                dy = yi - ys[s]
                r2 = dx * dx + dy * dy
                if r2 >= r2max or r2 == 0.0:
                    continue
                if visibility is not None and hidden(visibility, i, s):
                    continue
                if phase is not None and phase[s] != phase[si]:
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
def reinitialised_density(n_fluid, rank, xs, ys, rhos, ps, vols, start, xmin, ymin, size, ncx, ncy, eps, kind,
                          radius, visibility, table, phase):
    """Chen et al.'s density re-initialisation (thesis eqs. 5.11-5.12), for every fluid particle:

        rho_i = sum_j W_ij rho~_j V_j / sum_j W_ij V_j   (j = i included),

    rho~_j the density that particle i's EOS gives at particle j's pressure, so a neighbour of the other
    phase counts with the density i's phase would have at its pressure (the density jump does not leak).
    """
    out = np.empty(n_fluid)
    r2max = radius * radius
    for i in nb.prange(n_fluid):
        si = rank[i]
        ki = 0 if phase is None else phase[si]
        rho0, c0, gamma, linear = eos_row(table, ki)
        num = 0.0
        den = 0.0
        row_lo, row_hi, col_lo, col_hi = neighbour_rows(xs[si], ys[si], xmin, ymin, size, ncx, ncy)
        for row in range(row_lo, row_hi):
            for s in range(start[row * ncx + col_lo], start[row * ncx + col_hi]):
                dx = xs[si] - xs[s]
                dy = ys[si] - ys[s]
                r2 = dx * dx + dy * dy
                if r2 >= r2max:
                    continue
                if visibility is not None and hidden(visibility, i, s):
                    continue
                same = phase is None or phase[s] == ki
                rho_t = rhos[s] if same else density(ps[s], rho0, c0, gamma, linear)
                if not math.isfinite(rho_t):  # below the EOS's tension limit: leave the neighbour out
                    continue
                wv = kernel_w(math.sqrt(r2), eps, kind) * vols[s]
                num += rho_t * wv
                den += wv
        out[i] = num / den
    return out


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
        row_lo, row_hi, col_lo, col_hi = neighbour_rows(xi, yi, xmin, ymin, size, ncx, ncy)
        for row in range(row_lo, row_hi):
            for s in range(start[row * ncx + col_lo], start[row * ncx + col_hi]):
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
