"""Planar slip walls represented by ghost (mirror) particles (thesis section 2.2.3).

A ``Wall`` is a segment with the fluid on its left when walking from ``start`` to ``end``; its ``motion``
translates it rigidly (fixed, constant velocity, or any prescribed position/velocity/acceleration law such as
a piston wave-maker). Every fluid particle closer to a wall than the kernel support, whose projection falls
on the segment, gets a mirror ghost:

- position mirrored in the wall (eq. 2.28);
- velocity with its normal part reversed relative to the wall, tangential part kept (slip, eq. 2.34 for a
  translating wall: u_g = u_i - 2 ((u_i - u_wall) . n) n);
- density from the normal momentum balance at the wall, dP/dn = rho (g - a_wall) . n, integrated exactly
  through the EOS (eq. 2.40, see ``eos.hydrostatic_density``);
- the fluid particle's volume, so m_g = rho_g V_i (eq. 2.41).

Corners. A particle that mirrors in two walls also gets the ghost mirrored in both, kept only if it lies
behind both walls: at a right-angled concave corner that is the point-symmetric ghost of Fig. 2.3a, and the
same rule serves a moving piston meeting a fixed bottom. Near-flat concave joints (a beach toe) keep just the
two mirrors. Convex corners (two walls sharing an end point, fluid outside the open angle, Fig. 2.3b) are
found from the geometry; near one, the space splits into three zones (projection on wall A, on wall B, or
on neither), the third zone's particles get a point ghost through the corner, and a fluid particle sees
only the ghosts generated from its own zone (Guilcher's visibility rule). Convex corners must be fixed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable

import numba as nb
import numpy as np

from sphbench.core.eos import hydrostatic_density, sound_speed
from sphbench.core.phases import eos_row, phase_of
from sphbench.core.records import Ghosts, Walls


# --------------------------------------------------------------------------------------------- motions
class Motion:
    """Rigid translation of a wall: displacement from its given position, velocity and acceleration."""

    moving = True

    def displacement(self, t: float) -> np.ndarray:
        raise NotImplementedError

    def velocity(self, t: float) -> np.ndarray:
        raise NotImplementedError

    def acceleration(self, t: float) -> np.ndarray:
        raise NotImplementedError

    def describe(self) -> dict:
        return {"kind": type(self).__name__}


@dataclass(frozen=True)
class Fixed(Motion):
    moving = False

    def displacement(self, t):
        return np.zeros(2)

    def velocity(self, t):
        return np.zeros(2)

    def acceleration(self, t):
        return np.zeros(2)


@dataclass(frozen=True)
class ConstantVelocity(Motion):
    """A wall translating at a constant velocity (the jet's pushing wall)."""

    velocity_xy: tuple[float, float]

    def displacement(self, t):
        return np.asarray(self.velocity_xy, dtype=float) * t

    def velocity(self, t):
        return np.asarray(self.velocity_xy, dtype=float)

    def acceleration(self, t):
        return np.zeros(2)

    def describe(self):
        return {"kind": "ConstantVelocity", "velocity": list(self.velocity_xy)}


@dataclass(frozen=True)
class PrescribedMotion(Motion):
    """Translation along a fixed ``direction`` by s(t), with s'(t) and s''(t) given (e.g. a piston law)."""

    direction: tuple[float, float]
    position: Callable[[float], float]
    speed: Callable[[float], float]
    accel: Callable[[float], float]
    label: str = "prescribed"

    @cached_property
    def _unit(self):   # computed once: the solver asks for the walls' state about 14 times a step
        d = np.asarray(self.direction, dtype=float)
        return d / np.linalg.norm(d)

    def displacement(self, t):
        return self._unit * float(self.position(t))

    def velocity(self, t):
        return self._unit * float(self.speed(t))

    def acceleration(self, t):
        return self._unit * float(self.accel(t))

    def describe(self):
        return {"kind": "PrescribedMotion", "direction": list(self.direction), "label": self.label}


# ----------------------------------------------------------------------------------------------- walls
@dataclass(frozen=True)
class Wall:
    """A planar slip wall from ``start`` to ``end``; the fluid lies on its left (normal = tangent turned +90°)."""

    start: tuple[float, float]
    end: tuple[float, float]
    motion: Motion = field(default_factory=Fixed)
    name: str = ""

    def __post_init__(self):
        if not all(math.isfinite(v) for v in (*self.start, *self.end)):
            raise ValueError(f"wall {self.name!r}: start and end must be finite, got {self.start}, {self.end}")
        if self.length <= 0:
            raise ValueError(f"wall {self.name!r}: start and end must differ")

    @property
    def length(self) -> float:
        return float(math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1]))

    @property
    def tangent(self) -> np.ndarray:
        return (np.asarray(self.end, float) - np.asarray(self.start, float)) / self.length

    @property
    def normal(self) -> np.ndarray:
        t = self.tangent
        return np.array([-t[1], t[0]])

    def describe(self) -> dict:
        return {"name": self.name, "start": list(self.start), "end": list(self.end), "motion": self.motion.describe()}


