"""Free-surface particles of a cloud and distances to a curve (post-processing used by the scores)."""

import numpy as np
import pytest

from sphbench.evaluation.surface import distance_to_polyline, surface_particles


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
