"""The shipped example folder of another code's run (examples/external/dambreak-vof): it is what its script
writes from the packaged data, README's command scores it to the errors the dam break states, and prints
what README shows."""

import importlib.util
import json
from pathlib import Path

import pytest

from sphbench import cli
from sphbench.cases.dambreak import VOF_ERRORS

ROOT = Path(__file__).resolve().parent.parent
EXTERNAL = ROOT / "examples" / "external"
FOLDER = EXTERNAL / "dambreak-vof"
COMMAND = "$ sphbench score dambreak --external examples/external/dambreak-vof"


def _maker():
    spec = importlib.util.spec_from_file_location("make_dambreak_vof", EXTERNAL / "make_dambreak_vof.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.data
def test_the_shipped_vof_folder_is_what_its_script_writes():
    expected = _maker().folder_files()
    assert sorted(p.name for p in FOLDER.iterdir()) == sorted(expected)
    for name, text in expected.items():
        assert (FOLDER / name).read_text(encoding="utf-8") == text, f"{name}: run make_dambreak_vof.py again"


@pytest.mark.data
def test_the_shipped_vof_folder_scores_to_the_errors_the_case_states(capsys):
    before = sorted(p.name for p in FOLDER.iterdir())
    assert cli.main(["score", "dambreak", "--external", str(FOLDER), "--json"]) == 0
    got = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    metrics = {m["name"]: m for m in got["metrics"]}
    assert {k: metrics[f"{k}_error"]["error"] for k in VOF_ERRORS} == pytest.approx(VOF_ERRORS, abs=5e-4)
    assert all(metrics[f"{k}_error"]["verdict"] == "reported" for k in VOF_ERRORS)   # a yardstick, not a bar
    # the barred metrics of Zhou's records: the VoF run is further from the experiment than its uncertainty
    barred = ("H1_envelope_error", "H2_envelope_error", "P2_peak", "P2_peak_time", "P2_impulse")
    assert {metrics[name]["verdict"] for name in barred} == {"fail"}
    assert metrics["front_error"]["verdict"] == "reported"
    assert got["external"]["code"]["name"] == "Fluent"
    assert sorted(p.name for p in FOLDER.iterdir()) == before   # scoring writes nothing into the folder


def _readme_output():
    """The lines README shows under its score command (indented four spaces, up to the blank line)."""
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    start = [k for k, line in enumerate(lines) if line.strip() == COMMAND]
    assert len(start) == 1, f"README.md shows '{COMMAND}' once"
    shown = []
    for line in lines[start[0] + 1:]:
        if not line.strip():
            break
        shown.append(line[4:])
    return shown


@pytest.mark.data
def test_readme_shows_what_the_score_command_prints(capsys, monkeypatch):
    monkeypatch.chdir(ROOT)   # the command as README gives it, from the repository's root
    capsys.readouterr()
    assert cli.main(COMMAND.split()[2:]) == 0
    assert capsys.readouterr().out.rstrip("\n").splitlines() == _readme_output()
