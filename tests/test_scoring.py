"""Tests of sphbench.evaluation.scoring: error norms, time alignment, convergence."""

import json
import math

import numpy as np
import pytest

from sphbench.evaluation.scoring import (
    GCI,
    ConvergenceStudy,
    Metric,
    metric_verdict,
    OscillatoryConvergenceError,
    WorkPrecision,
    align_by_threshold,
    align_time,
    grid_convergence_index,
    observed_order,
    profile_errors,
    richardson,
    rms,
    series_errors,
)


# --------------------------------------------------------------------------
# Metric


def test_metric_passed_and_to_dict():
    m = Metric("peak pressure", np.float64(1.1), 1.0, np.float64(0.1), 0.15, unit="Pa", source="Wu's BEM")
    assert m.passed and m.verdict == "pass"
    assert not Metric("p", 1.3, 1.0, 0.3, 0.15).passed
    assert Metric("p", 1.3, 1.0, 0.3, 0.15).verdict == "fail"
    assert Metric("p", 1.0, 1.0, 0.15, 0.15).passed  # boundary is inclusive
    d = m.to_dict()
    assert list(d) == [
        "name", "value", "reference", "error", "tolerance", "passed", "verdict", "unit", "description", "source",
        "chaotic",
    ]
    assert type(d["value"]) is float and type(d["error"]) is float
    assert d == {
        "name": "peak pressure", "value": 1.1, "reference": 1.0, "error": 0.1,
        "tolerance": 0.15, "passed": True, "verdict": "pass", "unit": "Pa", "description": "",
        "source": "Wu's BEM", "chaotic": False,
    }
    json.dumps(d, allow_nan=False)


def test_metric_without_a_bar_is_reported_never_passed():
    for error in (0.0, 5.0, math.inf, math.nan):
        m = Metric("rise", 1.0, None, error, None)
        assert m.passed is None and m.verdict == "reported" and not m.barred
        assert m.to_dict()["passed"] is None and m.to_dict()["verdict"] == "reported"
    with pytest.raises(ValueError, match="^tolerance: must be finite"):
        Metric("rise", 1.0, None, 0.0, math.inf)   # an infinite bar passes everything: say "reported"


def test_metric_verdict_of_rows_old_and_new():
    assert metric_verdict({"tolerance": 0.1, "passed": True}) == "pass"
    assert metric_verdict({"tolerance": 0.1, "passed": False}) == "fail"
    assert metric_verdict({"tolerance": None, "passed": None}) == "reported"
    # files written before verdicts had three values: an infinite tolerance (JSON null) with passed true
    assert metric_verdict({"tolerance": None, "passed": True}) == "reported"


def test_metric_nan_fails_and_serialises_as_none():
    m = Metric("p", float("nan"), None, np.float64("nan"), 0.1)
    assert m.passed is False
    d = m.to_dict()
    assert d["value"] is None and d["reference"] is None and d["error"] is None
    assert d["passed"] is False
    json.dumps(d, allow_nan=False)
    assert Metric("p", 1.0, 0.0, math.inf, 0.1).to_dict()["error"] is None


def test_metric_rejects_negative_error_and_tolerance():
    with pytest.raises(ValueError, match="^error: must be non-negative"):
        Metric("p", 1.0, 1.0, -0.1, 0.1)
    with pytest.raises(ValueError, match="^tolerance: must be finite and non-negative"):
        Metric("p", 1.0, 1.0, 0.1, -1.0)
    with pytest.raises(ValueError, match="^tolerance"):
        Metric("p", 1.0, 1.0, 0.1, float("nan"))


# --------------------------------------------------------------------------
# error norms


def test_rms():
    assert rms([3.0, -4.0]) == pytest.approx(math.sqrt(12.5), rel=1e-15)
    with pytest.raises(ValueError, match="^a: need at least 1"):
        rms([])


