"""Case framework and the validation runs at ci resolution (hydrostatic ladder with its observed order)."""

import math

import numpy as np
import pytest

from sphbench.cases import CASES, CaseError, get_case
from sphbench.features import Features
from sphbench.runner import simulate
from sphbench.scoring import ConvergenceStudy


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
    """ci ladder: every metric within tolerance, and the pressure error converges at first order or better."""
    case = get_case("hydrostatic")
    h, p_err, f_err = [], [], []
    for rung in case.ladder("ci"):
        params = case.resolve(rung)
        result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
        assert result.stable, result.diagnosis
        metrics = {m.name: m for m in case.score(result)}
        for m in metrics.values():
            assert m.passed, (params["dx"], m)
        h.append(params["dx"])
        p_err.append(metrics["pressure_error"].error)
        f_err.append(metrics["wall_force_error"].error)
    # measured: 1.42 (pressure) and 1.67 (wall force); SPH with eps / dx fixed and truncated supports at
    # the free surface and walls is first-order consistent, so 1 is the order to expect
    for errors in (p_err, f_err):
        study = ConvergenceStudy("hydrostatic", np.array(h), np.array(errors), expected_order=1.0)
        assert study.passes(tolerance=0.2), study.fit


@pytest.mark.validation
def test_spurious_speed_stays_small_over_many_sound_crossings():
    case = get_case("hydrostatic")
    params = case.resolve({"dx": 0.1, "t_end": 3.0})
    n_crossings = params["t_end"] * case.sound_speed(params) / params["depth"]
    assert n_crossings > 100
    result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
    speed = result.diagnostics["max_speed"].values[:, 0]
    assert speed.max() / math.sqrt(9.81 * params["depth"]) < 0.01
