"""Checkpoints of a running simulation, so that a long run interrupted loses at most one interval.

A checkpoint is the loop's ``LoopState`` written with h5py, field by field (numbers as attributes, arrays
and lists as datasets, the row tables and snapshots as groups): plain data, so opening a checkpoint found in
a results folder cannot run code, as unpickling could. It is written atomically (an interruption while
writing keeps the previous checkpoint) and carries a fingerprint of the scene, its scheme and the package
version, and a hash of the sources a trajectory depends on (``code_key``); resuming another scene, or with
other code (another version, or the same version edited), is refused in one line.
A resumed run repeats exactly the steps the interrupted one would have taken (the particle re-sorting goes by
step count), so it ends with the same result as an uninterrupted run.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
from pathlib import Path

import h5py
import numpy as np

from sphbench.compiled_cache import source_key
from sphbench.run.loop_state import LoopState
from sphbench.run.result import Snapshot, atomic_target
from sphbench.run.schema import Checks

FORMAT = 2    # 1 was a pickle, refused (it could run code)
_NONE = "none"
# the subpackages a run's trajectory depends on (a scene's build, its solver, its loop); scoring and reports not
_SIMULATING = ("core", "run", "gpu", "cases")


class CheckpointError(ValueError):
    """A checkpoint that cannot be resumed (another scene or version, another format, unreadable)."""


def scene_fingerprint(scene) -> str:
    """SHA-256 of the scene's description, its scheme and the package version: what must match to resume."""
    from sphbench import __version__
    text = json.dumps({"scene": scene.describe(), "scheme": scene.scheme.describe(), "version": __version__},
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def sources_key(package: Path) -> str:
    """A hash of a package folder's simulating sources (``_SIMULATING``)."""
    return source_key(sorted(path for sub in _SIMULATING for path in (package / sub).rglob("*.py")))


@functools.lru_cache(maxsize=1)
def code_key() -> str:
    """The running package's ``sources_key``: its version names a release, not the code that runs, and a run
    resumed by edited code would be two solvers' halves. Once per process: the code that runs is what was
    imported."""
    return sources_key(Path(__file__).resolve().parent.parent)


def _write_field(f, name, value) -> None:
    """One LoopState field: numbers and None as attributes, everything else as a dataset or group that says
    what it holds (``kind``), so that reading needs no list of the record's fields."""
    if value is None:
        f.attrs[name] = _NONE
    elif isinstance(value, (bool, int, float, np.integer, np.floating)):
        f.attrs[name] = value
    elif isinstance(value, np.ndarray):
        f.create_dataset(name, data=value).attrs["kind"] = "array"
    elif isinstance(value, dict):   # name -> one row per sampling time
        group = f.create_group(name)
        group.attrs["kind"] = "rows"
        for key, table in value.items():
            group.create_dataset(key, data=np.vstack(table) if table else np.empty((0, 0)))
    elif value and isinstance(value[0], Snapshot):
        group = f.create_group(name)
        group.attrs["kind"] = "snapshots"
        for k, snap in enumerate(value):
            g = group.create_group(f"{k:06d}")
            g.attrs["time"] = snap.time
            for key, arr in snap.arrays.items():
                g.create_dataset(key, data=arr)
    else:   # a list of numbers (an empty list of snapshots reads back as the same empty list)
        f.create_dataset(name, data=np.asarray(value, dtype=np.float64)).attrs["kind"] = "numbers"


def _read_field(f, name):
    if name in f.attrs:
        value = f.attrs[name]
        if isinstance(value, str) and value == _NONE:
            return None
        return value.item() if isinstance(value, np.generic) else value
    obj = f[name]
    kind = obj.attrs["kind"]
    if kind == "array":
        return np.asarray(obj[()])
    if kind == "numbers":
        return [float(v) for v in obj[()]]
    if kind == "rows":
        return {key: list(np.asarray(ds[()])) for key, ds in obj.items()}
    if kind == "snapshots":
        return [Snapshot(float(g.attrs["time"]), {k: np.asarray(ds[()]) for k, ds in g.items()})
                for _, g in sorted(obj.items())]
    raise ValueError(f"field {name!r} of unknown kind {kind!r}")


def save(path, scene, loop: LoopState) -> Path:
    """Write ``loop`` atomically to ``path``."""
    with atomic_target(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["fingerprint"] = scene_fingerprint(scene)
            f.attrs["code"] = code_key()
            for fld in dataclasses.fields(LoopState):
                _write_field(f, fld.name, getattr(loop, fld.name))
    return Path(path)


def _read(f) -> LoopState:
    return LoopState(**{fld.name: _read_field(f, fld.name) for fld in dataclasses.fields(LoopState)})


def load(path, scene) -> LoopState | None:
    """The loop state saved at ``path`` for ``scene``, or None if there is none."""
    path = Path(path)
    if not path.exists():
        return None
    try:
        f = h5py.File(path, "r")
    except OSError as err:  # a truncated or foreign file: say so rather than start over silently
        raise CheckpointError(f"checkpoint {path}: unreadable ({err}); delete it to start afresh") from None
    with f:
        fmt = f.attrs.get("format")
        if fmt != FORMAT:
            raise CheckpointError(f"checkpoint {path}: format {fmt}, expected {FORMAT}; delete it to start afresh")
        if f.attrs.get("fingerprint") != scene_fingerprint(scene):
            raise CheckpointError(f"checkpoint {path} belongs to another scene or version of sphbench (different "
                                  "parameters or code); delete it or choose another checkpoint path")
        if f.attrs.get("code") != code_key():
            raise CheckpointError(f"checkpoint {path} was written by other sphbench code (sources "
                                  f"{f.attrs.get('code', 'unrecorded')}, these {code_key()}): resume it with the "
                                  "code that wrote it, or delete it to start afresh")
        try:
            loop = _read(f)
        except (KeyError, TypeError, ValueError) as err:
            raise CheckpointError(f"checkpoint {path}: incomplete ({err}); delete it to start afresh") from None
    return _checked(loop, scene, Checks(f"checkpoint {path}", _Refused))


class _Refused(CheckpointError):
    """A checkpoint whose fingerprint matches but whose contents the scene cannot continue from."""

    def __init__(self, message):
        super().__init__(f"{message}; delete it to start afresh")


def reachable(t: float, steps: int, dt: float, short: int) -> bool:
    """Can ``steps`` steps of dt reach the time t, ``short`` of them cut short (to land on a snapshot time, and
    the last on t_end)? The loop adds its steps one by one (t += h), so t carries each addition's rounding, at
    most half an ulp of t: steps * eps / 2 * t in all (13 042 steps of the soliton at 32 particles per depth:
    5.6e-13 s, 3.5 times 1e-9 dt). Twice that bound is allowed, on top of 1e-9 dt."""
    slack = 1e-9 * dt + steps * np.finfo(np.float64).eps * t
    return (steps - short) * dt - slack <= t <= steps * dt + slack


def _checked(loop: LoopState, scene, check: Checks) -> LoopState:
    """``loop`` if the scene can go on from it: the fingerprint says which scene a checkpoint belongs to, not
    that its contents were left as written (a time past t_end would end the run at once, "stable")."""
    n, t_end = scene.particles.count, scene.t_end
    loop.t = check.number("t", loop.t, low=0.0, high=t_end)
    for name in ("step", "outputs", "reflections", "rhs_evaluations"):
        setattr(loop, name, check.number(name, getattr(loop, name), integer=True, low=0))
    for name in ("ghosts_total", "loop_time"):
        setattr(loop, name, check.number(name, getattr(loop, name), low=0.0))
    dt = scene.time_step()
    tiny = 1e-9 * dt
    if not reachable(loop.t, loop.step, dt, len(scene.snapshot_times) + 1):
        check.fail(f"t = {loop.t:g} s is not a time {loop.step} steps of dt = {dt:g} s reach")
    loop.reflection_energy = check.number("reflection_energy", loop.reflection_energy)
    loop.next_output = check.number("next_output", loop.next_output, low=loop.t - tiny,
                                    high=loop.t + scene.output_interval + tiny)
    loop.state = check.array("state", loop.state, ndim=(2,), length=5, finite=True).astype(np.float64)
    if loop.state.shape[1] != n:
        check.fail(f"state holds {loop.state.shape[1]} particles, the scene {n}")
    ids = check.array("ids", loop.ids, length=n, integer=True)
    if not np.array_equal(np.sort(ids), np.arange(n)):
        check.fail(f"ids must be each particle index 0 ... {n - 1} once")
    loop.ids = ids.astype(np.int64)
    if loop.budget_work is not None:
        loop.budget_work = check.array("budget_work", loop.budget_work, length=3, finite=True)
    for k, time in enumerate(check.listing("pending_snapshots", loop.pending_snapshots)):
        check.number(f"pending_snapshots[{k}]", time, low=0.0, high=t_end)
    for k, snap in enumerate(check.listing("snapshots", loop.snapshots, of=Snapshot, of_name="a snapshot")):
        check.number(f"snapshots[{k}] time", snap.time, low=0.0, high=loop.t)
        for key, arr in snap.arrays.items():
            check.array(f"snapshots[{k}] {key}", arr, length=n)
    times = check.listing("output_times", loop.output_times)
    if len(times) != loop.outputs:
        check.fail(f"output_times has {len(times)} samples, outputs says {loop.outputs}")
    if times:
        check.times("output_times", times)
        check.number("the last of output_times", times[-1], low=0.0, high=loop.t)
    for table in ("probe_rows", "diagnostic_rows"):
        rows = check.mapping(table, getattr(loop, table))
        for key, samples in rows.items():
            if len(samples) != len(times):
                check.fail(f"{table} {key!r} has {len(samples)} rows for {len(times)} output_times")
            if samples and len({np.shape(r) for r in samples}) > 1:
                check.fail(f"{table} {key!r} has rows of different lengths")
    names = sorted(p.name for p in scene.probes)
    if loop.probe_rows and sorted(loop.probe_rows) != names:
        check.fail(f"probe_rows are of probes {', '.join(sorted(loop.probe_rows))}, the scene's "
                   f"{', '.join(names) or 'none'}")
    return loop
