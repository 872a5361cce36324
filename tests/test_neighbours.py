"""Cell-linked neighbour search (sphbench.core.neighbours) against brute force."""

import math

import numpy as np
import pytest

from sphbench.core.neighbours import CellList, build_cell_list, grid_bounds, half_stencil, spatial_order
from sphbench.core.walk import TILE_COLUMNS


def brute_force_pairs(x, y, radius):
    """The reference: every pair closer than ``radius``, O(n^2)."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    d2 = (x[:, None] - x[None, :]) ** 2 + (y[:, None] - y[None, :]) ** 2
    i, j = np.nonzero(np.triu(d2 < radius * radius, k=1))
    return np.column_stack([i, j])


def uniform(seed, n=300, size=1.0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-size, size, n), rng.uniform(0.3 * size, 1.7 * size, n)


def clustered(seed, n=300):
    """A few tight clusters plus sparse background: cells with many and with no particles."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-1.0, 1.0, (4, 2))
    k = rng.integers(0, 4, n)
    x = centres[k, 0] + rng.normal(0.0, 0.03, n)
    y = centres[k, 1] + rng.normal(0.0, 0.03, n)
    bg = rng.random(n) < 0.15
    x[bg] = rng.uniform(-2.0, 2.0, bg.sum())
    y[bg] = rng.uniform(-2.0, 2.0, bg.sum())
    return x, y


def assert_same_pairs(x, y, cell, radius=None):
    cl = CellList(x, y, cell)
    radius = cell if radius is None else radius
    got = cl.pairs(radius)
    ref = brute_force_pairs(x, y, radius)
    ref = ref[np.lexsort((ref[:, 1], ref[:, 0]))]
    assert got.shape == ref.shape
    np.testing.assert_array_equal(got, ref)
    return got


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("layout", ("uniform", "clustered"))
@pytest.mark.parametrize("cell", (0.07, 0.2))
def test_pairs_match_brute_force(seed, layout, cell):
    x, y = uniform(seed) if layout == "uniform" else clustered(seed)
    got = assert_same_pairs(x, y, cell)
    assert len(got) > 50  # not vacuous
    assert np.all(got[:, 0] < got[:, 1])


