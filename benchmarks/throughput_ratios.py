"""Side-by-side throughput, printed as ratios measured in one run: the full right-hand side against a bare pair
loop on the same particles, at 1 and 2 threads (or more), at about 2k, 20k and 200k fluid particles.

    python benchmarks/throughput_ratios.py [--sizes 2000 20000 200000] [--threads 1 2] [--repeats 5]

The scene is the dam break (Zhou's column, Wendland kernel, Rusanov diffusion, artificial viscosity 0.02, its
ghosts on the tank's walls), at the dx that gives each particle count; the Wendland support (2 eps, eps =
1.33 dx) holds about 22 neighbours, as PySPH's dam_break_2d (WendlandQuintic, hdx 1.3). Rates are fluid-
particle force evaluations per second (one RK4 step is four). The bare loop is written here, independent of
the solver: continuity and the symmetric pressure gradient only, on the solver's own sorted particles and cell
list (so it pays neither ghosts nor the cell sort: the yardstick of what the pair arithmetic alone costs). It
visits every pair twice, once from each particle, as a gather does; the solver's pair loop visits each pair
once and adds it to both particles (``physics.pair_rhs``), so full / bare includes that algorithmic gain.

Each rate is the best of --repeats rounds; a round times every loop at every thread count once (as many calls
as fill about 0.2 s), numba's thread count changed within the process (numba.set_num_threads), so every ratio
compares runs of the same minute. Printed:
rates, full / bare, thread scaling (rate at N threads / rate at 1), the full RHS's workspace in bytes per
fluid particle. Where PySPH is found (``--pysph`` names its ``pysph`` command, else the one on PATH), its
dam_break_2d (2278 fluid particles) is timed in rounds interleaved with sphbench's RK4 step at the same fluid
count, both at every thread count. PySPH is not a dependency; to install it in a separate venv:
python -m venv pysph-venv; pysph-venv/bin/pip install numpy cython mako pytools compyle cyarray wheel
setuptools; pysph-venv/bin/pip install --no-build-isolation pysph; then --pysph pysph-venv/bin/pysph.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import re
import shutil
import subprocess
import tempfile
import time

import numba as nb
import numpy as np

from sphbench.cases import get_case
from sphbench.core.integrate import rk4_step
from sphbench.core.kernels import PAIR_FASTMATH, gradient_constants, gradient_factor
from sphbench.core.neighbours import neighbour_rows
from sphbench.core.solver import Solver

COLUMN_AREA = 0.6 * 1.2   # Zhou's column, m^2


@nb.njit(parallel=True, cache=True, fastmath=PAIR_FASTMATH)   # compiled as the solver's pair loops
def bare_pair_loop(n_fluid, rank, xs, ys, us, vs, rhos, ps, vols, start, xmin, ymin, size, ncx, ncy, eps, kind,
                   radius):
    """d rho/dt = rho_i sum (u_i - u_j).grad W V_j and du/dt = -sum (p_i + p_j)/rho_i grad W V_j."""
    drho = np.empty(n_fluid)
    du = np.empty(n_fluid)
    dv = np.empty(n_fluid)
    r2max = radius * radius
    kernel_constants = gradient_constants(eps, kind)   # the solver's own kernel arithmetic
    for i in nb.prange(n_fluid):
        si = rank[i]
        xi, yi, ui, vi, ri, pi_ = xs[si], ys[si], us[si], vs[si], rhos[si], ps[si]
        a = 0.0
        fx = 0.0
        fy = 0.0
        row_lo, row_hi, col_lo, col_hi = neighbour_rows(xi, yi, xmin, ymin, size, ncx, ncy)
        for row in range(row_lo, row_hi):   # the solver's traversal (neighbours.neighbour_rows)
            for s in range(start[row * ncx + col_lo], start[row * ncx + col_hi]):
                dx = xi - xs[s]
                dy = yi - ys[s]
                r2 = dx * dx + dy * dy
                if r2 >= r2max or r2 == 0.0:
                    continue
                fv = gradient_factor(r2, math.sqrt(r2), kernel_constants, kind) * vols[s]
                a += ((ui - us[s]) * dx + (vi - vs[s]) * dy) * fv
                g = (pi_ + ps[s]) * fv
                fx -= g * dx
                fy -= g * dy
        drho[i] = ri * a
        du[i] = fx / ri
        dv[i] = fy / ri
    return drho, du, dv


def scene_for(particles):
    case = get_case("dambreak")
    dx = math.sqrt(COLUMN_AREA / particles)
    params = case.resolve({"dx": dx, "kernel": "wendland"})
    return case.build(params)


def calls_for(fn, budget=0.2):
    """How many calls of ``fn`` fill about ``budget`` seconds (after one warm-up call)."""
    fn()
    t0 = time.perf_counter()
    fn()
    return max(1, int(budget / max(time.perf_counter() - t0, 1e-6)))


def measure(particles, threads, repeats):
    """Best rates over ``repeats`` rounds; each round times every (thread count, loop) pair once, so that a
    slow minute of this shared machine slows all of them alike instead of one."""
    scene = scene_for(particles)
    solver = Solver(scene)
    p = scene.particles
    state = np.stack((p.x, p.y, p.u, p.v, p.rho)).astype(np.float64)
    nbh = solver.neighbourhood(0.0, state)
    cells = (nbh.start, *nbh.grid)
    bare_args = (nbh.n_fluid, nbh.rank, nbh.x, nbh.y, nbh.u, nbh.v, nbh.rho, nbh.p, nbh.vol, *cells, solver.eps,
                 solver.kind, solver.radius)
    dt = scene.time_step()
    loops = {"bare": (lambda: bare_pair_loop(*bare_args), 1),
             "full": (lambda: solver.derivatives(0.0, state), 1),
             "step": (lambda: rk4_step(solver.derivatives, 0.0, state, dt), 4)}   # evaluations per call
    calls = {}
    for k in threads:
        nb.set_num_threads(k)
        for name, (fn, _) in loops.items():
            calls[k, name] = calls_for(fn)
    best = {key: math.inf for key in calls}
    for _ in range(repeats):
        for k in threads:
            nb.set_num_threads(k)
            for name, (fn, _) in loops.items():
                t0 = time.perf_counter()
                for _ in range(calls[k, name]):
                    fn()
                best[k, name] = min(best[k, name], (time.perf_counter() - t0) / calls[k, name])
    rows = {k: tuple(p.count * loops[name][1] / best[k, name] for name in loops) for k in threads}
    neighbours = _mean_neighbours(nbh, solver.radius)
    return p.count, nbh.n_ghosts, neighbours, rows, solver.workspace_bytes / p.count


def _mean_neighbours(nbh, radius):
    """Mean neighbours within the support of a fluid particle (ghosts included), over a sample of 500."""
    picks = np.linspace(0, nbh.n_fluid - 1, min(500, nbh.n_fluid)).astype(int)
    xs, ys = nbh.x, nbh.y
    counts = []
    for i in picks:
        s = nbh.rank[i]
        d2 = (xs - xs[s]) ** 2 + (ys - ys[s]) ** 2
        counts.append(int((d2 < radius * radius).sum()) - 1)
    return float(np.mean(counts))


PYSPH_FLUID = 2278   # fluid particles of PySPH's dam_break_2d at its default dx = 0.03 m


def pysph_rate(pysph, threads, final_time):
    """PySPH's dam_break_2d (its own scene and scheme; output off) on ``threads`` OpenMP threads: fluid-particle
    force evaluations per second over its run (neighbour search, integration and evaluation), read from its
    log ("Run took") and its profile (the acceleration evaluations counted)."""
    with tempfile.TemporaryDirectory() as out:
        env = {**os.environ, "OMP_NUM_THREADS": str(threads)}
        done = subprocess.run([pysph, "run", "dam_break_2d", "--openmp", "--tf", str(final_time),
                               "--disable-output", "-d", out], capture_output=True, text=True, env=env, check=True)
        said = done.stdout + done.stderr
        seconds = float(re.search(r"Run took: ([0-9.eE+-]+) secs", said).group(1))
        fluid = int(re.search(r"fluid: (\d+)", said).group(1))
        with open(os.path.join(out, "profile_info.csv")) as f:
            rows = list(csv.DictReader(f))
        calls = sum(int(row["calls"]) for row in rows if row["function"].startswith("acceleration_eval"))
    return fluid * calls / seconds


def compare_with_pysph(pysph, threads, rounds, final_time=0.05):
    """Interleaved rounds: sphbench's RK4 step on the dam break at PySPH's fluid count, then PySPH's own run,
    at every thread count; prints every round's rates and sphbench / PySPH."""
    print(f"\nagainst PySPH ({pysph}): dam break, {PYSPH_FLUID} fluid particles; sphbench = one RK4 step / 4 "
          "(Wendland, Rusanov, viscosity), PySPH = dam_break_2d's run (WCSPH, WendlandQuintic, hdx 1.3, one "
          "evaluation per step)")
    pysph_rate(pysph, threads[-1], 0.001)   # compiles PySPH's generated code once (minutes, the first time)
    print(f"{'round':>5} {'thr':>3} {'sphbench':>9} {'PySPH':>7} {'ratio':>6}")
    for r in range(rounds):
        _, _, _, rows, _ = measure(PYSPH_FLUID, threads, 1)
        for k in threads:
            theirs = pysph_rate(pysph, k, final_time)
            ours = rows[k][2]
            print(f"{r + 1:>5} {k:>3} {ours / 1e6:>9.2f} {theirs / 1e6:>7.2f} {ours / theirs:>6.2f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[2000, 20000, 200000])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--pysph", metavar="EXECUTABLE", help="the pysph command of a separate venv: also time "
                    "its dam_break_2d, interleaved with sphbench at the same fluid count")
    ap.add_argument("--pysph-rounds", type=int, default=4)
    args = ap.parse_args(argv)
    threads = [k for k in args.threads if k <= nb.config.NUMBA_NUM_THREADS]
    print(f"numba {nb.__version__}, up to {nb.config.NUMBA_NUM_THREADS} threads")
    print("rates: fluid-particle force evaluations per second (M/s); step = 4 evaluations of an RK4 step")
    header = f"{'fluid':>7} {'ghosts':>6} {'nbrs':>5} {'thr':>3} {'bare':>6} {'full':>6} {'step':>6} " \
             f"{'full/bare':>9} {'scale full':>10} {'scale bare':>10} {'B/particle':>10}"
    print(header)
    for size in args.sizes:
        n, ghosts, nbrs, rows, per_particle = measure(size, threads, args.repeats)
        base = rows[threads[0]]
        for k, (bare, full, step) in rows.items():
            print(f"{n:>7} {ghosts:>6} {nbrs:>5.1f} {k:>3} {bare / 1e6:>6.2f} {full / 1e6:>6.2f} {step / 1e6:>6.2f} "
                  f"{full / bare:>9.2f} {full / base[1]:>10.2f} {bare / base[0]:>10.2f} {per_particle:>10.0f}")
    print(f"threading layer: {nb.threading_layer()}")
    pysph = args.pysph or shutil.which("pysph")
    if pysph:
        compare_with_pysph(pysph, threads, args.pysph_rounds)
    else:
        print("PySPH not found (see this script's docstring to install it in a separate venv, then --pysph)")


if __name__ == "__main__":
    main()
