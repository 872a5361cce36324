"""One evaluation of the semi-discrete SPH system: ghosts, neighbour search, right-hand side.

``Solver`` turns a scene into the arguments of the compiled kernels once (feature set, EOS scalars, wall
arrays); ``neighbourhood(t, state)`` builds ghosts and the cell list for a state, and ``derivatives`` returns
d(x, y, u, v, rho)/dt. Probes reuse the neighbourhood, so they see exactly what the right-hand side sees.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from sphbench.core.bound import Bound
from sphbench.core.features import Features
from sphbench.core.memory import keep_freed_memory
from sphbench.core.neighbours import build_cell_list, grid_bounds
from sphbench.core.phases import eos_table, phase_pressure, phase_sound_speed
from sphbench.core.physics import pair_rhs, reinitialised_density, renormalised_density_gradient
from sphbench.core.records import Cells, Emission, Fluid, SceneTerms, Selection, Sorted, Support, Terms, Visibility
from sphbench.core.walls import WallSet, convex_zone_tags, generate_ghosts, mapped_gradient

@nb.njit(cache=True, parallel=True)
def _map_ghost_gradients(gx, gy, src, gmap):
    """Density gradients of the ghosts from their sources' (grad_g = M grad_src + b)."""
    out_x = np.empty(src.size)
    out_y = np.empty(src.size)
    for k in nb.prange(src.size):
        out_x[k], out_y[k] = mapped_gradient(gmap, k, gx[src[k]], gy[src[k]])
    return out_x, out_y


@nb.njit(cache=True, parallel=True)
def _assemble(fluid, ghosts, radius, table, phase, floor, with_sound_speed):
    """The fluid (``records.Fluid``) then the ghosts (``records.Ghosts``), sorted by cell: cell list, order,
    rank and the sorted fields with pressure.

    ``phase``: the phase of every fluid particle then every ghost (None for one phase); its sorted copy is
    returned (empty for one phase). ``floor`` > 0 evaluates the EOS at max(rho, floor rho0). With
    ``with_sound_speed`` the sorted sound speeds too (the Rusanov flux; else empty), in the same pass."""
    # the parallel gather reads local arrays: through the records it took 10-20 % longer (measured, 20 000
    # particles), so it is not shared with the CUDA assemble kernel
    u, v, rho, vol = fluid.u, fluid.v, fluid.rho, fluid.vol
    gu, gv, grho, gvol = ghosts.u, ghosts.v, ghosts.rho, ghosts.vol
    n = fluid.x.size
    m = n + ghosts.x.size
    cx = np.empty(m)
    cy = np.empty(m)
    cx[:n] = fluid.x
    cx[n:] = ghosts.x
    cy[:n] = fluid.y
    cy[n:] = ghosts.y
    xmin, ymin, size, ncx, ncy = grid_bounds(cx, cy, radius)
    start, order = build_cell_list(cx, cy, xmin, ymin, size, ncx, ncy)
    rank = np.empty(n, np.int64)
    xs = np.empty(m)
    ys = np.empty(m)
    us = np.empty(m)
    vs = np.empty(m)
    rhos = np.empty(m)
    ps = np.empty(m)
    vols = np.empty(m)
    phs = np.empty(m if phase is not None else 0, np.int64)
    cs = np.empty(m if with_sound_speed else 0)
    for s in nb.prange(m):   # a gather: every slot written once, so parallel and bitwise reproducible
        k = order[s]
        xs[s] = cx[k]
        ys[s] = cy[k]
        if k < n:
            rank[k] = s
            us[s] = u[k]
            vs[s] = v[k]
            rhos[s] = rho[k]
            vols[s] = vol[k]
        else:
            g = k - n
            us[s] = gu[g]
            vs[s] = gv[g]
            rhos[s] = grho[g]
            vols[s] = gvol[g]
        ph = 0
        if phase is not None:
            ph = phase[k]
            phs[s] = ph
        r = rhos[s]
        if with_sound_speed:
            cs[s] = phase_sound_speed(r, table, ph)
        if floor > 0.0:
            r = max(r, floor * table[ph, 0])
        ps[s] = phase_pressure(r, table, ph)
    return start, (xmin, ymin, size, ncx, ncy), order, rank, xs, ys, us, vs, rhos, ps, vols, phs, cs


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
    start: np.ndarray
    grid: tuple             # (xmin, ymin, size, ncx, ncy)
    fluid_tags: np.ndarray | None
    tags: np.ndarray | None
    ghost_source: np.ndarray
    ghost_map: np.ndarray
    phase: np.ndarray | None = None   # phase of the sorted particles (several phases only)
    c: np.ndarray | None = None       # sound speed of the sorted particles (Rusanov diffusion only)

    def nbytes(self) -> int:
        """Memory held by this neighbourhood's arrays."""
        return sum(v.nbytes for v in vars(self).values() if isinstance(v, np.ndarray))

    @property
    def visibility(self):
        return None if self.tags is None else Visibility(self.fluid_tags, self.tags)

    @property
    def particles(self) -> Sorted:
        """The sorted particles as the kernels take them."""
        return Sorted(self.n_fluid, self.rank, self.order, self.x, self.y, self.u, self.v, self.rho, self.p, self.vol)

    @property
    def cells(self) -> Cells:
        return Cells(self.start, *self.grid)

    @property
    def selection(self) -> Selection:
        """Which neighbours the density sums count (own phase, Guilcher's rule)."""
        return Selection(self.phase, self.fluid_tags, self.tags)


