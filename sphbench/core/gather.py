"""The right-hand side of one fluid particle, gathered over all its neighbours: the CUDA backend's pair loop.

``physics.pair_rhs`` (the CPU path) evaluates each pair once and adds it to both particles; a GPU thread
instead owns one particle and sums over all its neighbours, so no two threads write one slot. The physics
is the same (``physics`` module docstring); only the order of the additions differs, so the two agree to
round-off (tests/test_pair_rhs.py compares them on eight scenes through the CPU oracle built on this).

The functions are inlined, and their arrays packed in tuples, so that numba-cuda compiles them into a
kernel (it cannot call a non-inlined CPU function from device code without a driver, and numba inlines no
function of more than about 32 arguments). They allocate nothing.
"""

from __future__ import annotations

import math

import numba as nb

from sphbench.core.eos import hydrostatic_jump, jump_series
from sphbench.core.kernels import gradient_constants, gradient_factor
from sphbench.core.neighbours import neighbour_rows
from sphbench.core.physics import hidden


@nb.njit(cache=True, inline="always")
def particle_rates(i, si, fields, cells, geometry, gravity, rusanov, delta, viscosity, visibility, ghosts,
                   table, multiphase, plain):
    """(drho/dt, du/dt, dv/dt, p_wall, p_visc, p_diff) of fluid particle i, sorted at slot ``si``.

    ``fields`` = sorted (x, y, u, v, rho, p, vol); ``cells`` = (start, xmin, ymin, size, ncx, ncy);
    ``geometry`` = (eps, kernel kind, support radius). The optional inputs are those of ``physics.pair_rhs``
    (None when unused), except ``ghosts``: (order, n_fluid) when the energy budget is asked for (the powers
    are zero without it), so that a neighbour is known to be a ghost."""
    xs, ys, us, vs, rhos, ps, vols = fields
    start, xmin, ymin, size, ncx, ncy = cells
    eps, kind, radius = geometry
    r2max = radius * radius
    reg = 0.01 * eps * eps
    kernel_constants = gradient_constants(eps, kind)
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
    series = jump_series(table[ki, 2], table[ki, 3] != 0.0)
    inv_ci2 = 0.0
    if rusanov is not None and gravity is not None:
        inv_ci2 = 1.0 / (rusanov[si] * rusanov[si])
    cont = 0.0
    diff = 0.0
    ax = 0.0
    ay = 0.0
    vx = 0.0
    vy = 0.0
    cox = 0.0
    coy = 0.0
    p_wall = 0.0
    p_visc = 0.0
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
            f = gradient_factor(r2, r, kernel_constants, kind)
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
            if ghosts is not None:
                voli = vols[si]
                u_dot_gw = ui * gwx + vi * gwy
                visc_power = voli * visc_scale * pij * u_dot_gw
                if ghosts[0][s] >= ghosts[1]:  # a ghost: the wall acts on the fluid
                    p_wall += visc_power - voli * vj * (ps[s] * u_dot_gw + pi * (us[s] * gwx + vs[s] * gwy))
                else:
                    p_visc += visc_power
            if multiphase is not None and kj != ki:
                continue  # no density diffusion across an interface: its density jump is physical
            if rusanov is not None:
                cij = max(rusanov[si], rusanov[s])
                jump = rhos[s] - rhoi
                if gravity is not None:
                    dphi = gravity[0] * (xs[s] - xi) + gravity[1] * (ys[s] - yi)
                    jump -= hydrostatic_jump(rhoi, dphi, inv_ci2, series)
                diff -= cij * jump * r * f * vj
            if delta is not None:   # psi_ij r F with the 1/r of eq. 2.25 cancelled
                gsum = (delta.grad_x[si] + delta.grad_x[s]) * dx + (delta.grad_y[si] + delta.grad_y[s]) * dy
                diff -= delta_i * (2.0 * (rhos[s] - rhoi) + gsum) * f * vj
    p_diff = 0.0
    if ghosts is not None:
        p_diff = vols[si] * pi / rhoi * diff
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
    return rhoi * cont + diff, ax, ay, p_wall, p_visc, p_diff
