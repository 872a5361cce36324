"""The feature set of a scene: which optional physics its right-hand side is compiled with.

Derived from the scene alone (its scheme's terms, its walls, gravity and phases), never set by hand, so that a
scene pays for nothing it does not use.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from sphbench.core.walls import WallSet


@dataclass(frozen=True)
class Features:
    gravity: bool
    diffusion: str              # none | rusanov | delta
    hydrostatic_correction: bool  # Rusanov's Delta rho term (needs gravity)
    viscosity: bool
    walls: bool
    moving_walls: bool
    concave_corners: bool
    convex_corners: bool
    energy_budget: bool = False   # the pair loop also returns the power of walls, viscosity and diffusion
    multiphase: bool = False      # per-particle phase: per-phase EOS, no diffusion across phases
    cohesion: bool = False        # the cohesion term on a phase (Nugent & Posch, thesis eq. 5.8)
    plain_gradient: bool = False  # -1/rho_i sum_j P_j grad W V_j (Chen et al., eq. 5.10)
    density_reinit: bool = False  # periodic density re-initialisation (eqs. 5.11-5.12)
    density_floor: bool = False   # EOS evaluated at max(rho, floor rho0)

    @classmethod
    def from_scene(cls, scene) -> "Features":
        wallset = WallSet(scene.walls)
        scheme = scene.scheme
        return cls(
            gravity=scene.has_gravity,
            diffusion=scheme.diffusion,
            hydrostatic_correction=scheme.diffusion == "rusanov" and scene.has_gravity,
            viscosity=scheme.has_viscosity,
            walls=bool(scene.walls),
            moving_walls=wallset.moving,
            concave_corners=_has_concave_corner(wallset, scene.support),
            convex_corners=bool(wallset.convex),
            energy_budget=scene.energy_budget,
            multiphase=scene.multiphase,
            cohesion=scene.multiphase and any(ph.cohesion > 0.0 for ph in scene.phases),
            plain_gradient=scheme.plain_gradient,
            density_reinit=scheme.reinitialises_density,
            density_floor=scheme.floors_density,
        )

    def as_dict(self) -> dict:
        return asdict(self)


def _segment_distance(a0, a1, b0, b1) -> float:
    """Shortest distance between two segments (they do not cross in a valid scene, but may touch)."""
    def point_segment(p, s0, s1):
        d = s1 - s0
        t = np.clip(np.dot(p - s0, d) / np.dot(d, d), 0.0, 1.0)
        return float(np.linalg.norm(p - (s0 + t * d)))
    return min(point_segment(a0, b0, b1), point_segment(a1, b0, b1),
               point_segment(b0, a0, a1), point_segment(b1, a0, a1))


def _has_concave_corner(wallset: WallSet, support: float) -> bool:
    """Two non-parallel walls close enough for one particle to mirror in both, other than convex corners."""
    convex = {tuple(sorted(p)) for p in wallset.cc_walls.tolist()}
    walls = wallset.walls
    for a in range(len(walls)):
        for b in range(a + 1, len(walls)):
            if (a, b) in convex:
                continue
            na, nb = walls[a].normal, walls[b].normal
            if abs(na[0] * nb[1] - na[1] * nb[0]) < 1e-9:  # parallel walls never make a corner
                continue
            a0, a1 = np.asarray(walls[a].start, float), np.asarray(walls[a].end, float)
            b0, b1 = np.asarray(walls[b].start, float), np.asarray(walls[b].end, float)
            if _segment_distance(a0, a1, b0, b1) < 2.0 * support:
                return True
    return False
