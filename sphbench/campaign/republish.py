"""Published case pages re-rendered from their own tables, for pages whose results store is gone.

A case page (``sphbench.campaign.report``) prints, per metric, every run's dx, particles, steps, loop time,
value, reference, error and bar: all that its convergence and work-precision plots draw. ``republish_page``
reads those tables back and rewrites, in place, what a later layout of the report changed: the metric's bar
said once where every row has the same, the expected order's sentence, a negative extrapolation of a quantity
the orders table, recomputed from the rows' errors and values under the current rule (report.order_cells:
an order judged only on errors that fall, within its two-sided band; the extrapolation and GCI with their
uncertainty; a negative extrapolated error norm withdrawn), the two error plots with their caption, and the
finest-rung table the index's matrix links to (from the case's piece, whose records take the orders judged
again: the index reads them there). A page's orders and plots are computed from its numbers as its tables print
them (``report.as_printed``), so re-rendering a page by the same rules is a fixed point; a page published
before that may see a recomputed order move in its third digit. Everything else on the page (its case plots,
its drift section) stays as it was published.
"""

from __future__ import annotations

import re
from pathlib import Path

from sphbench.campaign import finest
from sphbench.campaign.published import piece_path, read_piece, write_piece
from sphbench.campaign.report import (order_cells, order_line, orders_summary, varying_bar_line, _plot_errors,
                                      _write_text)
from sphbench.cases import get_case
from sphbench.evaluation.skill import SKILL_HEADING, skill_lines

RUNS_HEAD = "| series | dx | particles | steps | loop time (s) | value | reference | error | tolerance | verdict |"
ORDERS_HEAD = "| series | observed order | expected | verdict | Richardson extrapolation | GCI (fine) | note |"
OLD_BAR = "Bar depends on the variant: "
OLD_ORDER = ", judged with a "


def _number(cell: str):
    return None if cell == "-" else float(cell)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _runs(lines: list[str], name: str) -> list[dict]:
    """The metric's runs-table rows as run summaries (one metric each), in page order."""
    out = []
    for line in lines:
        series, dx, particles, steps, loop, value, reference, error, tolerance, verdict = _cells(line)
        out.append({"series": series, "parameters": {"dx": float(dx)}, "particles": int(particles),
                    "steps": int(steps), "loop_time_s": float(loop),
                    "metrics": [{"name": name, "value": _number(value), "reference": _number(reference),
                                 "error": _number(error), "tolerance": _number(tolerance),
                                 "passed": verdict == "pass"}]})
    return out


def _table(section: list[str], head: str) -> tuple[int, int]:
    """The [start, end) line range of the table rows under ``head`` in a section (empty where none)."""
    if head not in section:
        return 0, 0
    start = section.index(head) + 2
    end = start
    while end < len(section) and section[end].startswith("|"):
        end += 1
    return start, end


def _section(case, name: str, section: list[str], drift: set[str], figures: Path) -> tuple[list[str], list[dict]]:
    """The metric's section in the current layout, and its series' judged orders (series label, metric,
    observed_order, expected_order, verdict)."""
    spec = next((m for m in case.metrics if m.name == name), None)
    start, end = _table(section, RUNS_HEAD)
    section = section[:start] + [_rejudged(case, spec, line) for line in section[start:end]] + section[end:]
    runs = _runs(section[start:end], name)
    out = []
    after_plot = False   # the caption under a plot goes with it, whatever its wording
    for line in section:
        if line.startswith(f"![{name}: "):
            after_plot = True
            continue   # the plots are drawn again below, with their captions
        if after_plot and (line == "" or (line.startswith("*") and line.endswith(".*"))):
            continue
        after_plot = False
        if spec is not None and spec.tolerance is None and line.startswith(("Bar ", "Reported, no bar")):
            out.append(f"Reported, no bar: {spec.source}.")   # the metric's bar was withdrawn since
        elif line.startswith(OLD_BAR):
            out.append(varying_bar_line({r["metrics"][0]["tolerance"] for r in runs}, line[len(OLD_BAR):].rstrip(".")))
        elif line.startswith("Expected order ") and (OLD_ORDER in line or "; why: " in line):
            out.append(_order_sentence(line))
        else:
            out.append(line)
    start, end = _table(out, ORDERS_HEAD)
    orders = []
    for k in range(start, end):
        label = _cells(out[k])[0]
        mine = [r for r in runs if r["series"] == label]
        if len(mine) >= 2:
            params = _series_parameters(case, label)
            cells = order_cells(label, mine, name, spec, params)
            out[k] = "| " + " | ".join(cells) + " |"
            orders.append({"series": label, "metric": name, "observed_order": _number(cells[1]),
                           "expected_order": spec.order(params) if spec else None,
                           "verdict": cells[3].strip("*")})
    while out and out[-1] == "":
        out.pop()
    out.append("")
    groups = {}
    for r in runs:
        if r["series"] not in drift:   # a drift run is no point of a convergence line
            groups.setdefault(r["series"], []).append(r)
    groups = list(groups.items())
    drawn = [(_plot_errors(groups, spec, name, lambda r: r["parameters"]["dx"],
                           figures / f"convergence_{name}.png", "dx (m)", f"{case.name}: {name} against dx",
                           convergence=True), "convergence"),
             (_plot_errors(groups, spec, name, lambda r: max(r["loop_time_s"], 1e-3),
                           figures / f"work_precision_{name}.png", "run time of the time loop (s)",
                           f"{case.name}: {name} against run time", convergence=False), "error against run time")]
    for plotted, what in drawn:
        if plotted is not None:
            path, said = plotted
            out += [f"![{name}: {what}]({case.name}/{path.name})", ""]
            out += [f"*{said[0].upper()}{said[1:]}.*", ""] if said else []
    return out, orders


