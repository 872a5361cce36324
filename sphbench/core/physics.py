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

from sphbench.core.eos import density, hydrostatic_jump, jump_series
from sphbench.core.kernels import PAIR_FASTMATH, gradient_constants, gradient_factor, kernel_w
from sphbench.core.neighbours import half_stencil, neighbour_rows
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


# The symmetric pair loop sweeps tiles of one row of cells by this many columns (at least 2, see pair_rhs).
TILE_COLUMNS = 8


@nb.njit(cache=True, inline="always")
def hidden(visibility, i, s):
    """Guilcher's convex-corner rule (``Visibility``): is sorted particle s hidden from fluid particle i?"""
    tag = visibility.tags[s]
    return tag >= 0 and tag != visibility.fluid_tags[i]


@nb.njit(cache=True, inline="always")
def hidden_pair(visibility, order, a, b, fluid_a, fluid_b):
    """Does Guilcher's rule (``hidden``) part the sorted slots a and b, one a fluid particle and one a ghost?
    ``fluid_a``, ``fluid_b``: whether each slot holds a fluid particle (the sweeps know it already)."""
    if fluid_a and not fluid_b:
        return hidden(visibility, order[a], b)
    if fluid_b and not fluid_a:
        return hidden(visibility, order[b], a)
    return False