def box_walls(x0, x1, y0, y1, top=False, names=("bottom", "right", "top", "left")):
    """The walls of a rectangular tank with the fluid inside (top wall optional)."""
    walls = [
        Wall((x0, y0), (x1, y0), name=names[0]),
        Wall((x1, y0), (x1, y1), name=names[1]),
        Wall((x0, y1), (x0, y0), name=names[3]),
    ]
    if top:
        walls.insert(2, Wall((x1, y1), (x0, y1), name=names[2]))
    return walls


@dataclass(frozen=True)
class ConvexCorner:
    """Two fixed walls meeting at ``point`` with the fluid outside the open angle."""

    wall_a: int
    wall_b: int
    point: tuple[float, float]


def find_convex_corners(walls, tol=1e-9):
    """Convex corners between walls sharing an end point (fluid side of one wall sees the other go away)."""
    corners = []
    for a in range(len(walls)):
        for b in range(a + 1, len(walls)):
            wa, wb = walls[a], walls[b]
            for pa in (wa.start, wa.end):
                for pb, other in ((wb.start, wb.end), (wb.end, wb.start)):
                    if math.hypot(pa[0] - pb[0], pa[1] - pb[1]) > tol:
                        continue
                    away = np.asarray(other, float) - np.asarray(pb, float)
                    if np.dot(away, wa.normal) < -tol * max(1.0, wb.length):
                        if wa.motion.moving or wb.motion.moving:
                            raise ValueError(f"convex corner between walls {wa.name!r} and {wb.name!r}: "
                                             "convex corners must be fixed")
                        corners.append(ConvexCorner(a, b, (float(pa[0]), float(pa[1]))))
    return corners


class WallSet:
    """The scene's walls as numba-ready arrays, moved to a given time."""

    def __init__(self, walls):
        self.walls = list(walls)
        n = len(self.walls)
        self.p0 = np.array([w.start for w in self.walls], dtype=float).reshape(n, 2)
        self.tangent = np.array([w.tangent for w in self.walls]).reshape(n, 2)
        self.normal = np.array([w.normal for w in self.walls]).reshape(n, 2)
        self.length = np.array([w.length for w in self.walls], dtype=float)
        self.convex = find_convex_corners(self.walls)
        self.cc_point = np.array([c.point for c in self.convex], dtype=float).reshape(len(self.convex), 2)
        self.cc_walls = np.array([(c.wall_a, c.wall_b) for c in self.convex], dtype=np.int64).reshape(-1, 2)
        self._recent = {}   # t -> state(t) of moving walls: a step asks for three instants about 14 times

    @property
    def moving(self) -> bool:
        return any(w.motion.moving for w in self.walls)

    def state(self, t):
        """(origin, velocity, acceleration) arrays of every wall at time t (fresh arrays, the caller's own).

        The motion laws are evaluated once per instant: a step asks for t, t + h/2 and t + h, about 14
        times in all, and a law may solve an equation at each call (Goring's piston: a Newton iteration)."""
        recent = self._recent.get(t)
        if recent is None:
            recent = self._evaluate(t)
            if len(self._recent) >= 8:
                self._recent.clear()
            self._recent[t] = recent
        return tuple(a.copy() for a in recent)

    def at(self, t) -> Walls:
        """The walls at time t as the kernels take them (``records.Walls``; its moving arrays the caller's own)."""
        origin, vel, acc = self.state(t)
        return Walls(origin, self.tangent, self.normal, self.length, vel, acc, self.cc_point, self.cc_walls)

    def _evaluate(self, t):
        n = len(self.walls)
        origin = self.p0.copy()
        vel = np.zeros((n, 2))
        acc = np.zeros((n, 2))
        for k, w in enumerate(self.walls):
            if w.motion.moving:
                origin[k] += w.motion.displacement(t)
                vel[k] = w.motion.velocity(t)
                acc[k] = w.motion.acceleration(t)
        return origin, vel, acc


