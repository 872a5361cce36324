"""Proof that a case's bars discriminate: null predictions scored exactly as a run is scored.

A bar is worth something only if a prediction that knows nothing of the physics fails it. Each case builds,
for the parameters it is tested at, a few synthetic results (``Case.null_predictions``): zero, a flat line at
the reference's mean from the moment the flow can arrive, the reference delayed by a characteristic time
(longer than any fitted alignment window), the reference scaled by 0.5 and by 2, and for a profile a flat
profile and one stretched by 1.3 along its axis. Each names the barred metrics it must fail. Where the
reference itself can be written as a run (``Case.reference_prediction``), the same scoring must pass it, so
a bar is shown to be passable as well as failable.

:func:`falsify` scores them all through ``Case.evaluate`` and returns one row per (prediction, metric);
``sphbench falsify CASE`` prints the table and the tests require every barred metric of every case to be
covered by at least :data:`MIN_NULLS` predictions, each of which it fails.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sphbench.run.result import RunResult
from sphbench.evaluation.scoring import verdict_of

MIN_NULLS = 3   # null predictions each barred metric must fail, at least


CLIMATOLOGY = "climatology"   # the label (its start) of the null that knows the record's mean and nothing else


@dataclass(frozen=True)
class NullPrediction:
    """A synthetic result and the barred metrics it must fail (``expect="fail"``), or, for the reference
    written as a run, pass (``expect="pass"``), or, for a prediction made independently of sphbench (another
    code's run, another record of the same measurement; ``Case.independent_predictions``), score better on
    than every null and the climatology (``expect="skill"``, ``sphbench.evaluation.skill``)."""

    label: str
    result: RunResult
    targets: tuple[str, ...]
    expect: str = "fail"


def time_series_nulls(t, ref, arrival: float, delay: float) -> dict[str, np.ndarray]:
    """The standard null predictions of a time series ``ref`` sampled at ``t`` (the simulation's clock):
    zero; flat at the reference's mean after ``arrival`` (zero before); the reference delayed by ``delay``;
    the reference scaled by 0.5 and by 2."""
    t = np.asarray(t, dtype=float)
    ref = np.asarray(ref, dtype=float)
    after = t >= arrival
    mean = float(ref[after].mean()) if after.any() else float(ref.mean())
    return {
        "zero": np.zeros_like(ref),
        "flat at the mean": np.where(after, mean, 0.0),
        f"delayed {delay:g} s": np.interp(t - delay, t, ref, left=ref[0]),
        "scaled 0.5": 0.5 * ref,
        "scaled 2": 2.0 * ref,
    }


def climatology(t, ref, start: float, end: float) -> np.ndarray:
    """A flat line at the reference's own mean over its scored window [start, end] (from the flow's arrival),
    zero before ``start``: what knowing the record's mean, and nothing of its shape or timing, predicts. ``t``
    evenly spaced, so the mean of its samples is the time mean."""
    t = np.asarray(t, dtype=float)
    ref = np.asarray(ref, dtype=float)
    inside = (t >= start) & (t <= end)
    mean = float(ref[inside].mean()) if inside.any() else float(ref.mean())
    return np.where(t >= start, mean, 0.0)


def synthetic_result(case, params, **fields) -> RunResult:
    """A stable result of ``case`` at ``params`` holding only the given fields (probes, final_state, ...)."""
    return RunResult(case=case.name, parameters=dict(params), stable=True, **fields)


def falsify(case, overrides=None) -> list[dict]:
    """Score every null prediction (and the reference as a run) of ``case`` at the resolved ``overrides``.

    One row per (prediction, target metric): ``prediction``, ``metric``, ``expect`` (fail or pass),
    ``verdict``, ``error``, ``tolerance`` and ``ok`` (the verdict is the expected one).
    """
    params = case.resolve(overrides or {})
    predictions = list(case.null_predictions(params))
    reference = case.reference_prediction(params)
    if reference is not None:
        predictions.append(reference)
    barred = {spec.name for spec in case.metrics if spec.bar(params) is not None}
    rows = []
    for null in predictions:
        metrics = {m.name: m for m in case.evaluate(null.result)}
        for name in null.targets:
            if name not in barred:   # e.g. the dam break's Zhou metrics for a column that is not Zhou's
                continue
            m = metrics[name]
            # the bar against the error, as a twin's error is judged in an ensemble: a chaotic metric's own
            # verdict is indeterminate, which says nothing of whether its bar discriminates
            verdict = verdict_of(m.passed)
            rows.append({"prediction": null.label, "metric": name, "expect": null.expect, "verdict": verdict,
                         "error": m.error, "tolerance": m.tolerance, "ok": verdict == null.expect})
    return rows


def coverage(case, rows, params) -> dict[str, int]:
    """Number of null predictions failed by each metric that is barred at ``params`` (0 where none)."""
    barred = [spec.name for spec in case.metrics if spec.bar(params) is not None]
    return {name: sum(1 for r in rows if r["metric"] == name and r["expect"] == "fail" and r["ok"])
            for name in barred}
