"""Dam break with air (thesis 5.5, after Colagrossi & Landrini 2003): the dam break of ``dambreak`` with the
tank's air modelled as a second phase.

Tank, column, gauges and the wall sensor are those of ``dambreak`` (Zhou et al. 1999). Fluids as Colagrossi &
Landrini: P0 / (rho_w g H) = 28.5 in both phases, rho_air = 1 kg/m^3, so c_w = 34.27 m/s and c_air = 484.6 m/s;
the CFL number is taken with c_air. The particles fill the whole tank on one lattice (a gap under one spacing is
left at the right wall when dx does not divide the tank) at the hydrostatic densities of their phase.

Variants, each a parameter: ``interface`` none (the thesis's Rusanov model), cohesion or chen (Chen et al.);
``top`` closed (the thesis's choice) or open; ``kernel`` gaussian or wendland. Scores: the single-phase case's
against Zhou's heights (wire gauges: the wetted length) and wall pressure on one bounded clock, and Martin &
Moyce's front, on the water only, with dambreak's bars, windows and sources (the same declarations); the total
energy (kinetic + potential + internal, both phases) must not grow by more than 1 % of the released energy
(a derivation, see ENERGY_GAIN_BAR); its loss at t_end is reported (no reference for it exists). Plots: the
interface at t sqrt(g/H) = 1.65, 4.8 and 7.36 and the energy against time.
"""

from __future__ import annotations

import math

import numpy as np

from sphbench.core.scene import Particles, Scene
from sphbench.core.scheme import Scheme
from sphbench.evaluation.falsify import NullPrediction
from sphbench.run.result import Series
from sphbench.core.walls import box_walls
from .base import G, CaseError, Column, InputSpec, MetricSpec, Parameter, snapshot_times
from .dambreak import DAMBREAK, T_END, DamBreakCase, gauge_probes, tank_metadata, tank_parameters
from .blocks import WATER_DENSITY, WATER_GAMMA, lattice
from .twophase import (AIR, WATER, air_water_phases, describe_sound_speeds, rest_densities, shared_scheme_parameters,
                       two_phase_parameters)

INTERFACE_TIMES = (1.65, 4.8, 7.36)   # t sqrt(g/H) of the thesis's interface figures
THESIS_HEIGHT = 0.6   # m, the column height H of the thesis's run (its paper rung's dt)


def _dambreak2_parameters():
    params = (
        DAMBREAK.parameter("column_height"),
        DAMBREAK.parameter("column_width"),
        *tank_parameters(),
        Parameter("background_ratio", 28.5, "", "P0 / (rho_w g H), the same P0 in both phases (C&L: 28.5)",
                  low=1.0, high=10000.0),
        *two_phase_parameters(air_density=1.0, top="closed"),
        *shared_scheme_parameters(dx=0.03, cfl=1.0, t_end=T_END, viscosity=0.0),
    )
    return params


# energy_gain's bar, a derivation and a stated choice: in the tank, closed or with an open top but no inflow,
# no force does net work on the fluid but gravity, which the potential energy holds, and every term the
# scheme adds (Rusanov/density diffusion, artificial viscosity, re-initialisation) is dissipative: the total
# cannot grow. RK4 cannot feed it either: its amplification on the imaginary axis is
# |R(iy)|^2 = 1 - y^6/72 + y^8/576 <= 1 for |y| <= 2 sqrt(2), so every mode it resolves is damped. What is
# left is the time integration's truncation error of the nonlinear flow and the energy's sampling at output
# times, which we allow up to 1 % of the released energy (chosen: ten times the energy's own output-to-output
# resolution at ci, where the released energy changes hands between kinetic and potential energy by about
# 0.1 % per 5 ms output step early on, is larger than any integration error of a stable run). A larger rise is
# energy the scheme creates.
ENERGY_GAIN_BAR = 0.01
ENERGY_GAIN_SOURCE = ("derivation: no force but gravity (held in the potential energy) works on the fluid in the "
                      "tank and every added term dissipates, and RK4 damps every resolved mode "
                      "(|R(iy)| <= 1 for |y| <= 2 sqrt 2), so the total cannot grow; the bar, 1 % of the released "
                      "energy, is a chosen allowance for the time integration's truncation error of the nonlinear "
                      "flow and the energy's sampling at outputs")