def test_profile_errors_linear_is_exact():
    # Linear interpolation reproduces a linear reference exactly, so the
    # difference is exactly the imposed offset/perturbation.
    x_ref = np.linspace(0.0, 2.0, 5)
    ref = 3.0 * x_ref - 1.0
    x = np.array([1.7, -0.5, 0.3, 1.1, 2.5, 0.0])  # unsorted; -0.5 and 2.5 outside
    d = np.array([0.2, 9.0, -0.1, 0.3, 9.0, 0.0])
    values = 3.0 * x - 1.0 + d
    e = profile_errors(x, values, x_ref, ref, scale=2.0)
    used = d[[0, 2, 3, 5]]
    assert e.n == 4
    assert e.l2 == pytest.approx(math.sqrt(np.mean(used**2)) / 2.0, rel=1e-12)
    assert e.linf == pytest.approx(0.3 / 2.0, rel=1e-12)
    assert e.bias == pytest.approx(0.4 / 4 / 2.0, rel=1e-12)
    exact = profile_errors(x, 3.0 * x - 1.0, x_ref, ref)
    assert exact.l2 < 1e-15 and exact.linf < 1e-15


def test_profile_errors_bad_input():
    x_ref, ref = np.linspace(0, 1, 5), np.zeros(5)
    with pytest.raises(ValueError, match="^x: need at least 2 points overlapping"):
        profile_errors([2.0, 3.0], [0.0, 0.0], x_ref, ref)
    with pytest.raises(ValueError, match="^x: need at least 2 points overlapping"):
        profile_errors([0.5, 3.0], [0.0, 0.0], x_ref, ref)
    with pytest.raises(ValueError, match="^x_ref: must be strictly increasing"):
        profile_errors([0.5, 0.6], [0.0, 0.0], x_ref[::-1], ref)
    with pytest.raises(ValueError, match="^values: length 3 does not match x"):
        profile_errors([0.5, 0.6], [0.0, 0.0, 1.0], x_ref, ref)
    with pytest.raises(ValueError, match="^values: must be finite"):
        profile_errors([0.5, 0.6], [0.0, np.nan], x_ref, ref)
    with pytest.raises(ValueError, match="^scale: must be positive"):
        profile_errors([0.5, 0.6], [0.0, 0.0], x_ref, ref, scale=0.0)


def test_series_errors_shift_and_window():
    t_ref = np.linspace(0.0, 10.0, 11)
    ref = 2.0 * t_ref
    t = np.linspace(-3.0, 7.0, 101)
    values = 2.0 * (t + 3.0) + 0.5  # equals ref(t + 3) + 0.5
    e = series_errors(t, values, t_ref, ref, shift=3.0)
    assert e.n == 101
    assert e.l2 == pytest.approx(0.5, rel=1e-12)
    assert e.bias == pytest.approx(0.5, rel=1e-12)
    # window on the reference clock: t + 3 in [2, 4] -> t in [-1, 1] -> 21 samples
    assert series_errors(t, values, t_ref, ref, window=(2.0, 4.0), shift=3.0).n == 21
    with pytest.raises(ValueError, match="^window: need t0 < t1"):
        series_errors(t, values, t_ref, ref, window=(4.0, 2.0))
    with pytest.raises(ValueError, match="^window: .* does not overlap"):
        series_errors(t, values, t_ref, ref, window=(20.0, 30.0))
    with pytest.raises(ValueError, match="^t: need at least 2 points overlapping"):
        series_errors(t, values, t_ref, ref, shift=100.0)
    with pytest.raises(ValueError, match="^shift: must be finite"):
        series_errors(t, values, t_ref, ref, shift=np.inf)


# --------------------------------------------------------------------------
# time alignment


def _pulse(t, centre, width):
    return np.exp(-0.5 * ((t - centre) / width) ** 2)


@pytest.mark.parametrize("true_shift", [0.2371, -0.4123])
def test_align_time_recovers_gaussian_shift(true_shift):
    width = 0.1
    t_ref = np.linspace(0.0, 3.0, 3001)
    ref = _pulse(t_ref, 1.5, width)
    t = np.linspace(0.0, 3.0, 1201)  # a different sampling from the reference
    values = _pulse(t + true_shift, 1.5, width)  # values(t) = ref(t + shift)
    a = align_time(t, values, t_ref, ref, shift_range=(-0.6, 0.6))
    assert abs(a.shift - true_shift) < 1e-4 * width
    assert a.errors.l2 < 1e-4
    # same with a window on the reference clock around the pulse
    aw = align_time(t, values, t_ref, ref, shift_range=(-0.6, 0.6), window=(0.8, 2.2))
    assert abs(aw.shift - true_shift) < 1e-4 * width


