"""The soliton flume at ci resolution: crest, arrival, shape and run-up against theory, and their order."""

import numpy as np
import pytest

from sphbench.cases import get_case
from sphbench.core.features import Features
from sphbench.evaluation.ladder import ladder_orders
from sphbench.run.runner import simulate
from sphbench.evaluation.scoring import richardson


def test_soliton_scene_uses_a_moving_wall_and_no_viscosity():
    case = get_case("soliton")
    params = case.resolve({})
    scene = case.build(params)
    f = Features.from_scene(scene)
    assert f.moving_walls and f.concave_corners and not f.viscosity and f.diffusion == "rusanov"
    # the piston starts at rest where the fluid starts, and its stroke is Goring's 2 a / (k h)
    piston = case.piston(params)
    assert piston.position(0.0) == 0.0
    assert scene.metadata["stroke"] == pytest.approx(2 * piston.wave.a / (piston.wave.k * params["depth"]))


def test_wave_theory_sets_the_paddle_and_the_target():
    """The exact wave's paddle has its own stroke (the exact wave carries more volume than sech^2), and the
    scores compare with the exact profile."""
    case = get_case("soliton")
    first, exact = (case.resolve({"wave_theory": th, "amplitude_ratio": 0.5}) for th in ("first", "exact"))
    assert case.piston(exact).stroke != pytest.approx(case.piston(first).stroke, rel=1e-3)
    t = np.linspace(0.0, 5.0, 501)
    assert case.target_elevation(exact, 2.0, t).max() == pytest.approx(0.05, rel=1e-3)
    with pytest.raises(ValueError, match="wave_theory"):
        case.resolve({"wave_theory": "stokes"})


def test_paper_ladder_is_table_4_1():
    case = get_case("soliton")
    rungs = case.ladder("paper")
    series = [r for r in rungs if "amplitude_ratio" not in r]
    assert [(r["dx"], r["dt"]) for r in series] == [(0.0025, 1.5e-4), (0.002, 1.2e-4), (0.0015, 1e-4), (0.001, 6e-5)]
    assert [r["amplitude_ratio"] for r in rungs if "amplitude_ratio" in r] == [0.3, 0.35, 0.4, 0.5, 0.6, 0.7, 0.75]


def test_bars_come_from_the_theories_accuracy():
    """At a/h = 0.25 the first-order wave's celerity is 0.16 % above the fully nonlinear one's: amplitude bar
    1.6 %, arrival 0.020 / (k c) at 2 m, run-up 1.75 %, the wall pressure's rise 1.75 % (the amplitude
    uncertainty of the run's own crest times d ln R / d ln a); broke is barred up to 0.70 (no break) and from
    0.75 for the thesis's first-order wave at 40 particles per depth (a break), reported between."""
    case = get_case("soliton")
    params = case.resolve({})
    bars = {m.name: m.bar(params) for m in case.metrics}
    assert bars["amplitude_error"] == pytest.approx(0.0159, abs=5e-4)
    assert bars["arrival_error"] == pytest.approx(0.0198, abs=5e-4)
    assert bars["runup"] == pytest.approx(0.0175, abs=5e-4)
    assert bars["wall_pressure_max"] == pytest.approx(0.0175, abs=5e-4)
    assert bars["reflection_loss"] is None and bars["broke"] == 0.0
    high = case.resolve({"amplitude_ratio": 0.72})
    assert case.spec("broke").bar(high) is None and case.spec("wall_pressure_max").bar(high) is None
    breaking = {"amplitude_ratio": 0.76, "dx": 0.0025}
    assert case.spec("broke").bar(case.resolve(breaking)) == 0.0
    assert case.spec("broke").bar(case.resolve({**breaking, "dx": 0.005})) is None          # coarser than 40 / h
    assert case.spec("broke").bar(case.resolve({**breaking, "wave_theory": "exact"})) is None   # a steady wave
    # the bars grow with a/h, as the first-order theory's error does
    assert case.spec("amplitude_error").bar(case.resolve({"amplitude_ratio": 0.5})) > bars["amplitude_error"]


@pytest.fixture(scope="module")
def ci_ladder():
    """The ci ladder (6, 8 and 10 particles per depth on the 2.5 m flume, to 3.2 s): about ten minutes on one
    core."""
    case = get_case("soliton")
    runs = []
    for rung in case.ladder("ci"):
        params = case.resolve(rung)
        result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
        assert result.stable, result.diagnosis
        runs.append((params, {m.name: m for m in case.evaluate(result)}))
    return runs