class DamBreak2Case(DamBreakCase, name="dambreak2"):
    summary = "dam break with air (two phase), against Zhou et al. (1999) heights and wall pressure"
    reference = "Zhou, De Kat & Buchner (1999) MARIN experiment (digitised); energy must not grow"
    parameters = _dambreak2_parameters()
    ladders = {
        "ci": [{"dx": 0.06}],
        "default": [{"dx": 0.03}, {"dx": 0.02}],
        # thesis: dx about 0.012 m, dt sqrt(g/H) = 8e-5
        "paper": [{"dx": 0.012, "dt": 8e-5 * math.sqrt(THESIS_HEIGHT / G)}],
    }
    metrics = (
        *DAMBREAK.metrics,
        MetricSpec("energy_gain", "", "largest rise of the total energy (kinetic + potential + internal, both "
                   "phases) above its start / released potential energy", tolerance=ENERGY_GAIN_BAR,
                   source=ENERGY_GAIN_SOURCE,
                   order_source="no order expected: the rise is zero in exact arithmetic; what is left is "
                                "the time integration's error, not a discretisation error in dx"),
        MetricSpec("energy_loss", "", "total energy lost by t_end / released potential energy",
                   source="the loss is the scheme's dissipation (Rusanov/density diffusion, "
                          "viscosity, the Chen variant's re-initialisation) plus the physical loss of the "
                          "breaking and the impacts, and no measurement of this experiment's energy exists "
                          "to bar it against",
                   order_source="no order expected: a physical loss (breaking, impact) plus numerical "
                                "dissipation, with no reference value"),
    )

    def phases(self, params):
        c_w = math.sqrt(WATER_GAMMA * params["background_ratio"] * G * params["column_height"])
        return air_water_phases(c_w, params)

    def check(self, params):
        super().check(params)
        if params["tank_length"] / params["dx"] < 20:
            raise CaseError(f"parameter 'dx' must be <= {params['tank_length'] / 20:g} m (20 spacings along the "
                            "tank)")
        if params["interface"] == "cohesion" and params["top"] == "open":
            # measured (docs/results/twophase_blowups.md): at t = 0 the air over the column accelerates at
            # 5.8e4 m/s^2 and the air as a whole is pushed up by 5.9e3 N/m against its weight, 51 N/m
            raise CaseError("parameter 'top': interface = cohesion needs top = closed: the cohesive air's pair "
                            "pressure exceeds the water's by a rho_air^2 (cohesion P0) at their interface and "
                            "only a lid holds the air against it; with an open top the air is thrown out of "
                            "the tank")
        if params["interface"] == "chen" and params["top"] == "open":
            # measured (docs/results/twophase_blowups.md): an air particle at the right wall's foot expands from
            # 0.95 to 0.69 rho0 in 40 steps at zero pressure (t = 0.63 s); closed, the air stays above 0.93 rho0
            raise CaseError("parameter 'top': interface = chen needs top = closed: with an open top the air sits "
                            "at its rest density, where Chen's floor sets its pressure (and its ghosts') to zero, "
                            "so nothing resists an air particle's expansion and the air tears below 0.7 rho0")

    def rest_pressure(self, params, x, y, phase):
        """Hydrostatic pressure: the air column's weight above, plus the water's below its surface."""
        H = params["column_height"]
        rho_air = params["air_density"]
        top = params["tank_height"]
        p_air = rho_air * G * (top - y)
        p_water = rho_air * G * (top - H) + WATER_DENSITY * G * (H - y)
        return np.where(phase == WATER, p_water, p_air)

    def build(self, params):
        H, L, dx = params["column_height"], params["column_width"], params["dx"]
        phases = self.phases(params)
        tank_x, tank_y = params["tank_length"], params["tank_height"]
        x, y = lattice(0.0, tank_x, 0.0, tank_y, dx)
        phase = np.where((x < L) & (y < H), WATER, AIR)
        rho = rest_densities(self.rest_pressure(params, x, y, phase), phase, phases)
        particles = Particles(x, y, np.zeros(x.size), np.zeros(x.size), rho, rho * dx * dx, phase)
        closed = params["top"] == "closed"
        walls = box_walls(0.0, tank_x, 0.0, tank_y if closed else 2.0 * tank_y, top=closed)
        t_scale = math.sqrt(H / G)
        shots = tuple(t * t_scale for t in INTERFACE_TIMES if t * t_scale <= params["t_end"] + 1e-12)
        shots = tuple(sorted(set(shots + snapshot_times(params))))
        return Scene(name=self.name, particles=particles, eos=phases[0].eos, dx=dx, t_end=params["t_end"],
                     domain=(-0.2, tank_x + 0.2, -0.2, 3.0 * tank_y), walls=walls, gravity=(0.0, -G),
                     scheme=Scheme.from_parameters(params), probes=gauge_probes(params), snapshot_times=shots,
                     output_interval=self.probe_interval(params), phases=phases,
                     metadata={"case": self.name, **describe_sound_speeds(phases), **tank_metadata(params)})

    def released_energy(self, params):
        """Potential energy the column can release falling to a layer over the tank floor (J/m)."""
        H, L = params["column_height"], params["column_width"]
        layer = H * L / params["tank_length"]
        return WATER_DENSITY * G * H * L * 0.5 * (H - layer)

    def inputs(self, params):
        energy = InputSpec("diagnostic", "energy", (Column("kinetic", "J/m", required=False),
                                                    Column("potential", "J/m", required=False),
                                                    Column("internal", "J/m", required=False),
                                                    Column("total", "J/m")), ("energy_gain", "energy_loss"),
                           "from t = 0 to t_end: the largest rise above the first sample and the last sample",
                           "energy of both phases per unit width: kinetic + potential + internal (the EOS's)",
                           span=(0.0, params["t_end"]))
        return (*super().inputs(params), energy)

    def score(self, result):
        metrics = super().score(result)
        params = result.parameters
        energy = result.diagnostics["energy"].column("total")
        scale = self.released_energy(params)
        gain = float(max(energy.max() - energy[0], 0.0) / scale)
        loss = float((energy[0] - energy[-1]) / scale)
        return metrics + [
            self.metric("energy_gain", params, gain, 0.0, gain),
            self.metric("energy_loss", params, loss, None, abs(loss),
                        description=f"energy lost by t = {result.diagnostics['energy'].time[-1]:.3f} s (diffusion, "
                                    "viscosity, re-initialisation, breaking) / released"),
        ]

    # ------------------------------------------------------------------------------------ falsification
    def _energy(self, params, total):
        """An energy diagnostic whose total is ``total`` (values on the run's clock); the parts are nominal."""
        t = self._times(params)
        total = np.asarray(total, float)
        values = np.column_stack((np.zeros_like(total), total, np.zeros_like(total), total))
        return {"energy": Series("energy", t, values, columns=["kinetic", "potential", "internal", "total"],
                                 unit="J/m")}

    def _start_energy(self, params):
        H, L = params["column_height"], params["column_width"]
        return WATER_DENSITY * G * H * L * 0.5 * H

    def prediction_diagnostics(self, params):
        """An independent prediction says nothing of the energy: it carries a conserved one, asked nothing."""
        return self._energy(params, np.full(self._times(params).size, self._start_energy(params)))

    def null_predictions(self, params):
        t = self._times(params)
        e0, released = self._start_energy(params), self.released_energy(params)
        conserved = self._energy(params, np.full(t.size, e0))
        nulls = [NullPrediction(n.label, self.synthetic(params, series, diagnostics=conserved), n.targets)
                 for n, (_, series) in zip(super().null_predictions(params), self.null_series(params))]
        # the exact rise is zero, so the nulls rise at the flow's own scale, the released energy
        reference = self.reference_series(params)
        arrival = float(np.interp(params["tank_length"] - 1e-9, reference["front"], t))   # the front reaches the wall
        for label, total in (
                ("total energy growing by the released energy over the run", e0 + released * t / t[-1]),
                ("total energy stepping up by 10 % of the released energy at the impact",
                 e0 + 0.1 * released * (t >= arrival)),
                ("total energy oscillating by 5 % of the released energy (period sqrt(H/g))",
                 e0 + 0.05 * released * np.sin(2 * math.pi * t / math.sqrt(params["column_height"] / G)) ** 2),
                ("total energy rising by 2 % of the released energy (twice the bar)",
                 e0 + 0.02 * released * np.minimum(t / t[-1] * 2.0, 1.0))):
            nulls.append(NullPrediction(label, self.synthetic(params, reference, diagnostics=self._energy(params, total)),
                                        ("energy_gain",)))
        return nulls

    def reference_prediction(self, params):
        """Zhou's records and Martin & Moyce's front as probes, the total energy decaying as a dissipative run's."""
        t = self._times(params)
        total = self._start_energy(params) - 0.3 * self.released_energy(params) * t / t[-1]
        barred = self.barred(params)
        return NullPrediction("Zhou et al. and Martin & Moyce as probes, energy decaying",
                              self.synthetic(params, self.reference_series(params),
                                             diagnostics=self._energy(params, total)), barred, expect="pass")

    def extra_plots(self, result, outdir, save):
        import matplotlib.pyplot as plt
        written = []
        H = result.parameters["column_height"]
        snaps = result.snapshots
        if snaps:
            fig, axes = plt.subplots(len(snaps), 1, figsize=(7, 2.6 * len(snaps)), squeeze=False)
            for ax, snap in zip(axes[:, 0], snaps):
                a = snap.arrays
                air = a["phase"] == AIR
                ax.plot(a["x"][air] / H, a["y"][air] / H, ".", ms=1, color="lightsteelblue")
                ax.plot(a["x"][~air] / H, a["y"][~air] / H, ".", ms=1.5, color="navy")
                ax.set_aspect("equal")
                ax.set_xlim(0, result.parameters["tank_length"] / H)
                ax.set_ylim(0, result.parameters["tank_height"] / H)
                ax.set_title(f"t sqrt(g/H) = {snap.time / math.sqrt(H / G):.2f}", fontsize=9)
            written.append(save(fig, outdir / f"{self.name}_interface.png"))
        e = result.diagnostics["energy"]
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.plot(e.time * math.sqrt(G / H), (e.column("total") - e.column("total")[0]) / self.released_energy(
            result.parameters), label="total (both phases)")
        ax.set_xlabel("t sqrt(g/H)")
        ax.set_ylabel("(E - E0) / released potential energy")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        written.append(save(fig, outdir / f"{self.name}_energy.png"))
        return written


DAMBREAK2 = DamBreak2Case.registered()
