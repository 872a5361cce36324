"""Impact clock and windowed scores of wall-pressure histories (the Kimmoun impact, thesis 4.4 and 5.6).

The experiment's time origin is "the first instant of the impact". A simulation is put on that clock by a
rule applied to its own wall pressure, never by hand:

    onset = the first upward crossing of ``fraction`` x (the first peak), where the first peak is the
            maximum within ``peak_window`` seconds after the signal first exceeds ``threshold``,

with the crossing interpolated linearly between samples. The threshold keeps the quiet approach (hydrostatic
rise, acoustic noise) out; the fraction puts the origin at the foot of the rise rather than at the threshold,
so the clock does not depend on how high the threshold was set (a test checks it).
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


def impact_onset(t, p, threshold, *, fraction=0.1, peak_window=0.005):
    """Onset time of the impact (module docstring); ValueError if the signal never exceeds ``threshold``."""
    t, p = _series(t, p)
    if not 0.0 < fraction < 1.0:
        raise ValueError(f"fraction: must be in (0, 1), got {fraction!r}")
    if not peak_window > 0.0:
        raise ValueError(f"peak_window: must be positive, got {peak_window!r}")
    above = np.nonzero(p >= threshold)[0]
    if above.size == 0:
        raise ValueError(f"threshold: the pressure never reaches {threshold:g} (max {np.nanmax(p):g})")
    first = int(above[0])
    in_window = (t >= t[first]) & (t <= t[first] + peak_window)
    peak = float(p[in_window].max())
    level = fraction * peak
    k = first
    while k > 0 and p[k - 1] >= level:   # walk back down the rise to the crossing of the level
        k -= 1
    if k == 0:
        return float(t[0])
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
