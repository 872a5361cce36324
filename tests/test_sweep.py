"""Sweeps into a results store: planning, resuming after an interruption, process pools and Dask, the report,
and the stability bisection."""

import json
import shutil
import types

import pytest

from sphbench.cases import get_case
from sphbench.cases.base import CaseError
from sphbench.campaign.published import write_piece
from sphbench.campaign.report import build_report
from sphbench.campaign.stability import largest_stable_cfl, load_limits, save_limit
from sphbench.campaign.store import ResultStore, config_key
from sphbench.campaign import sweep
from sphbench.campaign.sweep import parse_param, plan, run_sweep
from sphbench.core.errors import SceneError
from sphbench.core.scheme import Scheme

QUICK = ["t_end=0.05"]   # hydrostatic runs of a few dozen steps


def test_sweep_parameters_parse_to_values():
    assert parse_param("t_end=0.1, 0.2") == ("t_end", ["0.1", "0.2"])
    with pytest.raises(CaseError, match="KEY=V1,V2"):
        parse_param("t_end")


def test_config_key_names_the_full_configuration():
    case = get_case("hydrostatic")
    a, b = case.resolve({}), case.resolve({"dx": 0.1})
    assert config_key("hydrostatic", a) == config_key("hydrostatic", dict(reversed(list(a.items()))))
    assert config_key("hydrostatic", a) != config_key("hydrostatic", b)
    assert config_key("hydrostatic", a) != config_key("dambreak", a)
    # a GPU run is another file; a CPU run's key is the one it had before there was a device
    assert config_key("hydrostatic", a, "cuda") != config_key("hydrostatic", a)
    assert config_key("hydrostatic", a, "cpu") == config_key("hydrostatic", a)


def test_plan_is_the_cross_product_and_validates_first(tmp_path):
    case = get_case("hydrostatic")
    store = ResultStore(tmp_path)
    jobs = plan(case, store, "ci", schemes=["rusanov", "delta"], params=["viscosity=0,0.02"])
    assert len(jobs) == 3 * 2 * 2 and len({j.path for j in jobs}) == 12
    with pytest.raises(CaseError, match="viscosity"):
        plan(case, store, "ci", params=["viscosity=-1"])
    with pytest.raises(CaseError, match="no parameter 'nope'"):
        plan(case, store, "ci", params=["nope=1"])


def test_an_interrupted_sweep_resumes_with_only_the_missing_runs(tmp_path, monkeypatch):
    case = get_case("hydrostatic")
    store = ResultStore(tmp_path)
    jobs = plan(case, store, "ci", params=QUICK)
    real, calls = sweep.run_job, []

    def killed_after_one(*args):
        if calls:
            raise KeyboardInterrupt   # the sweep is killed while the second run is under way
        calls.append(args)
        return real(*args)

    monkeypatch.setattr(sweep, "run_job", killed_after_one)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(jobs, log=lambda *_: None)
    assert [j.path.is_file() for j in jobs] == [True, False, False]
    assert not list(tmp_path.rglob(".*tmp*"))   # no half-written file left behind
    ran = []
    monkeypatch.setattr(sweep, "run_job", lambda *args: ran.append(args[2]) or real(*args))
    summary = run_sweep(jobs, log=lambda *_: None)
    assert summary["ran"] == 2 and summary["skipped"] == 1 and ran == [str(j.path) for j in jobs[1:]]
    assert all(j.path.is_file() for j in jobs)
    assert run_sweep(jobs, log=lambda *_: None)["ran"] == 0
    log = [json.loads(line) for line in (tmp_path / "sweeps.jsonl").read_text().splitlines()]
    assert [row["ran"] for row in log] == [1, 2, 0] and log[0]["machine"]["cpu_count"] >= 1
    assert [row.get("interrupted", False) for row in log] == [True, False, False]   # the killed sweep's line too


