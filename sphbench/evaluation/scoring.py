"""Error metrics and convergence analysis shared by every benchmark case.

Everything here is pure numpy/scipy and independent of the SPH solver:

* :class:`Metric` -- one scored quantity (value, error, tolerance, pass/fail).
* Error norms -- :func:`rms`, :func:`profile_errors` (spatial profiles) and
  :func:`series_errors` (time series), returning :class:`Errors`.
* Time alignment -- :func:`align_time` (best shift against a reference whose
  clock origin is arbitrary) and :func:`align_by_threshold` (arrival time of a
  front).
* Convergence -- :func:`observed_order`, :func:`falls`, :func:`order_band`,
  :func:`richardson`, :func:`grid_convergence_index`,
  :func:`extrapolation_spread`, and the containers :class:`ConvergenceStudy`
  and :class:`WorkPrecision`.

Conventions
-----------
``h`` is a resolution length (particle spacing); the *fine* solution is the
one with the smallest ``h``.  Inputs may be given in any order.  Differences
are ``simulation - reference``.  Bad input raises ``ValueError`` whose message
starts with the offending parameter name.

Non-monotone (oscillatory) convergence is not extrapolated: when the observed
order is to be estimated and the successive differences change sign,
:class:`OscillatoryConvergenceError` (a ``ValueError``) is raised.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

__all__ = [
    "Metric",
    "verdict_of",
    "metric_verdict",
    "VERDICTS",
    "Errors",
    "Alignment",
    "OrderFit",
    "RichardsonEstimate",
    "GCI",
    "OscillatoryConvergenceError",
    "rms",
    "profile_errors",
    "series_errors",
    "align_time",
    "align_by_threshold",
    "refined_peak",
    "observed_order",
    "ORDER_SCATTER",
    "falls",
    "order_band",
    "extrapolation_spread",
    "richardson",
    "grid_convergence_index",
    "ConvergenceStudy",
    "WorkPrecision",
]


class OscillatoryConvergenceError(ValueError):
    """Successive grid differences change sign, so no order can be observed."""


# --------------------------------------------------------------------------
# input checking


def _array(name, a, *, min_len=1):
    """Return ``a`` as a finite 1-D float array of at least ``min_len`` items."""
    try:
        arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a sequence of numbers") from None
    if arr.ndim != 1:
        raise ValueError(f"{name}: must be one-dimensional, got shape {arr.shape}")
    if arr.size < min_len:
        raise ValueError(f"{name}: need at least {min_len} values, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite")
    return arr


def _same_length(name, arr, other_name, other):
    if arr.size != other.size:
        raise ValueError(
            f"{name}: length {arr.size} does not match {other_name} (length {other.size})"
        )


def _increasing(name, arr):
    if arr.size > 1 and not np.all(np.diff(arr) > 0):
        raise ValueError(f"{name}: must be strictly increasing")


def _positive_scalar(name, x):
    x = float(x)
    if not (math.isfinite(x) and x > 0):
        raise ValueError(f"{name}: must be positive and finite, got {x}")
    return x


def _json_float(x):
    """Python float for JSON; NaN and +-inf (not valid JSON) become None."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


# --------------------------------------------------------------------------
# scored quantity


PASS, FAIL, REPORTED_VERDICT = "pass", "fail", "reported"
# a chaotic metric's one run (``Metric.chaotic``), or an ensemble whose interval straddles the bar
# (``sphbench.evaluation.ensemble``): neither passed nor failed
INDETERMINATE = "indeterminate"
VERDICTS = (PASS, FAIL, INDETERMINATE, REPORTED_VERDICT)


