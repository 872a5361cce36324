"""Dam break against a wall (single phase): Zhou, De Kat & Buchner (1999), MARIN experiment.

A water column L = 1.2 m wide and H = 0.6 m high collapses in a tank 3.22 m long (CASES.md section 8, the
set-up of Colagrossi & Landrini 2003). Recorded: water heights at x = 2.725 m (H1) and 2.228 m (H2), the
pressure on the right wall from a sensor modelled as its 90 mm diameter centred 0.160 m above the floor
(the thesis's 0.115 m is its lower edge), and the surge front.

References (``references.data``, digitised, never committed): Zhou's three series, whose clock origin is
arbitrary, so each is aligned in time before it is scored (a first guess from the arrival of the water, then
the least-squares shift within +-0.15 s of it, over a window after arrival); and Martin & Moyce's surge-front
positions, whose clock starts at the release. Scores are RMS differences over the window, in units of H
(heights, front) and rho g H (pressure).
"""

from __future__ import annotations

import math

import numpy as np

from ..probes import FrontPosition, WallSensor, WaveGauge
from ..scene import Particles, Scene
from ..scoring import Metric, align_by_threshold, align_time, series_errors
from ..walls import box_walls
from .base import Case, snapshot_times, CaseError, MetricSpec, Parameter, scheme_from, scheme_parameters, water

G = 9.81
TANK_LENGTH = 3.22
TANK_HEIGHT = 1.8
GAUGES = {"H1": 2.725, "H2": 2.228}
SENSOR_CENTRE = 0.160
SENSOR_DIAMETER = 0.090
WINDOW = 1.4          # s of signal scored after the water arrives
SEARCH = 0.15         # s either side of the arrival-based shift


def _dambreak_case():
    params = (
        Parameter("column_height", 0.6, "m", "initial water column height H", low=0.0, high=TANK_HEIGHT),
        Parameter("column_width", 1.2, "m", "initial water column width L", low=0.0, high=TANK_LENGTH),
        # Rusanov with artificial viscosity, the scheme the thesis keeps (chapter 3): without viscosity the
        # wall pressure of a coarse run is dominated by acoustic noise
        *scheme_parameters(dx=0.03, cfl=1.0, t_end=2.0, viscosity=0.02),
    )
    return DamBreakCase(
        name="dambreak",
        summary="dam break on a wall, against Zhou et al. (1999) heights and wall pressure",
        reference="Zhou, De Kat & Buchner (1999) MARIN experiment (digitised); Martin & Moyce (1952) front",
        parameters=params,
        ladders={
            "ci": [{"dx": 0.04}, {"dx": 0.03}, {"dx": 0.02}],
            "default": [{"dx": 0.024}, {"dx": 0.016}, {"dx": 0.012}],
            "paper": [{"dx": 0.012}],
        },
        metrics=(
            MetricSpec("H1_error", "", "RMS water height error at x = 2.725 m / H (aligned)"),
            MetricSpec("H2_error", "", "RMS water height error at x = 2.228 m / H (aligned)"),
            MetricSpec("P2_error", "", "RMS wall pressure error / (rho g H) (aligned)"),
            MetricSpec("front_error", "", "RMS surge-front position error / H against Martin & Moyce"),
        ),
    )


