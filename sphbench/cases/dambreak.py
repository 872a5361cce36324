"""Dam break against a wall (single phase): Zhou, De Kat & Buchner (1999), MARIN experiment.

A water column L = 1.2 m wide and H = 0.6 m high collapses in a tank 3.22 m long (CASES.md section 8, the
set-up of Colagrossi & Landrini 2003); these are the defaults: the tank, the column, the gauges' positions and
the sensor's height and size are parameters, and Zhou's records score Zhou's set-up only. Recorded: water heights at x = 2.725 m (H1) and 2.228 m (H2), the
pressure on the right wall from a sensor modelled as its 90 mm diameter centred 0.160 m above the floor
(the thesis's 0.115 m is its lower edge), and the surge front.

Heights are read as Zhou's resistance wires read them: the wetted length of the gauge's vertical line (the sum
of the segments where the liquid colour is >= 1/2, ``probes.WireGauge``), so the air cavity under an
overturning jet does not count. The top of the water on the same line (``WaveGauge``, what earlier versions
scored) is recorded beside it (probes H1_top, H2_top) and reported.

References (``references.data``, digitised, never committed): Zhou's three series share one clock whose origin
is arbitrary. ONE shift of that clock is fitted for H1, H2 and P2 together (least squares of the sum of their
squared errors, each over its bar), bounded to +-CLOCK_BOUND around CLOCK_ORIGIN, the release's time on Zhou's clock as the
arrivals of the water in the records place it (see the constants below). Each record is scored over a window
from 0.1 s before the water reaches its instrument to WINDOW s after, inside what the run simulated. Martin &
Moyce's surge-front positions have their clock at the release and are scored up to the wall.

Scored as a gauge's and a sensor's user reads them (an RMS over an impact record pays twice for a peak a few
ms off, so a flat line at the record's mean beats a simulation of the impact on it): the heights by their
distance from Zhou's range over +-13 ms around each sample (the records' relative timing), the wall pressure
by its impact's peak, the peak's time and its impulse, and the plateau after it (reported), in units of H and
rho g H (``evaluation.record_features``). The plain RMS errors are reported beside them, and the front's is
barred. ``independent_predictions`` (``dambreak_predictions``) and the nulls make the skill table
(``evaluation.skill``): each barred metric of Zhou's records ranks an independent prediction above them all.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from sphbench.evaluation.falsify import CLIMATOLOGY, NullPrediction, climatology, synthetic_result, time_series_nulls
from sphbench.evaluation.record_features import envelope_errors, impact_features
from sphbench.run.probes import FrontPosition, WallSensor, WaveGauge, WireGauge
from sphbench.run.result import Series
from sphbench.core.scene import Scene
from sphbench.core.scheme import Scheme
from sphbench.evaluation.scoring import align_by_threshold, series_errors
from sphbench.core.walls import box_walls
from .base import (G, Case, snapshot_times, CaseError, MetricSpec, Parameter, probe_input,
                   scheme_parameters)
from .blocks import water, water_at_rest, water_column

RHO = 1000.0
TANK_LENGTH = 3.22
TANK_HEIGHT = 1.8
GAUGES = {"H1": 2.725, "H2": 2.228}
SENSOR_CENTRE = 0.160
SENSOR_DIAMETER = 0.090
INSTRUMENTS = ("zhou", "none")
ZHOU_COLUMN = (0.6, 1.2)   # (H, L) of Zhou's experiment: its records score only that column
WINDOW = 1.4          # s of record scored after the water reaches each instrument (from 0.1 s before)
MIN_WINDOW = 0.5      # s: a run that simulates less of a record's window than this leaves the record unscored
# The release's time on Zhou's clock: the water reaches H2, H1 and P2 (at 0.05 H, 0.05 H and 0.2 rho g H) at
# 3.753, 3.904 and 4.032 s of Zhou's records; the Fluent VoF run of Abdolmaleki et al. (2004), whose clock
# starts at the release, gets there at 0.376, 0.514 and 0.644 s: three origins 3.377, 3.390 and 3.388 s,
# mean 3.385 s (tests/test_dambreak.py recomputes them). Buchner's (2002) release-referenced record of the
# same sensor rises at 0.622 s: origin 3.409 s.
CLOCK_ORIGIN = 3.385
# The fitted shift stays within +-0.05 s of that origin: the four origins span 32 ms (3.377-3.409 s) and the
# digitised records are sampled every 11-30 ms; 0.05 s covers the span plus one sample spacing. A run whose
# timing is further off than that is not realigned: its timing error is part of its score.
CLOCK_BOUND = 0.05
# The delayed null prediction's delay: sqrt(H/g) = 0.247 s, the column's free-fall time scale, five times
# the clock bound.
DELAY = 0.25
T_END = 2.1   # s: the scored windows end 4.032 + 1.4 - 3.385 + 0.05 = 2.097 s after the release
SAMPLING = 0.005   # s: sphbench's probe interval
COARSEST = 0.03    # s: the coarsest sampling scored, about the digitised records' (Zhou's H1 0.030 s, VoF P2 0.028 s)

# Bars: the reference's own uncertainty, as the error of a prediction that is right up to it, scored the same
# way (windows, norm). Two parts, added in quadrature: (1) timing: once one clock is fitted, a record's events
# can still sit RELATIVE_TIMING = 13 ms off the others (the spread of the three records' arrival-based origins
# above), so Zhou's own record displaced by 13 ms (early or late, the larger error); (2) amplitude: the two
# independent digitisations of this experiment's 0.160 m pressure sensor (Zhou et al. 1999 by OpenMPS;
# Buchner 2002 P1 by TrixiParticles) differ by 0.0408 rho g H RMS after their best alignment, 7.9 % of the P2
# record's own RMS over its window; the heights, digitised by the same hands from the same paper, are given
# the same 7.9 % of theirs. tests/test_dambreak.py recomputes every number here from the data.
RELATIVE_TIMING = 0.013
TIMING_ERRORS = {"H1": 0.0162, "H2": 0.0142, "P2": 0.0402}
RECORD_RMS = {"H1": 0.3745, "H2": 0.2348, "P2": 0.5164}
DIGITISATION_SPREAD_P2 = 0.0408
DIGITISATION_REL = DIGITISATION_SPREAD_P2 / RECORD_RMS["P2"]
BARS = {k: round(math.hypot(TIMING_ERRORS[k], DIGITISATION_REL * RECORD_RMS[k]), 3) for k in TIMING_ERRORS}
# The scored heights: a time-tolerant distance (``evaluation.record_features.envelope_errors``), each sample
# against Zhou's range over +-ENVELOPE_TAU around it, tau the records' relative timing (13 ms). The envelope
# holds the timing part of the uncertainty, so the bar is the amplitude part alone, 7.9 % of the record's RMS
# (H1 0.030 H, H2 0.019 H). The plain RMS (H1_error, H2_error) pays twice for a crest a few ms off; it is
# reported, and still weighs the clock fit with the bars above.
ENVELOPE_TAU = RELATIVE_TIMING
ENVELOPE_BARS = {k: round(DIGITISATION_REL * RECORD_RMS[k], 3) for k in GAUGES}
# The wall pressure as a sensor's user reads it, on Zhou's clock from the water's arrival at P2 (4.032 s, at
# 0.2 rho g H): the impact from 0.1 s before the arrival (as the scored windows) to IMPACT_SPAN = sqrt(H/g) =
# 0.247 s after it, the column's free-fall time, in which both records of the sensor rise to their first peak
# (0.06-0.07 s after the arrival) and fall back to the plateau; the quasi-static plateau from there to
# PLATEAU_END = 3 sqrt(H/g) = 0.742 s after the arrival, before the run-up's jet falls back on the wall (the
# second peak, 0.80-0.85 s after the arrival in both records). tests/test_dambreak.py checks these in the data.
IMPACT_SPAN = math.sqrt(ZHOU_COLUMN[0] / G)
PLATEAU_END = 3.0 * IMPACT_SPAN
# Their bars: the peak, one value of the record, is known to the two digitisations' pointwise spread
# (0.041 rho g H). Its time to the records' relative timing, 13 ms; Zhou's top is two near-equal maxima 23 ms
# apart (0.684 rho g H at 4.101 and 4.124 s), so his record displaced by 13 ms and resampled every 5 ms can
# read its peak at the other one, 19 ms off: the time is as sharp as the digitised top allows, no sharper.
# The impulse as the RMS bars are built: Zhou's record displaced by 13 ms (early or late, the larger:
# IMPULSE_TIMING, in rho g H sqrt(H/g)) in quadrature with the digitisations' spread held over the whole
# impact window, as a systematic difference integrates (0.0408 x 0.347 s / sqrt(H/g) = 0.057). The plateau is
# reported: a flat line at the record's own mean (the climatology) is 0.009 rho g H from it, inside any bar
# the two records support (the plateau is most of the record, so the record's mean is nearly its plateau): a
# bar would pass a prediction that knows nothing but the mean.
PEAK_BAR = round(DIGITISATION_SPREAD_P2, 3)
PEAK_TIME_BAR = RELATIVE_TIMING
IMPULSE_TIMING = 0.0299
IMPULSE_BAR = round(math.hypot(IMPULSE_TIMING, DIGITISATION_SPREAD_P2 * (0.1 + IMPACT_SPAN) / IMPACT_SPAN), 3)
# Yardstick, not a bar: the Fluent VoF run (Abdolmaleki et al. 2004, digitised beside Zhou's data) scored
# exactly as a run is (common bounded clock, windows, norm).
VOF_ERRORS = {"H1": 0.126, "H2": 0.058, "P2": 0.262}
# The surge front: Martin & Moyce's square-column series scaled by the column width, only indicative for
# H/W = 1/2 (references.data.martin_moyce_front_dimensional); its bar, 0.3 H, is that scaling's own spread
# (their n^2 = 2 column reaches each position at 0.92-1.06 times the time of this series, about 0.3 H of
# travel at the front's speed).
FRONT_BAR = 0.3

_BAR_SOURCE = ("the reference's own uncertainty, as the error of a prediction right up to it: Zhou's record "
               "displaced by the {tau:g} ms spread of the three records' origins on their common clock ({te:g} "
               "{u}), in quadrature with {rel:.1f} % of the record's RMS ({amp:.4f} {u}), the spread of two "
               "independent digitisations of the wall pressure (Zhou 1999 by OpenMPS, Buchner 2002 by "
               "TrixiParticles: {spread:g} rho g H). Yardstick, not the bar: the Fluent VoF run (Abdolmaleki "
               "et al. 2004) scored the same way: {vof:g} {u}")
# shared with dambreak2, whose model has the air but not the gate or the third dimension
_NO_ORDER = ("no order expected: a 2-D model against an experiment (a real gate, a 3-D tank, and the air where "
             "the model is single phase): the error is dominated by the model, not by dx")


def _zhou_spec(name, where, unit_word, scale_word):
    """The plain RMS error of a Zhou record: reported (its uncertainty weighs the clock fit)."""
    source = ("reported: an RMS over an impact record pays twice for a crest a few ms off, so a flat line at "
              "the record's mean beats a simulation of the impact on it (shown beside the scored metrics). "
              "Its uncertainty weighs the clock fit: " +
              _BAR_SOURCE.format(tau=RELATIVE_TIMING * 1e3, te=TIMING_ERRORS[name], u=scale_word,
                                 rel=100 * DIGITISATION_REL, amp=DIGITISATION_REL * RECORD_RMS[name],
                                 spread=DIGITISATION_SPREAD_P2, vof=VOF_ERRORS[name]) +
              f", in quadrature {BARS[name]:g} {scale_word}")
    return MetricSpec(f"{name}_error", "", f"RMS {unit_word} error at {where} / {scale_word}, on Zhou's clock "
                      "(one bounded shift for H1, H2 and P2)", source=source, expected_order=None,
                      order_source=_NO_ORDER)


def zhou_bar(bar):
    """A bar that holds for Zhou's set-up only (another column or tank is not scored against Zhou)."""
    return lambda params: None if differs_from_zhou(params) or not has_instruments(params) else bar