@dataclass(frozen=True)
class Metric:
    """One scored quantity of a benchmark case, with a three-valued verdict.

    ``error`` is a non-negative magnitude (or NaN when it could not be
    computed, e.g. the run blew up or the water never arrived) compared
    against ``tolerance``.  A metric with ``tolerance=None`` has no bar that
    can be defended: it is *reported* (``passed`` is None), never passed.
    ``source`` names where the bar comes from (a reference's accuracy, an
    experiment's repeatability, a derivation), or, for a reported metric,
    why it has none.

    ``chaotic``: the metric changes by a sizeable part of its bar between
    runs that differ only at round-off (its case's declaration says where
    that was measured). One run's barred verdict is then ``"indeterminate"``:
    ``passed`` still says whether this run's error is within the bar, but
    only an ensemble of twins (``sphbench.evaluation.ensemble``) judges it.
    """

    name: str
    value: float
    reference: float | None
    error: float
    tolerance: float | None
    unit: str = ""
    description: str = ""
    lower_is_better: bool = True
    source: str = ""
    chaotic: bool = False

    def __post_init__(self):
        err = float(self.error)
        if err < 0:  # NaN compares False and is allowed
            raise ValueError(f"error: must be non-negative or NaN, got {err}")
        if self.tolerance is not None:
            tol = float(self.tolerance)
            if not (math.isfinite(tol) and tol >= 0):
                raise ValueError(f"tolerance: must be finite and non-negative, or None for a reported "
                                 f"metric, got {tol}")

    @property
    def barred(self) -> bool:
        return self.tolerance is not None

    @property
    def passed(self) -> bool | None:
        """``error <= tolerance``; a NaN error never passes; None for a reported metric."""
        if self.tolerance is None:
            return None
        return bool(float(self.error) <= float(self.tolerance))

    @property
    def verdict(self) -> str:
        """``"pass"``, ``"fail"``, ``"reported"``, or ``"indeterminate"`` for a barred chaotic metric."""
        if self.chaotic and self.tolerance is not None:
            return INDETERMINATE
        return verdict_of(self.passed)

    def to_dict(self) -> dict:
        """JSON-serialisable dict; non-finite numbers become ``None``."""
        return {
            "name": str(self.name),
            "value": _json_float(self.value),
            "reference": _json_float(self.reference),
            "error": _json_float(self.error),
            "tolerance": _json_float(self.tolerance),
            "passed": self.passed,
            "verdict": self.verdict,
            "unit": str(self.unit),
            "description": str(self.description),
            "source": str(self.source),
            "chaotic": bool(self.chaotic),
        }


def verdict_of(passed) -> str:
    """The verdict word of a ``passed`` value (True, False or None)."""
    return REPORTED_VERDICT if passed is None else (PASS if passed else FAIL)


def metric_verdict(row: dict) -> str:
    """Verdict of a metric row (``Metric.to_dict()``, possibly read from an older file, where a metric
    without a bar was written with an infinite (JSON null) tolerance and ``passed: true``)."""
    if row.get("tolerance") is None:
        return REPORTED_VERDICT
    if row.get("chaotic"):   # one run of a chaotic metric is not a verdict
        return INDETERMINATE
    return verdict_of(row.get("passed"))


# --------------------------------------------------------------------------
# error norms


@dataclass(frozen=True)
class Errors:
    """Norms of ``simulation - reference`` divided by a scale.

    ``l2`` is the RMS difference, ``linf`` the largest absolute difference,
    ``bias`` the mean (signed) difference, ``n`` the number of points used.
    """

    l2: float
    linf: float
    bias: float
    n: int


def rms(a) -> float:
    """Root mean square ``sqrt(mean(a**2))`` of a non-empty finite array."""
    arr = _array("a", a)
    return float(np.sqrt(np.mean(arr * arr)))


def _compare(name, x, values, x_ref, ref, lo, hi, scale):
    """Errors of ``values`` at the points of ``x`` inside ``[lo, hi]``."""
    inside = (x >= lo) & (x <= hi)
    n = int(np.count_nonzero(inside))
    if n < 2:
        raise ValueError(
            f"{name}: need at least 2 points overlapping the reference range "
            f"[{lo:g}, {hi:g}], got {n}"
        )
    diff = values[inside] - np.interp(x[inside], x_ref, ref)
    return Errors(
        l2=float(np.sqrt(np.mean(diff * diff)) / scale),
        linf=float(np.max(np.abs(diff)) / scale),
        bias=float(np.mean(diff) / scale),
        n=n,
    )


def _checked_samples(x_name, x, values, ref_name, x_ref, ref):
    """Validated (x, values, x_ref, ref) arrays: equal lengths, at least two reference points, x_ref increasing."""
    x = _array(x_name, x)
    values = _array("values", values)
    _same_length("values", values, x_name, x)
    x_ref = _array(ref_name, x_ref, min_len=2)
    ref = _array("ref", ref)
    _same_length("ref", ref, ref_name, x_ref)
    _increasing(ref_name, x_ref)
    return x, values, x_ref, ref