# ------------------------------------------------------------------------------------ ghost generation
@nb.njit(cache=True, inline="always")
def _on_segment(px, py, ox, oy, tx, ty, length):
    s = (px - ox) * tx + (py - oy) * ty
    return 0.0 <= s <= length


@nb.njit(cache=True, inline="always")
def _mirror_tag(xi, yi, w, cc_point, cc_walls, radius):
    """Visibility tag of a mirror ghost of wall w: corner*3 + side when near a convex corner of w, else -1."""
    for k in range(cc_walls.shape[0]):
        for side in range(2):
            if cc_walls[k, side] == w:
                dx = xi - cc_point[k, 0]
                dy = yi - cc_point[k, 1]
                if dx * dx + dy * dy < 4.0 * radius * radius:
                    return 3 * k + side
    return -1


@nb.njit(cache=True, inline="always")
def within_reach(xi, yi, ox, oy, nx, ny, radius):
    """A mirror ghost's necessary condition: (xi, yi) in front of the wall's line, closer than the support."""
    d = (xi - ox) * nx + (yi - oy) * ny
    return 0.0 <= d < radius


@nb.njit(cache=True, inline="always")
def emit_ghosts(i, fill, out_at, fluid, walls, radius, gx, gy, table, phase, concave, out, want_map):
    """Ghosts of fluid particle i: returns how many; writes them from ``out_at`` when ``fill``.

    ``fluid`` a ``records.Fluid``, ``walls`` a ``records.Walls``, ``out`` a ``records.Ghosts`` (or a tuple of its
    fields). Inlined, and its arrays packed in records for that: numba inlines no function of more than about
    32 arguments, and a call passed ~25 arrays with their reference counts, which cost more than the ghosts
    themselves (measured: 2.5 ms for 10 000 particles and 2 100 ghosts, 0.7 us a call). The helpers below are
    inlined too, so the CUDA kernels compile the same arithmetic.

    A ghost takes its source's phase, so its density follows the source's EOS."""
    eos = eos_row(table, phase_of(phase, i))
    count, mirrored = _emit_mirrors(i, fill, out_at, fluid, walls, radius, gx, gy, eos, out, want_map)
    if concave:
        count = _emit_concave_corners(i, fill, out_at, count, mirrored, fluid, walls, gx, gy, eos, out, want_map)
    return _emit_convex_corners(i, fill, out_at, count, fluid, walls, radius, gx, gy, eos, out, want_map)


@nb.njit(cache=True, inline="always")
def _write_ghost(out, k, xg, yg, ug, vg, rhog, volg, source, tag):
    """Slot k of the ghost arrays (all but the gradient map). Indexed, not unpacked: with ``out`` unpacked
    here, the inlined copies wrote garbage into the source and tag arrays (numba 0.6x, found by test_walls)."""
    out[0][k] = xg
    out[1][k] = yg
    out[2][k] = ug
    out[3][k] = vg
    out[4][k] = rhog
    out[5][k] = volg
    out[6][k] = source
    out[7][k] = tag