def current_verdict(case, spec, series_label: str, verdict: str) -> str:
    """A published run's verdict under the metric's current declaration, where that can be told from the page
    alone: a metric now reported (no bar for any variant) is reported; a pass or fail of a metric now declared
    chaotic for that series is one run of it, indeterminate. Otherwise the published verdict stands (a bar
    that changed with its error's definition needs the runs again)."""
    if spec is None:
        return verdict
    if spec.tolerance is None and not callable(spec.tolerance):
        return "reported"
    if verdict in ("pass", "fail") and spec.is_chaotic(_series_parameters(case, series_label)):
        return "indeterminate"
    return verdict


def _rejudged(case, spec, line: str) -> str:
    """A runs-table row with its verdict (and, for a metric now reported, its bar) under ``current_verdict``."""
    cells = _cells(line)
    verdict = current_verdict(case, spec, cells[0], cells[9].strip("*"))
    if verdict == cells[9].strip("*"):
        return line
    if verdict == "reported":
        cells[8] = "-"
    cells[9] = f"**{verdict}**" if verdict == "fail" else verdict
    return "| " + " | ".join(cells) + " |"


def _rejudged_record(case, record: dict) -> dict:
    """A finest-run record with its metrics' verdicts under ``current_verdict``."""
    lists = {"pass": list(record["passed"]), "fail": list(record["failed"])}
    counts = dict(record["verdicts"])
    for verdict, names in (("pass", record["passed"]), ("fail", record["failed"])):
        for name in names:
            spec = next((m for m in case.metrics if m.name == name), None)
            now = current_verdict(case, spec, record["series"], verdict)
            if now != verdict:
                lists[verdict].remove(name)
                counts[verdict] -= 1
                counts[now] = counts.get(now, 0) + 1
    return {**record, "passed": lists["pass"], "failed": lists["fail"],
            "verdicts": {k: v for k, v in counts.items() if v}}


def _order_sentence(line: str) -> str:
    """An expected order's sentence, of any earlier layout, in the current one."""
    if OLD_ORDER in line:
        expected, source = line[len("Expected order "):].split(OLD_ORDER, 1)
    else:
        expected, source = line[len("Expected order "):].split(" in dx", 1)[0], line.split("; why: ", 1)[1]
    return order_line(float(expected), source.rstrip("."))


def _series_parameters(case, label: str) -> dict:
    """The case's default parameters with those a series label names (``alpha=60, kernel=wendland``): what a
    bar on the series' extrapolated error reads."""
    params = {p.name: p.default for p in case.parameters}
    for item in label.split(", "):
        key, _, text = item.partition("=")
        spec = next((p for p in case.parameters if p.name == key), None)
        if spec is not None:
            params[key] = spec.parse(text)
    return params


def republish_page(out, case_name: str, records: list[dict]) -> Path | None:
    """Rewrite ``out/<case>.md`` in the current layout from its own tables and the case's finest-run
    ``records`` (None where there is no page)."""
    path = Path(out) / f"{case_name}.md"
    if not path.is_file():
        return None
    case = get_case(case_name)
    lines = path.read_text(encoding="utf-8").splitlines()
    drift = {r["series"] for r in records if r["drift"]}
    # the page in sections: its head, then one per heading (### a metric, ## case plots, drift, ...)
    starts = [k for k, line in enumerate(lines) if line.startswith("## ") or line.startswith("### ")] + [len(lines)]
    head, sections = lines[:starts[0]], [lines[a:b] for a, b in zip(starts, starts[1:])]
    # drawn again below: the finest-rung table from the records, the skill table from the case's scoring
    sections = [s for s in sections if s[0] not in ("## Verdicts at the finest rung", SKILL_HEADING)]
    # the machines are said again below (a page republished before says them already)
    head = [line for line in head if not (line.startswith(finest.ONE_MACHINE) or line == finest.SEVERAL_MACHINES
                                          or re.match(r"- M\d+: ", line))]
    while head and head[-1] == "":
        head.pop()
    figures = Path(out) / case_name
    body, orders = [], []
    for section in sections:
        heading = section[0]
        if heading.startswith("### `") and any(line == RUNS_HEAD for line in section):
            rendered, judged = _section(case, heading[len("### `"):].split("`", 1)[0], section, drift, figures)
            body += rendered
            orders += judged
        else:
            body += section
    records = _with_orders(case, [_rejudged_record(case, r) for r in records], orders)
    _keep_records(out, case_name, records)
    keys = finest.machine_keys(records)
    page = [*head, "", *finest.page_machines(keys), *finest.page_table(records, keys),
            *skill_lines(case, markdown=True), *body]
    return _write_text(path, "\n".join(page).rstrip("\n") + "\n")


def _with_orders(case, records: list[dict], orders: list[dict]) -> list[dict]:
    """The finest-run records with their series' orders as judged again (a series none was judged for, a
    single run say, keeps its cell)."""
    out = []
    for r in records:
        mine = [o for m in case.metrics for o in orders if o["series"] == r["series"] and o["metric"] == m.name]
        out.append({**r, "orders": orders_summary(mine) or r["orders"]} if mine else r)
    return out


def _keep_records(out, case_name: str, records: list[dict]) -> None:
    """The records into the case's piece, where the index reads them."""
    piece = read_piece(piece_path(out, case_name))
    if piece is not None and "page" in piece:
        write_piece(out, case_name, {"page": {**piece["page"], "finest": records}})