def profile_errors(x, values, x_ref, ref, scale=1.0) -> Errors:
    """Errors of a sampled profile against a reference profile.

    The reference is interpolated linearly onto the sample abscissae ``x``;
    only samples inside the reference range are used (no extrapolation).
    ``x`` may be in any order; ``x_ref`` must be strictly increasing.
    Dividing by ``scale`` makes the norms dimensionless.
    """
    x, values, x_ref, ref = _checked_samples("x", x, values, "x_ref", x_ref, ref)
    scale = _positive_scalar("scale", scale)
    return _compare("x", x, values, x_ref, ref, x_ref[0], x_ref[-1], scale)


def _window(window):
    if window is None:
        return -math.inf, math.inf
    try:
        t0, t1 = (float(w) for w in window)
    except (TypeError, ValueError):
        raise ValueError(f"window: must be a pair (t0, t1), got {window!r}") from None
    if not (t0 < t1) or math.isnan(t0) or math.isnan(t1):
        raise ValueError(f"window: need t0 < t1, got ({t0}, {t1})")
    return t0, t1


def _series_inputs(t, values, t_ref, ref, window, scale):
    t, values, t_ref, ref = _checked_samples("t", t, values, "t_ref", t_ref, ref)
    t0, t1 = _window(window)
    lo, hi = max(t_ref[0], t0), min(t_ref[-1], t1)
    if not lo < hi:
        raise ValueError(
            f"window: ({t0:g}, {t1:g}) does not overlap the reference "
            f"[{t_ref[0]:g}, {t_ref[-1]:g}]"
        )
    return t, values, t_ref, ref, lo, hi, _positive_scalar("scale", scale)


def series_errors(t, values, t_ref, ref, window=None, shift=0.0, scale=1.0) -> Errors:
    """Errors of a time series against a reference time series.

    Sample ``i`` is compared with the reference (linearly interpolated) at
    time ``t[i] + shift``; only samples whose shifted time lies inside the
    reference range and inside ``window=(t0, t1)`` (reference clock) count.
    """
    t, values, t_ref, ref, lo, hi, scale = _series_inputs(t, values, t_ref, ref, window, scale)
    shift = float(shift)
    if not math.isfinite(shift):
        raise ValueError(f"shift: must be finite, got {shift}")
    return _compare("t", t + shift, values, t_ref, ref, lo, hi, scale)


# --------------------------------------------------------------------------
# time alignment


@dataclass(frozen=True)
class Alignment:
    """Best time shift (added to the simulation clock) and the errors there."""

    shift: float
    errors: Errors