@pytest.mark.validation
def test_soliton_ci_validation(ci_ladder):
    params, metrics = ci_ladder[1]   # dx = 0.0125 m, the case's default
    h = params["depth"]
    assert metrics["reflection_loss"].passed is None
    # a/h = 0.25 is far below any breaking: the crest arrives (above a / 2 at the last scored gauge) and no
    # particle outruns c
    assert metrics["broke"].value == 0.0 and metrics["broke"].passed
    # the wall's maximum pressure lies between the probe's hydrostatic level and the hydrostatic level of the
    # run's own run-up (the fluid at the wall decelerates downwards as the run-up peaks, as in the collision),
    # and matches the collision of the run's own wave within its bar (measured: 1.3 % against 1.75 %)
    p_max, rise = metrics["wall_pressure_max"].value, metrics["runup"].value
    assert 1000.0 * 9.81 * (h - 0.5 * params["dx"]) < p_max < 1000.0 * 9.81 * (h + rise - 0.5 * params["dx"])
    assert metrics["wall_pressure_max"].passed, metrics["wall_pressure_max"]
    # the run-up is within the reference's accuracy at ci (0.7 % against a 1.75 % bar when measured)
    assert metrics["runup"].passed, metrics["runup"]
    # the run-up must exceed the linear 2a, as the thesis and every nonlinear theory say
    assert metrics["runup"].value > 2 * params["amplitude_ratio"] * params["depth"]


@pytest.mark.validation
def test_soliton_converges_on_the_ci_ladder(ci_ladder):
    """Crest, run-up and wall pressure converge monotonically as dx halves. The crest's error against the
    target wave falls at order 1.2 (measured; expected 1, levelling off at the piston's generation error of
    about 1.4 %); run-up and wall pressure have no exact limit here (the wave is not exactly the target),
    so their order is the three-grid (Richardson) order of the values (3.3 and 0.95 measured on a 6-8-12
    particles-per-depth ladder; this one's refinement ratios are 4/3 and 5/4). The bars are half the expected order."""
    summaries = [{"parameters": p, "metrics": [m.to_dict() for m in ms.values()]} for p, ms in ci_ladder]
    orders = {c["metric"]: c for c in ladder_orders(get_case("soliton"), summaries)}
    assert orders["amplitude_error"]["observed_order"] > 0.5, orders["amplitude_error"]
    dx = [p["dx"] for p, _ in ci_ladder]
    for name in ("runup", "wall_pressure_max"):
        values = [ms[name].value for _, ms in ci_ladder]
        steps = np.diff(values)
        assert steps[0] * steps[1] > 0, (name, values)   # monotone
        assert richardson(dx, values).order > 0.5, (name, values)
    assert orders["wall_pressure_max"]["observed_order"] > 0.5, orders["wall_pressure_max"]


def test_fully_nonlinear_foot_pressure_lies_under_the_hydrostatic_run_up():
    """The collision's foot pressure (the wall pressure's reference) starts hydrostatic, and at its maximum
    lies below rho g (h + R), the fluid at the wall decelerating downwards as the run-up peaks (a/h = 0.1:
    1.188 against 1.206 rho g h; 1.409 against 1.540 at 0.25)."""
    from references.soliton.collision import head_on_collision
    r = head_on_collision(0.1)
    assert r.foot_pressure[0] == pytest.approx(1.0, abs=1e-9)
    assert 1.0 + 0.9 * r.runup < r.foot_pressure_max < 1.0 + r.runup
    assert abs(r.foot_pressure_max - r.foot_pressure.max()) < 1e-4   # Richardson against the fine run


def test_crest_scores_are_read_where_the_wall_reflection_leaves_them_alone():
    """At a/h = 0.1 the wave is long (1/k = 0.37 m) and its reflection from the wall of the 2.5 m flume reaches
    the 2 m gauge while the incident crest passes it: the theory's own record (target plus mirror image) then
    misses the crest bars there (+1.7 % of a against a 0.55 % bar, 0.17 a RMS against 0.020). The crest scores
    move to the 1.5 m gauge, where the reflection moves them by under a quarter of each bar, and the theory
    written as a run passes every bar there; at the thesis's a/h = 0.25 the 2 m gauge is still the one scored."""
    from sphbench.cases.soliton import _reflection_effect, _scored_gauges, _x_ref, first_order_accuracy
    from sphbench.evaluation.falsify import MIN_NULLS, coverage, falsify
    case = get_case("soliton")
    assert {"dx": 0.1 / 6, "amplitude_ratio": 0.1} in case.falsification_parameters()
    params = case.resolve({"dx": 0.1 / 6, "amplitude_ratio": 0.1})
    d_amp, _, d_l2 = _reflection_effect(0.1, 0.1, "first", 0.5)          # the 2 m gauge, 0.5 m from the wall
    acc = first_order_accuracy(0.1)
    assert d_amp == pytest.approx(0.0169, abs=5e-4) and d_amp > acc["amplitude"]
    assert d_l2 == pytest.approx(0.174, abs=5e-3) and d_l2 > acc["l2"] + acc["amplitude"]
    assert _scored_gauges(params) == [0.5, 1.0, 1.5] and _x_ref(params) == 1.5
    assert _x_ref(case.resolve({"dx": 0.1 / 6})) == 2.0
    rows = falsify(case, {"dx": 0.1 / 6, "amplitude_ratio": 0.1})
    assert all(r["ok"] for r in rows), [r for r in rows if not r["ok"]]
    passed = {r["metric"] for r in rows if r["expect"] == "pass"}
    assert {"amplitude_error", "arrival_error", "elevation_l2", "amplitude_loss", "runup"} <= passed
    assert min(coverage(case, rows, params).values()) >= MIN_NULLS


