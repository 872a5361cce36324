"""The case page's ensemble section: each chaotic metric's spread over the round-off twins of a configuration
(``sphbench.evaluation.ensemble``), where the store holds an ensemble (``sphbench sweep --ensemble K``)."""

from __future__ import annotations

import math

from sphbench.evaluation.ensemble import judge_rows, twin_groups


def _fmt(x, digits=4) -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{digits}g}"


def _varying(groups) -> set:
    """The parameters that tell the store's ensembles apart (none where there is one)."""
    keys = {k for rest, _ in groups for k in rest}
    return {k for k in keys if len({repr(rest.get(k)) for rest, _ in groups}) > 1}


def ensemble_section(case, summaries) -> list[str]:
    """A table of the chaotic metrics over each ensemble of ``summaries`` (the stable runs): the twins'
    values (min, median, max), the median error with its bootstrap interval, the bar and the verdict."""
    declared = any(m.chaotic for m in case.metrics)   # chaotic in some variant: its rows say in which
    groups = twin_groups(summaries) if declared else []
    if not groups:
        return []
    varying = _varying(groups) | {"dx"}
    lines = ["## Chaotic metrics over round-off twins", "",
             "A chaotic metric (its declaration says where that was measured) is judged on an ensemble of twins "
             "that differ at round-off: pass where the bootstrap interval of the median error is within the bar, "
             "fail where it is above, indeterminate where it straddles the bar.", "",
             "| configuration | metric | twins | value min | median | max | median error [interval] | bar | "
             "verdict |", "|---|---|---|---|---|---|---|---|---|"]
    for rest, twins in groups:
        label = ", ".join(f"{k}={_fmt(v) if isinstance(v, float) else v}" for k, v in sorted(rest.items())
                          if k in varying)
        for j in judge_rows([t["metrics"] for t in twins]):
            if not j.chaotic:
                continue
            row = j.to_dict()
            low, high = row["interval"]
            shown = "**fail**" if row["verdict"] == "fail" else row["verdict"]
            lines.append(f"| {label} | `{j.name}` | {row['twins']} | {_fmt(row['value_min'])} | "
                         f"{_fmt(row['value_median'])} | {_fmt(row['value_max'])} | {_fmt(row['median_error'])} "
                         f"[{_fmt(low)}, {_fmt(high)}] | {_fmt(row['tolerance'])} | {shown} |")
    return lines + [""]
