"""Rising air bubble in water (thesis 5.4, after Colagrossi & Landrini 2003 and Grenier et al. 2009).

A circular bubble of radius R in water at rest, in a closed tank 6R wide and 10R high, the bubble's centre on
the vertical axis x = 3R, 2R above the bottom (the thesis draws the set-up, Fig. 5.4, without coordinates; 2R
is Grenier et al.'s and Sussman et al.'s placement). Sound speeds as Grenier et al.: c_air = 198 sqrt(g R),
c_w = 14 sqrt(g R): with equal P0 they mean rho_air = rho_w (1.4 / 7) (c_w / c_air)^2 = 1.0 kg/m^3, the density
used here. The particles start at the hydrostatic densities of their phase and depth.

There is no digitised reference interface: the thesis compares shapes with Grenier et al. and Sussman et al.
in figures without numbers. Scored instead, from the air particles (the bubble = the connected sets of air
particles, links shorter than 1.5 dx, that hold at least a tenth of the air: late in the rise the bubble
splits into two symmetric lobes):
- the start: an inviscid circular cylinder released from rest accelerates at a0 = g (rho_w - rho_a) /
  (rho_a + C_m rho_w), C_m = 1 (potential flow, unbounded fluid); the bottom 1R below the bubble and the walls
  2R beside it raise C_m, by 10-25 % for a cylinder at these distances (image-method estimates), hence the bar;
- its area against the adiabatic expansion of its air: A(t) / A(0) = rho(p(y_c(0))) / rho(p(y_c(t))), the
  air's EOS at the hydrostatic pressure of the centroid (the bubble expands as it rises);
- the fraction of air particles outside the bubble (the scattering the thesis shows without cohesion);
- the symmetry about x = 3R: the centroid's offset and the mean distance from each bubble particle to the
  nearest mirror image of another, in dx;
- the rise of the centroid (reported: past the start no reference exists), with its velocity and area in the
  probes' time series.
The shapes are plotted at t sqrt(g/R) = 1, 2, 3, 4 (the thesis's six instants are not printed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sphbench.evaluation.falsify import NullPrediction, synthetic_result
from sphbench.run.probes import Probe
from sphbench.run.result import Series
from sphbench.core.scene import Particles, Scene
from sphbench.core.scheme import Scheme
from sphbench.core.walls import box_walls
from .base import G, Case, CaseError, Column, MetricSpec, Parameter, particles_input, probe_input, snapshot_times
from . import chaotic
from .blocks import WATER_DENSITY, WATER_GAMMA, lattice
from .twophase import (AIR, WATER, GAMMA_AIR, air_water_phases, describe_sound_speeds, rest_densities,
                       shared_scheme_parameters, two_phase_parameters)

WIDTH, HEIGHT, CENTRE_HEIGHT = 6.0, 10.0, 2.0      # in R
SHAPE_TIMES = (1.0, 2.0, 3.0, 4.0)   # t sqrt(g/R) of the shape plots (the thesis's six instants are not printed)
LINK = 1.5                                          # dx: air particles closer than this belong together
MAJOR = 0.1                                         # a connected set of air holding this share is bubble
START_WINDOW = 0.6                                  # t sqrt(g/R) of the initial-acceleration fit


# equal background pressures with Grenier et al.'s sound speeds: rho_air = rho_w (gamma_a / gamma_w) (c_w / c_a)^2
AIR_DENSITY = round(WATER_DENSITY * (GAMMA_AIR / WATER_GAMMA) * (14.0 / 198.0) ** 2, 4)   # 0.9999 kg/m^3


def _bubble_parameters():
    params = (
        Parameter("radius", 1.0, "m", "bubble radius R", low=0.0, high=100.0),
        Parameter("c_water_factor", 14.0, "", "c_w / sqrt(g R) (Grenier et al.: 14)", low=1.0, high=1000.0),
        *two_phase_parameters(air_density=AIR_DENSITY, top="closed"),
        *shared_scheme_parameters(dx=0.1, cfl=1.0, t_end=1.0),
    )
    return params


def bubble_particles(x, y, phase, dx):
    """Indices of the air particles in the bubble: the sets connected by links < LINK dx that hold at least
    MAJOR of the air (the bubble splits into two symmetric halves late in the rise: both count)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    from sphbench.core.neighbours import CellList

    air = np.nonzero(phase == AIR)[0]
    if air.size == 0:
        return air
    cells = CellList(x[air], y[air], LINK * dx)
    pairs = cells.pairs(LINK * dx)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(air.size, air.size))
    _, labels = connected_components(graph, directed=False)
    sizes = np.bincount(labels)
    major = sizes >= MAJOR * air.size
    return air[major[labels]]