def _envelope_spec(name, where):
    source = (f"the reference's own uncertainty with its timing held by the envelope: {100 * DIGITISATION_REL:.1f} "
              f"% of the record's RMS ({ENVELOPE_BARS[name]:g} H), the spread of two independent digitisations "
              f"of the wall pressure (Zhou 1999 by OpenMPS, Buchner 2002 by TrixiParticles: "
              f"{DIGITISATION_SPREAD_P2:g} rho g H RMS, {100 * DIGITISATION_REL:.1f} % of that record's RMS); tau "
              f"= {ENVELOPE_TAU * 1e3:g} ms is the spread of the three records' origins on their common clock")
    return MetricSpec(f"{name}_envelope_error", "", f"RMS distance of the water height at {where} from Zhou's "
                      f"range over +-{ENVELOPE_TAU * 1e3:g} ms around each sample / H, on Zhou's clock",
                      tolerance=zhou_bar(ENVELOPE_BARS[name]), source=source, order_source=_NO_ORDER)


_IMPACT = (f"over the impact window, Zhou's t = arrival - 0.1 s to arrival + sqrt(H/g) ({IMPACT_SPAN:.3f} s; "
           "the arrival at P2 is 4.032 s, at 0.2 rho g H)")
P2_METRICS = (
    MetricSpec("P2_peak", "", f"largest wall pressure at P2 / (rho g H) {_IMPACT}, error against Zhou's",
               tolerance=zhou_bar(PEAK_BAR),
               source=f"the experiment's record's own uncertainty: the pointwise spread of two independent "
                      f"digitisations of this sensor (Zhou 1999 by "
                      f"OpenMPS, Buchner 2002 P1 by TrixiParticles: {DIGITISATION_SPREAD_P2:g} rho g H RMS after "
                      "their best alignment): the uncertainty of any one value read from the record",
               order_source=_NO_ORDER),
    MetricSpec("P2_peak_time", "s", f"time of the largest wall pressure at P2 {_IMPACT}, error against Zhou's "
               "(on the fitted clock)", tolerance=zhou_bar(PEAK_TIME_BAR),
               source=f"the experiment's records' relative timing on their common clock, {RELATIVE_TIMING * 1e3:g} "
                      "ms (the "
                      "spread of the origins that the arrivals at H1, H2 and P2 place); Zhou's top is two "
                      "near-equal maxima 23 ms apart, so the peak's time is as sharp as his digitised top allows",
               order_source=_NO_ORDER),
    MetricSpec("P2_impulse", "", f"impulse of the wall pressure at P2, the integral of p dt {_IMPACT}, / (rho g "
               "H sqrt(H/g)), error against Zhou's", tolerance=zhou_bar(IMPULSE_BAR),
               source=f"the reference's own uncertainty, as the RMS bars: Zhou's record displaced by the "
                      f"{RELATIVE_TIMING * 1e3:g} ms spread of the records' origins ({IMPULSE_TIMING:g}), in "
                      f"quadrature with the digitisations' pointwise spread ({DIGITISATION_SPREAD_P2:g} rho g H) "
                      f"held over the whole {0.1 + IMPACT_SPAN:.3f} s window, as a systematic difference "
                      f"integrates: {IMPULSE_BAR:g} rho g H sqrt(H/g)", order_source=_NO_ORDER),
    MetricSpec("P2_plateau", "", "mean wall pressure at P2 / (rho g H) after the impact (Zhou's t = arrival + "
               f"{IMPACT_SPAN:.3f} to {PLATEAU_END:.3f} s), error against Zhou's",
               source="reported: the plateau is most of the record, so a flat line at the record's own mean (the "
                      "climatology) is 0.009 rho g H from it, inside the digitisations' spread (0.041 rho g H): "
                      "a bar would pass a prediction that knows nothing but the mean",
               order_source=_NO_ORDER),
)

