"""Building blocks that several cases share: the water, its state at rest, lattices and the piston wall.

Each was written out in two to four cases before; one definition keeps them from drifting apart (the beach's
rest densities once ignored ``linear_eos`` while its EOS honoured it).
"""

from __future__ import annotations

import numpy as np

from references.hydrostatic import HydrostaticColumn
from sphbench.core.eos import EquationOfState
from sphbench.core.scene import Particles
from sphbench.core.walls import PrescribedMotion, Wall

from .base import G

WATER_DENSITY = 1000.0   # kg/m^3
WATER_GAMMA = 7.0        # Tait exponent of water (thesis eq. 2.9)


def water(c0: float, params) -> EquationOfState:
    """The water of every case: Tait (or linearised, ``linear_eos``) with sound speed ``c0``."""
    return EquationOfState(rho0=WATER_DENSITY, c0=c0, gamma=WATER_GAMMA, linear=params["linear_eos"])


def water_at_rest(depth: float, c0: float, params) -> HydrostaticColumn:
    """The exact hydrostatic state of ``water(c0, params)`` in a column of ``depth`` (free surface at P = 0)."""
    return HydrostaticColumn(depth=depth, rho0=WATER_DENSITY, c0=c0, gamma=WATER_GAMMA,
                             eos="linear" if params["linear_eos"] else "tait", g=G)


def water_column(width: float, depth: float, dx: float, rest: HydrostaticColumn) -> Particles:
    """A column of water at rest on a square lattice: centres from dx/2 up to ``width`` x ``depth``, each
    particle at the exact hydrostatic density of its height."""
    return Particles.lattice(np.arange(0.5 * dx, width, dx), np.arange(0.5 * dx, depth, dx), dx,
                             lambda x, y: rest.density(y))


def lattice(x0, x1, y0, y1, dx):
    """Centres of the whole dx-cells that fit in [x0, x1] x [y0, y1], from (x0, y0) (a remainder under one
    spacing is left empty at the far sides)."""
    nx = int((x1 - x0) / dx + 1e-9)
    ny = int((y1 - y0) / dx + 1e-9)
    gx, gy = np.meshgrid(x0 + (np.arange(nx) + 0.5) * dx, y0 + (np.arange(ny) + 0.5) * dx, indexing="xy")
    return gx.ravel(), gy.ravel()


def goring_piston_wall(piston, top: float) -> Wall:
    """The wave-maker: a vertical wall at x = 0 from ``top`` down to the bed, moving as ``piston``
    (``references.soliton.GoringPiston``: position, speed and acceleration of t). Its normal points into
    the flume (+x)."""
    motion = PrescribedMotion((1.0, 0.0), piston.position, piston.speed, piston.accel, label="Goring piston")
    return Wall((0.0, top), (0.0, 0.0), motion=motion, name="piston")
