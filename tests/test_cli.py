"""The command line: listing, describing, running with --json, scoring, plotting, and one-line errors."""

import json
import subprocess
import sys

import numpy as np
import pytest

from sphbench.cli import EXIT_BAD_INPUT, EXIT_UNSTABLE, main


def run_cli(*args):
    proc = subprocess.run([sys.executable, "-m", "sphbench.cli", *args], capture_output=True, text=True, timeout=600)
    return proc.returncode, proc.stdout, proc.stderr


def test_list_and_describe(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "hydrostatic" in out and "dambreak" in out
    assert main(["describe", "dambreak", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert {p["name"] for p in info["parameters"]} >= {"dx", "cfl", "t_end", "viscosity"}
    assert set(info["ladders"]) == {"ci", "default", "paper"}


@pytest.mark.parametrize("args,needle", [
    (["run", "nope"], "unknown case 'nope'"),
    (["run", "hydrostatic", "--dx", "-1"], "--dx must be finite and > 0"),
    (["run", "hydrostatic", "--dx", "inf"], "--dx must be finite and > 0"),
    (["run", "hydrostatic", "--cfl", "3"], "--cfl must be in (0, 2]"),
    (["run", "hydrostatic", "--t-end", "0"], "--t-end must be finite and > 0"),
    (["run", "hydrostatic", "--set", "kappa=x"], "'kappa': cannot parse 'x'"),
    (["run", "hydrostatic", "--set", "bogus=1"], "has no parameter 'bogus'"),
    (["run", "hydrostatic", "--set", "novalue"], "--set expects KEY=VALUE"),
    (["run", "hydrostatic", "--out", "/dev/null/x.h5"], "--out: cannot write"),
    (["score", "/nonexistent/file.h5"], "/nonexistent/file.h5"),
    (["sweep", "hydrostatic", "--schemes", "rusanov+xsph", "--dry-run"], "unknown token 'xsph'"),
    (["sweep", "hydrostatic", "--param", "viscosity=-1", "--dry-run"], "'viscosity' must be"),
    (["sweep", "hydrostatic", "--jobs", "0"], "--jobs must be an integer >= 1"),
    (["sweep", "hydrostatic", "--ladder", "huge", "--dry-run"], "no ladder 'huge'"),
    (["stability", "hydrostatic", "--low", "1.5", "--high", "1.0"], "--low must be below --high"),
    (["report", "--results", "/nonexistent/store"], "no runs and no stability limits in /nonexistent/store"),
])
def test_bad_input_is_one_line_without_traceback(args, needle):
    code, out, err = run_cli(*args)
    assert code == EXIT_BAD_INPUT
    assert needle in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_unreadable_file_is_a_clear_error(tmp_path):
    bogus = tmp_path / "bogus.h5"
    bogus.write_text("not hdf5")
    code, _, err = run_cli("score", str(bogus))
    assert code == EXIT_BAD_INPUT and "bogus.h5" in err and "Traceback" not in err


def test_run_json_score_plot(tmp_path):
    out = tmp_path / "h.h5"
    code, stdout, _ = run_cli("run", "hydrostatic", "--dx", "0.1", "--t-end", "0.2", "--set", "snapshots=2",
                              "--out", str(out), "--json")
    assert code == 0
    summary = json.loads(stdout.strip().splitlines()[-1])
    assert set(summary) == {"case", "parameters", "particles", "ghosts", "steps", "rhs_evaluations", "setup_time_s",
                            "compile_time_s", "loop_time_s", "stable", "diagnosis", "metrics", "output"}
    assert summary["stable"] and summary["diagnosis"] is None
    assert summary["particles"] == 100 and summary["rhs_evaluations"] == 4 * summary["steps"]
    assert summary["parameters"]["dx"] == 0.1 and summary["output"] == str(out)
    assert {m["name"] for m in summary["metrics"]} >= {"pressure_error", "spurious_speed"}
    assert all({"name", "value", "reference", "error", "tolerance", "passed"} <= set(m) for m in summary["metrics"])
    from sphbench.run.result import RunResult
    stored = RunResult.read(out)
    assert [s.time for s in stored.snapshots] == pytest.approx([0.1, 0.2])
    code, stdout, _ = run_cli("score", str(out), "--json")
    assert code == 0 and json.loads(stdout)["metrics"]
    code, stdout, _ = run_cli("plot", str(out), "--out", str(tmp_path / "plots"))
    assert code == 0
    pngs = list((tmp_path / "plots").glob("*.png"))
    assert len(pngs) >= 3 and all(p.read_bytes()[:4] == b"\x89PNG" for p in pngs)
    code, stdout, _ = run_cli("export", str(out), "--out", str(tmp_path / "csv"))
    assert code == 0
    csvs = sorted((tmp_path / "csv").glob("*.csv"))
    assert any("left_wall_force" in p.name for p in csvs) and any("diagnostics" in p.name for p in csvs)


def test_unstable_run_exits_nonzero_after_writing(tmp_path):
    out = tmp_path / "unstable.h5"
    code, stdout, _ = run_cli("run", "hydrostatic", "--dx", "0.1", "--cfl", "2", "--t-end", "2", "--out", str(out),
                              "--json")
    assert code == EXIT_UNSTABLE
    summary = json.loads(stdout.strip().splitlines()[-1])
    assert summary["stable"] is False
    assert summary["diagnosis"]["step"] > 0 and "unstable at step" in summary["diagnosis"]["message"]
    assert out.exists()


def test_rung_tag():
    from sphbench.evaluation.ladder import rung_tag
    assert rung_tag({"dx": 0.05, "alpha": 45.0}) == "alpha-45_dx-0.05"
    # a name ending in a digit stays apart from its value; a value is safe in a file name
    assert rung_tag({"gauge_H1": 3.5}) == "gauge_H1-3.5" and rung_tag({"gauge_H13": 0.5}) == "gauge_H13-0.5"
    assert rung_tag({"interface": "a/b c"}) == "interface-a~b~c" and rung_tag({}) == "defaults"


def test_sweep_dry_run_lists_the_runs_and_what_is_done(tmp_path, capsys):
    store = tmp_path / "store"
    assert main(["sweep", "hydrostatic", "--schemes", "rusanov", "delta", "--results", str(store), "--dry-run"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 6 and all(line.startswith("todo") for line in lines)


def test_runs_of_other_parameters_never_overwrite_each_other(tmp_path, monkeypatch):
    """A file is named by every non-default parameter, the user's --set included; a name that exists is
    numbered, and an existing --out is refused unless --overwrite."""
    monkeypatch.chdir(tmp_path)
    base = ["run", "hydrostatic", "--dx", "0.1", "--t-end", "0.05", "--no-progress"]
    assert main(base) == 0
    assert main(base + ["--set", "viscosity=0.02"]) == 0
    assert main(base) == 0
    names = sorted(p.name for p in (tmp_path / "results").glob("*.h5"))
    assert names == ["hydrostatic_dx-0.1_t_end-0.05.h5", "hydrostatic_dx-0.1_t_end-0.05_2.h5",
                     "hydrostatic_dx-0.1_t_end-0.05_viscosity-0.02.h5"]
    out = tmp_path / "results" / names[0]
    code, _, err = run_cli(*base, "--out", str(out))
    assert code == EXIT_BAD_INPUT and "exists" in err and "--overwrite" in err and "Traceback" not in err
    assert main(base + ["--out", str(out), "--overwrite"]) == 0


def test_a_foreign_checkpoint_is_one_line_not_a_traceback(tmp_path):
    out = tmp_path / "h.h5"
    from sphbench.run import checkpoint
    from sphbench.cases import get_case
    case = get_case("hydrostatic")
    other = case.build(case.resolve({"dx": 0.1, "viscosity": 0.05}))
    from sphbench.run.loop_state import LoopState
    state = LoopState(t=0.0, step=0, state=np.zeros((5, 1)), ids=np.arange(1), next_output=0.0)
    checkpoint.save(str(out) + ".checkpoint", other, state)   # an interrupted run of other parameters
    code, _, err = run_cli("run", "hydrostatic", "--dx", "0.1", "--t-end", "0.05", "--out", str(out))
    assert code == EXIT_BAD_INPUT and "belongs to another scene" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_describe_prints_every_bar_with_its_source(capsys):
    from sphbench.cases import get_case
    assert main(["describe", "hydrostatic2"]) == 0
    out = capsys.readouterr().out
    for spec in get_case("hydrostatic2").metrics:
        assert spec.name in out and spec.source[:40] in out
    assert "reported:" in out and "bar " in out


def test_falsify_command_prints_every_null_and_exits_zero_when_all_fail(capsys):
    assert main(["falsify", "hydrostatic"]) == 0
    out = capsys.readouterr().out
    assert "zero pressure" in out and "BAD" not in out
    assert main(["falsify", "hydrostatic", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    rows = summary["runs"][0]["rows"]
    assert all(r["ok"] for r in rows) and {r["expect"] for r in rows} == {"fail", "pass"}


def test_score_strict_exits_4_on_a_failed_bar(tmp_path):
    """A hydrostatic result whose final densities are replaced by rho0 (zero pressure) fails its pressure bar:
    the verdict is printed, and --strict turns it into exit status 4."""
    import h5py
    from sphbench.cli import EXIT_FAILED
    out = tmp_path / "h.h5"
    assert main(["run", "hydrostatic", "--dx", "0.1", "--t-end", "0.05", "--out", str(out), "--no-progress"]) == 0
    assert main(["score", str(out), "--strict"]) == 0
    with h5py.File(out, "r+") as f:
        f["final_state/rho"][...] = 1000.0
    code, stdout, _ = run_cli("score", str(out), "--strict")
    assert code == EXIT_FAILED and "FAIL" in stdout and "pressure_error" in stdout
    assert run_cli("score", str(out))[0] == 0   # without --strict a fail is a result, not an error