DAMBREAK_METRICS = (
    _envelope_spec("H1", "x = 2.725 m (wetted length of the wire)"),
    _envelope_spec("H2", "x = 2.228 m (wetted length of the wire)"),
    *P2_METRICS,
    _zhou_spec("H1", "x = 2.725 m (wetted length of the wire)", "water height", "H"),
    _zhou_spec("H2", "x = 2.228 m (wetted length of the wire)", "water height", "H"),
    _zhou_spec("P2", "the wall sensor (0.160 m, 90 mm)", "wall pressure", "(rho g H)"),
    MetricSpec("H1_top_error", "", "RMS error of the top of the water at x = 2.725 m / H (same clock)",
               source="the top of the water on the gauge line reads an overturning jet with air under "
                      "it as full depth, which Zhou's resistance wire does not; shown beside the scored wetted "
                      "length", order_source=_NO_ORDER),
    MetricSpec("H2_top_error", "", "RMS error of the top of the water at x = 2.228 m / H (same clock)",
               source="as H1_top_error, the top of the water rather than the wire's wetted length",
               order_source=_NO_ORDER),
    MetricSpec("clock_shift", "s", f"fitted shift of Zhou's clock minus the release origin {CLOCK_ORIGIN:g} s "
               f"(bounded to +-{CLOCK_BOUND:g} s)",
               source="the fitted clock is a nuisance parameter, bounded by the release's own "
                      "uncertainty on Zhou's clock; a run timed outside the bound shows in H1, H2 and P2",
               order_source="no order expected: a timing offset against an experiment"),
    MetricSpec("front_error", "", "RMS surge-front position error / H against Martin & Moyce, up to the wall",
               tolerance=FRONT_BAR,
               source="Martin & Moyce's square-column front scaled by the column width is indicative only for "
                      "H/W = 1/2: their n^2 = 2 column reaches each position at 0.92-1.06 times this series' "
                      "time, about 0.3 H of travel (references.data.martin_moyce_front_dimensional)",
               order_source="no order expected: an experiment of another column, rescaled"),
)


