"""A results store: one HDF5 file per run, named by a hash of the run's full configuration.

``<root>/<case>/<key>.h5`` where ``key`` is the first 16 hex digits of the SHA-256 of the canonical JSON of
``{"case": ..., "parameters": <every resolved parameter>}`` (and ``"device"`` for a GPU run). The same configuration always lands in the same
file, so a sweep that is interrupted or extended finds what is done and runs only the rest; files are written
atomically (``RunResult.write``), so a killed run leaves no half file behind. The code version is not part of
the key (a report shows each run's version); delete a case's folder to recompute it with new code.

Each file has its checksum beside it (``<key>.h5.sha256``, ``sphbench.run.checksum``; older code globs
``*.h5`` and does not see it): a file whose content does not match it (a copy cut short, a disk error) is
``corrupt``, rerun by a sweep and left out of a report, which names it. A file without one (a store made by an
older version) is opened in full once, and checksummed if it reads.
``<root>/sweeps.jsonl`` holds one JSON line per sweep, an interrupted one's too (``interrupted``: true).
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

from sphbench.run import checksum
from sphbench.run.result import ResultFileError, RunResult

DONE, CORRUPT, TODO = "done", "corrupt", "todo"
SWEEP_LOG = "sweeps.jsonl"


def _canonical(value):
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"parameters: non-finite value {value!r} cannot be hashed")
        return float(repr(value))
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in sorted(value.items())}
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    return value


def config_key(case: str, parameters: dict, device: str = "cpu") -> str:
    """16 hex digits naming the configuration (case, every resolved parameter, and the device when it is not
    the CPU: a GPU run is another file, and the CPU runs' keys stay what they were; likewise twin 0, the plain
    run, keeps the key it had before twins existed)."""
    if not parameters.get("twin"):
        parameters = {k: v for k, v in parameters.items() if k != "twin"}
    config = {"case": case, "parameters": _canonical(parameters)}
    if device != "cpu":
        config["device"] = device
    text = json.dumps(config, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


class ResultStore:
    def __init__(self, root):
        self.root = Path(root)
        self.skipped: list[str] = []   # files found by the last ``summaries`` that are not (complete) results

    def path(self, case: str, parameters: dict, device: str = "cpu") -> Path:
        return self.root / case / f"{config_key(case, parameters, device)}.h5"

    def cases(self) -> list[str]:
        if not self.root.is_dir():
            return []
        return sorted(p.name for p in self.root.iterdir() if p.is_dir() and any(p.glob("*.h5")))

    @staticmethod
    def status(path) -> tuple[str, str]:
        """(``done``, ``corrupt`` or ``todo``, why) for a run's file: done only when its content is verified."""
        if not Path(path).is_file():
            return TODO, ""
        state, why = checksum.verify(path)
        return (DONE, "") if state == checksum.OK else (CORRUPT, why)

    def summaries(self, case: str) -> list[dict]:
        """Every verified run of a case (``RunResult.read_summary`` dicts), in file-name order; a file that is
        corrupt or not a result is skipped with a line in ``skipped`` naming it."""
        out = []
        self.skipped.clear()
        for path in sorted((self.root / case).glob("*.h5")):
            state, why = self.status(path)
            try:
                if state != DONE:
                    raise ResultFileError(f"{path}: corrupt: {why}")
                out.append(RunResult.read_summary(path))
            except ResultFileError as err:
                self.skipped.append(str(err))
        return out