def test_local_process_pool_runs_the_jobs(tmp_path):
    case = get_case("hydrostatic")
    jobs = plan(case, ResultStore(tmp_path), "ci", params=QUICK)[:2]
    assert run_sweep(jobs, workers=2, log=lambda *_: None)["ran"] == 2
    assert all(j.path.is_file() for j in jobs)


def test_dask_local_cluster_runs_the_jobs(tmp_path):
    distributed = pytest.importorskip("distributed")
    case = get_case("hydrostatic")
    jobs = plan(case, ResultStore(tmp_path), "ci", params=QUICK)[:2]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        summary = run_sweep(jobs, scheduler=cluster.scheduler_address, log=lambda *_: None)
        assert summary["ran"] == 2 and summary["scheduler"] == cluster.scheduler_address
    stored = ResultStore(tmp_path).summaries("hydrostatic")
    assert sorted(s["parameters"]["dx"] for s in stored) == [0.05, 0.1]


def test_without_a_ladder_the_parameters_choose_the_resolutions(tmp_path):
    case = get_case("beach")
    store = ResultStore(tmp_path)
    jobs = plan(case, store, "none", params=["dx=0.05,0.025"], fixed={"model": "two_phase"})
    assert [j.parameters["dx"] for j in jobs] == [0.05, 0.025]
    assert all(j.parameters["model"] == "two_phase" for j in jobs)
    # with a ladder, the rung's own dx wins over --param (the ladder is the resolution axis)
    assert {j.parameters["dx"] for j in plan(case, store, "ci", params=["dx=0.025"])} == {0.05}


def test_stability_bisection_brackets_the_limit_of_a_case_pushed_unstable():
    """The tank at rest blows up above CFL ~1.5 (the thesis's jets: above about 1.5): the bisection must end
    with a stable low end, an unstable high end, at most tolerance apart, every probe consistent with it."""
    case = get_case("hydrostatic")
    limit = largest_stable_cfl(case, {"dx": 0.1, "t_end": 0.3}, low=0.5, high=2.0, tolerance=0.2)
    assert 1.0 < limit.low < limit.high <= limit.low + 0.2 < 2.0
    for p in limit.probes:
        assert p.stable == (p.cfl <= limit.low), p
        assert p.stable or "unstable at step" in p.message
    # a bracket that starts unstable says so instead of inventing a limit
    hopeless = largest_stable_cfl(case, {"dx": 0.1, "t_end": 0.3}, low=1.9, high=2.0, tolerance=0.05)
    assert hopeless.high == 1.9 and hopeless.low != hopeless.low   # NaN: nothing stable found


def test_stability_runs_alone_go_past_cfl_2_up_to_2_9(monkeypatch):
    """Runs and ``--cfl`` stop at CFL 2; a bisection probes up to 2.9, past RK4's 2 sqrt(2), and its probe
    really runs at that CFL: the scene it simulates has dt = CFL eps / c0."""
    case = get_case("hydrostatic")
    with pytest.raises(CaseError, match="'cfl'"):
        case.resolve({"cfl": 2.5})
    with pytest.raises(SceneError, match=r"cfl must be in \(0, 2.9\]"):
        Scheme(cfl=3.0)
    with pytest.raises(ValueError, match="high <= 2.9"):
        largest_stable_cfl(case, {"dx": 0.1}, low=1.0, high=3.0)
    import types
    from sphbench.run import runner
    seen = []
    def fake_simulate(scene, **_):
        seen.append(scene.time_step() * scene.eos.c0 / scene.eps)
        return types.SimpleNamespace(stable=True, steps=1)
    monkeypatch.setattr(runner, "simulate", fake_simulate)
    limit = largest_stable_cfl(case, {"dx": 0.1}, low=1.0, high=2.9)
    assert seen == pytest.approx([1.0, 2.9]) and limit.low == 2.9   # stable at the top: a bound, not a limit