@dataclass
class BubbleProbe(Probe):
    """The bubble's centroid (x, y), its mean vertical velocity, its area and the fraction of air outside it."""

    name: str
    dx: float
    unit: str = "m, m/s, m^2"

    @property
    def columns(self):
        return ["centroid_x", "centroid_y", "rise_velocity", "area", "outside_fraction"]

    def evaluate(self, ctx):
        x, y, u, v, rho = ctx.state
        phase = ctx.phase
        mass = ctx.mass
        inside = bubble_particles(x, y, phase, self.dx)
        m = mass[inside]
        total = m.sum()
        n_air = int((phase == AIR).sum())
        return np.array([float(m @ x[inside] / total), float(m @ y[inside] / total), float(m @ v[inside] / total),
                         float((m / rho[inside]).sum()), 1.0 - inside.size / max(n_air, 1)])


START_SOURCE = ("derivation: the potential-flow start of a circular cylinder in unbounded fluid (C_m = 1); the "
                "bottom 1R below and the walls 2R beside the bubble raise C_m by 10-25 % (image-method "
                "estimates), a / a0 >= 0.8, and over the fit's window (t sqrt(g/R) <= 0.6, a rise of 0.18 R) "
                "the bubble's motion and deformation change its added mass at the relative order of that "
                "rise, 0.1: 0.2 + 0.1")

AREA_SOURCE = ("derivation, with cohesion: the bubble's area is the volume of its detected air particles, whose "
               "mass is exact but for the air outside (allowed one particle row around half the perimeter, dx / "
               "(2 R), as outside_fraction), and whose density departs from the adiabatic one at the "
               "centroid's hydrostatic pressure only by the dynamic pressure rho_w U^2 / 2 and the interface's "
               "cushion rho_w g eps / (2 sqrt(pi)), each < 0.5 % of gamma P_abs at ci: dx / (2 R) + 0.01. "
               "Over ci's rise (about 1 R) the adiabatic expansion itself is a few per cent, so the bar checks "
               "that the air keeps its mass and volume, not its expansion. Without cohesion reported, no bar: "
               "the scattered air leaves the detected bubble (the plain model's result, no reference)")

TOLERANCES = {"start": 0.3}


