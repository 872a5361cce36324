"""Tests for sphbench.run.result: HDF5 round trip, atomic writes, read errors, CSV."""

import json
import os

import h5py
import numpy as np
import pytest

from sphbench.run import result as result_mod
from sphbench.run.result import (
    FORMAT_VERSION,
    ResultFileError,
    RunResult,
    Series,
    Snapshot,
    machine_info,
)


def make_result(n_particles=1500, stable=False) -> RunResult:
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 1.0, 11)
    pressure = rng.normal(size=(11, 3)) * 1e3
    pressure[4, 1] = np.nan
    fields = lambda: {  # noqa: E731
        "x": rng.random(n_particles),
        "y": rng.random(n_particles),
        "rho": 1000.0 + rng.random(n_particles),
        "kind": np.arange(n_particles, dtype=np.int32) % 3,
    }
    return RunResult(
        case="dam_break",
        parameters={"dx": np.float64(0.01), "n": np.int64(40), "flag": np.bool_(True),
                    "alpha": np.float32(0.5), "g": [0.0, -9.81], "nested": {"a": None},
                    "vec": np.array([1.0, 2.0]), "missing": float("nan")},
        scene={"tank": {"L": 3.22, "H": 1.8}, "walls": ["left", "right", "floor"]},
        solver={"scheme": "delta-SPH", "features": ["shifting", "delta"]},
        version="1.2.3",
        created="2024-05-01T12:00:00+00:00",
        wall_time_s=12.5,
        setup_time_s=0.5,
        compile_time_s=0.25,
        loop_time_s=12.0,
        particles=n_particles,
        ghosts_mean=321.5,
        steps=1000,
        rhs_evaluations=2000,
        t_reached=0.37,
        stable=stable,
        diagnosis=None if stable else {"step": 999, "reason": "rho < 0", "particle": 17},
        probes={
            "P": Series("P", t, pressure, ["P1", "P2", "P3"], "Pa", "wall pressure"),
            "H1": Series("H1", t, np.sin(t), unit="m", description="water height at x=0.5"),
        },
        diagnostics={
            "energy": Series("energy", t, np.cos(t), unit="J"),
            "max_speed": Series("max_speed", t, t * 2.0, unit="m/s"),
        },
        snapshots=[Snapshot(0.0, fields()), Snapshot(0.5, fields())],
        final_state=fields(),
        metrics=[{"name": "impact", "value": 1.0, "reference": 1.1, "error": np.float64(0.09),
                  "tolerance": 0.1, "passed": np.bool_(True)},
                 {"name": "nan", "value": float("nan"), "passed": False}],
        machine=machine_info(),
    )


def json_norm(obj):
    """What a JSON round trip turns obj into (numpy -> python)."""
    return json.loads(json.dumps(obj, default=result_mod._json_default))


def assert_dict_equal_nan(a, b):
    # NaN != NaN, so compare the JSON text (NaN serialises identically)
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def assert_series_equal(a: Series, b: Series):
    assert a.name == b.name and a.columns == b.columns
    assert a.unit == b.unit and a.description == b.description
    np.testing.assert_array_equal(a.time, b.time)
    np.testing.assert_array_equal(a.values, b.values)  # treats NaN == NaN
    assert a.values.shape == b.values.shape


def assert_arrays_equal(a: dict, b: dict):
    assert list(a) == list(b)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
        assert a[k].dtype == b[k].dtype


def assert_results_equal(a: RunResult, b: RunResult):
    for name in ("case", "version", "created", "wall_time_s", "setup_time_s", "compile_time_s", "loop_time_s",
                 "particles", "ghosts_mean", "steps", "rhs_evaluations", "t_reached", "stable"):
        assert getattr(a, name) == getattr(b, name), name
        assert type(getattr(a, name)) is type(getattr(b, name)), name
    for name in ("parameters", "scene", "solver", "diagnosis", "machine", "metrics"):
        assert_dict_equal_nan(json_norm(getattr(a, name)), getattr(b, name))
    for name in ("probes", "diagnostics"):
        ta, tb = getattr(a, name), getattr(b, name)
        assert list(ta) == list(tb)
        for k in ta:
            assert_series_equal(ta[k], tb[k])
    assert len(a.snapshots) == len(b.snapshots)
    for sa, sb in zip(a.snapshots, b.snapshots):
        assert sa.time == sb.time
        assert_arrays_equal(sa.arrays, sb.arrays)
    assert_arrays_equal(a.final_state, b.final_state)


