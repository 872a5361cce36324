"""What a user sets up without writing a case: probes of their own, the dam break's geometry, runs from a TOML
file and from a result file, ParaView files and animations, the sweep's --set and --rungs."""

import csv
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from sphbench.cases import get_case
from sphbench.cli import EXIT_BAD_INPUT, main
from sphbench.run.result import RunResult
from sphbench.run.user_probes import ProbeSpecError, parse_probe

# a coarse, short dam break in another tank with other instruments: everything below reads this one run
OTHER_TANK = ["--dx", "0.1", "--t-end", "0.3", "--set", "tank_length=4", "--set", "tank_height=1.2",
              "--set", "gauge_H1=3.5", "--set", "sensor_height=0.3", "--set", "sensor_size=0.05",
              "--set", "snapshots=3"]
USER_PROBES = ["gauge:x=2", "pressure:x=0,y=0.2,size=0.05,name=left_sensor", "point:x=0.5,y=0.2"]


@pytest.fixture(scope="module")
def other_tank(tmp_path_factory):
    folder = tmp_path_factory.mktemp("other_tank")
    out = folder / "run.h5"
    args = ["run", "dambreak", *OTHER_TANK, "--no-progress", "--out", str(out)]
    for text in USER_PROBES:
        args += ["--probe", text]
    assert main(args) == 0
    return out


@pytest.mark.parametrize("text,needle", [
    ("gague:x=1", "unknown kind 'gague'"),
    ("gauge", "missing x"),
    ("point:x=1", "missing y"),
    ("point:x=a,y=1", "x must be a number, got 'a'"),
    ("gauge:x=nan", "x must be finite"),
    ("gauge:x=1,depth=2", "unknown key 'depth'"),
    ("gauge:x", "'x' is not KEY=VALUE"),
    ("pressure:x=1,y=1,size=-1", "size must be > 0"),
    ("gauge:x=1,name=1bad", "must start with a letter"),
])
def test_bad_probe_text_is_one_line_naming_it(text, needle):
    with pytest.raises(ProbeSpecError, match=needle) as err:
        parse_probe(text)
    assert repr(text) in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("text,needle", [
    ("gauge:x=99", "outside the scene's domain"),
    ("pressure:x=2,y=0.5", "lies on no wall"),
    ("pressure:x=3.22,y=1.79,size=0.1", "overhangs the wall 'right'"),
    ("gauge:x=2.5,name=H1", "already a probe"),
])
def test_probes_off_the_scene_exit_2_before_running(text, needle, capsys, tmp_path):
    code = main(["run", "dambreak", "--dx", "0.1", "--t-end", "0.01", "--probe", text, "--no-progress",
                 "--out", str(tmp_path / "x.h5")])
    err = capsys.readouterr().err.strip()
    assert code == EXIT_BAD_INPUT and needle in err and len(err.splitlines()) == 1
    assert not (tmp_path / "x.h5").exists()


def test_dambreak_geometry_is_checked_and_shown():
    case = get_case("dambreak")
    names = {p.name for p in case.parameters}
    assert {"tank_length", "tank_height", "gauge_H1", "gauge_H2", "sensor_height", "sensor_size"} <= names
    for overrides, needle in (({"column_width": 3.5}, "'column_width' must be < tank_length"),
                              ({"gauge_H1": 3.3}, "'gauge_H1' must be inside the tank"),
                              ({"sensor_height": 1.79}, "'sensor_height' must keep"),
                              ({"column_height": 1.5, "tank_height": 1.2}, "'column_height' must be < tank")):
        with pytest.raises(Exception, match=needle):
            case.resolve({"dx": 0.1, **overrides})
    # dambreak2 shares the tank parameters
    assert names - {"kernel"} <= {p.name for p in get_case("dambreak2").parameters} | names