def _assert_order_is_the_fit_of_the_printed_errors(page, metric, series, expected):
    """The page's observed order of ``series`` for ``metric`` is the least-squares slope of log error on log dx
    of the rows it prints (recomputed here with numpy) where those errors fall at every refinement, and its
    verdict is that slope against the expected order within the two-sided band 2 s / sqrt(sum (ln dx -
    mean)^2), s = 0.2; errors that do not fall are not converging."""
    import numpy as np
    section = page.split(f"### `{metric}`", 1)[1].split("\n### ", 1)[0]
    rows = [[cell.strip() for cell in line.strip("|").split("|")] for line in section.splitlines()
            if line.startswith(f"| {series} |")]
    runs = [(float(r[1]), float(r[7])) for r in rows if len(r) == 10]   # series, dx, ..., error, bar, verdict
    order_row = next(r for r in rows if len(r) == 7)                     # series, order, expected, verdict, ...
    assert len(runs) == 3
    dx, error = np.array(runs).T
    if not np.all(np.diff(error) < 0):
        assert order_row[1] == "-" and order_row[3] == "**not converging**"
        return
    slope = np.polyfit(np.log(dx), np.log(error), 1)[0]
    band = 0.4 / np.sqrt(((np.log(dx) - np.log(dx).mean()) ** 2).sum())
    assert float(order_row[1]) == pytest.approx(slope, abs=6e-3)         # printed to three figures
    assert order_row[2] == f"{expected:g} +- {band:.2g}"
    assert order_row[3] == ("pass" if abs(slope - expected) <= band else "**fail**")


def test_report_of_a_tiny_store(tmp_path, capsys):
    case = get_case("hydrostatic")
    store = ResultStore(tmp_path / "store")
    run_sweep(plan(case, store, "ci", schemes=["rusanov", "delta"], params=QUICK), log=lambda *_: None)
    limit = largest_stable_cfl(case, {"dx": 0.1, "t_end": 0.2}, low=1.0, high=2.0, tolerance=0.5)
    save_limit(store.root, limit)
    assert load_limits(store.root)[0]["case"] == "hydrostatic"
    # a folder of results that is not a case (a copy kept aside) is skipped with a line, not a traceback
    aside = store.root / "hydrostatic_old"
    aside.mkdir()
    shutil.copy(next((store.root / "hydrostatic").glob("*.h5")), aside)
    index = build_report(store.root, tmp_path / "report")
    assert "skipping" in capsys.readouterr().out and not (tmp_path / "report" / "hydrostatic_old.md").exists()
    text = index.read_text()
    assert "[hydrostatic](hydrostatic.md)" in text and "Stability map" in text and "- hydrostatic: generated " in text
    assert "sphbench " in text and "numba " in text      # the versions it was made with
    # the summary: one row per series, its finest run's verdicts and judged orders; no filesystem path
    assert "## Ladders (finest run of each series)" in text and "| [hydrostatic](hydrostatic.md) | diffusion=" in text
    assert str(store.root) not in text and "cores" in text
    page = (tmp_path / "report" / "hydrostatic.md").read_text()
    # one table row per run and metric, an order per series, the plots linked and written
    assert page.count("| diffusion=rusanov | 0.05 |") == len(case.metrics)
    _assert_order_is_the_fit_of_the_printed_errors(page, "pressure_error", "diffusion=delta", expected=1.5)
    figures = tmp_path / "report" / "hydrostatic"
    assert (figures / "convergence_pressure_error.png").is_file()
    assert (figures / "work_precision_pressure_error.png").is_file()
    assert (figures / "spurious_speed.png").is_file()
    assert "](hydrostatic/convergence_pressure_error.png)" in page
    # a case published from another store (another machine) keeps its rows when this store's report is redone
    made = {"generated": "2026-01-01 00:00", "versions": {"sphbench": "0.0"}, "machine": "elsewhere", "note": "a"}
    # (a piece published before the pieces held records: its markdown summary rows are read back)
    row = ("| [dambreak](dambreak.md) | diffusion=delta | 0.012 | 5000 | 4515 | 165 | front_error | **H1_error** | 3 "
           "| none expected |")
    write_piece(tmp_path / "report", "dambreak", {"page": {"made": made, "runs": 3, "case_line": "- [dambreak](x)",
                                                           "summary_rows": [row]}})
    text = build_report(store.root, tmp_path / "report").read_text()
    assert ("| [dambreak](dambreak.md) | diffusion=delta | `delta+visc` | 0.012 | 5000 | 4515 | 165 | M1 | front_error | "
            "**H1_error** | 3 | none expected |") in text
    assert "- M1: elsewhere" in text and "- [dambreak](x)" in text and "(9 runs)" in text
    assert "- dambreak: generated 2026-01-01 00:00 (sphbench 0.0; machine: elsewhere). a" in text
    assert text.count("| [hydrostatic](hydrostatic.md) | diffusion=") == 2 and text.count("- [hydrostatic]") == 1


