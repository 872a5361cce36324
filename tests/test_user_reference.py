"""A user's own measured series scored against a run's probe: ``--reference PROBE=FILE.csv`` on run and score,
a ``[references]`` table in a configuration, the scores in the output, the plot, the JSON and the export."""

import csv
import json

import numpy as np
import pytest

from sphbench.cli import EXIT_BAD_INPUT, EXIT_FAILED, main
from sphbench.evaluation.user_reference import (UserReferenceError, parse_reference, score_one, stored,
                                                store)
from sphbench.run.config import ConfigError, load_run_config
from sphbench.run.result import RunResult, Series

T = np.linspace(0.0, 1.0, 201)


def pulse(t):
    return 1000.0 * np.exp(-((t - 0.5) / 0.08) ** 2)


def synthetic(tmp_path, values=None):
    """A result with one pressure probe P (a pulse peaking at t = 0.5 s) and one gauge g, written to disk."""
    result = RunResult(case="dambreak", parameters={"instruments": "none", "t_end": 1.0}, scene={"metadata": {}},
                       probes={
        "front": Series("front", T, 0.6 + 2.0 * T, unit="m"),
        "P": Series("P", T, pulse(T) if values is None else values, unit="Pa"),
        "g": Series("g", T, 0.3 + 0.01 * np.sin(2 * np.pi * T), unit="m")})
    path = tmp_path / "synthetic.h5"
    result.write(path)
    return RunResult.read(path), path


def write_series(path, t, v, header="time_s,P [Pa]"):
    rows = zip(np.asarray(t).tolist(), np.asarray(v).tolist())
    path.write_text("# measured\n" + header + "\n" + "".join(f"{a!r},{b!r}\n" for a, b in rows))
    return path


def metrics_of(result, ref):
    return {m.name: m for m in score_one(result, ref)}


def test_a_runs_own_export_scores_zero_and_a_shifted_copy_the_shifts_error(tmp_path):
    result, _ = synthetic(tmp_path)
    own = next(p for p in result.to_csv(tmp_path / "export") if p.name == "dambreak_P.csv")
    m = metrics_of(result, parse_reference(f"P={own}"))
    assert m["P_user_rms"].value == 0.0 and m["P_user_rms"].passed is None   # reported: no bar given
    assert m["P_user_peak"].value == m["P_user_peak"].reference == pytest.approx(1000.0)
    assert m["P_user_peak_time"].value == pytest.approx(0.5)
    assert m["P_user_impulse"].error == 0.0
    assert m["P_user_impulse"].value == pytest.approx(1000.0 * 0.08 * np.sqrt(np.pi), rel=1e-3)

    shift = 0.03   # the same series recorded on a clock 0.03 s ahead
    late = write_series(tmp_path / "late.csv", T + shift, pulse(T))
    m = metrics_of(result, parse_reference(f"P={late}"))
    overlap = T >= shift
    expected = np.sqrt(np.mean((pulse(T[overlap]) - pulse(T[overlap] - shift)) ** 2))
    assert m["P_user_rms"].value == pytest.approx(expected, rel=1e-9) and expected > 50.0
    assert m["P_user_peak_time"].error == pytest.approx(shift)
    # the shift stated: on the run's clock again, no error left
    m = metrics_of(result, parse_reference(f"P={late}@shift={shift}"))
    assert m["P_user_rms"].value == pytest.approx(0.0, abs=1e-9) and m["P_user_peak_time"].error == 0.0


def test_a_flat_line_scores_worse_than_the_probes_own_series(tmp_path):
    result, _ = synthetic(tmp_path)
    noisy = write_series(tmp_path / "noisy.csv", T, pulse(T) + 20.0 * np.sin(40 * T))
    flat = write_series(tmp_path / "flat.csv", T, np.full(T.size, pulse(T).mean()))
    good, bad = metrics_of(result, parse_reference(f"P={noisy}")), metrics_of(result, parse_reference(f"P={flat}"))
    assert good["P_user_rms"].value < 20.0 < 5 * good["P_user_rms"].value < bad["P_user_rms"].value
    assert good["P_user_peak"].error < 25.0 < bad["P_user_peak"].error
    assert bad["P_user_impulse"].error < 1.0   # a flat line at the mean has the pulse's impulse: reported only


