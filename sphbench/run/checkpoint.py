"""Checkpoints of a running simulation, so that a long run interrupted loses at most one interval.

A checkpoint is the loop's ``LoopState`` written with h5py, field by field (numbers as attributes, arrays
and lists as datasets, the row tables and snapshots as groups): plain data, so opening a checkpoint found in
a results folder cannot run code, as unpickling could. It is written atomically (an interruption while
writing keeps the previous checkpoint) and carries a fingerprint of the scene, its scheme and the package
version; resuming another scene, or with another version of the code, is refused in one line.
A resumed run repeats exactly the steps the interrupted one would have taken (the particle re-sorting goes by
step count), so it ends with the same result as an uninterrupted run.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import h5py
import numpy as np

from sphbench.run.loop_state import LoopState
from sphbench.run.result import Snapshot, atomic_target

FORMAT = 2    # 1 was a pickle, refused (it could run code)
_NONE = "none"


class CheckpointError(ValueError):
    """A checkpoint that cannot be resumed (another scene or version, another format, unreadable)."""


def scene_fingerprint(scene) -> str:
    """SHA-256 of the scene's description, its scheme and the package version: what must match to resume."""
    from sphbench import __version__
    text = json.dumps({"scene": scene.describe(), "scheme": scene.scheme.describe(), "version": __version__},
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _write_rows(group, rows: dict) -> None:
    for name, table in rows.items():
        group.create_dataset(name, data=np.vstack(table) if table else np.empty((0, 0)))


def _read_rows(group) -> dict:
    return {name: list(np.asarray(ds[()])) for name, ds in group.items()}


def save(path, scene, loop: LoopState) -> Path:
    """Write ``loop`` atomically to ``path``."""
    with atomic_target(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["fingerprint"] = scene_fingerprint(scene)
            for fld in dataclasses.fields(LoopState):
                name, value = fld.name, getattr(loop, fld.name)
                if value is None:
                    f.attrs[name] = _NONE
                elif isinstance(value, (bool, int, float, np.integer, np.floating)):
                    f.attrs[name] = value
                elif isinstance(value, np.ndarray):
                    f.create_dataset(name, data=value)
                elif name in ("probe_rows", "diagnostic_rows"):
                    _write_rows(f.create_group(name), value)
                elif name == "snapshots":
                    group = f.create_group(name)
                    for k, snap in enumerate(value):
                        g = group.create_group(f"{k:06d}")
                        g.attrs["time"] = snap.time
                        for key, arr in snap.arrays.items():
                            g.create_dataset(key, data=arr)
                else:   # a list of numbers
                    f.create_dataset(name, data=np.asarray(value, dtype=np.float64))
    return Path(path)


def _read(f) -> LoopState:
    values = {}
    for fld in dataclasses.fields(LoopState):
        name = fld.name
        if name in f.attrs:
            value = f.attrs[name]
            value = None if isinstance(value, str) and value == _NONE else value
            values[name] = value.item() if isinstance(value, np.generic) else value
        elif name in ("probe_rows", "diagnostic_rows"):
            values[name] = _read_rows(f[name])
        elif name == "snapshots":
            values[name] = [Snapshot(float(g.attrs["time"]), {k: np.asarray(ds[()]) for k, ds in g.items()})
                            for _, g in sorted(f[name].items())]
        elif name in ("state", "ids", "budget_work"):
            values[name] = np.asarray(f[name][()])
        else:
            values[name] = [float(v) for v in f[name][()]]
    return LoopState(**values)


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
        try:
            return _read(f)
        except (KeyError, TypeError, ValueError) as err:
            raise CheckpointError(f"checkpoint {path}: incomplete ({err}); delete it to start afresh") from None
