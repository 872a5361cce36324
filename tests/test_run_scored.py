"""``run_scored``'s options: what a caller asks of a case's run beyond the case's own scene."""

import pytest

from sphbench.cases import get_case
from sphbench.core.scene import SceneError
from sphbench.workflow.scored import run_scored


@pytest.mark.parametrize("budget", [False, True])
def test_energy_budget_is_recorded_only_when_asked(tmp_path, budget):
    case = get_case("hydrostatic")   # a case whose scene has no budget of its own
    result, scoring_error = run_scored(case, case.resolve({"dx": 0.1, "t_end": 0.05}), tmp_path / "h.h5",
                                       progress=False, energy_budget=budget)
    assert result.stable and not scoring_error and result.metrics   # scored as without the budget
    assert ("energy_budget" in result.diagnostics) is budget
    if budget:   # the walls', the viscosity's, the diffusion's and the reflections' work, at every output
        assert result.diagnostics["energy_budget"].values.shape == (result.diagnostics["energy"].time.size, 4)


@pytest.mark.parametrize("interface", ["chen", "weighted"])
def test_a_scene_whose_work_the_budget_misses_refuses_it(tmp_path, interface):
    case = get_case("hydrostatic2")   # these interface terms do work the budget does not count (cohesion: test_phases)
    with pytest.raises(SceneError, match="energy_budget"):
        run_scored(case, case.resolve({"dx": 0.1, "t_end": 0.05, "interface": interface}), tmp_path / "h.h5",
                   progress=False, energy_budget=True)
    assert not (tmp_path / "h.h5").exists()
