"""The shipped example folder of another code's run (examples/external/dambreak-vof): it is what its script
writes from the packaged data, and README's command scores it to the errors the dam break states."""

import importlib.util
import json
from pathlib import Path

import pytest

from sphbench import cli
from sphbench.cases.dambreak import VOF_ERRORS

EXTERNAL = Path(__file__).resolve().parent.parent / "examples" / "external"
FOLDER = EXTERNAL / "dambreak-vof"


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
    assert all(metrics[f"{k}_error"]["verdict"] == "fail" for k in VOF_ERRORS)   # a yardstick, above the bars
    assert metrics["front_error"]["verdict"] == "reported"
    assert got["external"]["code"]["name"] == "Fluent"
    assert sorted(p.name for p in FOLDER.iterdir()) == before   # scoring writes nothing into the folder