# ------------------------------------------------------------------ data model


def test_series_validation():
    t = np.arange(5.0)
    s = Series("h", t, t**2, unit="m")
    assert s.columns == ["h"]
    assert Series("p", t, np.zeros((5, 2))).columns == ["p[0]", "p[1]"]
    with pytest.raises(ValueError, match="values"):
        Series("h", t, np.zeros(4))
    with pytest.raises(ValueError, match="time"):
        Series("h", np.zeros((5, 1)), np.zeros(5))
    with pytest.raises(ValueError, match="values"):
        Series("h", t, np.zeros((5, 2, 2)))
    with pytest.raises(ValueError, match="columns"):
        Series("h", t, np.zeros((5, 2)), ["a"])
    with pytest.raises(ValueError, match="columns"):
        Series("h", t, np.zeros(5), ["a", "b"])
    np.testing.assert_array_equal(Series("p", t, np.c_[t, -t], ["a", "b"]).column("b"), -t)


def test_defaults_allow_incremental_build(tmp_path):
    r = RunResult(case="empty")
    assert r.probes == {} and r.snapshots == [] and r.metrics == [] and r.diagnosis is None
    assert r.created.endswith("+00:00") and "T" in r.created
    assert isinstance(r.version, str)
    r2 = RunResult.read(r.write(tmp_path / "e.h5"))
    assert_results_equal(r, r2)


# ------------------------------------------------------------------ round trip


@pytest.mark.parametrize("stable", [False, True])
def test_round_trip(tmp_path, stable):
    r = make_result(stable=stable)
    path = tmp_path / "sub" / "dir" / "run.h5"  # parents are created
    assert r.write(path) == path
    back = RunResult.read(path)
    assert_results_equal(r, back)
    assert (back.diagnosis is None) == stable
    assert isinstance(back.parameters["dx"], float) and back.parameters["n"] == 40
    assert back.parameters["flag"] is True and back.parameters["vec"] == [1.0, 2.0]
    assert np.isnan(back.parameters["missing"]) and np.isnan(back.metrics[1]["value"])
    assert np.isnan(back.probes["P"].values[4, 1])
    assert back.final_state["kind"].dtype == np.int32
    assert sorted(os.listdir(path.parent)) == ["run.h5"]


def test_layout(tmp_path):
    r = make_result()
    r.write(tmp_path / "run.h5")
    with h5py.File(tmp_path / "run.h5") as f:
        assert f.attrs["format"] == "sphbench-result"
        assert f.attrs["format_version"] == FORMAT_VERSION
        assert f.attrs["case"] == "dam_break" and f.attrs["steps"] == 1000
        assert json.loads(f.attrs["parameters"])["n"] == 40
        assert json.loads(f.attrs["diagnosis"])["step"] == 999
        g = f["probes/P"]
        assert json.loads(g.attrs["columns"]) == ["P1", "P2", "P3"] and g.attrs["unit"] == "Pa"
        assert g["values"].shape == (11, 3) and g["values"].compression is None
        snap = f["snapshots/000001"]
        assert snap.attrs["time"] == 0.5
        assert snap["xy"].compression == "gzip" and snap["xy"].compression_opts == 4
        assert snap["xy"].shape[1] == 2 and "x" not in snap   # positions as one (n, 2) dataset (format 2)
        assert f["final_state/rho"].compression == "gzip"
        assert list(f["snapshots"]) == ["000000", "000001", "vertices"]
        assert list(f["snapshots/vertices"][()]) == list(range(snap["xy"].shape[0]))
    small = make_result(n_particles=1000)
    small.write(tmp_path / "small.h5")
    with h5py.File(tmp_path / "small.h5") as f:
        assert f["final_state/x"].compression is None


def test_large_json_attribute(tmp_path):
    r = RunResult(case="big", scene={"vertices": np.arange(50_000.0)})  # > 64 KiB of JSON
    r.write(tmp_path / "big.h5")
    assert RunResult.read(tmp_path / "big.h5").scene["vertices"][-1] == 49_999.0


