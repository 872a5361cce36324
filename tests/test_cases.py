"""Case framework and the validation runs at ci resolution (hydrostatic ladder with its observed order)."""

import math

import numpy as np
import pytest

from sphbench.cases import CASES, CaseError, get_case
from sphbench.core.features import Features
from sphbench.run.runner import simulate
from sphbench.evaluation.ladder import judge_order
from sphbench.evaluation.scoring import falls, observed_order, order_band


def test_registry_and_unknown_case():
    assert {"hydrostatic", "dambreak"} <= set(CASES)
    with pytest.raises(CaseError, match="unknown case 'nope'"):
        get_case("nope")


@pytest.mark.parametrize("key,value,match", [
    ("dx", "-1", "'dx' must be a finite number > 0"),
    ("dx", "abc", "'dx': cannot parse 'abc'"),
    ("dx", "nan", "'dx' must be a finite number > 0"),
    ("cfl", "2.5", "'cfl' must be a finite number > 0 and <= 2"),
    ("t_end", "0", "'t_end' must be a finite number > 0"),
    ("kernel", "cubic", "'kernel' must be one of gaussian, wendland"),
    ("linear_eos", "maybe", "'linear_eos': cannot parse"),
    ("colour", "red", "has no parameter 'colour'"),
])
def test_bad_parameters_name_the_parameter(key, value, match):
    with pytest.raises(CaseError, match=match):
        get_case("hydrostatic").resolve({key: value})


def test_cross_parameter_check():
    with pytest.raises(CaseError, match="'dx' must be <="):
        get_case("hydrostatic").resolve({"dx": "0.5"})


def test_ladders_declared():
    for case in CASES.values():
        assert {"ci", "default", "paper"} <= set(case.ladders)
        for rung in case.ladder("ci"):
            case.resolve(rung)


def test_derived_feature_sets():
    hydro = get_case("hydrostatic")
    f = Features.from_scene(hydro.build(hydro.resolve({})))
    assert f == Features(gravity=True, diffusion="rusanov", hydrostatic_correction=True, viscosity=False,
                         walls=True, moving_walls=False, concave_corners=True, convex_corners=False)
    dam = get_case("dambreak")
    f = Features.from_scene(dam.build(dam.resolve({"diffusion": "delta"})))
    assert (f.diffusion, f.hydrostatic_correction, f.viscosity) == ("delta", False, True)


@pytest.mark.validation
def test_hydrostatic_validation_and_order():
    """ci ladder: every barred metric within its derived bar, and each declared order reached within its band
    (pressure 1.5, wall force 1.5, spurious speed 1: the orders of the bars' derivations)."""
    case = get_case("hydrostatic")
    h, errors = [], {}
    for rung in case.ladder("ci"):
        params = case.resolve(rung)
        result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
        assert result.stable, result.diagnosis
        metrics = {m.name: m for m in case.evaluate(result)}
        for m in metrics.values():
            assert m.barred and m.passed, (params["dx"], m)
        h.append(params["dx"])
        for name in ("pressure_error", "wall_force_error", "spurious_speed"):
            errors.setdefault(name, []).append(metrics[name].error)
    for name, errs in errors.items():
        spec = case.spec(name)
        order = observed_order(np.array(h), np.array(errs)).order
        assert falls(errs), (name, errs)
        band = order_band(h, spec.order_scatter)
        assert judge_order(order, spec.expected_order, band) == "pass", (name, order, spec.expected_order, band)


def test_hydrostatic_bars_are_the_derived_bounds():
    """The bars follow from eps = kappa dx (sphbench.cases.hydrostatic's docstring), not from a run."""
    case = get_case("hydrostatic")
    params = case.resolve({"dx": 0.05})
    eps = 1.33 * 0.05
    assert case.spec("pressure_error").bar(params) == pytest.approx(eps * math.sqrt(3 * eps))
    assert case.spec("wall_force_error").bar(params) == pytest.approx(2 * eps * math.sqrt(3 * eps))
    c0 = 10 * math.sqrt(2 * 9.81)
    assert case.spec("spurious_speed").bar(params) == pytest.approx(9.81 * eps / c0 / math.sqrt(9.81))
    assert case.spec("surface_error").bar(params) == 0.5
    # the exact lattice at rest passes them all, a column at rho0 (zero pressure) fails the pressure
    metrics = {m.name: m for m in case.evaluate(case.reference_prediction(params).result)}
    assert all(m.passed for m in metrics.values())
    zero = case.null_predictions(params)[0]
    assert not {m.name: m for m in case.evaluate(zero.result)}["pressure_error"].passed


@pytest.mark.validation
def test_spurious_speed_stays_small_over_many_sound_crossings():
    case = get_case("hydrostatic")
    params = case.resolve({"dx": 0.1, "t_end": 3.0})
    n_crossings = params["t_end"] * case.sound_speed(params) / params["depth"]
    assert n_crossings > 100
    result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
    speed = result.diagnostics["max_speed"].values[:, 0]
    assert speed.max() / math.sqrt(9.81 * params["depth"]) < 0.01
