"""Water column at rest in a tank (single phase): the exact weakly-compressible hydrostatic state.

Reference: ``references.hydrostatic.HydrostaticColumn`` (closed form, accurate to round-off). The particles
start on a lattice with the exact Tait density of their height, at rest; an exact scheme would keep them
there. Scores at t_end (many sound-crossing times H/c0): particle pressure against the exact profile, the
spurious speed, the force on a side wall against the integral of the exact pressure, and the free-surface
height at mid-tank.
"""

from __future__ import annotations

import math

import numpy as np

from references.hydrostatic import HydrostaticColumn

from ..probes import WallForce, WaveGauge
from ..scene import Particles, Scene
from ..scoring import Metric
from ..walls import box_walls
from .base import Case, snapshot_times, MetricSpec, Parameter, scheme_from, scheme_parameters, water

G = 9.81


def _hydrostatic_case():
    params = (
        Parameter("depth", 1.0, "m", "water depth H", low=0.0, high=100.0),
        Parameter("width", 1.0, "m", "tank width", low=0.0, high=1000.0),
        *scheme_parameters(dx=0.05, cfl=1.0, t_end=1.0),
    )
    return HydrostaticCase(
        name="hydrostatic",
        summary="water column at rest in a tank; exact weakly-compressible hydrostatics",
        reference="exact Tait hydrostatic column (references.hydrostatic), round-off accurate",
        parameters=params,
        ladders={
            "ci": [{"dx": 0.1}, {"dx": 0.05}, {"dx": 0.025}],
            "default": [{"dx": 0.05}, {"dx": 0.025}, {"dx": 0.0125}],
            "paper": [{"dx": 0.04}, {"dx": 0.02}, {"dx": 0.01}],
        },
        metrics=(
            MetricSpec("pressure_error", "", "RMS of particle pressure minus exact, / (rho0 g H)", 1.0),
            MetricSpec("spurious_speed", "", "max particle speed at t_end / sqrt(g H)"),
            MetricSpec("wall_force_error", "", "|F_left - F_exact| / F_exact", 1.0),
            MetricSpec("surface_error", "", "|free surface at mid-tank - H| / dx"),
        ),
    )


class HydrostaticCase(Case):
    def reference_for(self, params):
        c0 = self.sound_speed(params)
        return HydrostaticColumn(depth=params["depth"], rho0=1000.0, c0=c0, gamma=7.0,
                                 eos="linear" if params["linear_eos"] else "tait", g=G)

    @staticmethod
    def sound_speed(params):
        return params["sound_speed_factor"] * math.sqrt(2.0 * G * params["depth"])

    def check(self, params):
        from .base import CaseError
        for side in ("depth", "width"):
            if params[side] < 4 * params["dx"]:
                raise CaseError(f"parameter 'dx' must be <= {side}/4 = {params[side] / 4:g} m, got {params['dx']:g}")

    def build(self, params):
        H, W, dx = params["depth"], params["width"], params["dx"]
        ref = self.reference_for(params)
        xs = np.arange(0.5 * dx, W, dx)
        ys = np.arange(0.5 * dx, H, dx)
        particles = Particles.lattice(xs, ys, dx, lambda x, y: ref.density(y))
        walls = box_walls(0.0, W, 0.0, 2.0 * H)
        probes = [WallForce("left_wall_force", "left", 0.25 * dx), WaveGauge("surface", 0.5 * W, 0.0, 2.0 * H, 0.1 * dx)]
        return Scene(name=self.name, particles=particles, eos=water(self.sound_speed(params), params), dx=dx,
                     t_end=params["t_end"], domain=(-0.5 * W, 1.5 * W, -0.5 * H, 3.0 * H), walls=walls,
                     gravity=(0.0, -G), scheme=scheme_from(params), probes=probes, snapshot_times=snapshot_times(params),
                     output_interval=params["t_end"] / 100.0, metadata={"case": self.name})

    def exact_wall_force(self, params):
        """Integral of the exact pressure over the depth (N/m)."""
        ref = self.reference_for(params)
        y = np.linspace(0.0, params["depth"], 2001)
        return float(np.trapezoid(ref.pressure(y), y))

    def reference_curves(self, result):
        params = result.parameters
        t = result.probes["surface"].time
        return {"left_wall_force": [(t, np.full(t.size, self.exact_wall_force(params)), "exact hydrostatic force")],
                "surface": [(t, np.full(t.size, params["depth"]), "still-water depth H")]}

    def extra_plots(self, result, outdir, save):
        import matplotlib.pyplot as plt
        params = result.parameters
        fin = result.final_state
        eos = water(self.sound_speed(params), params)
        y = np.linspace(0.0, params["depth"], 200)
        fig, ax = plt.subplots(figsize=(5, 6))
        ax.plot(eos.pressure(fin["rho"]), fin["y"], ".", ms=3, label=f"SPH particles, t = {result.t_reached:.3g} s")
        ax.plot(self.reference_for(params).pressure(y), y, "k-", label="exact (Tait)")
        ax.set_xlabel("P (Pa)")
        ax.set_ylabel("y (m)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        return [save(fig, outdir / f"{self.name}_pressure_profile.png")]

    def score(self, result):
        params = result.parameters
        H, dx = params["depth"], params["dx"]
        ref = self.reference_for(params)
        fin = result.final_state
        eos = water(self.sound_speed(params), params)
        p_sph = eos.pressure(fin["rho"])
        inside = fin["y"] <= H
        p_exact = np.zeros_like(p_sph)
        p_exact[inside] = ref.pressure(np.clip(fin["y"][inside], 0.0, H))
        scale = 1000.0 * G * H
        p_err = float(np.sqrt(np.mean((p_sph - p_exact) ** 2)) / scale)
        speed = float(np.hypot(fin["u"], fin["v"]).max() / math.sqrt(G * H))
        f_exact = self.exact_wall_force(params)
        force = result.probes["left_wall_force"].values[-1, 0]
        surface = result.probes["surface"].values[-1, 0]
        return [
            # 2 % of rho g H: an order below the particle-scale pressure jump rho g dx at ci resolution
            Metric("pressure_error", p_err, 0.0, p_err, 0.02, description="RMS(P - P_exact) / (rho0 g H)"),
            # 1 % of sqrt(gH): far below the flow speeds the benchmarks resolve
            Metric("spurious_speed", speed, 0.0, speed, 0.01, description="max |u| / sqrt(g H) at t_end"),
            Metric("wall_force_error", float(force), f_exact, abs(force - f_exact) / f_exact, 0.03, unit="N/m",
                   description="force on the left wall against the exact pressure integral"),
            Metric("surface_error", float(surface), H, abs(surface - H) / dx, 0.5, unit="m",
                   description="free surface at mid-tank against H, in particle spacings"),
        ]


HYDROSTATIC = _hydrostatic_case()