def test_bad_names_and_unserialisable_fail_before_writing(tmp_path):
    path = tmp_path / "x.h5"
    with pytest.raises(ValueError, match="a/b"):
        RunResult(case="c", probes={"a/b": Series("a", [0.0], [1.0])}).write(path)
    with pytest.raises(TypeError):
        RunResult(case="c", parameters={"f": object()}).write(path)
    assert os.listdir(tmp_path) == []


def test_summary_is_plain_json():
    s = make_result().summary()
    assert list(s) == ["case", "parameters", "particles", "ghosts_mean", "steps",
                       "rhs_evaluations", "setup_time_s", "compile_time_s", "loop_time_s", "stable",
                       "diagnosis", "metrics"]
    assert type(s["parameters"]["n"]) is int and s["metrics"][0]["passed"] is True
    json.dumps(s)


# ------------------------------------------------------------------ atomic write


def test_failed_write_keeps_previous_file(tmp_path, monkeypatch):
    path = tmp_path / "run.h5"
    old = RunResult(case="old", steps=7)
    old.write(path)
    before = path.read_bytes()

    def boom(self, group):
        group.create_group("000000")  # something half-written already
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(RunResult, "_write_snapshots", boom)
    with pytest.raises(RuntimeError, match="disk on fire"):
        make_result().write(path)
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == ["run.h5"]
    assert RunResult.read(path).steps == 7


def test_failed_replace_leaves_no_temp(tmp_path, monkeypatch):
    def no_replace(src, dst):
        raise OSError("replace refused")

    monkeypatch.setattr(result_mod.os, "replace", no_replace)
    with pytest.raises(OSError, match="replace refused"):
        RunResult(case="c").write(tmp_path / "new.h5")
    assert os.listdir(tmp_path) == []


# ------------------------------------------------------------------ read errors


def test_read_missing(tmp_path):
    path = tmp_path / "nope.h5"
    with pytest.raises(ResultFileError, match="no such file") as e:
        RunResult.read(path)
    assert str(path) in str(e.value) and "\n" not in str(e.value)
    assert isinstance(e.value, ValueError)


def test_read_directory(tmp_path):
    with pytest.raises(ResultFileError, match="not a file"):
        RunResult.read(tmp_path)


def test_read_text_file(tmp_path):
    path = tmp_path / "notes.h5"
    path.write_text("just some text\n")
    with pytest.raises(ResultFileError, match="not an HDF5 file") as e:
        RunResult.read(path)
    assert str(path) in str(e.value)


def test_read_foreign_hdf5(tmp_path):
    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as f:
        f["data"] = np.arange(3)
    with pytest.raises(ResultFileError, match="not a sphbench result") as e:
        RunResult.read(path)
    assert str(path) in str(e.value) and "\n" not in str(e.value)


def test_read_newer_format(tmp_path):
    path = tmp_path / "future.h5"
    RunResult(case="c").write(path)
    with h5py.File(path, "r+") as f:
        f.attrs["format_version"] = FORMAT_VERSION + 1
    with pytest.raises(ResultFileError, match="newer") as e:
        RunResult.read(path)
    assert str(path) in str(e.value)


def test_read_malformed(tmp_path):
    path = tmp_path / "broken.h5"
    make_result().write(path)
    with h5py.File(path, "r+") as f:
        del f["probes/P/time"]
    with pytest.raises(ResultFileError, match="malformed") as e:
        RunResult.read(path)
    assert str(path) in str(e.value) and "\n" not in str(e.value)


# ------------------------------------------------------------------ write_metrics


def test_write_metrics(tmp_path):
    path = tmp_path / "run.h5"
    r = make_result()
    r.write(path)
    new = [{"name": "peak", "value": np.float64(2.5), "reference": 2.0, "error": 0.25,
            "tolerance": 0.2, "passed": np.bool_(False)}]
    RunResult.write_metrics(path, new)
    back = RunResult.read(path)
    assert back.metrics == json_norm(new)
    r.metrics = new
    assert_results_equal(r, back)  # everything else untouched
    assert os.listdir(tmp_path) == ["run.h5"]
    RunResult.write_metrics(path, [])
    assert RunResult.read(path).metrics == []


