"""Scoring other codes' runs (``sphbench.workflow.external``, ``score CASE --external DIR``): the interchange folder
round-trips every case's scoring exactly, the published VoF series scores to the errors the dam break states,
bad input is one line naming the file, and ``describe --inputs`` declares what every metric reads."""

import copy
import json
import math
import shutil
import subprocess
import sys

import numpy as np
import pytest

from sphbench import cli
from sphbench.cases import CASES, get_case
from sphbench.cases.dambreak import VOF_ERRORS, G, RHO
from sphbench.workflow.external import (MANIFEST, ExternalInputError, _placeholder, evaluate_omitting, export_external,
                               manifest_text, score_external)
from sphbench.run.result import RunResult, Snapshot


def _params(case):
    """The falsification parameters of each case (the soliton's a/h = 0.1: a collision solve of seconds
    rather than the 0.25 one's 20 s on a loaded core)."""
    rungs = case.falsification_parameters()
    return case.resolve(rungs[1] if case.name == "soliton" else rungs[0])


@pytest.fixture(scope="module")
def references():
    """{case: (params, the reference written as a run)}; a case without one would use a null prediction."""
    out = {}
    for name in sorted(CASES):
        case = CASES[name]
        params = _params(case)
        ref = case.reference_prediction(params)
        out[name] = (params, (ref if ref is not None else case.null_predictions(params)[0]).result)
    return out


def _same(a, b):
    return a == b or (a is None and b is None) or (
        a is not None and b is not None and (math.isnan(a) and math.isnan(b) or
                                             abs(a - b) <= 1e-9 * max(1.0, abs(a))))


def _assert_same_metrics(expected, got):
    assert [m["name"] for m in got] == [m["name"] for m in expected]
    for e, g in zip(expected, got):
        assert g["verdict"] == e["verdict"], e["name"]
        for key in ("value", "reference", "error", "tolerance"):
            assert _same(e[key], g[key]), (e["name"], key, e[key], g[key])
        assert g["description"] == e["description"]


def _json(capsys, args):
    capsys.readouterr()
    assert cli.main(args) == 0
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])


# ------------------------------------------------------------------------------------------ round trip
@pytest.mark.parametrize("name", sorted(CASES))
def test_every_case_round_trips_through_the_interchange_folder(name, references, tmp_path, capsys):
    params, result = references[name]
    path = tmp_path / f"{name}.h5"
    result.write(path)
    expected = _json(capsys, ["score", str(path), "--json"])["metrics"]
    written = export_external(RunResult.read(path), tmp_path / "ext", code="sphbench")
    assert tmp_path / "ext" / MANIFEST in written
    got = _json(capsys, ["score", name, "--external", str(tmp_path / "ext"), "--json"])
    assert got["case"] == name and got["output"] == str(tmp_path / "ext")
    assert got["external"]["code"]["name"] == "sphbench"
    _assert_same_metrics(expected, got["metrics"])
    # the reference passes its bars (a chaotic metric's one run is indeterminate, its error still within the bar)
    assert {m["verdict"] for m in got["metrics"]} <= {"pass", "reported", "indeterminate"}
    assert all(m["passed"] is not False for m in got["metrics"])


def test_a_real_run_exported_by_sphbench_export_scores_the_same(tmp_path, capsys):
    """A short dam break run: its ``sphbench export`` CSVs (``dambreak_<probe>.csv``, the diagnostics table)
    plus a manifest, and its ``export --external`` folder, score exactly as its HDF5 file does."""
    h5 = tmp_path / "run.h5"
    assert cli.main(["run", "dambreak", "--dx", "0.1", "--t-end", "0.3", "--out", str(h5), "--no-progress",
                     "--json"]) == 0
    expected = _json(capsys, ["score", str(h5), "--json"])["metrics"]
    result = RunResult.read(h5)
    exported = tmp_path / "exported"
    assert cli.main(["export", str(h5), "--out", str(exported)]) == 0
    (exported / MANIFEST).write_text(manifest_text(
        "dambreak", result.parameters, "sphbench", result.version, result.parameters["dx"], result.particles,
        result.wall_time_s, "this machine's CPU", cores=1, t_reached=result.t_reached))
    assert (exported / "dambreak_H1.csv").is_file() and (exported / "dambreak_diagnostics.csv").is_file()
    for folder in (exported, tmp_path / "interchange"):
        if folder.name == "interchange":
            assert cli.main(["export", str(h5), "--external", str(folder)]) == 0
        got = _json(capsys, ["score", "dambreak", "--external", str(folder), "--json"])
        _assert_same_metrics(expected, got["metrics"])
        assert got["external"]["run"]["particles"] == result.particles
    assert any(m["verdict"] == "pass" for m in expected)   # the front is scored at t_end 0.3 s