@nb.njit(cache=True)
def _share_tiles(start, ncx, ncy, row_parity, strip_parity, strips_c, workers):
    """Split the tiles of one colour (numbered row by row) into ``workers`` runs holding about equal numbers
    of particles: tiles hold unequal work (a sloping beach's rows shorten), and a plain prange over the tiles
    would give each thread a contiguous block of them, whatever they hold. Returns the runs' bounds."""
    rows_c = (ncy + 1 - row_parity) // 2
    tiles = rows_c * strips_c
    weight = np.empty(tiles + 1, np.int64)
    weight[0] = 0
    for tile in range(tiles):
        row = 2 * (tile // strips_c) + row_parity
        strip = 2 * (tile % strips_c) + strip_parity
        first = row * ncx + strip * TILE_COLUMNS
        last = row * ncx + min((strip + 1) * TILE_COLUMNS, ncx)
        weight[tile + 1] = weight[tile] + start[last] - start[first]
    bounds = np.empty(workers + 1, np.int64)
    tile = 0
    for w in range(workers + 1):
        target = weight[tiles] * w // workers
        while tile < tiles and weight[tile] < target:
            tile += 1
        # the boundary nearest the target: the first one past it can give a worker a whole tile too many
        if 0 < w < workers and tile > bounds[w - 1] and target - weight[tile - 1] < weight[tile] - target:
            tile -= 1
        bounds[w] = tile
    bounds[workers] = tiles
    return bounds


@nb.njit(cache=True, inline="always")
def _colour_tiles(colour, n_strips, start, ncx, ncy, workers):
    """Colour (row parity, strip parity) of the tile sweep (``pair_rhs``): its parities, its number of strips
    per row and its tiles' runs for the workers."""
    row_parity = colour // 2
    strip_parity = colour % 2
    strips_c = (n_strips + 1 - strip_parity) // 2
    return row_parity, strip_parity, strips_c, _share_tiles(start, ncx, ncy, row_parity, strip_parity, strips_c,
                                                            workers)


@nb.njit(cache=True, inline="always")
def _tile_cells(tile, strips_c, row_parity, strip_parity, ncx):
    """The row and the column range of a colour's tile."""
    row = 2 * (tile // strips_c) + row_parity
    strip = 2 * (tile % strips_c) + strip_parity
    return row, strip * TILE_COLUMNS, min((strip + 1) * TILE_COLUMNS, ncx)


@nb.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
def pair_rhs(n_fluid, rank, order, xs, ys, us, vs, rhos, ps, vols, start, ncx, ncy, eps, kind, radius, gravity,
             rusanov, delta, viscosity, visibility, budget, table, multiphase, plain, workers):
    """Time derivatives of the fluid particles, and their energy budget when asked.

    The particle arrays (``xs`` ...) hold fluid particles and ghosts sorted by cell; ``order`` maps a sorted
    slot to its combined index (fluid first, then ghosts) and fluid particle i sits at ``rank[i]``; ``start``
    is the cell list over the ncx x ncy cells (``neighbours.build_cell_list``). ``table``
    holds the phases' EOS rows (``phases.eos_table``; one row for one fluid).
    Optional arguments (None when unused):
      gravity    (gx, gy)
      rusanov    sound speeds of all sorted particles (the Rusanov flux)
      delta      ``DeltaSPH``: delta * c0 * eps and the renormalised density gradients of all sorted particles
      viscosity  alpha * eps * c0 * rho0 (one phase; several phases read their pair coefficients below)
      visibility ``Visibility``: the convex-corner visibility rule
      budget     True: also return, per fluid particle, the power its pairs put into the fluid's energy
                 E = kinetic + potential + internal: through ghosts (the walls' work), through fluid-fluid
                 viscosity, and through the density diffusion (m P / rho^2 D). Fluid-fluid pressure pairs
                 cancel exactly in E (sigma = 1 form), so dE/dt is the sum of these three.
      multiphase ``Multiphase`` (phase of the sorted particles, cohesion coefficient a per phase, viscosity
                 coefficient per pair of phases, delta * c0 * eps per phase): density diffusion acts only
                 between particles of one phase (the density jump at an interface is physical), the cohesion
                 term a / rho_i sum_{j same phase} (rho_i^2 + rho_j^2) grad W V_j acts on phases with a > 0
      plain      True: Chen et al.'s plain gradient -1/rho_i sum_j P_j grad W V_j instead of (P_i + P_j)
    ``workers``: numba's thread count (``numba.get_num_threads()``; read in Python, as inside a kernel it would
    stop numba caching the kernel).

    Returns (rates, p_wall, p_visc, p_diff): ``rates`` rows are d(x, y, u, v, rho)/dt of the fluid particles
    in their own order; the powers are empty without ``budget``.

    Each pair is evaluated once (``neighbours.half_stencil``) and its terms added to both particles, each side
    written as that particle's own sum over its neighbours (same operands, same order of operations), so the
    result differs from the particle-by-particle sums only in the order of the additions. The grid is cut into
    tiles, one row of cells by TILE_COLUMNS columns, coloured by (row parity, tile parity); the four colours
    are swept one after the other, the tiles of a colour shared among the threads (``_share_tiles``). A
    tile's pairs write its own cells, the cell to its right and the row above, one column wider on each side:
    with tiles at least two columns wide no two tiles of one colour write one slot, and every slot receives
    its terms in an order that does not depend on the thread count or the schedule (bitwise reproducible).
    """
    m = xs.size
    acc_rho = np.zeros(m)   # d rho/dt
    acc_x = np.zeros(m)     # rho du/dt without gravity
    acc_y = np.zeros(m)
    m_budget = m if budget is not None else 0
    acc_wall = np.zeros(m_budget)
    acc_visc = np.zeros(m_budget)
    acc_diff = np.zeros(m_budget)
    r2max = radius * radius
    reg = 0.01 * eps * eps
    kernel_constants = gradient_constants(eps, kind)
    visc_scale = 1.0
    if viscosity is not None and multiphase is None:
        visc_scale = viscosity
    n_strips = (ncx + TILE_COLUMNS - 1) // TILE_COLUMNS
    for colour in range(4):   # (row parity, strip parity): tiles of one colour share no slot they write
        row_parity, strip_parity, strips_c, bounds = _colour_tiles(colour, n_strips, start, ncx, ncy, workers)
        for worker in nb.prange(workers):
            for tile in range(bounds[worker], bounds[worker + 1]):
                row, col_lo, col_hi = _tile_cells(tile, strips_c, row_parity, strip_parity, ncx)
                for col in range(col_lo, col_hi):
                    for a in range(start[row * ncx + col], start[row * ncx + col + 1]):
                        fluid_a = order[a] < n_fluid
                        xa = xs[a]
                        ya = ys[a]
                        ua = us[a]
                        va = vs[a]
                        rhoa = rhos[a]
                        pa = ps[a]
                        vola = vols[a]
                        ka = 0
                        cohesion_k = 0.0
                        delta_k = 0.0
                        if multiphase is not None:
                            ka = multiphase.phase[a]
                            cohesion_k = multiphase.cohesion[ka]
                        if delta is not None:
                            delta_k = delta.coefficient if multiphase is None else multiphase.delta[ka]
                        series = jump_series(table[ka, 2], table[ka, 3] != 0.0)
                        ca = 0.0
                        inv_ca2 = 0.0
                        if rusanov is not None:
                            ca = rusanov[a]
                            if gravity is not None:
                                inv_ca2 = 1.0 / (ca * ca)
                        sum_rho = 0.0
                        sum_x = 0.0
                        sum_y = 0.0
                        sum_wall = 0.0
                        sum_visc = 0.0
                        sum_diff = 0.0
                        lo0, hi0, lo1, hi1 = half_stencil(a, row, col, start, ncx, ncy)
                        for part in range(2):
                            lo = lo0 if part == 0 else lo1
                            hi = hi0 if part == 0 else hi1
                            for b in range(lo, hi):
                                fluid_b = order[b] < n_fluid
                                if not (fluid_a or fluid_b):
                                    continue   # two ghosts
                                dx = xa - xs[b]
                                dy = ya - ys[b]
                                r2 = dx * dx + dy * dy
                                if r2 >= r2max or r2 == 0.0:
                                    continue
                                if visibility is not None and hidden_pair(visibility, order, a, b, fluid_a, fluid_b):
                                    continue
                                kb = ka
                                if multiphase is not None:
                                    kb = multiphase.phase[b]
                                r = math.sqrt(r2)
                                f = gradient_factor(r2, r, kernel_constants, kind)
                                volb = vols[b]
                                rhob = rhos[b]
                                pb = ps[b]
                                gwx = f * dx   # grad_a W_ab; grad_b W_ba = -(gwx, gwy)
                                gwy = f * dy
                                dux = ua - us[b]
                                duy = va - vs[b]
                                dot = dux * gwx + duy * gwy   # (u_a - u_b) . grad_a W = (u_b - u_a) . grad_b W
                                # each side's force is coef * (its own kernel gradient)
                                if plain is not None:
                                    coef_a = -(pb * volb)
                                    coef_b = -(pa * vola)
                                else:
                                    coef_a = -((pa + pb) * volb)
                                    coef_b = -((pa + pb) * vola)
                                if multiphase is not None and cohesion_k > 0.0 and kb == ka:
                                    coh = rhoa * rhoa + rhob * rhob
                                    coef_a += cohesion_k * (coh * volb)
                                    coef_b += cohesion_k * (coh * vola)
                                pij_a = 0.0
                                pij_b = 0.0
                                if viscosity is not None:
                                    pi_ab = (dux * dx + duy * dy) / (r2 + reg)
                                    pij_a = pi_ab * volb
                                    pij_b = pi_ab * vola
                                    if multiphase is not None:  # one phase: visc_scale is the coefficient
                                        pij_a *= multiphase.viscosity[ka, kb]
                                        pij_b *= multiphase.viscosity[kb, ka]
                                    coef_a += visc_scale * pij_a
                                    coef_b += visc_scale * pij_b
                                if budget is not None:
                                    u_dot_gw = ua * gwx + va * gwy
                                    visc_power = vola * visc_scale * pij_a * u_dot_gw
                                    if not fluid_b:   # b is a ghost: the wall acts on a
                                        sum_wall += visc_power - vola * volb * (pb * u_dot_gw + pa * (us[b] * gwx
                                                                                                     + vs[b] * gwy))
                                    else:
                                        sum_visc += visc_power
                                        u_dot_gw = us[b] * -gwx + vs[b] * -gwy
                                        visc_power = volb * visc_scale * pij_b * u_dot_gw
                                        if fluid_a:
                                            acc_visc[b] += visc_power
                                        else:
                                            acc_wall[b] += visc_power - volb * vola * (pa * u_dot_gw + pb * (
                                                ua * -gwx + va * -gwy))
                                diff_a = 0.0
                                diff_b = 0.0
                                if multiphase is None or kb == ka:  # none across an interface: its jump is physical
                                    if rusanov is not None:
                                        cab = max(ca, rusanov[b])
                                        jump_a = rhob - rhoa
                                        jump_b = rhoa - rhob
                                        if gravity is not None:
                                            dphi = gravity[0] * (xs[b] - xa) + gravity[1] * (ys[b] - ya)
                                            jump_a -= hydrostatic_jump(rhoa, dphi, inv_ca2, series)
                                            jump_b -= hydrostatic_jump(rhob, -dphi, 1.0 / (rusanov[b] * rusanov[b]),
                                                                       series)
                                        diff_a -= cab * jump_a * r * f * volb
                                        diff_b -= cab * jump_b * r * f * vola
                                    if delta is not None:   # psi_ij r F with the 1/r of eq. 2.25 cancelled
                                        gsum = ((delta.grad_x[a] + delta.grad_x[b]) * dx
                                                + (delta.grad_y[a] + delta.grad_y[b]) * dy)
                                        diff_a -= delta_k * (2.0 * (rhob - rhoa) + gsum) * f * volb
                                        diff_b -= delta_k * (2.0 * (rhoa - rhob) - gsum) * f * vola
                                sum_rho += rhoa * (dot * volb) + diff_a
                                sum_x += coef_a * gwx
                                sum_y += coef_a * gwy
                                if budget is not None:
                                    sum_diff += diff_a
                                if fluid_b:
                                    acc_rho[b] += rhob * (dot * vola) + diff_b
                                    acc_x[b] -= coef_b * gwx
                                    acc_y[b] -= coef_b * gwy
                                    if budget is not None:
                                        acc_diff[b] += diff_b
                        acc_rho[a] += sum_rho
                        acc_x[a] += sum_x
                        acc_y[a] += sum_y
                        if budget is not None:
                            acc_wall[a] += sum_wall
                            acc_visc[a] += sum_visc
                            acc_diff[a] += sum_diff
    n_budget = n_fluid if budget is not None else 0
    rates = np.empty((5, n_fluid))
    p_wall = np.empty(n_budget)
    p_visc = np.empty(n_budget)
    p_diff = np.empty(n_budget)
    for i in nb.prange(n_fluid):
        s = rank[i]
        ax = acc_x[s] / rhos[s]
        ay = acc_y[s] / rhos[s]
        if gravity is not None:
            ax += gravity[0]
            ay += gravity[1]
        rates[0, i] = us[s]
        rates[1, i] = vs[s]
        rates[2, i] = ax
        rates[3, i] = ay
        rates[4, i] = acc_rho[s]
        if budget is not None:
            p_wall[i] = acc_wall[s]
            p_visc[i] = acc_visc[s]
            p_diff[i] = vols[s] * ps[s] / rhos[s] * acc_diff[s]
    return rates, p_wall, p_visc, p_diff


@nb.njit(cache=True, inline="always")
def density_gradient_at(i, si, xs, ys, rhos, vols, cells, geometry, visibility, phase):
    """<grad rho>^L of fluid particle i (sorted at ``si``); ``cells`` = (start, xmin, ymin, size, ncx, ncy),
    ``geometry`` = (eps, kernel kind, support radius). ``renormalised_density_gradient``'s sums gathered
    for one particle over all its neighbours: the CUDA backend's kernel inlines it (one thread a particle, no
    scatter), and tests/gather_rhs.py holds the CPU's symmetric pass to it."""
    start, xmin, ymin, size, ncx, ncy = cells
    eps, kind, radius = geometry
    r2max = radius * radius
    kernel_constants = gradient_constants(eps, kind)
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
            fv = gradient_factor(r2, math.sqrt(r2), kernel_constants, kind) * vols[s]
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
        return (l11 * sx - l01 * sy) / det, (-l10 * sx + l00 * sy) / det
    return sx, sy


@nb.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
def renormalised_density_gradient(n_fluid, rank, order, xs, ys, rhos, vols, start, ncx, ncy, eps, kind, radius,
                                  visibility, phase, workers):
    """<grad rho>^L_i = L_i^-1 sum_j (rho_j - rho_i) grad_i W_ij V_j, L_i = sum_j grad_i W_ij (x) x_ji V_j, of
    every fluid particle, in fluid order.

    Where L is near singular (an isolated particle) the plain SPH gradient is used instead. With several
    phases (``phase`` of the sorted particles, else None) the sums run over the particle's own phase.

    Each pair is taken once, in ``pair_rhs``'s tiles and colours (bitwise the same on any thread count), and
    its products added to both particles: for particle b, grad_b W_ba (x) x_ab = grad_a W_ab (x) x_ba and
    (rho_a - rho_b) grad_b W_ba = (rho_b - rho_a) grad_a W_ab, so both sides share one product and differ by
    the neighbour's volume. Half the pairs of ``density_gradient_at``'s gather (the CUDA kernels' version),
    the same sums in another order: tests/test_pair_rhs.py compares the two."""
    m = xs.size
    l00 = np.zeros(m)   # L is symmetric (x_ji (x) x_ji times F): three components
    l01 = np.zeros(m)
    l11 = np.zeros(m)
    sx = np.zeros(m)
    sy = np.zeros(m)
    r2max = radius * radius
    kernel_constants = gradient_constants(eps, kind)
    n_strips = (ncx + TILE_COLUMNS - 1) // TILE_COLUMNS
    for colour in range(4):
        row_parity, strip_parity, strips_c, bounds = _colour_tiles(colour, n_strips, start, ncx, ncy, workers)
        for worker in nb.prange(workers):
            for tile in range(bounds[worker], bounds[worker + 1]):
                row, col_lo, col_hi = _tile_cells(tile, strips_c, row_parity, strip_parity, ncx)
                for col in range(col_lo, col_hi):
                    for a in range(start[row * ncx + col], start[row * ncx + col + 1]):
                        fluid_a = order[a] < n_fluid
                        xa = xs[a]
                        ya = ys[a]
                        rhoa = rhos[a]
                        vola = vols[a]
                        s00 = 0.0
                        s01 = 0.0
                        s11 = 0.0
                        s_x = 0.0
                        s_y = 0.0
                        lo0, hi0, lo1, hi1 = half_stencil(a, row, col, start, ncx, ncy)
                        for part in range(2):
                            lo = lo0 if part == 0 else lo1
                            hi = hi0 if part == 0 else hi1
                            for b in range(lo, hi):
                                fluid_b = order[b] < n_fluid
                                if not (fluid_a or fluid_b):
                                    continue   # two ghosts
                                if phase is not None and phase[b] != phase[a]:
                                    continue
                                dx = xa - xs[b]
                                dy = ya - ys[b]
                                r2 = dx * dx + dy * dy
                                if r2 >= r2max or r2 == 0.0:
                                    continue
                                if visibility is not None and hidden_pair(visibility, order, a, b, fluid_a, fluid_b):
                                    continue
                                f = gradient_factor(r2, math.sqrt(r2), kernel_constants, kind)
                                fdx = f * dx
                                fdy = f * dy
                                p00 = fdx * dx
                                p01 = fdx * dy
                                p11 = fdy * dy
                                drho = rhos[b] - rhoa
                                volb = vols[b]
                                s00 -= p00 * volb
                                s01 -= p01 * volb
                                s11 -= p11 * volb
                                s_x += drho * fdx * volb
                                s_y += drho * fdy * volb
                                if fluid_b:
                                    l00[b] -= p00 * vola
                                    l01[b] -= p01 * vola
                                    l11[b] -= p11 * vola
                                    sx[b] += drho * fdx * vola
                                    sy[b] += drho * fdy * vola
                        if fluid_a:
                            l00[a] += s00
                            l01[a] += s01
                            l11[a] += s11
                            sx[a] += s_x
                            sy[a] += s_y
    gx = np.empty(n_fluid)
    gy = np.empty(n_fluid)
    for i in nb.prange(n_fluid):
        s = rank[i]
        det = l00[s] * l11[s] - l01[s] * l01[s]
        if abs(det) > 1e-3:
            gx[i] = (l11[s] * sx[s] - l01[s] * sy[s]) / det
            gy[i] = (-l01[s] * sx[s] + l00[s] * sy[s]) / det
        else:
            gx[i] = sx[s]
            gy[i] = sy[s]
    return gx, gy


@nb.njit(cache=True, inline="always")
def reinitialised_density_at(i, si, fields, cells, geometry, visibility, table, phase):
    """One fluid particle's ``reinitialised_density`` (sorted at ``si``); ``fields`` = sorted (x, y, rho, p,
    vol), ``cells`` and ``geometry`` as in ``density_gradient_at``. Inlined there and in the CUDA kernel."""
    xs, ys, rhos, ps, vols = fields
    start, xmin, ymin, size, ncx, ncy = cells
    eps, kind, radius = geometry
    r2max = radius * radius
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
    return num / den


@nb.njit(cache=True, parallel=True)
def reinitialised_density(n_fluid, rank, xs, ys, rhos, ps, vols, start, xmin, ymin, size, ncx, ncy, eps, kind,
                          radius, visibility, table, phase):
    """Chen et al.'s density re-initialisation (thesis eqs. 5.11-5.12), for every fluid particle:

        rho_i = sum_j W_ij rho~_j V_j / sum_j W_ij V_j   (j = i included),

    rho~_j the density that particle i's EOS gives at particle j's pressure, so a neighbour of the other
    phase counts with the density i's phase would have at its pressure (the density jump does not leak).
    """
    out = np.empty(n_fluid)
    fields = (xs, ys, rhos, ps, vols)
    cells = (start, xmin, ymin, size, ncx, ncy)
    geometry = (eps, kind, radius)
    for i in nb.prange(n_fluid):
        out[i] = reinitialised_density_at(i, rank[i], fields, cells, geometry, visibility, table, phase)
    return out


@nb.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
def kernel_gradient_sum(n_fluid, rank, xs, ys, vols, start, xmin, ymin, size, ncx, ncy, eps, kind, radius):
    """The bare pair loop (sum of grad W V over neighbours, nothing else): the benchmarks' yardstick."""
    gx = np.empty(n_fluid)
    gy = np.empty(n_fluid)
    r2max = radius * radius
    kernel_constants = gradient_constants(eps, kind)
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
                fv = gradient_factor(r2, math.sqrt(r2), kernel_constants, kind) * vols[s]
                sx += fv * dx
                sy += fv * dy
        gx[i] = sx
        gy[i] = sy
    return gx, gy
