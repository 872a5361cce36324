"""The beach case (Kimmoun et al.'s impact): geometry and probe placement, the scoring on a synthetic
pressure history built from the reported values, the bands, and a ci run end to end."""

import math
import numpy as np
import pytest

from references import kimmoun
from sphbench.cases import CaseError, get_case
from sphbench.cases.beach import LENGTH, RISE, TOE, bottom, drop_jitter, gauge_crest_time
from sphbench.evaluation.falsify import synthetic_result
from sphbench.run.result import Series
from sphbench.run.runner import simulate


def test_flume_geometry_and_probe_placement():
    case = get_case("beach")
    params = case.resolve({"dx": 0.05})
    scene = case.build(params)
    walls = {w.name: w for w in scene.walls}
    assert TOE == pytest.approx(3.95) and RISE == pytest.approx(10.55 / 14.85)
    assert walls["slope"].start == (TOE, 0.0) and walls["slope"].end == pytest.approx((14.5, RISE))
    assert walls["wall"].start == pytest.approx((14.5, RISE)) and walls["piston"].motion.moving
    p = scene.particles
    # water only, below the still-water level and at least half a spacing clear of the bed (along its normal)
    assert p.y.max() < params["depth"] and np.all(p.x > 0) and np.all(p.x < LENGTH)
    normal_gap = (p.y - bottom(p.x)) * np.where(p.x < TOE, 1.0, 1.0 / math.hypot(1.0, 1.0 / 14.85))
    assert normal_gap.min() > 0.49 * params["dx"]
    probes = {pr.name: pr for pr in scene.probes}
    for name, height in kimmoun.SENSORS.items():
        assert probes[name].wall == "wall" and probes[name].centre == height   # above the end of the slope
        assert probes[name].diameter == params["sensor_diameter"]
    assert probes["gauge"].x == 2.8
    assert {"runup", "wall_force", "crest"} <= set(probes)
    # the still water at the wall: h - rise = 2.6 mm for the thesis's single-phase depth
    assert params["depth"] - RISE == pytest.approx(0.713 - 0.7104, abs=1e-4)


def test_two_phase_flume_has_air_and_a_closed_top():
    case = get_case("beach")
    scene = case.build(case.resolve({"dx": 0.1, "model": "two_phase", "depth": 0.7185}))
    assert "top" in {w.name for w in scene.walls}
    phase = scene.particles.phase
    assert set(np.unique(phase)) == {0, 1}
    water, air = scene.phases
    assert air.eos.c0 == pytest.approx(water.eos.c0 * math.sqrt(1000.0 * 1.4 / (1.29 * 7.0)))
    assert scene.particles.y[phase == 1].max() < 3.0


def test_beach_parameters_are_checked():
    with pytest.raises(CaseError, match="amplitude"):
        get_case("beach").resolve({"amplitude": 0.6})
    with pytest.raises(CaseError, match="'dx'"):
        get_case("beach").resolve({"dx": 0.2})


def test_band_metric():
    case = get_case("beach")
    params = case.resolve({})
    # the run-up's lower bound is judged one-sided: at or above 4.38 a passes (the thesis's own SPH, 6.08, too)
    record = kimmoun.reported("runup_over_a")
    for value in (4.38, 6.08, 20.0):
        above = case.band_metric(record, value, params)
        assert above.passed and above.error == 0.0
    below = case.band_metric(record, 4.0, params)
    assert below.passed is False and below.error == pytest.approx(0.38 / 4.38)
    assert case.band_metric(record, math.nan, params).passed is False
    # a figure reading with no stated uncertainty is reported, with its relative distance
    plateau = case.band_metric(kimmoun.reported("plateau_P10"), 100.0, params)
    assert plateau.passed is None and plateau.error == pytest.approx(12.5 / 87.5)
    # only "a little lower than P10's 125 mbar" is written for P11's dome: reported, an upper bound alone
    # cannot fail zero, halved or flat records
    upper_only = case.band_metric(kimmoun.reported("dome_P11"), 130.0, params)
    assert upper_only.passed is None and upper_only.error == pytest.approx(5.0 / 125.0)


