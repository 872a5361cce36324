"""Throughput of the right-hand side, of an RK4 step and of the bare pair loop, measured in one run.

Run:  pytest benchmarks --benchmark-only --benchmark-save=NAME   (compare: --benchmark-compare)
Each benchmark records particle evaluations per second (``extra_info``) and the ratio of the full
right-hand side to the bare loop (target: at least 0.5), and the bytes per particle the scene allocates.
The feature pairs show that an unused feature costs nothing: the same particles with viscosity, or the
delta-SPH gradient pass, switched on run slower than with them off.
"""

import dataclasses
import time

import numpy as np
import pytest

from sphbench.cases import get_case
from sphbench.core.integrate import rk4_step
from sphbench.core.physics import kernel_gradient_sum
from sphbench.core.solver import Solver

DX = 0.0125  # 6400 fluid particles in the 1 m hydrostatic column


def _solver(**overrides):
    case = get_case("hydrostatic")
    scene = case.build(case.resolve({"dx": DX, **overrides}))
    p = scene.particles
    state = np.stack((p.x, p.y, p.u, p.v, p.rho))
    solver = Solver(scene)
    solver.derivatives(0.0, state)  # compile outside the timing
    return solver, state


def _record(benchmark, n):
    benchmark.extra_info["particles"] = n
    benchmark.extra_info["particle_evaluations_per_s"] = n / benchmark.stats.stats.mean


@pytest.fixture(scope="module")
def bare_rate():
    solver, state = _solver()
    nbh = solver.neighbourhood(0.0, state)
    args = (nbh.particles, nbh.cells, solver.support)
    kernel_gradient_sum(*args)
    best = min(_timed(lambda: kernel_gradient_sum(*args)) for _ in range(20))
    return state.shape[1] / best


def _timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def test_bare_pair_loop(benchmark):
    solver, state = _solver()
    nbh = solver.neighbourhood(0.0, state)
    args = (nbh.particles, nbh.cells, solver.support)
    benchmark(kernel_gradient_sum, *args)
    _record(benchmark, state.shape[1])


@pytest.mark.parametrize("variant", [
    {}, {"viscosity": 0.05}, {"diffusion": "none"}, {"diffusion": "delta"}, {"kernel": "wendland"},
], ids=["rusanov", "rusanov+viscosity", "no-diffusion", "delta", "wendland"])
def test_rhs(benchmark, variant, bare_rate):
    solver, state = _solver(**variant)
    benchmark(solver.derivatives, 0.0, state)
    _record(benchmark, state.shape[1])
    rate = state.shape[1] / benchmark.stats.stats.mean
    benchmark.extra_info["ratio_to_bare_loop"] = rate / bare_rate
    nbh = solver.neighbourhood(0.0, state)
    fields = [f.name for f in dataclasses.fields(nbh)]
    nbytes = sum(getattr(nbh, f).nbytes for f in fields if isinstance(getattr(nbh, f), np.ndarray))
    benchmark.extra_info["neighbourhood_bytes_per_particle"] = nbytes / state.shape[1]


def test_rk4_step(benchmark):
    solver, state = _solver()
    dt = solver.scene.time_step()
    benchmark(rk4_step, solver.derivatives, 0.0, state, dt)
    _record(benchmark, state.shape[1])
