"""One evaluation of the right-hand side, this checkout against an earlier revision, in one process: ratios.

    python benchmarks/compare_revisions.py 5837d36 [--sizes 2000 20000] [--threads 1 2] [--rounds 41]

The revision's ``sphbench`` is exported (``git archive``) into a folder of its own under the temporary
directory, renamed ``sphbench_<sha>`` so that both import side by side, and compiled once there (numba's cache
stays with it, so a second comparison starts at once). The scene is throughput_ratios.py's dam break (Zhou's
column, Wendland, Rusanov, viscosity 0.02) at the dx that gives each particle count; each version builds it
with its own case and runs ``Solver(scene).derivatives(0, state)``: ghosts, cell sort, EOS and the pair loop,
whatever each version's kernels take as arguments. The two results must be bitwise equal (else the revisions
do not compute the same thing, and the comparison stops).

Each round times this checkout, the revision, the revision, this checkout (ABBA, as many calls each as fill
about 30 ms), so a drift of the shared machine's speed within a round cancels; printed per size and thread
count: the median of the rounds' ratios (this checkout / the revision, below 1 faster) with its quartiles, and
each version's best time of a call. Measured in a fresh process after a warm-up one, so that both versions'
kernels come from numba's cache, as in a user's runs (compiled in the process that times them, one version
measured a few per cent slower than from the cache: docs/performance.md, 2026-12-24 21:00).

Two pitfalls this script avoids. numba's dispatcher keys a named tuple's type by its class's name and fields,
not by the class (``numba._dispatcher.compute_fingerprint``): two copies of one record class collide, and the
copy typed second takes numba's slow path in Python at every call (measured: 0.3 ms more a call, the same pair
loop at 0.64 of its own speed at 2 000 particles), so the exported copy's record classes are renamed. And the
two versions are timed in one process, because on these shared machines the same measurement moves by up to a
factor of two from one process to the next.
"""

from __future__ import annotations

import argparse
import importlib
import math
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba as nb
import numpy as np
from throughput_ratios import COLUMN_AREA   # the same dam break, the same particle counts

REPOSITORY = Path(__file__).resolve().parents[1]


def export_revision(revision: str) -> tuple[str, Path]:
    """The revision's package as ``sphbench_<sha>`` under the temporary directory: (its name, the folder above it)."""
    sha = subprocess.run(["git", "-C", str(REPOSITORY), "rev-parse", "--short=10", revision], check=True,
                         capture_output=True, text=True).stdout.strip()
    name = f"sphbench_{sha}"
    root = Path(tempfile.gettempdir()) / "sphbench-revisions" / sha
    if not (root / name).is_dir():
        root.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=root) as scratch:   # renamed into place once whole
            archive = subprocess.run(["git", "-C", str(REPOSITORY), "archive", sha, "sphbench"], check=True,
                                     capture_output=True).stdout
            subprocess.run(["tar", "-x", "-C", scratch], input=archive, check=True)
            for path in Path(scratch, "sphbench").rglob("*.py"):
                text = re.sub(r"\bsphbench\b", name, path.read_text())
                # a record class of the copy must not share its name with this checkout's (the module docstring)
                text = re.sub(r'\b(namedtuple|record)\("(\w+)"', rf'\1("\2_{sha}"', text)
                path.write_text(text)
            Path(scratch, "sphbench").rename(root / name)
    return name, root


def evaluation(package: str, particles: int):
    """A call of ``package``'s one evaluation on the dam break with about ``particles`` fluid particles."""
    cases = importlib.import_module(f"{package}.cases")
    solver_module = importlib.import_module(f"{package}.core.solver")
    case = cases.get_case("dambreak")
    scene = case.build(case.resolve({"dx": math.sqrt(COLUMN_AREA / particles), "kernel": "wendland"}))
    p = scene.particles
    state = np.stack((p.x, p.y, p.u, p.v, p.rho)).astype(np.float64)
    solver = solver_module.Solver(scene)
    return (lambda: solver.derivatives(0.0, state)[0]), p.x.size


def seconds_per_call(call, calls: int) -> float:
    t0 = time.perf_counter()
    for _ in range(calls):
        call()
    return (time.perf_counter() - t0) / calls


def compare(before: str, sizes, threads, rounds) -> None:
    print(f"this checkout / {before.removeprefix('sphbench_')}: one evaluation (Solver.derivatives), "
          f"{rounds} rounds of ABBA, numba {nb.__version__}")
    print("  fluid thr  after (us)  before (us)  ratio, median [quartiles]")
    for n in sizes:
        after, count = evaluation("sphbench", n)
        earlier, _ = evaluation(before, n)
        if not np.array_equal(after(), earlier()):
            sys.exit(f"the two revisions' rates differ at {count} particles: they do not compute the same thing")
        calls = max(2, int(0.03 / seconds_per_call(earlier, 3)))
        for t in threads:
            nb.set_num_threads(t)
            ratios, best_after, best_before = [], math.inf, math.inf
            for _ in range(rounds):
                a1, b1, b2, a2 = (seconds_per_call(f, calls) for f in (after, earlier, earlier, after))
                ratios.append((a1 + a2) / (b1 + b2))
                best_after, best_before = min(best_after, a1, a2), min(best_before, b1, b2)
            q1, median, q3 = np.percentile(ratios, [25, 50, 75])
            print(f"  {count:5d} {t:3d}  {best_after * 1e6:10.0f}  {best_before * 1e6:11.0f}  "
                  f"{median:.3f} [{q1:.3f}, {q3:.3f}]", flush=True)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision", help="the earlier revision (anything git rev-parse takes)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[2000, 20000], help="fluid particle counts")
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="numba thread counts")
    parser.add_argument("--rounds", type=int, default=41, help="ABBA rounds per size and thread count")
    parser.add_argument("--warm-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if max(args.threads) > nb.config.NUMBA_NUM_THREADS:
        parser.error(f"--threads: at most {nb.config.NUMBA_NUM_THREADS} on this machine")
    name, root = export_revision(args.revision)
    sys.path.insert(0, str(root))
    if args.warm_only:
        for n in args.sizes:
            for package in ("sphbench", name):
                evaluation(package, n)[0]()
        return
    subprocess.run([sys.executable, __file__, args.revision, "--warm-only", "--sizes", *map(str, args.sizes)],
                   check=True)
    compare(name, args.sizes, args.threads, args.rounds)


if __name__ == "__main__":
    main()