@nb.njit(cache=True, inline="always")
def _emit_mirrors(i, fill, out_at, fluid, walls, radius, gx, gy, eos, out, want_map):
    """Particle i's mirror ghost in each wall it is within reach of and projects on; (how many, bit mask of
    those walls) (bit w set: mirrored in wall w; scenes have at most 64 walls)."""
    x, y, u, v, rho, vol = fluid
    origin, tang, nrm, length, wvel, wacc, cc_point, cc_walls = walls
    rho0, c0, gamma, linear = eos
    count = 0
    xi = x[i]
    yi = y[i]
    mirrored = 0
    for w in range(origin.shape[0]):
        d = (xi - origin[w, 0]) * nrm[w, 0] + (yi - origin[w, 1]) * nrm[w, 1]
        if not (0.0 <= d < radius and _on_segment(xi, yi, origin[w, 0], origin[w, 1], tang[w, 0], tang[w, 1],
                                                  length[w])):
            continue
        mirrored |= 1 << w
        if fill:
            k = out_at + count
            nx = nrm[w, 0]
            ny = nrm[w, 1]
            un = (u[i] - wvel[w, 0]) * nx + (v[i] - wvel[w, 1]) * ny
            fx = gx - wacc[w, 0]
            fy = gy - wacc[w, 1]
            _write_ghost(out, k, xi - 2.0 * d * nx, yi - 2.0 * d * ny, u[i] - 2.0 * un * nx, v[i] - 2.0 * un * ny,
                         hydrostatic_density(rho[i], -2.0 * d * (fx * nx + fy * ny), rho0, c0, gamma, linear),
                         vol[i], i, _mirror_tag(xi, yi, w, cc_point, cc_walls, radius))
            if want_map:
                _mirror_map(out[8], k, nx, ny, rho[i], fx, fy, rho0, c0, gamma, linear)
        count += 1
    return count, mirrored


@nb.njit(cache=True, inline="always")
def _mirror_map(omap, k, nx, ny, rho_i, fx, fy, rho0, c0, gamma, linear):
    """Gradient map of a mirror in a wall of normal n, body force (fx, fy) relative to the wall:
    grad_g = R grad_i + b, R the reflection, b from the hydrostatic density's normal gradient."""
    c = sound_speed(rho_i, rho0, c0, gamma, linear)
    g = 2.0 * rho_i * (fx * nx + fy * ny) / (c * c)
    omap[k, 0] = 1.0 - 2.0 * nx * nx
    omap[k, 1] = -2.0 * nx * ny
    omap[k, 2] = -2.0 * nx * ny
    omap[k, 3] = 1.0 - 2.0 * ny * ny
    omap[k, 4] = g * nx
    omap[k, 5] = g * ny


@nb.njit(cache=True, inline="always")
def _emit_concave_corners(i, fill, out_at, count, mirrored, fluid, walls, gx, gy, eos, out, want_map):
    """Concave corners: for each pair of walls particle i mirrors in (bits of ``mirrored``), the mirror of the
    mirror, kept where it lies behind both walls; the ghost count so far, ``count``, updated."""
    x, y, u, v, rho, vol = fluid
    origin, tang, nrm, length, wvel, wacc, cc_point, cc_walls = walls
    rho0, c0, gamma, linear = eos
    nw = origin.shape[0]
    xi = x[i]
    yi = y[i]
    for a in range(nw):
        if not (mirrored >> a) & 1:
            continue
        for b in range(a + 1, nw):
            if not (mirrored >> b) & 1:
                continue
            da = (xi - origin[a, 0]) * nrm[a, 0] + (yi - origin[a, 1]) * nrm[a, 1]
            xa = xi - 2.0 * da * nrm[a, 0]
            ya = yi - 2.0 * da * nrm[a, 1]
            db = (xa - origin[b, 0]) * nrm[b, 0] + (ya - origin[b, 1]) * nrm[b, 1]
            xab = xa - 2.0 * db * nrm[b, 0]
            yab = ya - 2.0 * db * nrm[b, 1]
            behind_a = (xab - origin[a, 0]) * nrm[a, 0] + (yab - origin[a, 1]) * nrm[a, 1] < 0.0
            behind_b = (xab - origin[b, 0]) * nrm[b, 0] + (yab - origin[b, 1]) * nrm[b, 1] < 0.0
            if not (behind_a and behind_b):
                continue
            if fill:
                k = out_at + count
                una = (u[i] - wvel[a, 0]) * nrm[a, 0] + (v[i] - wvel[a, 1]) * nrm[a, 1]
                ua = u[i] - 2.0 * una * nrm[a, 0]
                va = v[i] - 2.0 * una * nrm[a, 1]
                unb = (ua - wvel[b, 0]) * nrm[b, 0] + (va - wvel[b, 1]) * nrm[b, 1]
                phia = (gx - wacc[a, 0]) * (xa - xi) + (gy - wacc[a, 1]) * (ya - yi)
                phib = (gx - wacc[b, 0]) * (xab - xa) + (gy - wacc[b, 1]) * (yab - ya)
                rhoa = hydrostatic_density(rho[i], phia, rho0, c0, gamma, linear)
                _write_ghost(out, k, xab, yab, ua - 2.0 * unb * nrm[b, 0], va - 2.0 * unb * nrm[b, 1],
                             hydrostatic_density(rhoa, phib, rho0, c0, gamma, linear), vol[i], i, -1)
                if want_map:
                    _compose_maps(out[8], k, nrm[a, 0], nrm[a, 1], nrm[b, 0], nrm[b, 1], rho[i], rhoa,
                                  gx - wacc[a, 0], gy - wacc[a, 1], gx - wacc[b, 0], gy - wacc[b, 1],
                                  rho0, c0, gamma, linear)
            count += 1
    return count


