"""The soliton flume at ci resolution: crest, arrival, shape and run-up against theory, and their order."""

import numpy as np
import pytest

from sphbench.cases import get_case
from sphbench.features import Features
from sphbench.ladder import ladder_orders
from sphbench.runner import simulate
from sphbench.scoring import richardson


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


@pytest.fixture(scope="module")
def ci_ladder():
    """The ci ladder (6, 8 and 12 particles per depth on the 2.5 m flume): about five minutes."""
    case = get_case("soliton")
    runs = []
    for rung in case.ladder("ci"):
        params = case.resolve(rung)
        result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
        assert result.stable, result.diagnosis
        runs.append((params, {m.name: m for m in case.score(result)}))
    return runs


@pytest.mark.validation
def test_soliton_ci_validation(ci_ladder):
    params, metrics = ci_ladder[1]   # dx = 0.0125 m, the case's default
    for name in ("amplitude_error", "arrival_error", "elevation_l2", "amplitude_loss", "runup", "broke"):
        assert metrics[name].passed, metrics[name]
    # the run-up must exceed the linear 2a, as the thesis and every nonlinear theory say
    assert metrics["runup"].value > 2 * params["amplitude_ratio"] * params["depth"]


@pytest.mark.validation
def test_soliton_converges_on_the_ci_ladder(ci_ladder):
    """Crest, run-up and wall pressure converge monotonically as dx halves. The crest's error against the
    target wave falls at order 1.2 (measured; expected 1, levelling off at the piston's generation error of
    about 1.4 %); run-up and wall pressure have no exact limit here (the wave is not exactly the target),
    so their order is the three-grid (Richardson) order of the values (measured 3.3 and 0.95; the ladder's
    dx steps are equal, 1/240 m, so first order shows as equal increments). The bars are half the expected
    order: a factor 2 in dx fits an order to about +-0.3."""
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