def test_diagnostics_and_snapshots_round_trip(references, tmp_path):
    """The two-phase dam break's energy from the shared diagnostics table of ``sphbench export``, and the
    beach's snapshots (snapshots/NNN.csv with '# time_s: T')."""
    params, result = references["dambreak2"]
    result = copy.deepcopy(result)
    folder = tmp_path / "dambreak2"
    export_external(result, folder)
    (folder / "energy.csv").unlink()
    result.to_csv(tmp_path / "csv")
    shutil.copy(tmp_path / "csv" / "dambreak2_diagnostics.csv", folder)
    expected = [m.to_dict() for m in CASES["dambreak2"].evaluate(copy.deepcopy(result))]
    _assert_same_metrics(expected, [m.to_dict() for m in score_external(folder).metrics])

    params, result = references["beach"]
    result = copy.deepcopy(result)
    x = np.linspace(13.0, 14.5, 40)
    result.snapshots = [Snapshot(t, {"x": x, "y": 0.7 + 0.01 * k * (x - 13.0), "phase": np.zeros(x.size, int)})
                        for k, t in enumerate((8.86, 8.88))]
    folder = tmp_path / "beach"
    export_external(result, folder)
    assert sorted(p.name for p in (folder / "snapshots").iterdir()) == ["000.csv", "001.csv"]
    assert "# time_s: 8.88" in (folder / "snapshots" / "001.csv").read_text()
    run = score_external(folder)
    assert [s.time for s in run.result.snapshots] == [8.86, 8.88]
    np.testing.assert_array_equal(run.result.snapshots[1].arrays["y"], result.snapshots[1].arrays["y"])
    assert run.result.snapshots[0].arrays["phase"].dtype.kind == "i"
    expected = [m.to_dict() for m in CASES["beach"].evaluate(copy.deepcopy(result))]
    _assert_same_metrics(expected, [m.to_dict() for m in run.metrics])


# ------------------------------------------------------------------------------------------------ VoF
def _vof_folder(folder):
    """The Fluent VoF series of the dam break (Abdolmaleki et al. 2004) in the interchange format: the
    release clock in s, H1 and H2 in m, P2 in Pa; no front (the series has none: omitted)."""
    from references.data import load_zhou_vof
    vof = load_zhou_vof()
    H = vof.column_height
    folder.mkdir()
    for name, unit, scale in (("H1", "m", H), ("H2", "m", H), ("P2", "Pa", RHO * G * H)):
        series = getattr(vof, name.lower())
        order = np.argsort(series.t, kind="stable")
        t, v = np.asarray(series.t)[order], np.asarray(series.values)[order]
        keep = np.concatenate(([True], np.diff(t) > 0))   # the digitised H2 repeats a time
        seconds, values = (t[keep] / math.sqrt(G / H)).tolist(), (v[keep] * scale).tolist()
        rows = "".join(f"{a!r},{b!r}\n" for a, b in zip(seconds, values))
        (folder / f"{name}.csv").write_text(f"# {series.description}\ntime_s,{name} [{unit}]\n{rows}")
    (folder / MANIFEST).write_text(
        'case = "dambreak"\nomit = ["front"]\n\n[code]\nname = "Fluent"\nversion = "VoF (Abdolmaleki et al. '
        '2004), digitised"\n\n[run]\ndx = 0.01   # not stated with the digitised series\nparticles = 0\n'
        'wall_time_s = 0.0\nhardware = "not stated"\n\n[parameters]\ncolumn_height = 0.6\n')
    return folder


