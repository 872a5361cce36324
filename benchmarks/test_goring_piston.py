"""Cost of one scalar Goring-piston evaluation (position, speed, acceleration), called three times per
right-hand side by the wave-maker wall.

Run:  pytest benchmarks/test_goring_piston.py --benchmark-only
``extra_info["ratio_to_rhs"]`` sets one evaluation against one right-hand side of the soliton's ci flume; it
stays far below 1 (about 1e-5 s against milliseconds, measured) so the piston never shows in a step's time.
"""

import time

import numpy as np

from references.soliton import GoringPiston, SolitaryWave
from sphbench.cases import get_case
from sphbench.core.solver import Solver


def _evaluate_all(piston, ts):
    for tt in ts:
        piston.position(tt)
        piston.speed(tt)
        piston.accel(tt)


def test_goring_scalar_calls(benchmark):
    piston = GoringPiston(SolitaryWave(0.03, 0.1))
    ts = np.linspace(0.0, piston.duration, 2000).tolist()
    benchmark(_evaluate_all, piston, ts)
    per_call = benchmark.stats.stats.min / len(ts)
    case = get_case("soliton")
    scene = case.build(case.resolve({"dx": 0.0125}))
    p = scene.particles
    state = np.stack((p.x, p.y, p.u, p.v, p.rho))
    solver = Solver(scene)
    solver.derivatives(0.0, state)
    best = min(_timed(solver.derivatives, state) for _ in range(10))
    benchmark.extra_info["seconds_per_evaluation"] = per_call
    benchmark.extra_info["ratio_to_rhs"] = per_call / best


def _timed(derivatives, state):
    t0 = time.perf_counter()
    derivatives(0.0, state)
    return time.perf_counter() - t0
