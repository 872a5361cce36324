"""Every file a command reads is checked where it is read (``sphbench.run.schema``): a hand-edited result file,
checkpoint, configuration or store is refused in one line naming the file and what is wrong, exit status 2,
never a traceback nor a silent wrong answer."""

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from sphbench import cli
from sphbench.cases import get_case
from sphbench.run.result import ResultFileError, RunResult, Snapshot
from sphbench.run.schema import Checks


def _refused(capsys, args, *needles):
    """``args`` exits with status 2 and one line of stderr holding each needle."""
    capsys.readouterr()
    assert cli.main(args) == cli.EXIT_BAD_INPUT, args
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, (needle, err)
    return err


# ------------------------------------------------------------------------------------------ result files
@pytest.fixture(scope="module")
def good_result(tmp_path_factory):
    """The hydrostatic tank's exact solution written as a run, with two snapshots (a real result's layout)."""
    case = get_case("hydrostatic")
    params = case.resolve(case.falsification_parameters()[0])
    result = case.reference_prediction(params).result
    n = next(iter(result.final_state.values())).shape[0]
    result.snapshots = [Snapshot(time=t, arrays={k: np.asarray(v) for k, v in result.final_state.items()})
                        for t in (0.0, float(params["t_end"]))]
    assert n > 0
    path = tmp_path_factory.mktemp("good") / "hydrostatic.h5"
    result.write(path)
    return path


def _set_attr(name, value):
    def edit(f):
        f.attrs[name] = value
    return edit


def _set_parameter(name, value):
    def edit(f):
        params = json.loads(f.attrs["parameters"])
        params[name] = value
        f.attrs["parameters"] = json.dumps(params)
    return edit


def _delete(name):
    def edit(f):
        del f[name]
    return edit


def _replace(name, data):
    def edit(f):
        del f[name]
        f[name] = data
    return edit


def _first_probe(f):
    return f"probes/{next(iter(f['probes']))}"


def _empty_probe(f):
    g = _first_probe(f)
    _replace(f"{g}/time", np.empty(0))(f)
    _replace(f"{g}/values", np.empty((0,) + f[f"{g}/values"].shape[1:]))(f)


def _short_values(f):
    g = _first_probe(f)
    _replace(f"{g}/values", f[f"{g}/values"][()][:-3])(f)


def _backward_time(f):
    g = _first_probe(f)
    t = f[f"{g}/time"][()]
    t[2] = t[0]
    _replace(f"{g}/time", t)(f)


def _nan_time(f):
    g = _first_probe(f)
    t = f[f"{g}/time"][()].astype(float)
    t[1] = np.nan
    _replace(f"{g}/time", t)(f)


def _wrong_xy(f):
    xy = f["snapshots/000000/xy"][()]
    _replace("snapshots/000000/xy", np.column_stack([xy, xy[:, :1]]))(f)


def _short_snapshot_array(f):
    rho = f["snapshots/000001/rho"][()]
    _replace("snapshots/000001/rho", rho[:-1])(f)


def _snapshot_one_short(f):
    g = f["snapshots/000001"]
    for name in list(g):
        _replace(f"snapshots/000001/{name}", g[name][()][:-1])(f)


def _short_final_state(f):
    x = f["final_state/x"][()]
    _replace("final_state/x", x[:-1])(f)


def _columns_too_many(f):
    f[_first_probe(f)].attrs["columns"] = json.dumps(["a", "b"])


