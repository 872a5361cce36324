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
    (["run", "hydrostatic", "--scheme", "rusanov+xsph"], "unknown token 'xsph'"),
    (["run", "hydrostatic", "--scheme", "visc=a"], "cannot read the viscosity in 'visc=a'"),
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
    # compiling is timed apart from set-up and loop, in the summary, the file and an external export
    assert summary["compile_time_s"] > 0 and stored.compile_time_s == summary["compile_time_s"]
    parts = summary["setup_time_s"] + summary["compile_time_s"] + summary["loop_time_s"]
    assert parts <= stored.wall_time_s <= parts + 1.0
    code, _, _ = run_cli("export", str(out), "--external", str(tmp_path / "external"))
    import tomllib
    manifest = tomllib.loads((tmp_path / "external" / "manifest.toml").read_text())
    assert code == 0 and manifest["run"]["wall_time_s"] == pytest.approx(stored.wall_time_s - stored.compile_time_s)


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
    assert "sphbench describe" not in stdout   # --strict given: no hint
    code, stdout, _ = run_cli("score", str(out))
    assert code == 0   # without --strict a fail is a result, not an error
    hint = [line for line in stdout.splitlines() if "sphbench describe hydrostatic" in line]
    assert len(hint) == 1 and "--strict" in hint[0]


def test_no_hint_when_every_bar_passes(tmp_path, capsys):
    out = tmp_path / "h.h5"
    assert main(["run", "hydrostatic", "--dx", "0.1", "--t-end", "0.05", "--out", str(out), "--no-progress"]) == 0
    assert main(["score", str(out)]) == 0
    text = capsys.readouterr().out
    assert "0 failed" in text and "sphbench describe" not in text


def test_version(capsys):
    from sphbench import __version__
    code, stdout, _ = run_cli("--version")
    assert code == 0 and stdout.strip() == f"sphbench {__version__}"


def test_every_option_is_explained_and_every_physical_one_states_its_unit():
    """--dx [m], --t-end [s], CFL numbers [-], ... wherever a subcommand takes them; no option without help."""
    import argparse
    from sphbench.cli import build_parser
    units = {"--dx": "[m]", "--t-end": "[s]", "--cfl": "[-]", "--low": "[-]", "--high": "[-]",
             "--tolerance": "[-]", "--fps": "[1/s]"}
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    seen = set()
    for name, parser in sub.choices.items():
        for action in parser._actions:
            assert action.help, f"{name} {action.option_strings or action.dest} has no help"
            for flag in set(action.option_strings) & set(units):
                seen.add(flag)
                assert units[flag] in (action.help or ""), f"{name} {flag}"
    assert seen == set(units)


def test_verdict_lines_carry_units_and_leave_out_a_zero_reference_by_construction(capsys):
    from sphbench.cli import _print_metrics
    _print_metrics([
        {"name": "wall_force_error", "value": 5025.7, "reference": 4913.1, "error": 0.0229, "tolerance": 0.168,
         "passed": True, "unit": "N/m"},
        {"name": "pressure_error", "value": 0.0095, "reference": 0.0, "error": 0.0095, "tolerance": 0.084,
         "passed": True, "unit": ""},
        {"name": "crest", "value": 0.5, "reference": 0.0, "error": 0.2, "tolerance": 0.1, "passed": False,
         "unit": "m"},
        {"name": "runup", "value": 0.25, "reference": None, "error": None, "tolerance": None, "passed": None,
         "unit": "m"}])
    lines = capsys.readouterr().out.splitlines()
    assert "value 5025.7 N/m (reference 4913.1 N/m)" in lines[0]
    assert "value 0.0095  error" in lines[1] and "reference" not in lines[1]   # an error: its reference is 0
    assert "value 0.5 m (reference 0 m)" in lines[2]   # a reference that is 0 but not the error's: shown
    assert lines[3].split() == ["reported", "runup", "value", "0.25", "m"]