class BubbleCase(Case, name="bubble"):
    summary = "rising air bubble in water, with and without cohesion (no digitised reference interface)"
    reference = "potential-flow start (added mass), adiabatic expansion of the air, symmetry"
    parameters = _bubble_parameters()
    ladders = {
        "ci": [{"dx": 0.2}, {"dx": 0.1}],
        "default": [{"dx": 0.1}, {"dx": 0.05}],
        # thesis: dx/R = 0.05, dt = 1e-4 s, t sqrt(g/R) up to 4
        "paper": [{"dx": 0.05, "dt": 1e-4, "t_end": 4.0 / math.sqrt(G)}],
    }
    metrics = (
        MetricSpec("start_acceleration", "", "initial centroid acceleration / potential-flow a0 - 1",
                   tolerance=TOLERANCES["start"], source=START_SOURCE, expected_order=None,
                   order_source="no order expected: the bar is the potential-flow start's model error "
                                "(confinement, window), which refinement does not remove"),
        MetricSpec("area_error", "", "|A / A_adiabatic - 1| of the bubble at t_end",
                   tolerance=lambda p: row_share(p) + 0.01 if p["interface"] == "cohesion" else None,
                   source=AREA_SOURCE, expected_order=None,
                   order_source="no order expected: the area counts the detected bubble, whose losses are "
                                "the interface model's, not a discretisation error"),
        MetricSpec("outside_fraction", "", "air particles outside the bubble at t_end",
                   tolerance=lambda p: row_share(p) if p["interface"] == "cohesion" else None,
                   source="with cohesion: the thesis (Figs. 5.5-5.6) and Grenier et al. (2009) show a bubble "
                          "with no detached air; the bar allows the air of one particle row around half "
                          "the perimeter, pi R dx / (pi R^2) / 2 = dx / (2 R) (0.05 at dx = 0.1 R). Without "
                          "cohesion reported, no bar: the air scatters into the water (the thesis's own "
                          "result for the plain model), by an amount no reference gives",
                   expected_order=None, order_source="no order expected: scattering is a model error of the "
                                                     "interface treatment"),
        MetricSpec("centroid_offset", "", "|x_c - 3R| / R at t_end",
                   tolerance=lambda p: row_share(p),
                   source="derivation: set-up and scheme are symmetric about x = 3R, so the centroid stays "
                          "on the axis up to round-off amplified by the interface's instability; the bar "
                          "is the offset of the whole bubble moved by half a lattice cell, dx / (2 R)",
                   expected_order=None, order_source="no order expected: the reference is exactly zero "
                                                     "(symmetry); the error is amplified round-off",
                   chaotic=chaotic.bubble_centroid, chaotic_source=chaotic.BUBBLE_CENTROID),
        MetricSpec("mirror_distance", "", "mean distance to the nearest mirrored bubble particle / dx",
                   source="zero on the symmetric lattice, but the particles' "
                          "disorder puts a mirror image between lattice sites at a distance no derivation "
                          "bounds once the lattice has been stirred; the centroid's offset is the barred "
                          "symmetry check"),
        MetricSpec("rise", "", "(y_c(t_end) - y_c(0)) / R",
                   source="past the potential-flow start (barred as start_acceleration "
                          "over t sqrt(g/R) <= 0.6) no reference rise exists: the thesis and Grenier et al. "
                          "show shapes without printed positions"),
    )

    def phases(self, params):
        c_w = params["c_water_factor"] * math.sqrt(G * params["radius"])
        return air_water_phases(c_w, params)

    def check(self, params):
        n = params["radius"] / params["dx"]
        if abs(n - round(n)) > 1e-6 * n or round(n) < 3:
            raise CaseError(f"parameter 'dx' must divide the radius into at least 3 whole spacings, got "
                            f"{params['dx']:g} m for R = {params['radius']:g} m")

    def rest_pressure(self, params, y):
        """Hydrostatic pressure of the water column (air weight neglected inside the bubble: 1e-4 of it)."""
        R = params["radius"]
        top = HEIGHT * R
        return WATER_DENSITY * G * (top - y)

    def own_probe_interval(self, params):
        return 0.02 * math.sqrt(params["radius"] / G)   # 0.02 of the time scale sqrt(R / g)

    def build(self, params):
        R, dx = params["radius"], params["dx"]
        phases = self.phases(params)
        x, y = lattice(0.0, WIDTH * R, 0.0, HEIGHT * R, dx)
        cx, cy = 0.5 * WIDTH * R, CENTRE_HEIGHT * R
        phase = np.where(np.hypot(x - cx, y - cy) < R, AIR, WATER)
        rho = rest_densities(self.rest_pressure(params, y), phase, phases)
        particles = Particles(x, y, np.zeros(x.size), np.zeros(x.size), rho, rho * dx * dx, phase)
        closed = params["top"] == "closed"
        walls = box_walls(0.0, WIDTH * R, 0.0, HEIGHT * R if closed else 2.0 * HEIGHT * R, top=closed)
        t_scale = math.sqrt(R / G)
        shots = tuple(t * t_scale for t in SHAPE_TIMES if t * t_scale <= params["t_end"] + 1e-12)
        shots = tuple(sorted(set(shots + snapshot_times(params))))
        return Scene(name=self.name, particles=particles, eos=phases[0].eos, dx=dx, t_end=params["t_end"],
                     domain=(-R, (WIDTH + 1.0) * R, -R, 2.5 * HEIGHT * R), walls=walls, gravity=(0.0, -G),
                     scheme=Scheme.from_parameters(params), probes=[BubbleProbe("bubble", dx)],
                     snapshot_times=shots, output_interval=self.probe_interval(params), phases=phases,
                     metadata={"case": self.name, **describe_sound_speeds(phases),
                               "bubble_centre": [cx, cy], "time_scale": t_scale})

    def potential_flow_acceleration(self, params):
        water, air = self.phases(params)
        rw, ra = water.eos.rho0, air.eos.rho0
        return G * (rw - ra) / (ra + rw)

    def adiabatic_area_ratio(self, params, y0, y1):
        """A(y1) / A(y0) of the air at the hydrostatic pressures of the two centroid heights."""
        _, air = self.phases(params)
        p = self.rest_pressure(params, np.array([y0, y1]))
        rho = air.eos.density(p)
        return float(rho[0] / rho[1])

    def start_acceleration(self, result):
        """Least-squares a of y_c(t) = y0 + a t^2 / 2 over t sqrt(g/R) <= START_WINDOW."""
        series = result.probes["bubble"]
        t = series.time
        y = series.column("centroid_y")
        keep = t <= START_WINDOW * math.sqrt(result.parameters["radius"] / G) + 1e-12
        a = np.linalg.lstsq(np.column_stack((np.ones(keep.sum()), 0.5 * t[keep] ** 2)), y[keep], rcond=None)[0]
        return float(a[1])

    def inputs(self, params):
        return (
            probe_input("bubble", (Column("centroid_x", "m"), Column("centroid_y", "m"),
                                   Column("rise_velocity", "m/s", required=False), Column("area", "m^2"),
                                   Column("outside_fraction", "")),
                        ("start_acceleration", "area_error", "outside_fraction", "centroid_offset", "rise"),
                        "from t = 0, every 0.02 sqrt(R/g) or finer: the start acceleration is fitted over t "
                        "sqrt(g/R) <= 0.6; the first and last samples give the area ratio, offset and rise",
                        "the bubble (the connected sets of air particles, links < 1.5 dx, holding >= 10 % of "
                        "the air): centroid, mean vertical velocity, area (its particles' volume m / rho) and the "
                        "fraction of air particles outside it", series_unit="m, m/s, m^2",
                        every=0.02 * math.sqrt(params["radius"] / G), span=(0.0, params["t_end"])),
            particles_input("final_state", ("x", "y", "phase"), ("mirror_distance",), "the particles at t_end",
                            "phase 0 water, 1 air"),
        )

    def score(self, result):
        params = result.parameters
        R, dx = params["radius"], params["dx"]
        series = result.probes["bubble"]
        fin = result.final_state
        a0 = self.potential_flow_acceleration(params)
        a = self.start_acceleration(result)
        yc = series.column("centroid_y")
        area = series.column("area")
        expected = self.adiabatic_area_ratio(params, yc[0], yc[-1])
        area_err = abs(area[-1] / area[0] / expected - 1.0)
        outside = float(series.column("outside_fraction")[-1])
        offset = abs(float(series.column("centroid_x")[-1]) - 0.5 * WIDTH * R) / R
        inside = bubble_particles(fin["x"], fin["y"], fin["phase"], dx)
        mirror = _mirror_distance(fin["x"][inside], fin["y"][inside], 0.5 * WIDTH * R) / dx
        rise = float(yc[-1] - yc[0]) / R
        return [
            self.metric("start_acceleration", params, a, a0, abs(a / a0 - 1.0), unit="m/s^2",
                        description="initial centroid acceleration against the potential-flow start g (rho_w - "
                                    "rho_a) / (rho_a + rho_w), fitted over t sqrt(g/R) <= 0.6"),
            self.metric("area_error", params, float(area[-1] / area[0]), expected, area_err,
                        description="bubble area ratio A(t_end)/A(0) against the air's adiabatic expansion"),
            self.metric("outside_fraction", params, outside, 0.0, outside,
                        description="fraction of air particles outside the bubble at t_end (scattering)"),
            self.metric("centroid_offset", params, offset, 0.0, offset, description="|x_c - 3R| / R at t_end"),
            self.metric("mirror_distance", params, mirror, 0.0, mirror,
                        description="mean distance from each bubble particle to the nearest mirror image / dx"),
            self.metric("rise", params, rise, None, math.nan,
                        description="rise of the bubble's centroid over the run / R (reported, no reference)"),
        ]

    # ------------------------------------------------------------------------------------ falsification
    def _synthetic(self, params, accel=None, offset=0.0, area_ratio=None, outside=0.0):
        """A result holding what ``score`` reads: the probe's series of a centroid on the axis (shifted by
        ``offset`` R) rising as y0 + a t^2 / 2 over the start window (``accel``, the potential-flow a0 by
        default) and at the window's speed after it, the area at ``area_ratio`` times the adiabatic one at
        t_end (linear in time), the ``outside`` fraction at t_end, and the initial disc at the final centroid."""
        R, dx = params["radius"], params["dx"]
        scene = self.build(params)
        p = scene.particles
        air = p.phase == AIR
        a = self.potential_flow_acceleration(params) if accel is None else accel
        t = np.arange(0.0, params["t_end"] + 1e-12, 0.02 * math.sqrt(R / G))
        tw = START_WINDOW * math.sqrt(R / G)
        y0 = CENTRE_HEIGHT * R
        yc = np.where(t <= tw, y0 + 0.5 * a * t ** 2, y0 + 0.5 * a * tw ** 2 + a * tw * (t - tw))
        vc = np.where(t <= tw, a * t, a * tw)
        xc = np.full(t.size, 0.5 * WIDTH * R + offset * R)
        a_0 = float((p.mass[air] / p.rho[air]).sum())
        ratio = self.adiabatic_area_ratio(params, yc[0], yc[-1]) if area_ratio is None else area_ratio
        area = a_0 * (1.0 + (ratio - 1.0) * t / t[-1])
        out = outside * t / t[-1]
        probes = {"bubble": Series("bubble", t, np.column_stack((xc, yc, vc, area, out)),
                                   columns=BubbleProbe("bubble", dx).columns, unit="m, m/s, m^2")}
        final = {"x": p.x + np.where(air, offset * R, 0.0), "y": p.y + np.where(air, yc[-1] - y0, 0.0),
                 "u": np.zeros(p.count), "v": np.where(air, vc[-1], 0.0), "rho": p.rho.copy(),
                 "mass": p.mass.copy(), "phase": p.phase.copy()}
        return synthetic_result(self, params, probes=probes, final_state=final, t_reached=params["t_end"])

    def null_predictions(self, params):
        a0 = self.potential_flow_acceleration(params)
        start = ("start_acceleration",)
        nulls = [
            NullPrediction("bubble at rest (zero acceleration)", self._synthetic(params, accel=0.0), start),
            NullPrediction("bubble sinking at a0", self._synthetic(params, accel=-a0), start),
            NullPrediction("acceleration scaled 0.5", self._synthetic(params, accel=0.5 * a0), start),
            NullPrediction("acceleration scaled 2", self._synthetic(params, accel=2.0 * a0), start),
            # a zero reference (symmetry): offsets at the bubble's own scale, its radius
            NullPrediction("centroid off the axis by R / 2", self._synthetic(params, offset=0.5), ("centroid_offset",)),
            NullPrediction("centroid off the axis by R", self._synthetic(params, offset=1.0), ("centroid_offset",)),
            NullPrediction("bubble against the wall (off by 2R)", self._synthetic(params, offset=2.0),
                           ("centroid_offset",)),
        ]
        if params["interface"] == "cohesion":
            area, outside = ("area_error",), ("outside_fraction",)
            nulls += [
                NullPrediction("area halved", self._synthetic(params, area_ratio=0.5), area),
                NullPrediction("area doubled", self._synthetic(params, area_ratio=2.0), area),
                NullPrediction("bubble collapsed to a tenth", self._synthetic(params, area_ratio=0.1), area),
                # a zero reference: the fractions of an air that scatters (the plain model's result)
                NullPrediction("all the air scattered", self._synthetic(params, outside=1.0), outside),
                NullPrediction("half the air scattered", self._synthetic(params, outside=0.5), outside),
                NullPrediction("a quarter of the air scattered", self._synthetic(params, outside=0.25), outside),
            ]
        return nulls

    def reference_prediction(self, params):
        """The potential-flow start on the axis, the adiabatic area, no air outside."""
        return NullPrediction("potential-flow start, adiabatic area", self._synthetic(params),
                              self.barred(params), expect="pass")

    def falsification_parameters(self):
        rung = self.ladder("ci")[0]
        return [{**rung, "interface": "none"}, {**rung, "interface": "cohesion"}]

    def extra_plots(self, result, outdir, save):
        """The particles at t sqrt(g/R) = 1, 2, 3, 4 (no reference shapes exist; the thesis's Figs. 5.5-5.6
        show six instants it does not print)."""
        import matplotlib.pyplot as plt
        snaps = result.snapshots
        if not snaps:
            return []
        R = result.parameters["radius"]
        t_scale = math.sqrt(R / G)
        fig, axes = plt.subplots(1, len(snaps), figsize=(2.6 * len(snaps), 4.2), squeeze=False)
        for ax, snap in zip(axes[0], snaps):
            a = snap.arrays
            air = a["phase"] == AIR
            ax.plot(a["x"][~air] / R, a["y"][~air] / R, ".", ms=1, color="gold")
            ax.plot(a["x"][air] / R, a["y"][air] / R, ".", ms=2, color="navy")
            ax.set_aspect("equal")
            ax.set_xlim(0, WIDTH)
            ax.set_ylim(0, 7)
            ax.set_title(f"t sqrt(g/R) = {snap.time / t_scale:.2f}", fontsize=9)
        return [save(fig, outdir / f"{self.name}_shapes.png")]


def _mirror_distance(x, y, axis):
    """Mean distance from each point to the nearest mirror image (2 axis - x, y) of the set."""
    from scipy.spatial import cKDTree

    if x.size == 0:
        return math.nan
    tree = cKDTree(np.column_stack((2.0 * axis - x, y)))
    d, _ = tree.query(np.column_stack((x, y)))
    return float(d.mean())


def row_share(params):
    """dx / (2 R): the air of one particle row around half the perimeter, as a share of the bubble; also the
    bubble's shift by half a lattice cell, in R."""
    return params["dx"] / (2.0 * params["radius"])


BUBBLE = BubbleCase.registered()