def test_a_store_of_stability_limits_alone_is_reported(tmp_path, capsys):
    """`sphbench stability --results STORE` writes limits and no runs; `sphbench report` on that store
    replaces the published rows of the configurations it bisected and keeps the others."""
    from sphbench.campaign.stability import StabilityLimit, StabilityProbe
    from sphbench.cli import main
    out = tmp_path / "report"
    made = {"generated": "2026-01-01 00:00", "versions": {"sphbench": "0.0"}, "machine": "elsewhere", "note": "old"}
    old_rows = [{"row": "| hydrostatic | dx=0.05, diffusion=rusanov | [0.25, 2.9] | 1.2 | 1.3 | 8 |  |", "made": made},
                {"row": "| hydrostatic | dx=0.05, diffusion=delta | [0.25, 2.9] | >= 2.9 | none | 2 |  |", "made": made}]
    write_piece(out, "hydrostatic", {"stability": {"rows": old_rows}})
    store = tmp_path / "store"
    fresh = StabilityLimit("hydrostatic", {"dx": 0.05, "diffusion": "rusanov"}, 1.41, 1.45,
                           [StabilityProbe(0.25, True, 10), StabilityProbe(2.9, False, 2, "blew up"),
                            StabilityProbe(1.41, True, 10), StabilityProbe(1.45, False, 5, "blew up at 1.45")])
    save_limit(store, fresh)
    assert main(["report", "--results", str(store), "--out", str(out), "--note", "new"]) == 0
    text = (out / "index.md").read_text()
    assert "| hydrostatic | dx=0.05, diffusion=rusanov | [0.25, 2.9] | 1.41 | 1.45 | 4 | blew up at 1.45 |" in text
    assert "| 1.2 | 1.3 |" not in text                                # the bisected configuration's old row is gone
    assert "| hydrostatic | dx=0.05, diffusion=delta |" in text      # the other is kept, with its note
    assert "old" in text and "new" in text
    capsys.readouterr()
    assert main(["report", "--results", str(tmp_path / "empty"), "--out", str(out)]) == 2
    assert "no runs and no stability limits" in capsys.readouterr().err


def test_a_sweep_line_names_a_chaotic_metric_s_one_run_indeterminate():
    """A chaotic metric's one run is neither a pass nor a fail: the sweep's line says which are so."""
    from sphbench.campaign.sweep import _log_outcome
    lines = []
    job = types.SimpleNamespace(case="bubble", overrides={"dx": 0.2})
    outcome = {"stable": True, "failed": [], "indeterminate": ["centroid_offset"], "reported": ["rise"],
               "scoring_error": "", "particles": 1500, "steps": 2334, "setup_time_s": 0.0, "compile_time_s": 0.0,
               "loop_time_s": 18.0}
    _log_outcome(job, outcome, 1, 1, lines.append)
    assert "indeterminate (one run of a chaotic metric): centroid_offset, reported (no bar): 1" in lines[0]
