"""Impact clock and windowed scores of wall-pressure histories (the Kimmoun impact, thesis 4.4 and 5.6).

The experiment's time origin is "the first instant of the impact". A simulation is put on that clock by a
rule applied to its own wall pressure, never by hand:

    onset = the first upward crossing of ``fraction`` x (the first peak), where the first peak is the
            maximum within ``peak_window`` seconds after the signal first exceeds ``threshold``, found
            within ``peak_window`` before that (an impact's rise); where the signal stays above that level
            longer, the onset is the threshold's own crossing,

with the crossing interpolated linearly between samples. The threshold keeps the quiet approach (hydrostatic
rise, acoustic noise) out; the fraction puts the origin at the foot of the rise rather than at the threshold,
so the clock does not depend on how high the threshold was set (a test checks it). Only crossings within
``window`` (the span the wave can reach the wall in, from its celerity) count, and only as rises through the
threshold: a spike outside it, from the start-up's acoustics or a splash, is not the impact, nor is a reading
already above the threshold when the window opens (a background).
"""

from __future__ import annotations

import numpy as np


def _series(t, p):
    t = np.asarray(t, dtype=float)
    p = np.asarray(p, dtype=float)
    if t.ndim != 1 or t.shape != p.shape or t.size < 2:
        raise ValueError(f"t, p: must be 1-D of the same length >= 2, got shapes {t.shape} and {p.shape}")
    if not np.all(np.diff(t) > 0):
        raise ValueError("t: must be strictly increasing")
    return t, p


def impact_onset(t, p, threshold, *, fraction=0.1, peak_window=0.005, window=None):
    """Onset time of the impact (module docstring); ValueError if the signal never exceeds ``threshold``
    (within ``window`` = (earliest, latest) threshold crossing, when given)."""
    t, p = _series(t, p)
    if not 0.0 < fraction < 1.0:
        raise ValueError(f"fraction: must be in (0, 1), got {fraction!r}")
    if not peak_window > 0.0:
        raise ValueError(f"peak_window: must be positive, got {peak_window!r}")
    allowed = np.ones(t.size, bool) if window is None else (t >= window[0]) & (t <= window[1])
    reaching = p >= threshold
    if window is not None:   # a rise through the threshold inside the window; a reading above it already
        reaching[1:] &= ~reaching[:-1]   # when the window opens is a background, not the impact's rise
        reaching[0] = False
    above = np.nonzero(reaching & allowed)[0]
    if above.size == 0:
        span = "" if window is None else f" within [{window[0]:g}, {window[1]:g}] s"
        peak = np.nanmax(p[allowed]) if allowed.any() else np.nan
        rises = "reaches" if window is None else "rises through"
        raise ValueError(f"threshold: the pressure never {rises} {threshold:g}{span} (max {peak:g})")
    first = int(above[0])
    in_window = (t >= t[first]) & (t <= t[first] + peak_window)
    peak = float(p[in_window].max())
    level = fraction * peak
    # walk back down the rise to the crossing of the level, no further than an impact's rise lasts
    # (peak_window) nor out of the window
    earliest = t[first] - peak_window if window is None else max(t[first] - peak_window, window[0])
    k = first
    while k > 0 and p[k - 1] >= level and t[k - 1] >= earliest:
        k -= 1
    if k == 0:
        return float(t[0])
    if p[k - 1] >= level:
        # above the level for longer than a rise (a background, such as a closed tank's compressed air, under
        # a small peak): the foot is not the impact's, so the onset is the threshold's own crossing
        return _upward_crossing(t, p, first, threshold)
    return float(t[k - 1] + (level - p[k - 1]) * (t[k] - t[k - 1]) / (p[k] - p[k - 1]))


def _upward_crossing(t, p, k, level) -> float:
    """The time p rises through ``level`` between samples k - 1 and k (t[k] where p[k - 1] is not below it)."""
    if k == 0 or p[k - 1] >= level:
        return float(t[k])
    return float(t[k - 1] + (level - p[k - 1]) * (t[k] - t[k - 1]) / (p[k] - p[k - 1]))


def window_statistic(t, p, window, statistic="max"):
    """``max`` or ``mean`` of the samples with window[0] <= t <= window[1]; ValueError if there are none."""
    t, p = _series(t, p)
    lo, hi = window
    inside = (t >= lo) & (t <= hi)
    if not inside.any():
        raise ValueError(f"window: no sample in [{lo:g}, {hi:g}] s (the series covers [{t[0]:g}, {t[-1]:g}])")
    if statistic == "max":
        return float(p[inside].max())
    if statistic == "mean":
        return float(p[inside].mean())
    raise ValueError(f"statistic: must be 'max' or 'mean', got {statistic!r}")


