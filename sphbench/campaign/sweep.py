"""Sweeps: the cross product of a ladder's resolutions, scheme variants and case parameters, run into a store.

Every run is a job ``(case name, overrides)``; its result file's name is the hash of its resolved parameters
(:mod:`sphbench.campaign.store`), so a job already in the store is skipped and an interrupted sweep resumes. Jobs go
through the ``concurrent.futures`` interface: inline for one job at a time, a local process pool for
``jobs > 1``, or a Dask distributed cluster's executor when a scheduler address is given.

Scheme variants are written as ``+``-joined tokens (``sphbench.core.scheme``), e.g. ``rusanov``, ``delta+visc``,
``wendland+rusanov+visc=0.05``. What a variant does not name keeps the
case's default; what a ladder rung sets itself (the jet's paper ladder carries its own variants) wins over
both a variant and ``--param``.
"""

from __future__ import annotations

import itertools
import json
import multiprocessing
import os
import signal
import time
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from sphbench.cases.base import CaseError
from sphbench.campaign.store import CORRUPT, DONE, SWEEP_LOG, ResultStore
from sphbench.core.scheme import Scheme
from sphbench.run.interrupt import Terminated
from sphbench.run.schema import Checks, StoreFileError, read_json_lines
from sphbench.evaluation.scoring import metric_verdict

def parse_param(text: str) -> tuple[str, list[str]]:
    """``key=v1,v2,...`` -> (key, [values as text])."""
    key, sep, values = text.partition("=")
    if not sep or not key.strip() or not values.strip():
        raise CaseError(f"--param {text!r}: expected KEY=V1,V2,...")
    return key.strip(), [v.strip() for v in values.split(",") if v.strip()]


NO_LADDER = "none"


@dataclass(frozen=True)
class Job:
    case: str
    overrides: dict
    parameters: dict   # resolved
    path: Path


class Plan(list):
    """A sweep's jobs; ``duplicates``: (variant, [earlier variants]) for each scheme variant all of whose runs
    are earlier variants' (on the dam break ``rusanov+visc`` is ``rusanov``: the case's viscosity is already
    0.02), run once."""

    def __init__(self, jobs=(), duplicates=()):
        super().__init__(jobs)
        self.duplicates = list(duplicates)


def plan(case, store: ResultStore, ladder="ci", schemes=(), params=(), fixed=None, rungs=None,
         device="cpu") -> list[Job]:
    """Every job of the sweep (validated before anything runs), rungs x schemes x parameter values.

    ``fixed`` holds parameters every run shares (``--set``); ``rungs`` keeps the ladder's first rungs only;
    ``device`` (cpu or cuda) is part of a GPU run's store key.
    ``ladder="none"``: no ladder, one rung that sets nothing, so that ``params`` (``--param dx=...``) choose
    the resolutions (a case whose ladder skips the resolution this machine can afford).
    """
    ladder_rungs = [{}] if ladder == NO_LADDER else case.ladder(ladder)
    if rungs is not None:
        if not 1 <= rungs <= len(ladder_rungs):
            raise CaseError(f"--rungs must be an integer in [1, {len(ladder_rungs)}] for {case.name}'s "
                            f"{ladder!r} ladder, got {rungs}")
        ladder_rungs = ladder_rungs[:rungs]
    fixed = dict(fixed or {})
    names = list(schemes) or [""]
    variants = {name: Scheme.variant_overrides(name) for name in names if name} or {"": {}}
    axes = [parse_param(p) for p in params]
    case.checked_values(fixed)   # a rung that sets the same parameter replaces it, but a bad value is refused
    for key, values in axes:
        for value in values:
            case.checked_values({key: value})
    jobs, owner = [], {}   # owner: store path -> the variant whose job it is
    kept, same_as = set(), {}   # variants with a job of their own; variant -> the variants it repeated
    for rung, name, *values in itertools.product(ladder_rungs, variants, *[v for _, v in axes]):
        overrides = {**fixed, **variants[name], **{k: v for (k, _), v in zip(axes, values)}, **rung}
        resolved = case.resolve(overrides)
        path = store.path(case.name, resolved, device)
        if path in owner:   # the same run again: a parameter the rung also sets, or a variant of no effect
            if owner[path] != name:
                same_as.setdefault(name, set()).add(owner[path])
            continue
        owner[path] = name
        kept.add(name)
        jobs.append(Job(case.name, overrides, resolved, path))
    duplicates = [(name, sorted(same_as[name], key=names.index)) for name in variants
                  if name in same_as and name not in kept]
    return Plan(jobs, duplicates)


