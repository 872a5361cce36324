"""The report's rendering (sphbench.campaign.report, finest, error_plots): the index's case x scheme matrix,
ladder and drift tables apart with their machines, the error plots' bar, slope and zero errors, pages that
say each thing once and never print a meaningless extrapolation, and the folder it writes."""

import math
import shutil
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

from sphbench.cases import get_case  # noqa: E402
from sphbench.campaign import finest  # noqa: E402
from sphbench.campaign import error_plots  # noqa: E402
from sphbench.campaign.error_plots import ZERO_LABEL, ZERO_MARKER, caption, error_figure, error_unit  # noqa: E402
from sphbench.campaign.published import write_piece  # noqa: E402
from sphbench.campaign.report import (NEGATIVE_EXTRAPOLATION, NEGATIVE_GCI, ORDER_RULE, PUBLISHED, _metric_table, build_report,  # noqa: E402
                                      report_folder)
from sphbench.campaign.republish import republish_page  # noqa: E402
from sphbench.campaign.store import ResultStore  # noqa: E402
from sphbench.campaign.sweep import plan, run_sweep  # noqa: E402
from sphbench.cli import main  # noqa: E402
from sphbench.evaluation.scoring import metric_verdict  # noqa: E402

MACHINE = {"machine": "x86_64", "cpu_count": 2, "platform": "Linux-test"}


def _run(dx, error, tolerance=0.1, value=None, reference=0.0, loop=1.0, name="pressure_error", machine=MACHINE,
         **params):
    return {"parameters": {"dx": dx, **params}, "particles": 100, "steps": 10, "loop_time_s": loop,
            "machine": machine, "metrics": [{"name": name, "value": error if value is None else value,
                                             "reference": reference, "error": error, "tolerance": tolerance,
                                             "passed": tolerance is None or error <= tolerance}]}


@pytest.fixture(scope="module")
def tiny_store(tmp_path_factory):
    """hydrostatic's ci ladder with two schemes, a few dozen steps a run."""
    root = tmp_path_factory.mktemp("store")
    store = ResultStore(root)
    run_sweep(plan(get_case("hydrostatic"), store, "ci", schemes=["rusanov", "delta"], params=["t_end=0.05"]),
              log=lambda *_: None)
    return store


def test_the_matrix_counts_the_finest_runs_verdicts(tiny_store, tmp_path):
    index = build_report(tiny_store.root, tmp_path / "report").read_text()
    lines = index.splitlines()
    head = lines.index("## Verdicts at the finest rung of each ladder")
    assert head < lines.index("## Ladders (finest run of each series)") < lines.index("## Cases")
    header = next(line for line in lines[head:] if line.startswith("| case |"))
    row = next(line for line in lines[head:] if line.startswith("| [hydrostatic](hydrostatic.md) |"))
    cells = dict(zip([c.strip(" `") for c in header.split("|")[2:-1]], [c.strip() for c in row.split("|")[2:-1]]))
    assert set(cells) == {"rusanov", "delta"}
    for scheme in ("rusanov", "delta"):
        runs = [s for s in tiny_store.summaries("hydrostatic") if s["parameters"]["diffusion"] == scheme]
        fine = min(runs, key=lambda s: s["parameters"]["dx"])
        verdicts = [metric_verdict(m) for m in fine["metrics"]]
        failed = verdicts.count("fail")
        shown = f"{verdicts.count('pass')} / {f'**{failed}**' if failed else 0} ({verdicts.count('reported')})"
        assert cells[scheme] == f"[{shown}](hydrostatic.md#verdicts-at-the-finest-rung)"
    page = (tmp_path / "report" / "hydrostatic.md").read_text()
    assert "## Verdicts at the finest rung" in page
    assert "Every run of this page ran on one machine (M1 in the tables' column `on`): " in page
    # every loop time of the index's table was measured on one machine, which it names
    assert "Every loop time of this table was measured on one machine (M1 in column `on`): " in index
    assert "## Drift runs" not in index   # none in this store


