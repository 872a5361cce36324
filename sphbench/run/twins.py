"""Round-off twins: runs of one configuration that differ only at round-off, for an ensemble of a chaotic
metric (``sphbench.evaluation.ensemble``).

Twin ``k`` > 0 moves every particle's initial position by a uniform offset in [-1, 1] x ``TWIN_OFFSET`` dx in
x and in y, drawn from a generator seeded with ``k`` (the same twin is the same run on any machine). Twin 0 is
left as built, so a one-twin ensemble is the plain run, bit for bit.

1e-9 dx is far below any scale the scheme resolves (and below what a wall's placement or a lattice's sums
carry) yet ten million times double precision's relative round-off, so the twins' trajectories part where
the flow amplifies differences (a breaking wave, a bubble's break-up) and agree to round-off where it does not.
"""

from __future__ import annotations

import numpy as np

TWIN_OFFSET = 1e-9   # of dx: the largest initial displacement of a twin's particles
MAX_TWINS = 1000     # twins 0 .. MAX_TWINS - 1; more is no ensemble the suite's costs allow


def perturb(scene, twin: int) -> None:
    """Move the scene's particles to twin ``twin``'s initial positions (nothing for twin 0)."""
    if not twin:
        return
    rng = np.random.default_rng(twin)
    p = scene.particles
    scale = TWIN_OFFSET * scene.dx
    p.x = p.x + scale * rng.uniform(-1.0, 1.0, p.count)
    p.y = p.y + scale * rng.uniform(-1.0, 1.0, p.count)
