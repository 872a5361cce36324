"""Ladders of runs: naming their result files, grouping them into convergence series, observed orders.

A run is summarised as a dict with its full ``parameters`` and its ``metrics`` (``Metric.to_dict()`` rows), the
shape the command line prints with ``--json``.
"""

from __future__ import annotations

import re

from sphbench.evaluation.scoring import grid_convergence_index, observed_order, richardson


def rung_tag(rung: dict) -> str:
    """File-name tag of a ladder rung from its overrides, e.g. ``alpha-45_dx-0.05``: a ``-`` between each
    name and its value, so that a name ending in a digit stays apart from its value (``gauge_H1-3.5``, not
    ``gauge_H13.5``), and anything but letters, digits, ``.``, ``+`` and ``-`` in a value becomes ``~``
    (a file name on any system)."""
    def value(v):
        return re.sub(r"[^A-Za-z0-9.+-]", "~", f"{v:g}" if isinstance(v, float) else str(v))
    return "_".join(f"{k}-{value(v)}" for k, v in sorted(rung.items())) or "defaults"


def ladder_series(summaries):
    """The runs grouped into convergence series: same parameters but for dx and dt (a ladder may hold several
    angles, scheme variants or a CFL sweep). Returns [(what distinguishes the series, its runs), ...]."""
    def key(s):
        return tuple(sorted((k, repr(v)) for k, v in s["parameters"].items() if k not in ("dx", "dt")))
    groups = {}
    for s in summaries:
        groups.setdefault(key(s), []).append(s)
    varying = {k for s in summaries for k, v in s["parameters"].items()
               if k not in ("dx", "dt") and v != summaries[0]["parameters"].get(k)}
    return [({k: runs[0]["parameters"][k] for k in sorted(varying)}, runs) for runs in groups.values()]


def metric_statistics(runs: list[dict], metric: str) -> dict:
    """Convergence of one metric over one series: ``observed_order`` (the log-log fit of the error against dx
    where the metric has a reference and at least two non-zero errors; otherwise the three-grid order of its
    values), the Richardson ``extrapolated`` value and Roache's ``gci`` of the values on the three finest
    runs, and a ``note`` when convergence is not monotone (the order is then NaN). None where there are too
    few runs."""
    rows = sorted(((r["parameters"]["dx"], m) for r in runs for m in r["metrics"] if m["name"] == metric),
                  key=lambda row: -row[0])
    out = {"observed_order": None, "extrapolated": None, "gci": None, "note": ""}
    has_reference = bool(rows) and rows[0][1].get("reference") is not None
    errors = [(dx, m["error"]) for dx, m in rows if m.get("error") not in (None, 0)]
    values = [(dx, m["value"]) for dx, m in rows if m.get("value") is not None][-3:]
    if has_reference and len(errors) >= 2:
        try:
            out["observed_order"] = observed_order(*zip(*errors)).order
        except ValueError as err:
            out.update(observed_order=float("nan"), note=str(err))
    if len(values) >= 3:
        try:
            est = richardson(*zip(*values))
            out.update(extrapolated=est.value, gci=grid_convergence_index(*zip(*values)).fine)
            if not has_reference:
                out["observed_order"] = est.order
        except ValueError as err:   # e.g. oscillatory convergence: say so instead of an order
            out["note"] = str(err)
            if not has_reference:
                out["observed_order"] = float("nan")
    return out


def judge_order(observed, expected, band) -> bool | None:
    """Whether an observed order reaches its expected one within the one-sided band (None: nothing to judge,
    i.e. no order is expected or none could be observed)."""
    if expected is None or observed is None or observed != observed:   # NaN: non-monotone, not observed
        return None if expected is None else False
    return bool(observed >= expected - band - 1e-9)


def ladder_orders(case, summaries):
    """Observed order of each metric that declares an expected order (or says why none is expected), per
    convergence series (``metric_statistics``), judged against the expected order within its band:
    ``passed`` is True or False, or None where no order is expected."""
    out = []
    for series, runs in ladder_series(summaries):
        if len(runs) < 2:
            continue
        for spec in case.metrics:
            if spec.expected_order is None and not spec.order_source:
                continue
            stats = metric_statistics(runs, spec.name)
            entry = {"metric": spec.name, "expected_order": spec.expected_order, "series": series,
                     "band": spec.order_band if spec.expected_order is not None else None,
                     "order_source": spec.order_source}
            entry.update({k: v for k, v in stats.items() if v not in (None, "")})
            entry["observed_order"] = stats["observed_order"]
            entry["passed"] = judge_order(stats["observed_order"], spec.expected_order, spec.order_band)
            out.append(entry)
    return out