def run_job(case_name: str, overrides: dict, path: str, device: str = "cpu") -> dict:
    """Run, score and write one job, and its checksum (a top-level function: it travels to worker processes
    and Dask). The job's file is claimed first (``sphbench.run.outputs``): a job that another sweep is running,
    or has finished meanwhile, is not run twice (``busy``: why)."""
    from sphbench.cases import get_case
    from sphbench.run import checksum, outputs
    from sphbench.workflow.scored import run_scored
    case = get_case(case_name)
    path = Path(path)
    outputs.remove_stale(path.parent)
    claim = outputs.try_claim(path)
    if claim is None:
        return {"path": str(path), "busy": "being run by another sweep"}
    with claim:
        if ResultStore.status(path)[0] == DONE:
            return {"path": str(path), "busy": "finished by another sweep meanwhile"}
        checksum.sidecar(path).unlink(missing_ok=True)   # a corrupt file's: it is rerun
        result, scoring_error = run_scored(case, case.resolve(overrides), path, progress=False, device=device)
        checksum.record(path)
    return {"path": str(path), "stable": result.stable, "wall_time_s": result.wall_time_s,
            "setup_time_s": result.setup_time_s, "compile_time_s": result.compile_time_s,
            "loop_time_s": result.loop_time_s,
            "particles": result.particles, "steps": result.steps, "scoring_error": scoring_error,
            "failed": [m["name"] for m in result.metrics if metric_verdict(m) == "fail"],
            "indeterminate": [m["name"] for m in result.metrics if metric_verdict(m) == "indeterminate"],
            "reported": [m["name"] for m in result.metrics if metric_verdict(m) == "reported"]}


def _executor(jobs: int, scheduler: str | None) -> tuple[Executor | None, object]:
    if scheduler:
        try:
            from dask.distributed import Client
        except ImportError:
            raise CaseError("--scheduler needs dask.distributed: pip install 'sphbench[cluster]'") from None
        from sphbench.user_paths import CONNECT_TIMEOUT_S
        try:   # distributed's own default waits 30 s for an address that does not answer
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as err:
            raise CaseError(f"--scheduler {scheduler}: {str(err).splitlines()[0] if str(err) else type(err).__name__}"
                            ) from None
        return client.get_executor(), client
    if jobs > 1:
        import multiprocessing
        return ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn")), None
    return None, None


def run_sweep(jobs: list[Job], *, workers: int = 1, scheduler: str | None = None, executor: Executor | None = None,
              log=print, device: str = "cpu") -> dict:
    """Run the jobs whose file is not in the store, or is corrupt; returns counts and timing, and appends them
    to the store's log, also when the sweep is interrupted (``interrupted``: true, ``ran``: the runs
    finished)."""
    from sphbench.run.interrupt import sigterm_raises
    states = {j.path: ResultStore.status(j.path) for j in jobs}
    todo = [j for j in jobs if states[j.path][0] != DONE]
    corrupt = [j for j in todo if states[j.path][0] == CORRUPT]
    start = time.time()
    log(f"{len(jobs)} runs, {len(jobs) - len(todo)} already in the store, {len(todo)} to run"
        + (f" ({len(corrupt)} corrupt, rerun)" if corrupt else ""))
    for job in corrupt:
        log(f"  corrupt: {job.path}: {states[job.path][1]}")
    finished, interrupted = [], True
    try:
        with sigterm_raises():
            _run_jobs(todo, workers, scheduler, executor, log, device, finished)
        interrupted = False
    finally:
        summary = {"case": jobs[0].case if jobs else None, "runs": len(jobs), "ran": len(finished),
                   "skipped": len(jobs) - len(todo),
                   "started": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(start)),
                   "wall_time_s": time.time() - start, "workers": workers, "scheduler": scheduler}
        if interrupted:
            summary["interrupted"] = True
        if jobs:
            _append_log(jobs[0].path.parent.parent, summary)
    return summary


