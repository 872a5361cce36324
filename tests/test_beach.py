"""The beach case (Kimmoun et al.'s impact): geometry and probe placement, the scoring on a synthetic
pressure history built from the reported values, the bands, and a ci run end to end."""

import math
import numpy as np
import pytest

from references import kimmoun
from sphbench.cases import CaseError, get_case
from sphbench.cases.beach import LENGTH, RISE, TOE, bottom, drop_jitter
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
    record = kimmoun.reported("plateau_P10")      # 87.5 mbar in [80, 95]
    inside = case.band_metric(record, 90.0, params)
    assert inside.passed and inside.error == 0.0
    outside = case.band_metric(record, 100.0, params)
    assert outside.passed is False and outside.error == pytest.approx(5.0 / 87.5)
    assert case.band_metric(record, math.nan, params).passed is False
    # only "a little lower than P10's 125 mbar" is written for P11's dome: reported, an upper bound alone
    # cannot fail zero, halved or flat records
    upper_only = case.band_metric(kimmoun.reported("dome_P11"), 130.0, params)
    assert upper_only.passed is None and upper_only.error == pytest.approx(5.0 / 125.0)


def _synthetic_history(onset=8.9):
    """Wall pressures shaped as the thesis describes the experiment (Pa), on the simulation's clock."""
    case = get_case("beach")
    params = case.resolve({})
    return synthetic_result(case, params, probes=case.experiment_record(params, onset=onset))


def test_scores_of_a_history_shaped_as_the_experiment_fall_in_every_band():
    case = get_case("beach")
    result = _synthetic_history(onset=8.9)
    assert case.onset(result) == pytest.approx(8.9, abs=5e-4)   # the foot of the first peak's rise
    metrics = {m.name: m for m in case.evaluate(result)}
    for record in kimmoun.EXPERIMENT:
        assert metrics[record.name].passed is not False, metrics[record.name]
    assert metrics["spurious_peaks"].value == 0.0
    # the onset is reported against the thesis's own SPH onset, with a real error
    assert metrics["onset"].passed is None and metrics["onset"].error == pytest.approx(0.02, abs=5e-4)
    # the thesis's single-phase plateaus (50, 50, 25 mbar) fail the experiment's bands
    weak = _synthetic_history()
    for name in ("P10", "P9"):
        weak.probes[name] = Series(name, weak.probes[name].time, 0.5 * weak.probes[name].values)
    weak_metrics = {m.name: m for m in case.evaluate(weak)}
    assert weak_metrics["plateau_P10"].passed is False and weak_metrics["plateau_P9"].passed is False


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
    # the wave reaches the wall and the clock finds its impact within a wave period of the thesis's 8.88 s
    assert abs(metrics["onset"].value - kimmoun.ONSET_SINGLE_PHASE) < 0.3
    # every reported value is measured (this coarse rung is far from the experiment: no band asserted)
    for record in kimmoun.EXPERIMENT:
        assert math.isfinite(metrics[record.name].value), record.name
    assert metrics["runup_over_a"].value > 1.0
    # the impact type is reported, never barred: a type where the surface at the onset classifies, else "not
    # found" (a lip short of the wall at the last snapshot before the onset, say)
    impact = metrics["impact_type"]
    assert impact.verdict == "reported"
    assert impact.value in (0.0, 1.0, 2.0, 3.0) or "not found" in impact.description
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
