"""Run-or-load for the benchmark scripts: each finished run is its own result file, written atomically, and a
run already on disk is read back instead of recomputed, so an interrupted sweep resumes where it stopped."""

from __future__ import annotations

from pathlib import Path

from sphbench.result import RunResult
from sphbench.runner import simulate


def run_or_load(case, params, path: Path, progress=None) -> RunResult:
    if path.exists():
        return RunResult.read(path)
    result = simulate(case.build(params), case=case.name, parameters=params, progress=progress)
    if result.stable:
        result.metrics = [m.to_dict() for m in case.score(result)]
    result.write(path)
    return result