def test_write_metrics_rejects_foreign_files(tmp_path):
    path = tmp_path / "notes.txt"
    path.write_text("hello")
    with pytest.raises(ResultFileError, match=str(path.name)):
        RunResult.write_metrics(path, [])
    with pytest.raises(ResultFileError, match="no such file"):
        RunResult.write_metrics(tmp_path / "missing.h5", [])
    assert path.read_text() == "hello"
    assert sorted(os.listdir(tmp_path)) == ["notes.txt"]


# ------------------------------------------------------------------ CSV


def read_csv(path):
    lines = path.read_text().splitlines()
    comments = [ln for ln in lines if ln.startswith("#")]
    header = lines[len(comments)]
    data = np.loadtxt(path, comments="#", delimiter=",", skiprows=len(comments) + 1, ndmin=2)
    return comments, header, data


def test_csv_export(tmp_path):
    r = make_result()
    r.case = "dam break/2D"
    r.probes["gauge #1"] = r.probes.pop("H1")
    out = tmp_path / "csv"
    paths = r.to_csv(out)
    assert [p.name for p in paths] == ["dam_break_2D_P.csv", "dam_break_2D_gauge__1.csv",
                                       "dam_break_2D_diagnostics.csv"]
    assert sorted(os.listdir(out)) == sorted(p.name for p in paths)  # no temp files left

    comments, header, data = read_csv(out / "dam_break_2D_P.csv")
    assert header == "time_s,P1 [Pa],P2 [Pa],P3 [Pa]"
    text = "\n".join(comments)
    for needle in ("dam break/2D", "1.2.3", "2024-05-01T12:00:00+00:00", "wall pressure"):
        assert needle in text
    p = r.probes["P"]
    np.testing.assert_array_equal(data[:, 0], p.time)
    np.testing.assert_array_equal(data[:, 1:], p.values)  # exact, NaN included

    comments, header, data = read_csv(out / "dam_break_2D_gauge__1.csv")
    assert header == "time_s,H1 [m]"
    assert any("water height at x=0.5" in c for c in comments)
    np.testing.assert_array_equal(data[:, 1], r.probes["gauge #1"].values)

    _, header, data = read_csv(out / "dam_break_2D_diagnostics.csv")
    assert header == "time_s,energy [J],max_speed [m/s]"
    np.testing.assert_array_equal(data[:, 1], r.diagnostics["energy"].values)
    np.testing.assert_array_equal(data[:, 2], r.diagnostics["max_speed"].values)


def test_csv_diagnostics_on_different_time_bases(tmp_path):
    r = RunResult(case="c", diagnostics={
        "a": Series("a", [0.0, 1.0], [1.0, 2.0]),
        "b": Series("b", [0.5, 1.0], [3.0, 4.0], unit="kg"),
    })
    (path,) = r.to_csv(tmp_path)
    _, header, data = read_csv(path)
    assert header == "time_s,a,b [kg]"
    np.testing.assert_array_equal(data, [[0.0, 1.0, np.nan], [0.5, np.nan, 3.0],
                                         [1.0, 2.0, 4.0]])


def test_csv_name_clash(tmp_path):
    r = RunResult(case="c", probes={"a b": Series("x", [0.0], [1.0]),
                                    "a_b": Series("y", [0.0], [1.0])})
    with pytest.raises(ValueError, match="c_a_b.csv"):
        r.to_csv(tmp_path)
    assert os.listdir(tmp_path) == []


def test_format_1_snapshots_with_x_and_y_apart_still_read(tmp_path):
    """Format 1 stored a snapshot's positions as datasets x and y; format 2 as one (n, 2) xy."""
    r = make_result()
    path = r.write(tmp_path / "v1.h5")
    with h5py.File(path, "r+") as f:
        f.attrs["format_version"] = 1
        del f["snapshots/vertices"]
        for key in ("000000", "000001"):
            g = f[f"snapshots/{key}"]
            xy = g["xy"][()]
            del g["xy"]
            g["x"], g["y"] = xy[:, 0], xy[:, 1]
    back = RunResult.read(path)
    for old, new in zip(r.snapshots, back.snapshots):
        np.testing.assert_array_equal(new.arrays["x"], old.arrays["x"])
        np.testing.assert_array_equal(new.arrays["y"], old.arrays["y"])
