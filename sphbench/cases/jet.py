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

from ..probes import PointPressure, WallForce
from ..scene import Particles, Scene
from ..scoring import Metric
from ..walls import ConstantVelocity, Wall
from .base import (REPORTED, Case, CaseError, MetricSpec, Parameter, scheme_from, scheme_parameters,
                   snapshot_times, water)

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
SURFACE_RADIUS = 2.0   # free surface scored within |r| <= SURFACE_RADIUS x (Wu's peak height) of the impact


def _jet_case():
    params = (
        Parameter("alpha", 45.0, "deg", "angle between the free surface and the symmetry axis", low=0.0, high=89.9),
        Parameter("u0", 5.0, "m/s", "jet speed", low=0.0, high=100.0),
        Parameter("Lx", 6.0, "m", "wedge length (piston position at t = 0)", low=0.0, high=200.0),
        Parameter("Ly", 6.0, "m", "cap of the wedge's height", low=0.0, high=200.0),
        Parameter("c0", 200.0, "m/s", "numerical sound speed", low=0.0, high=1e4),
        Parameter("layout", "wall", "", "Fig. 3.5 (fixed wall, symmetry plane, piston) or Fig. 3.4 (no walls: "
                  "the jet meets its mirror image, two rhombi of diagonal Lx)", choices=("wall", "double_symmetric")),
        *[p for p in scheme_parameters(dx=0.05, cfl=1.0, t_end=0.2, viscosity=0.0)
          if p.name not in ("sound_speed_factor",)],
    )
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
    return JetCase(
        name="jet",
        summary="triangular jet impact on a wall, against Wu's self-similar solution",
        reference="Wu (2007) self-similar incompressible solution (references.wu_jet)",
        parameters=params,
        ladders={"ci": [{"dx": 0.1}, {"dx": 0.075}, {"dx": 0.05}],
                 "default": [{"dx": 0.05, "Lx": 10.0, "Ly": 10.0}, {"dx": 0.03, "Lx": 10.0, "Ly": 10.0},
                             {"dx": 0.02, "Lx": 10.0, "Ly": 10.0}],
                 "paper": paper},
        metrics=(
            MetricSpec("wall_pressure_l2", "", "RMS of P/(rho u0^2) minus Wu's over the wetted wall, / Wu's peak",
                       1.0),
            MetricSpec("wall_pressure_max", "", "max |P/(rho u0^2) minus Wu's| over the wetted wall, / Wu's peak"),
            MetricSpec("peak_pressure", "", "peak P/(rho u0^2) against Wu's (relative error)", 1.0),
            MetricSpec("peak_position", "", "height y/S of the peak against Wu's (relative error)"),
            MetricSpec("free_surface_distance", "", "mean distance of the free-surface particles to Wu's surface, / S",
                       1.0),
            MetricSpec("self_similarity", "", "spread of P/(rho u0^2)(y/S) between t = 0.5, 0.75, 1 t_end", 1.0),
            MetricSpec("energy_dissipation", "", "energy lost to viscosity and diffusion, / impact energy", 1.0),
            MetricSpec("energy_budget_residual", "", "closure of E(t) - E(0) against the budgeted work"),
        ),
    )