def test_align_time_bad_input():
    t = np.linspace(0, 1, 11)
    with pytest.raises(ValueError, match="^shift_range: need finite lo < hi"):
        align_time(t, t, t, t, shift_range=(1.0, -1.0))
    with pytest.raises(ValueError, match="^shift_range: no shift"):
        align_time(t, t, t, t, shift_range=(5.0, 6.0))
    with pytest.raises(ValueError, match="^t_ref: must be strictly increasing"):
        align_time(t, t, t[::-1], t, shift_range=(-1.0, 1.0))


def test_align_by_threshold():
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    assert align_by_threshold(t, [0.0, 0.0, 1.0, 2.0, 2.0], 0.25) == pytest.approx(1.25, rel=1e-15)
    # starts above the level: only the later upward crossing counts
    assert align_by_threshold(t, [1.0, 0.0, 0.0, 1.0, 1.0], 0.5) == pytest.approx(2.5, rel=1e-15)
    assert math.isnan(align_by_threshold(t, [0.0, 0.1, 0.2, 0.1, 0.0], 0.5))
    with pytest.raises(ValueError, match="^t: must be strictly increasing"):
        align_by_threshold(t[::-1], t, 0.5)
    with pytest.raises(ValueError, match="^level: must be finite"):
        align_by_threshold(t, t, np.nan)


# --------------------------------------------------------------------------
# observed order


@pytest.mark.parametrize("p", [1.0, 2.0])
def test_observed_order_exact_power_law(p):
    h = np.array([0.04, 0.02, 0.01, 0.005])
    fit = observed_order(h, 3.7 * h**p)
    assert abs(fit.order - p) < 1e-10
    assert fit.constant == pytest.approx(3.7, rel=1e-10)
    assert fit.r2 == pytest.approx(1.0, abs=1e-12)


def test_observed_order_noisy():
    # e = C h^p exp(sigma z), z ~ N(0, 1): the least-squares slope in log-log
    # has standard error sigma / sqrt(sum (log h - mean)^2) (= 0.017 here);
    # 5 standard errors makes a failure a ~1e-6 event per seed.
    h = 0.1 * 2.0 ** -np.arange(6)
    x = np.log(h)
    sigma = 0.05
    tol = 5 * sigma / math.sqrt(np.sum((x - x.mean()) ** 2))
    for seed in range(20):
        z = np.random.default_rng(seed).standard_normal(h.size)
        fit = observed_order(h, 2.0 * h**2 * np.exp(sigma * z))
        assert abs(fit.order - 2.0) < tol
        assert 0.99 < fit.r2 <= 1.0


def test_observed_order_bad_input():
    with pytest.raises(ValueError, match="^h: need at least 2 resolutions, got 1"):
        observed_order([0.1], [1.0])
    with pytest.raises(ValueError, match="^h: must be positive"):
        observed_order([0.1, -0.05], [1.0, 0.5])
    with pytest.raises(ValueError, match="^h: values must be distinct"):
        observed_order([0.1, 0.1], [1.0, 0.5])
    with pytest.raises(ValueError, match="^errors: must be positive and finite"):
        observed_order([0.1, 0.05], [1.0, 0.0])
    with pytest.raises(ValueError, match="^errors: must be positive and finite"):
        observed_order([0.1, 0.05], [1.0, np.nan])
    with pytest.raises(ValueError, match="^errors: length 3 does not match h"):
        observed_order([0.1, 0.05], [1.0, 0.5, 0.2])


# --------------------------------------------------------------------------
# Richardson extrapolation


def _quadratic(h, f0=1.25, c=-3.0):
    return f0 + c * np.asarray(h) ** 2


def test_richardson_three_grids_constant_ratio():
    h = np.array([0.1, 0.05, 0.025])
    est = richardson(h, _quadratic(h))
    assert est.order == pytest.approx(2.0, rel=1e-12)
    assert est.value == pytest.approx(1.25, rel=1e-13)
    assert est.error_estimate == pytest.approx(3.0 * 0.025**2, rel=1e-10)


def test_richardson_non_constant_ratio_and_any_order():
    h = np.array([0.13, 0.05, 0.085])  # r21 = 1.7, r32 = 1.53; shuffled
    est = richardson(h, _quadratic(h))
    assert est.order == pytest.approx(2.0, rel=1e-10)
    assert est.value == pytest.approx(1.25, rel=1e-13)
    # a cubic term is recovered just as well
    est3 = richardson(h, 0.5 + 2.0 * h**3)
    assert est3.order == pytest.approx(3.0, rel=1e-10)
    assert est3.value == pytest.approx(0.5, rel=1e-13)


