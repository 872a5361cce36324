"""Ladders of runs: naming their result files, grouping them into convergence series, observed orders.

A run is summarised as a dict with its full ``parameters`` and its ``metrics`` (``Metric.to_dict()`` rows), the
shape the command line prints with ``--json``.
"""

from __future__ import annotations

from .scoring import grid_convergence_index, observed_order, richardson


def rung_tag(rung: dict) -> str:
    """File-name tag of a ladder rung from its overrides, e.g. ``alpha45_dx0.05``."""
    parts = [f"{k}{v:g}" if isinstance(v, float) else f"{k}{v}" for k, v in sorted(rung.items())]
    return "_".join(parts).replace("/", "-") or "defaults"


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


def ladder_orders(case, summaries):
    """Observed order of each metric that declares one, per convergence series: a log-log fit of its error
    against dx where the metric has a reference, else the three-grid (Richardson) order of its values, with
    the extrapolated value and Roache's GCI."""
    out = []
    for series, runs in ladder_series(summaries):
        for spec in case.metrics:
            if spec.expected_order is None:
                continue
            rows = [(s["parameters"]["dx"], m) for s in runs for m in s["metrics"] if m["name"] == spec.name]
            entry = {"metric": spec.name, "expected_order": spec.expected_order, "series": series}
            try:
                if rows and rows[0][1].get("reference") is not None:
                    pts = [(dx, m["error"]) for dx, m in rows if m["error"] not in (None, 0)]
                    if len(pts) < 2:
                        continue
                    entry["observed_order"] = observed_order(*zip(*pts)).order
                else:
                    pts = [(dx, m["value"]) for dx, m in rows if m["value"] is not None]
                    if len(pts) < 3:
                        continue
                    est = richardson(*zip(*pts))
                    entry.update(observed_order=est.order, extrapolated=est.value,
                                 gci=grid_convergence_index(*zip(*pts)).fine)
            except ValueError as err:  # e.g. oscillatory convergence: say so instead of an order
                entry.update(observed_order=float("nan"), note=str(err))
            out.append(entry)
    return out