class JetCase(Case):
    def check(self, params):
        if params["dx"] * 10 > min(params["Lx"], params["Ly"]):
            raise CaseError(f"parameter 'dx' must be <= min(Lx, Ly)/10, got {params['dx']:g} m")
        if params["t_end"] * params["u0"] >= 0.5 * params["Lx"]:
            raise CaseError("parameter 't_end' must keep the piston's travel u0 t_end below Lx/2, got "
                            f"{params['t_end'] * params['u0']:g} m for Lx = {params['Lx']:g} m")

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
        top = 2.0 * Ly + u0 * params["t_end"] * 10.0  # the jet runs up the wall
        walls = [
            Wall((0.0, top), (0.0, 0.0), name="wall"),
            Wall((-1.0, 0.0), (Lx + 1.0, 0.0), name="symmetry"),
            Wall((Lx, 0.0), (Lx, top), motion=ConstantVelocity((-u0, 0.0)), name="piston"),
        ]
        # the wall pressure profile, sampled on the wall every half spacing up to past the jet's root (Wagner:
        # the peak at (pi/2) tan(alpha) S, the jet's tip at twice that)
        reach = (4.0 + 2.5 * math.tan(alpha)) * u0 * params["t_end"]
        n_points = int(min(top, reach) / (0.5 * dx)) + 1
        points = [(0.0, k * 0.5 * dx) for k in range(n_points)]
        probes = [PointPressure("wall_pressure", points), WallForce("wall_force", "wall", 0.5 * dx)]
        eos = water(params["c0"], params)
        return Scene(name=self.name, particles=particles, eos=eos, dx=dx, t_end=params["t_end"],
                     domain=(-0.5, Lx + 1.0, -0.5, top + 1.0), walls=walls, gravity=(0.0, 0.0),
                     scheme=scheme_from(params), probes=probes, output_interval=params["t_end"] / 200.0,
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
        reach = (4.0 + 2.5 * math.tan(alpha)) * u0 * params["t_end"]
        n_points = int(reach / (0.5 * dx)) + 1
        probes = [PointPressure("wall_pressure", [(0.0, k * 0.5 * dx) for k in range(n_points)])]
        height = min(Ly, 0.5 * Lx * math.tan(alpha)) + 10.0 * u0 * params["t_end"] + 1.0
        return Scene(name=self.name, particles=particles, eos=water(params["c0"], params), dx=dx,
                     t_end=params["t_end"], domain=(-Lx - 1.0, Lx + 1.0, -height, height), walls=[],
                     gravity=(0.0, 0.0), scheme=scheme_from(params), probes=probes,
                     output_interval=params["t_end"] / 200.0,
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
        pts = np.asarray(result.scene["probes"][0]["points"])
        y = pts[:, 1]
        out = []
        for t in times:
            k = int(np.argmin(abs(probe.time - t)))
            S = params["u0"] * probe.time[k]
            out.append((probe.time[k], y / S, probe.values[k] / (1000.0 * params["u0"] ** 2)))
        return out

    @staticmethod
    def wu_solution(params):
        """Wu's self-similar solution at the case's angle (solved once, then cached on disk)."""
        from references.wu_jet import WuJet
        return WuJet(params["alpha"]).solve()

    @staticmethod
    def wetted_extent(wu):
        """y/S up to which the wall profiles are compared: 1.25 x the height where Wu's pressure falls to
        1 % of its peak (beyond, both are zero and would only dilute the error)."""
        eta = np.linspace(0.0, 4.0 * wu.peak.y_over_S + 2.0, 2001)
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
        y = np.asarray(result.scene["probes"][0]["points"])[:, 1]
        window = probe.time >= MEAN_WINDOW * params["t_end"] * (1.0 - 1e-9)
        curves = [np.interp(eta, y / (params["u0"] * t), p / (1000.0 * params["u0"] ** 2))
                  for t, p in zip(probe.time[window], probe.values[window])]
        return np.mean(curves, axis=0)

    @staticmethod
    def similarity_particles(result):
        """Particles at the end of the run in x/S, y/S, and which of them are on the free surface."""
        from ..surface import surface_particles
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
        """Mean distance (in S) of the free-surface particles to Wu's surface, within twice the peak's height
        of the impact point (2.6 S at 45 degrees, 18 S at 80).

        SPH surface particles sit about dx/2 inside the surface they represent, so the distance cannot fall
        below about dx / (2 S); it converges with dx like the surface itself."""
        from ..surface import distance_to_polyline
        xs, ys, surface = self.similarity_particles(result)
        near = surface & (np.hypot(xs, ys) <= SURFACE_RADIUS * wu.peak.y_over_S)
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
        ax.plot(eta, wu.wall_pressure(eta), "k--", lw=1.5, label="Wu, self-similar (references.wu_jet)")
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
        lim = 1.2 * SURFACE_RADIUS * wu.peak.y_over_S
        ax.set_xlim(0.0, lim)
        ax.set_ylim(0.0, lim)
        ax.set_aspect("equal")
        ax.set_xlabel("x / S")
        ax.set_ylabel("y / S")
        ax.set_title(f"free surface at t = {result.t_reached:.3g} s")
        ax.legend(fontsize=8, loc="upper right")
        paths.append(save(fig, outdir / f"{self.name}_free_surface_vs_wu.png"))
        return paths

    def score(self, result):
        params = result.parameters
        wu = self.wu_solution(params)
        metrics = []
        eta = np.linspace(0.0, self.wetted_extent(wu), 401)
        mean = self.mean_wall_profile(result, eta)
        ref = wu.wall_pressure(eta)
        peak = wu.peak.value
        l2 = float(np.sqrt(np.mean((mean - ref) ** 2)) / peak)
        worst = float(np.abs(mean - ref).max() / peak)
        window = f"mean over {MEAN_WINDOW:g} t_end <= t <= t_end, 0 <= y/S <= {eta[-1]:.3g}"
        # 15 % of the peak: the ci ladder (10 to 20 particles per S in the window) measures 11 % at
        # dx = 0.05 m and converges at order ~0.9; the thesis's finest 45-degree run (70 per S) lies on Wu's
        metrics.append(Metric("wall_pressure_l2", l2, 0.0, l2, 0.15,
                              description=f"RMS of P/(rho u0^2) - Wu over the wall, / Wu's peak ({window})"))
        # a local error is about twice the RMS one (the excess sits on the peak and at the corner)
        metrics.append(Metric("wall_pressure_max", worst, 0.0, worst, 0.3,
                              description=f"max |P/(rho u0^2) - Wu| over the wall, / Wu's peak ({window})"))
        k = int(np.argmax(mean))
        metrics.append(Metric("peak_pressure", float(mean[k]), peak, abs(mean[k] - peak) / peak, 0.15,
                              description=f"peak of the mean P/(rho u0^2) against Wu's {peak:.4f}"))
        # 20 %: the 45-degree profile is flat within 10 % of its peak over 0.7 < y/S < 1.5
        metrics.append(Metric("peak_position", float(eta[k]), wu.peak.y_over_S,
                              abs(eta[k] - wu.peak.y_over_S) / wu.peak.y_over_S, 0.2,
                              description=f"y/S of that peak against Wu's {wu.peak.y_over_S:.4f}"))
        distance = self.free_surface_distance(result, wu)
        # 0.1 S: two particle spacings at ci resolution (dx = 0.05 S at t_end), where the thin jet along
        # the wall is two particles thick
        metrics.append(Metric("free_surface_distance", distance, 0.0, distance, 0.1,
                              description=f"mean distance of free-surface particles within |r| <= "
                                          f"{SURFACE_RADIUS * wu.peak.y_over_S:.3g} S to Wu's surface at t_end, / S"))
        profiles = self.wall_profiles(result, [f * params["t_end"] for f in PROFILE_TIMES])
        grid = np.linspace(0.0, eta[-1], 61)
        curves = np.array([np.interp(grid, e, cp) for _, e, cp in profiles])
        spread = float((curves.max(axis=0) - curves.min(axis=0)).max() / peak)
        # no reference value (the exact flow has none): reported, with its order in dx
        metrics.append(Metric("self_similarity", spread, 0.0, spread, REPORTED,
                              description="max spread of P/(rho u0^2) between t = 0.5, 0.75, 1 t_end over the "
                                          "wetted wall, / Wu's peak; reported"))
        energy = result.diagnostics["energy"].values[:, 3]
        work = result.diagnostics["energy_budget"].values  # walls, viscosity, diffusion, reflections
        e0 = energy[0]
        dissipated = float(-(work[-1, 1] + work[-1, 2]) / self.impact_energy(params))
        # reported against the energy that has reached the wall, which does not depend on the domain (E(0)
        # does): the thesis's 0.05 % of E(0) with viscosity (45 deg, dx = 0.0142, a 150 m^2 jet) is about
        # 15 % of that energy
        metrics.append(Metric("energy_dissipation", dissipated, 0.0, abs(dissipated), REPORTED,
                              description="energy taken by viscosity and density diffusion by t_end, / the "
                                          "kinetic energy of the fluid that reached the wall; reported"))
        residual = float(np.abs(energy - e0 - work.sum(axis=1)).max() / e0)
        # closure of the budget: what is left is RK4's error and the non-smooth events (ghosts appearing)
        metrics.append(Metric("energy_budget_residual", residual, 0.0, residual, 1e-3,
                              description="max |E - E(0) - work of walls, viscosity, diffusion| / E(0)"))
        return metrics


JET = _jet_case()
