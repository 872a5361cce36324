"""The impact clock and windowed scores on synthetic pressure signals, and the Kimmoun reference records."""

import numpy as np
import pytest

from references import kimmoun
from sphbench.evaluation.impact import impact_onset, spurious_peaks, window_statistic


def _impact(t, onset, peak=175.0, plateau=85.0, noise=0.0, seed=0):
    """A quiet approach, a 1 ms triangular peak from ``onset``, then a plateau; mbar."""
    rise = np.clip((t - onset) / 0.0005, 0.0, None)
    spike = np.where(rise <= 1.0, rise, np.clip(2.0 - rise, 0.0, None)) * peak
    level = np.where(t > onset + 0.001, plateau, 0.0)
    quiet = np.random.default_rng(seed).normal(0.0, noise, t.size)
    return np.maximum(spike, level) + quiet


def test_onset_is_the_foot_of_the_rise_and_independent_of_the_threshold():
    t = np.arange(-0.05, 0.05, 1e-5)
    p = _impact(t, onset=0.0123, noise=2.0)
    onsets = [impact_onset(t, p, threshold) for threshold in (30.0, 60.0, 120.0)]
    # the 10 % level of a 0.5 ms linear rise is reached 0.05 ms after the foot
    assert onsets == pytest.approx([0.0123 + 5e-5] * 3, abs=2e-5)
    # the clock moves with the signal
    assert impact_onset(t + 1.0, p, 60.0) == pytest.approx(onsets[1] + 1.0, abs=1e-9)


def test_onset_refuses_a_signal_without_impact():
    t = np.linspace(0.0, 1.0, 101)
    with pytest.raises(ValueError, match="threshold"):
        impact_onset(t, np.zeros_like(t), 10.0)
    with pytest.raises(ValueError, match="fraction"):
        impact_onset(t, t, 0.5, fraction=1.5)
    with pytest.raises(ValueError, match="t: must be strictly increasing"):
        impact_onset(t[::-1], t, 0.5)


def test_window_statistics_and_spurious_peaks():
    t = np.arange(0.0, 0.05, 1e-5)
    p = _impact(t, onset=0.0)
    assert window_statistic(t, p, (0.0, 0.0025)) == pytest.approx(175.0, rel=1e-3)
    assert window_statistic(t, p, (0.01, 0.025), "mean") == pytest.approx(85.0)
    with pytest.raises(ValueError, match="window"):
        window_statistic(t, p, (1.0, 2.0))
    assert spurious_peaks(t, p, kimmoun.SPURIOUS_PEAK_TIMES, (0.01, 0.025)) == []
    # the single-phase signature: two peaks of twice the plateau at 0.025 and 0.035 s
    bumps = p + 170.0 * (np.exp(-((t - 0.0252) / 4e-4) ** 2) + np.exp(-((t - 0.0348) / 4e-4) ** 2))
    found = spurious_peaks(t, bumps, kimmoun.SPURIOUS_PEAK_TIMES, (0.01, 0.02))
    assert [round(tf, 4) for tf, _ in found] == [0.0252, 0.0348]


def test_kimmoun_records_are_consistent_with_what_the_thesis_writes():
    first = kimmoun.reported("first_peak_P10")
    assert first.value == 175.0 and first.window == (0.0, 0.0025) and first.sensor == "P10"
    for record in kimmoun.EXPERIMENT + kimmoun.THESIS_SINGLE_PHASE_SPH:
        assert record.source.startswith("thesis")
        if record.sensor:
            assert record.sensor in kimmoun.SENSORS
    # the thesis states no uncertainty: its readings carry no band; only two bounds are written
    bounded = {r.name: (r.low, r.high) for r in kimmoun.EXPERIMENT if r.low is not None or r.high is not None}
    assert bounded == {"runup_over_a": (4.38, None), "dome_P11": (None, 125.0)}
    runup = kimmoun.reported("runup_over_a")
    assert runup.contains(6.08) and not runup.contains(4.3)      # a lower bound: the thesis's SPH lies above it
    assert kimmoun.reported("runup_over_a", kimmoun.THESIS_SINGLE_PHASE_SPH).value == 6.08
    # the single-phase SPH misses the P9 plateau by a factor four, as the thesis says
    assert kimmoun.reported("plateau_P9", kimmoun.THESIS_SINGLE_PHASE_SPH).value == 0.25 * \
        kimmoun.reported("plateau_P9").value
    assert kimmoun.relative_time(8.88) == 0.0 and kimmoun.relative_time(8.953, two_phase=True) == 0.0
    with pytest.raises(ValueError, match="no reported value 'P12'"):
        kimmoun.reported("P12")


