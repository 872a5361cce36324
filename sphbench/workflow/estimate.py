"""What a run will cost, from the parameters, before any particle array is allocated.

The particle count is extrapolated from the case's scene built at two coarse spacings (an area's count goes
as dx^-2, a boundary's as dx^-1); the steps are t_end / dt, dt from the CFL number (proportional to dx) or the given
one. Memory is the count times the bytes one particle takes in the time loop, measured as the slope of the
peak resident memory against the particle count (``benchmarks/memory_per_particle.py``), plus each snapshot's
arrays; time is steps x particles over the measured throughput of one core.

A run that will not fit in the memory available now is refused in one line, as is a dx so small that the
count overflows; a run above ``NOTICE_BYTES`` or ``NOTICE_SECONDS`` is announced with its count, memory and
steps before it starts (a size nobody should start by accident).
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path

from sphbench.run.progress import duration
from sphbench.usage import UsageError

# Peak resident bytes per particle in the time loop: the slope of the peak resident memory against the
# particle count over dambreak runs of 7 200 to 115 200 particles (benchmarks/memory_per_particle.py, one
# numba thread, 2026-12-23: 536 B/particle, intercept 202 MiB). It holds the RK4 stages and rates (5 rows
# each), the state kept by the stability monitor, the scene's and solver's per-particle arrays and the
# right-hand side's workspace (neighbourhood, ghosts, per-slot sums: Solver.workspace_bytes, 107-115 B).
BYTES_PER_PARTICLE = 540
BASE_BYTES = 200 * 2**20           # the interpreter, numpy, numba and the compiled kernels (the intercept)
SNAPSHOT_BYTES_PER_PARTICLE = 72   # x, y, u, v, rho, p, mass, id, phase: 8 bytes each
# particle steps per second of one core (one numba thread): the same runs measured 0.5-1.9e5, the most at the
# largest count; README's 0.8-0.9 M force evaluations per second (four per RK4 step) agree
PARTICLE_STEPS_PER_S = 1.9e5
MAX_PARTICLES = 2.0**62            # past this the 64-bit counts and indices overflow
NOTICE_BYTES = 2**30               # 1 GiB
NOTICE_SECONDS = 1800.0            # 30 min on one core


class RunTooLarge(UsageError):
    """A run that cannot fit in memory (or whose particle count overflows); the message says what would."""


@dataclass(frozen=True)
class Estimate:
    particles: float
    bytes: float
    steps: float
    seconds: float

    def describe(self) -> str:
        return (f"about {self.particles:.3g} particles, {_gib(self.bytes)} of memory, {self.steps:.3g} steps, "
                f"{'about ' if math.isfinite(self.seconds) else ''}{duration(self.seconds)} on one core")


def _gib(n) -> str:
    return f"{n / 2**30:.3g} GiB" if n >= 2**30 else f"{n / 2**20:.3g} MiB"


def available_memory() -> int | None:
    """Bytes this process may still allocate: MemAvailable (/proc/meminfo), or free pages (os.sysconf), capped
    by a cgroup's limit where one is set; None where neither can be read."""
    avail = None
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                avail = int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    if avail is None:
        try:
            avail = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (OSError, ValueError, AttributeError):
            return None
    try:
        limit = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        used = int(Path("/sys/fs/cgroup/memory.current").read_text())
        if limit != "max":
            avail = min(avail, int(limit) - used)
    except (OSError, ValueError):
        pass
    return avail


def _coarse_scene(case, params):
    """The case's scene at the coarsest spacing of its ladders and default (params' own dx where that is
    coarser), halved a few times until the case accepts it; with that spacing. None where none builds (a finer
    build could itself be the allocation this estimate is to prevent)."""
    from sphbench.cases.base import CaseError
    from sphbench.core.errors import SceneError
    spacings = [r["dx"] for rungs in case.ladders.values() for r in rungs if "dx" in r]
    coarsest = max(spacings + [case.parameter("dx").default])
    if params["dx"] >= coarsest:
        return case.build(params), params["dx"]
    for k in range(6):
        dx = coarsest / 2**k
        if dx < params["dx"]:
            break
        try:
            return case.build(case.resolve({**params, "dx": dx})), dx
        except (CaseError, SceneError):
            continue
    return None


def _count(case, params, coarse_count, dx0, ratio) -> float:
    """The particle count at dx0 / ratio: n = a ratio^2 + b ratio (the area's particles and the boundary's), a
    and b from the scenes at dx0 and dx0 / 2 (a beach's slope is not filled as its tank is); where only the
    coarse scene builds, n scales with the area alone."""
    if ratio >= 1e9:
        return math.inf
    if ratio <= 2:
        return coarse_count * ratio * ratio
    from sphbench.cases.base import CaseError
    from sphbench.core.errors import SceneError
    try:
        half = case.build(case.resolve({**params, "dx": dx0 / 2})).particles.count
    except (CaseError, SceneError):
        return coarse_count * ratio * ratio
    a = (half - 2 * coarse_count) / 2
    b = coarse_count - a
    return a * ratio * ratio + b * ratio


def estimate(case, params) -> Estimate | None:
    """The run's particle count, memory, steps and one-core time (None where the case cannot be built
    coarser to count them)."""
    built = _coarse_scene(case, params)
    if built is None:
        return None
    scene, dx0 = built
    ratio = dx0 / params["dx"]
    particles = _count(case, params, scene.particles.count, dx0, ratio)
    dt = params["dt"] or scene.time_step() / ratio
    steps = math.ceil(params["t_end"] / dt) if dt > 0 and math.isfinite(params["t_end"] / dt) else math.inf
    per_particle = BYTES_PER_PARTICLE + SNAPSHOT_BYTES_PER_PARTICLE * (params.get("snapshots", 0) + 1)
    return Estimate(particles, BASE_BYTES + particles * per_particle, steps,
                    steps * particles / PARTICLE_STEPS_PER_S)


def check_run_size(case, params, stream=sys.stderr, announce=True) -> Estimate | None:
    """Refuse a run that cannot fit (RunTooLarge); announce one above the notice sizes on ``stream`` (unless
    ``announce`` is false: a sweep checks all its runs before the first, each announces itself when it starts)."""
    est = estimate(case, params)
    if est is None:
        return None
    where = f"{case.name} at dx = {params['dx']:g} m"
    if not est.particles <= MAX_PARTICLES:
        raise RunTooLarge(f"{where}: the particle count overflows (more than {MAX_PARTICLES:.3g}); choose a larger dx")
    avail = available_memory()
    if avail is not None and est.bytes > avail:
        fits = params["dx"] * math.sqrt(max(est.bytes - BASE_BYTES, 1.0) / max(avail - BASE_BYTES, 1.0))
        raise RunTooLarge(f"{where}: {est.describe()}: more memory than the {_gib(avail)} available; "
                          f"choose dx >= {fits:.3g} m (or free memory)")
    if announce and (est.bytes > NOTICE_BYTES or est.seconds > NOTICE_SECONDS):
        print(f"sphbench: {where}: {est.describe()}; Ctrl-C stops it and keeps a checkpoint to resume from",
              file=stream)
    return est