@pytest.mark.data
def test_the_vof_series_scores_to_the_errors_the_case_states(tmp_path, capsys):
    got = _json(capsys, ["score", "dambreak", "--external", str(_vof_folder(tmp_path / "vof")), "--json"])
    metrics = {m["name"]: m for m in got["metrics"]}
    assert {k: metrics[f"{k}_error"]["error"] for k in VOF_ERRORS} == pytest.approx(VOF_ERRORS, abs=5e-4)
    assert all(metrics[f"{k}_error"]["verdict"] == "reported" for k in VOF_ERRORS)   # a yardstick, not a bar
    # further from the experiment than its uncertainty on every barred metric of Zhou's records
    barred = ("H1_envelope_error", "H2_envelope_error", "P2_peak", "P2_peak_time", "P2_impulse")
    assert {metrics[name]["verdict"] for name in barred} == {"fail"}
    assert metrics["front_error"]["verdict"] == "reported"
    assert metrics["front_error"]["description"].startswith("not scored: the run does not provide front")
    assert got["external"]["label"] == "Fluent VoF (Abdolmaleki et al. 2004), digitised (not stated)"


# -------------------------------------------------------------------------------------------- ladder
def test_a_ladder_of_external_runs_gets_observed_orders(tmp_path, capsys):
    """Three runs of the tank at rest whose spurious speed is first order in dx: observed order 1."""
    case = get_case("hydrostatic")
    folders = []
    for dx in (0.1, 0.05, 0.025):
        params = case.resolve({"dx": dx})
        folder = tmp_path / f"dx{dx:g}"
        export_external(case._synthetic(params, speed=0.5 * dx), folder, code="othercode", version="1",
                        hardware="1 GPU", gpus=1)
        folders.append(str(folder))
    out = _json(capsys, ["score", "hydrostatic", "--external", *folders, "--json"])
    assert [r["parameters"]["dx"] for r in out["runs"]] == [0.1, 0.05, 0.025]
    speed = next(c for c in out["convergence"] if c["metric"] == "spurious_speed")
    assert speed["observed_order"] == pytest.approx(1.0, abs=1e-6) and speed["passed"] is True
    capsys.readouterr()
    assert cli.main(["score", "hydrostatic", "--external", *folders]) == 0
    text = capsys.readouterr().out
    assert "othercode 1 (1 GPU)" in text and "order of spurious_speed: 1.00  PASS" in text


# ----------------------------------------------------------------------------------------- bad input
@pytest.fixture
def good(references, tmp_path):
    folder = tmp_path / "good"
    export_external(references["dambreak"][1], folder)
    return folder


def _replace(path, old, new):
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def _rows(path):
    lines = path.read_text().splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith("time_s")) + 1
    return lines, first


def _nan_time(path):
    lines, first = _rows(path)
    lines[first + 3] = "nan," + lines[first + 3].split(",", 1)[1]
    path.write_text("\n".join(lines) + "\n")


def _time_back(path):
    lines, first = _rows(path)
    lines[first + 2], lines[first + 3] = lines[first + 3], lines[first + 2]
    path.write_text("\n".join(lines) + "\n")