def test_onset_counts_only_crossings_inside_the_window():
    t = np.arange(0.0, 1.0, 1e-5)
    p = _impact(t, onset=0.7) + 300.0 * np.exp(-0.5 * ((t - 0.1) / 5e-4) ** 2)   # an early spike, then the impact
    assert impact_onset(t, p, 60.0) < 0.1
    assert impact_onset(t, p, 60.0, window=(0.5, 0.9)) == pytest.approx(0.7 + 5e-5, abs=2e-5)
    with pytest.raises(ValueError, match=r"within \[0.8, 0.9\] s"):
        impact_onset(t, p, 100.0, window=(0.8, 0.9))   # the plateau, 85, stays under it


def _classify(points, **kw):
    from sphbench.evaluation.impact import classify_impact
    x, y = np.array(points, float).T
    return classify_impact(x, y, 1.0, tolerance=kw.pop("tolerance", 0.02), **kw)


def test_classifier_on_constructed_shapes():
    # single-valued surfaces: the run-up leads a gentle crest (slosh) or a vertical front meets the wall
    xs = np.linspace(0.0, 1.0, 101)
    assert _classify(np.column_stack((xs, 0.1 + 0.05 * np.exp(-((xs - 1.0) / 0.3) ** 2))))[0] == "slosh"
    kind, info = _classify([(0.0, 0.1), (0.9, 0.1), (0.98, 0.1), (0.995, 0.2), (1.0, 0.3)])
    assert kind == "flip-through" and info["front_angle_deg"] > 60.0 and not info["overturned"]
    # an overturning lip on the wall over a large pocket, and over a sliver of air
    pocket = [(0.0, 0.1), (0.5, 0.12), (0.8, 0.25), (0.9, 0.3), (1.0, 0.28), (0.95, 0.25), (0.9, 0.2),
              (0.92, 0.15), (1.0, 0.12)]
    kind, info = _classify(pocket)
    assert kind == "air pocket" and info["tip"] == (1.0, 0.28) and info["pocket_area"] > 0.005
    sliver = [(0.0, 0.1), (0.5, 0.12), (0.8, 0.25), (0.9, 0.3), (1.0, 0.28), (0.997, 0.25), (0.995, 0.2),
              (0.997, 0.15), (1.0, 0.13)]
    kind, info = _classify(sliver)
    assert kind == "flip-through" and info["overturned"] and info["pocket_area"] < 1e-3
    # a lip fallen on the face short of the wall: broken before it
    aerated = [(0.0, 0.1), (0.5, 0.2), (0.6, 0.3), (0.7, 0.25), (0.75, 0.15), (0.65, 0.2), (0.62, 0.12),
               (0.75, 0.115), (1.0, 0.1)]
    assert _classify(aerated, tolerance=0.05)[0] == "aerated"
    # a lip in the air, short of the wall: not the impact instant yet
    with pytest.raises(ValueError, match="has not reached the wall"):
        _classify([(0.0, 0.1), (0.6, 0.3), (0.8, 0.28), (0.7, 0.2), (1.0, 0.1)])
    with pytest.raises(ValueError, match="water side"):
        _classify([(0.0, 0.1), (1.5, 0.1), (1.0, 0.1)])


def test_an_onset_under_a_background_stays_at_the_impact():
    """A slowly rising background above 10 % of a small peak (a closed tank's compressed air under a weak
    impact) would walk the foot of the rise back by seconds: the onset is the threshold's own crossing
    instead, inside the window, never before it."""
    t = np.arange(0.0, 1.0, 1e-4)
    background = 40.0 * t                        # mbar: above 10 % of the 60 mbar peak after 0.15 s
    p = background + _impact(t, onset=0.7, peak=60.0 - 28.0, plateau=0.0)
    onset = impact_onset(t, p, 50.0, window=(0.5, 0.9))
    assert 0.5 <= onset and onset == pytest.approx(0.7 + 0.5e-3 * (50.0 - 28.0) / 32.0, abs=2e-4)
    assert impact_onset(t, p, 50.0) > 0.69        # without a window, too, the rise is looked for near the peak


def test_a_reading_above_the_threshold_when_the_window_opens_is_no_impact():
    """The two-phase tank's air reads above the threshold all along: no rise through it in the window, so
    no impact is identified (rather than an onset at the window's first sample). A rise after a dip counts,
    the background's own return included: the threshold is absolute."""
    t = np.arange(0.0, 1.0, 1e-4)
    background = np.full(t.size, 30.0)
    with pytest.raises(ValueError, match=r"never rises through 20 within \[0.5, 0.9\] s"):
        impact_onset(t, background, 20.0, window=(0.5, 0.9))
    dip = np.where((t > 0.6) & (t < 0.7), 5.0, 30.0) + _impact(t, onset=0.75, peak=100.0, plateau=0.0)
    assert impact_onset(t, dip, 20.0, window=(0.5, 0.9)) == pytest.approx(0.7, abs=2e-4)
