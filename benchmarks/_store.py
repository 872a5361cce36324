"""Run-or-load for the benchmark scripts: each finished run is its own result file, written atomically, and a
run already on disk is read back instead of recomputed, so an interrupted sweep resumes where it stopped (a
run stopped by Ctrl-C or SIGTERM says where its checkpoint is, in one line, and the script exits 128 + signal,
as the command line does)."""

from __future__ import annotations

import sys
from pathlib import Path

from sphbench.run.interrupt import Interrupted
from sphbench.run.result import RunResult
from sphbench.workflow.scored import run_scored


def run_or_load(case, params, path: Path, progress=None, energy_budget=False) -> RunResult:
    if path.exists():
        return RunResult.read(path)
    try:
        result, scoring_error = run_scored(case, params, path, progress=progress, energy_budget=energy_budget)
    except Interrupted as err:   # the step finished and is in the checkpoint: no traceback to read
        print(f"{Path(sys.argv[0]).name}: {err}", file=sys.stderr)
        raise SystemExit(err.exit_status) from None
    if scoring_error:   # the run is on disk; the sweeps need its scores
        raise RuntimeError(f"{path}: written but not scored: {scoring_error}")
    return result
