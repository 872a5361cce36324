"""The two walks over neighbours, each written once and given what to do with a pair as a compiled function.

``symmetric_sweep`` takes each pair once and lets the visitor add it to both particles (the CPU's kernels);
``gather`` visits all the neighbours of one point (one particle's sums, a probe's interpolation, a CUDA thread).
A visitor is a few inlined functions passed as arguments: numba inlines them in the walk, and the walk in the
kernel, so the compiled loop is the one written out by hand (bitwise the same arithmetic).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sphbench.core.kernels import gradient_constants, gradient_factor
from sphbench.core.neighbours import half_stencil, neighbour_rows
from sphbench.core.specialise import by_types, given
from sphbench.core.terms import Pair

# The symmetric sweep walks tiles of one row of cells by this many columns (at least 2, see symmetric_sweep).
TILE_COLUMNS = 8


@nb.njit(cache=True, inline="always")
def hidden(visibility, i, s):
    """Guilcher's convex-corner rule (``visibility``: a record with ``fluid_tags`` and ``tags``, as
    ``records.Visibility`` and ``records.Terms``): is sorted particle s hidden from fluid particle i?"""
    tag = visibility.tags[s]
    return tag >= 0 and tag != visibility.fluid_tags[i]


def _without_corners(visibility) -> bool:
    """Is this (numba) type None, or a record whose ``tags`` are None: a scene without convex corners?"""
    return isinstance(visibility, nb.types.NoneType) or not given(visibility, "tags")


@by_types
def hidden_from(visibility, i, s):
    """``hidden``, and False in a scene without convex corners."""
    if _without_corners(visibility):
        return lambda visibility, i, s: False
    return lambda visibility, i, s: hidden(visibility, i, s)


@by_types
def hidden_pair(visibility, order, a, b, fluid_a, fluid_b):
    """Does Guilcher's rule part the sorted slots a and b, one a fluid particle and one a ghost? (False without
    convex corners.) ``fluid_a``, ``fluid_b``: whether each slot holds a fluid particle (the sweep knows it)."""
    if _without_corners(visibility):
        return lambda visibility, order, a, b, fluid_a, fluid_b: False

    def parted(visibility, order, a, b, fluid_a, fluid_b):
        if fluid_a and not fluid_b:
            return hidden(visibility, order[a], b)
        if fluid_b and not fluid_a:
            return hidden(visibility, order[b], a)
        return False
    return parted


@nb.njit(cache=True, inline="always")
def offset(x, y, particles, s):
    """(dx, dy, r^2): the point (x, y) less sorted slot s's position, and its square length."""
    dx = x - particles.x[s]
    dy = y - particles.y[s]
    return dx, dy, dx * dx + dy * dy


@nb.njit(cache=True, inline="always")
def pair_at(dx, dy, r2, kernel_constants, kind):
    """The ``Pair`` of an offset inside the support: its length, gradient factor and kernel gradient."""
    r = math.sqrt(r2)
    f = gradient_factor(r2, r, kernel_constants, kind)
    return Pair(dx, dy, r2, r, f, f * dx, f * dy)


@nb.njit(cache=True, inline="always")
def gather(visit, context, x, y, particles, cells, support, sums):
    """``sums = visit(context, s, dx, dy, r2, sums)`` for every sorted slot s of ``particles`` within the
    support of (x, y) (``offset``: r2 < radius^2, s itself included); returns sums.

    The candidates are the 3 x 3 cells around (x, y); a row's three cells are consecutive in the counting sort
    (``neighbours.neighbour_rows``): one slice a row."""
    r2max = support.radius * support.radius
    row_lo, row_hi, col_lo, col_hi = neighbour_rows(x, y, cells.xmin, cells.ymin, cells.size, cells.ncx, cells.ncy)
    for row in range(row_lo, row_hi):
        for s in range(cells.start[row * cells.ncx + col_lo], cells.start[row * cells.ncx + col_hi]):
            dx, dy, r2 = offset(x, y, particles, s)
            if r2 < r2max:
                sums = visit(context, s, dx, dy, r2, sums)
    return sums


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
    """Colour (row parity, strip parity) of the tile sweep: its parities, its number of strips per row and its
    tiles' runs for the workers."""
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


@nb.njit(cache=True, inline="always")
def symmetric_sweep(begin, visit, end, particles, cells, support, inputs, acc, zero, workers):
    """Every pair of sorted slots (a, b) closer than the support, taken once, given to the visitor:

        own = begin(particles, inputs, a)
        sums = visit(particles, support, inputs, acc, own, a, b, fluid_a, fluid_b, pair, sums)   # from ``zero``
        end(inputs, acc, a, fluid_a, sums)

    ``inputs``: what the visitor reads besides the particles, one flat record (numba's parallel loops take no
    tuple inside a tuple); ``acc``: the kernel's per-slot sums, one row a quantity (numba's parallel loops lose
    writes to arrays reached through a tuple). Pairs of two ghosts and pairs that Guilcher's rule parts (the
    ``fluid_tags`` and ``tags`` of ``inputs``, None without convex corners) are left out. ``visit`` adds the
    pair's share of b to b's column of ``acc`` itself, and ``end`` a's sums to a's.

    Each pair is found from one side only (``neighbours.half_stencil``). The grid is cut into tiles, one row of
    cells by TILE_COLUMNS columns, coloured by (row parity, tile parity); the four colours are swept one after
    the other, the tiles of a colour shared among ``workers`` threads (``_share_tiles``). A tile's pairs write
    its own cells, the cell to its right and the row above, one column wider on each side: with tiles at least
    two columns wide no two tiles of one colour write one slot, and every slot receives its terms in an order
    that does not depend on the thread count or the schedule (bitwise reproducible).
    """
    start = cells.start
    ncx = cells.ncx
    ncy = cells.ncy
    order = particles.order
    n_fluid = particles.n_fluid
    xs = particles.x
    ys = particles.y
    r2max = support.radius * support.radius
    kernel_constants = gradient_constants(support.eps, support.kind)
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
                        own = begin(particles, inputs, a)
                        sums = zero
                        lo0, hi0, lo1, hi1 = half_stencil(a, row, col, start, ncx, ncy)
                        for part in range(2):
                            lo = lo0 if part == 0 else lo1
                            hi = hi0 if part == 0 else hi1
                            for b in range(lo, hi):
                                fluid_b = order[b] < n_fluid
                                if not (fluid_a or fluid_b):
                                    continue   # two ghosts
                                dx, dy, r2 = offset(xa, ya, particles, b)
                                if r2 >= r2max or r2 == 0.0:
                                    continue
                                if hidden_pair(inputs, order, a, b, fluid_a, fluid_b):
                                    continue
                                pair = pair_at(dx, dy, r2, kernel_constants, support.kind)
                                sums = visit(particles, support, inputs, acc, own, a, b, fluid_a, fluid_b, pair, sums)
                        end(inputs, acc, a, fluid_a, sums)
