"""The published report of a results store: accuracy tables, work-precision and convergence plots, the cases'
own plots, stability limits, and an index page.

``build_report(store_root, out)`` writes one ``out/<case>.md`` per case of the store, with a table per metric
(resolution, particles, steps, wall time, error, observed order beside the expected one, Richardson
extrapolation, grid convergence index), its figures under ``out/<case>/`` and its piece ``out/<case>.json``;
``out/index.md`` (how each piece was made, the sweeps' log, a summary table, the stability map) is assembled
from every piece in ``out``, so the pages of cases this store does not hold stay as they were published
(``sphbench.campaign.published``). Runs are grouped into convergence series (same parameters but dx and dt,
:func:`sphbench.evaluation.ladder.ladder_series`); each series is one line in the plots, labelled by what tells it
apart.
"""

from __future__ import annotations

import math
import platform
import sys
import time
from pathlib import Path

import numpy as np

from sphbench.cases import CASES, get_case
from sphbench.cases.base import ORDER_SCATTER
from sphbench.evaluation.ladder import ladder_series, metric_statistics, series_verdict
from sphbench.run.result import atomic_target
from sphbench.evaluation.scoring import VERDICTS, metric_verdict
from sphbench.evaluation.skill import skill_lines
from sphbench.campaign import finest
from sphbench.campaign.drift import drift_section, is_drift_run
from sphbench.campaign.ensemble_section import ensemble_section
from sphbench.campaign.finest import machine_keys, machine_name
from sphbench.campaign.published import assemble_index, merge_rows, piece_path, read_piece, write_piece
from sphbench.campaign.stability import load_limits
from sphbench.campaign.sweep import read_sweep_log
from sphbench.campaign.store import ResultStore
from sphbench.core.limits import RUN_CFL_LIMIT, STABILITY_CFL_LIMIT


DEFAULT_OUT = Path("results") / "report"
PUBLISHED = Path(__file__).resolve().parents[2] / "docs" / "results"   # the package's published report


class ReportFolderError(ValueError):
    """A report folder that may not be written (one line, for the command line)."""


def report_folder(out, publish: bool) -> Path:
    """Where a report goes: ``out`` (default results/report), or with ``publish`` the published report
    (docs/results), which is written only when asked for: a report of a user's own store must not rewrite the
    published pages of their clone."""
    if publish:
        if out is not None and Path(out).resolve() != PUBLISHED:
            raise ReportFolderError(f"--publish writes {PUBLISHED}; drop --out {out} or --publish")
        if not (PUBLISHED.parents[1] / "pyproject.toml").is_file():   # an installed copy has no docs to publish
            raise ReportFolderError(f"--publish: {PUBLISHED.parents[1]} is no source checkout of sphbench; "
                                    "give --out instead")
        return PUBLISHED
    out = DEFAULT_OUT if out is None else Path(out)
    if out.resolve() == PUBLISHED:
        raise ReportFolderError(f"--out: {out} is the published report ({PUBLISHED}); write it with --publish, "
                                f"or give another folder")
    return out


def reassemble(out) -> Path:
    """The report in ``out`` rendered again without a store, from what it published: each case page from its
    own tables and piece (``sphbench.campaign.republish``), the index from the pieces: a new layout over
    pages whose stores are gone."""
    from sphbench.campaign.published import page_records, read_pieces
    from sphbench.campaign.republish import republish_page
    pieces = read_pieces(out)
    if not pieces:
        raise ReportFolderError(f"--from-pieces: no published pieces (<case>.json) in {out}")
    for name, piece in pieces.items():
        if "page" in piece:
            republish_page(out, name, page_records(name, piece))
    return assemble_index(out, _stability_header)


def _warn(line: str) -> None:
    print(f"sphbench: report: {line}", file=sys.stderr)