# the metrics scored on Zhou's clock (all of them go when the clock cannot be fitted)
ZHOU_METRICS = ("H1_envelope_error", "H2_envelope_error", *(m.name for m in P2_METRICS), "H1_error", "H2_error",
                "P2_error", "clock_shift")


def tank_parameters():
    """The tank and its instruments, Zhou's set-up by default (shared with ``dambreak2``)."""
    return (
        Parameter("tank_length", TANK_LENGTH, "m", "tank length (Zhou: 3.22)", low=0.0, high=100.0),
        Parameter("tank_height", TANK_HEIGHT, "m", "tank height (Zhou: 1.8)", low=0.0, high=100.0),
        Parameter("gauge_H1", GAUGES["H1"], "m", "x of the wire gauge H1 (Zhou: 2.725)", low=0.0, high=100.0),
        Parameter("gauge_H2", GAUGES["H2"], "m", "x of the wire gauge H2 (Zhou: 2.228)", low=0.0, high=100.0),
        Parameter("sensor_height", SENSOR_CENTRE, "m", "height of the right-wall pressure sensor P2's centre "
                  "(Zhou: 0.160)", low=0.0, high=100.0),
        Parameter("sensor_size", SENSOR_DIAMETER, "m", "diameter of the sensor P2 (Zhou: 0.090)", low=0.0,
                  high=10.0),
        Parameter("instruments", "zhou", "", "the built-in instruments: zhou (the gauges H1, H2 with their tops "
                  "H1_top, H2_top, and the sensor P2, at the parameters above) or none (left out, their names "
                  "free for --probe, Zhou's metrics not scored; the front is always recorded)",
                  choices=INSTRUMENTS),
    )


ZHOU_SETUP = {"column_height": ZHOU_COLUMN[0], "column_width": ZHOU_COLUMN[1], "tank_length": TANK_LENGTH,
              "tank_height": TANK_HEIGHT, "gauge_H1": GAUGES["H1"], "gauge_H2": GAUGES["H2"],
              "sensor_height": SENSOR_CENTRE, "sensor_size": SENSOR_DIAMETER}


def differs_from_zhou(params) -> list[str]:
    """The set-up parameters that are not Zhou's (his records score his set-up only)."""
    return [k for k, v in ZHOU_SETUP.items() if not math.isclose(params[k], v, rel_tol=1e-9)]


def has_instruments(params) -> bool:
    """Whether the run records Zhou's instruments (a result written before ``instruments`` existed did)."""
    return params.get("instruments", "zhou") != "none"


def check_tank(params):
    """The column, the gauges and the sensor (unless left out) inside the tank."""
    L, H = params["tank_length"], params["tank_height"]
    if params["column_width"] >= L:
        raise CaseError(f"parameter 'column_width' must be < tank_length ({L:g} m), got {params['column_width']:g}")
    if params["column_height"] >= H:
        raise CaseError(f"parameter 'column_height' must be < tank_height ({H:g} m), got "
                        f"{params['column_height']:g}")
    if not has_instruments(params):
        return
    for name in GAUGES:
        if not 0.0 < params[f"gauge_{name}"] < L:
            raise CaseError(f"parameter 'gauge_{name}' must be inside the tank, in (0, {L:g}) m, got "
                            f"{params[f'gauge_{name}']:g}")
    half = 0.5 * params["sensor_size"]
    if not half <= params["sensor_height"] <= H - half:
        raise CaseError(f"parameter 'sensor_height' must keep the {params['sensor_size']:g} m sensor on the wall, "
                        f"in [{half:g}, {H - half:g}] m, got {params['sensor_height']:g}")


