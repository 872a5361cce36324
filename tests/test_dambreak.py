"""Dam break against Zhou et al. (1999): the constants behind the clock and the bars (recomputed from the data),
the wire gauge, and one ci run scored as it is and with its probes replaced by the null predictions."""

import copy
import json
import math
import shutil

import h5py
import numpy as np
import pytest

from sphbench import cli
from sphbench.cases import get_case
from sphbench.cases.dambreak import (BARS, CLOCK_BOUND, FRONT_BAR, CLOCK_ORIGIN, DIGITISATION_SPREAD_P2, ENVELOPE_BARS,
                                     ENVELOPE_TAU, IMPACT_SPAN, IMPULSE_BAR, IMPULSE_TIMING, PEAK_BAR, PEAK_TIME_BAR, PLATEAU_END,
                                     RECORD_RMS, RELATIVE_TIMING, RHO, T_END, TIMING_ERRORS, VOF_ERRORS, WINDOW,
                                     ZHOU_METRICS, G, fit_clock, impact_windows, zhou_records,
                                     zhou_windows)
from sphbench.evaluation.record_features import envelope_errors, impact_features
from sphbench.evaluation.skill import skill_table
from sphbench.run.probes import _wet_length
from sphbench.run.runner import simulate
from sphbench.evaluation.scoring import align_by_threshold, align_time, series_errors

import references.data as references_data
H = 0.6


def _records():
    return zhou_records(H)


def _sorted(series):
    """(t_nd, value_nd) of a digitised series, sorted in time with repeated times dropped."""
    order = np.argsort(series.t, kind="stable")
    t, v = np.asarray(series.t)[order], np.asarray(series.values)[order]
    keep = np.concatenate(([True], np.diff(t) > 0))
    return t[keep], v[keep]


def _vof(name, scale):
    vof = references_data.load_zhou_vof()
    t_nd, v_nd = _sorted(getattr(vof, name.lower()))
    return t_nd / math.sqrt(G / H), v_nd * scale   # the VoF file is in t sqrt(g/H), h/H and p/(rho g H)


def _buchner_p1():
    t_nd, p_nd = _sorted(references_data.load_buchner_pressure().p1)
    return t_nd / math.sqrt(G / H), p_nd * RHO * G * H


# ------------------------------------------------------------------------------- constants from the data
@pytest.mark.data
def test_clock_origin_is_where_the_records_place_the_release():
    records = _records()
    origins = {}
    for name, (series, scale, level) in records.items():
        t, v = _vof(name, scale)
        origins[name] = align_by_threshold(series.t, series.values, level) - align_by_threshold(t, v, level)
    assert origins == pytest.approx({"H1": 3.390, "H2": 3.377, "P2": 3.388}, abs=1e-3)
    assert max(origins.values()) - min(origins.values()) == pytest.approx(RELATIVE_TIMING, abs=1e-3)
    assert np.mean(list(origins.values())) == pytest.approx(CLOCK_ORIGIN, abs=1e-3)
    # Buchner's release-referenced record of the same sensor
    series, _, level = records["P2"]
    buchner = align_by_threshold(series.t, series.values, level) - align_by_threshold(*_buchner_p1(), level)
    assert buchner == pytest.approx(3.409, abs=1e-3)
    for origin in (*origins.values(), buchner):
        assert abs(origin - CLOCK_ORIGIN) < CLOCK_BOUND


@pytest.mark.data
def test_bars_are_the_references_own_uncertainty():
    records = _records()
    windows = zhou_windows(records, T_END)
    t = np.arange(0.0, T_END + 1e-9, 0.005)
    for name, (series, scale, _) in records.items():
        ref = np.interp(t + CLOCK_ORIGIN, series.t, series.values, left=0.0, right=series.values[-1])
        err = lambda sim: series_errors(t, sim, series.t, series.values, window=windows[name], shift=CLOCK_ORIGIN,
                                        scale=scale).l2
        timing = max(err(np.interp(t - RELATIVE_TIMING, t, ref, left=0.0)),
                     err(np.interp(t + RELATIVE_TIMING, t, ref, right=ref[-1])))
        assert timing == pytest.approx(TIMING_ERRORS[name], abs=1e-4)
        assert err(np.zeros_like(t)) == pytest.approx(RECORD_RMS[name], abs=1e-4)
    series, scale, _ = records["P2"]
    tb, pb = _buchner_p1()
    spread = align_time(tb, pb, series.t, series.values, (CLOCK_ORIGIN - 0.1, CLOCK_ORIGIN + 0.1),
                        window=windows["P2"], scale=scale).errors.l2
    assert spread == pytest.approx(DIGITISATION_SPREAD_P2, abs=1e-4)
    assert BARS == {"H1": 0.034, "H2": 0.023, "P2": 0.057}