@nb.njit(cache=True, inline="always")
def _emit_convex_corners(i, fill, out_at, count, fluid, walls, radius, gx, gy, eos, out, want_map):
    """Convex corners: a point ghost through the corner for a particle within reach of it that projects on
    neither of its walls; the ghost count so far, ``count``, updated."""
    x, y, u, v, rho, vol = fluid
    origin, tang, nrm, length, wvel, wacc, cc_point, cc_walls = walls
    rho0, c0, gamma, linear = eos
    xi = x[i]
    yi = y[i]
    for k in range(cc_walls.shape[0]):
        cx = cc_point[k, 0]
        cy = cc_point[k, 1]
        if (xi - cx) ** 2 + (yi - cy) ** 2 >= radius * radius:
            continue
        wa = cc_walls[k, 0]
        wb = cc_walls[k, 1]
        if _on_segment(xi, yi, origin[wa, 0], origin[wa, 1], tang[wa, 0], tang[wa, 1], length[wa]):
            continue
        if _on_segment(xi, yi, origin[wb, 0], origin[wb, 1], tang[wb, 0], tang[wb, 1], length[wb]):
            continue
        if fill:
            m = out_at + count
            px = 2.0 * cx - xi
            py = 2.0 * cy - yi
            _write_ghost(out, m, px, py, -u[i], -v[i],
                         hydrostatic_density(rho[i], gx * (px - xi) + gy * (py - yi), rho0, c0, gamma, linear),
                         vol[i], i, 3 * k + 2)
            if want_map:
                _point_map(out[8], m, rho[i], gx, gy, rho0, c0, gamma, linear)
        count += 1
    return count


@nb.njit(cache=True, inline="always")
def _point_map(omap, k, rho_i, gx, gy, rho0, c0, gamma, linear):
    """Gradient map of a point ghost through a convex corner: grad_g = -grad_i + b."""
    c = sound_speed(rho_i, rho0, c0, gamma, linear)
    omap[k, 0] = -1.0
    omap[k, 1] = 0.0
    omap[k, 2] = 0.0
    omap[k, 3] = -1.0
    omap[k, 4] = 2.0 * rho_i * gx / (c * c)
    omap[k, 5] = 2.0 * rho_i * gy / (c * c)


@nb.njit(cache=True, inline="always")
def mapped_gradient(gmap, k, ax, ay):
    """The density gradient of ghost k from its source's (ax, ay) through its gradient map: M grad + b."""
    return gmap[k, 0] * ax + gmap[k, 1] * ay + gmap[k, 4], gmap[k, 2] * ax + gmap[k, 3] * ay + gmap[k, 5]


