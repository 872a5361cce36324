"""An ensemble's summary file: its twins' files and each metric's judgement over them, as one JSON object.

``<folder>/<run name>_ensemble.json``, numbered (``_2``, ...) where the name exists or another run is writing it
(``sphbench.run.outputs.claim_numbered``): a summary never replaces another's. Written atomically.
"""

from __future__ import annotations

import json
from pathlib import Path

from sphbench.run.outputs import claim_numbered
from sphbench.run.result import atomic_target

SUFFIX = "_ensemble.json"


def write_summary(folder, stem: str, summary: dict) -> Path:
    """Write ``summary`` to ``folder/<stem>_ensemble.json`` (numbered if taken); returns the path written."""
    claim, _ = claim_numbered(Path(folder) / f"{stem}{SUFFIX}")
    with claim:
        with atomic_target(claim.path) as tmp:
            tmp.write_text(json.dumps(summary, indent=1, allow_nan=False) + "\n")
        return claim.path


def read_summary(path) -> dict:
    return json.loads(Path(path).read_text())