def test_bars_are_the_users_and_only_given_ones_give_a_verdict(tmp_path):
    result, _ = synthetic(tmp_path)
    late = write_series(tmp_path / "late.csv", T + 0.03, pulse(T))
    m = metrics_of(result, parse_reference(f"P={late}@rms_bar=1000,peak_time_bar=0.01"))
    assert m["P_user_rms"].passed is True and m["P_user_peak_time"].passed is False
    assert m["P_user_peak"].passed is None and m["P_user_impulse"].passed is None
    assert "no bar but the user's" in m["P_user_peak"].source and "no bar" not in m["P_user_rms"].source


def test_the_window_limits_what_is_scored(tmp_path):
    result, _ = synthetic(tmp_path)
    offset = write_series(tmp_path / "offset.csv", T, pulse(T) + np.where(T < 0.2, 100.0, 0.0))
    whole = metrics_of(result, parse_reference(f"P={offset}"))["P_user_rms"].value
    later = metrics_of(result, parse_reference(f"P={offset}@window=0.25:0.9"))
    assert whole == pytest.approx(100.0 * np.sqrt(40 / 201)) and later["P_user_rms"].value == 0.0
    assert later["P_user_impulse"].value == pytest.approx(float(np.trapezoid(pulse(T[50:181]), T[50:181])))


def test_an_empty_cell_is_a_missing_sample_and_another_column_can_be_named(tmp_path):
    result, _ = synthetic(tmp_path)
    pairs = enumerate(zip(T.tolist(), pulse(T).tolist()))
    rows = "".join(f"{t!r},{'' if k == 100 else repr(v)},7\n" for k, (t, v) in pairs)   # row 100: the peak
    path = tmp_path / "lab.csv"
    path.write_text("time_s,p1 [Pa],other [Pa]\n" + rows)
    m = metrics_of(result, parse_reference(f"P={path}@column=p1"))
    assert m["P_user_rms"].value < 1.0 and m["P_user_peak"].reference < 1000.0   # its peak sample is gone
    assert "the file's p1" in m["P_user_rms"].description


@pytest.mark.parametrize("content,text,needle", [
    ("time_s,x [Pa]\n0,1\n1,2\n", "P={f}", "has no column named as the probe's (P); its columns: x"),
    ("time_s,P [Pa]\n0,1\n0.5,2\n0.4,3\n", "P={f}", "line 4: time_s 0.4 after 0.5; times must be strictly"),
    ("time_s,P [Pa]\n0,1\n0.5,inf\n1,3\n", "P={f}", "line 3: column 'P' is inf; values must be finite"),
    ("time_s,P [Pa]\n0,1\n0.5,nan\n1,\n", "P={f}", "column 'P' has fewer than 2 values"),
    ("time_s,P [Pa]\n0,1\nnan,2\n", "P={f}", "times must be finite"),
    ("time_s,P [kPa]\n0,1\n1,2\n", "P={f}", "column 'P' of {f} is in 'kPa'; the probe records 'Pa'"),
    ("time_s,P\n0,1\n1,2\n", "P={f}", "is without a unit"),
    ("time_s,P [Pa]\n5,1\n6,2\n", "P={f}", "share fewer than 2 of the file's samples"),
    ("time_s,P [Pa]\n0,1\n1,2\n", "P={f}@window=2:3", "in the window 2-3 s"),
    ("time_s,P [Pa]\n0,1\n0.501,2\n0.502,2\n1,2\n", "P={f}@window=0.5005:0.5025",
     "the run has fewer than 2 samples of P in t = 0.5005-0.5025 s (it samples every 0.005 s)"),
    ("time_s\n0\n1\n", "P={f}", "has no column beside time_s"),
    ("time_s,P [Pa]\n0,1\n1,2\n", "Q={f}", "the result has no probe 'Q'; its probes: front, P, g"),
])
def test_a_bad_file_is_one_line_naming_it(tmp_path, content, text, needle):
    result, _ = synthetic(tmp_path)
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(UserReferenceError) as err:
        score_one(result, parse_reference(text.format(f=path)))
    assert needle.format(f=path) in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("text,needle", [
    ("P", "expected PROBE=FILE.csv"),
    ("P={f}@shift=soon", "shift must be a number, got 'soon'"),
    ("P={f}@shift=inf", "shift must be finite"),
    ("P={f}@lag=1", "unknown key 'lag' after '@'"),
    ("P={f}@shift=1,shift=2", "shift is given twice"),
    ("P={f}@window=3", "window must be T0:T1"),
    ("P={f}@window=3:1", "window must have T0 < T1"),
    ("P={f}@rms_bar=-1", "rms_bar must be >= 0"),
    ("P=nowhere.csv", "cannot read it"),
])
def test_bad_reference_text_is_one_line(tmp_path, text, needle):
    path = write_series(tmp_path / "ok.csv", T, pulse(T))
    with pytest.raises(UserReferenceError, match=needle) as err:
        parse_reference(text.format(f=path))
    assert "\n" not in str(err.value)