def test_richardson_two_grids_given_order():
    h = np.array([0.03, 0.02])  # coarse first
    est = richardson(h, _quadratic(h), order=2)
    assert est.order == 2.0
    assert est.value == pytest.approx(1.25, rel=1e-14)


def test_richardson_oscillatory_and_bad_input():
    h = [0.1, 0.05, 0.025]
    with pytest.raises(OscillatoryConvergenceError, match="^f: oscillatory convergence"):
        richardson(h, [1.0, 1.2, 1.1])
    assert issubclass(OscillatoryConvergenceError, ValueError)
    with pytest.raises(ValueError, match="^f: solutions do not converge"):
        richardson(h, [1.0, 1.1, 1.3])  # differences grow under refinement
    with pytest.raises(ValueError, match="^f: solutions do not converge"):
        richardson([0.1, 0.06, 0.03], [1.0, 1.1, 1.3])  # same, unequal ratios
    with pytest.raises(ValueError, match="^f: successive solutions must differ"):
        richardson(h, [1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="^h: need at least 3 resolutions, got 2"):
        richardson([0.1, 0.05], [1.0, 1.1])
    with pytest.raises(ValueError, match="^order: must be positive"):
        richardson([0.1, 0.05], [1.0, 1.1], order=0)
    with pytest.raises(ValueError, match="^h: values must be distinct"):
        richardson([0.1, 0.1], [1.0, 1.1], order=2)
    with pytest.raises(ValueError, match="^f: length 2 does not match h"):
        richardson(h, [1.0, 1.1], order=2)


# --------------------------------------------------------------------------
# grid convergence index


def test_gci_celik_2008_table1():
    # Celik et al. (2008), J. Fluids Eng. 130, 078001, Table 1, first column:
    # 2D grids of N = 18000, 8000, 4500 cells (h = N^-1/2, r21 = 1.5,
    # r32 = 1.333), phi = 6.063, 5.972, 5.863.  Published: p = 1.53,
    # phi_ext21 = 6.1685, e_a21 = 1.5 %, e_ext21 = 1.7 %, GCI_fine21 = 2.2 %.
    h = np.array([18000.0, 8000.0, 4500.0]) ** -0.5
    phi = np.array([6.063, 5.972, 5.863])
    g = grid_convergence_index(h, phi)
    assert isinstance(g, GCI)
    assert round(g.order, 2) == 1.53
    assert round(g.extrapolated, 4) == 6.1685
    assert round(100 * abs(g.extrapolated - phi[0]) / g.extrapolated, 1) == 1.7
    assert round(100 * g.fine, 1) == 2.2
    assert g.safety_factor == 1.25 and g.relative


def test_gci_asymptotic_ratio_on_exact_power_law():
    # For f = f0 + C h^p exactly, GCI_32 / (r21^p GCI_21) = |f1| / |f2|.
    h = np.array([0.02, 0.03, 0.045])
    f = _quadratic(h, f0=2.0, c=5.0)
    g = grid_convergence_index(h, f)
    assert g.order == pytest.approx(2.0, rel=1e-12)
    assert g.asymptotic_ratio == pytest.approx(f[0] / f[1], rel=1e-10)
    # GCI_21 = 1.25 |(f1 - f2)/f1| / (1.5^2 - 1)
    assert g.fine == pytest.approx(1.25 * abs((f[0] - f[1]) / f[0]) / 1.25, rel=1e-10)


def test_gci_two_grids_hand_computed():
    # f1 = 1.00 (h = 0.01), f2 = 0.96 (h = 0.02), p = 2, Fs = 3 (two grids):
    # |e21| = 0.04 / 1.00, r^p - 1 = 3  ->  GCI = 3 * 0.04 / 3 = 0.04.
    g = grid_convergence_index([0.02, 0.01], [0.96, 1.00], order=2)
    assert g.fine == pytest.approx(0.04, rel=1e-12)
    assert g.safety_factor == 3.0
    assert g.coarse is None and g.asymptotic_ratio is None
    assert g.extrapolated == pytest.approx(1.0 + 0.04 / 3, rel=1e-14)
    g2 = grid_convergence_index([0.02, 0.01], [0.96, 1.00], order=2, safety_factor=1.25)
    assert g2.fine == pytest.approx(1.25 * 0.04 / 3, rel=1e-12)


def test_gci_zero_fine_solution_uses_absolute():
    # f1 = 0: |f1 - f2| = 0.03, r^p - 1 = 2^1 - 1 = 1, Fs = 3 -> 0.09 (absolute)
    g = grid_convergence_index([0.01, 0.02], [0.0, 0.03], order=1)
    assert not g.relative
    assert g.fine == pytest.approx(0.09, rel=1e-12)


def test_gci_bad_input():
    with pytest.raises(ValueError, match="^h: need at least 3 resolutions"):
        grid_convergence_index([0.02, 0.01], [0.96, 1.00])
    with pytest.raises(ValueError, match="^safety_factor: must be finite and >= 1"):
        grid_convergence_index([0.02, 0.01], [0.96, 1.00], order=2, safety_factor=0.5)
    with pytest.raises(OscillatoryConvergenceError):
        grid_convergence_index([0.1, 0.05, 0.025], [1.0, 1.2, 1.1])


# --------------------------------------------------------------------------
# study containers


def test_convergence_study():
    h = np.array([0.04, 0.02, 0.01])
    s = ConvergenceStudy("pressure L2", h, 0.5 * h**1.2, expected_order=2.0)
    assert s.fit.order == pytest.approx(1.2, rel=1e-10)
    assert not s.passes()  # 1.2 < 2.0 - 0.41, the band of three rungs at ratio 2
    assert s.passes(band=0.8)  # 1.2 >= 1.2 despite round-off
    assert not ConvergenceStudy("fast", h, 0.5 * h**3, expected_order=2.0).passes()   # 3 > 2 + 0.41
    assert not ConvergenceStudy("rising", h, [0.1, 0.2, 0.05], expected_order=1.0).passes(band=5.0)
    d = s.to_dict()
    assert d["passed"] is False and d["order"] == pytest.approx(1.2, rel=1e-10)
    json.dumps(d, allow_nan=False)
    plain = ConvergenceStudy("x", h, h)
    assert plain.to_dict()["passed"] is None
    with pytest.raises(ValueError, match="^expected_order: not set"):
        plain.passes()
    with pytest.raises(ValueError, match="^errors: must be positive and finite"):
        ConvergenceStudy("bad", h, [1.0, 0.0, 0.5])


def test_work_precision_pareto():
    cost = [1.0, 2.0, 3.0, 0.5, 2.0, 4.0, 1.0]
    err = [0.5, 0.2, 0.3, 0.9, 0.1, 0.05, 0.5]
    # (2.0, 0.2) dominated by (2.0, 0.1); (3.0, 0.3) by (2.0, 0.1);
    # index 6 duplicates index 0 and is dropped.
    wp = WorkPrecision("wcsph", cost, err)
    assert wp.pareto().tolist() == [3, 0, 4, 5]
    d = wp.to_dict()
    assert d["pareto"] == [3, 0, 4, 5] and d["label"] == "wcsph"
    json.dumps(d, allow_nan=False)
    with pytest.raises(ValueError, match="^errors: length 2 does not match cost_s"):
        WorkPrecision("x", [1.0, 2.0, 3.0], [0.1, 0.2])
    with pytest.raises(ValueError, match="^cost_s: must be non-negative"):
        WorkPrecision("x", [-1.0, 2.0], [0.1, 0.2])


def test_refined_peak_recovers_a_crest_between_samples():
    """A sech^2 crest sampled every 0.1 of its width: the raw maximum misses the top by 0.19 %, the parabola
    through the three top samples by less than 1e-4."""
    from sphbench.evaluation.scoring import refined_peak
    t = np.arange(0.0, 4.0, 0.1)
    f = 1.0 / np.cosh(t - 2.0437) ** 2
    k = int(np.argmax(f))
    assert 1.0 - f[k] > 1.5e-3
    tp, fp = refined_peak(t, f, k)
    assert fp == pytest.approx(1.0, abs=1e-4) and tp == pytest.approx(2.0437, abs=2e-3)
    # a maximum at the end of the series is left as sampled; a bad index is named
    assert refined_peak(t, t, t.size - 1) == (t[-1], t[-1])
    with pytest.raises(ValueError, match="index"):
        refined_peak(t, f, 99)