@nb.njit(cache=True, inline="always")
def _compose_maps(omap, k, nax, nay, nbx, nby, rho_i, rho_a, fax, fay, fbx, fby, rho0, c0, gamma, linear):
    """Gradient map of a double mirror: grad_g = R_b (R_a grad_i + b_a) + b_b."""
    ca = sound_speed(rho_i, rho0, c0, gamma, linear)
    cb = sound_speed(rho_a, rho0, c0, gamma, linear)
    ga = 2.0 * rho_i * (fax * nax + fay * nay) / (ca * ca)
    gb = 2.0 * rho_a * (fbx * nbx + fby * nby) / (cb * cb)
    ra00 = 1.0 - 2.0 * nax * nax
    ra01 = -2.0 * nax * nay
    ra11 = 1.0 - 2.0 * nay * nay
    rb00 = 1.0 - 2.0 * nbx * nbx
    rb01 = -2.0 * nbx * nby
    rb11 = 1.0 - 2.0 * nby * nby
    omap[k, 0] = rb00 * ra00 + rb01 * ra01
    omap[k, 1] = rb00 * ra01 + rb01 * ra11
    omap[k, 2] = rb01 * ra00 + rb11 * ra01
    omap[k, 3] = rb01 * ra01 + rb11 * ra11
    bax = ga * nax
    bay = ga * nay
    omap[k, 4] = rb00 * bax + rb01 * bay + gb * nbx
    omap[k, 5] = rb01 * bax + rb11 * bay + gb * nby


@nb.njit(cache=True, inline="always")
def _ghost_arrays(count, want_map):
    """Uninitialised ghost arrays for ``count`` ghosts, ``emit_ghosts``' ``out``: the fields of a ``records.Ghosts``,
    the map empty unless wanted. A plain tuple: built here as the record, its map's shape confused numba's
    parallel array analysis (IndexError in generate_ghosts' compilation)."""
    return (np.empty(count), np.empty(count), np.empty(count), np.empty(count), np.empty(count), np.empty(count),
            np.empty(count, np.int64), np.empty(count, np.int64), np.empty((count if want_map else 0, 6)))


@nb.njit(cache=True, parallel=True)
def generate_ghosts(fluid, walls, emission, phase, concave, want_map):
    """All ghosts (``records.Ghosts``) of all fluid particles (``records.Fluid``) at the ``walls``
    (``records.Walls``), in fluid-particle order.

    ``phase`` holds the particles' phase (None: one phase); the gradient maps are only filled when ``want_map``
    (delta-SPH needs them). Both passes are parallel over the particles: each writes only its own slots (from
    the serial prefix sum of the counts), so the ghosts come out in the same order, bit for bit, whatever the
    thread count.
    """
    x = fluid.x
    y = fluid.y
    origin = walls.origin
    nrm = walls.normal
    cc_point = walls.cc_point
    radius, gx, gy, table = emission
    n = x.size
    offsets = np.zeros(n + 1, np.int64)
    no_output = _ghost_arrays(0, False)   # the counting pass writes nothing
    for i in nb.prange(n):
        # most particles are in the bulk: a cheap necessary test (scalars, see crossed_distance) spares them emit_ghosts
        near = False
        for w in range(origin.shape[0]):
            near = near or within_reach(x[i], y[i], origin[w, 0], origin[w, 1], nrm[w, 0], nrm[w, 1], radius)
        for k in range(cc_point.shape[0]):
            near = near or (x[i] - cc_point[k, 0]) ** 2 + (y[i] - cc_point[k, 1]) ** 2 < radius * radius
        if not near:
            continue   # offsets[i + 1] stays 0
        offsets[i + 1] = emit_ghosts(i, False, 0, fluid, walls, radius, gx, gy, table, phase, concave, no_output, False)
    for i in range(n):
        offsets[i + 1] += offsets[i]
    out = _ghost_arrays(offsets[n], want_map)
    for i in nb.prange(n):
        if offsets[i + 1] > offsets[i]:
            emit_ghosts(i, True, offsets[i], fluid, walls, radius, gx, gy, table, phase, concave, out, want_map)
    return Ghosts(*out)


