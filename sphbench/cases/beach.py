"""Breaking solitary wave on a beach and a vertical wall (thesis 4.4-4.5, 5.6): Kimmoun et al.'s impact.

Flume (CASES.md section 4): a piston wave-maker at x = 0 following Goring's law, a flat bottom to the toe at
x = 3.95 m, a 1/14.85 slope of 10.55 m rising 0.7104 m, and a vertical wall at x = 14.5 m. Single phase (open
top) or two phase (air above the water, closed top at 3 m, ``model = two_phase``, ``sphbench.cases.twophase``).
Depth and amplitude are parameters: the experiment's h = 0.7185 m, a = 0.0864 m; the thesis's calibrated
single-phase h = 0.713 m (the default). c_w = 10 sqrt(g (h + a)) = 28 m/s.

Probes: the pressure sensors P11, P10 and P9 on the wall, 53, 73 and 93 mm above the end of the slope, each the
mean over a 6 mm face (the thesis does not give the transducers' size; 6 mm is that of a typical flush
miniature transducer, a parameter); the wave gauge at x = 2.8 m; the run-up on the wall; the horizontal force
on the wall; the crest (the highest water particle) and the largest water speed within 0.5 m of the wall.
Particle snapshots every ``shape_interval`` from ``shape_from`` give the wave's shape for the impact type.

Impact clock: the onset is found from P10 by ``sphbench.evaluation.impact.impact_onset`` (the first peak above 20 mbar,
the foot of its rise at a tenth of it), counting only crossings inside the wave's arrival window at the wall
(``arrival_window``: the crest at its flat-bottom celerity along the whole flume at the earliest, at the
linear long-wave speed over the slope at the latest; 8.39 to 12.14 s at the defaults), and every score is
taken on the relative time t - onset, as the thesis does with its t_sim = 8.88 s (single phase) and 8.953 s
(two phase). A run with no crossing in the window has no impact: the scores on the clock are NaN (they fail
a bar); a run that ends before the window opens is not scored on them. Scores: the run-up against the
experiment's lower bound (one-sided); the values the thesis reads "about X" off its figures, with no stated
uncertainty, reported against ``references.kimmoun.EXPERIMENT`` (error = the relative distance); the
spurious single-phase peaks near 0.025 and 0.035 s (counted; in two phase there must be none), and the impact
type from the wave's shape at the onset (``sphbench.evaluation.impact.classify_impact`` on the free surface
within 1 m of the wall, the level line of the water's colour, back-steps shorter than dx dropped as disorder;
the experiment's is "air pocket"). The coarse ``ci`` rung tests the machinery (tens of particles per wave
height would be needed to approach the experiment: the thesis used 0.0015 to 0.0025 m, millions of particles
and thousands of processor-hours, ``references.kimmoun.THESIS_COST``); the particle count, steps and wall time
of every run are in its result file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from references import kimmoun

from sphbench.evaluation.impact import classify_impact, impact_onset, spurious_peaks, window_statistic
from sphbench.run.probes import Probe, RunUp, WallForce, WallSensor, WaveGauge
from sphbench.core.scene import Particles, Scene
from sphbench.core.scheme import Scheme
from sphbench.evaluation.surface import surface_contour
from sphbench.core.walls import Wall
from .base import (G, Case, CaseError, Column, MetricSpec, Parameter, particles_input, probe_input,
                   scheme_parameters)
from .chaotic import chaotic_if as _chaotic_if   # every barred record is chaotic (measured)
from .blocks import goring_piston_wall, lattice, water, water_at_rest
from .twophase import AIR, WATER, air_water_phases, describe_sound_speeds, rest_densities, two_phase_parameters

if TYPE_CHECKING:
    from sphbench.evaluation.falsify import NullPrediction

LENGTH = kimmoun.GEOMETRY["flume_length"]
SLOPE = kimmoun.GEOMETRY["slope"]
SLOPE_LENGTH = kimmoun.GEOMETRY["slope_length"]
TOE = LENGTH - SLOPE_LENGTH                     # 3.95 m
RISE = SLOPE_LENGTH * SLOPE                     # 0.7104 m
TOP = kimmoun.GEOMETRY["closed_top_two_phase"]  # 3 m: the closed top of the two-phase runs, the wall's height
ONSET_THRESHOLD = 20.0 * kimmoun.MBAR           # Pa: far above the approach's hydrostatic rise at P10
# the solids the impact shape's surface ends at and lies on: (a point, the unit normal into the solid)
WALL_SOLID = (LENGTH, 0.0, 1.0, 0.0)
SLOPE_SOLID = (TOE, 0.0, SLOPE / math.hypot(SLOPE, 1.0), -1.0 / math.hypot(SLOPE, 1.0))


NO_ORDER = ("no order expected: an experiment against a model (single phase without air, or two phase) at "
            "resolutions far coarser than the thesis's; the model error dominates")


def _beach_metric(name, unit, doc, tolerance=None, *, source, **kw) -> MetricSpec:
    """A metric of the beach: each compares a model with the experiment, so none expects an order (NO_ORDER)."""
    return MetricSpec(name, unit, doc, tolerance, source=source, expected_order=None, order_source=NO_ORDER, **kw)


def _band_spec(record) -> MetricSpec:
    """A value the thesis reports for the experiment: barred where it writes a band or a lower bound (error 0
    inside), reported where it gives a figure reading with no uncertainty or an upper bound alone."""
    where = f"{record.source}: {record.note}"
    if record.low is not None and record.high is not None:
        tolerance, source = 0.0, (f"the experiment's band [{record.low}, {record.high}] {record.unit} "
                                  f"(references.kimmoun, {where}); bar 0 on the distance outside it / the value")
    elif record.low is not None:
        tolerance, source = 0.0, (f"the experiment's lower bound {record.low} {record.unit} (references.kimmoun, "
                                  f"{where}); judged one-sided: error = (bound - value) / bound below it, 0 at "
                                  "or above it")
    elif record.high is not None:
        tolerance, source = None, (f"only the bound {record.high} {record.unit} is written ({where}); zero, "
                                   "halved and flat records all lie under it, so it cannot discriminate")
    else:
        tolerance, source = None, (f"a reading of {record.value} {record.unit} off a figure ({where}): neither "
                                   "the thesis nor its digest states its uncertainty or the experiment's "
                                   "repeatability, so no bar can be defended; error = the relative distance")
    return _beach_metric(record.name, record.unit, where, tolerance, source=source,
                         **_chaotic_if(tolerance is not None))


def arrival_window(depth, amplitude, k_lambda):
    """The span (s) in which the solitary wave's crest can reach the wall, from Goring's phase (the crest
    passes x at (x + k_lambda / k) / c on the flat bottom, c = sqrt(g (h + a))). Earliest: the crest keeps c
    along the whole flume (shoaling under Green's law keeps d + H <= h + a down to d ~ 0.04 m, and the
    experiment's jet, 2.5 m/s at impact, is slower than c). Latest: over the slope the crest is no slower than
    the linear long wave sqrt(g d), d = h - s (x - toe): integral dx / sqrt(g d) = 2 (sqrt(h) - sqrt(h - rise)) /
    (s sqrt(g))."""
    k = math.sqrt(3.0 * amplitude / (4.0 * depth ** 3))
    c = math.sqrt(G * (depth + amplitude))
    shift = k_lambda / k
    slope_time = 2.0 * (math.sqrt(depth) - math.sqrt(depth - RISE)) / (SLOPE * math.sqrt(G))
    return (LENGTH + shift) / c, (TOE + shift) / c + slope_time


def gauge_crest_time(depth, amplitude, k_lambda):
    """When Goring's crest passes the wave gauge (s): the window's clock, which a run's gauge checks."""
    k = math.sqrt(3.0 * amplitude / (4.0 * depth ** 3))
    return (kimmoun.GEOMETRY["gauge_x"] + k_lambda / k) / math.sqrt(G * (depth + amplitude))


def bottom(x):
    """Height of the flume's bottom at abscissa x (m)."""
    return np.where(np.asarray(x) < TOE, 0.0, (np.asarray(x) - TOE) * SLOPE)


def clear_of_bottom(x, y, dx):
    """Which lattice centres lie half a spacing clear of the bottom, measured along its normal."""
    cos = np.where(x < TOE, 1.0, 1.0 / math.sqrt(1.0 + SLOPE ** 2))
    return (y - bottom(x)) * cos >= 0.5 * dx - 1e-9


def wall_foot_gap(params) -> float:
    """How far from the wall the two-phase lattice's last water particle lies (m): over the slope's last metres
    the still water is thinner than half a spacing clear of the bottom allows, and the lattice leaves it to the
    air. Only the lattice's rows up to the water line are built: ``particles``'s rows, whatever its top."""
    h, dx = params["depth"], params["dx"]
    x, y = lattice(0.0, LENGTH, 0.0, h + dx, dx)
    wet = clear_of_bottom(x, y, dx) & (y < h)
    return LENGTH - float(x[wet].max()) if wet.any() else LENGTH - TOE


def _beach_parameters():
    params = (
        Parameter("depth", kimmoun.GEOMETRY["depth_single_phase"], "m",
                  "still-water depth h over the flat bottom (experiment 0.7185, thesis single phase 0.713)",
                  low=0.5, high=1.0),
        Parameter("amplitude", kimmoun.GEOMETRY["amplitude"], "m", "solitary-wave amplitude a", low=0.0, high=0.3),
        Parameter("k_lambda", 3.8, "", "Goring start shift k lambda (thesis 3.8)", low=0.0, high=20.0),
        Parameter("model", "single_phase", "", "single phase (open top) or two phase (air, closed top at 3 m)",
                  choices=("single_phase", "two_phase")),
        Parameter("sensor_diameter", 0.006, "m", "diameter of the pressure sensors' face (not in the thesis)",
                  low=0.0, high=0.05),
        Parameter("shape_from", 7.5, "s", "first instant of the shape snapshots", low=0.0, low_inclusive=True),
        Parameter("shape_interval", 0.02, "s", "interval of the shape snapshots", low=0.0),
        Parameter("output_interval", 0.001, "s", "probe sampling interval (impact peaks last ~1 ms)", low=0.0),
        *[p for p in scheme_parameters(dx=0.05, cfl=1.0, t_end=9.5) if p.name != "snapshots"],
        *two_phase_parameters(air_density=1.29, top=None),   # model = two_phase: the top is closed at 3 m
    )
    return params


@dataclass
class CrestProbe(Probe):
    """The crest (the highest water particle: x, y) and the largest water speed within 0.5 m of the wall."""

    name: str
    x_wall: float
    unit: str = "m, m, m/s"

    @property
    def columns(self):
        return ["crest_x", "crest_y", "max_speed_near_wall"]

    def evaluate(self, ctx):
        x, y, u, v, _ = ctx.state
        water_ = np.ones(x.size, bool) if ctx.phase is None else ctx.phase == WATER
        k = np.nonzero(water_)[0][np.argmax(y[water_])]
        near = water_ & (x > self.x_wall - 0.5)
        speed = float(np.hypot(u[near], v[near]).max()) if near.any() else 0.0
        return np.array([x[k], y[k], speed])


class BeachCase(Case, name="beach"):
    summary = "solitary wave breaking on a 1/14.85 beach against a wall (Kimmoun et al.), single or two phase"
    reference = ("values the thesis reports for Kimmoun et al.'s experiment, with their windows and the bounds "
                 "it writes (references.kimmoun); impact clock from the wall pressure within the wave's "
                 "arrival window")
    parameters = _beach_parameters()
    ladders = {
        "ci": [{"dx": 0.05}],
        "default": [{"dx": 0.01}, {"dx": 0.005}],
        # Table 4.2 (single phase, h = 0.713) and Table 5.3 (two phase, the experiment's h)
        "paper": [{"dx": 0.0025, "dt": 1e-4}, {"dx": 0.002, "dt": 5e-5}, {"dx": 0.0015, "dt": 2e-5},
                  {"dx": 0.005, "dt": 1.5e-5, "model": "two_phase", "depth": 0.7185},
                  {"dx": 0.004, "dt": 1e-5, "model": "two_phase", "depth": 0.7185},
                  {"dx": 0.003, "dt": 6e-6, "model": "two_phase", "depth": 0.7185}],
    }
    metrics = (tuple(_band_spec(r) for r in kimmoun.EXPERIMENT)
        + (_beach_metric("spurious_peaks", "", "peaks near t = 0.025, 0.035 s above 1.5 x the P10 plateau",
                         lambda p: 0.0 if p["model"] == "two_phase" else None,
                         source="two phase: the experiment's P10 shows no such peak (thesis 4.4.5, 5.6: they are the "
                                "single-phase model's air cavity closing without air), bar 0 peaks; single phase: "
                                "reported, the peaks are the model's known defect (the thesis's single-phase SPH has "
                                "two)"),
           _beach_metric("impact_type", "", "0 slosh, 1 flip-through, 2 air pocket, 3 aerated (experiment: 2)",
                         source="the type comes from this suite's heuristic classification of the water's free "
                                "surface, a level line of its colour (sphbench.evaluation.impact.classify_impact), "
                                "never checked against the experiment's images at any resolution; an ordinal code has "
                                "no error scale"),
           _beach_metric("onset", "s", "simulated time of the impact onset (thesis 8.88 / 8.953 s)",
                         source="8.88 s (single phase) and 8.953 s (two phase) are the thesis's own SPH "
                                "onsets, not measurements, and neither the thesis nor its digest states the "
                                "experiment's clock or how its paddle and pressure records were synchronised, so no "
                                "bar on the absolute time can be defended; every other score is on t - onset")))

    def two_phase(self, params) -> bool:
        return params["model"] == "two_phase"

    def sound_speed(self, params):
        return params["sound_speed_factor"] * math.sqrt(G * (params["depth"] + params["amplitude"]))

    def piston(self, params):
        from references.soliton import GoringPiston, SolitaryWave
        wave = SolitaryWave(params["amplitude"], params["depth"], g=G, theory="first")
        return GoringPiston(wave, k_lambda=params["k_lambda"])

    def check(self, params):
        if params["amplitude"] >= 0.78 * params["depth"]:
            raise CaseError(f"parameter 'amplitude' must be < 0.78 h = {0.78 * params['depth']:g} m (a solitary "
                            f"wave breaks beyond), got {params['amplitude']:g}")
        if params["dx"] > params["depth"] / 6:
            raise CaseError(f"parameter 'dx' must resolve the depth with >= 6 particles (<= "
                            f"{params['depth'] / 6:g} m), got {params['dx']:g}")
        if params["depth"] <= RISE:
            raise CaseError(f"parameter 'depth' must exceed the slope's rise {RISE:g} m (water at the wall)")
        gap = wall_foot_gap(params) if self.two_phase(params) and params["interface"] == "chen" else 0.0
        if gap > params["dx"]:
            # measured (docs/results/twophase_blowups.md): six round-off twins at dx = 0.1 m, each torn below
            # 0.7 rho0 at the wall's foot between t = 3.2 and 3.8 s, and none with the symmetric gradient; the
            # thesis's two-phase beach is Rusanov's
            raise CaseError(f"parameter 'dx': interface = chen on the two-phase beach needs water at the wall's "
                            f"foot, where the still water is {params['depth'] - RISE:.3g} m deep; at dx = "
                            f"{params['dx']:g} the last water particle is {gap:.3g} m from the wall and the air fills "
                            "the corner of the slope and the wall, where Chen's plain pressure gradient drives air "
                            "particles into the walls at tens of m/s and its floor leaves one thrown back without "
                            "pressure below rho0, so nothing resists its expansion")

    def walls(self, params):
        walls = [
            goring_piston_wall(self.piston(params), TOP),
            Wall((-1.0, 0.0), (TOE, 0.0), name="bottom"),
            Wall((TOE, 0.0), (LENGTH, RISE), name="slope"),
            Wall((LENGTH, RISE), (LENGTH, TOP), name="wall"),
        ]
        if self.two_phase(params):
            walls.append(Wall((LENGTH, TOP), (-1.0, TOP), name="top"))
        return walls

    def particles(self, params, phases=None):
        h, dx = params["depth"], params["dx"]
        x, y = lattice(0.0, LENGTH, 0.0, TOP if self.two_phase(params) else h, dx)
        keep = clear_of_bottom(x, y, dx)
        x, y = x[keep], y[keep]
        if phases is None:
            wet = y < h
            x, y = x[wet], y[wet]
            rho = water_at_rest(h, self.sound_speed(params), params).density(y)
            return Particles(x, y, np.zeros(x.size), np.zeros(x.size), rho, rho * dx * dx)
        phase = np.where(y < h, WATER, AIR)
        rho_air = params["air_density"]
        p = np.where(phase == WATER, rho_air * G * (TOP - h) + 1000.0 * G * (h - y), rho_air * G * (TOP - y))
        rho = rest_densities(p, phase, phases)
        return Particles(x, y, np.zeros(x.size), np.zeros(x.size), rho, rho * dx * dx, phase)

    def own_probe_interval(self, params):
        return params["output_interval"]   # the beach's older name for its own interval, kept for its results

    def build(self, params):
        dx = params["dx"]
        c0 = self.sound_speed(params)
        two = self.two_phase(params)
        phases = air_water_phases(c0, params) if two else ()
        eos = phases[0].eos if two else water(c0, params)
        sensors = [WallSensor(name, "wall", height, params["sensor_diameter"])
                   for name, height in kimmoun.SENSORS.items()]
        probes = sensors + [
            WaveGauge("gauge", kimmoun.GEOMETRY["gauge_x"], 0.0, TOP, 0.05 * dx),
            RunUp("runup", "wall", 0.05 * dx),
            WallForce("wall_force", "wall", 0.25 * dx),
            CrestProbe("crest", LENGTH),
        ]
        shots = tuple(np.arange(params["shape_from"], params["t_end"] + 1e-12, params["shape_interval"]))
        scheme = Scheme.from_parameters(params if two else {**params, "interface": "none"})  # air only in two phase
        return Scene(name=self.name, particles=self.particles(params, phases or None), eos=eos, dx=dx,
                     t_end=params["t_end"], domain=(-1.5, LENGTH + 0.5, -0.5, TOP + 0.5), walls=self.walls(params),
                     gravity=(0.0, -G), scheme=scheme, probes=probes, output_interval=self.probe_interval(params),
                     snapshot_times=tuple(float(t) for t in shots if t <= params["t_end"]), phases=phases,
                     metadata={"case": self.name, "toe": TOE, "rise": RISE, "x_wall": LENGTH,
                               "sensors": dict(kimmoun.SENSORS), "sensor_diameter": params["sensor_diameter"],
                               **(describe_sound_speeds(phases) if two else {"c_water": c0})})

    # ----------------------------------------------------------------------------------------- scoring
    def arrival_window(self, params):
        return arrival_window(params["depth"], params["amplitude"], params["k_lambda"])

    def onset(self, result):
        """Simulated time of the impact onset from P10 within the arrival window (module docstring), NaN if
        no impact comes in it."""
        series = result.probes["P10"]
        try:
            return impact_onset(series.time, series.values[:, 0], ONSET_THRESHOLD,
                                window=self.arrival_window(result.parameters))
        except ValueError:
            return math.nan

    def gauge_check(self, result):
        """The wave gauge's first crest time (s) against Goring's phase, as text (the window's clock)."""
        theory = gauge_crest_time(result.parameters["depth"], result.parameters["amplitude"],
                                  result.parameters["k_lambda"])
        if "gauge" not in result.probes:
            return f"no gauge record (Goring's crest passes x = {kimmoun.GEOMETRY['gauge_x']:g} m at {theory:.3f} s)"
        g = result.probes["gauge"]
        eta = np.nan_to_num(g.values[:, 0], nan=-np.inf)
        return (f"the gauge's crest at {g.time[int(np.argmax(eta))]:.3f} s, Goring's phase {theory:.3f} s")

    @staticmethod
    def _shape_snapshot(result, onset):
        """The last snapshot before the onset and its water particles' x, y (None if there is none)."""
        before = [s for s in result.snapshots if s.time <= onset + 1e-9]
        if not before:
            return None
        a = before[-1].arrays
        water_ = np.ones(a["x"].size, bool) if "phase" not in a else a["phase"] == WATER
        return before[-1], a["x"][water_], a["y"][water_]

    def impact_shape(self, result, onset):
        """The water's free surface within 1 m of the wall at the last snapshot before the onset, as a
        polyline from offshore to the wall (``evaluation.surface.surface_contour``: the level line of the
        water's colour, with the wall and the slope as solids)."""
        shot = self._shape_snapshot(result, onset)
        if shot is None:
            return None
        _, x, y = shot
        dx = result.parameters["dx"]
        x0 = LENGTH - 1.0
        window = (x0, LENGTH + 2.0 * dx, float(bottom(x0)) - 2.0 * dx, float(y.max()) + 3.0 * dx)
        return surface_contour(x, y, dx, wall=WALL_SOLID, solids=[SLOPE_SOLID], window=window)

    def inputs(self, params):
        """P10 sets the impact clock (the onset), so it feeds every score on that clock."""
        records = {r.name: r for r in kimmoun.EXPERIMENT}
        clocked = tuple(n for n, r in records.items() if r.name != "runup_over_a")
        sampling = (f"every {params['output_interval']:g} s or finer (impact peaks last about 1 ms) from before the "
                    "impact to at least onset + 0.04 s")
        sensors = []
        every = params["output_interval"]
        for name, height in kimmoun.SENSORS.items():
            feeds = ("onset", *clocked, "spurious_peaks", "impact_type") if name == "P10" else \
                tuple(n for n, r in records.items() if r.sensor == name)
            sensors.append(probe_input(name, "Pa", feeds, sampling,
                                       f"mean pressure over the sensor's {params['sensor_diameter']:g} m face on "
                                       f"the wall x = {LENGTH:g} m, centred {height:g} m above the end of the slope"
                                       + ("; it sets the impact clock" if name == "P10" else ""), every=every))
        return (
            *sensors,
            probe_input("gauge", "m", ("onset",), "the whole run (its first crest is named beside the onset)",
                        f"water height (from the bottom) at x = {kimmoun.GEOMETRY['gauge_x']:g} m: its crest's time "
                        "checks Goring's phase, the arrival window's clock", optional=True),
            probe_input("runup", "m", ("runup_over_a",), "the whole run (its maximum is scored)",
                        "height of the water on the wall (from y = 0, the flat bottom)"),
            probe_input("crest", (Column("crest_x", "m", required=False), Column("crest_y", "m", required=False),
                                  Column("max_speed_near_wall", "m/s")), ("crest_speed",), sampling,
                        "the highest water particle (x, y) and the largest water speed within 0.5 m of the wall "
                        "(its maximum within 0.01 s of the onset is scored)", series_unit="m, m, m/s", every=every),
            particles_input("snapshots", ("x", "y"), ("impact_type",),
                            f"snapshots from shape_from ({params['shape_from']:g} s) every shape_interval "
                            f"({params['shape_interval']:g} s): the last one at or before the onset is classified",
                            "the water's particles (phase 0; air, phase 1, is left out)", optional_arrays=("phase",),
                            optional=True),
        )

    def score(self, result):
        params = result.parameters
        window = self.arrival_window(params)
        if params["t_end"] < window[0]:
            return self._before_the_window(result, window)
        onset = self.onset(result)
        reference = kimmoun.ONSET_TWO_PHASE if self.two_phase(params) else kimmoun.ONSET_SINGLE_PHASE
        found = f"{onset:.4f} s" if math.isfinite(onset) else "no impact"
        metrics = [self.metric("onset", params, onset, reference,
                               abs(onset - reference) if math.isfinite(onset) else math.nan,
                               description=f"impact onset from P10 within the arrival window [{window[0]:.3f}, "
                                           f"{window[1]:.3f}] s: {found} ({self.gauge_check(result)}), against "
                                           "the thesis's own SPH onset; reported")]
        for record in kimmoun.EXPERIMENT:
            metrics.append(self.band_metric(record, self._measured(result, record, onset, params["amplitude"]),
                                            params))
        metrics.append(self._spurious_peaks(result, onset))
        kind = self.classify(result, onset)
        code = float(IMPACT_CODES[kind]) if kind else math.nan
        metrics.append(self.metric("impact_type", params, code, float(IMPACT_CODES["air pocket"]),
                                   abs(code - IMPACT_CODES["air pocket"]),
                                   description=f"impact type at the onset: {kind or 'not found'} "
                                               "(experiment: air pocket)"))
        return metrics

    def _before_the_window(self, result, window):
        """A run ending before the wave can reach the wall: the run-up is scored, nothing on the clock."""
        why = f"t_end ends before the wave can reach the wall ({window[0]:.3f} s)"
        runup = kimmoun.reported("runup_over_a")
        value = self._measured(result, runup, math.nan, result.parameters["amplitude"])
        return [self.not_scored(m.name, why) for m in self.metrics if m.name != runup.name] \
            + [self.band_metric(runup, value, result.parameters)]

    def _spurious_peaks(self, result, onset):
        params = result.parameters
        t, p10 = result.probes["P10"].time, result.probes["P10"].values[:, 0]
        if not math.isfinite(onset):
            return self.metric("spurious_peaks", params, math.nan, 0.0, math.nan,
                               description="no impact onset in the arrival window")
        if t[-1] - onset <= kimmoun.SPURIOUS_PEAK_TIMES[-1] + 0.005:
            return self.not_scored("spurious_peaks", "t_end ends before t = onset + 0.04 s")
        peaks = spurious_peaks(t - onset, p10, kimmoun.SPURIOUS_PEAK_TIMES, (0.01, 0.025))
        count = float(len(peaks))
        return self.metric("spurious_peaks", params, count, 0.0, count,
                           description="P10 peaks near t = 0.025, 0.035 s above 1.5 x its plateau "
                                       f"({', '.join(f'{tp:.4f} s: {pv / 100:.0f} mbar' for tp, pv in peaks)})")

    def band_metric(self, record, value, params):
        """A measured value against a reported one (:func:`band_error`), with its declared bar."""
        ref = record.value if record.value is not None else record.high
        return self.metric(record.name, params, value, ref, band_error(record, value), unit=record.unit,
                           description=f"{record.source}: {describe_bounds(record)}")

    # ------------------------------------------------------------------------------------ falsification
    def falsification_parameters(self):
        """The ci rung, and the two-phase flume, where ``spurious_peaks`` is barred."""
        return [self.ladder("ci")[0], {"dx": 0.05, "model": "two_phase", "depth": 0.7185}]

    def experiment_record(self, params, onset=8.9, scale=1.0, delay_side=0.0):
        """Kimmoun's reported values written as a run's probes (P9-P11, run-up, crest speed), on the
        simulation's clock with the impact at ``onset``: P10's 1 ms first peak of 175 mbar, its dome of
        125 mbar (P11's a little lower), the plateaus 87.5, 70 and 100 mbar, the run-up 4.38 a and the crest
        speed 2.5 m/s peaking at the onset. ``scale`` multiplies the pressures (and the run-up's rise and the
        speed); ``delay_side`` delays P9 and P11 against P10, which sets the clock."""
        from sphbench.run.result import Series
        t = np.arange(onset - 0.9, onset + 0.1, 2e-4)
        tau = t - onset

        def pulse(centre, width, height, at=tau):
            return height * np.exp(-0.5 * ((at - centre) / width) ** 2)

        def plateau(level, at=tau):
            return np.where((at > 0.009) & (at < 0.03), level, 0.0)
        side = tau - delay_side
        p10 = pulse(0.0008, 0.0003, 175.0) + pulse(0.0065, 0.0012, 125.0) + plateau(87.5)
        p11 = pulse(0.0065, 0.0012, 115.0, side) + plateau(70.0, side)
        p9 = plateau(100.0, side)
        probes = {name: Series(name, t, scale * values[:, None] * kimmoun.MBAR, unit="Pa")
                  for name, values in (("P10", p10), ("P11", p11), ("P9", p9))}
        h, a = params["depth"], params["amplitude"]
        probes["runup"] = Series("runup", t, (h + scale * 4.38 * a * pulse(0.02, 0.05, 1.0))[:, None], unit="m")
        crest = np.column_stack((np.full(t.size, LENGTH - 0.1), np.full(t.size, h + a),
                                 scale * pulse(0.0, 0.01, 2.5)))
        probes["crest"] = Series("crest", t, crest, columns=["crest_x", "crest_y", "max_speed_near_wall"])
        return probes

    def _result(self, params, probes):
        from sphbench.evaluation.falsify import synthetic_result
        return synthetic_result(self, params, probes=probes)

    def null_predictions(self, params):
        from sphbench.evaluation.falsify import CLIMATOLOGY, NullPrediction, time_series_nulls
        from sphbench.run.result import Series
        barred = set(self.barred(params))
        pressures = {r.name for r in kimmoun.EXPERIMENT if r.sensor} & barred
        ref = self.experiment_record(params)
        t = ref["P10"].time
        arrival = 8.9 - 0.5   # the wave's front nears the wall half a second before the impact
        delay = 0.02          # the plateau's length; a common delay is absorbed by the onset clock (from P10)
        out = []
        nulls = {name: time_series_nulls(t, ref[name].values[:, 0], arrival, delay)
                 for name in ("P9", "P10", "P11", "runup")}
        speed = time_series_nulls(t, ref["crest"].values[:, 2], arrival, delay)
        h = params["depth"]
        for label in ("zero", "flat at the mean", "scaled 0.5", "scaled 2"):
            # the flat line at the record's mean from the wave's arrival is the record's climatology: the
            # record spans the impact only, so its mean after the arrival is the mean over what is scored
            shown = f"{CLIMATOLOGY}: flat at the record's mean" if label == "flat at the mean" else label
            probes = dict(ref)
            for name in ("P9", "P10", "P11"):
                probes[name] = Series(name, t, nulls[name][label][:, None], unit="Pa")
            rise = ref["runup"].values[:, 0] - h   # the nulls act on the rise above still water
            rise_null = time_series_nulls(t, rise, arrival, delay)[label]
            probes["runup"] = Series("runup", t, (h + rise_null)[:, None], unit="m")
            crest = ref["crest"].values.copy()
            crest[:, 2] = speed[label]
            probes["crest"] = Series("crest", t, crest, columns=["crest_x", "crest_y", "max_speed_near_wall"])
            targets = set(pressures) | {"runup_over_a", "crest_speed"}
            if label == "scaled 2":
                targets -= {"runup_over_a"}     # a lower bound: a doubled run-up lies above it
            if label == "zero":
                targets |= {"spurious_peaks"}    # no onset: every score on the impact clock is NaN
            out.append(NullPrediction(f"{shown} (P9-P11, run-up, crest speed)", self._result(params, probes),
                                      tuple(sorted(targets & barred))))
        delayed = self.experiment_record(params, delay_side=delay)
        out.append(NullPrediction(f"P9, P11 delayed {delay:g} s against P10", self._result(params, delayed),
                                  tuple(sorted({"plateau_P9", "plateau_P11"} & barred))))
        # spurious_peaks: the record's own peaks are none, so the nulls add the single-phase model's signature,
        # peaks of 2 and 3 x the plateau where the thesis's single-phase runs show them
        if "spurious_peaks" in barred:
            for label, times in (("a peak at 0.025 s", (0.025,)), ("peaks at 0.025 and 0.035 s", (0.025, 0.035))):
                probes = dict(ref)
                extra = sum(2.5 * 87.5 * kimmoun.MBAR * np.exp(-0.5 * ((t - 8.9 - tp - 0.003) / 0.0005) ** 2)
                            for tp in times)
                probes["P10"] = Series("P10", t, ref["P10"].values + extra[:, None], unit="Pa")
                out.append(NullPrediction(label, self._result(params, probes), ("spurious_peaks",)))
        return out

    def reference_prediction(self, params):
        from sphbench.evaluation.falsify import NullPrediction
        barred = self.barred(params)
        return NullPrediction("Kimmoun's reported values as a record", self._result(
            params, self.experiment_record(params)), barred, expect="pass")

    def independent_predictions(self, params) -> list[NullPrediction]:
        """The thesis's own single-phase SPH (references.kimmoun.THESIS_SINGLE_PHASE_SPH) written as a run:
        plateaus of 50, 50 and 25 mbar at P11, P10, P9 from the onset, the run-up 6.08 a and the crest speed
        2.5 m/s; scored on the barred metrics it gives a value for (the run-up's lower bound)."""
        from sphbench.evaluation.falsify import NullPrediction
        barred = set(self.barred(params))
        sph = {r.name: r.value for r in kimmoun.THESIS_SINGLE_PHASE_SPH}
        targets = tuple(sorted(set(sph) & barred))
        if not targets:
            return []
        return [NullPrediction("the thesis's single-phase SPH (thesis 4.4.2-4.4.5)",
                               self._result(params, self.thesis_sph_record(params, sph)), targets, expect="pass")]

    def thesis_sph_record(self, params, sph, onset=8.9):
        """The thesis's SPH values as probes on the simulation's clock, the impact at ``onset``."""
        from sphbench.run.result import Series
        t = np.arange(onset - 0.9, onset + 0.1, 2e-4)
        tau = t - onset
        def plateau(level):     # from the onset to the end of the plateau window, a flat level
            return np.where((tau >= 0.0) & (tau < 0.03), level * kimmoun.MBAR, 0.0)[:, None]
        probes = {name: Series(name, t, plateau(sph[f"plateau_{name}"]), unit="Pa") for name in kimmoun.SENSORS}
        h, a = params["depth"], params["amplitude"]
        rise = sph["runup_over_a"] * a * np.exp(-0.5 * ((tau - 0.02) / 0.05) ** 2)
        probes["runup"] = Series("runup", t, (h + rise)[:, None], unit="m")
        crest = np.column_stack((np.full(t.size, LENGTH - 0.1), np.full(t.size, h + a),
                                 sph["crest_speed"] * np.exp(-0.5 * (tau / 0.01) ** 2)))
        probes["crest"] = Series("crest", t, crest, columns=["crest_x", "crest_y", "max_speed_near_wall"])
        return probes

    def classify(self, result, onset):
        if not math.isfinite(onset):
            return None
        return self._classify_shape(self.impact_shape(result, onset), result.parameters["dx"])

    @staticmethod
    def _classify_shape(shape, dx):
        """The impact type of a surface polyline (``impact_shape``), None where it does not classify."""
        if shape is None or len(shape[0]) < 3:
            return None
        x, y = drop_jitter(shape[0], shape[1], dx)
        try:
            kind, _ = classify_impact(x, np.minimum(y, TOP), LENGTH, tolerance=dx)
        except ValueError:
            return None
        return kind

    @staticmethod
    def _measured(result, record, onset, a):
        """The run's value of a reported quantity (NaN when the run does not reach its window)."""
        if record.name == "runup_over_a":
            runup = result.probes["runup"].values[:, 0]
            return float((np.nanmax(runup) - result.parameters["depth"]) / a)
        if record.name == "crest_speed":
            if not math.isfinite(onset):
                return math.nan
            series = result.probes["crest"]
            near = np.abs(series.time - onset) <= 0.01
            return float(series.column("max_speed_near_wall")[near].max()) if near.any() else math.nan
        if not math.isfinite(onset):
            return math.nan
        series = result.probes[record.sensor]
        statistic = "mean" if record.quantity == "plateau" else "max"
        try:
            return window_statistic(series.time - onset, series.values[:, 0], record.window, statistic) \
                / kimmoun.MBAR
        except ValueError:
            return math.nan

    def extra_plots(self, result, outdir, save):
        import matplotlib.pyplot as plt
        onset = self.onset(result)
        if not math.isfinite(onset):
            return []
        fig, ax = plt.subplots(figsize=(7, 4))
        for name in kimmoun.SENSORS:
            s = result.probes[name]
            keep = (s.time >= onset - 0.01) & (s.time <= onset + 0.05)
            ax.plot(s.time[keep] - onset, s.values[keep, 0] / kimmoun.MBAR, label=f"{name} (SPH)")
        for record in kimmoun.EXPERIMENT:
            if record.window and record.value is not None:
                ax.hlines(record.value, *record.window, colors="k", linestyles=":", lw=1)
                ax.text(record.window[0], record.value, f" {record.name}", fontsize=6, va="bottom")
        ax.set_xlabel("t - onset (s)")
        ax.set_ylabel("P (mbar)")
        ax.set_title("wall pressure against the values reported for the experiment", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        figures = [save(fig, outdir / f"{self.name}_wall_pressure.png")]
        shape = self.impact_shape(result, onset)
        if shape is not None:
            figure = self._shape_figure(result, onset, shape)
            figures.append(save(figure, outdir / f"{self.name}_impact_shape.png"))
        return figures

    def _shape_figure(self, result, onset, shape):
        """The water near the wall at the snapshot the impact type is read from, and its free surface."""
        import matplotlib.pyplot as plt
        shot, x, y = self._shape_snapshot(result, onset)
        near = x > LENGTH - 1.0
        fig, ax = plt.subplots(figsize=(8, 3.5))
        ax.plot(x[near], y[near], ".", ms=2, color="0.6", label="water particles")
        ax.plot(*shape, "b-", lw=1.2, label="free surface (colour 1/2)")
        bed = np.linspace(LENGTH - 1.0, LENGTH, 2)
        ax.plot(bed, bottom(bed), "k-", lw=1)
        ax.axvline(LENGTH, color="k", lw=1.5)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        kind = self._classify_shape(shape, result.parameters["dx"]) or "not found"
        ax.set_title(f"t = {shot.time:.3f} s ({shot.time - onset:+.3f} s from the onset): {kind}", fontsize=9)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.tight_layout()
        return fig


IMPACT_CODES = {"slosh": 0, "flip-through": 1, "air pocket": 2, "aerated": 3}


def band_error(record, value) -> float:
    """The distance of a measured value outside a reported band or bound / the value (0 inside), or from a
    reading that has neither (NaN if not measured)."""
    if not math.isfinite(value):
        return math.nan
    ref = record.value if record.value is not None else record.high
    if record.low is None and record.high is None:
        return abs(value - ref) / abs(ref)
    lo = -math.inf if record.low is None else record.low
    hi = math.inf if record.high is None else record.high
    return max(lo - value, value - hi, 0.0) / abs(ref)


def describe_bounds(record) -> str:
    unit = f" {record.unit}" if record.unit else ""
    if record.low is None and record.high is None:
        return f"about {record.value:g}{unit} (a figure reading, reported)"
    if record.high is None:
        return f"at least {record.low:g}{unit} (a lower bound, one-sided)"
    if record.low is None:
        return f"at most {record.high:g}{unit} (an upper bound, reported)"
    return f"band [{record.low:g}, {record.high:g}]{unit}"


def drop_jitter(x, y, step):
    """The polyline without the points that step back by less than ``step`` from the furthest x so far
    (particle disorder along a surface); from the first larger step back on (an overturning lip),
    every point is kept."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    keep = np.ones(x.size, bool)
    furthest = -np.inf
    for k in range(x.size):
        if x[k] >= furthest:
            furthest = x[k]
        elif x[k] > furthest - step:
            keep[k] = False
        else:
            break
    return x[keep], y[keep]


BEACH = BeachCase.registered()