def test_the_pages_say_each_thing_once(tiny_store, tmp_path):
    build_report(tiny_store.root, tmp_path / "report")
    page = (tmp_path / "report" / "hydrostatic.md").read_text()
    assert "judged with a" not in page and "depends on the variant" not in page
    # surface_error's bar is one number; pressure_error's depends on dx, so each row has its own
    assert "Bar 0.5: derivation" in page
    assert "Bar of each run in the tolerance column (it depends on the run's parameters)" in page
    assert "Expected order 1.5 in dx (judged within" in page and "why: the bound's order" in page


def test_drift_runs_and_ladder_rungs_have_separate_tables_with_their_machines():
    other = {"machine": "arm64", "cpu_count": 8, "platform": "Darwin"}
    case = get_case("hydrostatic")
    delta = _run(0.05, 0.01, machine=MACHINE, diffusion="delta")
    rusanov = _run(0.025, 0.01, machine=other, diffusion="rusanov")
    drift = _run(0.05, 0.01, diffusion="rusanov")
    records = [finest.record(case, {"diffusion": "rusanov", "t_end": 1.0}, rusanov, 2, {"pass": ["a"]}, "-", False),
               finest.record(case, {"diffusion": "delta", "t_end": 1.0}, delta, 2, {"fail": ["a"]}, "-", False),
               finest.record(case, {"diffusion": "rusanov", "t_end": 64.0}, drift, 1, {"pass": ["a"]}, "-", True)]
    lines = finest.tables(records)
    ladder_at, drift_at = lines.index("## Ladders (finest run of each series)"), \
        lines.index("## Drift runs (long-time runs of the tanks at rest)")
    ladder_rows = [line for line in lines[ladder_at:drift_at] if line.startswith("| [hydrostatic]")]
    drift_rows = [line for line in lines[drift_at:] if line.startswith("| [hydrostatic]")]
    assert len(ladder_rows) == 2 and len(drift_rows) == 1 and "t_end=64" in drift_rows[0]
    # two machines in the ladder table: each row says where it ran, and the legend names them
    assert "- M1: x86_64, 2 cores, Linux-test" in lines[ladder_at:drift_at]
    assert "- M2: arm64, 8 cores, Darwin" in lines[ladder_at:drift_at]
    assert [(row.split("|")[3].strip(), row.split("|")[8].strip()) for row in ladder_rows] == \
        [("`delta`", "M1"), ("`rusanov`", "M2")]
    assert "measured on one machine (M1 in column `on`): x86_64" in "\n".join(lines[drift_at:])
    matrix = "\n".join(finest.matrix(records))
    assert "t_end=64" not in matrix and "[1 / 0 (0)]" in matrix and "[0 / **1** (0)]" in matrix


def _figure(groups, spec, convergence=True):
    return error_figure(groups, "pressure_error", lambda r: r["parameters"]["dx"], spec, "dx (m)", "t",
                        convergence)


def test_the_convergence_plot_draws_the_bar_the_expected_slope_and_its_units():
    spec = next(m for m in get_case("hydrostatic").metrics if m.name == "pressure_error")
    runs = [_run(dx, 0.2 * dx ** 1.5) for dx in (0.1, 0.05, 0.025)]
    fig = _figure([("rusanov", runs)], spec)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "dx (m)" and ax.get_ylabel() == "error of pressure_error (dimensionless)"
    assert spec.doc[:30] in ax.get_title()
    lines = {line.get_label(): line for line in ax.get_lines()}
    bar = lines["bar 0.1"]
    assert set(bar.get_ydata()) == {0.1} and bar.get_linestyle() == "--"
    slope = lines["expected order 1.5 (slope)"]
    x, y = slope.get_xdata(), slope.get_ydata()
    assert math.log(y[-1] / y[0]) / math.log(x[-1] / x[0]) == pytest.approx(1.5)
    legend = ax.get_legend()
    assert legend.get_bbox_to_anchor().x0 > ax.get_window_extent().x1 - 1   # beside the axes, not on the points
    # the series first, then what is drawn beside them
    assert [t.get_text() for t in legend.get_texts()] == ["rusanov (slope 1.50)", "bar 0.1",
                                                          "expected order 1.5 (slope)"]
    # the x ticks are the runs' own dx
    fig.canvas.draw()
    assert [t.get_text() for t in ax.get_xticklabels()] == ["0.025", "0.05", "0.1"]
    assert caption(fig) == "dashed line: the bar; dotted line: the expected order 1.5"
    # a bar that depends on dx: a tick at each run, no single line
    fig = _figure([("rusanov", [_run(dx, 0.01, tolerance=dx) for dx in (0.1, 0.05)])], spec)
    labels = [line.get_label() for line in fig.axes[0].get_lines()]
    assert "bar of each run (it depends on dx or the variant)" in labels and not any(
        label.startswith("bar 0") for label in labels)


