"""Side-by-side throughput, printed as ratios measured in one run: the full right-hand side against a bare pair
loop on the same particles, at 1 and 2 threads (or more), at about 2k, 20k and 200k fluid particles.

    python benchmarks/throughput_ratios.py [--sizes 2000 20000 200000] [--threads 1 2] [--repeats 5]

The scene is the dam break (Zhou's column, Wendland kernel, Rusanov diffusion, artificial viscosity 0.02, its
ghosts on the tank's walls), at the dx that gives each particle count; the Wendland support (2 eps, eps =
1.33 dx) holds about 22 neighbours, as PySPH's dam_break_2d (WendlandQuintic, hdx 1.3). Rates are fluid-
particle force evaluations per second (one RK4 step is four). The bare loop is written here, independent of
the solver: continuity and the symmetric pressure gradient only, on the solver's own sorted particles and cell
list (so it pays neither ghosts nor the cell sort: the yardstick of what the pair arithmetic alone costs).

Each rate is the best of --repeats timings of as many evaluations as fill about 0.3 s; numba's thread count is
changed within the process (numba.set_num_threads), so every ratio compares runs of the same minute. Printed:
rates, full / bare, thread scaling (rate at N threads / rate at 1), the full RHS's workspace in bytes per
fluid particle. Where PySPH is importable, its dam_break_2d is timed in the same run (not a dependency; to
install it in a separate venv: pip install numpy cython mako pytools compyle cyarray wheel setuptools, then
pip install --no-build-isolation pysph) — run `pysph run dam_break_2d --openmp` with the same particle count
and compare its reported time per step yourself: this script only says whether it found PySPH.
"""

from __future__ import annotations

import argparse
import math
import time

import numba as nb
import numpy as np

from sphbench.cases import get_case
from sphbench.core.integrate import rk4_step
from sphbench.core.kernels import kernel_f
from sphbench.core.neighbours import neighbour_rows
from sphbench.core.solver import Solver

COLUMN_AREA = 0.6 * 1.2   # Zhou's column, m^2


@nb.njit(parallel=True, cache=True)
def bare_pair_loop(n_fluid, rank, xs, ys, us, vs, rhos, ps, vols, start, xmin, ymin, size, ncx, ncy, eps, kind,
                   radius):
    """d rho/dt = rho_i sum (u_i - u_j).grad W V_j and du/dt = -sum (p_i + p_j)/rho_i grad W V_j."""
    drho = np.empty(n_fluid)
    du = np.empty(n_fluid)
    dv = np.empty(n_fluid)
    r2max = radius * radius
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
                fv = kernel_f(math.sqrt(r2), eps, kind) * vols[s]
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


def best_rate(fn, n_fluid, repeats, budget=0.3):
    fn()
    t0 = time.perf_counter()
    fn()
    once = max(time.perf_counter() - t0, 1e-6)
    calls = max(1, int(budget / once))
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - t0) / calls)
    return n_fluid / best


def measure(particles, threads, repeats):
    scene = scene_for(particles)
    solver = Solver(scene)
    p = scene.particles
    state = np.stack((p.x, p.y, p.u, p.v, p.rho)).astype(np.float64)
    nbh = solver.neighbourhood(0.0, state)
    cells = (nbh.start, *nbh.grid)
    bare_args = (nbh.n_fluid, nbh.rank, nbh.x, nbh.y, nbh.u, nbh.v, nbh.rho, nbh.p, nbh.vol, *cells, solver.eps,
                 solver.kind, solver.radius)
    dt = scene.time_step()
    rows = {}
    for k in threads:
        nb.set_num_threads(k)
        bare = best_rate(lambda: bare_pair_loop(*bare_args), p.count, repeats)
        full = best_rate(lambda: solver.derivatives(0.0, state), p.count, repeats)
        step = best_rate(lambda: rk4_step(solver.derivatives, 0.0, state, dt), p.count, repeats) * 4
        rows[k] = (bare, full, step)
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[2000, 20000, 200000])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=5)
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
    try:
        import pysph  # noqa: F401
        print("PySPH is importable here: time `pysph run dam_break_2d --openmp` beside these rows")
    except ImportError:
        print("PySPH is not installed here (see this script's docstring to install it in a separate venv)")


if __name__ == "__main__":
    main()