CORRUPTIONS = {
    "parameters as a list": (_set_attr("parameters", "[0.1, 2.0]"), "attribute 'parameters' must be a mapping"),
    "parameters not JSON": (_set_attr("parameters", "{dx: 0.1"), "attribute 'parameters' is not valid JSON"),
    "dx a string": (_set_parameter("dx", "0.1"), "'dx'"),
    "dx negative": (_set_parameter("dx", -0.1), "'dx'"),
    "dx NaN": (_set_parameter("dx", float("nan")), "'dx'"),
    "an unknown parameter": (_set_parameter("bogus", 1.0), "parameter 'bogus' is not one of case 'hydrostatic'"),
    "no probes": (_delete("probes"), "no probe"),
    "no final state": (_delete("final_state"), "no final_state"),
    "an empty probe": (_empty_probe, "holds no sample"),
    "values shorter than time": (_short_values, "rows where"),
    "time going back": (_backward_time, "must increase strictly"),
    "a NaN time": (_nan_time, "must be finite"),
    "xy of three columns": (_wrong_xy, "xy must have shape (n, 2)"),
    "a snapshot array one short": (_short_snapshot_array, "rho has"),
    "a snapshot of fewer particles": (_snapshot_one_short, "snapshot 1 holds"),
    "a final state array one short": (_short_final_state, "/final_state/"),
    "columns not matching values": (_columns_too_many, "has 2 labels"),
    "scene as a list": (_set_attr("scene", "[1, 2]"), "attribute 'scene' must be a mapping"),
    "scene probes not a list": (_set_attr("scene", '{"probes": 3}'), "scene 'probes' must be a list"),
    "metrics as a mapping": (_set_attr("metrics", "{}"), "attribute 'metrics' must be a list"),
    "stable as a string": (_set_attr("stable", "yes"), "attribute 'stable' must be true or false"),
    "steps negative": (_set_attr("steps", -4), "attribute 'steps' must be an integer >= 0"),
    "an unknown case": (_set_attr("case", "nope"), "unknown case 'nope'"),
    "another case's name": (_set_attr("case", "dambreak"), "dambreak"),
    "probes a dataset": (_replace("probes", np.zeros(3)), "/probes must be a group"),
}


@pytest.fixture(scope="module")
def corrupted(good_result, tmp_path_factory):
    """{corruption: a copy of the good result edited with h5py}."""
    folder = tmp_path_factory.mktemp("corrupted")
    out = {}
    for k, (name, (edit, _)) in enumerate(CORRUPTIONS.items()):
        path = folder / f"c{k:02d}.h5"
        path.write_bytes(good_result.read_bytes())
        with h5py.File(path, "r+") as f:
            edit(f)
        out[name] = path
    return out