def test_only_written_bounds_are_barred():
    """The thesis states no uncertainty for its readings of the figures: only the run-up's lower bound (and
    the two-phase spurious peaks) carry a bar."""
    case = get_case("beach")
    single, two = case.resolve({}), case.resolve({"model": "two_phase", "depth": 0.7185})
    assert {m.name for m in case.metrics if m.bar(single) is not None} == {"runup_over_a"}
    assert {m.name for m in case.metrics if m.bar(two) is not None} == {"runup_over_a", "spurious_peaks"}
    for record in kimmoun.EXPERIMENT:
        assert record.source in case.spec(record.name).source


def _synthetic_history(onset=8.9):
    """Wall pressures shaped as the thesis describes the experiment (Pa), on the simulation's clock."""
    case = get_case("beach")
    params = case.resolve({})
    return synthetic_result(case, params, probes=case.experiment_record(params, onset=onset))


def test_scores_of_a_history_shaped_as_the_experiment():
    case = get_case("beach")
    result = _synthetic_history(onset=8.9)
    assert case.onset(result) == pytest.approx(8.9, abs=5e-4)   # the foot of the first peak's rise
    metrics = {m.name: m for m in case.evaluate(result)}
    for record in kimmoun.EXPERIMENT:
        expected = 0.0 if record.value is None else 0.02    # the record's own values, read back
        assert metrics[record.name].error <= expected, metrics[record.name]
    assert metrics["runup_over_a"].passed is True and metrics["spurious_peaks"].value == 0.0
    # the onset is reported against the thesis's own SPH onset, with a real error
    assert metrics["onset"].passed is None and metrics["onset"].error == pytest.approx(0.02, abs=5e-4)
    # halved wall pressures are half a reading away from it (reported), and a halved run-up fails its bound
    weak = _synthetic_history()
    for name in ("P10", "P9"):
        weak.probes[name] = Series(name, weak.probes[name].time, 0.5 * weak.probes[name].values)
    h = weak.parameters["depth"]
    weak.probes["runup"] = Series("runup", weak.probes["runup"].time, h + 0.5 * (weak.probes["runup"].values - h))
    weak_metrics = {m.name: m for m in case.evaluate(weak)}
    assert weak_metrics["plateau_P10"].error == pytest.approx(0.5, abs=0.02)
    assert weak_metrics["runup_over_a"].passed is False


