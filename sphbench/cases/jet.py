"""Triangular liquid jet (wedge) hitting a wall: thesis chapter 3, reference Wu (2007).

Geometry of thesis Fig. 3.5: the wedge 0 < y < x tan(alpha), capped at y = Ly, for 0 < x < Lx, moves at u0
along -x; its tip touches the fixed wall x = 0 at t = 0. A piston wall at x = Lx moves with the fluid and
keeps the far velocity uniform; y = 0 is a symmetry plane (a slip wall); no gravity. The flow is self-similar
in x/S, y/S with S = u0 t, so the wall pressure P/(rho u0^2) is a function of y/S alone.

The ``ci`` ladder uses a 6 m x 6 m wedge (6 S at t = 0.2 s) instead of the thesis's 10 m x 10 m at 45 degrees,
and 10 to 20 particles per S: at dx = 0.05 m the wall pressure is within 8 % (RMS) and 13 % (peak) of Wu's. A
3 m wedge costs a quarter of the particles but puts the piston 2 S from the impact by the end, which raises
the whole wall profile: 12 % RMS, 20 % on the peak (measured at dx = 0.05 m). The ``paper`` ladder uses the
thesis's domains, time steps, scheme variants and CFL sweep (Table 3.1, Figs. 3.7 and 3.11).

``layout = double_symmetric`` is Fig. 3.4: no walls; the jet meets its mirror image on x = 0 and is whole
about y = 0 (four times the particles). At 45 degrees with Lx = n sqrt(2) dx the particles fill the jet
exactly. Measured at dx = 0.1 m (Lx = 8.5 m): wall-pressure error 24 % RMS against 17 % for Fig. 3.5 at the
same dx, and seven times the diffusive dissipation; the mirror symmetry holds to round-off.
"""

from __future__ import annotations

import math

import numpy as np

from sphbench.run.probes import PointPressure, WallForce
from sphbench.core.scene import Particles, Scene
from sphbench.core.scheme import Scheme
from sphbench.core.walls import ConstantVelocity, Wall
from .base import (Case, CaseError, Column, InputSpec, MetricSpec, Parameter, particles_input, probe_input,
                   scheme_parameters, snapshot_times)
from .blocks import water

# thesis Table 3.1 (domain in m, c0 in m/s, dx in m, dt in s; the 80-degree 5e-4 is a misprint for 5e-5)
THESIS = {
    45.0: {"Lx": 10.0, "Ly": 10.0, "c0": 200.0, "dx": (0.05, 0.04, 0.03, 0.02, 0.01414),
           "dt": (3.2e-4, 2.5e-4, 2.0e-4, 1.25e-4, 1e-4)},
    60.0: {"Lx": 25.0, "Ly": 17.5, "c0": 300.0, "dx": (0.05, 0.025, 0.0125), "dt": (2e-4, 1e-4, 5e-5)},
    80.0: {"Lx": 50.0, "Ly": 30.0, "c0": 800.0, "dx": (0.05, 0.03125, 0.025), "dt": (8e-5, 5e-5, 4e-5)},
}
VARIANT_VISCOSITY = 0.02   # the thesis does not print its alpha for the jet; the dam break's value
PROFILE_TIMES = (0.5, 0.75, 1.0)   # x t_end: the self-similarity check compares the wall profiles then
MEAN_WINDOW = 0.5      # the profile scored against Wu is the mean over t in [MEAN_WINDOW t_end, t_end]
SURFACE_RADIUS = 1.5   # free surface scored within |r| <= SURFACE_RADIUS x (Wu's jet-root height) of the impact
PEAK_LEVEL = 0.9       # the peak's position: centroid of the profile's excess over PEAK_LEVEL x its maximum
# The piston and the wedge's cap are no part of Wu's infinite wedge: they must lie DOMAIN_MARGIN times the
# scored radius from the impact (in S at t_end), or the case refuses the parameters. At 45 degrees the 3 m
# wedge (piston and cap at 0.8 x the scored radius) raised the peak's error from 13 % to 20 % at dx = 0.05 m;
# the perturbation the far boundaries reflect decays like r^-(lambda + 1) (lambda = 90/alpha >= 1), so at
# 1.5 x the radius it is (0.8/1.5)^3, a seventh of that, about one point. The 6 m default holds 1.95 x at 45
# degrees and 1.66 x at 50; at 60 and 80 degrees it is refused and the thesis's domains (Table 3.1) hold 3.3
# and 2.2 x.
DOMAIN_MARGIN = 1.5
ALPHA_RANGE = (3.0, 85.0)   # references.wu.jet's validated range

# The wall pressure is judged as code verification against Wu's exact solution (Roache): over a ladder, its
# errors must fall at every refinement, at an order within the band around the first order of the kernel's
# truncation at the wall (base.ORDER_BAND_SOURCE), and the error Richardson-extrapolated to dx -> 0 must lie
# within what the discretisation does not remove (limit_allowance). A single run's error is reported: its
# size at finite dx follows from constants of the scheme that no derivation gives.
FIRST_ORDER = ("first order: SPH's kernel is truncated at the wall and in the corner, an O(eps) error of the "
               "wall pressure")
VERIFICATION = ("no bar per run: the discretisation error's constant is not derivable; a ladder verifies "
                "it: errors that fall, the order in its band, and the error extrapolated to dx -> 0 within "
                "the a-priori allowance")


