"""Free surface of a particle cloud, and its distance to a reference curve (post-processing, not the solver).

A particle is on the free surface when its neighbourhood is markedly emptier than the interior's: fewer
than ``fill`` times the median neighbour count within ``2.5 dx`` (on a square lattice: 13 of 21 in the
outer row, 18 in the next). Walls and symmetry planes are not free surfaces, so the caller passes them as
mirror lines: the cloud is reflected across each before counting.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def surface_particles(x, y, dx, *, mirrors=(), fill=0.7, radius=2.5, interior=None):
    """Boolean mask of the particles on the free surface.

    ``mirrors``: lines ``("x", x0)`` or ``("y", y0)`` across which the cloud is reflected (walls and
    symmetry planes, whose particles must not count as surface particles). ``interior``: the neighbour
    count of a full neighbourhood (21 on a square lattice within 2.5 dx); by default the cloud's median,
    which a thin sheet (a few particles thick) would pull down.
    """
    if not dx > 0:
        raise ValueError(f"dx: must be positive, got {dx!r}")
    if not 0.0 < fill < 1.0:
        raise ValueError(f"fill: must be in (0, 1), got {fill!r}")
    pts = np.column_stack((np.asarray(x, float), np.asarray(y, float)))
    images = [pts]
    for axis, at in mirrors:
        if axis not in ("x", "y"):
            raise ValueError(f"mirrors: axis must be 'x' or 'y', got {axis!r}")
        image = pts.copy()
        col = 0 if axis == "x" else 1
        image[:, col] = 2.0 * at - image[:, col]
        images.append(image)
    tree = cKDTree(np.concatenate(images))
    counts = np.array([len(n) for n in tree.query_ball_point(pts, radius * dx)])
    return counts < fill * (np.median(counts) if interior is None else interior)


def distance_to_polyline(px, py, cx, cy):
    """Distance of each point (px, py) to the polyline through (cx, cy)."""
    p = np.column_stack((np.asarray(px, float), np.asarray(py, float)))[:, None, :]
    a = np.column_stack((cx, cy))[:-1][None, :, :]
    b = np.column_stack((cx, cy))[1:][None, :, :]
    ab = b - a
    length2 = np.maximum((ab * ab).sum(axis=2), 1e-300)
    s = np.clip(((p - a) * ab).sum(axis=2) / length2, 0.0, 1.0)
    nearest = a + s[..., None] * ab
    return np.sqrt(((p - nearest) ** 2).sum(axis=2)).min(axis=1)