def test_a_dam_break_in_another_tank_records_and_exports_its_probes(other_tank, tmp_path):
    result = RunResult.read(other_tank)
    assert result.scene["walls"][1]["start"] == [4.0, 0.0] and result.scene["walls"][1]["end"] == [4.0, 1.2]
    probes = {p["name"]: p for p in result.scene["probes"]}
    assert probes["P2"]["centre"] == 0.3 and probes["P2"]["diameter"] == 0.05
    assert probes["H1"]["x"] == 3.5
    assert probes["left_sensor"]["wall"] == "left" and probes["left_sensor"]["centre"] == pytest.approx(1.0)
    for name in ("gauge_x2", "left_sensor", "point_x0.5_y0.2_velocity", "point_x0.5_y0.2_pressure",
                 "point_x0.5_y0.2_density"):
        assert name in result.probes, name
    # the point sits in the column at rest: its density is water's, its pressure about hydrostatic
    rho = result.probes["point_x0.5_y0.2_density"].values
    assert np.all(np.abs(rho[:3] / 1000.0 - 1.0) < 0.01)
    assert 0.3 * 1000 * 9.81 * 0.4 < result.probes["point_x0.5_y0.2_pressure"].values[0] < 1.7 * 1000 * 9.81 * 0.4
    # the gauge at x = 2 m is dry until the front arrives
    assert result.probes["gauge_x2"].values[0] == 0.0
    # Zhou's records score his set-up only; the front is still scored
    verdicts = {m["name"]: m["passed"] for m in result.metrics}
    assert verdicts["H1_envelope_error"] is None and verdicts["P2_peak"] is None and verdicts["front_error"] is not None
    assert result.scene["metadata"]["user_probes"] == USER_PROBES
    assert main(["export", str(other_tank), "--out", str(tmp_path)]) == 0
    with open(tmp_path / "dambreak_left_sensor.csv") as fh:
        rows = [r for r in csv.reader(line for line in fh if not line.startswith("#"))]
    assert rows[0] == ["time_s", "left_sensor [Pa]"] and len(rows) - 1 == result.probes["left_sensor"].time.size


def test_snapshots_come_with_an_xdmf_file_that_meshio_reads(other_tank):
    meshio = pytest.importorskip("meshio")
    xdmf = other_tank.with_suffix(".xdmf")
    assert xdmf.is_file()   # written beside the result by `run`, as its snapshots' companion
    result = RunResult.read(other_tank)
    with meshio.xdmf.TimeSeriesReader(str(xdmf)) as reader:
        points, cells = reader.read_points_cells()
        assert reader.num_steps == len(result.snapshots) == 3
        np.testing.assert_array_equal(points[:, 0], result.snapshots[0].arrays["x"])
        np.testing.assert_array_equal(points[:, 1], result.snapshots[0].arrays["y"])
        assert cells[0].type == "vertex" and len(cells[0].data) == result.particles
        for k, snap in enumerate(result.snapshots):
            t, point_data, _ = reader.read_data(k)
            assert t == snap.time
            for name in ("u", "v", "rho", "p", "mass", "id"):
                np.testing.assert_array_equal(point_data[name], snap.arrays[name])


def test_xdmf_follows_the_schema_structure_and_points_at_real_datasets(other_tank):
    root = ET.parse(other_tank.with_suffix(".xdmf")).getroot()
    assert root.tag == "Xdmf" and root.get("Version") == "3.0"
    (domain,) = list(root)
    (series,) = list(domain)
    assert (series.tag, series.get("GridType"), series.get("CollectionType")) == ("Grid", "Collection", "Temporal")
    times = []
    with h5py.File(other_tank, "r") as f:
        for grid in series:
            assert grid.tag == "Grid" and grid.get("GridType") == "Uniform"
            tags = [c.tag for c in grid]
            assert tags[:3] == ["Time", "Topology", "Geometry"] and set(tags[3:]) == {"Attribute"}
            times.append(float(grid.find("Time").get("Value")))
            assert grid.find("Topology").get("TopologyType") == "Polyvertex"
            assert grid.find("Geometry").get("GeometryType") == "XY"
            for item in grid.iter("DataItem"):
                name, path = item.text.split(":")
                assert name == other_tank.name and item.get("Format") == "HDF"
                assert list(f[path].shape) == [int(d) for d in item.get("Dimensions").split()]
                assert int(item.get("Precision")) == f[path].dtype.itemsize
    assert times == sorted(times) and len(times) == 3


def test_an_animation_is_written(other_tank, tmp_path):
    pytest.importorskip("PIL")
    assert main(["plot", str(other_tank), "--out", str(tmp_path), "--animate", "--format", "gif",
                 "--colour", "speed"]) == 0
    gif = tmp_path / "dambreak_animation.gif"
    from PIL import Image
    with Image.open(gif) as im:
        assert im.n_frames == 3


