r"""Kimmoun et al.'s breaking-solitary-wave impact on a wall (Ecole Centrale Marseille): the values the thesis
reports, each with its time window, its source and an uncertainty band, and the thesis's own SPH values.

No curve is digitised here: the thesis prints its experimental pressure histories only as figures (4.20, 4.21,
5.21, 5.24), and the experiment's files are not public. What the thesis *writes* is recorded, word by word
translated into numbers, with where it says it:

* times are relative to the impact onset, ``t = t_sim - 8.88 s`` in its single-phase runs and ``t_sim - 8.953 s``
  in its two-phase runs (Figs. 4.20, 5.21); a simulation must be put on the same clock by an onset rule
  (:func:`sphbench.evaluation.impact.impact_onset`);
* pressures are gauge pressures in mbar (1 mbar = 100 Pa) at the sensors P11, P10, P9, 53, 73 and 93 mm above
  the end of the slope on the (flexible, in the experiment) wall;
* bands: the thesis states no uncertainty for any of these values, and the experiment's repeatability is not
  given for this test (section 1.3 and the opening of chapter 3 speak of a "relative dispersion" of impact
  pressures over repeated tests, without a number). A value read "about X" off a figure (the first peak, the
  dome, the plateaus, the crest speed, which is also the top of Fig. 4.18's 0-2.5 m/s colour scale) therefore
  carries no band: ``low`` and ``high`` are None and the value is reported, never barred. The one written
  bound is the run-up: the ratio 4.38 is read off Fig. 4.19, and water leaked through the gaps beside the
  plate (4.4.2, 4.4.3), which lowers the run-up, so it is a lower bound of the rigid wall's (``low`` = 4.38,
  ``high`` None, judged one-sided; no uncertainty of the reading is stated, so none is subtracted). P11's
  dome is only "a little lower" than P10's: an upper bound alone.

Accuracy of this reference: none is stated for any value (above); nothing is fitted.
"""

from __future__ import annotations

from dataclasses import dataclass

MBAR = 100.0   # Pa

#: sensor name -> height (m) above the end of the slope (thesis 4.4.4, Fig. 4.15)
SENSORS = {"P11": 0.053, "P10": 0.073, "P9": 0.093}

#: the flume of thesis 4.4 (CASES.md section 4)
GEOMETRY = {"flume_length": 14.5, "slope": 1.0 / 14.85, "slope_length": 10.55, "gauge_x": 2.8,
            "depth_experiment": 0.7185, "amplitude": 0.0864, "depth_single_phase": 0.713,
            "closed_top_two_phase": 3.0}

#: simulated time of the impact onset in the thesis's runs (s)
ONSET_SINGLE_PHASE = 8.88
ONSET_TWO_PHASE = 8.953


@dataclass(frozen=True)
class ReportedValue:
    """One value the thesis reports: ``value`` within [``low``, ``high``] over ``window`` (relative time, s)."""

    name: str
    quantity: str                 # "max" over the window, "plateau" (typical level over it), or a scalar
    value: float | None
    unit: str
    low: float | None
    high: float | None
    window: tuple[float, float] | None
    sensor: str | None
    source: str
    note: str = ""

    def contains(self, x: float) -> bool:
        """Whether ``x`` lies within the band (an open side is unbounded)."""
        return (self.low is None or x >= self.low) and (self.high is None or x <= self.high)