def test_a_zero_error_is_drawn_on_the_axis_floor_with_its_own_marker():
    spec = next(m for m in get_case("hydrostatic").metrics if m.name == "surface_error")
    fig = _figure([("rusanov", [_run(0.1, 0.02, tolerance=0.5), _run(0.05, 0.0, tolerance=0.5)])], spec)
    ax = fig.axes[0]
    (zero,) = [line for line in ax.get_lines() if line.get_marker() == ZERO_MARKER]
    assert list(zero.get_xdata()) == [0.05] and not zero.get_clip_on()
    assert zero.get_ydata()[0] == pytest.approx(ax.get_ylim()[0])   # on the floor, not below it
    assert ZERO_LABEL in [t.get_text() for t in ax.get_legend().get_texts()]
    assert "open triangles on the axis floor" in caption(fig)
    # a bar of 0 (only an error 0 passes) lies on the floor too, and says so
    fig = _figure([("rusanov", [_run(0.1, 0.02, tolerance=0.0), _run(0.05, 0.0, tolerance=0.0)])], spec)
    ax = fig.axes[0]
    (bar,) = [line for line in ax.get_lines() if line.get_label().startswith("bar 0")]
    assert set(bar.get_ydata()) == {ax.get_ylim()[0]} and "only an error 0 passes" in bar.get_label()
    assert caption(fig).startswith("dashed line on the axis floor: the bar, 0")
    # a series whose every error is 0 is drawn too (before, it vanished)
    assert _figure([("delta", [_run(0.1, 0.0, tolerance=0.5)])], spec) is not None
    # but errors all 0 against a bar of 0 leave a log axis nothing to show
    assert _figure([("delta", [_run(0.1, 0.0, tolerance=0.0), _run(0.05, 0.0, tolerance=0.0)])], spec) is None


def test_the_error_axis_has_the_error_s_unit_not_the_value_s():
    # the run-up is in m, its error |R - R_ref| / R_ref is not; the onset is in s, and so is its error
    runup = next(m for m in get_case("soliton").metrics if m.name == "runup")
    runs = [_run(dx, abs(r - 0.05) / 0.05, value=r, reference=0.05, name="runup") for dx, r in ((0.02, 0.06),
                                                                                             (0.01, 0.052))]
    assert runup.unit == "m" and error_unit(runup, runs, "runup") == "relative to the reference: dimensionless"
    fig = error_figure([("delta", runs)], "runup", lambda r: r["parameters"]["dx"], runup, "dx (m)", "t", True)
    assert fig.axes[0].get_ylabel() == "error of runup (relative to the reference: dimensionless)"
    # the beach's band errors: the distance outside the experiment's band / the value, neither of the two
    band = next(m for m in get_case("beach").metrics if m.name == "first_peak_P10")
    runs = [_run(0.05, 0.12, value=26.4, reference=20.0, tolerance=0.0, name="first_peak_P10")]   # band 20 +- 20 %
    assert band.unit and error_unit(band, runs, "first_peak_P10") == "dimensionless"
    onset = next(m for m in get_case("beach").metrics if m.name == "onset")
    runs = [_run(dx, abs(t - 8.88), value=t, reference=8.88, tolerance=None, name="onset")
            for dx, t in ((0.05, 8.95), (0.025, 8.9))]
    assert error_unit(onset, runs, "onset") == "s"
    fig = error_figure([("delta", runs)], "onset", lambda r: r["parameters"]["dx"], onset, "dx (m)", "t", True)
    assert fig.axes[0].get_ylabel() == "error of onset (s)"