class Solver:
    """The compiled right-hand side of one scene."""

    def __init__(self, scene):
        keep_freed_memory()   # an evaluation's temporaries reuse the last one's pages (sphbench.core.memory)
        self.scene = scene
        self.features = Features.from_scene(scene)
        f = self.features
        self.walls = WallSet(scene.walls)
        self.kind = scene.scheme.kernel_obj.kind
        self.eps = float(scene.eps)
        self.radius = float(scene.support)
        self.support = Support(self.eps, self.kind, self.radius)
        self.phases = scene.phase_list
        self.eos_table = eos_table(self.phases)
        self.phase = scene.particles.phase.copy() if f.multiphase else None
        self.gravity = tuple(float(g) for g in scene.gravity) if f.gravity else None
        self.emission = Emission(self.radius, *(self.gravity or (0.0, 0.0)), self.eos_table)
        self.coefficients = scene.scheme.coefficients(self.eps, self.eos_table, f.multiphase)
        self.scene_terms = SceneTerms(self.coefficients, self.eos_table, self.gravity,
                                      True if f.energy_budget else None)
        self.mass = scene.particles.mass.copy()
        self.rhs_evaluations = 0
        self.workspace_bytes = 0  # arrays allocated by the last evaluation (what a feature costs in memory)
        self.power = None         # (walls, viscosity, diffusion) power into the fluid's energy, when budgeted
        self._kept = None         # (t, state, neighbourhood) an output built, for the next step's first stage
        # the kernels of every evaluation, typed once: this solver fixes their arguments' types (core.bound)
        self._generate_ghosts = Bound(generate_ghosts)
        self._assemble = Bound(_assemble)
        self._pair_rhs = Bound(pair_rhs)
        self._density_gradient = Bound(renormalised_density_gradient)

    def reorder(self, perm):
        """Follow a permutation of the particles (the runner re-sorts them by cell)."""
        self.mass = self.mass[perm]
        if self.phase is not None:
            self.phase = self.phase[perm]

    def neighbourhood(self, t, state, keep=False) -> Neighbourhood:
        """Ghosts and the cell list of ``state`` at time t.

        ``keep``: also hold the result for the next ``derivatives(t, state)`` call with this very array (the
        runner's outputs: the step after an output starts from the state the output read, and would build
        the same neighbourhood again). The caller must not write into ``state`` before that call; any other
        neighbourhood built drops the kept one."""
        self._kept = None
        nb_ = self._build(t, state)
        if keep:
            self._kept = (t, state, nb_)
        return nb_

    def _take_kept(self, t, state):
        kept, self._kept = self._kept, None
        if kept is not None and kept[0] == t and kept[1] is state:
            return kept[2]
        return None

    def _build(self, t, state) -> Neighbourhood:
        x, y, u, v, rho = np.ascontiguousarray(state, dtype=np.float64)   # the types the bound kernels take
        f = self.features
        vol = self.mass / rho
        fluid = Fluid(x, y, u, v, rho, vol)
        walls = self.walls.at(t)
        ghosts = self._generate_ghosts(fluid, walls, self.emission, self.phase, f.concave_corners,
                                       f.diffusion == "delta")
        n = x.size
        combined_phase = None if self.phase is None else np.concatenate((self.phase, self.phase[ghosts.source]))
        rusanov = f.diffusion == "rusanov"
        start, grid, order, rank, xs, ys, us, vs, rhos, ps, vols, phs, cs = self._assemble(
            fluid, ghosts, self.radius, self.eos_table, combined_phase, self.coefficients.density_floor, rusanov)
        phase = None if self.phase is None else phs
        tags = fluid_tags = None
        if f.convex_corners:
            fluid_tags = convex_zone_tags(x, y, walls.origin, walls.tangent, walls.length, walls.cc_point,
                                          walls.cc_walls, self.radius)
            tags = np.concatenate((np.full(n, -1, np.int64), ghosts.tag))[order]
        return Neighbourhood(
            n_fluid=n, n_ghosts=ghosts.x.size, order=order, rank=rank, x=xs, y=ys, u=us, v=vs, rho=rhos, p=ps,
            vol=vols, start=start, grid=grid, fluid_tags=fluid_tags, tags=tags, ghost_source=ghosts.source,
            ghost_map=ghosts.map, phase=phase, c=cs if rusanov else None)

    def derivatives(self, t, state) -> tuple[np.ndarray, Neighbourhood]:
        """d(state)/dt for state rows (x, y, u, v, rho), and the neighbourhood it was computed on."""
        nb_ = self._take_kept(t, state)
        if nb_ is None:
            nb_ = self.neighbourhood(t, state)
        inputs = self.pair_terms(nb_.c, self.density_gradients(nb_), nb_.visibility, nb_.phase)
        rates, p_wall, p_visc, p_diff = self._pair_rhs(nb_.particles, nb_.cells, self.support, inputs,
                                                       nb.get_num_threads())
        if inputs.budget is not None:
            self.power = np.array([p_wall.sum(), p_visc.sum(), p_diff.sum()])
        self.rhs_evaluations += 1
        # the temporaries, not the returned rates: the neighbourhood and pair_rhs's per-slot sums (3, 6 with a budget)
        self.workspace_bytes = nb_.nbytes() + (6 if inputs.budget else 3) * 8 * nb_.x.size
        if inputs.grad_x is not None:   # the gradient pass's five per-slot sums; the fluid's and ghosts' gradients
            self.workspace_bytes += 5 * 8 * nb_.x.size + 2 * (inputs.grad_x.nbytes + inputs.grad_y.nbytes)
        return rates, nb_

    def pair_terms(self, sound_speed, gradient, visibility, phase) -> Terms:
        """The pair terms' inputs (``records.Terms``): this scene's coefficients, gravity and budget, with one
        evaluation's sorted arrays (each None where unused). The CUDA solver builds its own through this too."""
        return self.scene_terms.of(sound_speed, gradient, visibility, phase)

    def density_gradients(self, nb_) -> tuple[np.ndarray, np.ndarray] | None:
        """delta-SPH's renormalised density gradients (x, y) of the sorted particles (None without delta-SPH):
        a pair pass over the fluid, mapped to the ghosts through their sources."""
        if self.features.diffusion != "delta":
            return None
        gx, gy = self._density_gradient(nb_.particles, nb_.cells, self.support, nb_.selection, nb.get_num_threads())
        ggx, ggy = _map_ghost_gradients(gx, gy, nb_.ghost_source, nb_.ghost_map)
        return np.concatenate((gx, ggx))[nb_.order], np.concatenate((gy, ggy))[nb_.order]

    def reinitialised_density(self, t, state) -> np.ndarray:
        """The fluid densities after Chen et al.'s re-initialisation (eqs. 5.11-5.12) of ``state``."""
        nb_ = self.neighbourhood(t, state)
        return reinitialised_density(nb_.particles, nb_.cells, self.support, nb_.selection, self.eos_table)