def _wu(params):
    from references.wu.jet import WuJet
    return WuJet(params["alpha"]).solve()


def limit_allowance(params, what):
    """What the error extrapolated to dx -> 0 may keep (``what``: Wu's error-estimate entry of the metric):
    Wu's own accuracy, / Wu's peak, plus the finite sound speed's correction to the mean flow, of order
    Mach^2 = (u0/c0)^2 in a weakly compressible flow's low-Mach expansion (6e-4 at u0 = 5, c0 = 200 m/s).
    The kernel's reach 2 kappa dx, which truncates the sums at the wall and in the corner, vanishes at
    dx -> 0 and is not in it; nor is the acoustic ringing, whose window mean no derivation bounds, nor the
    far boundaries' reflection: a ladder whose limit keeps them fails."""
    wu = _wu(params)
    return wu.error_estimate[what]["total"] / wu.peak.value + (params["u0"] / params["c0"]) ** 2


def _limit_wall_pressure_l2(params):
    return limit_allowance(params, "wall_pressure_max")


def _limit_peak_pressure(params):
    return limit_allowance(params, "peak")


def _bar_peak_position(params):
    """Wu's accuracy on the peak's height + the kernel's reach 2 eps = 2 kappa dx (98 % of the Gaussian's
    weight), in Wu's jet-root heights: a wall probe averages the pressure over that disc, truncated by the
    corner and the jet's surface, so a smoothed profile's centroid is displaced by up to it."""
    wu = _wu(params)
    reach = 2.0 * params["kappa"] * params["dx"] / (params["u0"] * params["t_end"])
    return (wu.error_estimate["peak_y"]["total"] + reach) / wu.jet.root_y_over_S


def _bar_free_surface(params):
    return 1.5 * params["dx"] / (params["u0"] * params["t_end"])


def peak_centroid(eta, cp, level=PEAK_LEVEL):
    """y/S of the centroid of the profile's excess over ``level`` x its maximum (NaN for a profile without
    a positive maximum). Unlike the argmax it moves continuously with the profile, and it is defined where
    the profile is flat-topped (45 degrees: within 10 % of its peak over 0 < y/S < 1.5)."""
    cp = np.asarray(cp, dtype=float)
    top = float(np.max(cp)) if cp.size and np.all(np.isfinite(cp)) else math.nan
    if not top > 0.0:
        return math.nan
    w = np.clip(cp - level * top, 0.0, None)
    return float(np.trapezoid(w * eta, eta) / np.trapezoid(w, eta))


def _jet_parameters():
    params = (
        Parameter("alpha", 45.0, "deg", "angle between the free surface and the symmetry axis (Wu's reference is "
                  "validated over 3 to 85 deg)", low=ALPHA_RANGE[0], high=ALPHA_RANGE[1], low_inclusive=True),
        Parameter("u0", 5.0, "m/s", "jet speed", low=0.0, high=100.0),
        Parameter("Lx", 6.0, "m", "wedge length (piston position at t = 0)", low=0.0, high=200.0),
        Parameter("Ly", 6.0, "m", "cap of the wedge's height", low=0.0, high=200.0),
        Parameter("c0", 200.0, "m/s", "numerical sound speed", low=0.0, high=1e4),
        Parameter("layout", "wall", "", "Fig. 3.5 (fixed wall, symmetry plane, piston) or Fig. 3.4 (no walls: "
                  "the jet meets its mirror image, two rhombi of diagonal Lx)", choices=("wall", "double_symmetric")),
        *[p for p in scheme_parameters(dx=0.05, cfl=1.0, t_end=0.2, viscosity=0.0)
          if p.name not in ("sound_speed_factor",)],
    )
    return params


def _jet_paper_ladder():
    """The thesis's runs: Table 3.1's convergence series, Fig. 3.7's variants, Fig. 3.11's CFL sweep."""
    paper = []
    for alpha, row in THESIS.items():   # Table 3.1: one convergence series per angle
        domain = {"alpha": alpha, "Lx": row["Lx"], "Ly": row["Ly"], "c0": row["c0"]}
        paper += [{**domain, "dx": dx, "dt": dt} for dx, dt in zip(row["dx"], row["dt"])]
    at45 = {"alpha": 45.0, "Lx": 10.0, "Ly": 10.0, "c0": 200.0}
    # Fig. 3.7: the four scheme variants at dx = 0.0142 m, CFL 0.53
    paper += [{**at45, "dx": 0.01414, "cfl": 0.53, "diffusion": diffusion, "viscosity": viscosity}
              for diffusion in ("rusanov", "delta") for viscosity in (0.0, VARIANT_VISCOSITY)]
    # Fig. 3.11: the CFL sweep at dx = 0.02 m (stable from 0.47 to 1.2; diverges above about 1.5)
    paper += [{**at45, "dx": 0.02, "cfl": cfl} for cfl in (0.4699, 0.7519, 0.9398, 1.2030, 1.5, 1.8)]
    return paper