@pytest.mark.data
def test_envelope_bars_are_the_amplitude_part_and_a_late_record_fails():
    """The envelope holds the timing part of the uncertainty (Zhou's record displaced by tau scores nothing),
    so the bar is the amplitude part alone; the record delayed by the free-fall time fails it."""
    records = _records()
    windows = zhou_windows(records, T_END)
    t = np.arange(0.0, T_END + 1e-9, 0.005)
    rel = DIGITISATION_SPREAD_P2 / RECORD_RMS["P2"]
    assert ENVELOPE_TAU == RELATIVE_TIMING
    assert ENVELOPE_BARS == {k: round(rel * RECORD_RMS[k], 3) for k in ("H1", "H2")} == {"H1": 0.030, "H2": 0.019}
    for name in ("H1", "H2"):
        series, scale, _ = records[name]
        ref = np.interp(t + CLOCK_ORIGIN, series.t, series.values, left=0.0, right=series.values[-1])
        err = lambda sim: envelope_errors(t, sim, series.t, series.values, windows[name], CLOCK_ORIGIN,
                                          ENVELOPE_TAU, scale)
        assert err(np.interp(t - 0.9 * ENVELOPE_TAU, t, ref, left=0.0)) < 0.1 * ENVELOPE_BARS[name]
        assert err(np.interp(t - 0.25, t, ref, left=0.0)) > 2.0 * ENVELOPE_BARS[name]


def _p2_features(t, p, arrival):
    return impact_features(t, p, (arrival - 0.1, arrival + IMPACT_SPAN), (arrival + IMPACT_SPAN, arrival + PLATEAU_END))


@pytest.mark.data
def test_impact_windows_and_bars_from_the_two_records_of_the_sensor():
    """Zhou's and Buchner's records of the 0.160 m sensor both peak 0.06-0.07 s after the water arrives, inside
    the impact window, and peak again (their largest) 0.80-0.85 s after it, after the plateau's end; the bars
    are the digitisations' spread and the records' relative timing."""
    assert IMPACT_SPAN == pytest.approx(math.sqrt(H / G)) and PLATEAU_END == pytest.approx(3 * IMPACT_SPAN)
    series, scale, level = _records()["P2"]
    zhou = (np.asarray(series.t), np.asarray(series.values) / scale)
    buchner = _buchner_p1()
    buchner = (buchner[0], buchner[1] / scale)
    for t, p in (zhou, buchner):
        arrival = align_by_threshold(t, p, level / scale)
        first = _p2_features(t, p, arrival)
        assert 0.06 <= first.peak_time - arrival <= 0.07
        scored = (t >= arrival - 0.1) & (t <= arrival + WINDOW)
        largest = t[scored][np.argmax(p[scored])]
        assert PLATEAU_END < 0.80 <= largest - arrival <= 0.85
    assert PEAK_BAR == round(DIGITISATION_SPREAD_P2, 3) == 0.041
    assert PEAK_TIME_BAR == RELATIVE_TIMING
    # the impulse's timing part, as the RMS bars' (Zhou's record displaced by 13 ms, the larger error)
    records = _records()
    impact, plateau = impact_windows(records, zhou_windows(records, T_END))
    t = np.arange(0.0, T_END + 1e-9, 0.005)
    ref = np.interp(t + CLOCK_ORIGIN, series.t, series.values, left=0.0, right=series.values[-1]) / scale
    own = impact_features(*zhou, impact, plateau)
    displaced = [impact_features(t + CLOCK_ORIGIN, np.interp(t - d, t, ref, left=0.0, right=ref[-1]), impact, plateau)
                 for d in (-RELATIVE_TIMING, RELATIVE_TIMING)]
    assert max(abs(f.impulse - own.impulse) for f in displaced) / IMPACT_SPAN == pytest.approx(IMPULSE_TIMING, abs=1e-4)
    amplitude = DIGITISATION_SPREAD_P2 * (0.1 + IMPACT_SPAN) / IMPACT_SPAN
    assert IMPULSE_BAR == round(math.hypot(IMPULSE_TIMING, amplitude), 3) == 0.065
    # Zhou's top: two near-equal maxima 23 ms apart, so a displaced record can read its peak 19 ms off
    tops = zhou[0][(zhou[1] >= own.peak - 1e-4) & (zhou[0] >= impact[0]) & (zhou[0] <= impact[1])]
    assert tops.max() - tops.min() == pytest.approx(0.023, abs=1e-3)
    assert max(abs(f.peak_time - own.peak_time) for f in displaced) == pytest.approx(0.019, abs=1e-3)