EXPERIMENT = (
    ReportedValue("first_peak_P10", "max", 175.0, "mbar", None, None, (0.0, 0.0025), "P10",
                  "thesis 4.4.5, Fig. 4.21", "'P ~ 175 mbar' read off the figure, a 1 ms peak; no uncertainty stated"),
    ReportedValue("dome_P10", "max", 125.0, "mbar", None, None, (0.003, 0.01), "P10",
                  "thesis 4.4.5, Fig. 4.21", "'a maximum at ~ 125 mbar' read off the figure (the air pocket "
                  "closing); no uncertainty stated"),
    ReportedValue("dome_P11", "max", None, "mbar", None, 125.0, (0.003, 0.01), "P11",
                  "thesis 4.4.5, Fig. 4.21", "'a little lower' than at P10: only an upper bound is written"),
    ReportedValue("plateau_P10", "plateau", 87.5, "mbar", None, None, (0.01, 0.025), "P10",
                  "thesis 4.4.5, Figs. 4.20-4.21", "'about 85 mbar', then '90 mbar experimental' (their mean); no "
                  "uncertainty stated"),
    ReportedValue("plateau_P11", "max", 70.0, "mbar", None, None, (0.01, 0.025), "P11",
                  "thesis 4.4.5, Figs. 4.20-4.21", "'the maximum recorded is about 70 mbar'; no uncertainty stated"),
    ReportedValue("plateau_P9", "max", 100.0, "mbar", None, None, (0.01, 0.025), "P9",
                  "thesis 4.4.5, Figs. 4.20-4.21", "'about 100 mbar'; no uncertainty stated"),
    ReportedValue("runup_over_a", "scalar", 4.38, "", 4.38, None, None, None,
                  "thesis 4.4.3, Fig. 4.19", "'about 4.38 (experimental value of Fig. 4.19)'; leakage beside "
                  "the plate lowers it: a lower bound for a rigid wall, no uncertainty stated"),
    ReportedValue("crest_speed", "scalar", 2.5, "m/s", None, None, None, None,
                  "thesis 4.4.2, Fig. 4.18 (PIV)", "the maximum speed, at the jet's tip, at impact: the top of the "
                  "figure's 0-2.5 m/s colour scale, no uncertainty stated"),
)

#: the thesis's single-phase SPH (h = 0.713 m), for comparison and as an independent prediction, never as a
#: reference: figure readings, no uncertainty stated
THESIS_SINGLE_PHASE_SPH = (
    ReportedValue("plateau_P11", "plateau", 50.0, "mbar", None, None, (0.01, 0.025), "P11", "thesis 4.4.5, Fig. 4.21",
                  "'the value of 50 mbar', dx = 0.0015 m"),
    ReportedValue("plateau_P10", "plateau", 50.0, "mbar", None, None, (0.01, 0.025), "P10", "thesis 4.4.5, Fig. 4.21",
                  "'50 mbar still', dx = 0.0015 m"),
    ReportedValue("plateau_P9", "plateau", 25.0, "mbar", None, None, (0.01, 0.025), "P9", "thesis 4.4.5, Fig. 4.21",
                  "'only 25 mbar', dx = 0.0015 m"),
    ReportedValue("runup_over_a", "scalar", 6.08, "", None, None, None, None, "thesis 4.4.3, Fig. 4.19",
                  "'6.08 (numerical value of Fig. 4.19)', h = 0.713 m, dx = 0.0025 m"),
    ReportedValue("crest_speed", "scalar", 2.5, "m/s", None, None, None, None, "thesis 4.4.2, Fig. 4.18",
                  "'the numerical maximum speed (~ 2.5 m/s) is at the jet's tip', dx = 0.002 m"),
)

#: the spurious single-phase peaks (the air cavity closing without air), relative times (s), thesis 4.4.5
SPURIOUS_PEAK_TIMES = (0.025, 0.035)

#: what the thesis's runs cost (particles, wall hours, processors), thesis 4.4 and 5.6
THESIS_COST = (
    {"model": "single phase", "dx": 0.0025, "particles": 1_048_005, "hours": 8.0, "processors": 256},
    {"model": "single phase", "dx": 0.0015, "particles": 2_923_825, "hours": 57.0, "processors": 256},
    {"model": "two phase", "dx": 0.005, "particles": 1_594_459, "hours": 168.0, "processors": 128},
)


def reported(name: str, source=EXPERIMENT) -> ReportedValue:
    """The record called ``name``; ValueError naming the known ones otherwise."""
    for record in source:
        if record.name == name:
            return record
    raise ValueError(f"name: no reported value {name!r}; known: {', '.join(r.name for r in source)}")


def relative_time(t_sim, two_phase: bool = False):
    """The thesis's relative clock for its own runs (its onsets; a new run needs its own onset)."""
    return t_sim - (ONSET_TWO_PHASE if two_phase else ONSET_SINGLE_PHASE)