BAD = [
    ("missing probe", lambda f: (f / "H2.csv").unlink(), "good: no probe file H2.csv or dambreak_H2.csv"),
    ("other units", lambda f: _replace(f / "P2.csv", "P2 [Pa]", "P2 [kPa]"),
     "P2.csv: column 'P2' is in 'kPa'; the case reads it in 'Pa'"),
    ("no unit", lambda f: _replace(f / "front.csv", "front [m]", "front"),
     "front.csv: column 'front' is without a unit"),
    ("time not increasing", lambda f: _time_back(f / "H1.csv"), "H1.csv: line 8: time_s 0.01 after 0.015"),
    ("NaN time", lambda f: _nan_time(f / "H1.csv"), "H1.csv: line 8: time_s is nan; times must be finite"),
    ("not a number", lambda f: _replace(f / "H1.csv", "\n0.0,", "\n0.0,abc"), "H1.csv: line 5: 'abc0.00541"),
    ("parameter out of range", lambda f: _replace(f / MANIFEST, "kappa = 1.33", "kappa = 99.0"),
     "manifest.toml: parameter 'kappa' must be"),
    ("dx out of range", lambda f: _replace(f / MANIFEST, "dx = 0.04", "dx = 0.5"),
     "manifest.toml: parameter 'dx' must be <= a quarter"),
    ("unknown parameter", lambda f: _replace(f / MANIFEST, "kappa = 1.33", "kapa = 1.33"),
     "manifest.toml: case 'dambreak' has no parameter 'kapa'"),
    ("unknown case", lambda f: _replace(f / MANIFEST, 'case = "dambreak"', 'case = "dambrake"'),
     "manifest.toml: unknown case 'dambrake'"),
    ("another case", lambda f: _replace(f / MANIFEST, 'case = "dambreak"', 'case = "dambreak2"'),
     "manifest.toml: names case 'dambreak2', not 'dambreak'"),
    ("not TOML", lambda f: _replace(f / MANIFEST, "[run]", "[run"), "manifest.toml: not valid TOML"),
    ("lacks keys", lambda f: _replace(f / MANIFEST, 'hardware = "', 'hardwar = "'),
     "manifest.toml: unknown key [run] hardwar"),
    ("lacks hardware", lambda f: _replace(f / MANIFEST, 'hardware = "', '# hardware = "'),
     "manifest.toml: [run] lacks hardware"),
    ("lacks the code", lambda f: _replace(f / MANIFEST, 'name = "sphbench"', ''),
     "manifest.toml: [code] name must be given"),
    ("no manifest", lambda f: (f / MANIFEST).unlink(), "good/manifest.toml: no such file"),
    ("omits what it does not know", lambda f: _replace(f / MANIFEST, 'case = "dambreak"',
                                                        'case = "dambreak"\nomit = ["gauge"]'),
     "manifest.toml: omit names 'gauge', which the case does not read"),
]


@pytest.mark.parametrize("what,spoil,needle", BAD, ids=[b[0] for b in BAD])
def test_bad_external_input_is_one_line_naming_the_file(what, spoil, needle, good, capsys):
    spoil(good)
    capsys.readouterr()
    assert cli.main(["score", "dambreak", "--external", str(good)]) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert needle in err, err
    assert len(err.strip().splitlines()) == 1 and str(good) in err


