"""Fluid-particle force evaluations per second on the GPU and the CPU, against particle count, in one run.

    pip install -e ".[cuda]"
    python benchmarks/gpu_throughput.py                      # 1e4 ... 4e6 particles on the GPU, CPU up to 2e5
    python benchmarks/gpu_throughput.py --sizes 10000 100000 --cpu-max 20000

The scene is the dam break with the Wendland kernel and Rusanov diffusion (ghosts, corners, gravity), its
column widened to the particle count. Each size times RK4 steps after one warm-up step (compilation), best of
``--repeats``; a GPU step synchronises once (its report), as in a run. Then the beach at the thesis's
dx = 2.5 mm is projected from the measured rate at its particle count: particles x 4 evaluations x steps.
Prints the card's name with every figure; without a CUDA device it exits with status 2.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numba
import numpy as np

from sphbench.cases import get_case
from sphbench.core.integrate import rk4_step
from sphbench.core.solver import Solver
from sphbench.gpu.backend import DeviceUnavailable, device_name


def dam_break(n_particles):
    """The dam break at the dx that gives about ``n_particles`` fluid particles."""
    case = get_case("dambreak")
    base = case.resolve({**case.ladder("ci")[0], "kernel": "wendland"})
    n0 = case.build(base).particles.count
    dx = base["dx"] * math.sqrt(n0 / n_particles)
    return case.build(case.resolve({**base, "dx": dx}))


def _state(scene):
    p = scene.particles
    return np.stack((p.x, p.y, p.u, p.v, p.rho)).astype(np.float64)


def time_gpu(scene, steps, repeats):
    from sphbench.gpu.solver import CudaSolver
    gpu = CudaSolver(scene)
    gpu.load(_state(scene))
    dt = scene.time_step()
    gpu.step(0.0, dt, True, True)   # compiles
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for k in range(steps):
            gpu.step(k * dt, dt, True, True)
        best = min(best, time.perf_counter() - t0)
    return scene.particles.count * 4 * steps / best, gpu.device_bytes() / scene.particles.count


def time_cpu(scene, steps, repeats):
    solver = Solver(scene)
    state = _state(scene)
    dt = scene.time_step()
    rk4_step(solver.derivatives, 0.0, state, dt)
    best = math.inf
    for _ in range(repeats):
        s = state
        t0 = time.perf_counter()
        for k in range(steps):
            s = rk4_step(solver.derivatives, k * dt, s, dt)
        best = min(best, time.perf_counter() - t0)
    return scene.particles.count * 4 * steps / best


def beach_projection(rate_at):
    """Hours for the beach at dx = 2.5 mm from the rate measured nearest its particle count."""
    case = get_case("beach")
    params = case.resolve({"dx": 0.0025})
    scene = case.build(params)
    steps = math.ceil(scene.t_end / scene.time_step())
    n = scene.particles.count
    return n, steps, n * 4 * steps / rate_at(n) / 3600.0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000, 1_000_000, 4_000_000])
    ap.add_argument("--cpu-max", type=int, default=200_000, help="largest size also timed on the CPU")
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    try:
        card = device_name()
    except DeviceUnavailable as err:
        print(f"gpu_throughput: {err}", file=sys.stderr)
        return 2
    print(f"card: {card}; CPU: {numba.get_num_threads()} numba threads")
    print(f"{'particles':>10} {'GPU M/s':>9} {'CPU M/s':>9} {'GPU/CPU':>8} {'GPU B/particle':>15}")
    rates = {}
    for size in args.sizes:
        scene = dam_break(size)
        gpu, per_particle = time_gpu(scene, args.steps, args.repeats)
        rates[scene.particles.count] = gpu
        cpu = time_cpu(scene, max(1, args.steps // 5), 1) if size <= args.cpu_max else math.nan
        print(f"{scene.particles.count:>10} {gpu / 1e6:>9.2f} {cpu / 1e6:>9.3f} {gpu / cpu:>8.1f} "
              f"{per_particle:>15.0f}", flush=True)

    def rate_at(n):
        nearest = min(rates, key=lambda k: abs(math.log(k / n)))
        return rates[nearest]
    n, steps, hours = beach_projection(rate_at)
    print(f"beach at dx 2.5 mm: {n} particles, {steps} steps, projected {hours:.2f} h on {card} "
          f"(rate measured at {min(rates, key=lambda k: abs(math.log(k / n)))} particles)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