class JetCase(Case, name="jet"):
    summary = "triangular jet impact on a wall, against Wu's self-similar solution"
    reference = "Wu (2007) self-similar incompressible solution (references.wu.jet)"
    parameters = _jet_parameters()
    ladders = {"ci": [{"dx": 0.1}, {"dx": 0.075}, {"dx": 0.05}],
               "default": [{"dx": 0.05, "Lx": 10.0, "Ly": 10.0}, {"dx": 0.03, "Lx": 10.0, "Ly": 10.0},
                           {"dx": 0.02, "Lx": 10.0, "Ly": 10.0}],
               "paper": _jet_paper_ladder()}
    metrics = (
        MetricSpec("wall_pressure_l2", "", "RMS of P/(rho u0^2) minus Wu's over the wetted wall, / Wu's peak",
                   source=VERIFICATION, expected_order=1.0, order_source=FIRST_ORDER,
                   extrapolated_bar=_limit_wall_pressure_l2,
                   extrapolated_source="derivation: Wu's own error estimate (references.wu.jet, the wall "
                   "profile's max error, 5e-4 of the peak at 45 deg) + (u0/c0)^2, the finite sound speed's "
                   "correction to the mean flow; the acoustic ringing, which no derivation bounds, is not "
                   "allowed for (jet.limit_allowance)"),
        MetricSpec("wall_pressure_max", "", "max |P/(rho u0^2) minus Wu's| over the wetted wall, / Wu's peak",
                   source="the largest local error sits at the wall-symmetry corner and on the "
                          "acoustic ringing, which the mean over the window does not remove; it does not "
                          "converge (order 0.1 from dx 0.05 to 0.03 m) and no derivation bounds it",
                   order_source="no order expected: the corner's kernel truncation and the ringing at "
                                "fixed c0 do not vanish with dx"),
        MetricSpec("peak_pressure", "", "peak P/(rho u0^2) of the window-mean profile against Wu's "
                   "(relative error)", source=VERIFICATION, expected_order=1.0, order_source=FIRST_ORDER,
                   extrapolated_bar=_limit_peak_pressure,
                   extrapolated_source="derivation: Wu's own error estimate of the peak (references.wu.jet, "
                   "8e-5 relative at 45 deg) + (u0/c0)^2, the finite sound speed's correction to the mean "
                   "flow; the acoustic ringing, which no derivation bounds, is not allowed for "
                   "(jet.limit_allowance)"),
        MetricSpec("peak_position", "", "centroid y/S of the mean profile's excess over 90 % of its maximum, "
                   "against Wu's, / Wu's jet-root height", _bar_peak_position,
                   source="derivation: Wu's own error estimate of the peak's height (references.wu.jet) + "
                          "the kernel's reach 2 eps = 2 kappa dx, over which a wall probe averages (truncated "
                          "by the corner and the jet), / Wu's jet-root height; not from the ladder, whose "
                          "errors grow with refinement (0.029, 0.049, 0.065 at dx = 0.1, 0.075, 0.05 m)",
                   expected_order=1.0, order_source="first order: a centroid of the profile's excess moves "
                   "like the profile's O(eps) error"),
        MetricSpec("free_surface_distance", "", "mean distance of the free-surface particles to Wu's surface, / S",
                   _bar_free_surface,
                   source="derivation: the particles flagged as surface (sphbench.evaluation.surface) are the outer row, "
                          "dx/2 inside the surface they represent, and the next, 3 dx/2 inside; a surface "
                          "whose flagged particles lie on average deeper than the second row's 1.5 dx is "
                          "displaced from Wu's (whose own kinematic residual is 4e-6 to 1.3e-4)",
                   expected_order=1.0,
                   order_source="first order: the flagged layer's depth is proportional to dx"),
        MetricSpec("self_similarity", "", "spread of P/(rho u0^2)(y/S) between t = 0.5, 0.75, 1 t_end",
                   source="the exact flow has no spread, but the instantaneous profiles carry the "
                          "acoustic ringing of weak compressibility (of the order of the peak at ci "
                          "resolution), whose size no derivation bounds",
                   order_source="no order expected: the ringing is set by c0 and its damping by the "
                                "dx-dependent diffusion, not by dx alone"),
        MetricSpec("energy_dissipation", "", "energy lost to viscosity and diffusion, / impact energy",
                   source="the thesis prints no dissipation for this layout (only 0.05 % of E(0) "
                          "for its 150 m^2 jet with viscosity), and no derivation gives its size",
                   expected_order=1.0,
                   order_source="first order: Rusanov's flux and the artificial viscosity dissipate in "
                                "proportion to eps"),
        MetricSpec("energy_budget_residual", "", "closure of E(t) - E(0) against the budgeted work",
                   source="the residual is RK4's local error in the work integrals (constants from "
                          "fifth time derivatives nobody knows) plus the non-smooth events of ghosts "
                          "appearing and leaving; no derivation bounds it",
                   order_source="no order expected: ghost events, not dx, set the residual"),
    )

    def check(self, params):
        if params["dx"] * 10 > min(params["Lx"], params["Ly"]):
            raise CaseError(f"parameter 'dx' must be <= min(Lx, Ly)/10, got {params['dx']:g} m")
        if params["t_end"] * params["u0"] >= 0.5 * params["Lx"]:
            raise CaseError("parameter 't_end' must keep the piston's travel u0 t_end below Lx/2, got "
                            f"{params['t_end'] * params['u0']:g} m for Lx = {params['Lx']:g} m")
        self.check_similarity_region(params)

    @staticmethod
    def scored_radius(alpha_deg):
        """Radius (in S) of the scored similarity region: SURFACE_RADIUS x the jet root's height, from
        references.wu.solver's fit of converged solutions (within 2 % of the solved heights, 30 to 80 deg)."""
        from references.wu.solver import estimates
        return SURFACE_RADIUS * estimates(math.radians(alpha_deg))[1]

    def check_similarity_region(self, params):
        """Refuse a domain whose far boundaries (piston, the wedge's cap; for Fig. 3.4 the rhombus's far
        vertex) come within DOMAIN_MARGIN x the scored radius of the impact at t_end: Wu's wedge is
        infinite, and a similarity region the domain cannot hold scores the domain, not the scheme (at 80
        degrees in the 6 m default, Wu's peak sits at 8.9 m, above the wedge's 6 m cap)."""
        S = params["u0"] * params["t_end"]
        need = DOMAIN_MARGIN * self.scored_radius(params["alpha"]) * S
        alpha = math.radians(params["alpha"])
        why = (f"for alpha = {params['alpha']:g} deg and u0 t_end = {S:g} m (the far boundaries must lie "
               f"{need / S:.3g} S from the impact, {DOMAIN_MARGIN:g} x the scored similarity radius)")
        if params["layout"] == "double_symmetric":
            half = 0.5 * params["Lx"]
            if math.hypot(half - S, half * math.tan(alpha)) < need:
                raise CaseError(f"parameter 'Lx' must be >= {2.0 * self._rhombus_lx(need, S, alpha):.4g} m {why}, "
                                f"got {params['Lx']:g} m")
        elif params["Lx"] - S < need:
            raise CaseError(f"parameter 'Lx' must be >= {S + need:.4g} m {why}, got {params['Lx']:g} m")
        if params["Ly"] < need:
            raise CaseError(f"parameter 'Ly' must be >= {need:.4g} m {why}, got {params['Ly']:g} m")

    @staticmethod
    def _rhombus_lx(need, S, alpha):
        """Half-diagonal h with hypot(h - S, h tan(alpha)) = need."""
        t2 = math.tan(alpha) ** 2
        # (1 + t2) h^2 - 2 S h + S^2 - need^2 = 0
        return (S + math.sqrt(S * S - (1 + t2) * (S * S - need * need))) / (1 + t2)

    @staticmethod
    def wall_points(params):
        """Where the wall pressure is sampled: on x = 0 every half spacing up to past the jet's root (Wagner:
        the peak at (pi/2) tan(alpha) S, the jet's tip at twice that)."""
        reach = (4.0 + 2.5 * math.tan(math.radians(params["alpha"]))) * params["u0"] * params["t_end"]
        if params["layout"] != "double_symmetric":
            reach = min(reach, JetCase.wall_top(params))
        n_points = int(reach / (0.5 * params["dx"])) + 1
        return [(0.0, k * 0.5 * params["dx"]) for k in range(n_points)]

    @staticmethod
    def wall_top(params):
        return 2.0 * params["Ly"] + params["u0"] * params["t_end"] * 10.0  # the jet runs up the wall

    def build(self, params):
        if params["layout"] == "double_symmetric":
            return self._build_double_symmetric(params)
        alpha = math.radians(params["alpha"])
        dx, Lx, Ly, u0 = params["dx"], params["Lx"], params["Ly"], params["u0"]
        xs = np.arange(0.5 * dx, Lx, dx)
        ys = np.arange(0.5 * dx, Ly, dx)
        gx, gy = np.meshgrid(xs, ys, indexing="xy")
        keep = gy < gx * math.tan(alpha)
        x, y = gx[keep], gy[keep]
        ones = np.ones(x.size)
        particles = Particles(x, y, -u0 * ones, 0.0 * ones, 1000.0 * ones, 1000.0 * dx * dx * ones)
        top = self.wall_top(params)
        walls = [
            Wall((0.0, top), (0.0, 0.0), name="wall"),
            Wall((-1.0, 0.0), (Lx + 1.0, 0.0), name="symmetry"),
            Wall((Lx, 0.0), (Lx, top), motion=ConstantVelocity((-u0, 0.0)), name="piston"),
        ]
        probes = [PointPressure("wall_pressure", self.wall_points(params)),
                  WallForce("wall_force", "wall", 0.5 * dx)]
        eos = water(params["c0"], params)
        return Scene(name=self.name, particles=particles, eos=eos, dx=dx, t_end=params["t_end"],
                     domain=(-0.5, Lx + 1.0, -0.5, top + 1.0), walls=walls, gravity=(0.0, 0.0),
                     scheme=Scheme.from_parameters(params), probes=probes, output_interval=self.probe_interval(params),
                     snapshot_times=tuple(sorted(set(snapshot_times(params)) | {params["t_end"]})),
                     metadata={"volume_error": self.volume_error(params, particles.count)}, energy_budget=True)

    def _build_double_symmetric(self, params):
        """Fig. 3.4: the jet (x > 0, moving at -u0) meets its mirror image (x < 0, at +u0) on x = 0, and it is
        whole about y = 0: no wall, no ghost, no corner. Each jet is the rhombus |y| < tan(alpha) min(x, Lx - x)
        (capped at |y| < Ly); at 45 degrees it is a square that a lattice aligned with its sides fills exactly."""
        alpha = math.radians(params["alpha"])
        dx, Lx, Ly, u0 = params["dx"], params["Lx"], params["Ly"], params["u0"]
        if params["alpha"] == 45.0:
            n = int(math.floor(Lx / (math.sqrt(2.0) * dx) + 1e-9))
            p, q = np.meshgrid((np.arange(n) + 0.5) * dx, (np.arange(n) + 0.5) * dx, indexing="xy")
            x, y = ((p + q) / math.sqrt(2.0)).ravel(), ((p - q) / math.sqrt(2.0)).ravel()
            keep = np.abs(y) < Ly
        else:
            xs = np.arange(0.5 * dx, Lx, dx)
            ys = np.arange(-Ly + 0.5 * dx, Ly, dx)
            gx, gy = np.meshgrid(xs, ys, indexing="xy")
            x, y = gx.ravel(), gy.ravel()
            keep = np.abs(y) < math.tan(alpha) * np.minimum(x, Lx - x)
        x, y = x[keep], y[keep]
        x, y = np.concatenate((x, -x)), np.concatenate((y, y))
        ones = np.ones(x.size)
        u = np.where(x > 0, -u0, u0)
        particles = Particles(x, y, u, 0.0 * ones, 1000.0 * ones, 1000.0 * dx * dx * ones)
        probes = [PointPressure("wall_pressure", self.wall_points(params))]
        height = min(Ly, 0.5 * Lx * math.tan(alpha)) + 10.0 * u0 * params["t_end"] + 1.0
        return Scene(name=self.name, particles=particles, eos=water(params["c0"], params), dx=dx,
                     t_end=params["t_end"], domain=(-Lx - 1.0, Lx + 1.0, -height, height), walls=[],
                     gravity=(0.0, 0.0), scheme=Scheme.from_parameters(params), probes=probes,
                     output_interval=self.probe_interval(params),
                     snapshot_times=tuple(sorted(set(snapshot_times(params)) | {params["t_end"]})),
                     metadata={"volume_error": self.volume_error(params, particles.count)}, energy_budget=True)

    @staticmethod
    def volume_error(params, n_particles):
        """Particle volume against the jet's area (the thesis quotes -0.2 % for the Fig. 3.5 layout, and an
        exact fill for Fig. 3.4 at 45 degrees)."""
        alpha = math.radians(params["alpha"])
        Lx, Ly = params["Lx"], params["Ly"]
        if params["layout"] == "double_symmetric":
            # two rhombi of diagonals Lx and Lx tan(alpha), each capped at |y| < Ly
            H = 0.5 * Lx * math.tan(alpha)
            cap = min(Ly, H)
            half = Lx * cap - cap * cap / math.tan(alpha)   # the area of 0 < y < cap
            return n_particles * params["dx"] ** 2 / (4.0 * half) - 1.0
        x_cap = min(Lx, Ly / math.tan(alpha))
        area = 0.5 * x_cap * x_cap * math.tan(alpha) + (Lx - x_cap) * Ly
        return n_particles * params["dx"] ** 2 / area - 1.0

    @staticmethod
    def impact_energy(params):
        """Kinetic energy (J/m) of the free-flight wedge that has crossed x = 0 by t_end: rho u0^2/2 times
        the tip triangle of area tan(alpha) (u0 t)^2 / 2 (the self-similar scale of the impact)."""
        S = params["u0"] * params["t_end"]
        return 0.5 * 1000.0 * params["u0"] ** 2 * 0.5 * math.tan(math.radians(params["alpha"])) * S * S

    @staticmethod
    def wall_profiles(result, times):
        """P/(rho u0^2) against y/S at the output times nearest the given ones."""
        params = result.parameters
        probe = result.probes["wall_pressure"]
        y = _wall_probe_heights(result)
        out = []
        for t in times:
            k = int(np.argmin(abs(probe.time - t)))
            S = params["u0"] * probe.time[k]
            out.append((probe.time[k], y / S, probe.values[k] / (1000.0 * params["u0"] ** 2)))
        return out

    @staticmethod
    def wu_solution(params):
        """Wu's self-similar solution at the case's angle (solved once, then cached on disk)."""
        from references.wu.jet import WuJet
        return WuJet(params["alpha"]).solve()

    @staticmethod
    def wetted_extent(wu):
        """y/S up to which the wall profiles are compared: 1.25 x the height where Wu's pressure falls to
        1 % of its peak (beyond, both are zero and would only dilute the error)."""
        eta = np.linspace(0.0, wu.jet.tip_y_over_S, 2001)
        wet = eta[wu.wall_pressure(eta) >= 0.01 * wu.peak.value]
        return 1.25 * float(wet.max())

    def mean_wall_profile(self, result, eta):
        """P/(rho u0^2) on the y/S grid ``eta``, averaged over the outputs in [MEAN_WINDOW t_end, t_end].

        Weak compressibility rings: acoustic waves cross the wetted wall in S/c0 (a few ms), so an
        instantaneous profile carries oscillations of the order of the peak at ci resolution (the thesis
        shows them without viscosity). The flow is self-similar, so the mean over a window in which the
        profile should not change filters them without smoothing the profile in y/S."""
        params = result.parameters
        probe = result.probes["wall_pressure"]
        y = _wall_probe_heights(result)
        window = probe.time >= MEAN_WINDOW * params["t_end"] * (1.0 - 1e-9)
        curves = [np.interp(eta, y / (params["u0"] * t), p / (1000.0 * params["u0"] ** 2))
                  for t, p in zip(probe.time[window], probe.values[window])]
        return np.mean(curves, axis=0)

    @staticmethod
    def similarity_particles(result):
        """Particles at the end of the run in x/S, y/S, and which of them are on the free surface."""
        from sphbench.evaluation.surface import surface_particles
        params = result.parameters
        fin = result.final_state
        S = params["u0"] * result.t_reached
        if params["layout"] == "double_symmetric":   # the whole cloud is there: keep the x, y > 0 quadrant
            surface = surface_particles(fin["x"], fin["y"], params["dx"])
            quadrant = (fin["x"] >= 0.0) & (fin["y"] >= 0.0)
            return fin["x"][quadrant] / S, fin["y"][quadrant] / S, surface[quadrant]
        # the wall, the symmetry plane and the piston are not free surfaces: mirror the cloud across them
        piston = params["Lx"] - params["u0"] * result.t_reached
        surface = surface_particles(fin["x"], fin["y"], params["dx"],
                                    mirrors=(("x", 0.0), ("y", 0.0), ("x", piston)))
        return fin["x"] / S, fin["y"] / S, surface

    def free_surface_distance(self, result, wu):
        """Mean distance (in S) of the free-surface particles to Wu's surface, within SURFACE_RADIUS x Wu's
        jet-root height of the impact point (2.56 S at 45 degrees, 13.5 S at 80): NaN when none is there.

        SPH surface particles sit about dx/2 inside the surface they represent, so the distance cannot fall
        below about dx / (2 S); it converges with dx like the surface itself."""
        from sphbench.evaluation.surface import distance_to_polyline
        if not len(result.final_state.get("x", ())):
            return math.nan
        xs, ys, surface = self.similarity_particles(result)
        near = surface & (np.hypot(xs, ys) <= SURFACE_RADIUS * wu.jet.root_y_over_S)
        wx, wy = wu.free_surface()
        if not near.any():
            return math.nan
        return float(distance_to_polyline(xs[near], ys[near], -wx, wy).mean())

    def extra_plots(self, result, outdir, save):
        """Wall pressure against Wu's (instantaneous profiles and their window mean) and the free surface."""
        import matplotlib.pyplot as plt
        params = result.parameters
        wu = self.wu_solution(params)
        eta = np.linspace(0.0, self.wetted_extent(wu), 401)
        fig, ax = plt.subplots(figsize=(6, 4))
        for t, e, cp in self.wall_profiles(result, [f * params["t_end"] for f in PROFILE_TIMES]):
            ax.plot(e, cp, lw=0.8, alpha=0.6, label=f"SPH, t = {t:.3g} s")
        ax.plot(eta, self.mean_wall_profile(result, eta), "C3", lw=2,
                label=f"SPH, mean over [{MEAN_WINDOW:g}, 1] t_end")
        ax.plot(eta, wu.wall_pressure(eta), "k--", lw=1.5, label="Wu, self-similar (references.wu.jet)")
        ax.set_xlim(0.0, eta[-1])
        ax.set_xlabel("y / S")
        ax.set_ylabel("P / (rho u0^2)")
        ax.set_title(f"wall pressure, alpha = {params['alpha']:g} deg, dx = {params['dx']:g} m")
        ax.legend(fontsize=8, loc="lower left")
        ax.grid(alpha=0.3)
        paths = [save(fig, outdir / f"{self.name}_wall_pressure_vs_wu.png")]
        xs, ys, surface = self.similarity_particles(result)
        wx, wy = wu.free_surface()
        fig, ax = plt.subplots(figsize=(5, 5))
        ax.plot(xs, ys, ".", ms=1, color="0.7", label="SPH particles")
        ax.plot(xs[surface], ys[surface], ".", ms=3, color="C0", label="SPH free-surface particles")
        ax.plot(-wx, wy, "k-", lw=1.2, label="Wu")
        lim = 1.2 * SURFACE_RADIUS * wu.jet.root_y_over_S
        ax.set_xlim(0.0, lim)
        ax.set_ylim(0.0, lim)
        ax.set_aspect("equal")
        ax.set_xlabel("x / S")
        ax.set_ylabel("y / S")
        ax.set_title(f"free surface at t = {result.t_reached:.3g} s")
        ax.legend(fontsize=8, loc="upper right")
        paths.append(save(fig, outdir / f"{self.name}_free_surface_vs_wu.png"))
        return paths

    def inputs(self, params):
        energy = ("energy_dissipation", "energy_budget_residual")
        return (
            probe_input("wall_pressure", (Column("wall_pressure[k]", "Pa"),),
                        ("wall_pressure_l2", "wall_pressure_max", "peak_pressure", "peak_position",
                         "self_similarity"),
                        "the profile scored is the mean over the samples in [0.5 t_end, t_end] (sphbench: every "
                        "t_end / 200); the self-similarity check takes the samples nearest 0.5, 0.75 and 1 t_end",
                        "pressure at points on the wall x = 0, one column per point, located by "
                        "wall_pressure_points.csv (x [m], y [m], one row per column, in order); sphbench samples "
                        "every dx / 2 from y = 0 up past the jet's root", points=True,
                        span=(0.5 * params["t_end"], params["t_end"])),
            particles_input("final_state", ("x", "y"), ("free_surface_distance",), "the particles at t_reached",
                            "the whole jet in the case's axes (wall x = 0, liquid in x > 0, symmetry plane y = 0); "
                            "S = u0 t_reached"),
            InputSpec("diagnostic", "energy", (Column("kinetic", "J/m", required=False),
                                               Column("potential", "J/m", required=False),
                                               Column("internal", "J/m", required=False), Column("total", "J/m")),
                      energy, "from t = 0 to t_end, on the energy budget's clock", "energy of the fluid per unit "
                      "width", optional=True, span=(0.0, params["t_end"])),
            InputSpec("diagnostic", "energy_budget", tuple(Column(c, "J/m") for c in
                                                           ("wall_work", "viscous_work", "diffusion_work",
                                                            "reflection_work")),
                      energy, "from t = 0 to t_end, on the energy's clock", "cumulative work of the walls, the "
                      "viscosity, the density diffusion and the wall reflections, per unit width", optional=True,
                      span=(0.0, params["t_end"])),
        )

    def score(self, result):
        params = result.parameters
        wu = self.wu_solution(params)
        eta = np.linspace(0.0, self.wetted_extent(wu), 401)
        mean = self.mean_wall_profile(result, eta)
        ref = wu.wall_pressure(eta)
        peak = wu.peak.value
        window = f"mean over {MEAN_WINDOW:g} t_end <= t <= t_end, 0 <= y/S <= {eta[-1]:.3g}"
        l2 = float(np.sqrt(np.mean((mean - ref) ** 2)) / peak)
        worst = float(np.abs(mean - ref).max() / peak)
        top = float(np.max(mean))
        centre, centre_wu = peak_centroid(eta, mean), peak_centroid(eta, ref)
        root = wu.jet.root_y_over_S
        distance = self.free_surface_distance(result, wu)
        metrics = [
            self.metric("wall_pressure_l2", params, l2, 0.0, l2,
                        f"RMS of P/(rho u0^2) - Wu over the wall, / Wu's peak ({window})"),
            self.metric("wall_pressure_max", params, worst, 0.0, worst,
                        f"max |P/(rho u0^2) - Wu| over the wall, / Wu's peak ({window}); reported"),
            self.metric("peak_pressure", params, top, peak, abs(top - peak) / peak,
                        f"peak of the mean P/(rho u0^2) against Wu's {peak:.4f}"),
            self.metric("peak_position", params, centre, centre_wu, abs(centre - centre_wu) / root,
                        f"centroid y/S of the mean profile's excess over {PEAK_LEVEL:g} x its maximum against "
                        f"Wu's {centre_wu:.4f} (Wu's argmax {wu.peak.y_over_S:.4f}), / Wu's jet-root height "
                        f"{root:.4f}"),
            self.metric("free_surface_distance", params, distance, 0.0, distance,
                        f"mean distance of free-surface particles within |r| <= "
                        f"{SURFACE_RADIUS * root:.3g} S to Wu's surface at t_end, / S"),
        ]
        if "wall_pressure" in result.probes and len(result.probes["wall_pressure"].time):
            profiles = self.wall_profiles(result, [f * params["t_end"] for f in PROFILE_TIMES])
            grid = np.linspace(0.0, eta[-1], 61)
            curves = np.array([np.interp(grid, e, cp) for _, e, cp in profiles])
            spread = float((curves.max(axis=0) - curves.min(axis=0)).max() / peak)
        else:
            spread = math.nan
        metrics.append(self.metric("self_similarity", params, spread, 0.0, spread,
                                   "max spread of P/(rho u0^2) between t = 0.5, 0.75, 1 t_end over the wetted "
                                   "wall, / Wu's peak; reported"))
        dissipated = residual = math.nan
        if "energy" in result.diagnostics and "energy_budget" in result.diagnostics:
            energy = result.diagnostics["energy"].values[:, 3]
            work = result.diagnostics["energy_budget"].values  # walls, viscosity, diffusion, reflections
            e0 = energy[0]
            dissipated = float(-(work[-1, 1] + work[-1, 2]) / self.impact_energy(params))
            residual = float(np.abs(energy - e0 - work.sum(axis=1)).max() / e0)
        # against the energy that has reached the wall, which does not depend on the domain (E(0) does): the
        # thesis's 0.05 % of E(0) with viscosity (45 deg, dx = 0.0142, a 150 m^2 jet) is about 15 % of it
        metrics.append(self.metric("energy_dissipation", params, dissipated, 0.0, abs(dissipated),
                                   "energy taken by viscosity and density diffusion by t_end, / the kinetic "
                                   "energy of the fluid that reached the wall; reported"))
        metrics.append(self.metric("energy_budget_residual", params, residual, 0.0, residual,
                                   "max |E - E(0) - work of walls, viscosity, diffusion| / E(0); reported"))
        return metrics

    # ------------------------------------------------------------------ falsification
    def falsification_parameters(self):
        """The ci rungs (the bars scale with dx/S) and an angle off the thesis's list (50 degrees, which the
        6 m default holds), at the coarsest and the finest ci spacing."""
        return [{"dx": 0.1}, {"dx": 0.05}, {"alpha": 50.0, "dx": 0.1}, {"alpha": 50.0, "dx": 0.05}]

    def _synthetic(self, params, profile, surface):
        """A run whose wall probe reads P = rho u0^2 profile(y/S) at the run's output times and whose final
        particles fill ``surface`` (a polygon in x/S, y/S; None: no particles) on the run's lattice."""
        from sphbench.run.result import Series
        S_end = params["u0"] * params["t_end"]
        times = np.linspace(0.0, params["t_end"], 201)[1:]
        points = self.wall_points(params)
        y = np.array([p[1] for p in points])
        values = np.array([1000.0 * params["u0"] ** 2 * profile(y / (params["u0"] * t)) for t in times])
        final = {"x": np.zeros(0), "y": np.zeros(0)}
        if surface is not None:
            from matplotlib.path import Path
            dx = params["dx"]
            piston = params["Lx"] - S_end
            gx, gy = np.meshgrid(np.arange(0.5 * dx, piston, dx), np.arange(0.5 * dx, params["Ly"], dx))
            gx, gy = gx.ravel(), gy.ravel()
            keep = Path(np.column_stack(surface)).contains_points(np.column_stack((gx, gy)) / S_end)
            final = {"x": gx[keep], "y": gy[keep]}
        from sphbench.evaluation.falsify import synthetic_result
        return synthetic_result(self, params, t_reached=params["t_end"],
                                probes={"wall_pressure": Series("wall_pressure", times, values, unit="Pa")},
                                scene={"probes": [{"name": "wall_pressure", "points": [list(p) for p in points]}]},
                                final_state=final)

    def _liquid(self, wu, params, transform=None):
        """Wu's liquid region as a polygon in x/S, y/S (case axes: liquid in x > 0): the wall up to the jet's
        tip, the free surface out to Wu's far point, the free-flight wedge beyond, closed along y = 0.
        ``transform(x, y) -> (x, y)`` moves the free surface (a null prediction)."""
        wx, wy = wu.free_surface()
        x, y = -wx, wy
        if transform is not None:
            x, y = transform(x, y)
        far = 10.0 * (params["Lx"] + params["Ly"]) / (params["u0"] * params["t_end"])
        t = math.tan(math.radians(params["alpha"]))
        px = np.concatenate(([0.0, 0.0], x, [far, far]))
        py = np.concatenate(([0.0, max(float(y[0]), 0.0)], y, [(far + 1.0) * t, 0.0]))
        return px, py

    def null_predictions(self, params):
        from sphbench.evaluation.falsify import NullPrediction
        wu = self.wu_solution(params)
        extent = self.wetted_extent(wu)
        eta = np.linspace(0.0, extent, 2001)
        mean = float(np.mean(wu.wall_pressure(eta)))
        cp = wu.wall_pressure
        t = math.tan(math.radians(params["alpha"]))
        far = 10.0 * (params["Lx"] + params["Ly"]) / (params["u0"] * params["t_end"])
        free_flight = (np.array([0.0, 0.0, far, far]), np.array([0.0, t, (far + 1.0) * t, 0.0]))
        # a displacement at the flow's own scale: 0.3 x the jet root's height (0.51 S at 45 deg)
        shift = 0.3 * wu.jet.root_y_over_S
        stretched = self._liquid(wu, params, lambda x, y: (1.3 * x, 1.3 * y))
        squeezed = self._liquid(wu, params, lambda x, y: (x / 1.3, y / 1.3))
        raised = self._liquid(wu, params, lambda x, y: (x, y + shift))
        lowered = self._liquid(wu, params, lambda x, y: (x, np.maximum(y - shift, 0.0)))
        # the wall pressure's l2 and peak are verified over a ladder, not barred per run: only the barred
        # peak position and free surface can catch a single run's null
        make = self._synthetic
        return [
            NullPrediction("zero (no pressure, no particles)", make(params, lambda e: 0.0 * e, None),
                           ("peak_position", "free_surface_distance")),
            NullPrediction("flat profile at Wu's mean, free-flight wedge",
                           make(params, lambda e: np.where(e <= extent, mean, 0.0), free_flight),
                           ("free_surface_distance",)),
            NullPrediction("Wu stretched by 1.3 in y/S (profile and surface)",
                           make(params, lambda e: cp(e / 1.3), stretched),
                           ("peak_position", "free_surface_distance")),
            # not peak_position: at dx/S = 0.1 its bar (2 eps = 0.27 S) is wider than this squeeze's 0.24 S
            NullPrediction("Wu squeezed by 1/1.3 in y/S (profile and surface)",
                           make(params, lambda e: cp(1.3 * e), squeezed), ("free_surface_distance",)),
            NullPrediction("Wu displaced up the wall by 0.3 root heights (profile and surface)",
                           make(params, lambda e: cp(np.maximum(e - shift, 0.0)), raised),
                           ("peak_position", "free_surface_distance")),
            NullPrediction("Wu's profile scaled by 0.5, surface lowered by 0.3 root heights",
                           make(params, lambda e: 0.5 * cp(e), lowered), ("free_surface_distance",)),
            NullPrediction("Wu's profile scaled by 2, surface raised by 0.3 root heights",
                           make(params, lambda e: 2.0 * cp(e), raised), ("free_surface_distance",)),
        ]

    def reference_prediction(self, params):
        from sphbench.evaluation.falsify import NullPrediction
        wu = self.wu_solution(params)
        return NullPrediction("Wu's profile and surface", self._synthetic(params, wu.wall_pressure,
                                                                             self._liquid(wu, params)),
                              ("peak_position", "free_surface_distance"), expect="pass")


JET = JetCase.registered()


def _wall_probe_heights(result):
    """Heights y (m) of the wall-pressure probe's points, found by the probe's name in the scene description."""
    for probe in result.scene["probes"]:
        if probe["name"] == "wall_pressure":
            return np.asarray(probe["points"])[:, 1]
    raise KeyError("the result's scene has no probe named 'wall_pressure'")
