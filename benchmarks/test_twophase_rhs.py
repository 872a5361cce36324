"""The two-phase right-hand side against the single-phase one at equal particle count.

Run:  pytest benchmarks/test_twophase_rhs.py --benchmark-only
Both scenes are a 1 m x 2 m tank on the same 80 x 160 lattice (12 800 particles), Rusanov with viscosity 0.02:
``hydrostatic`` filled with water to 2 m, ``hydrostatic2`` with water under air. The two-phase evaluation
reads per-phase EOS rows and the phase of every neighbour, and skips the diffusion across phases; its
``ratio_to_single_phase`` (extra_info) is what a second phase costs per evaluation. The time step costs a
further factor c_air / c_water = 12.5 on top (the air's sound speed sets dt).
"""

import numpy as np
import pytest

from sphbench.cases import get_case
from sphbench.core.solver import Solver

DX = 0.0125


def _solver(case_name, overrides):
    case = get_case(case_name)
    scene = case.build(case.resolve({"dx": DX, "viscosity": 0.02, **overrides}))
    p = scene.particles
    state = np.stack((p.x, p.y, p.u, p.v, p.rho))
    solver = Solver(scene)
    solver.derivatives(0.0, state)  # compile outside the timing
    return solver, state


SCENES = {
    "single_phase": ("hydrostatic", {"depth": 2.0}),
    "two_phase": ("hydrostatic2", {}),
    "two_phase_chen": ("hydrostatic2", {"interface": "chen"}),
}


@pytest.fixture(scope="module")
def single_phase_time():
    import time
    solver, state = _solver(*SCENES["single_phase"])
    best = float("inf")
    for _ in range(10):
        t0 = time.perf_counter()
        solver.derivatives(0.0, state)
        best = min(best, time.perf_counter() - t0)
    return best


@pytest.mark.benchmark(group="two-phase rhs")
@pytest.mark.parametrize("name", list(SCENES))
def test_rhs(benchmark, name, single_phase_time):
    solver, state = _solver(*SCENES[name])
    benchmark(solver.derivatives, 0.0, state)
    benchmark.extra_info["particles"] = state.shape[1]
    benchmark.extra_info["ratio_to_single_phase"] = benchmark.stats.stats.min / single_phase_time
    benchmark.extra_info["dt"] = solver.scene.time_step()
