"""Resuming a ladder (``sphbench run --ladder``): a rung whose result file is already written is rescored, not
run again.

A rung's file is ``<ladder folder>/<run name>.h5``, numbered (``_2``, ...) where the name was taken. The first of
these that is a complete result (it reads in full) of the same case, resolved parameters, user probes, device
and sphbench version, and that no live run holds, is the rung's result: it is scored again (the case's scoring
may have changed) and its metrics are stored in it. An interrupted rung left no result file, only its
checkpoint, so it runs again under its own name and resumes from there.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from sphbench.run.outputs import notice, try_claim
from sphbench.run.result import ResultFileError, RunResult, _dumps


def _same_run(result: RunResult, case_name, params, probes, device) -> bool:
    from sphbench import __version__
    return (result.case == case_name and result.version == __version__
            and result.parameters == json.loads(_dumps(params))
            and list((result.scene.get("metadata") or {}).get("user_probes", [])) == list(probes)
            and (result.solver.get("device") or "cpu") == device)


def _candidates(path: Path):
    yield path
    k = 2
    while True:
        candidate = path.with_name(f"{path.stem}_{k}{path.suffix}")
        if not os.path.lexists(candidate):
            return
        yield candidate
        k += 1


def reuse_finished(case, params, path, probes=(), device="cpu") -> tuple[RunResult, Path] | None:
    """(the result, its path) of the rung's finished run among ``path``, ``path_2``, ..., rescored; None when
    there is none."""
    from sphbench.cases.base import MetricDeclarationError
    for candidate in _candidates(Path(path)):
        if not candidate.is_file() or candidate.is_symlink():
            continue
        claim = try_claim(candidate)
        if claim is None:   # another run is writing it (with --overwrite): not finished
            continue
        with claim:
            try:
                result = RunResult.read(candidate)
            except ResultFileError:
                continue
            if not _same_run(result, case.name, params, probes, device):
                continue
            if result.stable:
                try:
                    result.metrics = [m.to_dict() for m in case.evaluate(result)]
                except MetricDeclarationError:
                    raise
                except Exception as err:   # as a run does: a scoring that fails keeps the file's metrics
                    notice(f"{candidate}: scoring skipped: {err}")
                else:
                    RunResult.write_metrics(candidate, result.metrics)
            return result, candidate
    return None