def _write_text(path: Path, text: str) -> Path:
    with atomic_target(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path


def _fmt(x, digits=4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    return f"{x:.{digits}g}"


# the digits a page prints of a run's numbers (its runs tables): the page's orders, extrapolations and plots
# are computed from these, so a page re-rendered from its own tables (``republish``) is the page again
PRINTED_DIGITS = {"value": 6, "reference": 6, "error": 4, "tolerance": 4}
ORDER_DIGITS = 3   # an observed order in the orders table


def _printed(x, digits):
    return float(_fmt(x, digits)) if isinstance(x, float) and math.isfinite(x) else x


def as_printed(summary: dict) -> dict:
    """A run summary with dx, the loop time and each metric's numbers at the precision the page prints."""
    metrics = [{**m, **{k: _printed(m.get(k), d) for k, d in PRINTED_DIGITS.items() if k in m}}
               for m in summary["metrics"]]
    return {**summary, "parameters": {**summary["parameters"], "dx": _printed(summary["parameters"]["dx"], 4)},
            "loop_time_s": round(summary["loop_time_s"], 1), "metrics": metrics}


def _label(series: dict) -> str:
    return ", ".join(f"{k}={_fmt(v) if isinstance(v, float) else v}" for k, v in series.items()) or "all runs"


def varying_bar_line(bars: set, source: str) -> str:
    """The sentence of a bar that is a function of the parameters, from the bars of the rows it covers (None:
    reported for that run): said once where every row has the same."""
    if bars == {None}:
        return f"Reported, no bar, for these runs: {source}."
    if len(bars) == 1:
        return f"Bar {next(iter(bars)):g} in every row: {source}."
    return f"Bar of each run in the tolerance column (it depends on the run's parameters): {source}."


def _bar_line(spec, rows) -> str:
    if spec.tolerance is None:
        return f"Reported, no bar: {spec.source}."
    if not callable(spec.tolerance):
        return f"Bar {spec.tolerance:g}: {spec.source}."
    return varying_bar_line({m.get("tolerance") for m in rows}, spec.source)


ORDER_RULE = ("judged within a two-sided band around it, 2 s / sqrt(sum (ln dx - mean ln dx)^2) with s = 0.2 "
              "(the expected cell's +-), and only on errors that fall at every refinement (else: not converging, "
              "a fail)")


def order_line(expected: float, source: str) -> str:
    return f"Expected order {expected:g} in dx ({ORDER_RULE}); why: {source}."


def _order_line(spec) -> list[str]:
    if callable(spec.expected_order):   # each series' order is in the orders table
        return [f"Order {spec.order_source} ({ORDER_RULE}).", ""]
    if spec.expected_order is not None:
        return [order_line(spec.expected_order, spec.order_source), ""]
    return [f"Order: {spec.order_source}.", ""] if spec.order_source else []


NEGATIVE_EXTRAPOLATION = "withdrawn: the extrapolated value is negative, the runs' are not"
NEGATIVE_GCI = "withdrawn (the extrapolated value is negative)"
NO_GCI = "- (not converging)"


def _with_uncertainty(value, uncertainty, digits) -> str:
    if value is None:
        return "-"
    return _fmt(value, digits) + ("" if uncertainty is None else f" +- {uncertainty:.2g}")


def order_cells(label, runs, name, spec, params) -> list[str]:
    """The orders-table row of one series (its runs hold the metric's rows): observed order, expected order
    with its band, verdict (``ladder.series_verdict``), Richardson extrapolation and GCI with their
    uncertainty, note."""
    stats = metric_statistics(runs, name, spec.order_scatter if spec else ORDER_SCATTER)
    verdict, _, note = series_verdict(spec, stats, params)
    expected = spec.order(params) if spec else None
    expected_cell = _fmt(expected) if expected is None or stats["band"] is None else \
        f"{expected:g} +- {stats['band']:.2g}"
    extrapolated = _with_uncertainty(stats["extrapolated"], stats["extrapolated_uncertainty"], 6)
    gci = NO_GCI if stats["converging"] is False else _with_uncertainty(stats["gci"], stats["gci_uncertainty"], 3)
    if "extrapolated value and GCI withdrawn" in stats["note"]:
        extrapolated, gci = NEGATIVE_EXTRAPOLATION, NEGATIVE_GCI
    shown = "**fail**" if verdict == "fail" else f"**{verdict}**" if verdict == "not converging" else verdict
    return [label, _fmt(stats["observed_order"], ORDER_DIGITS), expected_cell, shown, extrapolated, gci, note]


def _metric_table(case, name, groups) -> list[str]:
    spec = next((m for m in case.metrics if m.name == name), None)
    rows = [m for _, runs in groups for r in runs for m in r["metrics"] if m["name"] == name]
    lines = [f"### `{name}`" + (f" ({spec.doc})" if spec else ""), ""]
    if spec:
        lines += [_bar_line(spec, rows), "", *_order_line(spec)]
    lines += ["| series | dx | particles | steps | loop time (s) | value | reference | error | tolerance | "
              "verdict |", "|---|---|---|---|---|---|---|---|---|---|"]
    footer = ["", "| series | observed order | expected | verdict | Richardson extrapolation | GCI (fine) | note |",
              "|---|---|---|---|---|---|---|"]
    for label, runs in groups:
        for r in sorted(runs, key=lambda r: -r["parameters"]["dx"]):
            m = next((m for m in r["metrics"] if m["name"] == name), None)
            if m is None:
                continue
            verdict = metric_verdict(m)
            shown = "**fail**" if verdict == "fail" else verdict
            numbers = " | ".join(_fmt(m.get(k), d) for k, d in PRINTED_DIGITS.items())   # value ... tolerance
            lines.append(f"| {label} | {_fmt(r['parameters']['dx'])} | {r['particles']} | {r['steps']} | "
                         f"{r['loop_time_s']:.1f} | {numbers} | {shown} |")
        if len(runs) >= 2:
            footer.append("| " + " | ".join(order_cells(label, runs, name, spec, runs[0]["parameters"])) + " |")
    return lines + footer + [""]


def _plot_errors(groups, spec, name, x_of, path: Path, xlabel: str, title: str, convergence: bool):
    """One error figure (``sphbench.campaign.error_plots``) written to ``path``, with its caption; None where
    no run has an error of the metric."""
    from sphbench.campaign.error_plots import caption, error_figure
    from sphbench.campaign.plotting import save_figure
    fig = error_figure(groups, name, x_of, spec, xlabel, title, convergence)
    if fig is None:
        return None
    said = caption(fig)
    return save_figure(fig, path, tight=True), said


def external_groups(folders) -> dict:
    """External runs (``sphbench.workflow.external``) scored and grouped for the report: {case: [(code and hardware,
    summaries)]}, one group per code, version and hardware named by the manifests."""
    from sphbench.workflow.external import score_external
    out = {}
    for folder in folders:
        run = score_external(folder)
        groups = out.setdefault(run.result.case, {})
        groups.setdefault(run.manifest.label, []).append(run.summary())
    return {case: list(groups.items()) for case, groups in out.items()}


def _external_section(external) -> list[str]:
    if not external:
        return []
    lines = ["## External runs", "", "Runs of other codes, scored by the same cases (`sphbench score CASE "
             "--external DIR`); their run time in the plots is the manifest's wall time.", "",
             "| code (hardware) | folder | dx | particles | wall time (s) | passed | failed | indeterminate | "
             "reported |", "|---|---|---|---|---|---|---|---|---|"]
    for label, runs in external:
        for r in sorted(runs, key=lambda r: -r["parameters"]["dx"]):
            verdicts = [metric_verdict(m) for m in r["metrics"]]
            lines.append(f"| {label} | `{r['output']}` | {_fmt(r['parameters']['dx'])} | {r['particles']} | "
                         f"{r['wall_time_s']:.1f} | {verdicts.count('pass')} | {verdicts.count('fail')} | "
                         f"{verdicts.count('indeterminate')} | {verdicts.count('reported')} |")
    return lines + [""]


def _by_machine(groups, keys: dict) -> list:
    """The series split by the machine of their runs, each labelled with its key, where there are several:
    loop times compare only within one machine."""
    if len(keys) < 2:
        return groups
    out = []
    for label, runs in groups:
        for machine, key in keys.items():
            mine = [r for r in runs if machine_name(r.get("machine", {})) == machine]
            if mine:
                out.append((f"{label} [{key}]", mine))
    return out


def _case_page(case, store: ResultStore, out: Path, external=()) -> tuple[str, dict]:
    summaries = [as_printed(s) for s in store.summaries(case.name)]
    for s in summaries:   # a run stored before twins existed is twin 0: in the same series as a later twin 0
        s["parameters"].setdefault("twin", 0)
    stable = [s for s in summaries if s["stable"]]
    groups = [(_label(series), runs) for series, runs in ladder_series(stable)] if stable else []
    # a drift run (long, at one dx) is in the drift section and its own rows, not on the convergence lines
    ladder = [(label, runs) for label, runs in groups if not is_drift_run(case, runs[0]["parameters"])]
    keys = machine_keys([{"machine": machine_name(s.get("machine", {}))} for s in summaries])
    external = list(external)
    # beside other codes, each line of the plots names its code: sphbench's own series say so
    plotted = ([(f"sphbench: {label}", runs) for label, runs in ladder] if external else ladder) + external
    timed = ([(f"sphbench: {label}", runs) for label, runs in _by_machine(ladder, keys)] if external else
             _by_machine(ladder, keys)) + external
    clock = ("run time (s): sphbench's time loop, the external codes' wall time" if external else
             "run time of the time loop (s)")
    figures = out / case.name
    records = _finest_records(case, summaries)
    lines = [f"# {case.name}: {case.summary}", "", f"Reference: {case.reference}.", "",
             f"{len(summaries)} runs in the store ({len(summaries) - len(stable)} unstable), "
             f"{sum(s['wall_time_s'] for s in summaries) / 60:.1f} min of wall time in all.", ""]
    lines += finest.page_machines(keys)
    if store.skipped:   # corrupt or unreadable files: named on the page, not silently dropped
        lines += [f"{len(store.skipped)} files of the store left out (not complete results):", ""]
        lines += [f"- {why}" for why in store.skipped] + [""]
    unstable = [s for s in summaries if not s["stable"]]
    if unstable:
        lines += ["Unstable runs:", ""]
        lines += [f"- dx = {_fmt(s['parameters']['dx'])}, {_label({k: s['parameters'][k] for k in ('cfl', 'dt')})}:"
                  f" {s['diagnosis']['message'] if s.get('diagnosis') else ''}" for s in unstable]
        lines.append("")
    lines += finest.page_table(records, keys)
    lines += skill_lines(case, markdown=True)   # does each score rank? (independent predictions, the nulls)
    names = [m.name for m in case.metrics]
    plots = []
    lines += _external_section(external)
    for name in names:
        if not any(m["name"] == name for s in stable + [r for _, runs in external for r in runs]
                   for m in s["metrics"]):
            continue
        spec = next(m for m in case.metrics if m.name == name)
        lines += _metric_table(case, name, groups) if groups else [f"### `{name}`", ""]
        conv = _plot_errors(plotted, spec, name, lambda r: r["parameters"]["dx"],
                            figures / f"convergence_{name}.png", "dx (m)", f"{case.name}: {name} against dx",
                            convergence=True)
        # the time loop only: set-up includes numba's first compilation, which says nothing about the scheme
        wp = _plot_errors(timed, spec, name, lambda r: max(r["loop_time_s"], 1e-3),
                          figures / f"work_precision_{name}.png", clock, f"{case.name}: {name} against run time",
                          convergence=False)
        for drawn, what in ((conv, "convergence"), (wp, "error against run time")):
            if drawn is not None:
                path, said = drawn
                lines += [f"![{name}: {what}]({case.name}/{path.name})", ""]
                lines += [f"*{said[0].upper()}{said[1:]}.*", ""] if said else []
                plots.append(path)
    lines += _case_plots(case, groups, figures)
    lines += drift_section(case, stable, figures)
    lines += ensemble_section(case, stable)
    verdicts = [metric_verdict(m) for s in stable for m in s["metrics"]]
    counts = {v: verdicts.count(v) for v in VERDICTS}
    page = "\n".join(lines).rstrip("\n") + "\n"
    return page, {"runs": len(summaries), "unstable": len(unstable), "plots": len(plots), "verdicts": counts,
                  "finest": records}


def _case_plots(case, groups, figures: Path) -> list[str]:
    """The case's own plots (probes against the reference, extra figures) for the finest run of each series,
    and for the hydrostatic tanks the spurious speed against time."""
    from sphbench.campaign.plotting import plot_result
    from sphbench.run.result import RunResult
    lines = ["## Case plots (finest run of each series)", ""]
    speed_curves = []
    for k, (label, runs) in enumerate(groups):
        finest = min(runs, key=lambda r: r["parameters"]["dx"])
        result = RunResult.read(finest["path"])
        folder = figures / f"series{k}"
        lines.append(f"**{label}**, dx = {_fmt(finest['parameters']['dx'])}:")
        lines.append("")
        for path in plot_result(result, folder):
            lines.append(f"![{path.stem}]({case.name}/{folder.name}/{path.name})")
        lines.append("")
        if "max_speed" in result.diagnostics:
            speed_curves.append((label, result.diagnostics["max_speed"]))
    if case.at_rest and speed_curves:
        import matplotlib.pyplot as plt
        from sphbench.campaign.plotting import save_figure
        fig, ax = plt.subplots(figsize=(5.5, 4))
        for label, series in speed_curves:
            ax.semilogy(series.time, np.maximum(series.values[:, 0], 1e-12), label=label)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("max |u| (m/s)")
        ax.set_title("long-time stability: spurious speed of the tank at rest", fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
        path = save_figure(fig, figures / "spurious_speed.png")
        lines += [f"![spurious speed]({case.name}/{path.name})", ""]
    return lines


def orders_summary(orders) -> str:
    """The finest-rung table's cell of a series' judged orders (``ladder.ladder_orders`` entries: metric,
    observed_order, expected_order, verdict), e.g. ``h_error 0.98 (expected 1: pass)``: the orders table's
    three digits rounded to two, so the page re-rendered from that table says the same."""
    return "; ".join(f"{o['metric']} {_fmt(_printed(o['observed_order'], ORDER_DIGITS), 2)} "
                     f"(expected {o['expected_order']:g}: "
                     f"{o['verdict'] if o['verdict'] == 'pass' else '**' + o['verdict'] + '**'})"
                     for o in orders if o["expected_order"] is not None)


def _finest_records(case, summaries) -> list[dict]:
    """One record per series of a case (``sphbench.campaign.finest``): its finest run's verdicts, its cost and
    machine, and the series' judged convergence orders (``ladder.ladder_orders``)."""
    from sphbench.evaluation.ladder import ladder_orders
    stable = [s for s in summaries if s["stable"]]
    orders = ladder_orders(case, stable) if stable else []
    records = []
    for series, runs in ladder_series(stable):
        if series.get("twin"):   # an ensemble's twin k > 0: its configuration is counted once, by twin 0
            continue
        finest_run = min(runs, key=lambda r: r["parameters"]["dx"])
        verdicts = {}
        for m in finest_run["metrics"]:
            verdicts.setdefault(metric_verdict(m), []).append(m["name"])
        shown = orders_summary([o for o in orders if o["series"] == series]) or \
            ("none expected" if len(runs) > 1 else "one run")
        records.append(finest.record(case, series, finest_run, len(runs), verdicts, shown,
                                     is_drift_run(case, finest_run["parameters"])))
    return records


def _stability_header() -> list[str]:
    return ["## Stability map", "", "Largest stable CFL (dt c0 / eps) found by bisection with the solver's "
            "instability detection, within each row's bracket (its lowest and highest probes). Stability runs "
            f"may go up to CFL {STABILITY_CFL_LIMIT:g}, past classical RK4's limit on the imaginary axis "
            f"(2 sqrt(2) = 2.83) and past the {RUN_CFL_LIMIT:g} that other runs accept; \">=\" marks a "
            "configuration still stable at the top of its bracket.", "", _linear_prediction(), "",
            "| case | configuration | bracket | largest stable CFL | first unstable CFL | "
            "runs | first failure |", "|---|---|---|---|---|---|---|"]


def _linear_prediction() -> str:
    """The linear stability reference's limits (``references.linear_stability``), beside which the bisected
    ones are read."""
    from references.linear_stability import rk4_limit
    limits = {(k, d): rk4_limit(k, 1.33, d) for k in ("gaussian", "wendland") for d in ("none", "rusanov", "delta")}

    def row(kernel):
        return ", ".join(f"{_fmt(limits[kernel, d].cfl_limit, 3)} {name}" for d, name in
                         (("none", "without diffusion"), ("rusanov", "Rusanov"), ("delta", "delta-SPH")))
    rusanov = limits["gaussian", "rusanov"]
    return ("Linear prediction (references/linear_stability.py: the scheme linearised about rest on a lattice, "
            f"each Fourier mode under RK4, kappa 1.33): Gaussian kernel {row('gaussian')}; Wendland "
            f"{row('wendland')}. Rusanov's limit is set by its damping of the shortest waves (up to "
            f"{rusanov.max_damping:.2f} c0/eps, on RK4's real axis whose limit is 2.79); delta-SPH's diffusion "
            "cancels to fourth order in k (its renormalised gradients) and Chen et al.'s two-phase scheme has "
            "none (its plain pressure gradient gives the same modes), so their limit is the acoustic one, "
            "2 sqrt(2) over the fastest mode's 0.86 c0/eps with the Gaussian: above 2.9, which is why most of their "
            "Gaussian rows find no limit in the bracket. Walls, gravity, viscosity, a second phase and the flow "
            "itself are not in the prediction: a bisected limit below the predicted one comes from them.")


def _stability_row(lim) -> str:
    cfls = [p["cfl"] for p in lim["probes"]]
    bracket = f"[{_fmt(min(cfls), 3)}, {_fmt(max(cfls), 3)}]" if cfls else "-"
    unstable = sorted((p for p in lim["probes"] if not p["stable"]), key=lambda p: p["cfl"])
    failure = unstable[0]["message"] if unstable else ""   # at the smallest unstable CFL
    low, high = lim["low"], lim["high"]
    if isinstance(high, float) and math.isnan(high):       # the whole bracket was stable
        stable, unstable_at = f">= {_fmt(low, 3)}", "none in the bracket"
    elif isinstance(low, float) and math.isnan(low):       # even its low end blew up
        stable, unstable_at = f"< {_fmt(high, 3)}", _fmt(high, 3)
    else:
        stable, unstable_at = _fmt(low, 3), _fmt(high, 3)
    return (f"| {lim['case']} | {_label(lim['overrides'])} | {bracket} | {stable} | {unstable_at} | "
            f"{len(lim['probes'])} | {failure} |")


def _sweep_row(row) -> str:
    machine = row.get("machine", {})
    where = f"{machine.get('hostname', '')} ({machine.get('cpu_count', '?')} cores)"
    return (f"| {row['case']} | {row['started']} | {row['runs']} | {row['ran']} | {row['skipped']} | "
            f"{row['wall_time_s'] / 60:.1f} | {row.get('scheduler') or row.get('workers')} | {where} |")


def _versions() -> dict:
    import numba
    import scipy
    from sphbench import __version__
    return {"sphbench": __version__, "python": platform.python_version(), "numpy": np.__version__,
            "numba": numba.__version__, "scipy": scipy.__version__}


def build_report(store_root, out, cases=None, note: str = "", external=()) -> Path:
    """Write the pages of the store's cases (or of ``cases``) and their pieces
    (``sphbench.campaign.published``), and assemble the index from every piece in ``out``: the pages of
    cases this store does not hold stay as they were published. ``external``: folders of other codes' runs
    (``sphbench.workflow.external``) shown beside the store's."""
    store = ResultStore(store_root)
    out = Path(out)
    outside = external_groups(external)
    names = cases or sorted(set(store.cases()) | set(outside))
    if not cases:   # a folder of other results in the store (a copy, a stability study's) is not a case
        for name in [n for n in names if n not in CASES]:
            print(f"sphbench: report: skipping {store.root / name}: not a case ({', '.join(sorted(CASES))})")
        names = [n for n in names if n in CASES]
    from sphbench.run.result import machine_info
    machine = machine_info()
    made = {"generated": time.strftime("%Y-%m-%d %H:%M"), "versions": _versions(), "note": note,
            "machine": f"{machine['machine']}, {machine['cpu_count']} cores, {machine['platform']}"}
    sweeps = read_sweep_log(store.root)
    for name in names:
        case = get_case(name)
        page, info = _case_page(case, store, out, outside.get(name, ()))
        for why in store.skipped:
            _warn(f"left out {why}")
        _write_text(out / f"{name}.md", page)
        v = info["verdicts"]
        line = (f"- [{name}]({name}.md): {case.summary}; {info['runs']} runs, {info['unstable']} unstable; "
                f"barred metrics {v['pass']} passed, {v['fail']} failed"
                + (f", {v['indeterminate']} indeterminate" if v.get("indeterminate") else "")
                + f"; {v['reported']} reported")
        write_piece(out, name, {
            "page": {"made": made, "runs": info["runs"], "case_line": line, "finest": info["finest"]},
            "sweeps": {"made": made, "rows": [_sweep_row(r) for r in sweeps if r["case"] == name]}})
    limits = [lim for lim in load_limits(store.root) if lim["case"] in CASES and (not cases or lim["case"] in cases)]
    for name in sorted({lim["case"] for lim in limits}):
        rows = [{"row": _stability_row(lim), "made": made} for lim in limits if lim["case"] == name]
        earlier = (read_piece(piece_path(out, name)) or {}).get("stability", {}).get("rows", [])
        # the configurations this store has not bisected keep their rows
        write_piece(out, name, {"stability": {"rows": merge_rows(earlier, rows)}})
    return assemble_index(out, _stability_header)