def test_a_path_holding_an_at_sign_is_read_whole(tmp_path):
    path = write_series(tmp_path / "tank@lab=2.csv", T, pulse(T))
    assert parse_reference(f"P={path}").path == path and parse_reference(f"P={path}@shift=1").shift == 1.0


def test_a_configurations_references_table(tmp_path):
    write_series(tmp_path / "p.csv", T, pulse(T))
    config = tmp_path / "run.toml"
    config.write_text('case = "dambreak"\n[references]\nH1 = "p.csv"\n'
                      'P2 = { file = "p.csv", shift = 0.02, window = [0.1, 0.9], peak_bar = 50 }\n')
    h1, p2 = load_run_config(config).references
    assert h1.path == p2.path == (tmp_path / "p.csv").resolve()   # relative to the configuration
    assert (p2.shift, p2.window, p2.bar("peak"), p2.bar("rms")) == (0.02, (0.1, 0.9), 50.0, None)
    for body, needle in (('[references]\nH1 = 3\n', "references.H1: must be a path string or a table"),
                         ('[references]\nH1 = { shift = 1 }\n', "'file' must be given"),
                         ('[references]\nH1 = { file = "p.csv", lag = 1 }\n', "unknown key 'lag'"),
                         ('references = "p.csv"\n', "'references' must be a table")):
        config.write_text('case = "dambreak"\n' + body)
        with pytest.raises(ConfigError, match=needle):
            load_run_config(config)