def spurious_peaks(t, p, times, plateau_window, *, half_width=0.005, factor=1.5):
    """The peaks near ``times`` that stand above ``factor`` x the plateau's mean: [(time, value), ...].

    The thesis's single-phase runs show two such peaks (near 0.025 and 0.035 s) when the air cavity closes
    with no air in it; a two-phase run should show none."""
    plateau = window_statistic(t, p, plateau_window, "mean")
    t, p = _series(t, p)
    found = []
    for centre in times:
        inside = np.nonzero((t >= centre - half_width) & (t <= centre + half_width))[0]
        if inside.size == 0:
            continue
        k = int(inside[np.argmax(p[inside])])
        if p[k] > factor * max(plateau, 0.0) and p[k] > 0.0:
            found.append((float(t[k]), float(p[k])))
    return found


# ---------------------------------------------------------------------------------------------------------
# Impact type from the wave's shape (thesis 1.3.1, Fig. 4.13; after Hattori et al. 1994 and Kimmoun et al.)

IMPACT_TYPES = ("slosh", "flip-through", "air pocket", "aerated")


def _segments_cross(p1, p2, q1, q2) -> bool:
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    return d1 * d2 < 0 and d3 * d4 < 0


def classify_impact(x, y, x_wall, *, tolerance, pocket_fraction=0.05, steep_degrees=60.0):
    """The impact type of a free surface at the instant its crest reaches the wall.

    ``x, y``: the free surface as a polyline from offshore to the wall (it may overturn: x need not grow);
    ``x_wall``: the wall's abscissa (the water is on the side x < x_wall); ``tolerance``: the distance that
    counts as contact (a particle spacing). The rule, in order:

    * the surface is single-valued (x never decreases): the wave meets the wall without overturning. If its
      front within 2 ``tolerance`` of the wall rises steeper than ``steep_degrees``, trough and crest meet at
      the wall: **flip-through**; otherwise the run-up leads the crest up the wall: **slosh**;
    * it overturns and the lip has fallen on the surface before the wall (the polyline crosses itself, or
      the tip, short of the wall, lies within ``tolerance`` of a part of the surface more than
      3 ``tolerance`` away along it): broken before the wall, **aerated**;
    * it overturns onto the wall: the air under the lip, closed by the wall from the water at the wall (the
      polyline's last point) up to the tip, is the pocket; **air pocket** if its area exceeds
      ``pocket_fraction`` x (crest height above the water at the wall)^2, else **flip-through** (the air
      was expelled).

    Returns (type, details) with the pocket area (m^2), whether it overturned, and the tip (x, y).
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.ndim != 1 or x.shape != y.shape or x.size < 3:
        raise ValueError(f"x, y: the surface needs >= 3 points as two 1-D arrays, got {x.shape}, {y.shape}")
    if not tolerance > 0:
        raise ValueError(f"tolerance: must be positive, got {tolerance!r}")
    if np.any(x > x_wall + tolerance):
        raise ValueError(f"x: the surface must stay on the water side x <= x_wall = {x_wall:g}")
    details = {"pocket_area": 0.0, "overturned": False, "tip": (float(x[-1]), float(y[-1]))}
    backwards = np.nonzero(np.diff(x) < -1e-12)[0]
    if backwards.size == 0:
        near = x >= x_wall - 2.0 * tolerance
        dxs, dys = np.diff(x[near]), np.diff(y[near])
        angle = np.degrees(np.arctan2(np.abs(dys), np.maximum(dxs, 1e-300))).max() if dxs.size else 0.0
        details["front_angle_deg"] = float(angle)
        return ("flip-through" if angle > steep_degrees else "slosh"), details
    details["overturned"] = True
    # along the surface from offshore: the back of the wave, the crest, the lip's tip (where x first turns
    # back), the lip's underside, the front face and the trough down to the water at the wall
    tip = int(backwards[0])
    details["tip"] = (float(x[tip]), float(y[tip]))
    pts = np.column_stack((x, y))
    for i in range(x.size - 1):          # a lip that has touched down makes the surface cross itself
        for j in range(i + 2, x.size - 1):
            if _segments_cross(pts[i], pts[i + 1], pts[j], pts[j + 1]):
                return "aerated", details
    arc = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))))
    far_on_arc = np.abs(arc - arc[tip]) > 3.0 * tolerance
    touch = np.hypot(x - x[tip], y - y[tip])[far_on_arc].min() < tolerance
    if x[tip] < x_wall - tolerance:
        if touch:                        # the lip fell on the face before the wall: broken, aerated
            return "aerated", details
        raise ValueError("x: the overturning lip has not reached the wall; classify at the impact instant")
    # the pocket: the air under the lip, closed by the wall from the water at the wall up to the tip
    ring = np.vstack((pts[tip:], [[x_wall, y[-1]], [x_wall, y[tip]]]))
    area = 0.5 * abs(np.dot(ring[:, 0], np.roll(ring[:, 1], -1)) - np.dot(ring[:, 1], np.roll(ring[:, 0], -1)))
    details["pocket_area"] = float(area)
    height = float(y.max() - y[-1])
    return ("air pocket" if area > pocket_fraction * height ** 2 else "flip-through"), details