def test_the_impact_clock_is_windowed_on_the_wave_s_arrival():
    """The two-phase runs' first 20 mbar crossings came at 0.011, 0.128 and 2.23 s, long before the wave can
    reach the wall (8.39 s at the earliest: its crest at c = sqrt(g (h + a)) along the whole flume; 12.15 s at
    the latest: at sqrt(g d) over the slope). A spike there is not the impact; a spike alone is no impact."""
    from sphbench.cases.beach import arrival_window, gauge_crest_time
    from sphbench.evaluation.impact import impact_onset
    case = get_case("beach")
    early, late = arrival_window(0.713, 0.0864, 3.8)
    assert (early, late) == pytest.approx((8.387, 12.147), abs=1e-3)
    # Goring's crest passes the 2.8 m gauge at 4.21 s (the ci run's gauge: 4.19 s); early = (14.5 + lambda) / c
    assert gauge_crest_time(0.713, 0.0864, 3.8) == pytest.approx(4.209, abs=1e-3)
    assert kimmoun.ONSET_SINGLE_PHASE > early and kimmoun.ONSET_TWO_PHASE > early
    result = _synthetic_history(onset=8.9)
    t0 = np.arange(0.0, 8.0, 1e-3)
    spike = 300.0 * kimmoun.MBAR * np.exp(-0.5 * ((t0 - 0.128) / 5e-4) ** 2)
    for name in ("P9", "P10", "P11"):
        s = result.probes[name]
        result.probes[name] = Series(name, np.concatenate((t0, s.time)),
                                     np.concatenate((spike[:, None], s.values)), unit="Pa")
    p10 = result.probes["P10"]
    assert impact_onset(p10.time, p10.values[:, 0], 20.0 * kimmoun.MBAR) < 0.2    # the unwindowed clock
    metrics = {m.name: m for m in case.evaluate(result)}
    assert metrics["onset"].value == pytest.approx(8.9, abs=5e-4)
    assert metrics["plateau_P10"].error < 0.02 and metrics["first_peak_P10"].error < 0.02
    # the spike alone: no impact in the window, every score on the clock NaN (a barred one fails)
    for name in ("P9", "P10", "P11"):
        s = result.probes[name]
        result.probes[name] = Series(name, s.time, np.where(s.time[:, None] < 8.0, s.values, 0.0), unit="Pa")
    two = case.resolve({"model": "two_phase", "depth": 0.7185})
    result.parameters = dict(two)
    metrics = {m.name: m for m in case.evaluate(result)}
    assert math.isnan(metrics["onset"].value) and "no impact" in metrics["onset"].description
    assert metrics["spurious_peaks"].passed is False and math.isnan(metrics["plateau_P10"].value)
    # a run ending before the window opens is not scored on the clock (the run-up still is)
    short = case.resolve({"t_end": 5.0})
    result.parameters = dict(short)
    metrics = {m.name: m for m in case.evaluate(result)}
    assert metrics["onset"].tolerance is None and metrics["onset"].description.startswith("not scored")
    assert metrics["runup_over_a"].barred


def test_the_thesis_s_sph_as_an_independent_prediction_beats_every_null():
    """The thesis's single-phase SPH (run-up 6.08 a, Fig. 4.19) passes the run-up's lower bound, which every
    null that targets it fails; no null scores a smaller error."""
    from sphbench.evaluation.falsify import falsify
    case = get_case("beach")
    for overrides in case.falsification_parameters():
        params = case.resolve(overrides)
        (sph,) = case.independent_predictions(params)
        assert sph.targets == ("runup_over_a",) and sph.expect == "pass"
        mine = {m.name: m for m in case.evaluate(sph.result)}["runup_over_a"]
        assert mine.passed and mine.value == pytest.approx(6.08, rel=1e-3)
        rows = [r for r in falsify(case, overrides) if r["metric"] == "runup_over_a" and r["expect"] == "fail"]
        assert len(rows) >= 3 and all(r["verdict"] == "fail" and r["error"] > mine.error for r in rows)
        assert any("climatology: flat at the record's mean" in r["prediction"] for r in rows)


def test_no_impact_fails_every_barred_score():
    case = get_case("beach")
    result = _synthetic_history()
    for name in ("P9", "P10", "P11"):
        result.probes[name] = Series(name, result.probes[name].time, 0.0 * result.probes[name].values)
    metrics = {m.name: m for m in case.evaluate(result)}
    assert math.isnan(metrics["onset"].value) and metrics["onset"].passed is None
    for record in kimmoun.EXPERIMENT:
        if record.sensor and metrics[record.name].barred:
            assert metrics[record.name].passed is False, record.name


def test_spurious_peaks_are_found_on_the_relative_clock():
    case = get_case("beach")
    result = _synthetic_history(onset=8.9)
    t = result.probes["P10"].time
    extra = 300.0 * kimmoun.MBAR * np.exp(-0.5 * ((t - 8.9 - 0.025) / 0.0005) ** 2)
    result.probes["P10"] = Series("P10", t, result.probes["P10"].values + extra[:, None])
    metrics = {m.name: m for m in case.evaluate(result)}
    assert metrics["spurious_peaks"].value == 1.0