def gauge_probes(params):
    """The instruments: wire gauges H1 and H2 (wetted length, scored) with the top of the water on the same
    lines beside them (H1_top, H2_top, reported), the wall sensor P2 (these four unless instruments=none), and
    the surge front."""
    dx, top = params["dx"], params["tank_height"]
    if not has_instruments(params):
        return [FrontPosition("front", dx)]
    gauges = {name: params[f"gauge_{name}"] for name in GAUGES}
    probes = [WireGauge(name, x, 0.0, top, 0.1 * dx) for name, x in gauges.items()]
    probes += [WaveGauge(f"{name}_top", x, 0.0, top, 0.1 * dx) for name, x in gauges.items()]
    return probes + [WallSensor("P2", "right", params["sensor_height"], params["sensor_size"]),
                     FrontPosition("front", dx)]


def tank_metadata(params):
    if not has_instruments(params):
        return {"tank": [params["tank_length"], params["tank_height"]], "gauges": {}, "sensor": None}
    return {"tank": [params["tank_length"], params["tank_height"]],
            "gauges": {name: params[f"gauge_{name}"] for name in GAUGES},
            "sensor": {"wall": "right", "centre": params["sensor_height"], "diameter": params["sensor_size"]}}


def _dambreak_parameters():
    params = (
        Parameter("column_height", 0.6, "m", "initial water column height H", low=0.0, high=100.0),
        Parameter("column_width", 1.2, "m", "initial water column width L", low=0.0, high=100.0),
        *tank_parameters(),
        Parameter("top", "open", "", "top of the tank: open (the walls end at tank_height; water that runs up "
                  "over them leaves the domain, diagnosed as overtopping) or closed (a slip wall at tank_height)",
                  choices=("open", "closed")),
        # Rusanov with artificial viscosity, the scheme the thesis keeps (chapter 3): without viscosity the
        # wall pressure of a coarse run is dominated by acoustic noise
        *scheme_parameters(dx=0.03, cfl=1.0, t_end=T_END, viscosity=0.02),
    )
    return params


def zhou_records(H):
    """{probe: (Zhou's series, scale, arrival level)} for a column of height H."""
    from references.data import load_zhou_dambreak
    zhou = load_zhou_dambreak()
    return {"H1": (zhou.h1, H, 0.05 * H), "H2": (zhou.h2, H, 0.05 * H),
            "P2": (zhou.p2, RHO * G * H, 0.2 * RHO * G * H)}


def zhou_windows(records, t_end):
    """{probe: (t0, t1)} on Zhou's clock: from 0.1 s before the water reaches the instrument to WINDOW s after,
    cut where a run of duration t_end stops covering it at every admissible shift; None where less than
    MIN_WINDOW of it is left."""
    out = {}
    for name, (series, _, level) in records.items():
        arrival = align_by_threshold(series.t, series.values, level)
        t1 = min(arrival + WINDOW, t_end + CLOCK_ORIGIN - CLOCK_BOUND)
        out[name] = (arrival - 0.1, t1) if t1 - arrival >= MIN_WINDOW else None
    return out


def impact_windows(records, windows):
    """(impact, plateau) windows on Zhou's clock from the water's arrival at P2; the plateau None where the
    scored window of P2 (cut at a run's end) does not hold it."""
    series, _, level = records["P2"]
    arrival = align_by_threshold(series.t, series.values, level)
    plateau = (arrival + IMPACT_SPAN, arrival + PLATEAU_END)
    return (arrival - 0.1, arrival + IMPACT_SPAN), (plateau if plateau[1] <= windows["P2"][1] else None)


def fit_clock(t, sims, records, windows):
    """One shift of Zhou's clock (t_run + shift = t_zhou) for all records together, within CLOCK_BOUND of
    CLOCK_ORIGIN, minimising the sum over the records of (RMS error / its bar)^2, each record weighted by its
    own uncertainty (unweighted, P2's large errors would set the clock for all three); (shift, {probe:
    Errors})."""
    def errors(shift):
        return {k: series_errors(t[k], sims[k], records[k][0].t, records[k][0].values, window=windows[k],
                                 shift=shift, scale=records[k][1]) for k in sims}

    def cost(shift):
        try:
            return sum((e.l2 / BARS[k]) ** 2 for k, e in errors(shift).items())
        except ValueError:   # fewer than 2 samples overlap a window at this shift
            return math.inf

    lo, hi = CLOCK_ORIGIN - CLOCK_BOUND, CLOCK_ORIGIN + CLOCK_BOUND
    grid = np.linspace(lo, hi, 201)
    costs = np.array([cost(x) for x in grid])
    k = int(np.argmin(costs))
    step = grid[1] - grid[0]
    res = minimize_scalar(cost, bounds=(max(lo, grid[k] - step), min(hi, grid[k] + step)), method="bounded",
                          options={"xatol": 1e-6})
    best = float(res.x) if res.fun <= costs[k] else float(grid[k])
    return best, errors(best)


def _probe(result, name):
    series = result.probes[name]
    return series.time, np.nan_to_num(np.asarray(series.values, float).reshape(series.time.size, -1)[:, 0], nan=0.0)


def front_reference(H, L, t_end, tank_length):
    """Martin & Moyce's front (t s, x m), width-scaled, up to the wall and to t_end."""
    from references.data import martin_moyce_front_dimensional
    t_mm, x_mm = martin_moyce_front_dimensional(H, L)
    keep = (t_mm <= t_end) & (x_mm < tank_length)
    return t_mm[keep], x_mm[keep]