@nb.njit(cache=True, inline="always")
def zone_tag(xi, yi, origin, tang, length, cc_point, cc_walls, radius):
    """Zone of a fluid particle near a convex corner (corner*3 + 0|1|2), -1 elsewhere (visibility rule)."""
    reach2 = 9.0 * radius * radius  # ghosts tagged within 2 radii of the corner reach fluid within 3
    for k in range(cc_walls.shape[0]):
        dx = xi - cc_point[k, 0]
        dy = yi - cc_point[k, 1]
        if dx * dx + dy * dy >= reach2:
            continue
        wa = cc_walls[k, 0]
        wb = cc_walls[k, 1]
        if _on_segment(xi, yi, origin[wa, 0], origin[wa, 1], tang[wa, 0], tang[wa, 1], length[wa]):
            return 3 * k
        if _on_segment(xi, yi, origin[wb, 0], origin[wb, 1], tang[wb, 0], tang[wb, 1], length[wb]):
            return 3 * k + 1
        return 3 * k + 2
    return -1


@nb.njit(cache=True)
def convex_zone_tags(x, y, origin, tang, length, cc_point, cc_walls, radius):
    """``zone_tag`` of every fluid particle."""
    tags = np.empty(x.size, np.int64)
    for i in range(x.size):
        tags[i] = zone_tag(x[i], y[i], origin, tang, length, cc_point, cc_walls, radius)
    return tags


# The crossing point may lie this fraction of the segment's length beyond either end: at a corner's apex the
# interpolated point's round-off must not put it off both walls.
_CROSSING_SLACK = 1e-9


@nb.njit(cache=True, inline="always")
def crossed_distance(x0, y0, x1, y1, o0x, o0y, o1x, o1y, tx, ty, nx, ny, length):
    """Signed distance now if a particle went from (x0, y0) in front of a wall (origin o0 then) to (x1, y1)
    behind it (origin o1 now) through the segment; else +inf.

    Through the segment: where the straight path meets the wall's line (the wall moved linearly over the step),
    not where the particle ends. A path through a concave corner (a beach meeting a wall) can end behind both
    walls' lines and beside both segments, so the end point alone would miss it.

    Scalars only: numba passes arrays to a helper with reference counting, which cost more than the test
    itself in these per-particle scans (measured: 15 times slower).
    """
    d0 = (x0 - o0x) * nx + (y0 - o0y) * ny
    d1 = (x1 - o1x) * nx + (y1 - o1y) * ny
    if d0 >= 0.0 and d1 < 0.0:
        f = d0 / (d0 - d1)   # the fraction of the step at which the path meets the line, in [0, 1)
        along = ((x0 + f * (x1 - x0)) - (o0x + f * (o1x - o0x))) * tx \
            + ((y0 + f * (y1 - y0)) - (o0y + f * (o1y - o0y))) * ty
        slack = _CROSSING_SLACK * length
        if -slack <= along <= length + slack:
            return d1
    return math.inf


@nb.njit(cache=True, inline="always")
def mirrored_in_front(x, y, u, v, d, nx, ny, wvx, wvy):
    """A particle d (< 0) behind a wall of normal n mirrored in front of it, its normal velocity relative to
    the wall (velocity wv) reversed if it still moves into it: ``reflect_shallow_crossings``' step, which the
    CUDA kernel shares. Scalars, as ``crossed_distance``."""
    x -= 2.0 * d * nx
    y -= 2.0 * d * ny
    un = (u - wvx) * nx + (v - wvy) * ny
    if un < 0.0:
        u -= 2.0 * un * nx
        v -= 2.0 * un * ny
    return x, y, u, v


@nb.njit(cache=True, parallel=True)
def _crossers(previous, state, origin0, walls, tolerance):
    """The particles (in increasing order) that went from in front of a wall to more than ``tolerance``
    behind it, found in parallel: the serial checks below then visit only these, in the same order."""
    x0 = previous[0]
    y0 = previous[1]
    x1 = state[0]
    y1 = state[1]
    origin1, tang, nrm, length = walls.origin, walls.tangent, walls.normal, walls.length
    n = x1.size
    crossed = np.zeros(n, np.bool_)
    for i in nb.prange(n):
        for w in range(origin1.shape[0]):
            d = crossed_distance(x0[i], y0[i], x1[i], y1[i], origin0[w, 0], origin0[w, 1], origin1[w, 0], origin1[w, 1],
                         tang[w, 0], tang[w, 1], nrm[w, 0], nrm[w, 1], length[w])
            if d < -tolerance:
                crossed[i] = True
                break
    return np.nonzero(crossed)[0]


