"""Prints, as ratios within one run, what each optional feature costs on the same particles.

    python benchmarks/feature_cost.py [dx]

The timings are the best of repeated evaluations of the right-hand side (noise on a shared machine only
ever adds time); ratios > 1 mean the feature costs time, which a scene that does not use it never pays.
"""

import sys
import time

import numpy as np

from sphbench.cases import get_case
from sphbench.core.physics import kernel_gradient_sum
from sphbench.core.solver import Solver


def best_time(fn, repeats=30):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(dx=0.0125):
    case = get_case("hydrostatic")
    variants = {
        "no diffusion": {"diffusion": "none"},
        "rusanov": {},
        "rusanov + viscosity": {"viscosity": 0.05},
        "delta-SPH": {"diffusion": "delta"},
        "delta-SPH + viscosity": {"diffusion": "delta", "viscosity": 0.05},
        "rusanov, no gravity": {"_gravity": False},
        "no gravity, no diffusion": {"diffusion": "none", "_gravity": False},
    }
    times = {}
    memory = {}
    for label, over in variants.items():
        over = dict(over)
        gravity = over.pop("_gravity", True)
        scene = case.build(case.resolve({"dx": dx, **over}))
        if not gravity:
            scene.gravity = (0.0, 0.0)
        solver = Solver(scene)
        p = scene.particles
        state = np.stack((p.x, p.y, p.u, p.v, p.rho))
        solver.derivatives(0.0, state)
        times[label] = best_time(lambda: solver.derivatives(0.0, state))
        memory[label] = solver.workspace_bytes / p.count
        if label == "rusanov":
            nbh = solver.neighbourhood(0.0, state)
            args = (nbh.particles, nbh.cells, solver.support)
            kernel_gradient_sum(*args)
            times["bare pair loop"] = best_time(lambda: kernel_gradient_sum(*args))
            memory["bare pair loop"] = nbh.nbytes() / p.count
    n = p.count
    base = times["no diffusion"]
    print(f"{n} fluid particles, dx = {dx}")
    print(f"{'variant':<26}{'ms/RHS':>9}{'Mparticle/s':>13}{'vs no diffusion':>17}{'this/bare rate':>16}"
          f"{'bytes/particle':>16}")
    for label, t in times.items():
        print(f"{label:<26}{t * 1e3:9.2f}{n / t / 1e6:13.3f}{t / base:17.2f}{times['bare pair loop'] / t:16.2f}"
              f"{memory[label]:16.0f}")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 0.0125)
