"""Checkpoints of a running simulation, so that a long run interrupted loses at most one interval.

A checkpoint holds everything the time loop carries from one step to the next (state, particle order and
masses, phase, time, step counter, the probe and diagnostic rows recorded so far, the snapshots, the energy
budget's work, the monitor's counters), pickled and written atomically: an interruption while writing keeps
the previous checkpoint. It also holds a fingerprint of the scene; resuming a different scene is refused.
A resumed run repeats exactly the steps the interrupted one would have taken (the particle re-sorting goes by
step count), so it ends with the same result as an uninterrupted run.
"""

from __future__ import annotations

import hashlib
import json
import pickle
from pathlib import Path

from .result import atomic_target

FORMAT = 1


class CheckpointError(ValueError):
    """A checkpoint that cannot be resumed (another scene, another format, unreadable)."""


def scene_fingerprint(scene) -> str:
    """SHA-256 of the scene's description and scheme: what must match to resume."""
    text = json.dumps({"scene": scene.describe(), "scheme": scene.scheme.describe()}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def save(path, scene, payload: dict) -> Path:
    """Write ``payload`` (the loop's carried values) atomically to ``path``."""
    data = {"format": FORMAT, "fingerprint": scene_fingerprint(scene), "payload": payload}
    with atomic_target(path) as tmp:
        with open(tmp, "wb") as fh:
            pickle.dump(data, fh, protocol=pickle.HIGHEST_PROTOCOL)
    return Path(path)


def load(path, scene) -> dict | None:
    """The payload of the checkpoint at ``path`` for ``scene``, or None if there is none."""
    path = Path(path)
    if not path.exists():
        return None
    try:
        with open(path, "rb") as fh:
            data = pickle.load(fh)
    except Exception as err:  # a truncated or foreign file: say so rather than start over silently
        raise CheckpointError(f"checkpoint {path}: unreadable ({err}); delete it to start afresh") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise CheckpointError(f"checkpoint {path}: format {data.get('format') if isinstance(data, dict) else '?'}, "
                              f"expected {FORMAT}")
    if data["fingerprint"] != scene_fingerprint(scene):
        raise CheckpointError(f"checkpoint {path} belongs to another scene (different parameters); delete it or "
                              "choose another checkpoint path")
    return data["payload"]