def half_stencil_pairs(cl, radius):
    """Every pair the symmetric pair loop visits (physics.pair_rhs's sweep), as particle indices, and the cells
    each tile of the sweep writes (the tile's key: row, strip)."""
    found = []
    writes = {}
    cell_of = np.repeat(np.arange(cl.start.size - 1), np.diff(cl.start))   # sorted slot -> cell
    for row in range(cl.ncy):
        for col in range(cl.ncx):
            c = row * cl.ncx + col
            tile = (row, col // TILE_COLUMNS)
            for a in range(cl.start[c], cl.start[c + 1]):
                lo0, hi0, lo1, hi1 = half_stencil(a, row, col, cl.start, cl.ncx, cl.ncy)
                for b in (*range(lo0, hi0), *range(lo1, hi1)):
                    writes.setdefault(tile, set()).update((cell_of[a], cell_of[b]))
                    i, j = cl.order[a], cl.order[b]
                    if (cl.x[i] - cl.x[j]) ** 2 + (cl.y[i] - cl.y[j]) ** 2 < radius * radius:
                        found.append((min(i, j), max(i, j)))
    return found, writes


@pytest.mark.parametrize("seed", range(2))
@pytest.mark.parametrize("layout", ("uniform", "clustered"))
def test_half_stencil_visits_every_pair_once_and_tiles_of_one_colour_write_apart(seed, layout):
    x, y = uniform(seed) if layout == "uniform" else clustered(seed)
    cl = CellList(x, y, 0.05)
    assert cl.ncx > 4 * TILE_COLUMNS   # several strips per row
    found, writes = half_stencil_pairs(cl, 0.05)
    ref = brute_force_pairs(x, y, 0.05)
    assert len(found) == len(set(found)) == len(ref) > 50   # each pair once, none missing
    assert set(found) == set(map(tuple, ref))
    # the four colours (row parity, strip parity) of pair_rhs's parallel sweep: no cell written by two tiles
    for colour in range(4):
        tiles = [t for t in writes if (t[0] % 2, t[1] % 2) == divmod(colour, 2)]
        cells = [c for t in tiles for c in writes[t]]
        assert len(cells) == len(set(cells))


@pytest.mark.parametrize("seed", range(3))
def test_pairs_with_smaller_radius(seed):
    x, y = uniform(seed)
    assert_same_pairs(x, y, 0.15, radius=0.09)


@pytest.mark.parametrize("h", (0.125, 0.1, 0.05))
def test_particles_on_cell_boundaries(h):
    """A lattice with spacing = cell size: every particle sits on a cell edge, and the nearest neighbours are
    exactly at the radius (excluded, strict <), the diagonal ones beyond it. Then a radius slightly above
    h includes the 4-neighbours; particles at half-spacing offsets too."""
    idx = np.arange(-4, 6)
    gx, gy = np.meshgrid(idx * h, idx * h)
    x, y = gx.ravel(), gy.ravel()
    # pairs at exactly the radius are excluded by both (strict <): with dyadic h nothing is found
    got = assert_same_pairs(x, y, h)
    if h == 0.125:
        assert got.size == 0
    # a cell larger than the spacing: 4-neighbours and diagonals at 1.4 h < 1.5 h
    got = assert_same_pairs(x, y, 1.5 * h)
    n = idx.size
    assert len(got) == 2 * n * (n - 1) + 2 * (n - 1) ** 2
    # add particles exactly at cell edges of the grid that CellList builds (origin = xmin) and at half offsets
    x2 = np.concatenate((x, x + 0.5 * h, x[::3]))
    y2 = np.concatenate((y, y, y[::3] + 0.5 * h))
    assert_same_pairs(x2, y2, h)
    assert_same_pairs(x2, y2, 1.5 * h)


def test_pairs_one_ulp_inside_radius_two_cells_apart():
    """x = 1 and 4/3 on a grid from -4/3 with cell 1/3: distance 1/3 - 5.6e-17 < radius = 1/3, but the cell
    indices computed are 6 (6.999999999999999) and 8 (8.0), so the 3x3 stencil never meets the pair."""
    h = 1.0 / 3.0
    x = np.array([-4.0 / 3.0, 1.0, 4.0 / 3.0])
    y = np.zeros(3)
    assert math.hypot(x[1] - x[2], 0.0) < h
    assert brute_force_pairs(x, y, h).tolist() == [[1, 2]]
    assert CellList(x, y, h).pairs(h).tolist() == [[1, 2]]


def test_pairs_near_grid_edges_and_duplicates():
    """Particles at the grid's last cell (x = xmax lands exactly on ncx * size), and coincident particles."""
    x = np.array([0.0, 1.0, 1.0, 0.5, 0.5, 0.999999, 2.0, 2.0])
    y = np.array([0.0, 0.0, 1.0, 0.5, 0.5, 0.0, 2.0, 1.5])
    got = assert_same_pairs(x, y, 0.5)
    assert [3, 4] in got.tolist()  # coincident particles are neighbours (distance 0 < radius)


@pytest.mark.parametrize("seed", range(3))
def test_order_is_permutation_and_start_consistent(seed):
    x, y = clustered(seed)
    xmin, ymin, size, ncx, ncy = grid_bounds(x, y, 0.1)
    assert xmin == x.min() and ymin == y.min()
    assert size == pytest.approx(0.1, rel=1e-11) and size >= 0.1  # padded against round-off
    assert ncx == int((x.max() - xmin) / size) + 1 and ncy == int((y.max() - ymin) / size) + 1
    start, order = build_cell_list(x, y, xmin, ymin, size, ncx, ncy)
    assert start.shape == (ncx * ncy + 1,)
    assert start[0] == 0 and start[-1] == x.size
    assert np.all(np.diff(start) >= 0)
    np.testing.assert_array_equal(np.sort(order), np.arange(x.size))
    # each particle listed in cell c really lies in c
    for c in range(ncx * ncy):
        members = order[start[c]:start[c + 1]]
        cx, cy = c % ncx, c // ncx
        assert np.all(np.minimum(((x[members] - xmin) / size).astype(int), ncx - 1) == cx)
        assert np.all(np.minimum(((y[members] - ymin) / size).astype(int), ncy - 1) == cy)
        # counting sort is stable: original order kept inside a cell
        assert np.all(np.diff(members) > 0)
    assert np.array_equal(spatial_order(x, y, 0.1), order)


def test_nan_positions_do_not_crash():
    x, y = uniform(1, n=50)
    x = x.copy()
    y = y.copy()
    x[3] = np.nan
    y[7] = np.nan
    x[11] = np.inf
    y[12] = -np.inf
    xmin, ymin, size, ncx, ncy = grid_bounds(x, y, 0.2)
    finite = np.isfinite(x) & np.isfinite(y)
    assert xmin == x[finite].min() and ymin == y[finite].min()
    assert ncx == int((x[finite].max() - xmin) / size) + 1
    start, order = build_cell_list(x, y, xmin, ymin, size, ncx, ncy)
    np.testing.assert_array_equal(np.sort(order), np.arange(x.size))
    assert start[-1] == x.size
    # the non-finite particles are parked in cell 0; the finite ones pair exactly as brute force does
    cl = CellList(x, y, 0.2)
    pairs = cl.pairs(0.2)
    with np.errstate(invalid="ignore"):  # inf - inf in the brute-force reference
        ref = brute_force_pairs(x, y, 0.2)
    ref = ref[np.lexsort((ref[:, 1], ref[:, 0]))]
    np.testing.assert_array_equal(pairs, ref)


def test_all_nan_positions():
    x = np.full(5, np.nan)
    y = np.full(5, np.nan)
    xmin, ymin, size, ncx, ncy = grid_bounds(x, y, 0.3)
    assert (ncx, ncy) == (1, 1) and size == 0.3
    start, order = build_cell_list(x, y, xmin, ymin, size, ncx, ncy)
    assert list(start) == [0, 5]
    assert sorted(order) == list(range(5))


def test_scattered_particles_coarsen_the_grid():
    """One particle far away (a run blowing up) must not allocate a huge grid; pairs stay exact."""
    x, y = uniform(2, n=100)
    x = np.append(x, 1e7)
    y = np.append(y, -1e7)
    cl = CellList(x, y, 0.05)
    assert cl.ncx * cl.ncy <= 64 * x.size + 1024
    assert cl.size > 0.05
    got = cl.pairs(0.05)
    ref = brute_force_pairs(x, y, 0.05)
    np.testing.assert_array_equal(got, ref[np.lexsort((ref[:, 1], ref[:, 0]))])


def test_radius_larger_than_cell_is_refused():
    x, y = uniform(0, n=20)
    cl = CellList(x, y, 0.1)
    with pytest.raises(ValueError, match="exceeds the cell size"):
        cl.pairs(0.11)
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="cell_size"):
            CellList(x, y, bad)