def test_animate_without_snapshots_is_one_line(tmp_path, capsys):
    out = tmp_path / "plain.h5"
    assert main(["run", "hydrostatic", "--dx", "0.1", "--t-end", "0.01", "--no-progress", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["plot", str(out), "--animate"]) == EXIT_BAD_INPUT
    assert "has no snapshots" in capsys.readouterr().err


def test_a_run_from_a_toml_file_and_its_rerun_are_the_same_run(tmp_path, capsys):
    config = tmp_path / "tank.toml"
    config.write_text('case = "dambreak"\nscheme = "delta+visc"\nprobes = ["gauge:x=1.5"]\nout = "first.h5"\n'
                      '[parameters]\ndx = 0.1\nt_end = 0.03\ntank_length = 3.6\n')
    assert main(["run", "--config", str(config), "--no-progress"]) == 0
    first = RunResult.read(tmp_path / "first.h5")
    assert first.parameters["diffusion"] == "delta" and first.parameters["viscosity"] == 0.02
    assert first.parameters["tank_length"] == 3.6 and "gauge_x1.5" in first.probes
    # the command line overrides the file
    assert main(["run", "--config", str(config), "--set", "t_end=0.02", "--no-progress",
                 "--out", str(tmp_path / "shorter.h5")]) == 0
    assert RunResult.read(tmp_path / "shorter.h5").parameters["t_end"] == 0.02
    capsys.readouterr()
    assert main(["rerun", str(tmp_path / "first.h5"), "--no-progress", "--out", str(tmp_path / "again.h5")]) == 0
    again = RunResult.read(tmp_path / "again.h5")
    assert again.parameters == first.parameters and list(again.probes) == list(first.probes)
    for key in ("x", "y", "u", "v", "rho"):
        np.testing.assert_array_equal(again.final_state[key], first.final_state[key])
    # a rerun never replaces a file silently
    assert main(["rerun", str(tmp_path / "first.h5"), "--no-progress", "--out", str(tmp_path / "again.h5")]) \
        == EXIT_BAD_INPUT


def test_rerun_says_when_the_version_differs(tmp_path, capsys):
    out = tmp_path / "old.h5"
    assert main(["run", "hydrostatic", "--dx", "0.1", "--t-end", "0.01", "--no-progress", "--out", str(out)]) == 0
    with h5py.File(out, "r+") as f:
        f.attrs["version"] = "0.0.1"
    capsys.readouterr()
    assert main(["rerun", str(out), "--no-progress", "--out", str(tmp_path / "new.h5")]) == 0
    assert "was made by sphbench 0.0.1" in capsys.readouterr().err


@pytest.mark.parametrize("text,needle", [
    ("case = ", "not valid TOML"),
    ('case = "dambreak"\ncolour = 1\n', "unknown key 'colour'"),
    ("[parameters]\ndx = 0.1\n", "'case' must be given"),
    ('case = "dambreak"\nprobes = "gauge:x=1"\n', "'probes' must be a list"),
    ('case = "dambreak"\n[parameters]\ndx = [1, 2]\n', "parameter 'dx' must be a number"),
    ('case = "dambreak"\nscheme = "rusanov+xsph"\n', "unknown token 'xsph'"),
    ('case = "dambreak"\n[parameters]\ndx = -1.0\n', "'dx' must be"),
])
def test_bad_config_files_are_one_line(text, needle, tmp_path, capsys):
    config = tmp_path / "bad.toml"
    config.write_text(text)
    assert main(["run", "--config", str(config), "--no-progress"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1


def test_run_needs_a_case_or_a_config(capsys):
    assert main(["run"]) == EXIT_BAD_INPUT
    assert "give a case" in capsys.readouterr().err


def test_sweep_takes_set_and_rungs_like_run(tmp_path, capsys):
    store = str(tmp_path / "store")
    assert main(["sweep", "hydrostatic", "--set", "t_end=0.3", "--rungs", "2", "--dry-run",
                 "--results", store]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 2 and all("'t_end': '0.3'" in line for line in lines)
    assert main(["sweep", "hydrostatic", "--rungs", "5", "--dry-run", "--results", store]) == EXIT_BAD_INPUT
    assert "--rungs must be an integer in [1, 3]" in capsys.readouterr().err
    assert main(["sweep", "hydrostatic", "--t-end", "0.2", "--dry-run", "--results", store]) == 0
    assert all("'t_end': 0.2" in line for line in capsys.readouterr().out.strip().splitlines())


def test_a_result_written_before_a_parameter_existed_scores_with_its_default(other_tank, tmp_path):
    result = RunResult.read(other_tank)
    case = get_case("dambreak")
    result.parameters = {k: v for k, v in result.parameters.items()
                         if k not in ("tank_length", "tank_height", "gauge_H1", "gauge_H2", "sensor_height",
                                      "sensor_size")}
    names = [m.name for m in case.evaluate(result)]
    assert result.parameters["tank_length"] == 3.22 and "H1_error" in names


def _read_at_start(scene, names):
    """The named probes' readings on the scene's initial state (what a run records at t = 0)."""
    from sphbench.core.solver import Solver
    from sphbench.run.probes import ProbeContext
    solver = Solver(scene)
    p = scene.particles
    state = np.stack((p.x, p.y, p.u, p.v, p.rho)).astype(np.float64)
    ctx = ProbeContext.of(0.0, state, solver.neighbourhood(0.0, state), solver)
    return {probe.name: float(probe.evaluate(ctx)[0]) for probe in scene.probes if probe.name in names}


@pytest.mark.parametrize("overrides", ({}, {"depth": 0.3, "width": 0.3, "dx": 0.02}))
def test_a_user_gauge_reads_a_resting_column_from_the_floor_not_from_the_domain_bottom(overrides):
    from sphbench.run.user_probes import add_user_probes
    case = get_case("hydrostatic")
    params = case.resolve({**case.ladder("ci")[0], **overrides})
    scene = case.build(params)
    depth = float(scene.particles.y.max() + 0.5 * params["dx"])
    assert depth == pytest.approx(params["depth"])
    x = next(p.x for p in scene.probes if p.name == "surface")
    add_user_probes(scene, [f"gauge:x={x:g},name=mine"])
    mine = next(p for p in scene.probes if p.name == "mine")
    assert mine.y_bottom == 0.0 and mine.y_top == scene.domain[3]   # the floor, and no lid over an open tank
    read = _read_at_start(scene, ("mine", "surface"))
    # the case's own gauge reads the top of the water; the user's wire its wetted length, from the floor
    assert read["mine"] == pytest.approx(depth, abs=0.01 * params["dx"])
    assert abs(read["mine"] - depth) <= abs(read["surface"] - depth) + 0.01 * params["dx"]
    # the line the user gauge had before (from the domain's bottom, through the floor's ghosts) reads high
    mine.y_bottom = scene.domain[2]
    assert _read_at_start(scene, ("mine",))["mine"] > depth + 0.5 * params["dx"]


def test_a_user_gauge_over_the_beach_slope_reads_the_depth_above_the_slope():
    from sphbench.cases.beach import RISE, SLOPE, TOE
    from sphbench.run.user_probes import add_user_probes
    case = get_case("beach")
    params = case.resolve(case.ladder("ci")[0])
    scene = case.build(params)
    x = TOE + 0.5 * (params["depth"] - 0.2) / SLOPE   # over the slope, where the slope is 0.1 m under water
    floor = (x - TOE) * SLOPE
    assert floor < RISE
    add_user_probes(scene, [f"gauge:x={x:g},name=slope_gauge"])
    gauge = next(p for p in scene.probes if p.name == "slope_gauge")
    assert gauge.y_bottom == pytest.approx((gauge.x - TOE) * SLOPE, abs=1e-12)
    read = _read_at_start(scene, ("slope_gauge",))["slope_gauge"]
    # the water the particles hold on the line: the lattice leaves a staircase over the slope (its lowest
    # particles up to a spacing above the floor), which the gauge reads as it is
    dx, p = params["dx"], scene.particles
    column = p.y[np.abs(p.x - gauge.x) < 0.5 * dx]
    held = column.max() - column.min() + dx
    assert held < params["depth"] - floor - 0.5 * dx
    assert read == pytest.approx(held, abs=0.25 * dx)
    gauge.y_bottom = scene.domain[2]   # the line from the domain's bottom crosses the slope and its ghosts
    assert _read_at_start(scene, ("slope_gauge",))["slope_gauge"] > held + dx


@pytest.mark.parametrize("text,needle", [
    ("gauge:x=0.5,x=0.6", "x is given twice ('0.5' and '0.6')"),
    ("gauge:x=1,name=" + "a" * 5000, "the name is 5000 characters long; at most 64"),
    ("point:x=1,y=1,name=a/b", "must start with a letter and hold only"),
])
def test_probe_text_keys_once_and_names_short_and_plain(text, needle):
    with pytest.raises(ProbeSpecError, match=needle.replace("(", r"\(").replace(")", r"\)")) as err:
        parse_probe(text)
    assert "\n" not in str(err.value)


def test_a_far_gauge_is_refused_for_the_domain_not_for_its_generated_name(capsys, tmp_path):
    assert parse_probe("gauge:x=1e9").name == "gauge_x1e09"
    code = main(["run", "dambreak", "--dx", "0.1", "--t-end", "0.01", "--probe", "gauge:x=1e9", "--no-progress",
                 "--out", str(tmp_path / "x.h5")])
    err = capsys.readouterr().err.strip()
    assert code == EXIT_BAD_INPUT and "x = 1e+09 m is outside the scene's domain x in [-0.2, 3.42]" in err
    assert len(err.splitlines()) == 1


def test_probe_interval_samples_built_in_and_user_probes_and_refuses_coarser_than_the_scoring(capsys, tmp_path):
    out = tmp_path / "fine.h5"
    # a step of 0.5 ms (a run samples at most once a step)
    assert main(["run", "dambreak", "--dx", "0.1", "--t-end", "0.02", "--set", "dt=0.0005",
                 "--set", "probe_interval=0.001", "--probe", "gauge:x=0.6", "--no-progress", "--out", str(out)]) == 0
    result = RunResult.read(out)
    for name in ("H1", "P2", "front", "gauge_x0.6"):
        np.testing.assert_allclose(np.diff(result.probes[name].time), 0.001, rtol=1e-6, err_msg=name)
    assert result.diagnostics["energy"].time.size == result.probes["H1"].time.size == 21
    assert result.scene["output_interval"] == 0.001
    capsys.readouterr()
    code = main(["run", "dambreak", "--dx", "0.1", "--t-end", "0.02", "--set", "probe_interval=0.01",
                 "--no-progress", "--out", str(tmp_path / "coarse.h5")])
    err = capsys.readouterr().err.strip()
    assert code == EXIT_BAD_INPUT and len(err.splitlines()) == 1
    assert "'probe_interval' must be <= 0.005 s, the case's own sampling, which its scoring reads" in err
    assert get_case("hydrostatic").resolve({"probe_interval": 0.0})["probe_interval"] == 0.0   # 0: the case's own


def test_every_case_takes_a_probe_interval_no_coarser_than_its_own():
    from sphbench.cases import CASES
    for name, case in CASES.items():
        params = case.resolve(case.ladder("ci")[0])
        own = case.own_probe_interval(params)
        assert case.build(case.resolve({**case.ladder("ci")[0], "probe_interval": own / 2})).output_interval == \
            pytest.approx(own / 2), name
        with pytest.raises(Exception, match="'probe_interval' must be <= "):
            case.resolve({**case.ladder("ci")[0], "probe_interval": own * 2})
    beach = get_case("beach")   # its own interval is its output_interval
    assert beach.own_probe_interval(beach.resolve({"output_interval": 0.004})) == 0.004


def test_a_gauge_in_a_scene_without_walls_spans_the_domain():
    from sphbench.run.user_probes import add_user_probes
    case = get_case("jet")
    scene = case.build(case.resolve({"dx": 0.2, "layout": "double_symmetric", "Lx": 7.0}))
    assert not scene.walls
    add_user_probes(scene, ["gauge:x=1,name=across"])
    gauge = next(p for p in scene.probes if p.name == "across")
    assert (gauge.y_bottom, gauge.y_top) == (scene.domain[2], scene.domain[3])
