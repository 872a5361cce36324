"""The jet case's geometry and energy bookkeeping (the comparison with Wu needs references.wu_jet)."""

import pytest

from sphbench.cases import get_case
from sphbench.features import Features
from sphbench.runner import simulate


def test_particle_volume_matches_the_thesis_layout():
    """Fig. 3.5's lattice misses half a cell along the 45-degree diagonal: -0.2 % at Lx = 10 m, dx = 0.02 m."""
    case = get_case("jet")
    params = case.resolve({"Lx": 10.0, "Ly": 10.0, "dx": 0.02})
    count = int(case.build(params).particles.count)
    assert case.volume_error(params, count) == pytest.approx(-0.002, abs=1e-4)


def test_jet_scene_features():
    case = get_case("jet")
    f = Features.from_scene(case.build(case.resolve({})))
    assert not f.gravity and f.moving_walls and f.energy_budget and f.concave_corners
    assert not f.hydrostatic_correction and not f.viscosity


@pytest.mark.validation
def test_jet_energy_budget_closes_without_viscosity():
    """E(t) - E(0) equals the work of the walls (the piston pushes), the diffusion and the reflections to
    the integration error: the scheme creates no energy of its own."""
    case = get_case("jet")
    params = case.resolve({"dx": 0.1})
    result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
    assert result.stable, result.diagnosis
    metrics = {m.name: m for m in case.score(result)}
    assert metrics["energy_budget_residual"].passed, metrics["energy_budget_residual"]
    assert metrics["energy_dissipation"].value > 0  # Rusanov's flux only ever dissipates
