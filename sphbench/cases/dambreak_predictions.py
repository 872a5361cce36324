"""Predictions of Zhou's dam-break records made independently of sphbench, written as runs of the case.

* the Fluent VoF run of Abdolmaleki et al. (2004), digitised beside Zhou's data: H1, H2 and P2, its clock at the
  release. A simulation of the flow, so it is asked to beat the nulls on every record it gives;
* Buchner's (2002) record of the wall sensor 0.160 m above the floor (his P1, the sensor of Zhou's P2, in the
  same MARIN experiment; another digitisation, from another publication, its clock at the release): a
  prediction of Zhou's P2 only. The run needs heights for the common clock: it carries the VoF's, and is
  asked nothing of them. After its last sample (1.805 s) it holds its last value, which only the reported
  RMS reads (the impact and the plateau end by 1.39 s).

* Ritter's (1892) shallow-water dam break, a theory: the front runs at 2 sqrt(g H) from the release, a
  prediction of Martin & Moyce's front only (it is known to run ahead of measured fronts: no bed friction, no
  vertical acceleration), carrying the VoF's heights as Buchner's run does.

Both records are dimensionless in their files (t sqrt(g/H), h/H, p/(rho g H), H = 0.6 m); neither predicts
the front (NaN, read as no water).
"""

from __future__ import annotations

import math

import numpy as np

from sphbench.evaluation.falsify import NullPrediction
from sphbench.evaluation.record_features import _sorted_unique
from .base import G

RHO = 1000.0


def _on_run_clock(t_run, series, H, scale):
    """A dimensionless digitised series on the run's clock (release at 0), in the case's units: zero before
    its first sample, its last value after its last."""
    t, v = _sorted_unique(series.t, series.values)
    return np.interp(t_run, t * math.sqrt(H / G), v * scale, left=0.0, right=v[-1] * scale)


def dambreak_predictions(case, params) -> list[NullPrediction]:
    from references.data import load_buchner_pressure, load_zhou_vof
    H = params["column_height"]
    t = case._times(params)
    vof = load_zhou_vof()
    heights = {"H1": _on_run_clock(t, vof.h1, H, H), "H2": _on_run_clock(t, vof.h2, H, H)}
    no_front = np.full(t.size, np.nan)
    p_scale = RHO * G * H
    vof_run = {**heights, "P2": _on_run_clock(t, vof.p2, H, p_scale), "front": no_front}
    buchner_run = {**heights, "P2": _on_run_clock(t, load_buchner_pressure().p1, H, p_scale), "front": no_front}
    diagnostics = case.prediction_diagnostics(params)
    # the reported metrics of the same records are targets too: the skill table shows how they rank
    heights_targets = ("H1_envelope_error", "H2_envelope_error", "H1_error", "H2_error")
    p2_targets = ("P2_peak", "P2_peak_time", "P2_impulse", "P2_plateau", "P2_error")
    ritter_front = np.minimum(params["column_width"] + 2.0 * math.sqrt(G * H) * t, params["tank_length"])
    ritter_run = {**heights, "P2": vof_run["P2"], "front": ritter_front}
    return [
        NullPrediction("Fluent VoF (Abdolmaleki et al. 2004): H1, H2, P2",
                       case.synthetic(params, vof_run, diagnostics=diagnostics), heights_targets + p2_targets,
                       expect="skill"),
        NullPrediction("Buchner (2002) P1, the same sensor: P2",
                       case.synthetic(params, buchner_run, diagnostics=diagnostics), p2_targets, expect="skill"),
        NullPrediction("Ritter (1892) shallow-water theory: the front", case.synthetic(params, ritter_run,
                       diagnostics=diagnostics), ("front_error",), expect="skill"),
    ]
