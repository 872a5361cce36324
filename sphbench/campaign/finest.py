"""The finest run of each convergence series, as the index shows it: a case x scheme matrix of verdicts, the
ladder rungs and the drift runs in separate tables, each row naming the machine its loop time was measured on.

A record (plain JSON, kept in the case's published piece, ``sphbench.campaign.published``) holds one series'
finest run: ``series`` (what tells it apart, as the case page's tables label it), ``scheme`` (its variant
label), ``configuration`` (the series' other parameters), ``drift`` (a long-time run of a tank at rest,
``sphbench.campaign.drift``), ``dx``, ``particles``, ``steps``, ``loop_time_s``, ``machine``, the barred
metrics that ``passed`` and ``failed`` (names), the count of ``verdicts`` of each kind, and the judged
``orders`` as the table prints them. Pieces published before records existed hold markdown rows only:
``records_of_rows`` reads them back (their machine is the one their page was made on).
"""

from __future__ import annotations

import math

from sphbench.cases import get_case
from sphbench.core.scheme import Scheme

SCHEME_KEYS = ("diffusion", "kernel", "viscosity", "linear_eos", "interface")   # what variant_label reads
VERDICT_ORDER = ("pass", "fail", "indeterminate", "reported")


def _fmt(x, digits=4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if isinstance(x, int):
        return str(x)
    return f"{x:.{digits}g}"


def series_label(series: dict) -> str:
    return ", ".join(f"{k}={_fmt(v) if isinstance(v, float) else v}" for k, v in series.items()) or "all runs"


def configuration_of(series: dict) -> str:
    """The series' parameters that are not its scheme (a tank's top, an angle, a run's length), nor its twin
    (a record is an ensemble's twin 0: the configuration is the same for all its twins)."""
    own = {k: v for k, v in series.items() if k not in SCHEME_KEYS and k != "twin"}
    return series_label(own) if own else ""


def machine_name(machine: dict) -> str:
    """A run's machine (``RunResult.machine``) as the index names it: what the report's ``made`` says."""
    if not machine:
        return "unknown machine"
    return f"{machine.get('machine', '?')}, {machine.get('cpu_count', '?')} cores, {machine.get('platform', '?')}"


def record(case, series: dict, finest: dict, runs: int, verdicts: dict, orders: str, drift: bool) -> dict:
    """One series' record from its finest run's summary (``RunResult.read_summary``) and its verdicts
    ({verdict: [metric names]})."""
    p = finest["parameters"]
    return {"case": case.name, "series": series_label(series), "scheme": Scheme.variant_label(p),
            "configuration": configuration_of(series), "drift": drift, "dx": p["dx"],
            "particles": finest["particles"], "steps": finest["steps"], "loop_time_s": finest["loop_time_s"],
            "machine": machine_name(finest.get("machine", {})), "runs": runs,
            "passed": verdicts.get("pass", []), "failed": verdicts.get("fail", []),
            "verdicts": {v: len(names) for v, names in verdicts.items() if names}, "orders": orders}


def _names(cell: str) -> list[str]:
    return [] if cell in ("-", "") else [n.strip().strip("*") for n in cell.split(",")]


def _parse_series(text: str) -> dict:
    if text == "all runs":
        return {}
    return dict(item.split("=", 1) for item in text.split(", "))


def records_of_rows(case_name: str, rows: list[str], machine: str) -> list[dict]:
    """Records from a piece's markdown summary rows (``| [case](case.md) | series | dx | particles | steps |
    loop time | passed | failed | reported | orders |``): the scheme and whether a row is a drift run come from
    the series' parameters over the case's defaults."""
    from sphbench.campaign.drift import is_drift_run
    case = get_case(case_name)
    out = []
    for row in rows:
        cells = [c.strip() for c in row.strip().strip("|").split("|")]
        if len(cells) != 10:
            raise ValueError(f"{case_name}: a published summary row has {len(cells)} cells, not 10: {row!r}")
        _, series_text, dx, particles, steps, loop, passed, failed, reported, orders = cells
        series = _parse_series(series_text)
        params = case.resolve(series)
        passed, failed = _names(passed), _names(failed)
        counts = {"pass": len(passed), "fail": len(failed), "reported": int(reported)}
        out.append({"case": case_name, "series": series_text, "scheme": Scheme.variant_label(params),
                    "configuration": configuration_of(series), "drift": is_drift_run(case, params),
                    "dx": float(dx), "particles": int(particles), "steps": int(steps),
                    "loop_time_s": float(loop), "machine": machine, "runs": None, "passed": passed,
                    "failed": failed, "verdicts": {k: v for k, v in counts.items() if v}, "orders": orders})
    return out


# ------------------------------------------------------------------------------------------- the index

def _anchor(case: str) -> str:
    """The case page's finest-rung table (GitHub's anchor of its heading ``## Verdicts at the finest rung``)."""
    return f"{case}.md#verdicts-at-the-finest-rung"


def _cell(records: list[dict]) -> str:
    counts = {v: sum(r["verdicts"].get(v, 0) for r in records) for v in VERDICT_ORDER}
    text = f"{counts['pass']} / " + (f"**{counts['fail']}**" if counts["fail"] else "0")
    if counts["indeterminate"]:
        text += f" / {counts['indeterminate']}?"
    return text + f" ({counts['reported']})"


def matrix(records: list[dict]) -> list[str]:
    """The case x scheme matrix of the ladders' finest rungs (drift runs apart): in each cell the barred
    metrics passed / failed and, in brackets, those reported, summed over the cell's series; each cell links
    to the case page's rows. A case with several configurations (a tank's top open and closed) has a row
    for each."""
    ladder = [r for r in records if not r["drift"]]
    if not ladder:
        return []
    # the plain variants first, Rusanov before delta-SPH, then by name
    schemes = sorted({r["scheme"] for r in ladder},
                     key=lambda s: (s.count("+"), not s.startswith("rusanov"), not s.startswith("delta"), s))
    rows = {}
    for r in ladder:
        rows.setdefault((r["case"], r["configuration"]), []).append(r)
    configurations = {}
    for case, configuration in rows:
        configurations.setdefault(case, []).append(configuration)
    indeterminate = any(r["verdicts"].get("indeterminate") for r in ladder)
    lines = ["## Verdicts at the finest rung of each ladder", "",
             "Barred metrics passed / **failed**" + (" / indeterminate?" if indeterminate else "") +
             " (and reported, no bar) at the finest run of each convergence series, per case and scheme variant; "
             "a cell links to its rows on the case's page, an empty cell is a scheme the case was not run with. "
             "Drift runs are in their own table below.", "",
             "| case | " + " | ".join(f"`{s}`" for s in schemes) + " |", "|---|" + "---|" * len(schemes)]
    for (case, configuration), group in sorted(rows.items()):
        name = f"{case} ({configuration})" if len(configurations[case]) > 1 and configuration else case
        cells = []
        for scheme in schemes:
            chosen = [r for r in group if r["scheme"] == scheme]
            cells.append(f"[{_cell(chosen)}]({_anchor(case)})" if chosen else "")
        lines.append(f"| [{name}]({case}.md) | " + " | ".join(cells) + " |")
    return lines + [""]


def machine_keys(records: list[dict]) -> dict[str, str]:
    """A short key (M1, M2, ...) for each machine, in order of first appearance."""
    keys = {}
    for r in records:
        keys.setdefault(r["machine"], f"M{len(keys) + 1}")
    return keys


def _machine_legend(keys: dict[str, str]) -> list[str]:
    if len(keys) == 1:
        ((machine, key),) = keys.items()
        return [f"Every loop time of this table was measured on one machine ({key} in column `on`): {machine}.", ""]
    return ["Loop times compare only between rows of the same machine (column `on`):", "",
            *[f"- {key}: {machine}" for machine, key in keys.items()], ""]


def _row(r: dict, key: str) -> str:
    passed = ", ".join(r["passed"]) or "-"
    failed = ", ".join(f"**{n}**" for n in r["failed"]) or "-"
    return (f"| [{r['case']}]({r['case']}.md) | {r['series']} | `{r['scheme']}` | {_fmt(r['dx'])} | "
            f"{r['particles']} | {r['steps']} | {r['loop_time_s']:.0f} | {key} | {passed} | {failed} | "
            f"{r['verdicts'].get('reported', 0)} | {r['orders']} |")


HEAD = ["| case | series | scheme | dx | particles | steps | loop time (s) | on | passed | failed | reported | "
        "orders |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]


def tables(records: list[dict]) -> list[str]:
    """The ladder rungs' table and the drift runs' table, each with its machines named."""
    lines = []
    for drift, heading, what in ((False, "## Ladders (finest run of each series)", "each series' finest rung"),
                                 (True, "## Drift runs (long-time runs of the tanks at rest)",
                                  "the finest long-time run of each series (`sphbench.campaign.drift`)")):
        chosen = sorted((r for r in records if r["drift"] == drift),
                        key=lambda r: (r["case"], r["configuration"], r["scheme"], r["series"]))
        if not chosen:
            continue
        keys = machine_keys(chosen)
        lines += [heading, "", f"One row per series: {what}.", "", *_machine_legend(keys), *HEAD,
                  *[_row(r, keys[r["machine"]]) for r in chosen], ""]
    return lines


ONE_MACHINE = "Every run of this page ran on one machine"
SEVERAL_MACHINES = ("Its runs ran on several machines; loop times compare only within one (the finest-rung "
                    "table's column `on` and the error against run time plots name each run's):")


def page_machines(keys: dict[str, str]) -> list[str]:
    """The case page's sentence on the machines its runs ran on (``keys``: ``machine_keys`` of its runs)."""
    if len(keys) == 1:
        ((machine, key),) = keys.items()
        return [f"{ONE_MACHINE} ({key} in the tables' column `on`): {machine}.", ""]
    if keys:
        return [SEVERAL_MACHINES, "", *[f"- {key}: {machine}" for machine, key in keys.items()], ""]
    return []


def page_table(records: list[dict], keys: dict[str, str]) -> list[str]:
    """The case page's own finest-rung tables, ladders then drift runs (the matrix's cells link here);
    ``keys``: the page's machine keys, which its head names (``page_machines``)."""
    if not records:
        return []
    lines = ["## Verdicts at the finest rung", ""]
    for drift, what in ((False, "Ladders: the finest run of each series."),
                        (True, "Drift runs (long-time runs of the tank at rest), apart from the ladders:")):
        chosen = sorted((r for r in records if r["drift"] == drift),
                        key=lambda r: (r["configuration"], r["scheme"], r["series"]))
        if chosen:
            lines += [what, "", *HEAD, *[_row(r, keys[r["machine"]]) for r in chosen], ""]
    return lines