@pytest.mark.data
def test_the_skill_table_of_zhous_records():
    """On every barred metric of Zhou's records an independent prediction scores below every null and the
    climatology: the VoF run on the heights, Buchner's record of the same sensor on the pressure, passing its
    bars there. The plateau is reported because the climatology all but knows it, and the plain RMS of P2
    because it ranks the VoF run below a flat line."""
    table = skill_table(get_case("dambreak"))
    assert table.violations() == []
    assert table.untested == []
    vof, buchner, ritter = (c.label for c in table.of("independent"))
    climatology = next(c.label for c in table.of("null") if c.label.startswith("climatology"))
    for metric in ("H1_envelope_error", "H2_envelope_error"):
        assert table.beats_every_null(vof, metric), metric
    for metric in ("P2_peak", "P2_peak_time", "P2_impulse"):
        assert table.beats_every_null(buchner, metric), metric
        assert table.errors[(buchner, metric)] <= table.bars[metric], metric
    plateau = table.errors[(climatology, "P2_plateau")]
    assert plateau == pytest.approx(0.009, abs=1e-3) and plateau < DIGITISATION_SPREAD_P2
    assert table.errors[(vof, "P2_error")] > table.errors[(climatology, "P2_error")]
    # Ritter's front beats the nulls on Martin & Moyce's front and fails its bar: it runs ahead of a real one
    assert table.beats_every_null(ritter, "front_error") and table.errors[(ritter, "front_error")] > FRONT_BAR


@pytest.mark.data
def test_vof_yardstick_scored_as_a_run():
    records = _records()
    windows = zhou_windows(records, T_END)
    t, sims = {}, {}
    for name, (_, scale, _) in records.items():
        t[name], sims[name] = _vof(name, scale)
    shift, errors = fit_clock(t, sims, records, windows)
    assert abs(shift - CLOCK_ORIGIN) <= CLOCK_BOUND
    assert {k: e.l2 for k, e in errors.items()} == pytest.approx(VOF_ERRORS, abs=1e-3)
    for name, e in errors.items():   # a yardstick, not a bar: the VoF run is further from Zhou than the bars
        assert e.l2 > BARS[name]


# ------------------------------------------------------------------------------------------ wire gauge
def test_wire_gauge_counts_the_wet_segments_only():
    s = np.linspace(0.0, 1.0, 11)
    layer = np.where(np.arange(11) <= 3, 1.0, 0.0)   # water from the floor to between 0.3 and 0.4
    assert _wet_length(layer, s) == pytest.approx(0.35)
    # the same layer with a jet between 0.6 and 0.8 over an air cavity: the cavity does not count
    jet = layer + np.where((np.arange(11) >= 6) & (np.arange(11) <= 8), 1.0, 0.0)
    assert _wet_length(jet, s) == pytest.approx(0.35 + 0.3)
    assert _wet_length(np.zeros_like(s), s) == 0.0
    assert _wet_length(np.ones_like(s), s) == pytest.approx(1.0)


# ------------------------------------------------------------------------------------------- a ci run
@pytest.fixture(scope="module")
def ci_run(tmp_path_factory):
    _records()
    case = get_case("dambreak")
    params = case.resolve(case.ladder("ci")[0])
    assert params["t_end"] >= T_END   # the whole scored window is simulated
    result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
    path = tmp_path_factory.mktemp("dambreak") / "run.h5"
    result.write(path)
    return result, path


def params_dx(result):
    return result.parameters["dx"]


def _score_json(path, capsys):
    capsys.readouterr()
    assert cli.main(["score", str(path), "--json"]) == 0
    return {m["name"]: m for m in json.loads(capsys.readouterr().out)["metrics"]}


@pytest.mark.validation
@pytest.mark.data
def test_dambreak_ci_run(ci_run):
    result, _ = ci_run
    assert result.stable, result.diagnosis
    case = get_case("dambreak")
    metrics = {m.name: m for m in case.evaluate(result)}
    assert set(metrics) == {m.name for m in case.metrics}
    # a simulation of the flow ranks above every prediction that knows nothing of it on the heights: the
    # nulls and the climatology of the skill table, scored the same way
    table = skill_table(case, {"dx": params_dx(result)})
    for name in ("H1_envelope_error", "H2_envelope_error"):
        assert metrics[name].error < table.best_null(name)[1], (metrics[name], table.best_null(name))
    # the impact comes when the front, which passes its bar, brings it: on time within the records' timing
    assert metrics["P2_peak_time"].passed, metrics["P2_peak_time"]
    for name in ("H1_top_error", "H2_top_error", "clock_shift", "H1_error", "H2_error", "P2_error", "P2_plateau"):
        assert metrics[name].verdict == "reported"
    assert abs(metrics["clock_shift"].value) <= CLOCK_BOUND + 1e-9
    assert metrics["front_error"].passed, metrics["front_error"]
    # the wire never reads more than the top of the water on its line
    for name in ("H1", "H2"):
        wire = result.probes[name].values[:, 0]
        top = np.nan_to_num(result.probes[f"{name}_top"].values[:, 0], nan=0.0)
        assert np.all(wire <= top + 1e-9)
    # the toe grazes the floor now and then; a handful of elastic reflections per step would mean a leak
    assert result.solver["wall_reflections"] < 0.5 * result.steps


