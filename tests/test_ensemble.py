"""Ensembles of round-off twins: the bootstrap judgement of a chaotic metric, the twins themselves, and
``--ensemble`` on the command line (files, summary, validation, nothing overwritten)."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from sphbench import api
from sphbench.cases.base import MetricSpec
from sphbench.cli import EXIT_BAD_INPUT, main
from sphbench.evaluation.ensemble import MIN_TWINS, judge, judge_rows, median_interval, twin_groups
from sphbench.evaluation.scoring import Metric, metric_verdict
from sphbench.run import twins

TINY = {"dx": 0.1, "t_end": 0.05}   # the tank at rest: 100 particles, 17 steps


# ------------------------------------------------------------------------------------ the judgement

SPREAD = [0.05, 0.08, 0.10, 0.12, 0.15, 0.20]   # six twins' errors, median 0.11


def test_an_interval_under_the_bar_passes_over_it_fails_across_it_is_indeterminate():
    median, low, high = median_interval(SPREAD)
    assert median == pytest.approx(0.11) and low < median < high
    assert judge("m", SPREAD, SPREAD, high * 1.01).verdict == "pass"
    assert judge("m", SPREAD, SPREAD, low * 0.99).verdict == "fail"
    across = (low + high) / 2
    assert low < across < high and judge("m", SPREAD, SPREAD, across).verdict == "indeterminate"
    # the interval's ends: a bar just below the top is not enough to pass, just above the bottom not to fail
    assert judge("m", SPREAD, SPREAD, high * 0.99).verdict == "indeterminate"
    assert judge("m", SPREAD, SPREAD, low * 1.01).verdict == "indeterminate"


def test_the_bootstrap_is_seeded_and_its_interval_is_a_real_one():
    assert median_interval(SPREAD) == median_interval(SPREAD)
    _, low, high = median_interval(SPREAD)
    # 90 % of the resampled medians of six spread values cover more than the two middle ones
    assert low <= 0.08 and high >= 0.15
    assert median_interval([0.1] * 6)[1:] == (0.1, 0.1)


def test_a_nan_error_counts_above_any_bar():
    assert judge("m", [math.nan] * 6, [math.nan] * 6, 1e9).verdict == "fail"
    # one twin of six without the quantity: the median and interval still come from the others
    errors = [0.01, 0.01, 0.01, 0.01, 0.01, math.nan]
    assert judge("m", errors, errors, 0.02).verdict in ("pass", "indeterminate")
    assert median_interval(errors)[0] == 0.01


def test_a_small_ensemble_of_a_chaotic_metric_is_indeterminate_a_steady_one_keeps_its_verdict():
    few = [0.01] * (MIN_TWINS - 1)
    assert judge("m", few, few, 1.0, chaotic=True).verdict == "indeterminate"
    assert judge("m", few * 2, few * 2, 1.0, chaotic=True).verdict == "pass"
    assert judge("m", [0.01], [0.01], 1.0, chaotic=False).verdict == "pass"
    assert judge("m", [2.0], [2.0], 1.0, chaotic=False).verdict == "fail"
    assert judge("m", few, few, None).verdict == "reported"


def test_one_run_of_a_chaotic_metric_is_not_a_verdict():
    steady = Metric("m", 0.5, 0.0, 0.5, 1.0)
    chaotic = Metric("m", 0.5, 0.0, 0.5, 1.0, chaotic=True)
    assert steady.verdict == "pass" and chaotic.verdict == "indeterminate"
    assert chaotic.passed is True   # the comparison is still shown; it is no verdict
    assert metric_verdict(chaotic.to_dict()) == "indeterminate" and metric_verdict(steady.to_dict()) == "pass"
    assert Metric("m", 0.5, 0.0, 0.5, None, chaotic=True).verdict == "reported"
    with pytest.raises(ValueError, match="chaotic"):
        MetricSpec("m", "", "doc", 1.0, source="a bar", chaotic=True)


def test_rows_of_twins_are_judged_per_metric_with_the_chaotic_flag():
    def rows(error):
        return [Metric("peak", error, 0.0, error, 0.1, chaotic=True).to_dict(),
                Metric("level", 0.01, 0.0, 0.01, 0.1).to_dict()]
    judged = {j.name: j for j in judge_rows([rows(e) for e in (0.2, 0.25, 0.3, 0.4, 0.5)])}
    assert judged["peak"].chaotic and judged["peak"].median == 0.3 and judged["peak"].verdict == "fail"
    assert judged["level"].verdict == "pass" and not judged["level"].chaotic


def test_twins_are_grouped_by_every_parameter_but_the_twin():
    runs = [{"parameters": {"dx": dx, "twin": k}} for dx in (0.1, 0.05) for k in (2, 0, 1)]
    runs.append({"parameters": {"dx": 0.025, "twin": 0}})   # alone: no ensemble
    groups = twin_groups(runs)
    assert [rest for rest, _ in groups] == [{"dx": 0.1}, {"dx": 0.05}]
    assert [[r["parameters"]["twin"] for r in g] for _, g in groups] == [[0, 1, 2], [0, 1, 2]]


# ------------------------------------------------------------------------------------------ the twins

def test_a_twin_moves_each_particle_by_round_off_seeded_and_twin_0_not_at_all():
    case = api.get_case("hydrostatic")
    params = case.resolve(TINY)

    def positions(twin):
        scene = case.build(params)
        twins.perturb(scene, twin)
        return scene.particles.x.copy(), scene.particles.y.copy(), scene.dx
    x0, y0, dx = positions(0)
    xb, yb, _ = case.build(params).particles.x, case.build(params).particles.y, None
    assert np.array_equal(x0, xb) and np.array_equal(y0, yb)
    x1, y1, _ = positions(1)
    moved = np.maximum(np.abs(x1 - x0), np.abs(y1 - y0))
    assert np.all(moved <= twins.TWIN_OFFSET * dx * (1 + 1e-6)) and np.count_nonzero(moved) == x0.size
    assert moved.max() > 0.5 * twins.TWIN_OFFSET * dx
    x1b, _, _ = positions(1)
    x2, _, _ = positions(2)
    assert np.array_equal(x1, x1b) and not np.array_equal(x1, x2)


def test_twin_0_is_the_plain_run_bit_for_bit_and_twin_1_differs_at_round_off(tmp_path):
    plain = api.run_case("hydrostatic", TINY, out=tmp_path / "plain.h5").result
    ensemble = api.run_ensemble("hydrostatic", TINY, 2, out=tmp_path / "twins")
    first, second = (r.result for r in ensemble.runs)
    for key in ("x", "y", "u", "v", "rho"):
        assert np.array_equal(plain.final_state[key], first.final_state[key]), key
    dx = TINY["dx"]
    apart = np.max(np.abs(second.final_state["x"] - first.final_state["x"]))
    assert 0 < apart < 1e-6 * dx
    assert [m["error"] for m in plain.metrics] == [m["error"] for m in first.metrics]
    assert ensemble.runs[1].parameters["twin"] == 1 and ensemble.runs[0].parameters["twin"] == 0


def test_twin_0_keeps_the_store_key_of_the_plain_run(tmp_path):
    plain = api.plan_sweep("hydrostatic", ladder="none", params=["dx=0.1"], fixed={"t_end": 0.05},
                           results=tmp_path)
    ens = api.plan_sweep("hydrostatic", ladder="none", params=["dx=0.1"], fixed={"t_end": 0.05},
                         results=tmp_path, ensemble=3)
    assert [j.parameters["twin"] for j in ens] == [0, 1, 2]
    assert ens[0].path == plain[0].path and len({j.path for j in ens}) == 3


# ------------------------------------------------------------------------------------- the command line

def run_cli(*args):
    proc = subprocess.run([sys.executable, "-m", "sphbench.cli", *args], capture_output=True, text=True, timeout=600)
    return proc.returncode, proc.stdout, proc.stderr


@pytest.mark.parametrize("args,needle", [
    (["run", "hydrostatic", "--ensemble", "0"], "--ensemble must be an integer from 1 to 1000"),
    (["run", "hydrostatic", "--ensemble", "1001"], "--ensemble must be an integer from 1 to 1000"),
    (["run", "hydrostatic", "--ensemble", "2.5"], "--ensemble must be an integer from 1 to 1000"),
    (["run", "hydrostatic", "--ensemble", "3", "--set", "twin=1"], "leave out --set twin"),
    (["run", "hydrostatic", "--ensemble", "3", "--ladder", "ci"], "--ladder or --ensemble, not both"),
    (["run", "hydrostatic", "--set", "twin=1000"], "'twin' must be an integer >= 0 and <= 999"),
    (["sweep", "hydrostatic", "--ensemble", "-2", "--dry-run"], "--ensemble must be an integer from 1 to 1000"),
    (["sweep", "hydrostatic", "--ensemble", "2", "--param", "twin=0,1", "--dry-run"], "leave out --param twin"),
])
def test_a_bad_ensemble_is_one_line_naming_it(args, needle):
    code, _, err = run_cli(*args)
    assert code == EXIT_BAD_INPUT and needle in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_api_refuses_a_bad_size():
    for bad in (0, -1, 1001, 2.0, True, "3"):
        with pytest.raises(api.UsageError, match="--ensemble"):
            api.check_ensemble(bad)


def test_the_cli_writes_k_twin_files_and_a_summary_and_never_overwrites(tmp_path, capsys):
    out = tmp_path / "ens"
    out.mkdir()
    stem = "hydrostatic_dx-0.1_t_end-0.05"
    foreign = out / f"{stem}_twin-1.h5"   # another run's file where twin 1 would go: not a result of this one
    foreign.write_bytes(b"someone else's file")
    argv = ["run", "hydrostatic", "--dx", "0.1", "--t-end", "0.05", "--ensemble", "3", "--out", str(out),
            "--no-progress", "--json"]
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    files = [out / f"{stem}.h5", out / f"{stem}_twin-1_2.h5", out / f"{stem}_twin-2.h5"]
    assert summary["files"] == [str(f) for f in files] and all(f.is_file() for f in files)
    assert foreign.read_bytes() == b"someone else's file"
    written = out / f"{stem}_ensemble.json"
    assert summary["output"] == str(written)
    on_disk = json.loads(written.read_text())
    assert on_disk["twins"] == 3 and {m["name"] for m in on_disk["metrics"]} >= {"pressure_error"}
    assert all(m["twins"] == 3 and m["verdict"] == "pass" for m in on_disk["metrics"])
    from sphbench.run.result import RunResult

    def states():   # a finished twin reused is rescored (its metrics stored again), never run again
        return {f: (RunResult.read(f).final_state["x"].tobytes(), RunResult.read(f).created) for f in files}
    before, summary_bytes = states(), written.read_bytes()
    # the same command again: the finished twins are reused; the summary goes to a new name
    assert main(argv) == 0
    again = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert again["files"] == summary["files"] and again["output"] == str(out / f"{stem}_ensemble_2.json")
    assert states() == before and written.read_bytes() == summary_bytes
    assert sorted(p.name for p in out.glob("*.h5")) == sorted([f.name for f in files] + [foreign.name])


def test_a_sweep_ensemble_prints_each_configuration_judged(tmp_path, capsys):
    store = tmp_path / "store"
    assert main(["sweep", "hydrostatic", "--ladder", "none", "--param", "dx=0.1", "--set", "t_end=0.05",
                 "--ensemble", "2", "--results", str(store)]) == 0
    out = capsys.readouterr().out
    assert "2 runs" in out and "ensemble of 2 twins" in out and "PASS" in out and "pressure_error" in out
    assert len(list((store / "hydrostatic").glob("*.h5"))) == 2


# ------------------------------------------------------------------------------------------- the report

def test_the_report_shows_a_chaotic_metrics_spread_over_each_ensemble():
    from types import SimpleNamespace

    from sphbench.campaign.ensemble_section import ensemble_section
    case = SimpleNamespace(metrics=[SimpleNamespace(name="peak", chaotic=True),
                                    SimpleNamespace(name="level", chaotic=False)])

    def run(dx, twin, peak):
        return {"parameters": {"dx": dx, "twin": twin},
                "metrics": [Metric("peak", peak, 0.0, peak, 0.1, chaotic=True).to_dict(),
                            Metric("level", 0.01, 0.0, 0.01, 0.1).to_dict()]}
    peaks = [0.2, 0.25, 0.3, 0.4, 0.5, 0.35]
    lines = ensemble_section(case, [run(0.1, k, p) for k, p in enumerate(peaks)] + [run(0.05, 0, 0.01)])
    rows = [line for line in lines if line.startswith("| dx=")]
    assert len(rows) == 1   # one ensemble (dx 0.05 has a single run), one chaotic metric
    cells = [c.strip() for c in rows[0].strip("|").split("|")]
    assert cells[:6] == ["dx=0.1", "`peak`", "6", "0.2", "0.325", "0.5"] and cells[7] == "0.1"
    assert cells[8] == "**fail**" and cells[6].startswith("0.325 [")
    assert ensemble_section(case, [run(0.1, 0, 0.3), run(0.05, 0, 0.3)]) == []   # no twins: no section


# ---------------------------------------------------------------------------------- the declarations

def test_the_measured_chaotic_metrics_are_declared_with_their_measurement():
    bubble = api.get_case("bubble")
    plain, cohesion = bubble.resolve({"dx": 0.2}), bubble.resolve({"dx": 0.2, "interface": "cohesion"})
    offset = bubble.metric("centroid_offset", plain, 0.01, 0.0, 0.01)
    assert offset.chaotic and offset.verdict == "indeterminate" and offset.passed
    steady = bubble.metric("centroid_offset", cohesion, 0.01, 0.0, 0.01)
    assert not steady.chaotic and steady.verdict == "pass"
    assert not bubble.spec("start_acceleration").is_chaotic(plain)
    beach = api.get_case("beach")
    params = beach.resolve({"dx": 0.05})
    bands = {m.name for m in beach.metrics if m.bar(params) == 0.0 and m.name != "spurious_peaks"}
    assert {m.name for m in beach.metrics if m.is_chaotic(params)} == bands and bands == {"runup_over_a"}   # the barred record
    for spec in (bubble.spec("centroid_offset"), beach.spec("runup_over_a")):
        assert "docs/results/ensembles.md" in spec.chaotic_source and "twins" in spec.chaotic_source
