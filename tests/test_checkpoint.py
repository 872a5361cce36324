"""Checkpoint and restart (sphbench.run.checkpoint through sphbench.run.runner.simulate): an interrupted run resumed
from its checkpoint ends exactly as an uninterrupted one."""

from pathlib import Path

import numpy as np
import pytest

import sphbench.run.runner as runner
from sphbench.workflow.scored import run_scored
import sphbench.run.steppers as steppers
from sphbench.cases import get_case
from sphbench.run.checkpoint import CheckpointError, reachable
from sphbench.core.integrate import rk4_step


# beach: the moving piston, shape snapshots instead of evenly spaced ones; soliton: resumed while its piston
# moves, late enough in the stroke that a paddle law with a memory of its calls would show it
EXTRA = {"beach": {"shape_from": 0.05, "shape_interval": 0.1},
         "soliton": {"dx": 0.1 / 6, "t_end": 0.5, "snapshots": 2}}


def _scene(case_name="hydrostatic", **overrides):
    case = get_case(case_name)
    params = case.resolve({"dx": 0.1, "t_end": 0.2, **EXTRA.get(case_name, {"snapshots": 2}), **overrides})
    return case, params, case.build(params)


class _Interrupt(Exception):
    pass


def _interrupting_step(after):
    calls = {"n": 0}

    def step(*args):
        calls["n"] += 1
        if calls["n"] > after:
            raise _Interrupt
        return rk4_step(*args)
    return step


def _interrupted_run(tmp_path, monkeypatch, scene, steps=30):
    """The checkpoint a run of ``scene`` interrupted after ``steps`` steps leaves behind."""
    path = tmp_path / "run.checkpoint"
    with monkeypatch.context() as m:
        m.setattr(steppers, "rk4_step", _interrupting_step(steps))
        with pytest.raises(_Interrupt):
            runner.simulate(scene, progress=False, checkpoint=path, checkpoint_interval=0.01)
    assert path.exists()
    return path


@pytest.mark.parametrize("case_name", ["hydrostatic", "hydrostatic2", "beach", "soliton"])
def test_resumed_run_equals_the_uninterrupted_run(tmp_path, monkeypatch, case_name):
    case, params, scene = _scene(case_name)
    whole = runner.simulate(scene, case=case.name, parameters=params, progress=False)
    path = tmp_path / "run.checkpoint"
    steps = whole.steps
    with monkeypatch.context() as m:
        m.setattr(steppers, "rk4_step", _interrupting_step(int(0.6 * steps)))
        with pytest.raises(_Interrupt):
            runner.simulate(case.build(params), case=case.name, parameters=params, progress=False,
                            checkpoint=path, checkpoint_interval=0.02)
    assert path.exists()
    resumed = runner.simulate(case.build(params), case=case.name, parameters=params, progress=False,
                              checkpoint=path, checkpoint_interval=0.02)
    # it restarted from the last checkpoint, not from zero, and lost less than one interval (+ a step)
    dt = scene.time_step()
    interrupted = int(0.6 * steps) * whole.t_reached / steps
    assert interrupted - 0.02 - 2 * dt <= resumed.solver["resumed_at"] <= interrupted + 2 * dt
    assert resumed.steps == whole.steps
    for key in ("x", "y", "u", "v", "rho", "id"):
        np.testing.assert_array_equal(resumed.final_state[key], whole.final_state[key])
    for name, series in whole.probes.items():
        np.testing.assert_array_equal(resumed.probes[name].time, series.time)
        np.testing.assert_array_equal(resumed.probes[name].values, series.values)
    np.testing.assert_array_equal(resumed.diagnostics["energy"].values, whole.diagnostics["energy"].values)
    assert [s.time for s in resumed.snapshots] == [s.time for s in whole.snapshots]


def test_checkpoint_of_another_scene_is_refused(tmp_path, monkeypatch):
    case, params, scene = _scene()
    path = _interrupted_run(tmp_path, monkeypatch, scene)
    _, _, other = _scene(cfl=0.5)
    with pytest.raises(CheckpointError, match="another scene"):
        runner.simulate(other, progress=False, checkpoint=path)


def test_unreadable_checkpoint_is_reported(tmp_path):
    path = tmp_path / "run.checkpoint"
    path.write_bytes(b"not a checkpoint")
    _, _, scene = _scene()
    with pytest.raises(CheckpointError, match="unreadable"):
        runner.simulate(scene, progress=False, checkpoint=path)


