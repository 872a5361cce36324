"""Free surface of a particle cloud, and its distance to a reference curve (post-processing, not the solver).

A particle is on the free surface when its neighbourhood is markedly emptier than the interior's: fewer
than ``fill`` times the median neighbour count within ``2.5 dx`` (on a square lattice: 13 of 21 in the
outer row, 18 in the next). Walls and symmetry planes are not free surfaces, so the caller passes them as
mirror lines: the cloud is reflected across each before counting.

Where the shape of the surface matters more than which particles lie on it (an overturning lip, a film one
particle thick running up a wall), ``surface_contour`` gives it as a curve: the level line 1/2 of the water's
colour (a kernel sum that is 1 inside the water and 0 outside), with the walls as solids.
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


# ---------------------------------------------------------------------------------------------------------
# The free surface as a level line of the water's colour (for shapes that a particle chain cannot follow:
# films one particle thick, overturning lips)

def _wendland(q, h):
    """Wendland C2 kernel in 2D with support 2h (integral 1)."""
    s = np.clip(1.0 - 0.5 * q, 0.0, None)
    return 7.0 / (4.0 * np.pi * h * h) * s ** 4 * (2.0 * q + 1.0)


def colour_field(x, y, dx, gx, gy, *, smoothing=1.3):
    """The particles' colour sum_j W(|g - x_j|) dx^2 (Wendland C2 with h = ``smoothing`` dx) on the grid
    ``gx`` x ``gy`` (uniform, increasing; rows are y, columns x). With h = 1.3 dx: 1 within 1.1 % inside a
    lattice of spacing dx, 1/2 on its flat edge, 0.57 on a single row (a film one particle thick is water)."""
    h = smoothing * dx
    step = gx[1] - gx[0]
    reach = int(np.ceil(2.0 * h / step))
    ix = np.rint((x - gx[0]) / step).astype(np.int64)
    iy = np.rint((y - gy[0]) / step).astype(np.int64)
    colour = np.zeros(gy.size * gx.size)
    for ox in range(-reach, reach + 1):
        for oy in range(-reach, reach + 1):
            i, j = ix + ox, iy + oy
            inside = (i >= 0) & (i < gx.size) & (j >= 0) & (j < gy.size)
            i, j = i[inside], j[inside]
            r = np.hypot(gx[i] - x[inside], gy[j] - y[inside])
            colour += np.bincount(j * gx.size + i, _wendland(r / h, h) * dx * dx, colour.size)
    return colour.reshape(gy.size, gx.size)


def _signed_distance(px, py, line):
    """Distance of points into the solid half-plane of ``line`` = (x0, y0, nx, ny), n the unit normal that
    points into the solid (negative on the water's side)."""
    x0, y0, nx, ny = line
    return (px - x0) * nx + (py - y0) * ny


def surface_contour(x, y, dx, *, wall, solids=(), window, standoff=1.0, spacing=0.5):
    """The free surface of water particles (x, y) as the colour's level 1/2: a polyline that enters the
    ``window`` (xlo, xhi, ylo, yhi) across its left edge and follows the surface (overturning or not) until it
    reaches ``wall``.

    ``wall`` and ``solids`` (the bed): solid half-planes, each a line (x0, y0, nx, ny) with the unit normal n
    pointing into the solid. The particles keep about dx/2 off a wall, so the band within ``standoff`` dx of
    a solid counts as water (colour 1): a wall is no free surface, a dry bed reads as the surface lying on
    it, and a film thinner than the band is part of the solid it covers (a run-up film on the wall is not the
    wave's front). The grid's step is ``spacing`` dx. Returns (x, y), empty when no surface crosses the
    window's left edge.
    """
    from contourpy import contour_generator

    if not dx > 0:
        raise ValueError(f"dx: must be positive, got {dx!r}")
    xlo, xhi, ylo, yhi = window
    if not 0.0 < spacing <= 1.0:
        raise ValueError(f"spacing: must be in (0, 1] (the grid's step / dx), got {spacing!r}")
    if not standoff >= 0.0:
        raise ValueError(f"standoff: must be >= 0 (in dx), got {standoff!r}")
    step = spacing * dx
    if not (xhi - xlo >= step and yhi - ylo >= step):
        raise ValueError(f"window: must be (xlo, xhi, ylo, yhi) at least one grid step ({step:g}) wide and high, "
                         f"got {window!r}")
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    gx = np.arange(xlo, xhi + 0.5 * step, step)
    gy = np.arange(ylo, yhi + 0.5 * step, step)
    colour = colour_field(x, y, dx, gx, gy)
    px, py = np.meshgrid(gx, gy)
    band = -standoff * dx
    for solid in (wall, *solids):
        colour[_signed_distance(px, py, solid) > band] = 1.0

    def in_solid(point):
        return any(_signed_distance(point[0], point[1], s) > band for s in (wall, *solids))

    starts = []
    for line in contour_generator(gx, gy, colour).lines(0.5):
        for end in (0, -1):
            if abs(line[end][0] - gx[0]) < 1e-6 * step and not in_solid(line[end]):
                starts.append((line[end][1], line if end == 0 else line[::-1]))
    if not starts:
        return np.empty(0), np.empty(0)
    line = min(starts, key=lambda s: s[0])[1]   # the lowest crossing: spray above it is not the surface
    reached = np.nonzero(_signed_distance(line[:, 0], line[:, 1], wall) > band - 1.5 * step)[0]
    if reached.size:
        line = line[:reached[0] + 1]
    return line[:, 0].copy(), line[:, 1].copy()
