"""Free-surface particles of a cloud and distances to a curve (post-processing used by the scores)."""

import numpy as np
import pytest

from sphbench.evaluation.surface import colour_field, distance_to_polyline, surface_contour, surface_particles


def _block(n=20, dx=0.1):
    g = (np.arange(n) + 0.5) * dx
    x, y = np.meshgrid(g, g)
    return x.ravel(), y.ravel(), dx


def test_a_square_block_has_its_outer_rows_on_the_surface():
    x, y, dx = _block()
    surface = surface_particles(x, y, dx)
    edge = (np.minimum(x, y) < dx) | (np.maximum(x, y) > 19 * dx)
    assert np.array_equal(surface, edge)


def test_mirror_lines_are_walls_not_free_surfaces():
    """Reflected across x = 0 and y = 0, the block's left and bottom rows are interior."""
    x, y, dx = _block()
    surface = surface_particles(x, y, dx, mirrors=(("x", 0.0), ("y", 0.0)))
    assert np.array_equal(surface, np.maximum(x, y) > 19 * dx)


def test_bad_arguments_are_named():
    x, y, dx = _block(4)
    with pytest.raises(ValueError, match="dx"):
        surface_particles(x, y, 0.0)
    with pytest.raises(ValueError, match="fill"):
        surface_particles(x, y, dx, fill=1.5)
    with pytest.raises(ValueError, match="mirrors"):
        surface_particles(x, y, dx, mirrors=(("z", 0.0),))


def test_distance_to_polyline_takes_the_nearest_segment_or_end():
    cx, cy = np.array([0.0, 1.0, 1.0]), np.array([0.0, 0.0, 1.0])   # an L
    d = distance_to_polyline([0.5, 2.0, -1.0, 0.9], [0.3, 0.5, 0.0, 0.5], cx, cy)
    assert d == pytest.approx([0.3, 1.0, 1.0, 0.1])


def test_colour_is_one_inside_a_lattice_a_half_on_its_edge_and_above_a_half_on_one_row():
    x, y, dx = _block(30)
    gx = np.linspace(1.0, 2.0, 41)                      # four points a spacing
    inside = colour_field(x, y, dx, gx, gx)
    # a lattice sum's mean over a lattice cell is the kernel's integral, 1 (its ripple is 1.1 % at h = 1.3 dx)
    assert inside[:-1, :-1].mean() == pytest.approx(1.0, abs=1e-4)
    assert np.abs(inside - 1.0).max() < 0.02
    top = 30 * dx                                       # the block's edge, half a spacing above its last row
    edge = colour_field(x, y, dx, gx, np.array([top - 0.25 * dx, top + 0.25 * dx]))
    assert np.all(edge[0] > 0.5) and np.all(edge[1] < 0.5)
    row = colour_field(x[y < dx], y[y < dx], dx, gx, np.array([0.5 * dx]))
    assert np.all(row > 0.5)                            # a film one particle thick is water


# a tank of 0.02 m particles over a 1/10 slope ending at a wall at x = 1
DX, WALL_X, SLOPE = 0.02, 1.0, 0.1
_N = np.hypot(SLOPE, 1.0)
WALL, BED = (WALL_X, 0.0, 1.0, 0.0), (0.0, 0.0, SLOPE / _N, -1.0 / _N)


def _tank(shape):
    g = (np.arange(60) + 0.5) * DX
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    keep = (x < WALL_X) & (y > SLOPE * x + 0.5 * DX) & shape(x, y)
    return surface_contour(x[keep], y[keep], DX, wall=WALL, solids=[BED], window=(0.3, WALL_X + 2 * DX, 0.0, 1.2))


def test_the_surface_runs_from_offshore_to_the_wall_over_a_film_on_the_wall():
    sx, sy = _tank(lambda x, y: (y < 0.16) | ((x > WALL_X - DX) & (y < 0.4)))   # a run-up film on the wall
    assert sx[0] == pytest.approx(0.3) and sy[0] == pytest.approx(0.16, abs=0.25 * DX)
    assert np.all(np.abs(sy - 0.16) < 0.25 * DX)        # the film is part of the wall, not a front
    assert sx[-1] > WALL_X - DX - 2 * DX                # it ends at the wall's band
    assert np.all(np.diff(sx) > -1e-12)


def test_a_dry_bed_reads_as_the_surface_lying_on_it():
    sx, sy = _tank(lambda x, y: y < 0.08)               # the shoreline at x = 0.8
    assert sx[-1] > WALL_X - 3 * DX
    on_bed = sx > 0.85
    assert np.all(np.abs(sy[on_bed] - (SLOPE * sx[on_bed] + DX / _N)) < DX)


def test_the_surface_goes_under_an_overturning_lip_and_spray_above_it_is_not_chosen():
    def wave(x, y):
        crest = (x > 0.5) & (x < 0.7) & (y < 0.4)
        lip = (x >= 0.7) & (x < 0.85) & (y > 0.3) & (y < 0.4)
        spray = (x < 0.4) & (y > 0.6) & (y < 0.66)      # a sheet of drops crossing the window's edge
        return (y < 0.16) | crest | lip | spray
    sx, sy = _tank(wave)
    assert sy[0] == pytest.approx(0.16, abs=0.25 * DX)
    tip = np.argmax(np.where(sy > 0.3, sx, -np.inf))   # the furthest point of the lip
    assert sx[tip] == pytest.approx(0.85, abs=DX)
    under = (sx > 0.72) & (sx < 0.83) & (np.arange(sx.size) > tip)
    assert under.any() and np.all(sy[under] < 0.3 + 0.5 * DX)   # back under the lip, then down the face
    assert sx[-1] > WALL_X - 3 * DX and sy[-1] == pytest.approx(0.16, abs=0.5 * DX)


def test_surface_contour_names_bad_arguments():
    x, y, dx = _block(4)
    with pytest.raises(ValueError, match="dx"):
        surface_contour(x, y, 0.0, wall=WALL, window=(0.0, 1.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="window"):
        surface_contour(x, y, dx, wall=WALL, window=(1.0, 0.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="spacing"):
        surface_contour(x, y, dx, wall=WALL, window=(0.0, 1.0, 0.0, 1.0), spacing=0.0)
    with pytest.raises(ValueError, match="standoff"):
        surface_contour(x, y, dx, wall=WALL, window=(0.0, 1.0, 0.0, 1.0), standoff=-1.0)
