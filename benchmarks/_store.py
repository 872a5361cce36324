"""Run-or-load for the benchmark scripts: each finished run is its own result file, written atomically, and a
run already on disk is read back instead of recomputed, so an interrupted sweep resumes where it stopped."""

from __future__ import annotations

from pathlib import Path

from sphbench.run.result import RunResult
from sphbench.workflow.scored import run_scored


def run_or_load(case, params, path: Path, progress=None, energy_budget=False) -> RunResult:
    if path.exists():
        return RunResult.read(path)
    result, scoring_error = run_scored(case, params, path, progress=progress, energy_budget=energy_budget)
    if scoring_error:   # the run is on disk; the sweeps need its scores
        raise RuntimeError(f"{path}: written but not scored: {scoring_error}")
    return result
