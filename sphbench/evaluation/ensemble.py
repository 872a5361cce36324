"""The judgement of a chaotic metric on an ensemble of round-off twins (``sphbench.run.twins``).

A chaotic metric (``MetricSpec.chaotic``: an impact peak, a bubble's break-up) changes by a sizeable part of
its bar between runs that differ only at round-off, so one run's error against the bar is a coin toss. It is
judged on the twins' median error instead, with a bootstrap interval of that median (seeded: the same twins
give the same interval): "pass" where the whole interval is within the bar, "fail" where it is all above, and
"indeterminate" where it straddles the bar (more twins, or a finer resolution, may settle it). A chaotic
metric's ensemble of fewer than ``MIN_TWINS`` twins is indeterminate: with so few the bootstrap interval of a
median is no interval (one twin's is a point, and one run of a chaotic metric is not a verdict). A metric that
is not chaotic is judged the same way at any size: its twins agree to round-off, so its interval is a point
and its verdict is the plain run's.

A NaN error (the quantity was not produced: the water never arrived) counts as an infinite error, above any
bar, as it fails a single run's bar.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sphbench.evaluation.scoring import FAIL, INDETERMINATE, PASS, REPORTED_VERDICT

CONFIDENCE = 0.90    # of the bootstrap interval of the median error
RESAMPLES = 2000     # bootstrap resamples: the interval's ends move by < 1 % of its width between seeds at 5 twins
SEED = 20261224      # the bootstrap's generator: a judgement is a function of the twins' errors alone
MIN_TWINS = 5        # fewer: indeterminate (a 90 % interval of a median of 4 is mostly the two middle values)


@dataclass(frozen=True)
class EnsembleJudgement:
    """A metric over an ensemble: the twins' values and errors, the median error, its bootstrap interval
    (``low``, ``high``) at ``confidence``, the bar and the verdict."""

    name: str
    values: tuple
    errors: tuple
    tolerance: float | None
    median: float
    low: float
    high: float
    verdict: str
    confidence: float = CONFIDENCE
    chaotic: bool = False

    def to_dict(self) -> dict:
        def num(x):
            return None if x is None or not math.isfinite(x) else float(x)
        values = [v for v in self.values if math.isfinite(v)]
        return {"name": self.name, "twins": len(self.errors), "values": [num(v) for v in self.values],
                "errors": [num(e) for e in self.errors], "tolerance": num(self.tolerance),
                "value_min": num(min(values)) if values else None,
                "value_median": num(float(np.median(values))) if values else None,
                "value_max": num(max(values)) if values else None,
                "median_error": num(self.median), "interval": [num(self.low), num(self.high)],
                "confidence": self.confidence, "verdict": self.verdict, "chaotic": self.chaotic}


def median_interval(errors, confidence=CONFIDENCE, resamples=RESAMPLES, seed=SEED) -> tuple[float, float, float]:
    """(median, low, high): the median of ``errors`` (NaN as +inf) and the percentile bootstrap interval of
    the median at ``confidence``. The interval's ends are resampled medians themselves (no interpolation
    between them, which an infinite error would turn into NaN)."""
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence: must be in (0, 1), got {confidence}")
    e = np.asarray(errors, dtype=float)
    if e.ndim != 1 or e.size == 0:
        raise ValueError("errors: need a non-empty one-dimensional sequence")
    e = np.where(np.isnan(e), np.inf, e)
    rng = np.random.default_rng(seed)
    medians = np.median(e[rng.integers(0, e.size, size=(resamples, e.size))], axis=1)
    tail = (1.0 - confidence) / 2.0
    low = float(np.quantile(medians, tail, method="lower"))
    high = float(np.quantile(medians, 1.0 - tail, method="higher"))
    return float(np.median(e)), low, high


def verdict_of_interval(low, high, tolerance, twins, chaotic=True) -> str:
    """pass: the whole interval within the bar; fail: all of it above; indeterminate: it straddles the bar,
    or a chaotic metric's ensemble is smaller than ``MIN_TWINS``; reported: no bar."""
    if tolerance is None:
        return REPORTED_VERDICT
    if chaotic and twins < MIN_TWINS:
        return INDETERMINATE
    if high <= tolerance:
        return PASS
    if low > tolerance:
        return FAIL
    return INDETERMINATE


def judge(name, values, errors, tolerance, chaotic=True, confidence=CONFIDENCE, seed=SEED) -> EnsembleJudgement:
    """A metric's judgement over the twins' ``values`` and ``errors`` against ``tolerance`` (None: reported)."""
    median, low, high = median_interval(errors, confidence, seed=seed)
    verdict = verdict_of_interval(low, high, None if tolerance is None else float(tolerance), len(errors), chaotic)
    return EnsembleJudgement(name, tuple(float(v) for v in values), tuple(float(e) for e in errors),
                             None if tolerance is None else float(tolerance), median, low, high, verdict,
                             confidence, chaotic)


def _number(x):
    return math.nan if x is None else float(x)


def judge_rows(twins_metrics) -> list[EnsembleJudgement]:
    """Every metric of an ensemble from its twins' metric rows (``Metric.to_dict()`` lists, one per twin, as a
    result file stores them): the metrics every twin has, in the first twin's order, each against the first
    twin's bar (the twins share their parameters, so their bars)."""
    if not twins_metrics:
        return []
    by_twin = [{m["name"]: m for m in rows} for rows in twins_metrics]
    out = []
    for row in twins_metrics[0]:
        name = row["name"]
        if not all(name in t for t in by_twin):
            continue
        rows = [t[name] for t in by_twin]
        out.append(judge(name, [_number(r.get("value")) for r in rows], [_number(r.get("error")) for r in rows],
                         row.get("tolerance"), chaotic=bool(row.get("chaotic"))))
    return out


def twin_groups(summaries) -> list[tuple[dict, list]]:
    """Runs (``RunResult.read_summary`` dicts, or anything with ``parameters``) grouped into ensembles: those
    whose parameters differ in ``twin`` alone, each group of two twins or more, in twin order, beside its
    parameters less ``twin``."""
    groups = {}
    for s in summaries:
        rest = {k: v for k, v in s["parameters"].items() if k != "twin"}
        groups.setdefault(repr(sorted(rest.items())), (rest, []))[1].append(s)
    out = []
    for rest, runs in groups.values():
        twins = sorted(runs, key=lambda s: s["parameters"].get("twin", 0))
        if len({s["parameters"].get("twin", 0) for s in twins}) == len(twins) > 1:
            out.append((rest, twins))
    return out
