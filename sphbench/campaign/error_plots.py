"""The report's error plots: a metric's error against dx (convergence) or against the time loop's run time
(work-precision), one line per series, on log axes.

Beside the points each figure draws the metric's bar (a dashed line where one bar holds for every run, the
bar of each run as a tick at its point where the bar depends on dx or the variant), on the convergence plot
the expected order as a slope line, and a run whose error is exactly 0 (a pass that a log axis cannot show)
as an open triangle on the axis floor. Its y axis names the metric's unit (``MetricSpec.unit``; the title
says how the error is normalised), its legend sits outside the axes.
"""

from __future__ import annotations

import math
import textwrap
import numpy as np

ZERO_LABEL = "error 0 (drawn at the axis floor)"
ZERO_MARKER = "v"


def _points(runs, name, x_of):
    """(x, error, tolerance) of every run with a finite error of the metric."""
    out = []
    for r in runs:
        for m in r["metrics"]:
            error = m.get("error")
            if m["name"] == name and error is not None and math.isfinite(error) and error >= 0:
                out.append((x_of(r), error, m.get("tolerance")))
    return sorted(out)


def error_figure(groups, name, x_of, spec, xlabel: str, title: str, convergence: bool):
    """The figure (or None when no run has an error of ``name``): ``groups`` [(label, summaries)],
    ``x_of(summary)`` its abscissa, ``spec`` the case's MetricSpec (None: an unknown metric)."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import LogFormatterSciNotation
    from sphbench.evaluation.scoring import observed_order
    series = [(label, _points(runs, name, x_of)) for label, runs in groups]
    series = [(label, pts) for label, pts in series if pts]
    if not series:
        return None
    every = [p for _, pts in series for p in pts]
    bars = sorted({tol for _, _, tol in every if tol is not None})
    positive = [e for _, e, _ in every if e > 0] + [b for b in bars if b > 0]
    floor = min(positive) / 3.0 if positive else 1e-12
    fig, ax = plt.subplots(figsize=(8, 4.2))
    ax.set_xscale("log")
    ax.set_yscale("log")
    zero_drawn = False
    for label, pts in series:
        x, e = np.array([p[0] for p in pts]), np.array([p[1] for p in pts])
        shown = label
        nonzero = e > 0
        if convergence and nonzero.sum() >= 2 and np.unique(x[nonzero]).size >= 2:
            shown += f" (slope {observed_order(x[nonzero], e[nonzero]).order:.2f})"
        (line,) = ax.plot(x[nonzero], e[nonzero], "o-", label=shown)
        if not nonzero.all():
            ax.plot(x[~nonzero], np.full((~nonzero).sum(), floor), ZERO_MARKER, ms=8, mfc="none",
                    color=line.get_color(), clip_on=False, label=None if zero_drawn else ZERO_LABEL)
            zero_drawn = True
    if len(bars) == 1:   # a bar of 0 (no such event allowed) lies on the floor with the zero errors
        ax.axhline(bars[0] or floor, color="k", ls="--", lw=1, label=f"bar {bars[0]:g}")
    elif bars:
        ticks = [(x, tol or floor) for x, _, tol in every if tol is not None]
        ax.plot(*zip(*ticks), "_", color="k", ms=14, mew=1.5,
                label="bar of each run (it depends on dx or the variant)")
    if convergence and spec is not None and spec.expected_order is not None:
        dx = np.array(sorted({x for x, _, _ in every}))
        errors_at_coarsest = [e for x, e, _ in every if x == dx[-1] and e > 0]
        if dx.size >= 2 and errors_at_coarsest:
            anchor = math.exp(np.mean(np.log(errors_at_coarsest)))
            ax.plot(dx, anchor * (dx / dx[-1]) ** spec.expected_order, ":", color="0.4", lw=1.5,
                    label=f"expected order {spec.expected_order:g} (slope)")
    top = max(positive) * 3.0 if positive else 1.0
    ax.set_ylim(floor, max(top, floor * 10))
    xs = [x for x, _, _ in every]
    ax.set_xlim(min(xs) / 1.25, max(xs) * 1.25)
    for axis in (ax.xaxis, ax.yaxis):   # under a decade the minor ticks carry the labels
        axis.set_minor_formatter(LogFormatterSciNotation(labelOnlyBase=False, minor_thresholds=(1, 0.5)))
    ax.tick_params(which="minor", labelsize=7)
    unit = spec.unit if spec is not None and spec.unit else "dimensionless"
    ax.set_xlabel(xlabel)
    ax.set_ylabel(f"error of {name} ({unit})")
    how = f"\n{textwrap.shorten(spec.doc, 110)}" if spec is not None and spec.doc else ""
    ax.set_title(title + how, fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    return fig


def caption(fig) -> str:
    """What the figure draws beside its series, for the page under it."""
    labels = [text.get_text() for text in fig.axes[0].get_legend().get_texts()]
    parts = []
    if any(t.startswith("bar ") for t in labels):
        parts.append("dashed line: the bar" if any(t.startswith("bar ") and "each run" not in t for t in labels)
                     else "black ticks: the bar of each run")
    parts += [f"dotted line: the {t[:-8]}" for t in labels if t.startswith("expected order")]
    if ZERO_LABEL in labels:
        parts.append("open triangles on the axis floor: runs whose error is 0 (they pass)")
    return "; ".join(parts)