def test_score_stores_a_given_reference_and_scores_it_again_and_exports_and_plots_it(tmp_path, capfd):
    _, path = synthetic(tmp_path)
    late = write_series(tmp_path / "late.csv", T + 0.03, pulse(T))
    assert main(["score", str(path), "--reference", f"P={late}@shift=0.03,rms_bar=1", "--json"]) == 0
    out = json.loads(capfd.readouterr().out.strip().splitlines()[-1])
    rows = {m["name"]: m for m in out["metrics"]}
    assert rows["P_user_rms"]["verdict"] == "pass" and rows["P_user_peak"]["verdict"] == "reported"
    result = RunResult.read(path)
    assert [r.probe for r in stored(result)] == ["P"] and stored(result)[0].shift == 0.03
    # scored again from the file alone, now without the shift: a given reference replaces the stored one
    assert main(["score", str(path), "--reference", f"P={late}@rms_bar=1", "--strict", "--json"]) == EXIT_FAILED
    rows = {m["name"]: m for m in json.loads(capfd.readouterr().out.strip().splitlines()[-1])["metrics"]}
    assert rows["P_user_rms"]["verdict"] == "fail" and rows["P_user_rms"]["value"] > 50.0
    late.write_text(late.read_text() + "2.0,0.0\n")
    assert main(["score", str(path), "--json"]) == 0
    captured = capfd.readouterr()
    assert "the file has changed since it was given" in captured.err
    assert "P_user_rms" in {m["name"] for m in json.loads(captured.out.strip().splitlines()[-1])["metrics"]}
    assert main(["export", str(path), "--out", str(tmp_path / "export")]) == 0
    lines = (tmp_path / "export" / "dambreak_user_references.csv").read_text().splitlines()
    table = list(csv.reader(line for line in lines if not line.startswith("#")))
    assert table[0][:4] == ["probe", "quantity", "simulated", "measured"]
    assert [row[:2] for row in table[1:]] == [["P", q] for q in ("rms", "peak", "peak_time", "impulse")]
    assert float(table[1][2]) == pytest.approx(rows["P_user_rms"]["value"], rel=1e-9)   # the last score's
    drawn = {}

    def keep(fig, where):   # the figures' curves, instead of PNG files
        drawn[where.name] = [(line.get_label(), line.get_xdata()) for line in fig.axes[0].get_lines()]
        return where

    import sphbench.campaign.plotting as plotting
    monkey = pytest.MonkeyPatch()
    monkey.setattr(plotting, "save_figure", keep)
    try:
        plotting.plot_result(RunResult.read(path), tmp_path / "plots")
    finally:
        monkey.undo()
    labels = {label: x for label, x in drawn["dambreak_P.png"]}
    assert "measured: late.csv (P)" in labels and labels["measured: late.csv (P)"][0] == pytest.approx(0.03)
    assert not any(label.startswith("measured") for label, _ in drawn["dambreak_g.png"])
    late.unlink()
    assert main(["score", str(path), "--json"]) == 0
    captured = capfd.readouterr()
    assert "the file is gone; not scored" in captured.err
    assert "P_user_rms" not in {m["name"] for m in json.loads(captured.out.strip().splitlines()[-1])["metrics"]}


def test_a_stored_reference_round_trips():
    from pathlib import Path
    from sphbench.evaluation.user_reference import Reference
    ref = Reference("P", Path("/x/p.csv"), 0.5, (0.1, 0.2), "p1", (("peak", 3.0), ("rms", 1.0)), "ab")
    result = RunResult(case="dambreak", scene={"metadata": {"user_probes": ["gauge:x=1"]}})
    result.scene = store(result, [ref])
    assert stored(result) == [ref] and result.scene["metadata"]["user_probes"] == ["gauge:x=1"]


def test_a_run_scores_its_references_from_the_configuration_and_the_command_line(tmp_path, capfd):
    t = np.linspace(0.0, 0.05, 11)
    write_series(tmp_path / "column.csv", t, np.full(t.size, 0.6), header="time_s,gauge_x0.3 [m]")
    write_series(tmp_path / "dry.csv", t, np.zeros(t.size), header="time_s,P2 [Pa]")
    config = tmp_path / "run.toml"
    config.write_text('case = "dambreak"\nprobes = ["gauge:x=0.3"]\n[parameters]\ndx = 0.1\nt_end = 0.02\n'
                      '[references]\n"gauge_x0.3" = { file = "column.csv", rms_bar = 0.01 }\nP2 = "column.csv"\n')
    out = tmp_path / "run.h5"
    # the command line's P2 replaces the configuration's (whose column is not P2's)
    assert main(["run", "--config", str(config), "--reference", f"P2={tmp_path / 'dry.csv'}@peak_bar=1",
                 "--no-progress", "--json", "--out", str(out)]) == 0
    rows = {m["name"]: m for m in json.loads(capfd.readouterr().out.strip().splitlines()[-1])["metrics"]}
    gauge = rows["gauge_x0.3_user_rms"]
    assert gauge["verdict"] == "pass" and gauge["value"] < 0.01   # a resting column, read from the floor
    assert rows["gauge_x0.3_user_peak"]["verdict"] == "reported" and rows["P2_user_peak"]["verdict"] == "pass"
    assert "front_error" in rows   # the case's own metrics beside them
    result = RunResult.read(out)
    assert [r.probe for r in stored(result)] == ["gauge_x0.3", "P2"]
    # the run's own export scores RMS 0 against it
    own = next(p for p in result.to_csv(tmp_path / "export") if p.name == "dambreak_gauge_x0.3.csv")
    assert main(["score", str(out), "--reference", f"gauge_x0.3={own}", "--json"]) == 0
    rows = {m["name"]: m for m in json.loads(capfd.readouterr().out.strip().splitlines()[-1])["metrics"]}
    assert rows["gauge_x0.3_user_rms"]["value"] == 0.0 and rows["gauge_x0.3_user_rms"]["verdict"] == "reported"
    # a rerun carries the references stored in the file
    again = tmp_path / "again.h5"
    assert main(["rerun", str(out), "--no-progress", "--out", str(again)]) == 0
    assert stored(RunResult.read(again)) == stored(RunResult.read(out))
    (tmp_path / "dry.csv").unlink()   # a rerun without it
    assert main(["rerun", str(out), "--no-progress", "--out", str(tmp_path / "third.h5")]) == 0
    assert "reference P2=" in capfd.readouterr().err
    assert [r.probe for r in stored(RunResult.read(tmp_path / "third.h5"))] == ["gauge_x0.3"]