def test_describe_set_gives_each_composite_bar_at_those_parameters(capsys):
    from sphbench.cases import get_case
    case = get_case("hydrostatic")
    spec = next(s for s in case.metrics if s.name == "pressure_error")
    assert main(["describe", "hydrostatic", "--set", "dx=0.1", "--set", "depth=2"]) == 0
    out = capsys.readouterr().out
    assert f"bar {spec.bar(case.resolve({'dx': 0.1, 'depth': 2})):g} (at dx=0.1, depth=2; it depends" in out
    assert "metrics (bars at dx=0.1, depth=2)" in out
    assert main(["describe", "hydrostatic"]) == 0
    out = capsys.readouterr().out
    assert f"bar {spec.bar(case.resolve({})):g} (at the defaults; it depends" in out
    assert main(["describe", "hydrostatic", "--set", "dx=0.1", "--json"]) == 0
    bars = {m["name"]: m["tolerance"] for m in json.loads(capsys.readouterr().out)["metrics"]}
    assert bars["pressure_error"] == spec.bar(case.resolve({"dx": 0.1}))
    code, _, err = run_cli("describe", "hydrostatic", "--set", "dx=-1")
    assert code == EXIT_BAD_INPUT and "'dx' must be" in err


def test_run_scheme_sits_between_the_config_file_and_the_command_lines_parameters(tmp_path, monkeypatch):
    from sphbench import api
    seen = []

    class Stop(Exception):
        pass

    def capture(case, overrides, **kw):
        seen.append(overrides)
        raise Stop
    monkeypatch.setattr(api, "run_case", capture)
    config = tmp_path / "run.toml"
    config.write_text('case = "hydrostatic"\nscheme = "delta"\n[parameters]\ndx = 0.1\n')
    for argv in (["run", "hydrostatic", "--scheme", "wendland+visc"],
                 ["run", "hydrostatic", "--scheme", "visc", "--set", "viscosity=0.05"],
                 ["run", "--config", str(config), "--scheme", "rusanov+visc"]):
        with pytest.raises(Stop):
            main(argv)
    assert seen == [{"kernel": "wendland", "viscosity": 0.02}, {"viscosity": "0.05"},
                    {"dx": 0.1, "diffusion": "rusanov", "viscosity": 0.02}]


def test_run_scheme_reaches_the_result(tmp_path):
    code, stdout, _ = run_cli("run", "hydrostatic", "--dx", "0.1", "--t-end", "0.02", "--scheme", "visc",
                              "--out", str(tmp_path / "h.h5"), "--json")
    assert code == 0 and json.loads(stdout.strip().splitlines()[-1])["parameters"]["viscosity"] == 0.02


def test_a_resumed_run_says_from_which_simulated_time(tmp_path, monkeypatch, capsys):
    """An interrupted run (Ctrl-C after 40 of its 67 steps) left its checkpoint; the same command resumes it
    and says so, on stderr when it starts and in its status line."""
    import sphbench.run.steppers as steppers
    from sphbench.core.integrate import rk4_step
    out = tmp_path / "h.h5"
    argv = ["run", "hydrostatic", "--dx", "0.1", "--t-end", "0.2", "--out", str(out), "--no-progress"]
    calls = {"n": 0}

    def interrupting(*args):
        calls["n"] += 1
        if calls["n"] > 41:   # the warm-up's step, then 40 of the run's
            raise KeyboardInterrupt
        return rk4_step(*args)
    with monkeypatch.context() as m:
        m.setattr(steppers, "rk4_step", interrupting)
        assert main(argv) == 130
    assert (tmp_path / "h.h5.checkpoint").exists() and not out.exists()
    capsys.readouterr()
    assert main(argv) == 0
    captured = capsys.readouterr()
    from sphbench.run.result import RunResult
    resumed_at = RunResult.read(out).solver["resumed_at"]
    # the last checkpoint (every t_end / 20 = 0.01 s) before step 40 of dt = 0.2 / 67 s, t = 0.119 s
    assert 0.1 <= resumed_at <= 40 * 0.2 / 67 + 0.01
    assert f"resuming from checkpoint {out}.checkpoint at t = {resumed_at:.6g} s of 0.2 s" in captured.err
    status = captured.out.splitlines()[0]
    assert f"resumed from its checkpoint at t = {resumed_at:.6g} s" in status and "67 steps" in status


def test_a_dry_run_names_the_variants_that_repeat_anothers_runs_in_one_line(tmp_path):
    """`python -m sphbench` as well: on the dam break (viscosity 0.02 by default) rusanov+visc is rusanov."""
    proc = subprocess.run([sys.executable, "-m", "sphbench", "sweep", "dambreak", "--schemes", "rusanov",
                           "rusanov+visc", "--dry-run", "--results", str(tmp_path)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0 and len(proc.stdout.splitlines()) == 3   # the ci ladder's rungs, once
    named = [line for line in proc.stderr.splitlines() if "rusanov+visc = rusanov" in line]
    assert len(named) == 1 and "run once" in named[0]