def test_the_uncorrupted_result_is_scored_and_exported(good_result, tmp_path, capsys):
    """The base every corruption edits is a usable result: each refusal below is the corruption's doing."""
    copy = tmp_path / "h.h5"
    copy.write_bytes(good_result.read_bytes())
    assert cli.main(["score", str(copy), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["metrics"]
    assert cli.main(["export", str(copy), "--out", str(tmp_path / "csv")]) == 0
    assert list((tmp_path / "csv").glob("*.csv"))


@pytest.mark.parametrize("command", ["score", "plot", "export", "rerun"])
@pytest.mark.parametrize("corruption", sorted(CORRUPTIONS))
def test_a_corrupted_result_is_one_line_for_every_command(corruption, command, corrupted, tmp_path, capsys):
    path = corrupted[corruption]
    before = path.read_bytes()
    extra = {"plot": ["--out", str(tmp_path / "plots")], "export": ["--out", str(tmp_path / "csv")],
             "rerun": ["--out", str(tmp_path / "again.h5")]}.get(command, [])
    _refused(capsys, [command, str(path), *extra], str(path), CORRUPTIONS[corruption][1])
    assert path.read_bytes() == before                       # score never rewrote its metrics
    assert not (tmp_path / "again.h5").exists() and not (tmp_path / "plots").exists()


def test_a_corrupted_result_is_skipped_by_the_store_with_its_reason(corrupted):
    from sphbench.campaign.store import ResultStore
    path = corrupted["parameters as a list"]
    with pytest.raises(ResultFileError, match="attribute 'parameters' must be a mapping"):
        RunResult.read_summary(path)
    store_root = path.parent.parent / "store"
    (store_root / "hydrostatic").mkdir(parents=True)
    (store_root / "hydrostatic" / "bad.h5").write_bytes(path.read_bytes())
    store = ResultStore(store_root)
    assert store.summaries("hydrostatic") == []
    assert len(store.skipped) == 1 and "bad.h5" in store.skipped[0] and "must be a mapping" in store.skipped[0]


# ------------------------------------------------------------------------------------------ the checks
def test_checks_name_the_file_the_value_and_the_allowed_range():
    c = Checks("f.json", ValueError)
    assert c.number("dx", np.float32(0.5), low=0.0) == 0.5
    with pytest.raises(ValueError, match=r"^f.json: dx must be a finite number >= 0 and <= 1, got 2$"):
        c.number("dx", 2, low=0.0, high=1.0)
    for bad in (True, "0.5", float("inf"), None):
        with pytest.raises(ValueError, match="dx must be a finite number"):
            c.number("dx", bad)
    with pytest.raises(ValueError, match="n must be an integer"):
        c.number("n", 1.5, integer=True)
    with pytest.raises(ValueError, match=r"a must have shape \(n, 2\), got \(4, 3\)"):
        c.array("a", np.zeros((4, 3)), ndim=(2,), width=2)
    with pytest.raises(ValueError, match="a must hold numbers"):
        c.array("a", np.array(["x"]))
    with pytest.raises(ValueError, match=r"t must increase strictly; sample 2 \(1.0 s\) follows 2.0 s"):
        c.times("t", [0.0, 2.0, 1.0])
    assert c.times("t", [0.0, 1.0]).tolist() == [0.0, 1.0]


# ------------------------------------------------------------------------------------------ checkpoints
@pytest.fixture(scope="module")
def checkpointed(tmp_path_factory):
    """A hydrostatic run interrupted after 30 steps: its scene and the checkpoint it left behind."""
    import sphbench.run.runner as runner
    import sphbench.run.steppers as steppers
    from sphbench.core.integrate import rk4_step

    case = get_case("hydrostatic")
    params = case.resolve({"dx": 0.1, "t_end": 0.2, "snapshots": 2})
    path = tmp_path_factory.mktemp("checkpoint") / "run.checkpoint"
    calls = {"n": 0}

    class Stop(Exception):
        pass

    def step(*args):
        calls["n"] += 1
        if calls["n"] > 30:
            raise Stop
        return rk4_step(*args)

    with pytest.MonkeyPatch.context() as m:
        m.setattr(steppers, "rk4_step", step)
        with pytest.raises(Stop):
            runner.simulate(case.build(params), progress=False, checkpoint=path, checkpoint_interval=0.01)
    return case, params, path


def _edited_checkpoint(source, tmp_path, edit):
    path = tmp_path / "edited.checkpoint"
    path.write_bytes(source.read_bytes())
    with h5py.File(path, "r+") as f:
        edit(f)
    return path


def _state_one_short(f):
    state = f["state"][()]
    del f["state"]
    f.create_dataset("state", data=state[:, :-1]).attrs["kind"] = "array"


@pytest.mark.parametrize("edit,needle", [
    (_set_attr("t", 99.0), "t must be a finite number >= 0 and <= 0.2, got 99.0"),
    (lambda f: f.attrs.__setitem__("t", f.attrs["t"] * 0.5), "steps of dt"),
    (lambda f: f.attrs.__setitem__("step", 1), "steps of dt"),
    (_set_attr("step", -1), "step must be an integer >= 0"),
    (_state_one_short, "state holds"),
    (_set_attr("next_output", 7.0), "next_output must be"),
], ids=["t past t_end", "t half its steps", "step 1", "step negative", "state one short", "next_output far"])
def test_an_edited_checkpoint_with_a_valid_fingerprint_is_refused(checkpointed, tmp_path, edit, needle):
    from sphbench.run import checkpoint as checkpoints
    from sphbench.run.checkpoint import CheckpointError
    case, params, source = checkpointed
    scene = case.build(params)
    assert checkpoints.load(source, scene).step > 0          # the unedited checkpoint resumes
    path = _edited_checkpoint(source, tmp_path, edit)
    with pytest.raises(CheckpointError) as err:
        checkpoints.load(path, scene)
    message = str(err.value)
    assert message.startswith(f"checkpoint {path}: ") and needle in message and "\n" not in message
    assert message.endswith("delete it to start afresh")


def test_run_refuses_an_edited_checkpoint_in_one_line_instead_of_a_stable_result(checkpointed, tmp_path, capsys):
    """A checkpoint at t = 99 s would end the loop at once with a 'stable' result of some 30 steps."""
    case, params, source = checkpointed
    out = tmp_path / "h.h5"
    _edited_checkpoint(source, tmp_path, _set_attr("t", 99.0)).rename(tmp_path / "h.h5.checkpoint")
    _refused(capsys, ["run", "hydrostatic", "--dx", "0.1", "--t-end", "0.2", "--set", "snapshots=2",
                      "--out", str(out)], "h.h5.checkpoint", "t must be")
    assert not out.exists()


# ------------------------------------------------------------------------------------------ configurations
@pytest.mark.parametrize("content,needle", [
    ('case = "hydrostatic"\nnote = "Br\u00e8che"\n'.encode("latin-1"), "not UTF-8 text (line 2: byte 31 is 0xe8)"),
    (bytes(range(256)), "not UTF-8 text (line 2: byte 128 is 0x80)"),
    (b'case = "hydrostatic"\x00\n', "not valid TOML"),
], ids=["latin-1", "binary", "a NUL byte"])
def test_run_config_in_another_encoding_is_one_line(tmp_path, capsys, content, needle):
    path = tmp_path / "run.toml"
    path.write_bytes(content)
    _refused(capsys, ["run", "--config", str(path), "--out", str(tmp_path / "r.h5")], f"--config {path}", needle)


def test_run_config_with_a_byte_order_mark_is_read(tmp_path):
    from sphbench.run.config import load_run_config
    path = tmp_path / "run.toml"
    path.write_bytes('\ufeffcase = "hydrostatic"\n[parameters]\ndx = 0.1\n'.encode("utf-8"))
    config = load_run_config(path)
    assert config.case == "hydrostatic" and config.parameters == {"dx": 0.1}


# ------------------------------------------------------------------------------------------ results stores
def _stability_store(root):
    from sphbench.campaign.stability import StabilityLimit, StabilityProbe, save_limit
    limit = StabilityLimit("hydrostatic", {"dx": 0.05}, 1.41, 1.45,
                           [StabilityProbe(0.25, True, 10), StabilityProbe(1.45, False, 5, "blew up")])
    return save_limit(root, limit)


_SWEEP = {"case": "hydrostatic", "runs": 2, "ran": 2, "skipped": 0, "started": "2026-01-01T00:00:00",
          "wall_time_s": 60.0, "workers": 1, "scheduler": None, "machine": {"hostname": "m", "cpu_count": 2}}


def test_report_skips_a_torn_last_line_of_the_sweep_log_naming_it(tmp_path, capsys):
    store = tmp_path / "store"
    _stability_store(store)
    log = store / "sweeps.jsonl"
    log.write_text(json.dumps(_SWEEP) + "\n" + json.dumps(_SWEEP)[:40])   # an append cut short
    capsys.readouterr()
    assert cli.main(["report", "--results", str(store), "--out", str(tmp_path / "report")]) == 0
    err = capsys.readouterr().err
    assert f"{log} line 2: skipping a last line cut short" in err and "Traceback" not in err
    from sphbench.campaign.sweep import read_sweep_log
    assert read_sweep_log(store) == [json.loads(json.dumps(_SWEEP))]


@pytest.mark.parametrize("text,needle", [
    ("{broken\n" + json.dumps(_SWEEP) + "\n", "line 1: not valid JSON"),
    (json.dumps(_SWEEP) + "\n{broken\n", "line 2: not valid JSON"),         # ended by its newline: not torn
    ("[1, 2]\n", "line 1: the sweep must be a mapping"),
    (json.dumps({**_SWEEP, "runs": "two"}) + "\n", "line 1: 'runs' must be an integer >= 0"),
    (json.dumps({k: v for k, v in _SWEEP.items() if k != "wall_time_s"}) + "\n", "line 1: has no 'wall_time_s'"),
    (b"\xff\xfe{}\n", "not UTF-8 text"),
], ids=["first line", "last line with its newline", "a list", "runs a string", "no wall time", "UTF-16"])
def test_report_on_a_broken_sweep_log_is_one_line_naming_the_file_and_line(tmp_path, capsys, text, needle):
    store = tmp_path / "store"
    _stability_store(store)
    log = store / "sweeps.jsonl"
    log.write_bytes(text if isinstance(text, bytes) else text.encode())
    _refused(capsys, ["report", "--results", str(store), "--out", str(tmp_path / "report")], str(log), needle)


@pytest.mark.parametrize("edit,needle", [
    (lambda text: text[: len(text) // 2], "not valid JSON"),
    (lambda text: "[]", "the limit must be a mapping"),
    (lambda text: text.replace('"low": 1.41', '"low": "1.41"'), "'low' must be a finite number >= 0"),
    (lambda text: text.replace('"stable": true', '"stable": 1'), "probes[0] 'stable' must be true or false"),
    (lambda text: text.replace('"probes"', '"probs"'), "no 'probes'"),
], ids=["half written", "a list", "low a string", "stable a number", "no probes"])
def test_report_on_a_broken_stability_limit_is_one_line_naming_the_file(tmp_path, capsys, edit, needle):
    store = tmp_path / "store"
    path = _stability_store(store)
    path.write_text(edit(path.read_text()))
    _refused(capsys, ["report", "--results", str(store), "--out", str(tmp_path / "report")], str(path), needle)


def test_a_stability_limit_with_no_stable_cfl_is_read(tmp_path):
    from sphbench.campaign.stability import StabilityLimit, StabilityProbe, load_limits, save_limit
    save_limit(tmp_path, StabilityLimit("hydrostatic", {}, float("nan"), 0.25, [StabilityProbe(0.25, False, 3)]))
    (lim,) = load_limits(tmp_path)
    assert np.isnan(lim["low"]) and lim["high"] == 0.25


# ------------------------------------------------------------------------------------------ external folders
@pytest.fixture(scope="module")
def dambreak_folder(tmp_path_factory):
    """The dam break's reference (to t_end = 2.1 s, every 0.005 s) written as another code's folder."""
    from sphbench.workflow.external import export_external
    case = get_case("dambreak")
    params = case.resolve(case.falsification_parameters()[0])
    folder = tmp_path_factory.mktemp("external") / "dambreak"
    export_external(case.reference_prediction(params).result, folder, code="othercode", version="1",
                    hardware="1 GPU")
    return folder


def _copy_folder(source, tmp_path):
    import shutil
    return Path(shutil.copytree(source, tmp_path / "run"))


def _edit_rows(path, keep_row):
    """Rewrite a series CSV keeping the data rows (t, values...) that ``keep_row`` returns (edited)."""
    head, rows = [], []
    for line in path.read_text().splitlines():
        if line.startswith("#") or not rows and not line[:1].isdigit() and not line.startswith("-"):
            head.append(line)
        else:
            rows.append([float(v) for v in line.split(",")])
    kept = [r for r in (keep_row(k, row) for k, row in enumerate(rows)) if r is not None]
    path.write_text("\n".join(head + [",".join(repr(v) for v in r) for r in kept]) + "\n")


def _score(capsys, folder):
    capsys.readouterr()
    assert cli.main(["score", "dambreak", "--external", str(folder), "--json"]) == 0
    return {m["name"]: m for m in json.loads(capsys.readouterr().out)["metrics"]}


ZHOU = ("H1_envelope_error", "H2_envelope_error", "P2_peak", "P2_peak_time", "P2_impulse", "H1_error", "H2_error",
        "P2_error", "P2_plateau", "clock_shift")
ZHOU_BARRED = ZHOU[:5]


def test_the_exported_reference_scores_every_zhou_metric(dambreak_folder, capsys):
    metrics = _score(capsys, dambreak_folder)
    assert not [name for name in ZHOU if metrics[name]["description"].startswith("not scored")]
    assert {metrics[name]["verdict"] for name in ZHOU_BARRED} == {"pass"}


@pytest.mark.parametrize("edit,reason", [
    (lambda k, row: row if row[0] <= 1.0 + 1e-9 else None, "H1.csv ends at 1 s; the case scores it up to 2.1 s"),
    (lambda k, row: row if row[0] >= 0.5 else None, "H1.csv starts at 0.5 s; the case scores it from 0 s"),
    (lambda k, row: row if k % 20 == 0 else None, "H1.csv is sampled every 0.1 s (median); the case needs every "
                                                  "0.03 s or finer"),
    (lambda k, row: [row[0], float("nan")], "H1.csv holds no value but NaN"),
], ids=["stops at 1 s", "starts at 0.5 s", "every 0.1 s", "all NaN"])
def test_an_external_series_the_case_cannot_score_leaves_its_metrics_not_scored(dambreak_folder, tmp_path, capsys,
                                                                                edit, reason):
    folder = _copy_folder(dambreak_folder, tmp_path)
    _edit_rows(folder / "H1.csv", edit)
    metrics = _score(capsys, folder)
    for name in ZHOU:   # H1 sets Zhou's clock: every score on it goes
        assert metrics[name]["verdict"] == "reported", name
        assert metrics[name]["description"] == f"not scored: {reason}", name
    assert metrics["front_error"]["verdict"] == "pass"               # the front does not read H1


def test_an_infinite_value_in_an_external_series_is_one_line(dambreak_folder, tmp_path, capsys):
    folder = _copy_folder(dambreak_folder, tmp_path)
    _edit_rows(folder / "P2.csv", lambda k, row: [row[0], float("inf")] if k == 7 else row)
    _refused(capsys, ["score", "dambreak", "--external", str(folder)], str(folder / "P2.csv"),
             "column 'P2' is inf; values must be finite or NaN (missing)")


def test_the_manifest_keeps_the_codes_scheme_apart_from_the_cases_parameters(dambreak_folder, tmp_path, capsys):
    folder = _copy_folder(dambreak_folder, tmp_path)
    manifest = folder / "manifest.toml"
    text, written = manifest.read_text().split("[scheme]\n")   # export states sphbench's scheme there
    assert 'kernel = "gaussian"' in written and "kernel" not in text
    manifest.write_text(text + '[scheme]\nkernel = "Wendland C2"\ndiffusion = "delta-SPH"\ncfl = 0.2\n')
    capsys.readouterr()
    assert cli.main(["score", "dambreak", "--external", str(folder), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["external"]["scheme"] == {"kernel": "Wendland C2", "diffusion": "delta-SPH", "cfl": 0.2}
    from sphbench.workflow.external import score_external
    summary = score_external(folder).summary()
    assert not {"kernel", "diffusion", "cfl", "viscosity", "delta", "dt"} & set(summary["parameters"])
    assert summary["parameters"]["dx"] > 0 and "t_end" in summary["parameters"]

    manifest.write_text(text.replace("[parameters]", '[parameters]\nkernel = "wendland"'))
    _refused(capsys, ["score", "dambreak", "--external", str(folder)], str(manifest),
             "[parameters] kernel is sphbench's numerical scheme, not the case's; give the code's own in [scheme]")


def test_a_sphbench_runs_manifest_states_its_scheme_in_the_scheme_table():
    from sphbench.workflow.external import manifest_text
    text = manifest_text("hydrostatic", {"dx": 0.1, "t_end": 1.0, "kernel": "gaussian", "cfl": 1.0}, "sphbench",
                         "1", 0.1, 100, 1.0, "CPU")
    parameters, scheme = text.split("[parameters]\n")[1].split("[scheme]\n")
    assert parameters.strip() == "t_end = 1.0" and scheme.split() == ["kernel", "=", '"gaussian"', "cfl", "=", "1.0"]


def test_a_manifest_in_latin_1_is_one_line(dambreak_folder, tmp_path, capsys):
    folder = _copy_folder(dambreak_folder, tmp_path)
    manifest = folder / "manifest.toml"
    manifest.write_bytes(manifest.read_text().replace('"1 GPU"', '"1 GPU, caf\u00e9"').encode("latin-1"))
    _refused(capsys, ["score", "dambreak", "--external", str(folder)], str(manifest), "not UTF-8 text (line")


def test_report_on_a_store_with_a_corrupted_run_is_one_line_naming_it(corrupted, tmp_path, capsys):
    """Its summary (the attributes) reads; its probe does not: the store's check (read in full, as a file
    without a checksum is) leaves it out of the report and names it in one line."""
    store = tmp_path / "store"
    (store / "hydrostatic").mkdir(parents=True)
    run = store / "hydrostatic" / "run.h5"
    run.write_bytes(corrupted["values shorter than time"].read_bytes())
    capsys.readouterr()
    assert cli.main(["report", "--results", str(store), "--out", str(tmp_path / "report")]) == 0
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert str(run) in err and "rows where" in err and "left out" in err