@nb.njit(cache=True)
def first_wall_crossing(previous, state, origin0, walls, tolerance):
    """(particle, wall) of the first particle that went from in front of a wall (rows x, y of ``previous``,
    the walls' origins ``origin0``) to more than ``tolerance`` behind it (rows x, y of ``state``, at the
    ``records.Walls`` ``walls``), through the segment; (-1, -1) if none.

    Comparing the two states, not the new one alone, keeps fluid that merely lies beyond a wall's line
    (above a submerged plate, on the far side of a baffle) from counting as a crossing.
    """
    x0 = previous[0]
    y0 = previous[1]
    x1 = state[0]
    y1 = state[1]
    origin1, tang, nrm, length = walls.origin, walls.tangent, walls.normal, walls.length
    for i in _crossers(previous, state, origin0, walls, tolerance):
        for w in range(origin1.shape[0]):
            d = crossed_distance(x0[i], y0[i], x1[i], y1[i], origin0[w, 0], origin0[w, 1], origin1[w, 0], origin1[w, 1],
                         tang[w, 0], tang[w, 1], nrm[w, 0], nrm[w, 1], length[w])
            if d < -tolerance:
                return i, w
    return -1, -1


@nb.njit(cache=True)
def reflect_shallow_crossings(previous, state, origin0, walls, depth, mass, gravity):
    """Mirror back into the fluid any particle of ``state`` (rows x, y, u, v, written in place; ``walls`` a
    ``records.Walls``) that crossed a wall since ``previous`` (rows x, y; the walls' origins ``origin0``) and
    is less than ``depth`` behind it; returns how many, and the kinetic plus potential energy (J/m) the
    reflections gave the fluid under ``gravity`` (gx, gy) (nonzero at a moving wall) for the energy budget.

    Mirror ghosts exert no normal force on a particle that reaches the wall itself (the pair gradient
    vanishes with the distance), so a lone particle (a dam-break toe) can graze through. Reflecting it,
    position and normal velocity relative to the wall, is elastic; a deeper crossing is left to the monitor.
    """
    x0 = previous[0]
    y0 = previous[1]
    x = state[0]
    y = state[1]
    u = state[2]
    v = state[3]
    origin, tang, nrm, length, wvel = walls.origin, walls.tangent, walls.normal, walls.length, walls.velocity
    gx = gravity[0]
    gy = gravity[1]
    count = 0
    energy = 0.0
    # only particles that crossed some wall can be reflected (a reflection moves only the particle itself):
    # found in parallel, then reflected in order, so the energy sums in the serial order
    for i in _crossers(previous, state, origin0, walls, 0.0):
        # a mirror image off one wall of a concave corner can lie behind the other: sweep the walls again
        # until the path from state 0 crosses none (a sweep per wall at most)
        for _ in range(origin.shape[0]):
            reflected = False
            for w in range(origin.shape[0]):
                d = crossed_distance(x0[i], y0[i], x[i], y[i], origin0[w, 0], origin0[w, 1], origin[w, 0], origin[w, 1],
                             tang[w, 0], tang[w, 1], nrm[w, 0], nrm[w, 1], length[w])
                if -depth < d < 0.0:  # d is +inf unless the particle crossed
                    before = 0.5 * (u[i] * u[i] + v[i] * v[i]) - (gx * x[i] + gy * y[i])
                    x[i], y[i], u[i], v[i] = mirrored_in_front(x[i], y[i], u[i], v[i], d, nrm[w, 0], nrm[w, 1],
                                                       wvel[w, 0], wvel[w, 1])
                    energy += mass[i] * (0.5 * (u[i] * u[i] + v[i] * v[i]) - (gx * x[i] + gy * y[i]) - before)
                    count += 1
                    reflected = True
            if not reflected:
                break
    return count, energy
