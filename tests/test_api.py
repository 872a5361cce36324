"""The Python interface (sphbench.api, re-exported by sphbench): the README's notebook example, the results it
returns, the errors it raises, and that the command line goes through it."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sphbench
from sphbench import api
from sphbench.cases import get_case
from sphbench.cases.base import CaseError
from sphbench.core.scene import SceneError
from sphbench.run.user_probes import ProbeSpecError


README = Path(__file__).resolve().parents[1] / "README.md"


def readme_example() -> str:
    """The one ```python block of the README's section "Python API" (a level 2 or 3 heading)."""
    heading = re.search(r"^(#{2,3}) Python API$", README.read_text(encoding="utf-8"), re.M)
    assert heading, "README.md has a section 'Python API'"
    rest = heading.string[heading.end():]
    following = re.search(rf"^#{{1,{len(heading.group(1))}}} ", rest, re.M)   # the next heading as high
    section = rest[:following.start()] if following else rest
    blocks = re.findall(r"^```python\n(.*?)^```$", section, re.S | re.M)
    assert len(blocks) == 1, "the README's Python API section holds one python block"
    return blocks[0]


def test_the_readme_example(tmp_path, monkeypatch, capsys):
    """The README's example as written there, run in an empty folder, does what its comments say."""
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(readme_example(), "README.md: Python API", "exec"), namespace)
    run, again, ladder, done, bars = (namespace[k] for k in ("run", "again", "ladder", "done", "bars"))
    out = capsys.readouterr().out

    case = get_case("hydrostatic")
    spec = next(s for s in case.metrics if s.name == "pressure_error")
    assert bars["pressure_error"] == spec.bar(case.resolve({"dx": 0.1}))
    assert run.parameters["viscosity"] == 0.02 and run.parameters["diffusion"] == "rusanov"
    assert run.stable and str(run.path) == "h.h5" and (tmp_path / "h.h5").is_file()
    assert set(run.verdicts) == {"pressure_error", "spurious_speed", "wall_force_error", "surface_error"}
    assert "{'pressure_error': 'pass'" in out and "N/m at t = 0.2 s; 100 particles in h.h5" in out
    t, force = run.probe("left_wall_force")
    assert t.shape == (force.shape[0],) and force.shape[1] == 3 and t[-1] == pytest.approx(0.2)
    assert np.all(np.isfinite(force))
    gauges = [name for name in run.probes if name.startswith("gauge")]   # the probe asked for, recorded
    assert len(gauges) == 1 and len(run.probe(gauges[0])[0]) > 1
    np.testing.assert_array_equal(sphbench.read_result("h.h5").probes["left_wall_force"].values, force)
    assert again.verdicts == run.verdicts and [x["error"] for x in again.metrics] == [x["error"] for x in run.metrics]
    assert [r.parameters["dx"] for r in ladder.runs] == [0.1, 0.05, 0.025]
    assert {c["metric"] for c in ladder.convergence} >= {"pressure_error"} and "('pressure_error', " in out
    assert done["ran"] == 2 and len(list((tmp_path / "store" / "hydrostatic").glob("*.h5"))) == 2
    assert sphbench.sweep("hydrostatic", ladder="none", params={"dx": [0.1]}, fixed={"t_end": 0.02},
                          schemes=["rusanov", "delta"], results="store")["ran"] == 0


def test_import_is_cheap_and_exports_the_api():
    code = "import sys, sphbench; print(json.dumps([m in sys.modules for m in ('sphbench.api', 'sphbench.cases')]))"
    out = subprocess.run([sys.executable, "-c", "import json; " + code], capture_output=True, text=True, check=True)
    assert json.loads(out.stdout) == [False, False]   # nothing of the API (or the cases) until it is used
    assert sorted(sphbench._API) == sorted(api.__all__)
    assert all(getattr(sphbench, name) is getattr(api, name) for name in api.__all__)
    with pytest.raises(AttributeError):
        sphbench.no_such_function


def test_cases_and_describe_at_parameters():
    assert "hydrostatic" in api.list_cases() and api.list_cases()["dambreak"] == get_case("dambreak").summary
    case = get_case("hydrostatic")
    default = {m["name"]: m for m in api.describe_case("hydrostatic")["metrics"]}
    fine = {m["name"]: m for m in api.describe_case("hydrostatic", {"dx": 0.1})["metrics"]}
    spec = next(s for s in case.metrics if s.name == "pressure_error")
    assert default["pressure_error"]["tolerance"] == spec.bar(case.resolve({}))
    assert fine["pressure_error"]["tolerance"] == spec.bar(case.resolve({"dx": 0.1}))
    assert fine["pressure_error"]["tolerance"] != default["pressure_error"]["tolerance"]
    assert default["pressure_error"]["composite"] is True
    assert {s.kind for s in api.case_inputs("hydrostatic")} >= {"probe"}


@pytest.mark.parametrize("call,error,needle", [
    (lambda: api.run_case("nope"), CaseError, "unknown case 'nope'"),
    (lambda: api.run_case("hydrostatic", {"bogus": 1}), CaseError, "has no parameter 'bogus'"),
    (lambda: api.run_case("hydrostatic", scheme="rusanov+xsph"), SceneError, "unknown token 'xsph'"),
    (lambda: api.run_case("hydrostatic", probes=["gauge:y=1"]), ProbeSpecError, "gauge"),
    (lambda: api.run_case("hydrostatic", out="/dev/null/x.h5"), api.UsageError, "--out: cannot write"),
    (lambda: api.score_result("/nonexistent/file.h5"), api.UsageError, "/nonexistent/file.h5"),
    (lambda: api.run_ladder("hydrostatic", "huge"), CaseError, "no ladder 'huge'"),
    (lambda: api.sweep("hydrostatic", jobs=0), api.UsageError, "--jobs must be an integer >= 1"),
])
def test_bad_input_raises_the_command_lines_one_line(call, error, needle, capsys):
    with pytest.raises(error) as raised:
        call()
    assert needle in str(raised.value) and len(str(raised.value).splitlines()) == 1
    assert isinstance(raised.value, api.input_errors())


def test_an_existing_out_is_refused_and_an_unknown_series_named(tmp_path):
    run = api.run_case("hydrostatic", {"dx": 0.1, "t_end": 0.05}, out=tmp_path / "h.h5")
    with pytest.raises(api.UsageError, match="exists; choose another path or pass --overwrite"):
        api.run_case("hydrostatic", {"dx": 0.1, "t_end": 0.05}, out=tmp_path / "h.h5")
    with pytest.raises(api.UsageError, match="no probe 'nope'; known: left_wall_force, surface"):
        run.probe("nope")
    with pytest.raises(api.UsageError, match="no metric 'nope'"):
        run.metric("nope")
    t, energy = run.diagnostic("energy")
    assert len(t) == len(energy) > 1
    summary = run.summary()
    assert summary["output"] == str(tmp_path / "h.h5") and summary["compile_time_s"] >= 0


def test_ladder_sweep_and_external_runs(tmp_path):
    seen = []
    ladder = api.run_ladder("hydrostatic", "ci", {"t_end": 0.02}, out=tmp_path / "ladder", each=seen.append)
    assert [r.parameters["dx"] for r in ladder.runs] == [0.1, 0.05, 0.025] and seen == ladder.runs
    assert sorted(p.name for p in (tmp_path / "ladder").glob("*.h5")) == [
        "hydrostatic_dx-0.025_t_end-0.02.h5", "hydrostatic_dx-0.1_t_end-0.02.h5", "hydrostatic_t_end-0.02.h5"]
    orders = {c["metric"]: c for c in ladder.convergence}
    assert "pressure_error" in orders and "observed_order" in orders["pressure_error"]
    assert ladder.stable
    assert ladder.failed == (any(r.failed for r in ladder.runs) or any(c["passed"] is False for c in orders.values()))

    store = tmp_path / "store"
    jobs = api.plan_sweep("hydrostatic", ladder="none", params={"dx": [0.1]}, fixed={"t_end": 0.02},
                          schemes=["rusanov", "rusanov+visc"], results=store)
    assert [j.parameters["viscosity"] for j in jobs] == [0.0, 0.02]
    lines = []
    summary = api.sweep("hydrostatic", ladder="none", params=["dx=0.1"], fixed={"t_end": 0.02}, results=store,
                        log=lines.append)
    assert summary["ran"] == 1 and jobs[0].path.is_file() and "1 to run" in lines[0]
    assert re.search(r"setup \d+\.\d s, compile \d+\.\d s, loop \d+\.\d s, stable", lines[1]), lines[1]
    assert api.sweep("hydrostatic", ladder="none", params=["dx=0.1"], fixed={"t_end": 0.02}, results=store,
                     log=lines.append)["ran"] == 0   # already in the store

    from sphbench.workflow.external import export_external
    folders = []
    for run in ladder.runs[:2]:
        folders.append(tmp_path / f"external_{run.parameters['dx']}")
        export_external(run.result, folders[-1])
    one = api.score_external("hydrostatic", folders[0])
    assert [m.name for m in one.runs[0].metrics] == [m["name"] for m in ladder.runs[0].metrics]
    assert one.convergence == []
    two = api.score_external("hydrostatic", folders)
    assert {c["metric"] for c in two.convergence} >= {"pressure_error"}


def test_the_command_line_goes_through_the_api(tmp_path, monkeypatch):
    from sphbench.cli import main
    calls = []
    for name in ("run_case", "score_result", "describe_case"):
        real = getattr(api, name)
        monkeypatch.setattr(api, name, lambda *a, _real=real, _name=name, **k: calls.append(_name) or _real(*a, **k))
    out = tmp_path / "h.h5"
    assert main(["run", "hydrostatic", "--dx", "0.1", "--t-end", "0.02", "--out", str(out), "--no-progress"]) == 0
    assert main(["score", str(out)]) == 0 and main(["describe", "hydrostatic"]) == 0
    assert calls == ["run_case", "score_result", "describe_case"]


def test_a_sweep_names_the_variants_that_repeat_anothers_runs(tmp_path, capsys):
    """On the dam break (viscosity 0.02 by default) +visc adds nothing: those variants run once, and one line
    says which; on the hydrostatic tank (viscosity 0) it is a run of its own."""
    jobs = api.plan_sweep("dambreak", schemes=["rusanov", "rusanov+visc", "delta", "delta+visc"],
                          results=tmp_path)
    assert jobs.duplicates == [("rusanov+visc", ["rusanov"]), ("delta+visc", ["delta"])]
    assert len(jobs) == 2 * len(get_case("dambreak").ladder("ci"))
    err = capsys.readouterr().err.splitlines()
    assert err == ["sphbench: scheme variants that repeat another's runs, run once: rusanov+visc = rusanov; "
                   "delta+visc = delta"]
    jobs = api.plan_sweep("hydrostatic", schemes=["rusanov", "rusanov+visc"], results=tmp_path)
    assert jobs.duplicates == [] and len(jobs) == 6 and capsys.readouterr().err == ""
    # a rung that sets a parameter itself repeats a job of the same variant: no variant is named
    jobs = api.plan_sweep("hydrostatic", params=["dx=0.1,0.05"], results=tmp_path)
    assert jobs.duplicates == [] and len(jobs) == 3
