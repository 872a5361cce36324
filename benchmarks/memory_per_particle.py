"""Measures what sphbench.workflow.estimate assumes: bytes per particle in the time loop and one core's throughput.

    NUMBA_NUM_THREADS=1 python benchmarks/memory_per_particle.py [case] [dx ...]

Each spacing runs in a fresh process (20 steps of the case, no snapshots), after one warm-up process that fills
numba's cache (a compiling process peaks higher, at LLVM's memory), and reports its peak resident memory
(ru_maxrss), its particle count, Solver.workspace_bytes (the right-hand side's temporaries) and its particle
steps per second. The bytes per particle are the least-squares slope of the peak memory against the count,
the base the intercept (the interpreter, numpy, numba and the compiled kernels).
"""

import json
import subprocess
import sys

import numpy as np

DEFAULT_SPACINGS = (0.01, 0.005, 0.0035, 0.0025)   # dambreak: 7 200 to 115 000 particles
CHILD = """
import json, resource, sys, time
from sphbench.cases import get_case
from sphbench.run.runner import simulate
case = get_case(sys.argv[1])
params = case.resolve({"dx": float(sys.argv[2]), "t_end": 1.0})
scene = case.build(params)
scene.t_end = 20 * scene.time_step()
result = simulate(scene, progress=False)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024   # before the workspace's own solver below
from sphbench.core.solver import Solver
import numpy as np
solver = Solver(scene)
p = scene.particles
solver.derivatives(0.0, np.stack((p.x, p.y, p.u, p.v, p.rho)))
print(json.dumps({"particles": result.particles, "peak": peak, "workspace": solver.workspace_bytes,
                  "rate": result.steps * result.particles / result.loop_time_s}))
"""


def _child(case, dx) -> dict:
    out = subprocess.run([sys.executable, "-c", CHILD, case, str(dx)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(case="dambreak", spacings=DEFAULT_SPACINGS):
    _child(case, max(spacings))   # compiles (or loads) the kernels: the measured processes only load them
    rows = []
    for dx in spacings:
        row = _child(case, dx)
        rows.append(row)
        print(f"dx {dx:<8g} {row['particles']:>8} particles  peak {row['peak'] / 2**20:8.1f} MiB  workspace "
              f"{row['workspace'] / row['particles']:6.1f} B/particle  {row['rate']:.3g} particle-steps/s")
    n = np.array([r["particles"] for r in rows], float)
    peak = np.array([r["peak"] for r in rows], float)
    slope, base = np.polyfit(n, peak, 1)
    print(f"slope {slope:.0f} B/particle, base {base / 2**20:.0f} MiB")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "dambreak", tuple(float(a) for a in sys.argv[2:]) or DEFAULT_SPACINGS)