def align_time(
    t, values, t_ref, ref, shift_range, window=None, scale=1.0, samples=400
) -> Alignment:
    """Shift in ``shift_range=(lo, hi)`` minimising the l2 of :func:`series_errors`.

    For references whose clock origin is arbitrary (measured data).  A scan
    of ``samples`` equally spaced shifts locates the basin, then a bounded
    Brent search (``minimize_scalar(method="bounded")``) refines it within
    one scan step either side.  Shifts leaving fewer than 2 overlapping
    points are skipped.  With a ``window``, points entering/leaving it make
    the objective slightly discontinuous; keep the window where the signals
    are quiet.  The overlap shrinks as the shift grows, so keep
    ``shift_range`` narrow enough that every candidate still overlaps the
    event of interest (else a shift comparing only quiet tails can win).
    """
    t, values, t_ref, ref, win_lo, win_hi, scale = _series_inputs(
        t, values, t_ref, ref, window, scale
    )
    try:
        lo, hi = (float(s) for s in shift_range)
    except (TypeError, ValueError):
        raise ValueError(f"shift_range: must be a pair (lo, hi), got {shift_range!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"shift_range: need finite lo < hi, got ({lo}, {hi})")
    samples = int(samples)
    if samples < 3:
        raise ValueError(f"samples: need at least 3, got {samples}")

    def l2(shift):
        try:  # inputs are validated once above
            return _compare("t", t + shift, values, t_ref, ref, win_lo, win_hi, scale).l2
        except ValueError:  # fewer than 2 overlapping points at this shift
            return math.inf

    grid = np.linspace(lo, hi, samples)
    costs = np.array([l2(s) for s in grid])
    if not np.any(np.isfinite(costs)):
        raise ValueError(
            f"shift_range: no shift in ({lo:g}, {hi:g}) overlaps the reference"
        )
    k = int(np.argmin(costs))
    step = grid[1] - grid[0]
    a, b = max(lo, grid[k] - step), min(hi, grid[k] + step)
    res = minimize_scalar(
        l2, bounds=(a, b), method="bounded", options={"xatol": 1e-10 * (hi - lo)}
    )
    best = float(res.x) if res.fun <= costs[k] else float(grid[k])
    return Alignment(best, series_errors(t, values, t_ref, ref, window, best, scale))


def refined_peak(t, values, index):
    """Time and value of a sampled maximum at ``index``, refined by the parabola through it and its two
    neighbours (sampling a crest every dt misses its top by up to (dt/2)^2 |f''|/2; the parabola leaves an
    error of third order in dt). At either end of the series the sample itself is returned."""
    t, values = _array("t", t, min_len=1), _array("values", values, min_len=1)
    _same_length("values", values, "t", t)
    k = int(index)
    if not 0 <= k < t.size:
        raise ValueError(f"index: must be in [0, {t.size - 1}], got {index!r}")
    if k == 0 or k == t.size - 1:
        return float(t[k]), float(values[k])
    (t0, t1, t2), (f0, f1, f2) = t[k - 1:k + 2], values[k - 1:k + 2]
    # Newton form of the parabola: f1 + d1 (t - t1) + c (t - t1)(t - t0)
    d1 = (f1 - f0) / (t1 - t0)
    c = ((f2 - f1) / (t2 - t1) - d1) / (t2 - t0)
    if not c < 0.0:   # not a strict local maximum of the samples: nothing to refine
        return float(t1), float(f1)
    tv = 0.5 * (t0 + t1) - d1 / (2.0 * c)
    tv = min(max(tv, t0), t2)
    return float(tv), float(f1 + d1 * (tv - t1) + c * (tv - t1) * (tv - t0))


def align_by_threshold(t, values, level) -> float:
    """First time ``values`` crosses ``level`` upwards, linearly interpolated.

    A crossing is a step from ``values[i] < level`` to ``values[i+1] >= level``,
    so a series that starts at or above ``level`` is only counted once it has
    dropped below.  Returns NaN if there is no upward crossing.  Comparing
    the crossing times of simulation and reference aligns them by the arrival
    of a front.
    """
    t = _array("t", t, min_len=2)
    values = _array("values", values)
    _same_length("values", values, "t", t)
    _increasing("t", t)
    level = float(level)
    if not math.isfinite(level):
        raise ValueError(f"level: must be finite, got {level}")
    up = np.nonzero((values[:-1] < level) & (values[1:] >= level))[0]
    if up.size == 0:
        return math.nan
    i = int(up[0])
    frac = (level - values[i]) / (values[i + 1] - values[i])
    return float(t[i] + frac * (t[i + 1] - t[i]))


# --------------------------------------------------------------------------
# convergence


@dataclass(frozen=True)
class OrderFit:
    """Least-squares fit ``error = constant * h**order``; ``r2`` in log-log."""

    order: float
    constant: float
    r2: float


@dataclass(frozen=True)
class RichardsonEstimate:
    """Extrapolated ``h -> 0`` value, order used, and ``|value - f_fine|``."""

    value: float
    order: float
    error_estimate: float


@dataclass(frozen=True)
class GCI:
    """Roache's grid convergence index (a fraction, e.g. 0.022 = 2.2 %).

    ``fine`` is GCI_21 (finest pair), ``coarse`` GCI_32 (next pair, three
    grids only), ``asymptotic_ratio`` = GCI_32 / (r21**p * GCI_21), close to
    1 in the asymptotic range.  ``relative`` is False when the indices are
    absolute (in the units of f) because a solution was exactly zero.
    """

    fine: float
    coarse: float | None
    order: float
    safety_factor: float
    extrapolated: float
    asymptotic_ratio: float | None
    relative: bool


def _grids(h, f, min_len=2):
    """Validated ``(h, f)`` sorted fine to coarse, with distinct positive h."""
    h = _array("h", h, min_len=0)
    if h.size < min_len:
        raise ValueError(f"h: need at least {min_len} resolutions, got {h.size}")
    if np.any(h <= 0):
        raise ValueError("h: must be positive and finite")
    f = _array("f", f, min_len=0)
    _same_length("f", f, "h", h)
    order = np.argsort(h)
    h, f = h[order], f[order]
    if np.any(np.diff(h) == 0):
        raise ValueError("h: values must be distinct")
    return h, f


def _check_order(order):
    order = float(order)
    if not (math.isfinite(order) and order > 0):
        raise ValueError(f"order: must be positive and finite, got {order}")
    return order


def _grids_and_order(h, f, order):
    """The grids (three at least where the order is observed, else two) and the order: ``order`` checked,
    or observed on the three finest grids where it is None."""
    if order is None:
        h, f = _grids(h, f, min_len=3)
        return h, f, _three_grid_order(h, f)
    p = _check_order(order)
    h, f = _grids(h, f, min_len=2)
    return h, f, p


def _three_grid_order(h, f):
    """Observed order from the three finest grids (Roache/Celik).

    With ``e21 = f2 - f1``, ``e32 = f3 - f2`` and ``r21 = h2/h1``,
    ``r32 = h3/h2``, the model ``f = f0 + C h**p`` gives
    ``e32/e21 = r21**p (r32**p - 1) / (r21**p - 1)``  (Celik et al. 2008,
    eq. 3 with s = 1).  For a constant ratio this is ``r**p``; otherwise the
    right side increases monotonically in p and the root is bracketed and
    found with Brent's method (more robust than the fixed-point iteration).
    """
    e21, e32 = f[1] - f[0], f[2] - f[1]
    if e21 == 0 or e32 == 0:
        raise ValueError(
            "f: successive solutions must differ to estimate the order "
            f"(f2 - f1 = {e21:g}, f3 - f2 = {e32:g})"
        )
    if (e21 > 0) != (e32 > 0):
        raise OscillatoryConvergenceError(
            "f: oscillatory convergence (successive differences change sign: "
            f"f2 - f1 = {e21:g}, f3 - f2 = {e32:g}); the observed order is undefined"
        )
    ln_rho = math.log(e32 / e21)
    b, a = math.log(h[1] / h[0]), math.log(h[2] / h[1])  # ln r21, ln r32
    if abs(a - b) <= 1e-12 * b:
        p = ln_rho / b
    else:
        def residual(p):
            return p * b + math.log(math.expm1(p * a)) - math.log(math.expm1(p * b)) - ln_rho

        p_lo = 1e-9
        if residual(p_lo) >= 0:
            p = -1.0  # no positive root: flagged below
        else:
            p_max = 700.0 / max(a, b)  # expm1 overflows beyond
            p_hi = 1.0
            while residual(p_hi) < 0:
                if p_hi >= p_max:
                    raise ValueError(f"f: observed order exceeds {p_max:.0f}; check the data")
                p_hi = min(2 * p_hi, p_max)
            p = brentq(residual, p_lo, p_hi, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    if not p > 0:
        raise ValueError(
            "f: solutions do not converge under refinement "
            f"(f2 - f1 = {e21:g}, f3 - f2 = {e32:g} imply order <= 0)"
        )
    return float(p)


def richardson(h, f, order=None) -> RichardsonEstimate:
    """Richardson extrapolation of grid solutions ``f(h)`` to ``h -> 0``.

    ``value = f1 + (f1 - f2) / (r21**p - 1)`` from the two finest grids.
    With ``order=None`` the order p is observed from the three finest grids
    (any refinement ratios, see Celik et al. 2008); with a given order two
    grids suffice.  Inputs may be in any order.  Oscillatory convergence
    raises :class:`OscillatoryConvergenceError` rather than returning a
    meaningless extrapolation.
    """
    h, f, p = _grids_and_order(h, f, order)
    denom = math.expm1(p * math.log(h[1] / h[0]))  # r21**p - 1
    value = float(f[0] + (f[0] - f[1]) / denom)
    return RichardsonEstimate(value, p, abs(value - float(f[0])))


def grid_convergence_index(h, f, order=None, safety_factor=None) -> GCI:
    """Roache's grid convergence index of the finest grid.

    ``GCI_21 = Fs |e21| / (r21**p - 1)`` with the relative difference
    ``e21 = (f1 - f2) / f1``; if ``f1 == 0`` (or ``f2 == 0`` when three grids
    are given) all indices use absolute differences instead and
    ``relative=False``.  ``Fs`` defaults to 1.25 with three or more grids and
    3.0 with two (Roache's recommendation).  With three grids ``GCI_32`` and
    the asymptotic-range ratio ``GCI_32 / (r21**p GCI_21)`` are also given.
    The order is observed (three grids needed) unless ``order`` is given.
    Only the three finest grids are used.
    """
    h, f, p = _grids_and_order(h, f, order)
    three = h.size >= 3
    if safety_factor is None:
        fs = 1.25 if three else 3.0
    else:
        fs = float(safety_factor)
        if not (math.isfinite(fs) and fs >= 1):
            raise ValueError(f"safety_factor: must be finite and >= 1, got {fs}")
    relative = f[0] != 0 and (not three or f[1] != 0)

    def index(i):  # GCI of the pair (i, i+1)
        diff = f[i] - f[i + 1]
        if relative:
            diff /= f[i]
        return fs * abs(diff) / math.expm1(p * math.log(h[i + 1] / h[i]))

    fine = float(index(0))
    coarse = ratio = None
    if three:
        coarse = float(index(1))
        r21p = (h[1] / h[0]) ** p
        ratio = float(coarse / (r21p * fine)) if fine > 0 else math.nan
    extrap = richardson(h[:2], f[:2], order=p).value
    return GCI(fine, coarse, p, fs, extrap, ratio, bool(relative))


def observed_order(h, errors) -> OrderFit:
    """Least-squares fit of ``log(err) = log(C) + p log(h)``.

    Needs at least 2 distinct positive resolutions and positive finite
    errors.  ``r2`` is the coefficient of determination of the log-log fit
    (1 for two points or a perfect power law).
    """
    h = _array("h", h, min_len=0)
    if h.size < 2:
        raise ValueError(f"h: need at least 2 resolutions, got {h.size}")
    if np.any(h <= 0):
        raise ValueError("h: must be positive and finite")
    if np.unique(h).size != h.size:
        raise ValueError("h: values must be distinct")
    try:
        e = np.asarray(errors, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("errors: must be a sequence of numbers") from None
    if e.ndim != 1:
        raise ValueError(f"errors: must be one-dimensional, got shape {e.shape}")
    _same_length("errors", e, "h", h)
    if not np.all(np.isfinite(e) & (e > 0)):
        raise ValueError("errors: must be positive and finite")
    x, y = np.log(h), np.log(e)
    p, logc = np.polyfit(x, y, 1)
    resid = y - (p * x + logc)
    ss_res, ss_tot = float(resid @ resid), float(((y - y.mean()) ** 2).sum())
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    return OrderFit(float(p), float(math.exp(logc)), float(r2))


# The log-scatter of a rung's error that is not discretisation (15-20 %): the default of order_band's
# scatter (sphbench.cases.base.ORDER_BAND_SOURCE).
ORDER_SCATTER = 0.2


def falls(errors) -> bool:
    """Whether errors (coarse to fine) fall in size at every refinement: the condition for judging an order."""
    e = [abs(float(v)) for v in errors]
    return all(b < a for a, b in zip(e, e[1:]))


def order_band(h, scatter, coverage=2.0) -> float:
    """Half-width of the two-sided band within which an observed order matches its expected one.

    The order is the least-squares slope of ``ln e`` against ``ln h``. When each ``ln e`` scatters
    independently by ``scatter`` about the power law (a rung's error off by a fraction s that is not
    discretisation scatters its log by about s), the slope's standard error is
    ``scatter / sqrt(sum (ln h_i - mean ln h)^2)``. The band is ``coverage`` such errors (2: a ladder of
    exactly the expected order falls outside it about one time in twenty). For three rungs at one ratio r it
    is ``coverage * scatter / (sqrt(2) ln r)``: 0.41 at r = 2, 0.70 at r = 1.5 for s = 0.2.
    """
    x = np.log(_array("h", h, min_len=2))
    if not np.all(np.isfinite(x)):
        raise ValueError("h: must be positive and finite")
    spread = float(np.sqrt(((x - x.mean()) ** 2).sum()))
    if spread == 0:
        raise ValueError("h: values must be distinct")
    if not (math.isfinite(scatter) and scatter > 0):
        raise ValueError(f"scatter: must be positive and finite, got {scatter}")
    return float(coverage * scatter / spread)


def extrapolation_spread(h, f, order, band, estimate="value") -> float:
    """Uncertainty of a Richardson ``estimate`` (``value``: the extrapolation; ``gci``: the fine GCI) of the
    grid solutions ``f(h)`` whose order is known only within ``order +- band``: the largest change of the
    estimate between the order and the band's two ends (infinite where the band reaches order 0, at which
    the extrapolation diverges)."""
    def at(p):
        if estimate == "gci":
            return grid_convergence_index(h, f, order=p).fine
        return richardson(h, f, order=p).value
    if order - band <= 0:
        return math.inf
    centre = at(order)
    return float(max(abs(at(order - band) - centre), abs(at(order + band) - centre)))


@dataclass
class ConvergenceStudy:
    """Errors of one quantity at several resolutions ``h``.

    ``fit`` is the observed order; ``passes`` compares it with
    ``expected_order``.
    """

    name: str
    h: np.ndarray
    errors: np.ndarray
    expected_order: float | None = None

    def __post_init__(self):
        self.h = np.asarray(self.h, dtype=float)
        self.errors = np.asarray(self.errors, dtype=float)
        if self.expected_order is not None:
            self.expected_order = float(self.expected_order)
            if not math.isfinite(self.expected_order):
                raise ValueError(f"expected_order: must be finite, got {self.expected_order}")
        self.fit  # validate now rather than at report time

    @property
    def fit(self) -> OrderFit:
        return observed_order(self.h, self.errors)

    def passes(self, band: float | None = None) -> bool:
        """True if the errors fall at every refinement and the fitted order lies within
        ``expected_order +- band`` (default: :func:`order_band` of ``h`` with a log-scatter of
        ORDER_SCATTER).

        A round-off slack of 1e-9 is allowed so that an order fitted as
        1.1999999999 passes a band edge of exactly 1.2.
        """
        if self.expected_order is None:
            raise ValueError("expected_order: not set, cannot judge the study")
        band = order_band(self.h, ORDER_SCATTER) if band is None else float(band)
        if not (math.isfinite(band) and band >= 0):
            raise ValueError(f"band: must be non-negative and finite, got {band}")
        coarse_to_fine = self.errors[np.argsort(-self.h)]
        return falls(coarse_to_fine) and bool(abs(self.fit.order - self.expected_order) <= band + 1e-9)

    def to_dict(self) -> dict:
        """JSON-serialisable summary (``passed`` is None without an expectation)."""
        fit = self.fit
        return {
            "name": str(self.name),
            "h": [float(v) for v in self.h],
            "errors": [float(v) for v in self.errors],
            "expected_order": self.expected_order,
            "order": fit.order,
            "constant": fit.constant,
            "r2": fit.r2,
            "passed": None if self.expected_order is None else self.passes(),
        }


@dataclass
class WorkPrecision:
    """Error against cost (wall-clock seconds) for one method or setting."""

    label: str
    cost_s: np.ndarray
    errors: np.ndarray

    def __post_init__(self):
        self.cost_s = _array("cost_s", self.cost_s)
        self.errors = _array("errors", self.errors)
        _same_length("errors", self.errors, "cost_s", self.cost_s)
        if np.any(self.cost_s < 0):
            raise ValueError("cost_s: must be non-negative")
        if np.any(self.errors < 0):
            raise ValueError("errors: must be non-negative")

    def pareto(self) -> np.ndarray:
        """Indices of the non-dominated points, sorted by increasing cost.

        A point is dominated if another is no more expensive and no less
        accurate and differs in at least one.  Of exact duplicates only the
        first is kept.
        """
        order = np.lexsort((self.errors, self.cost_s))  # by cost, then error
        keep, best = [], math.inf
        for i in order:
            if self.errors[i] < best:
                keep.append(int(i))
                best = self.errors[i]
        return np.array(keep, dtype=int)

    def to_dict(self) -> dict:
        """JSON-serialisable summary including the Pareto front indices."""
        return {
            "label": str(self.label),
            "cost_s": [float(v) for v in self.cost_s],
            "errors": [float(v) for v in self.errors],
            "pareto": [int(i) for i in self.pareto()],
        }