def test_run_scored_removes_its_checkpoint(tmp_path, monkeypatch):
    case = get_case("hydrostatic")
    params = case.resolve({"dx": 0.1, "t_end": 0.05})
    out = tmp_path / "h.h5"
    saved = []   # the checkpoints written on the way, each still on disk when it was saved
    real_save = runner.checkpoints.save

    def spy(path, scene, loop):
        written = real_save(path, scene, loop)
        saved.append(Path(path).is_file())
        return written

    monkeypatch.setattr(runner.checkpoints, "save", spy)
    result, _ = run_scored(case, params, out, progress=False)
    assert out.exists() and result.stable
    assert saved and all(saved)   # one was written (every t_end / 20), so its removal is what is tested
    assert not (tmp_path / "h.h5.checkpoint").exists()


class _Payload:
    """Unpickling this would create ``marker``: a pickle can run code, so a checkpoint must never be one."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


def test_a_pickled_checkpoint_is_refused_without_running_it(tmp_path):
    import pickle
    marker = tmp_path / "code_ran"
    path = tmp_path / "run.checkpoint"
    path.write_bytes(pickle.dumps({"format": 1, "payload": _Payload(marker)}))
    _, _, scene = _scene()
    with pytest.raises(CheckpointError, match="unreadable"):
        runner.simulate(scene, progress=False, checkpoint=path)
    assert not marker.exists()


def test_a_checkpoint_is_plain_hdf5_with_the_loop_state(tmp_path, monkeypatch):
    import dataclasses

    import h5py

    from sphbench.run.loop_state import LoopState
    case, params, scene = _scene()
    path = _interrupted_run(tmp_path, monkeypatch, scene)
    with h5py.File(path, "r") as f:
        stored = set(f.attrs) | set(f)
        assert f["state"].shape == (5, scene.particles.count)
        assert f.attrs["step"] > 0 and f.attrs["t"] > 0
    assert {fld.name for fld in dataclasses.fields(LoopState)} <= stored


def test_a_checkpoint_of_another_version_is_refused(tmp_path, monkeypatch):
    import sphbench
    case, params, scene = _scene()
    path = _interrupted_run(tmp_path, monkeypatch, scene)
    monkeypatch.setattr(sphbench, "__version__", "999.0")
    with pytest.raises(CheckpointError, match="another scene or version"):
        runner.simulate(case.build(params), progress=False, checkpoint=path)


def test_a_checkpoint_written_by_other_code_is_refused(tmp_path, monkeypatch):
    """Same scene, same version string, edited sources: the halves of the run would be two solvers'."""
    import sphbench.run.checkpoint as checkpoint
    case, params, scene = _scene()
    path = _interrupted_run(tmp_path, monkeypatch, scene)
    monkeypatch.setattr(checkpoint, "code_key", lambda: "0123456789abcdef")
    with pytest.raises(CheckpointError, match="written by other sphbench code .*0123456789abcdef"):
        runner.simulate(case.build(params), progress=False, checkpoint=path)


def test_a_checkpoint_that_does_not_say_its_code_is_refused(tmp_path, monkeypatch):
    import h5py
    case, params, scene = _scene()
    path = _interrupted_run(tmp_path, monkeypatch, scene)
    with h5py.File(path, "r+") as f:
        del f.attrs["code"]
    with pytest.raises(CheckpointError, match=r"other sphbench code \(sources unrecorded"):
        runner.simulate(case.build(params), progress=False, checkpoint=path)


def test_the_code_key_changes_with_the_simulating_sources_only(tmp_path):
    import shutil
    import sphbench.run.checkpoint as checkpoint
    package = tmp_path / "sphbench"
    shutil.copytree(Path(checkpoint.__file__).resolve().parent.parent, package,
                    ignore=shutil.ignore_patterns("__pycache__"))
    key = checkpoint.sources_key(package)
    assert key == checkpoint.code_key()
    for edited, changes in (("campaign/report.py", False), ("evaluation/scoring.py", False),
                            ("core/physics.py", True), ("run/steppers.py", True), ("cases/soliton.py", True),
                            ("gpu/kernels.py", True)):
        before = checkpoint.sources_key(package)
        with open(package / edited, "a") as f:
            f.write("\n# edited\n")
        assert (checkpoint.sources_key(package) != before) is changes, edited


def test_the_time_of_a_long_run_resumes_with_the_rounding_of_its_steps():
    """The loop adds its steps one by one (t += h), so after 13 042 steps of the soliton at 32 particles per
    depth (dt = 1.59e-4 s) t is 5.6e-13 s past 13 042 dt: more than the 1e-9 dt the check once allowed, which
    refused that run's checkpoint. A time no such sum reaches is still refused."""
    dt, steps = 0.0001590605717288925, 13042
    t = 0.0
    for _ in range(steps):
        t += dt
    assert t - steps * dt > 1e-9 * dt
    assert reachable(t, steps, dt, short=1)
    assert not reachable(0.5 * t, steps, dt, short=1)
    assert not reachable(t + dt, steps, dt, short=1)
    assert reachable(t - dt, steps, dt, short=1) and not reachable(t - 2.5 * dt, steps, dt, short=1)
