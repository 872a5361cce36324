"""Skill: does a score rank? An independent prediction must score better than every null and the climatology.

A bar that nulls fail (``sphbench.evaluation.falsify``) can still be a poor score: an RMS over an impact record,
for one, rates a flat line at the record's mean above a simulation whose peak is a few ms off. A score ranks if
a prediction that knows the physics, made independently of sphbench (``Case.independent_predictions``: another
code's published run, another record of the same measurement), scores a smaller error than every prediction
that does not (``Case.null_predictions``, the climatology among them: a flat line at the record's own mean over
its scored window, from the flow's arrival).

:func:`skill_table` scores them all through ``Case.evaluate`` at one parameter point. Its rows are the metrics
the independent predictions target; the claim, checked by :meth:`SkillTable.violations`, is that on every
barred row the best independent prediction targeting it scores below every null (a NaN error counts as the
worst). Whether each independent prediction also passes the bar is shown, not required: a published
simulation can be worse than the experiment's own uncertainty and still rank above every null.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .falsify import CLIMATOLOGY

SKILL_HEADING = "## Skill"   # the case page's section (the report writes it, a republished page redraws it)


@dataclass(frozen=True)
class Column:
    """One prediction of the table: its label, ``independent`` or ``null``, and the metrics it targets."""

    label: str
    kind: str
    targets: tuple


@dataclass
class SkillTable:
    case: str
    params: dict
    rows: list                       # metric names
    bars: dict                       # metric -> bar (None: reported)
    columns: list                    # Column records, independent predictions first
    errors: dict = field(default_factory=dict)   # (label, metric) -> error (NaN where not computed)
    untested: list = field(default_factory=list)  # barred metrics that no independent prediction targets

    def of(self, kind):
        return [c for c in self.columns if c.kind == kind]

    def best_null(self, metric):
        """(label, error) of the null with the smallest error on ``metric`` among those that target it (NaN
        counted as infinite): a null of another metric may carry the reference itself for this one."""
        errs = [(c.label, _worst_if_nan(self.errors[(c.label, metric)])) for c in self.of("null")
                if metric in c.targets]
        return min(errs, key=lambda x: x[1]) if errs else (None, math.inf)

    def best_independent(self, metric):
        """(label, error) of the best independent prediction that targets ``metric``, or (None, inf)."""
        errs = [(c.label, _worst_if_nan(self.errors[(c.label, metric)])) for c in self.of("independent")
                if metric in c.targets]
        return min(errs, key=lambda x: x[1]) if errs else (None, math.inf)

    def beats_every_null(self, label, metric) -> bool:
        return _worst_if_nan(self.errors[(label, metric)]) < self.best_null(metric)[1]

    def violations(self) -> list[str]:
        """The claim's failures, one line each: a barred row whose best independent prediction does not score
        below every null, or a table without a climatology."""
        out = []
        if not any(c.label.startswith(CLIMATOLOGY) for c in self.of("null")):
            out.append(f"{self.case}: no null named {CLIMATOLOGY!r} (a flat line at the record's own mean)")
        for metric in self.rows:
            if self.bars[metric] is None:
                continue
            label, err = self.best_independent(metric)
            null, null_err = self.best_null(metric)
            if not err < null_err:
                out.append(f"{self.case} {metric}: the best independent prediction ({label}, {err:.4g}) does not "
                           f"score below the best null ({null}, {null_err:.4g})")
        return out

    def to_dict(self) -> dict:
        """JSON-ready: rows, bars, predictions (label, kind, targets), errors per prediction and the claim's
        failures (NaN errors become None)."""
        clean = lambda x: x if math.isfinite(x) else None
        return {"case": self.case, "rows": list(self.rows), "bars": {m: self.bars[m] for m in self.rows},
                "predictions": [{"label": c.label, "kind": c.kind, "targets": list(c.targets),
                                 "errors": {m: clean(self.errors[(c.label, m)]) for m in self.rows}}
                                for c in self.columns],
                "untested": list(self.untested), "violations": self.violations()}

    def lines(self, markdown=False) -> list[str]:
        """The table as text: one line per metric, its bar, each prediction's error (a `*` where an
        independent prediction beats every null, a `!` where it passes the bar), then the legend."""
        keys = [(f"I{k + 1}", c) for k, c in enumerate(self.of("independent"))]
        keys += [(f"N{k + 1}", c) for k, c in enumerate(self.of("null"))]
        head = ["metric", "bar", *(k for k, _ in keys)]
        body = []
        for metric in self.rows:
            bar = self.bars[metric]
            cells = [metric, "reported" if bar is None else f"{bar:.4g}"]
            for _, c in keys:
                e = self.errors[(c.label, metric)]
                cell = "nan" if not math.isfinite(e) else f"{e:.4g}"
                if c.kind == "independent":
                    cell += "*" if self.beats_every_null(c.label, metric) else ""
                    cell += "!" if bar is not None and e <= bar else ""
                cell = cell if metric in c.targets else f"({cell})"
                cells.append(cell)
            body.append(cells)
        legend = [f"{k}: {c.label}" + (f" (targets {', '.join(c.targets)})" if c.kind == "independent" else "")
                  for k, c in keys]
        notes = ["* beats every null and the climatology; ! passes the bar; (..) not a target of that prediction (a null's not counted)"]
        if self.untested:
            notes.append("barred, no independent prediction to rank against: " + ", ".join(self.untested))
        if markdown:
            table = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
            table += ["| " + " | ".join(row) + " |" for row in body]
            return table + [""] + [f"- {x}" for x in legend + notes]
        widths = [max(len(str(r[i])) for r in [head, *body]) for i in range(len(head))]
        fmt = lambda row: "  ".join(str(x).ljust(w) for x, w in zip(row, widths)).rstrip()
        return [fmt(head), *map(fmt, body)] + legend + notes


def _worst_if_nan(x) -> float:
    x = float(x)
    return math.inf if math.isnan(x) else x


def skill_table(case, overrides=None) -> SkillTable | None:
    """The skill table of ``case`` at the resolved ``overrides``; None where the case has no independent
    prediction there."""
    params = case.resolve(overrides or {})
    independent = list(case.independent_predictions(params))
    if not independent:
        return None
    nulls = list(case.null_predictions(params))
    targeted = {m for p in independent for m in p.targets}
    rows = [spec.name for spec in case.metrics if spec.name in targeted]
    bars = {spec.name: spec.bar(params) for spec in case.metrics}
    untested = [name for name, bar in bars.items() if bar is not None and name not in targeted]
    columns = [Column(p.label, "independent", tuple(p.targets)) for p in independent]
    columns += [Column(p.label, "null", tuple(p.targets)) for p in nulls]
    table = SkillTable(case.name, params, rows, bars, columns, untested=untested)
    for prediction in independent + nulls:
        metrics = {m.name: m for m in case.evaluate(prediction.result)}
        for metric in rows:
            table.errors[(prediction.label, metric)] = float(metrics[metric].error)
    return table


def skill_lines(case, overrides=None, markdown=False) -> list[str]:
    """The skill table of ``case`` as printed by ``sphbench describe`` and the report's case page, with the
    claim's verdict under it; [] where the case has no independent prediction; one line where the reference
    data cannot be read."""
    from references.data import DataUnavailable
    try:
        table = skill_table(case, overrides)
    except DataUnavailable as err:   # describe still describes; the table needs the data
        return [f"skill: not computed, the reference data are unavailable ({err})"]
    if table is None:
        return []
    where = ", ".join(f"{k}={v}" for k, v in (overrides or {}).items()) or "the defaults"
    intro = (f"skill (at {where}): each prediction's error, scored as a run is; an independent prediction must "
             "score below every null and the climatology on each barred metric it targets")
    wrong = table.violations()
    verdict = (["claim holds: on every barred metric an independent prediction beats every null and the "
                "climatology"] if not wrong else ["claim FAILS:", *wrong])
    if markdown:
        return [SKILL_HEADING, "", intro[0].upper() + intro[1:] + ".", "", *table.lines(markdown=True), "",
                *(f"**{line}**" if k == 0 else f"- {line}" for k, line in enumerate(verdict)), ""]
    return [intro + ":", *(f"  {line}" for line in table.lines()), *verdict]