@pytest.mark.validation
@pytest.mark.data
def test_null_probes_fail_through_sphbench_score(ci_run, tmp_path, capsys):
    """The issue's "done when": /probes/{H1,H2,P2}/values replaced by each null prediction -> all three fail;
    the unmodified file gives the run's own verdicts."""
    result, path = ci_run
    case = get_case("dambreak")
    own = {m.name: m.verdict for m in case.evaluate(result)}
    copy = tmp_path / "unmodified.h5"
    shutil.copy(path, copy)
    assert {k: m["verdict"] for k, m in _score_json(copy, capsys).items()} == own
    params = result.parameters
    t_ref = case._times(params)
    for label, series in case.null_series(params):
        nulled = tmp_path / "null.h5"
        shutil.copy(path, nulled)
        with h5py.File(nulled, "r+") as f:
            for name in ("H1", "H2", "P2"):
                t = f[f"probes/{name}/time"][...]
                values = np.interp(t, t_ref, series[name]).reshape(f[f"probes/{name}/values"].shape)
                f[f"probes/{name}/values"][...] = values
        verdicts = {k: m["verdict"] for k, m in _score_json(nulled, capsys).items()}
        barred = ("H1_envelope_error", "H2_envelope_error", "P2_peak", "P2_impulse") + \
            (() if label.startswith("scaled") else ("P2_peak_time",))   # scaling keeps the timing
        assert {verdicts[name] for name in barred} == {"fail"}, (label, verdicts)


@pytest.mark.validation
@pytest.mark.data
def test_a_result_written_before_a_parameter_existed_is_scored_and_plotted(ci_run):
    """Files from before `tank_length` existed (the published dx 0.012-0.024 runs) ran in the default tank:
    their scores and reference curves read the default instead of failing on the missing key."""
    result, _ = ci_run
    case = get_case("dambreak")
    old = copy.deepcopy(result)
    del old.parameters["tank_length"]
    assert sorted(case.reference_curves(old)) == sorted(case.reference_curves(result))
    assert [m.value for m in case.evaluate(old)] == [m.value for m in case.evaluate(result)]


SMALL_TANK = {"dx": 0.075, "tank_length": 1.61, "tank_height": 0.6, "column_height": 0.3, "column_width": 0.6}


def test_instruments_none_leaves_zhous_out_frees_their_names_and_says_so(tmp_path, capsys):
    case = get_case("dambreak")
    with pytest.raises(Exception, match="'gauge_H1' must be inside the tank"):   # Zhou's H1 is at 2.725 m
        case.resolve(SMALL_TANK)
    params = case.resolve({**SMALL_TANK, "instruments": "none"})
    scene = case.build(params)
    assert [p.name for p in scene.probes] == ["front"]
    assert [i.name for i in case.inputs(params)] == ["front"]
    assert case.describe()["name"] == "dambreak" and params["top"] == "open"
    out = tmp_path / "small.h5"
    args = ["run", "dambreak", "--t-end", "0.05", "--no-progress", "--out", str(out),
            "--probe", "gauge:x=1.2,name=H1",
            "--probe", "pressure:x=1.61,y=0.1,size=0.05,name=P2"]
    for key, value in {**SMALL_TANK, "instruments": "none"}.items():
        args += ["--set", f"{key}={value}"]
    assert cli.main(args) == 0
    from sphbench.run.result import RunResult
    result = RunResult.read(out)
    assert {"H1", "P2", "front"} <= set(result.probes)
    metrics = {m["name"]: m for m in result.metrics}
    for name in (*ZHOU_METRICS, "H1_top_error", "H2_top_error"):
        assert metrics[name]["description"] == "not scored: instruments=none" and metrics[name]["passed"] is None
    assert "instruments" not in metrics["front_error"]["description"]   # the front is the case's, always there


def test_the_top_closes_and_an_escape_over_the_open_wall_is_named_overtopping():
    from sphbench.core.integrate import overtopped_wall
    case = get_case("dambreak")
    open_walls = case.build(case.resolve({"dx": 0.1})).walls
    assert [w.name for w in open_walls] == ["bottom", "right", "left"]   # today's scene, unchanged
    closed = case.build(case.resolve({"dx": 0.1, "top": "closed"})).walls
    assert [w.name for w in closed] == ["bottom", "right", "top", "left"] and closed[2].start == (3.22, 1.8)
    wall, end = overtopped_wall(open_walls, 3.3, 0.4)   # beyond the right wall, where the domain goes on
    assert wall.name == "right" and end == (3.22, 1.8)
    assert overtopped_wall(closed, 3.3, 0.4) is None
