"""Triangular liquid jet (wedge) hitting a wall: thesis chapter 3, reference Wu (2007).

Geometry of thesis Fig. 3.5: the wedge 0 < y < x tan(alpha), capped at y = Ly, for 0 < x < Lx, moves at u0
along -x; its tip touches the fixed wall x = 0 at t = 0. A piston wall at x = Lx moves with the fluid and
keeps the far velocity uniform; y = 0 is a symmetry plane (a slip wall); no gravity. The flow is self-similar
in x/S, y/S with S = u0 t, so the wall pressure P/(rho u0^2) is a function of y/S alone.

The ``ci`` ladder uses a 3 m x 3 m wedge (3 S at t = 0.2 s) instead of the thesis's 10 m x 10 m at 45 degrees:
the piston and the cap are then 3 S from the impact, close enough to be felt by the wall pressure at y/S > 2
by the end of the run; the case reports the errors, and the ``paper`` ladder uses the thesis's domains.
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

# thesis Table 3.1 (c0 in m/s, domain in m); dx ladders are the table's
THESIS = {
    45.0: {"Lx": 10.0, "Ly": 10.0, "c0": 200.0, "dx": (0.05, 0.04, 0.03, 0.02, 0.01414)},
    60.0: {"Lx": 25.0, "Ly": 17.5, "c0": 300.0, "dx": (0.05, 0.025, 0.0125)},
    80.0: {"Lx": 50.0, "Ly": 30.0, "c0": 800.0, "dx": (0.05, 0.03125, 0.025)},
}
PROFILE_TIMES = (0.1, 0.15, 0.2)   # s: the self-similarity check compares the wall profiles at these times


def _jet_case():
    params = (
        Parameter("alpha", 45.0, "deg", "angle between the free surface and the symmetry axis", low=0.0, high=89.9),
        Parameter("u0", 5.0, "m/s", "jet speed", low=0.0, high=100.0),
        Parameter("Lx", 3.0, "m", "wedge length (piston position at t = 0)", low=0.0, high=200.0),
        Parameter("Ly", 3.0, "m", "cap of the wedge's height", low=0.0, high=200.0),
        Parameter("c0", 200.0, "m/s", "numerical sound speed", low=0.0, high=1e4),
        *[p for p in scheme_parameters(dx=0.05, cfl=1.0, t_end=0.2, viscosity=0.0)
          if p.name not in ("sound_speed_factor",)],
    )
    paper = []
    for alpha, row in THESIS.items():
        paper += [{"alpha": alpha, "Lx": row["Lx"], "Ly": row["Ly"], "c0": row["c0"], "dx": dx} for dx in row["dx"]]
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
            MetricSpec("wall_pressure_l2", "", "RMS of P/(rho u0^2) minus Wu's over the wetted wall, y/S", 1.0),
            MetricSpec("peak_pressure", "", "relative error of the peak P/(rho u0^2)"),
            MetricSpec("self_similarity", "", "spread of P/(rho u0^2)(y/S) between t = 0.1, 0.15, 0.2 s", 1.0),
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
        # the wall pressure profile, sampled on the wall every half spacing
        n_points = int(min(top, 12.0 * u0 * params["t_end"]) / (0.5 * dx)) + 1
        points = [(0.0, k * 0.5 * dx) for k in range(n_points)]
        probes = [PointPressure("wall_pressure", points), WallForce("wall_force", "wall", 0.5 * dx)]
        eos = water(params["c0"], params)
        return Scene(name=self.name, particles=particles, eos=eos, dx=dx, t_end=params["t_end"],
                     domain=(-0.5, Lx + 1.0, -0.5, top + 1.0), walls=walls, gravity=(0.0, 0.0),
                     scheme=scheme_from(params), probes=probes, output_interval=params["t_end"] / 200.0,
                     snapshot_times=tuple(sorted(set(snapshot_times(params)) | {params["t_end"]})),
                     metadata={"volume_error": self.volume_error(params, particles.count)}, energy_budget=True)

    @staticmethod
    def volume_error(params, n_particles):
        """Particle volume against the wedge's area (the thesis quotes 0.2 % for its layout)."""
        alpha = math.radians(params["alpha"])
        Lx, Ly = params["Lx"], params["Ly"]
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

    def score(self, result):
        params = result.parameters
        metrics = []
        profiles = self.wall_profiles(result, PROFILE_TIMES)
        grid = np.linspace(0.0, 3.0, 61)
        curves = np.array([np.interp(grid, eta, cp) for _, eta, cp in profiles])
        peak = max(curves.max(), 1e-12)
        spread = float((curves.max(axis=0) - curves.min(axis=0)).max() / peak)
        # no reference value (the thesis shows the profiles only): reported, with its order in dx
        metrics.append(Metric("self_similarity", spread, 0.0, spread, REPORTED,
                              description="max spread of P/(rho u0^2) between t = 0.1, 0.15, 0.2 s over "
                                          "0 <= y/S <= 3, / peak; reported"))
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