def test_a_negative_extrapolation_of_an_error_norm_is_not_a_result():
    case = get_case("hydrostatic")
    # a speed (never negative) that falls too slowly: Richardson's extrapolation overshoots below zero
    runs = [_run(dx, v, tolerance=None, name="spurious_speed") for dx, v in ((0.1, 0.01), (0.05, 0.006),
                                                                             (0.025, 0.003))]
    text = "\n".join(_metric_table(case, "spurious_speed", [("rusanov", runs)]))
    assert NEGATIVE_EXTRAPOLATION in text and NEGATIVE_GCI in text
    assert "-0.00" not in text.split("Richardson")[1].split("|")[5]
    # values that converge while their errors do not fall monotonically: not converging, no GCI
    runs = [_run(dx, abs(v - 1.12), value=v, reference=1.12, tolerance=None, name="spurious_speed")
            for dx, v in ((0.1, 1.0), (0.05, 1.1), (0.025, 1.15))]
    footer = [line for line in _metric_table(case, "spurious_speed", [("rusanov", runs)])
              if line.startswith("| rusanov |") and "observed" not in line][-1]
    assert "| - (not converging) |" in footer and "| **not converging** |" in footer


def test_the_report_never_writes_the_published_pages_unless_asked(tmp_path, capsys, monkeypatch):
    assert report_folder(None, False) == Path("results") / "report"
    assert report_folder(None, True) == PUBLISHED and report_folder(str(PUBLISHED), True) == PUBLISHED
    before = {p: p.stat().st_mtime_ns for p in PUBLISHED.glob("*")}
    monkeypatch.chdir(PUBLISHED.parents[1])
    for argv in (["report", "--out", "docs/results"], ["report", "--out", str(PUBLISHED), "--from-pieces"],
                 ["report", "--publish", "--out", str(tmp_path)]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and ("--publish" in err)
    assert {p: p.stat().st_mtime_ns for p in PUBLISHED.glob("*")} == before


def test_the_published_pieces_re_render_the_index(tmp_path, capsys):
    for piece in PUBLISHED.glob("*.json"):
        shutil.copy(piece, tmp_path)
    assert main(["report", "--from-pieces", "--out", str(tmp_path)]) == 0
    index = (tmp_path / "index.md").read_text()
    assert index.index("## Verdicts at the finest rung of each ladder") < index.index("## Ladders")
    assert "## Drift runs (long-time runs of the tanks at rest)" in index and "## Stability map" in index
    ladder = index.split("## Ladders")[1].split("## Drift runs")[0]
    assert "t_end=63.86" not in ladder and "t_end=63.86" in index.split("## Drift runs")[1]
    assert "| [dambreak2 (top=open)](dambreak2.md) |" in index
    capsys.readouterr()
    assert main(["report", "--from-pieces", "--out", str(tmp_path / "empty")]) == 2
    assert "no published pieces" in capsys.readouterr().err


OLD_PAGE = """# hydrostatic: a tank at rest

Reference: exact.

4 runs in the store (0 unstable), 1.0 min of wall time in all.

### `spurious_speed` (max particle speed at t_end / sqrt(g H))

Bar depends on the variant: derivation: g eps / c0.

Expected order 1, judged with a g eps / c0 is first order in dx.

| series | dx | particles | steps | loop time (s) | value | reference | error | tolerance | verdict |
|---|---|---|---|---|---|---|---|---|---|
| diffusion=rusanov | 0.1 | 100 | 10 | 1.0 | 0.01 | - | 0.01 | 0.05 | pass |
| diffusion=rusanov | 0.05 | 400 | 20 | 4.0 | 0.006 | - | 0.006 | 0.05 | pass |
| diffusion=rusanov | 0.025 | 1600 | 40 | 16.0 | 0.003 | - | 0.003 | 0.05 | pass |
| diffusion=rusanov, t_end=64 | 0.05 | 400 | 9000 | 60.0 | 0.02 | - | 0.02 | 0.05 | pass |

| series | observed order | expected | verdict | Richardson extrapolation | GCI (fine) | note |
|---|---|---|---|---|---|---|
| diffusion=rusanov | 0.87 | 1 | pass | -0.0015 | 0.5 |  |
| diffusion=rusanov, t_end=64 | - | 1 | reported | - | - |  |

![spurious_speed: convergence](hydrostatic/convergence_spurious_speed.png)

*Dashed line: the bar.*

![spurious_speed: error against run time](hydrostatic/work_precision_spurious_speed.png)

## Case plots (finest run of each series)

kept as published
"""

OLD_ROWS = ["| [hydrostatic](hydrostatic.md) | diffusion=rusanov | 0.025 | 1600 | 40 | 16 | spurious_speed | - | 0 | "
            "spurious_speed 0.87 (expected 1: pass) |",
            "| [hydrostatic](hydrostatic.md) | diffusion=rusanov, t_end=64 | 0.05 | 400 | 9000 | 60 | spurious_speed | - "
            "| 0 | one run |"]


def test_a_published_page_is_re_rendered_from_its_own_tables(tmp_path, monkeypatch):
    (tmp_path / "hydrostatic.md").write_text(OLD_PAGE)
    made = {"generated": "2026-01-01 00:00", "versions": {}, "machine": "x86_64, 2 cores, Linux-old"}
    write_piece(tmp_path, "hydrostatic", {"page": {"made": made, "runs": 4, "case_line": "- x",
                                                   "summary_rows": OLD_ROWS}})
    drawn = []
    real = error_plots.error_figure

    def recording(groups, *args, **kwargs):
        drawn.append([label for label, _ in groups])
        return real(groups, *args, **kwargs)
    monkeypatch.setattr(error_plots, "error_figure", recording)
    assert main(["report", "--from-pieces", "--out", str(tmp_path)]) == 0
    page = (tmp_path / "hydrostatic.md").read_text()
    # the bar said once, the expected order's sentence whole, the negative extrapolation withdrawn
    assert "Bar 0.05 in every row: derivation: g eps / c0." in page and "depends on the variant" not in page
    assert f"Expected order 1 in dx ({ORDER_RULE}); why: g eps / c0 is first order in dx." in page
    assert "judged with a" not in page
    # the order recomputed from the table (no reference: the three-grid order of the values 0.01, 0.006,
    # 0.003 is 0.415, below 1 - 0.41) in place of the published 0.87 pass, the negative extrapolation and its
    # GCI withdrawn in place of the published -0.0015 and 0.5
    row = next(line for line in page.splitlines() if line.startswith("| diffusion=rusanov | 0.415 |"))
    assert f"| 1 +- 0.41 | **fail** | {NEGATIVE_EXTRAPOLATION} | {NEGATIVE_GCI} |" in row and "-0.0015" not in page
    assert "converges slower than expected beyond the band" in row
    # and so in the finest-rung table and the index, from the piece's records
    assert "spurious_speed 0.41 (expected 1: **fail**)" in page.split("## Verdicts at the finest rung")[1]
    assert "spurious_speed 0.41 (expected 1: **fail**)" in (tmp_path / "index.md").read_text()
    # the plots drawn again without the drift run, each once with its caption; the rest of the page kept
    assert drawn == [["diffusion=rusanov"], ["diffusion=rusanov"]]
    for plot in ("convergence_spurious_speed", "work_precision_spurious_speed"):
        assert page.count(f"(hydrostatic/{plot}.png)") == 1 and (tmp_path / "hydrostatic" / f"{plot}.png").is_file()
    assert page.count("*Dashed line: the bar; dotted line: the expected order 1.*") == 1
    assert page.count("*Dashed line: the bar.*") == 1
    assert page.endswith("## Case plots (finest run of each series)\n\nkept as published\n")
    # the finest-rung table the index links to, ladders and drift runs apart, on the page's machine
    assert "Every run of this page ran on one machine (M1 in the tables' column `on`): x86_64, 2 cores, " \
           "Linux-old." in page
    ladder, drift = page.split("## Verdicts at the finest rung")[1].split("### `")[0].split("Drift runs")
    assert "| diffusion=rusanov | `rusanov` | 0.025 |" in ladder and "t_end=64" not in ladder
    assert "| diffusion=rusanov, t_end=64 | `rusanov` | 0.05 |" in drift
    # rendering it again changes nothing
    assert republish_page(tmp_path, "hydrostatic", finest.records_of_rows("hydrostatic", OLD_ROWS, made["machine"]))
    assert (tmp_path / "hydrostatic.md").read_text() == page


def test_an_installed_copy_has_no_published_report_to_write(tmp_path, capsys, monkeypatch):
    from sphbench.campaign import report
    monkeypatch.setattr(report, "PUBLISHED", tmp_path / "site-packages" / "docs" / "results")
    assert main(["report", "--publish", "--from-pieces"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "no source checkout" in err and "--out" in err
    assert not (tmp_path / "site-packages").exists()


def test_a_republished_run_takes_its_metric_s_current_declaration():
    """From the page alone: a metric whose bar was withdrawn is reported (its bar cell emptied), a pass of a
    metric now chaotic for that series is one run of it (indeterminate), and anything else stands as
    published; the finest-run records' lists and counts follow."""
    from sphbench.campaign.republish import _rejudged, _rejudged_record, current_verdict
    jet, bubble = get_case("jet"), get_case("bubble")
    withdrawn, kept = jet.spec("wall_pressure_l2"), jet.spec("peak_position")
    assert withdrawn.bar(jet.resolve({})) is None and kept.bar(jet.resolve({})) is not None
    row = "| diffusion=rusanov | 0.05 | 19900 | 602 | 34.6 | 0.08 | 0 | 0.08 | 0.09197 | pass |"
    assert _rejudged(jet, withdrawn, row) == "| diffusion=rusanov | 0.05 | 19900 | 602 | 34.6 | 0.08 | 0 | 0.08 | - | reported |"
    assert _rejudged(jet, kept, row) == row
    offset = bubble.spec("centroid_offset")
    assert current_verdict(bubble, offset, "diffusion=rusanov, interface=none, top=closed", "**fail**".strip("*")) \
        == "indeterminate"
    assert current_verdict(bubble, offset, "diffusion=rusanov, interface=cohesion, top=closed", "pass") == "pass"
    record = {"series": "diffusion=rusanov, interface=none, top=closed", "passed": ["start_acceleration"],
              "failed": ["centroid_offset"], "verdicts": {"pass": 1, "fail": 1, "reported": 4}}
    again = _rejudged_record(bubble, record)
    assert again["passed"] == ["start_acceleration"] and again["failed"] == []
    assert again["verdicts"] == {"pass": 1, "indeterminate": 1, "reported": 4}
    jet_record = {"series": "diffusion=rusanov", "passed": ["wall_pressure_l2", "peak_position"], "failed": [],
                  "verdicts": {"pass": 2, "reported": 4}}
    assert _rejudged_record(jet, jet_record)["verdicts"] == {"pass": 1, "reported": 5}


def test_re_rendering_a_report_from_its_own_pieces_is_a_fixed_point(tiny_store, tmp_path):
    """A page's orders, extrapolations and error plots are computed from the numbers as the page prints them,
    so re-rendering it from its own tables (``--from-pieces``) changes no digit and no pixel."""
    out = tmp_path / "report"
    build_report(tiny_store.root, out)
    first = {p.relative_to(out): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}
    assert main(["report", "--from-pieces", "--out", str(out)]) == 0
    again = {p.relative_to(out): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}
    assert set(again) == set(first)
    # the index says the minute it was assembled: every other byte, the pages' PNGs included, is the same
    changed = sorted(str(p) for p in first if again[p] != first[p] and p.name != "index.md")
    assert changed == []
    assert any(p.suffix == ".png" and p.name.startswith("convergence_") for p in first)