def _run_jobs(todo, workers, scheduler, executor, log, device, finished: list) -> None:
    """Run the jobs inline or on the executor, appending each one run to ``finished`` (which the caller reads
    when interrupted too)."""
    owned, client = (None, None) if executor is not None else _executor(workers, scheduler)
    pool = executor or owned
    try:
        if pool is None:
            outcomes = ((job, run_job(job.case, job.overrides, str(job.path), device)) for job in todo)
        else:
            futures = {pool.submit(run_job, job.case, job.overrides, str(job.path), device): job for job in todo}
            outcomes = ((futures[f], f.result()) for f in as_completed(futures))
        for k, (job, outcome) in enumerate(outcomes, 1):
            if not outcome.get("busy"):
                finished.append(job)
            _log_outcome(job, outcome, k, len(todo), log)
    except Terminated:
        # SIGTERM to this process alone (a scheduler's kill, not a terminal's Ctrl-C, which reaches every
        # worker): pass it on, so that each worker's run stops after its step with its checkpoint instead of
        # this process waiting for runs of hours to end
        if isinstance(owned, ProcessPoolExecutor):
            for worker in multiprocessing.active_children():
                os.kill(worker.pid, signal.SIGTERM)
        raise
    finally:
        if isinstance(owned, ProcessPoolExecutor):   # an interrupted sweep drops the runs not yet started
            owned.shutdown(wait=True, cancel_futures=True)
        elif owned is not None:
            owned.shutdown(wait=True)
        if client is not None:
            client.close()


def _log_outcome(job, outcome, done, total, log) -> None:
    if outcome.get("busy"):
        log(f"[{done}/{total}] {job.case} {_describe(job.overrides)}: not run, {outcome['busy']}")
        return
    status = "stable" if outcome["stable"] else "UNSTABLE"
    failed = f", failed: {', '.join(outcome['failed'])}" if outcome["failed"] else ""
    if outcome.get("indeterminate"):   # a chaotic metric's one run: judged on an ensemble only
        failed += f", indeterminate (one run of a chaotic metric): {', '.join(outcome['indeterminate'])}"
    if outcome.get("reported"):
        failed += f", reported (no bar): {len(outcome['reported'])}"
    if outcome["scoring_error"]:
        failed += f", not scored: {outcome['scoring_error']}"
    log(f"[{done}/{total}] {job.case} {_describe(job.overrides)}: {outcome['particles']} particles, "
        f"{outcome['steps']} steps, setup {outcome['setup_time_s']:.1f} s, compile "
        f"{outcome['compile_time_s']:.1f} s, loop {outcome['loop_time_s']:.1f} s, {status}{failed}")


def _append_log(root: Path, summary: dict) -> None:
    from sphbench.run.result import machine_info
    # one line per sweep, written with one call: appending cannot corrupt earlier lines
    line = json.dumps({**summary, "machine": machine_info()}) + "\n"
    with open(root / SWEEP_LOG, "a", encoding="utf-8") as fh:
        fh.write(line)


def read_sweep_log(root) -> list[dict]:
    """The sweeps logged in ``<root>/sweeps.jsonl`` (none without one), each checked for what a report shows of
    it; a last line cut short by an interrupted append is skipped with a warning, another bad line is
    StoreFileError naming the file and the line."""
    path = Path(root) / "sweeps.jsonl"
    if not path.is_file():
        return []
    rows = []
    for k, row in read_json_lines(path):
        check = Checks(f"{path} line {k}", StoreFileError)
        check.mapping("the sweep", row)
        for key, integer in (("runs", True), ("ran", True), ("skipped", True), ("wall_time_s", False)):
            if key not in row:
                check.fail(f"has no {key!r}")
            check.number(repr(key), row[key], integer=integer, low=0)
        if row.get("case") is not None:
            check.text("'case'", row["case"])
        check.text("'started'", row.get("started", ""))
        check.mapping("'machine'", row.get("machine", {}))
        rows.append(row)
    return rows


def _describe(overrides: dict) -> str:
    return " ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in sorted(overrides.items()))