class DamBreakCase(Case):
    @staticmethod
    def sound_speed(params):
        # c0 = factor * sqrt(2 g H), the largest (free-fall) speed: 34.3 m/s for the default factor 10,
        # Colagrossi & Landrini's c_w
        return params["sound_speed_factor"] * math.sqrt(2.0 * G * params["column_height"])

    def check(self, params):
        if params["column_height"] < 4 * params["dx"] or params["column_width"] < 4 * params["dx"]:
            raise CaseError("parameter 'dx' must be <= a quarter of the column height and width, "
                            f"got {params['dx']:g} m")

    def build(self, params):
        H, L, dx = params["column_height"], params["column_width"], params["dx"]
        c0 = self.sound_speed(params)
        eos = water(c0, params)
        from references.hydrostatic import HydrostaticColumn
        column = HydrostaticColumn(depth=H, rho0=1000.0, c0=c0, gamma=7.0,
                                   eos="linear" if params["linear_eos"] else "tait", g=G)
        particles = Particles.lattice(np.arange(0.5 * dx, L, dx), np.arange(0.5 * dx, H, dx), dx,
                                      lambda x, y: column.density(y))
        walls = box_walls(0.0, TANK_LENGTH, 0.0, TANK_HEIGHT)
        probes = [WaveGauge(name, x, 0.0, TANK_HEIGHT, 0.1 * dx) for name, x in GAUGES.items()]
        probes += [WallSensor("P2", "right", SENSOR_CENTRE, SENSOR_DIAMETER), FrontPosition("front", dx)]
        return Scene(name=self.name, particles=particles, eos=eos, dx=dx, t_end=params["t_end"],
                     domain=(-0.2, TANK_LENGTH + 0.2, -0.2, 3.0 * TANK_HEIGHT), walls=walls, gravity=(0.0, -G),
                     scheme=scheme_from(params), probes=probes, snapshot_times=snapshot_times(params), output_interval=0.005,
                     metadata={"tank": [TANK_LENGTH, TANK_HEIGHT], "gauges": GAUGES,
                               "sensor": {"wall": "right", "centre": SENSOR_CENTRE, "diameter": SENSOR_DIAMETER}})

    def score(self, result):
        from references.data import load_zhou_dambreak, martin_moyce_front_dimensional

        params = result.parameters
        H, L = params["column_height"], params["column_width"]
        zhou = load_zhou_dambreak()
        metrics = []
        for name, series, scale, level in (("H1", zhou.h1, H, 0.05 * H), ("H2", zhou.h2, H, 0.05 * H),
                                           ("P2", zhou.p2, 1000.0 * G * H, 0.2 * 1000.0 * G * H)):
            t = result.probes[name].time
            sim = np.nan_to_num(result.probes[name].values[:, 0], nan=0.0)
            metrics.append(_aligned_metric(name, t, sim, series.t, series.values, scale, level,
                                           tolerance=TOLERANCES[name]))
        t_mm, x_mm = martin_moyce_front_dimensional(H, L)
        front = result.probes["front"]
        keep = t_mm <= front.time[-1]
        if keep.sum() >= 2:
            err = series_errors(front.time, front.values[:, 0], t_mm[keep], x_mm[keep], scale=H)
            metrics.append(Metric("front_error", err.l2, 0.0, err.l2, TOLERANCES["front"],
                                  description="RMS front position error / H against Martin & Moyce (1952)"))
        return metrics

    def reference_curves(self, result):
        """Zhou's series on the simulation's clock (shifted as the scores shift them) for the plots."""
        from references.data import load_zhou_dambreak, martin_moyce_front_dimensional
        params = result.parameters
        H = params["column_height"]
        zhou = load_zhou_dambreak()
        curves = {}
        for name, series, scale, level in (("H1", zhou.h1, H, 0.05 * H), ("H2", zhou.h2, H, 0.05 * H),
                                           ("P2", zhou.p2, 1000.0 * G * H, 0.2 * 1000.0 * G * H)):
            t = result.probes[name].time
            sim = np.nan_to_num(result.probes[name].values[:, 0], nan=0.0)
            shift = _best_shift(t, sim, series.t, series.values, scale, level)
            if math.isfinite(shift):
                curves[name] = [(series.t - shift, series.values, "Zhou et al. (1999), aligned")]
        t_mm, x_mm = martin_moyce_front_dimensional(H, params["column_width"])
        curves["front"] = [(t_mm, x_mm, "Martin & Moyce (1952), width scaling")]
        return curves


# Yardstick: the published VoF simulation of this experiment (Abdolmaleki et al. 2004, digitised beside
# Zhou's data), scored exactly as an SPH run is (same alignment, window and norm). Its errors, recomputed from
# the data by tests/test_dambreak.py, are H1 0.125 H, H2 0.053 H and P2 0.262 rho g H. A ci-resolution SPH
# run passes when it is no more than 1.5 times as far from the experiment as that VoF run. The front's
# reference is Martin & Moyce's square-column series scaled by the column width, only indicative for
# H/W = 1/2 (references.data.load_martin_moyce_front): its bar, 0.3 H, is that scaling's own spread.
VOF_ERRORS = {"H1": 0.125, "H2": 0.053, "P2": 0.262}
TOLERANCES = {**{k: round(1.5 * v, 3) for k, v in VOF_ERRORS.items()}, "front": 0.3}


def _alignment(t, sim, t_ref, ref, scale, level):
    """Clock shift (t_sim + shift = t_ref) and errors: a first guess from the arrival of the water, then
    least squares within +-SEARCH over a window after arrival. None when the water never arrives."""
    arrival_sim = align_by_threshold(t, sim, level)
    arrival_ref = align_by_threshold(t_ref, ref, level)
    if not (math.isfinite(arrival_sim) and math.isfinite(arrival_ref)):
        return None
    guess = arrival_ref - arrival_sim
    window = (arrival_ref - 0.1, min(arrival_ref + WINDOW, t[-1] + guess - SEARCH))
    return align_time(t, sim, t_ref, ref, (guess - SEARCH, guess + SEARCH), window=window, scale=scale)


def _best_shift(t, sim, t_ref, ref, scale, level):
    best = _alignment(t, sim, t_ref, ref, scale, level)
    return math.nan if best is None else best.shift


def _aligned_metric(name, t, sim, t_ref, ref, scale, level, tolerance):
    """RMS error / scale after aligning the reference clock (see ``_alignment``)."""
    best = _alignment(t, sim, t_ref, ref, scale, level)
    if best is None:
        return Metric(f"{name}_error", math.nan, None, math.nan, tolerance,
                      description=f"{name}: the water never reached the probe (or the reference)")
    return Metric(f"{name}_error", best.errors.l2, 0.0, best.errors.l2, tolerance,
                  description=f"RMS error / scale at {name} after a clock shift of {best.shift:.3f} s")


DAMBREAK = _dambreak_case()
