"""What a user of a gauge or a pressure sensor reads from a measured record, compared with a prediction.

Two kinds of comparison, both on the reference's clock (a prediction's sample at t is set at t + shift):

* :func:`envelope_errors`: a time-tolerant distance. Each sample is compared with the reference's range
  (min to max) over t +- ``tau``; inside it the sample is right, outside it its distance to the range counts.
  With ``tau`` the experiment's timing uncertainty, a prediction whose events are as well timed as the
  record's own pays nothing for timing, and a prediction late by much more than ``tau`` pays the whole
  difference (a plain RMS pays twice for a peak a few ms off: once where it is, once where it is not).
* :func:`impact_features`: the impact's peak (value and time), its impulse (the time integral over the
  impact window) and the mean level after it (the quasi-static plateau), each over a stated window.

Pure numpy; nothing here knows a case or the solver.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import maximum_filter1d, minimum_filter1d


def _sorted_unique(t, v):
    """(t, v) as float arrays sorted in time, repeated times dropped (a digitised curve may repeat one)."""
    t, v = np.asarray(t, float), np.asarray(v, float)
    order = np.argsort(t, kind="stable")
    t, v = t[order], v[order]
    keep = np.concatenate(([True], np.diff(t) > 0))
    return t[keep], v[keep]


def reference_envelope(t_ref, ref, times, tau, resolution=1e-3):
    """(low, high): the reference's min and max over [t - tau, t + tau] at each of ``times``.

    The reference is read on a uniform grid of ``resolution`` seconds (linear between its samples), so its
    extremes between samples count as a digitised curve draws them."""
    t_ref, ref = _sorted_unique(t_ref, ref)
    if tau < 0:
        raise ValueError(f"tau: must be >= 0, got {tau!r}")
    grid = np.arange(t_ref[0], t_ref[-1] + 0.5 * resolution, resolution)
    dense = np.interp(grid, t_ref, ref)
    width = 2 * int(round(tau / resolution)) + 1
    low = minimum_filter1d(dense, width, mode="nearest")
    high = maximum_filter1d(dense, width, mode="nearest")
    times = np.asarray(times, float)
    return np.interp(times, grid, low), np.interp(times, grid, high)


def envelope_errors(t, values, t_ref, ref, window, shift, tau, scale=1.0) -> float:
    """RMS over the samples inside ``window`` (reference clock) of the distance from each sample to the
    reference's range over +-``tau`` around it, divided by ``scale``. NaN where fewer than 2 samples fall in
    the window (the prediction does not cover it)."""
    t, values = np.asarray(t, float), np.asarray(values, float)
    on_ref = t + shift
    inside = (on_ref >= window[0]) & (on_ref <= window[1])
    if np.count_nonzero(inside) < 2:
        return math.nan
    low, high = reference_envelope(t_ref, ref, on_ref[inside], tau)
    v = values[inside]
    distance = np.maximum(low - v, 0.0) + np.maximum(v - high, 0.0)
    return float(np.sqrt(np.mean(distance * distance)) / scale)


@dataclass(frozen=True)
class ImpactFeatures:
    """An impact record's features: peak value and its time, impulse (integral of the signal over the impact
    window, signal x s) and plateau (time mean over the plateau window). NaN where the record has no sample
    in a window."""

    peak: float
    peak_time: float
    impulse: float
    plateau: float


def _trapezoid_over(t, v, lo, hi):
    """Integral of the linear interpolant of (t, v) from lo to hi (zero outside the samples' span)."""
    inner = (t > lo) & (t < hi)
    ts = np.concatenate(([lo], t[inner], [hi]))
    vs = np.interp(ts, t, v, left=0.0, right=0.0)
    return float(np.sum(0.5 * (vs[1:] + vs[:-1]) * np.diff(ts)))


def impact_features(t, values, impact_window, plateau_window) -> ImpactFeatures:
    """The features of a record on its own clock: the largest sample within ``impact_window`` and its time,
    the integral over ``impact_window``, the time mean over ``plateau_window`` (NaN where the record does not
    cover a window)."""
    t, v = _sorted_unique(t, values)
    lo, hi = impact_window
    in_impact = (t >= lo) & (t <= hi)
    if in_impact.any():
        k = int(np.flatnonzero(in_impact)[np.argmax(v[in_impact])])
        peak, peak_time = float(v[k]), float(t[k])
    else:
        peak = peak_time = math.nan
    covered = t[0] <= lo and t[-1] >= hi
    impulse = _trapezoid_over(t, v, lo, hi) if covered else math.nan
    a, b = plateau_window   # a time mean: a digitised record's samples are not evenly spaced
    plateau = _trapezoid_over(t, v, a, b) / (b - a) if t[0] <= a and t[-1] >= b else math.nan
    return ImpactFeatures(peak, peak_time, impulse, plateau)
