"""One evaluation of the semi-discrete SPH system: ghosts, neighbour search, right-hand side.

``Solver`` turns a scene into the arguments of the compiled kernels once (feature set, EOS scalars, wall
arrays); ``neighbourhood(t, state)`` builds ghosts and the cell list for a state, and ``derivatives`` returns
d(x, y, u, v, rho)/dt. Probes reuse the neighbourhood, so they see exactly what the right-hand side sees.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from .eos import pressure, sound_speed
from .features import Features
from .neighbours import build_cell_list, grid_bounds
from .physics import pair_rhs, renormalised_density_gradient
from .walls import WallSet, convex_zone_tags, generate_ghosts

# state rows
X, Y, U, V, RHO = range(5)


@nb.njit(cache=True)
def _pressures(rho, rho0, c0, gamma, linear):
    out = np.empty_like(rho)
    for k in range(rho.size):
        out[k] = pressure(rho[k], rho0, c0, gamma, linear)
    return out


@nb.njit(cache=True)
def _sound_speeds(rho, rho0, c0, gamma, linear):
    out = np.empty_like(rho)
    for k in range(rho.size):
        out[k] = sound_speed(rho[k], rho0, c0, gamma, linear)
    return out


@nb.njit(cache=True)
def _map_ghost_gradients(gx, gy, src, gmap):
    """Density gradients of the ghosts from their sources' (grad_g = M grad_src + b)."""
    out_x = np.empty(src.size)
    out_y = np.empty(src.size)
    for k in range(src.size):
        ax = gx[src[k]]
        ay = gy[src[k]]
        out_x[k] = gmap[k, 0] * ax + gmap[k, 1] * ay + gmap[k, 4]
        out_y[k] = gmap[k, 2] * ax + gmap[k, 3] * ay + gmap[k, 5]
    return out_x, out_y


@dataclass
class Neighbourhood:
    """Fluid particles and their ghosts at one instant, sorted by cell, with the cell list."""

    n_fluid: int
    n_ghosts: int
    order: np.ndarray       # sorted index -> combined index (fluid first, then ghosts)
    rank: np.ndarray        # fluid index -> sorted index
    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    p: np.ndarray
    vol: np.ndarray
    is_ghost: np.ndarray
    start: np.ndarray
    grid: tuple             # (xmin, ymin, size, ncx, ncy)
    fluid_tags: np.ndarray | None
    tags: np.ndarray | None
    ghost_source: np.ndarray
    ghost_map: np.ndarray

    @property
    def visibility(self):
        return None if self.tags is None else (self.fluid_tags, self.tags)


class Solver:
    """The compiled right-hand side of one scene."""

    def __init__(self, scene):
        self.scene = scene
        self.features = Features.from_scene(scene)
        self.walls = WallSet(scene.walls)
        self.kind = scene.scheme.kernel_obj.kind
        self.eps = float(scene.eps)
        self.radius = float(scene.support)
        self.eos_args = scene.eos.args
        rho0, c0, _, _ = self.eos_args
        f = self.features
        self.gravity = tuple(float(g) for g in scene.gravity) if f.gravity else None
        self.viscosity = scene.scheme.viscosity * self.eps * c0 * rho0 if f.viscosity else None
        self.delta_coef = scene.scheme.delta * c0 * self.eps if f.diffusion == "delta" else None
        self.mass = scene.particles.mass.copy()
        self.rhs_evaluations = 0

    def neighbourhood(self, t, state) -> Neighbourhood:
        x, y, u, v, rho = state
        f = self.features
        vol = self.mass / rho
        origin, wvel, wacc = self.walls.state(t)
        g = self.gravity or (0.0, 0.0)
        gxs, gys, gus, gvs, grho, gvol, gsrc, gtag, gmap = generate_ghosts(
            x, y, u, v, rho, vol, origin, self.walls.tangent, self.walls.normal, self.walls.length, wvel, wacc,
            self.walls.cc_point, self.walls.cc_walls, self.radius, g[0], g[1], *self.eos_args,
            f.concave_corners, f.diffusion == "delta")
        n = x.size
        ng = gxs.size
        cx = np.concatenate((x, gxs))
        cy = np.concatenate((y, gys))
        xmin, ymin, size, ncx, ncy = grid_bounds(cx, cy, self.radius)
        start, order = build_cell_list(cx, cy, xmin, ymin, size, ncx, ncy)
        rank_all = np.empty(order.size, np.int64)
        rank_all[order] = np.arange(order.size)
        crho = np.concatenate((rho, grho))[order]
        tags = fluid_tags = None
        if f.convex_corners:
            fluid_tags = convex_zone_tags(x, y, origin, self.walls.tangent, self.walls.length,
                                          self.walls.cc_point, self.walls.cc_walls, self.radius)
            tags = np.concatenate((np.full(n, -1, np.int64), gtag))[order]
        return Neighbourhood(
            n_fluid=n, n_ghosts=ng, order=order, rank=rank_all[:n], x=cx[order], y=cy[order],
            u=np.concatenate((u, gus))[order], v=np.concatenate((v, gvs))[order], rho=crho,
            p=_pressures(crho, *self.eos_args), vol=np.concatenate((vol, gvol))[order],
            is_ghost=order >= n, start=start, grid=(xmin, ymin, size, ncx, ncy), fluid_tags=fluid_tags,
            tags=tags, ghost_source=gsrc, ghost_map=gmap)

    def derivatives(self, t, state) -> tuple[np.ndarray, Neighbourhood]:
        """d(state)/dt for state rows (x, y, u, v, rho), and the neighbourhood it was computed on."""
        nb_ = self.neighbourhood(t, state)
        f = self.features
        cells = (nb_.start, *nb_.grid)
        rusanov = _sound_speeds(nb_.rho, *self.eos_args) if f.diffusion == "rusanov" else None
        delta = None
        if f.diffusion == "delta":
            gx, gy = renormalised_density_gradient(nb_.n_fluid, nb_.rank, nb_.x, nb_.y, nb_.rho, nb_.vol, *cells,
                                                   self.eps, self.kind, self.radius, nb_.visibility)
            ggx, ggy = _map_ghost_gradients(gx, gy, nb_.ghost_source, nb_.ghost_map)
            delta = (self.delta_coef, np.concatenate((gx, ggx))[nb_.order], np.concatenate((gy, ggy))[nb_.order])
        drho, du, dv = pair_rhs(nb_.n_fluid, nb_.rank, nb_.x, nb_.y, nb_.u, nb_.v, nb_.rho, nb_.p, nb_.vol, *cells,
                                self.eps, self.kind, self.radius, self.gravity, rusanov, delta, self.viscosity,
                                nb_.visibility, *self.eos_args)
        self.rhs_evaluations += 1
        return np.stack((state[U], state[V], du, dv, drho)), nb_
