"""Time per RK4 step of every case at each rung of its ladders (the initial state: walls, ghosts, corners and
moving walls as the case builds them).

Run:  pytest benchmarks/test_case_steps.py --benchmark-only --benchmark-save=NAME
      pytest benchmarks/test_case_steps.py --benchmark-only --benchmark-compare     (against the last save)
      SPHBENCH_BENCH_LADDER=default pytest benchmarks/test_case_steps.py --benchmark-only
The ``ci`` ladder by default (seconds in all); ``default`` and ``paper`` hold up to millions of particles.
Each entry records the particle count and the simulated seconds per wall second at that step size.
"""

import os

import numpy as np
import pytest

from sphbench.cases import CASES, get_case
from sphbench.core.integrate import rk4_step
from sphbench.core.solver import Solver

LADDER = os.environ.get("SPHBENCH_BENCH_LADDER", "ci")
RUNGS = [(name, rung) for name in sorted(CASES) for rung in get_case(name).ladders.get(LADDER, [])]


@pytest.mark.parametrize("name,rung", RUNGS,
                         ids=[f"{n}-" + "-".join(f"{k}{v:g}" if isinstance(v, float) else f"{k}{v}"
                                                 for k, v in sorted(r.items())) for n, r in RUNGS])
def test_case_step(benchmark, name, rung):
    case = get_case(name)
    scene = case.build(case.resolve(rung))
    p = scene.particles
    state = np.stack((p.x, p.y, p.u, p.v, p.rho))
    solver = Solver(scene)
    dt = scene.time_step()
    rk4_step(solver.derivatives, 0.0, state, dt)   # compile outside the timing
    benchmark(rk4_step, solver.derivatives, 0.0, state, dt)
    benchmark.extra_info["particles"] = int(p.count)
    benchmark.extra_info["dt_s"] = dt
    benchmark.extra_info["simulated_s_per_wall_s"] = dt / benchmark.stats.stats.mean