def test_a_flume_too_short_for_the_wave_is_refused_and_a_short_run_not_scored():
    """a/h = 0.02 on the 2.5 m flume leaves no two gauges clear of the reflection: refused, naming the flume
    length that would do. A run whose t_end ends before a score's window leaves that score unscored, its bar
    None (a/h = 0.05: the crest meets the wall at 4.39 s, after the default t_end of 4 s)."""
    from sphbench.cases.base import CaseError
    case = get_case("soliton")
    with pytest.raises(CaseError, match=r"parameter 'flume_length' must be >= 3\.59 m") as err:
        case.resolve({"amplitude_ratio": 0.02})
    assert "\n" not in str(err.value)
    case.resolve({"amplitude_ratio": 0.02, "flume_length": 3.59})
    params = case.resolve({"amplitude_ratio": 0.05})
    bars = {m.name: m.bar(params) for m in case.metrics}
    assert bars["runup"] is None and bars["wall_pressure_max"] is None and bars["amplitude_error"] > 0
    assert case.resolve({"amplitude_ratio": 0.05, "t_end": 5.0}) and \
        case.spec("runup").bar(case.resolve({"amplitude_ratio": 0.05, "t_end": 5.0})) > 0
    short = case.resolve({"t_end": 0.1, "amplitude_ratio": 0.1})
    assert all(m.bar(short) is None for m in case.metrics)
    null = case.null_predictions(short)[0].result
    assert all(m.passed is None for m in case.evaluate(null))


def test_wall_pressure_is_judged_for_the_wave_the_run_made():
    """The stored wendland ci run (dx = 0.01 m) had its crest 21 % low and its run-up 24 % low, yet its wall
    pressure, 1329.6 Pa, matched the target's collision (1332.8 Pa). Against the collision of its own wave
    (a/h = 0.197 at 2 m: 1266.0 Pa) its rise is 19 % high. Nulls 20 % low, in the pressure's rise or in the
    wave under the target's pressure, fail; the theory written as a run passes."""
    from sphbench.evaluation.falsify import falsify
    case = get_case("soliton")
    rows = {r["prediction"]: r for r in falsify(case, {"dx": 0.1 / 6}) if r["metric"] == "wall_pressure_max"}
    assert rows["wall pressure's rise 20 % low"]["verdict"] == "fail"
    assert rows["wall pressure's rise 20 % low"]["error"] == pytest.approx(0.20, abs=0.01)
    assert rows["wave 20 % low, the target's wall pressure"]["verdict"] == "fail"
    assert rows["wave 20 % low, the target's wall pressure"]["error"] > 0.15
    assert rows["the theory as a run"]["verdict"] == "pass"
    params = case.resolve({"dx": 0.01})
    hydro = case.hydrostatic_at_probe(params)
    own = case.wall_pressure_reference(params, 0.01972935 / 0.1)
    assert own == pytest.approx(1266.0, abs=0.5)
    assert ((1329.63 - hydro) - (own - hydro)) / (own - hydro) > 5 * case.spec("wall_pressure_max").bar(params)


def test_broke_is_judged_against_the_breaking_the_thesis_reports():
    """No break up to a/h = 0.70, once the crest has arrived (a run with no wave fails); a break from 0.75 for
    the thesis's first-order wave at 40 particles per depth (the steady wave's speeds then fail); reported
    between."""
    case = get_case("soliton")
    params = case.resolve({"dx": 0.1 / 6})
    ref = case._theory_record(params)
    metrics = {m.name: m for m in case.evaluate(case.reference_prediction(params).result)}
    assert metrics["broke"].value == 0.0 and metrics["broke"].passed
    flat = {x: np.zeros_like(eta) for x, eta in ref["gauges"].items()}
    no_wave = case._as_result(params, flat, ref["runup"], ref["pressure"], ref["speed"])
    broke = {m.name: m for m in case.evaluate(no_wave)}["broke"]
    assert np.isnan(broke.value) and broke.passed is False and "never arrived" in broke.description
    breaking = case.resolve({"dx": 0.0025, "amplitude_ratio": 0.76})
    ref = case._theory_record(breaking)
    steady = case._as_result(breaking, ref["gauges"], ref["runup"], ref["pressure"], ref["speed"])
    assert {m.name: m for m in case.evaluate(steady)}["broke"].passed is False
    outran = case._as_result(breaking, ref["gauges"], ref["runup"], ref["pressure"], 2.0 * ref["speed"] / 0.76)
    assert {m.name: m for m in case.evaluate(outran)}["broke"].passed is True
    between = case.resolve({"dx": 0.0025, "amplitude_ratio": 0.72})
    ref = case._theory_record(between)
    steady = case._as_result(between, ref["gauges"], ref["runup"], ref["pressure"], ref["speed"])
    assert {m.name: m for m in case.evaluate(steady)}["broke"].passed is None
