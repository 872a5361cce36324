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
from sphbench.campaign.error_plots import ZERO_LABEL, ZERO_MARKER, caption, error_figure  # noqa: E402
from sphbench.campaign.report import PUBLISHED, _metric_table, build_report, report_folder  # noqa: E402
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
    assert "## Verdicts at the finest rung" in page and "Every run of this page ran on one machine: " in page
    # every loop time of the index's table was measured on one machine, which it names
    assert "Every loop time of this table was measured on one machine: " in index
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
    assert "Every loop time of this table was measured on one machine: x86_64" in "\n".join(lines[drift_at:])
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
    assert "rusanov (slope 1.50)" in [t.get_text() for t in legend.get_texts()]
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
    zero = next(line for line in ax.get_lines() if line.get_label() == ZERO_LABEL)
    assert zero.get_marker() == ZERO_MARKER and list(zero.get_xdata()) == [0.05]
    assert zero.get_ydata()[0] == pytest.approx(ax.get_ylim()[0])   # on the floor, not below it
    assert ZERO_LABEL in [t.get_text() for t in ax.get_legend().get_texts()]
    assert "open triangles on the axis floor" in caption(fig)
    # a series whose every error is 0 is drawn too (before, it vanished)
    assert _figure([("delta", [_run(0.1, 0.0, tolerance=0.5)])], spec) is not None


def test_a_negative_extrapolation_of_an_error_norm_is_not_a_result():
    case = get_case("hydrostatic")
    # a speed (never negative) that falls too slowly: Richardson's extrapolation overshoots below zero
    runs = [_run(dx, v, tolerance=None, name="spurious_speed") for dx, v in ((0.1, 0.01), (0.05, 0.006),
                                                                             (0.025, 0.003))]
    text = "\n".join(_metric_table(case, "spurious_speed", [("rusanov", runs)]))
    assert "not meaningful: the extrapolated value is negative" in text
    assert "-0.00" not in text.split("Richardson")[1]
    # values that converge while their errors do not fall monotonically: no GCI
    runs = [_run(dx, abs(v - 1.12), value=v, reference=1.12, tolerance=None, name="spurious_speed")
            for dx, v in ((0.1, 1.0), (0.05, 1.1), (0.025, 1.15))]
    footer = [line for line in _metric_table(case, "spurious_speed", [("rusanov", runs)])
              if line.startswith("| rusanov |") and "observed" not in line][-1]
    assert "- (the errors do not fall monotonically)" in footer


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
