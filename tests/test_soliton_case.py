"""The soliton flume at ci resolution: crest, arrival, shape and run-up against theory, and their order."""

import pytest

from sphbench.cases import get_case
from sphbench.features import Features
from sphbench.runner import simulate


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


@pytest.mark.validation
def test_soliton_ci_validation():
    case = get_case("soliton")
    params = case.resolve({"dx": 0.0125})
    result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
    assert result.stable, result.diagnosis
    metrics = {m.name: m for m in case.score(result)}
    for name in ("amplitude_error", "arrival_error", "elevation_l2", "amplitude_loss", "runup", "broke"):
        assert metrics[name].passed, metrics[name]
    # the run-up must exceed the linear 2a, as the thesis and every nonlinear theory say
    assert metrics["runup"].value > 2 * params["amplitude_ratio"] * params["depth"]