@pytest.mark.parametrize("reference,needle", [
    ("nowhere={f}", "the scene has no probe 'nowhere'; its probes: H1, H2"),
    ("P2={f}@shift=5", "share fewer than 2 of the file's samples"),
    ("H1={f}", "has no column named as the probe's (H1); its columns: P2"),
])
def test_a_reference_the_run_cannot_score_stops_it_before_it_runs(tmp_path, capfd, reference, needle):
    t = np.linspace(0.0, 0.05, 11)
    path = write_series(tmp_path / "dry.csv", t, np.zeros(t.size), header="time_s,P2 [Pa]")
    out = tmp_path / "x.h5"
    code = main(["run", "dambreak", "--dx", "0.1", "--t-end", "0.02", "--no-progress", "--out", str(out),
                 "--reference", reference.format(f=path)])
    err = capfd.readouterr().err.strip()
    assert code == EXIT_BAD_INPUT and needle in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_export_never_writes_the_scores_over_a_probes_csv(tmp_path, capfd):
    result, path = synthetic(tmp_path)
    result.probes["user_references"] = Series("user_references", T, np.zeros(T.size), unit="m")
    result.write(path.with_name("clash.h5"))
    clash = path.with_name("clash.h5")
    own = write_series(tmp_path / "p.csv", T, pulse(T))
    assert main(["score", str(clash), "--reference", f"P={own}", "--json"]) == 0
    capfd.readouterr()
    assert main(["export", str(clash), "--out", str(tmp_path / "export")]) == EXIT_BAD_INPUT
    err = capfd.readouterr().err.strip()
    assert "where the references' scores go; rename the probe" in err and len(err.splitlines()) == 1
    assert (tmp_path / "export" / "dambreak_user_references.csv").read_text().count("time_s") == 1   # the probe's


def test_score_prints_the_references_scores_and_refuses_them_with_external(tmp_path, capsys):
    _, path = synthetic(tmp_path)
    late = write_series(tmp_path / "late.csv", T + 0.03, pulse(T))
    assert main(["score", str(path), "--reference", f"P={late}@peak_time_bar=0.01"]) == 0
    out = capsys.readouterr().out
    assert "reported  P_user_rms" in out and "FAIL      P_user_peak_time" in out
    assert main(["score", "dambreak", "--external", str(tmp_path), "--reference", f"P={late}"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert "--reference: scores a result file's probe" in err and len(err.splitlines()) == 1


@pytest.mark.parametrize("entry", ({"path": "/x.csv"}, {"probe": "P", "path": "/x.csv", "shift": "soon"}, "P=x.csv"))
def test_a_hand_edited_stored_reference_is_one_line(entry):
    result = RunResult(case="dambreak", scene={"metadata": {"user_references": [entry]}})
    with pytest.raises(UserReferenceError, match="scene metadata 'user_references' cannot be read") as err:
        stored(result)
    assert "\n" not in str(err.value)