def test_drop_jitter_keeps_an_overturning_lip():
    x = np.array([0.0, 0.10, 0.09, 0.20, 0.30, 0.10, 0.05])   # a 0.01 step back (noise), then a lip
    y = np.arange(x.size, dtype=float)
    kx, ky = drop_jitter(x, y, 0.05)
    np.testing.assert_array_equal(kx, [0.0, 0.10, 0.20, 0.30, 0.10, 0.05])
    np.testing.assert_array_equal(ky, [0, 1, 3, 4, 5, 6])


@pytest.mark.validation
def test_beach_ci_run_end_to_end():
    case = get_case("beach")
    params = case.resolve({"dx": 0.05})
    result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
    assert result.stable, result.diagnosis
    metrics = {m.name: m for m in case.evaluate(result)}
    # the clock finds the impact inside the wave's arrival window at the wall (8.39 to 12.15 s), after the
    # gauge at 2.8 m saw the crest pass at Goring's phase (4.21 s; measured 4.19 s)
    early, late = case.arrival_window(params)
    assert early < metrics["onset"].value < late, metrics["onset"]
    gauge = result.probes["gauge"]
    t_crest = gauge.time[int(np.nanargmax(gauge.values[:, 0]))]
    # within 0.1 s: this rung's crest, 0.61 a, is 2 % slower than a's, 0.09 s over Goring's 11.8 m to the gauge
    assert abs(t_crest - gauge_crest_time(params["depth"], params["amplitude"], params["k_lambda"])) < 0.1
    # on that clock the water stands on the wall during the plateau: the run-up tops the highest sensor (P9)
    # and every sensor reads a positive pressure there (a false clock, before the wave, reads a dry wall)
    assert params["depth"] + metrics["runup_over_a"].value * params["amplitude"] > RISE + kimmoun.SENSORS["P9"]
    for name in ("plateau_P9", "plateau_P10", "plateau_P11", "first_peak_P10", "dome_P10"):
        assert metrics[name].value > 0.0, metrics[name]
    # the impact type is reported, never barred; it is read off the snapshot at most one shape_interval before
    # the onset, and agrees with that surface: overturned (air pocket, aerated) exactly when x turns back
    impact = metrics["impact_type"]
    assert impact.verdict == "reported" and math.isfinite(impact.value), impact
    shot, _, _ = case._shape_snapshot(result, metrics["onset"].value)
    assert metrics["onset"].value - shot.time <= params["shape_interval"] + 1e-9
    kx, _ = drop_jitter(*case.impact_shape(result, metrics["onset"].value), params["dx"])
    assert (impact.value >= 2.0) == bool(np.any(np.diff(kx) < -1e-12)), impact
    # the free surface it is read from runs from 1 m offshore to the wall (through a film on the wall or the
    # slope, which the particle chain used before this lost)
    sx, sy = case.impact_shape(result, metrics["onset"].value)
    assert sx[0] == pytest.approx(LENGTH - 1.0) and sx[-1] > LENGTH - 3.0 * params["dx"]
    # the wave gauge saw the solitary wave pass at 2.8 m (a is 1.7 dx on this rung: 0.61 a measured)
    crest = np.nanmax(result.probes["gauge"].values[:, 0]) - params["depth"]
    assert 0.5 * params["amplitude"] < crest < 1.2 * params["amplitude"]
    # the cost of the run is recorded beside its scores, to set against the thesis's (THESIS_COST)
    assert result.particles > 0 and result.steps > 0 and result.loop_time_s > 0


@pytest.mark.validation
def test_two_phase_beach_starts_stably():
    # the two-phase flume (air to the closed top at 3 m, c_air = 349 m/s) over the piston's first steps: the
    # full run is a long one (the thesis: 168 h on 128 processors at dx = 0.005 m)
    case = get_case("beach")
    params = case.resolve({"dx": 0.1, "model": "two_phase", "depth": 0.7185, "t_end": 0.05, "shape_from": 1.0})
    result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
    assert result.stable, result.diagnosis
    assert result.solver["features"]["multiphase"]
    fin = result.final_state
    water = fin["phase"] == 0
    assert fin["y"][water].max() < params["depth"] + 0.05        # the water stays under its air