def test_bad_input_from_the_shell_has_no_traceback(good):
    (good / "H2.csv").unlink()
    proc = subprocess.run([sys.executable, "-m", "sphbench.cli", "score", "dambreak", "--external", str(good)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == cli.EXIT_BAD_INPUT and "Traceback" not in proc.stderr
    assert "H2.csv" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_nan_values_are_scored_as_the_case_scores_them(references, good):
    """A gauge that finds no water writes NaN: the dam break reads it as 0, as for its own runs."""
    lines, first = _rows(good / "H1.csv")
    lines[first + 1] = lines[first + 1].split(",")[0] + ",nan"
    (good / "H1.csv").write_text("\n".join(lines) + "\n")
    run = score_external(good)
    assert np.isnan(run.result.probes["H1"].values[1, 0])
    result = copy.deepcopy(references["dambreak"][1])
    result.probes["H1"].values[1, 0] = math.nan
    expected = [m.to_dict() for m in get_case("dambreak").evaluate(result)]
    _assert_same_metrics(expected, [m.to_dict() for m in run.metrics])


def test_the_jet_needs_its_sensor_points(references, tmp_path):
    folder = tmp_path / "jet"
    export_external(references["jet"][1], folder)
    points = folder / "wall_pressure_points.csv"
    lines = points.read_text().splitlines()
    points.write_text("\n".join(lines[:-1]) + "\n")
    with pytest.raises(ExternalInputError, match=r"wall_pressure_points.csv: \d+ points, but wall_pressure.csv "
                                                 r"has \d+ value columns"):
        score_external(folder)
    points.unlink()
    with pytest.raises(ExternalInputError, match="wall_pressure_points.csv: no such file"):
        score_external(folder)


# ------------------------------------------------------------------------------------- declarations
@pytest.mark.parametrize("name", sorted(CASES))
def test_the_inputs_declare_what_each_metric_reads(name, references):
    """Each input the case does not treat as optional, replaced by zeros, changes only the metrics it declares
    it feeds (those are then not scored); the round trip above shows the declared inputs are all it reads."""
    case = CASES[name]
    params, result = references[name]
    baseline = {m.name: m.to_dict() for m in case.evaluate(copy.deepcopy(result))}
    for spec in case.inputs(params):
        if spec.optional:
            continue
        spoilt = copy.deepcopy(result)
        stand_in = _placeholder(spec, params["t_end"], params["dx"])
        if spec.kind == "probe":
            spoilt.probes[spec.name] = stand_in
            if spec.points:
                spoilt.scene = {"probes": [{"name": spec.name, "points": [[0.0, 0.0]]}]}
        elif spec.kind == "diagnostic":
            spoilt.diagnostics[spec.name] = stand_in
        elif spec.kind == "final_state":
            spoilt.final_state = stand_in
        else:
            spoilt.snapshots = stand_in
        for m in evaluate_omitting(case, spoilt, (spec.name,)):
            if m.name in spec.metrics:
                assert m.verdict == "reported" and m.description.startswith("not scored: the run does not provide")
            else:
                _assert_same_metrics([baseline[m.name]], [m.to_dict()])


@pytest.mark.parametrize("name", sorted(CASES))
def test_describe_inputs_lists_every_input_of_every_barred_metric(name, references, capsys):
    case = CASES[name]
    params, _ = references[name]
    overrides = [f"{k}={v}" for k, v in params.items() if v != case.parameter(k).default]
    sets = [arg for kv in overrides for arg in ("--set", kv)]
    info = _json(capsys, ["describe", name, "--inputs", "--json", *sets])
    specs = case.inputs(params)
    assert [i["name"] for i in info["inputs"]] == [s.name for s in specs]
    fed = {m for i in info["inputs"] for m in i["metrics"]}
    barred = {m.name for m in case.metrics if m.bar(params) is not None}
    assert barred <= fed
    capsys.readouterr()
    assert cli.main(["describe", name, "--inputs", *sets]) == 0
    text = capsys.readouterr().out
    for spec in specs:
        if spec.kind == "probe":
            assert f"probe {spec.name}" in text and f"{spec.name}.csv" in text
        if spec.every is not None:   # the sampling score --external checks, in the words it checks it by
            assert f"a typical interval of {spec.every:g} s at most" in text
        start, end = spec.span or (None, None)
        assert start is None or f"samples from {start:g} s" in text
        assert end is None or f"samples up to {end:g} s" in text
        for column in spec.columns:
            if column.required and not spec.points:
                assert (f"{column.name} [{column.unit}]" if column.unit else column.name) in text
    for metric in barred:
        assert f"{metric} (barred)" in text


def test_the_report_draws_external_runs_beside_the_store(tmp_path, monkeypatch):
    """``report --external``: one line per code and hardware in the error plots, and a table of the runs."""
    case = get_case("hydrostatic")
    folders = []
    for dx, code in ((0.1, "codeA"), (0.05, "codeA"), (0.1, "codeB")):
        folder = tmp_path / f"{code}_dx{dx:g}"
        export_external(case._synthetic(case.resolve({"dx": dx}), speed=0.5 * dx), folder, code=code,
                        version="2.0", hardware="NVIDIA H100", wall_time_s=10.0 / dx)
        folders.append(str(folder))
    from sphbench.campaign import error_plots
    drawn = []
    real = error_plots.error_figure

    def spy(groups, name, *args, **kwargs):
        drawn.append((name, [label for label, _ in groups]))
        return real(groups, name, *args, **kwargs)
    monkeypatch.setattr(error_plots, "error_figure", spy)
    assert cli.main(["report", "--results", str(tmp_path / "empty"), "--out", str(tmp_path / "report"),
                     "--external", *folders]) == 0
    page = (tmp_path / "report" / "hydrostatic.md").read_text()
    assert "## External runs" in page and "| codeA 2.0 (NVIDIA H100) |" in page
    assert ("spurious_speed", ["codeA 2.0 (NVIDIA H100)", "codeB 2.0 (NVIDIA H100)"]) in drawn
    assert (tmp_path / "report" / "hydrostatic" / "work_precision_spurious_speed.png").is_file()