class DamBreakCase(Case, name="dambreak"):
    summary = "dam break on a wall, against Zhou et al. (1999) heights and wall pressure"
    reference = "Zhou, De Kat & Buchner (1999) MARIN experiment (digitised); Martin & Moyce (1952) front"
    parameters = _dambreak_parameters()
    ladders = {
        "ci": [{"dx": 0.04}, {"dx": 0.03}, {"dx": 0.02}],
        "default": [{"dx": 0.024}, {"dx": 0.016}, {"dx": 0.012}],
        "paper": [{"dx": 0.012}],
    }
    metrics = DAMBREAK_METRICS

    @staticmethod
    def sound_speed(params):
        # c0 = factor * sqrt(2 g H), the largest (free-fall) speed: 34.3 m/s for the default factor 10,
        # Colagrossi & Landrini's c_w
        return params["sound_speed_factor"] * math.sqrt(2.0 * G * params["column_height"])

    def check(self, params):
        check_tank(params)
        if params["column_height"] < 4 * params["dx"] or params["column_width"] < 4 * params["dx"]:
            raise CaseError("parameter 'dx' must be <= a quarter of the column height and width, "
                            f"got {params['dx']:g} m")

    def own_probe_interval(self, params):
        return SAMPLING

    def build(self, params):
        H, L, dx = params["column_height"], params["column_width"], params["dx"]
        c0 = self.sound_speed(params)
        eos = water(c0, params)
        particles = water_column(L, H, dx, water_at_rest(H, c0, params))
        tank_x, tank_y = params["tank_length"], params["tank_height"]
        walls = box_walls(0.0, tank_x, 0.0, tank_y, top=params["top"] == "closed")
        return Scene(name=self.name, particles=particles, eos=eos, dx=dx, t_end=params["t_end"],
                     domain=(-0.2, tank_x + 0.2, -0.2, 3.0 * tank_y), walls=walls, gravity=(0.0, -G),
                     scheme=Scheme.from_parameters(params), probes=gauge_probes(params), snapshot_times=snapshot_times(params),
                     output_interval=self.probe_interval(params), metadata=tank_metadata(params))

    # ------------------------------------------------------------------------------------------- scoring
    def inputs(self, params):
        """The gauges H1, H2 and the sensor P2 set one clock together, so each feeds all of Zhou's scores."""
        zhou = (*ZHOU_METRICS, "H1_top_error", "H2_top_error")
        sampling = (f"from the release (t = 0) to t_end, every {SAMPLING:g} s (sphbench's) or finer, "
                    f"{COARSEST:g} s at most (the digitised experiment's spacing); Zhou's windows need t_end >= "
                    f"{T_END:g} s (NaN, no water, reads as 0)")
        where = {name: f"x = {params[f'gauge_{name}']:g} m" for name in GAUGES}
        clocked = {"every": COARSEST, "span": (0.0, params["t_end"])}
        front = probe_input("front", "m", ("front_error",), f"from the release (t = 0), every {SAMPLING:g} s or "
                            f"finer ({COARSEST:g} s at most), up to the wall", "x of the surge front along the floor",
                            every=COARSEST, span=(0.0, None))
        if not has_instruments(params):
            return (front,)
        return (
            *(probe_input(name, "m", zhou, sampling, f"wire gauge at {where[name]}: the wetted length of the "
                          "vertical line (the sum of the wet segments; an air cavity under a jet does not count)",
                          **clocked)
              for name in GAUGES),
            probe_input("P2", "Pa", zhou, sampling, f"mean pressure over the sensor ({params['sensor_size']:g} m "
                        f"across, centred {params['sensor_height']:g} m above the floor) on the right wall",
                        **clocked),
            *(probe_input(f"{name}_top", "m", (f"{name}_top_error",), sampling,
                          f"top of the water on the gauge line at {where[name]}", optional=True, **clocked)
              for name in GAUGES),
            front,
        )

    def clock(self, result):
        """(shift, {probe: Errors}, windows) of Zhou's common clock for this result, or (None, why, None)."""
        params = self.stored_parameters(result)
        if not has_instruments(params):
            return None, "instruments=none", None
        other = differs_from_zhou(params)
        if other:
            return None, ("Zhou's records score his set-up only; this run's " + ", ".join(
                f"{k} = {params[k]:g} (Zhou's {ZHOU_SETUP[k]:g})" for k in other)), None
        records = zhou_records(params["column_height"])
        windows = zhou_windows(records, params["t_end"])
        if any(w is None for w in windows.values()):
            return None, (f"t_end = {params['t_end']:g} s ends before {MIN_WINDOW:g} s of each record's window "
                          f"is simulated (the full windows need t_end >= {T_END:g} s)"), None
        t, sims = {}, {}
        for name in records:
            t[name], sims[name] = _probe(result, name)
        shift, errors = fit_clock(t, sims, records, windows)
        return shift, errors, windows

    def score(self, result):
        params = self.stored_parameters(result)
        H = params["column_height"]
        metrics = []
        shift, errors, windows = self.clock(result)
        tops = ("H1_top_error", "H2_top_error")
        if shift is None:
            metrics += [self.not_scored(n, errors) for n in (*ZHOU_METRICS, *tops)]
        else:
            records = zhou_records(H)
            metrics += self._envelope_metrics(result, records, windows, shift)
            metrics += self._impact_metrics(result, records, windows, shift)
            units = {"H1": "H", "H2": "H", "P2": "rho g H"}
            for name in ("H1", "H2", "P2"):
                w, e = windows[name], errors[name].l2
                full = w[1] - w[0] >= WINDOW + 0.1 - 1e-9
                metrics.append(self.metric(
                    f"{name}_error", params, e, 0.0, e,
                    description=(f"RMS error / {units[name]} over Zhou's t = {w[0]:.3f}-{w[1]:.3f} s "
                                 f"({'the full' if full else 'a shortened'} window, {w[0] - shift:.3f}-"
                                 f"{w[1] - shift:.3f} s after the release), clock shift {shift:.3f} s; "
                                 f"the VoF yardstick scores {VOF_ERRORS[name]:g}")))
            for name, top in zip(("H1", "H2"), tops):
                if f"{name}_top" not in result.probes:
                    metrics.append(self.not_scored(top, f"the result has no probe {name}_top"))
                    continue
                t, sim = _probe(result, f"{name}_top")
                series, scale, _ = records[name]
                e = series_errors(t, sim, series.t, series.values, window=windows[name], shift=shift,
                                  scale=scale).l2
                metrics.append(self.metric(top, params, e, 0.0, e,
                                           description=f"RMS top-of-water error / H at {name}, clock shift "
                                                       f"{shift:.3f} s (reported beside the wire's {name}_error)"))
            offset = shift - CLOCK_ORIGIN
            metrics.append(self.metric("clock_shift", params, offset, 0.0, abs(offset),
                                       description=f"Zhou's clock = run clock + {shift:.4f} s: {offset * 1e3:+.1f} "
                                                   f"ms from the release origin {CLOCK_ORIGIN:g} s (bound "
                                                   f"+-{CLOCK_BOUND * 1e3:.0f} ms)"))
        metrics.append(self._front_metric(result))
        return metrics

    def _envelope_metrics(self, result, records, windows, shift):
        """H1 and H2 against Zhou's range over +-ENVELOPE_TAU around each sample (timing held by the envelope)."""
        params = self.stored_parameters(result)
        out = []
        for name in GAUGES:
            t, sim = _probe(result, name)
            series, scale, _ = records[name]
            w = windows[name]
            e = envelope_errors(t, sim, series.t, series.values, w, shift, ENVELOPE_TAU, scale)
            out.append(self.metric(f"{name}_envelope_error", params, e, 0.0, e,
                                   description=f"RMS distance / H from Zhou's range over +-{ENVELOPE_TAU * 1e3:g} "
                                               f"ms, Zhou's t = {w[0]:.3f}-{w[1]:.3f} s, clock shift {shift:.3f} s"))
        return out

    def _impact_metrics(self, result, records, windows, shift):
        """P2's impact peak, its time, its impulse and the plateau after it, against Zhou's."""
        params = self.stored_parameters(result)
        series, scale, _ = records["P2"]
        impact, plateau = impact_windows(records, windows)
        zhou = impact_features(series.t, np.asarray(series.values) / scale, impact, plateau or impact)
        t, sim = _probe(result, "P2")
        run = impact_features(t + shift, sim / scale, impact, plateau or impact)
        where = f"Zhou's t = {impact[0]:.3f}-{impact[1]:.3f} s, clock shift {shift:.3f} s"
        out = [
            self.metric("P2_peak", params, run.peak, zhou.peak, abs(run.peak - zhou.peak),
                        description=f"impact peak / (rho g H) {run.peak:.3f} against Zhou's {zhou.peak:.3f}, {where}"),
            self.metric("P2_peak_time", params, run.peak_time - zhou.peak_time, 0.0,
                        abs(run.peak_time - zhou.peak_time),
                        description=f"impact peak at Zhou's t = {run.peak_time:.3f} s against his "
                                    f"{zhou.peak_time:.3f} s, {where}"),
            self.metric("P2_impulse", params, run.impulse / IMPACT_SPAN, zhou.impulse / IMPACT_SPAN,
                        abs(run.impulse - zhou.impulse) / IMPACT_SPAN,
                        description=f"impulse / (rho g H sqrt(H/g)) {run.impulse / IMPACT_SPAN:.3f} against "
                                    f"Zhou's {zhou.impulse / IMPACT_SPAN:.3f}, {where}"),
        ]
        if plateau is None:
            out.append(self.not_scored("P2_plateau", f"the run ends before Zhou's t = "
                                                     f"{impact[1] - IMPACT_SPAN + PLATEAU_END:.3f} s, the plateau's end"))
        else:
            out.append(self.metric("P2_plateau", params, run.plateau, zhou.plateau, abs(run.plateau - zhou.plateau),
                                   description=f"mean / (rho g H) {run.plateau:.3f} against Zhou's {zhou.plateau:.3f} "
                                               f"over Zhou's t = {plateau[0]:.3f}-{plateau[1]:.3f} s"))
        return out

    def _front_metric(self, result):
        params = self.stored_parameters(result)
        H, L = params["column_height"], params["column_width"]
        front = result.probes["front"]
        try:
            t_mm, x_mm = front_reference(H, L, front.time[-1], params["tank_length"])
        except ValueError as err:   # too shallow a column for the width scaling
            return self.not_scored("front_error", str(err))
        if t_mm.size < 2:
            return self.not_scored("front_error", "the run ends before two of Martin & Moyce's positions")
        _, x = _probe(result, "front")
        e = series_errors(front.time, x, t_mm, x_mm, scale=H).l2
        return self.metric("front_error", params, e, 0.0, e,
                           description=f"RMS front position error / H against Martin & Moyce's {t_mm.size} "
                                       f"positions before the wall (t <= {t_mm[-1]:.3f} s)")

    def reference_curves(self, result):
        """Zhou's series on the run's clock (shifted as the scores shift them) for the plots."""
        params = self.stored_parameters(result)
        H = params["column_height"]
        curves = {}
        shift, _, _ = self.clock(result)
        if shift is not None:
            for name, (series, _, _) in zhou_records(H).items():
                curves[name] = [(series.t - shift, series.values, "Zhou et al. (1999), on the fitted clock")]
                if name in GAUGES:
                    curves[f"{name}_top"] = curves[name]
        try:
            t_mm, x_mm = front_reference(H, params["column_width"], params["t_end"], params["tank_length"])
            curves["front"] = [(t_mm, x_mm, "Martin & Moyce (1952), width scaling")]
        except ValueError:
            pass
        return curves

    # ------------------------------------------------------------------------------------ falsification
    def _times(self, params):
        return np.arange(0.0, params["t_end"] + 1e-9, 0.005)

    def reference_series(self, params):
        """Zhou's records and Martin & Moyce's front on a run's clock (release at 0): {probe: values}."""
        t = self._times(params)
        H, L = params["column_height"], params["column_width"]
        out = {}
        for name, (series, _, _) in zhou_records(H).items():
            out[name] = np.interp(t + CLOCK_ORIGIN, series.t, series.values, left=0.0, right=series.values[-1])
        t_mm, x_mm = front_reference(H, L, math.inf, params["tank_length"])
        out["front"] = np.minimum(np.interp(t, np.concatenate(([0.0], t_mm)), np.concatenate(([L], x_mm))),
                                  params["tank_length"])
        return out

    def synthetic(self, params, series, diagnostics=None):
        """A result whose probes hold ``series`` ({probe: values on the run's clock}); the tops copy H1, H2."""
        t = self._times(params)
        units = {"H1": "m", "H2": "m", "P2": "Pa", "front": "m"}
        probes = {k: Series(k, t, np.asarray(v, float)[:, None], columns=[k], unit=units[k]) for k, v in series.items()}
        for name in GAUGES:
            probes[f"{name}_top"] = Series(f"{name}_top", t, probes[name].values.copy(), columns=[f"{name}_top"],
                                           unit="m")
        return synthetic_result(self, params, probes=probes, diagnostics=diagnostics or {}, t_reached=params["t_end"])

    def prediction_diagnostics(self, params) -> dict:
        """The diagnostics an independent prediction's run carries (none read here; dambreak2 reads energy)."""
        return {}

    def null_series(self, params):
        """[(label, {probe: values})]: the standard nulls of every record at once (each against its own
        arrival), the front's from the release, and the climatology: each record flat at its own mean over its
        scored window from the water's arrival (the front's from the release to the wall)."""
        ref = self.reference_series(params)
        t = self._times(params)
        records = zhou_records(params["column_height"])
        windows = zhou_windows(records, params["t_end"])
        arrivals = {name: align_by_threshold(series.t, series.values, level) - CLOCK_ORIGIN
                    for name, (series, _, level) in records.items()}
        arrivals["front"] = 0.0
        ends = {name: (windows[name][1] - CLOCK_ORIGIN if windows[name] else arrivals[name] + WINDOW)
                for name in records}
        ends["front"] = float(np.interp(params["tank_length"] - 1e-9, ref["front"], t))
        per_probe = {k: time_series_nulls(t, ref[k], arrivals[k], DELAY) for k in ref}
        for k in ref:
            per_probe[k][CLIMATOLOGY] = climatology(t, ref[k], arrivals[k], ends[k])
        labels = list(per_probe["front"])
        return [(label, {k: per_probe[k][label] for k in ref}) for label in labels]

    def falsification_parameters(self):
        """The ci coarse rung, a column that is not Zhou's (0.6 m wide) and a longer tank: there the Zhou
        metrics are not scored and the width-scaled front must still discriminate."""
        return [{"dx": 0.04}, {"dx": 0.04, "column_width": 0.6}, {"dx": 0.04, "tank_length": 4.0}]

    def null_predictions(self, params):
        """Each null against every barred metric; a scaled record keeps its timing, so it is not asked to
        fail the peak's time. The reported metrics of the same records are targets too (falsify passes them
        over): the skill table ranks the independent predictions against the nulls on them."""
        barred = tuple(m.name for m in DAMBREAK_METRICS if m.tolerance is not None)
        barred += ("H1_error", "H2_error", "P2_error", "P2_plateau")
        untimed = tuple(m for m in barred if m != "P2_peak_time")
        return [NullPrediction(f"{label} (H1, H2, P2 and front)", self.synthetic(params, series),
                               untimed if label.startswith("scaled") else barred)
                for label, series in self.null_series(params)]

    def independent_predictions(self, params):
        """The Fluent VoF run (H1, H2, P2) and Buchner's record of the same sensor (P2), written as runs
        (``dambreak_predictions``); none for a set-up that is not Zhou's."""
        from .dambreak_predictions import dambreak_predictions
        if differs_from_zhou(params) or not has_instruments(params):
            return []
        return dambreak_predictions(self, params)

    def reference_prediction(self, params):
        """Zhou's records on the release clock and Martin & Moyce's front, written as probes."""
        barred = self.barred(params)
        return NullPrediction("Zhou et al. and Martin & Moyce written as probes",
                              self.synthetic(params, self.reference_series(params)), barred, expect="pass")


DAMBREAK = DamBreakCase.registered()
