"""The Python interface: what the command line does, as functions that return results instead of printing them
(``sphbench.cli`` prints what these return, so the two cannot drift apart)::

    import sphbench
    run = sphbench.run_case("hydrostatic", {"dx": 0.1, "t_end": 0.2}, scheme="delta", out="h.h5")
    run.verdicts["pressure_error"]              # "pass", "fail", "reported" or "indeterminate"
    t, force = run.probe("left_wall_force")     # numpy arrays

Bad input raises the exception whose one line the command line prints (``UsageError``, ``CaseError``, ...:
``input_errors()`` lists their types). Notices (a file name taken, a run resumed from its checkpoint) go to
stderr, as on the command line. Nothing heavy is imported until a function is called.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path

from sphbench.usage import UsageError

__all__ = ["Ensemble", "Ladder", "Run", "UsageError", "case_inputs", "describe_case", "get_case", "input_errors",
           "list_cases", "plan_sweep", "read_result", "rerun", "run_case", "run_ensemble", "run_ladder", "score_external",
           "score_result", "sweep"]


def _notice(text: str) -> None:
    print(f"sphbench: {text}", file=sys.stderr)


def input_errors() -> tuple:
    """Every exception type that means bad input (the command line prints its one line and exits 2)."""
    from sphbench.cases.base import CaseError
    from sphbench.core.scene import SceneError
    from sphbench.gpu.backend import DeviceUnavailable
    from sphbench.run.checkpoint import CheckpointError
    from sphbench.run.user_probes import ProbeSpecError
    from sphbench.evaluation.user_reference import UserReferenceError
    return (UsageError, CaseError, SceneError, CheckpointError, ProbeSpecError, DeviceUnavailable,
            UserReferenceError)


# ------------------------------------------------------------------------------------------------- cases


def list_cases() -> dict:
    """Case name -> one-line summary."""
    from sphbench.cases import CASES
    return {name: CASES[name].summary for name in sorted(CASES)}


def get_case(name):
    """The case object (``sphbench.cases.base.Case``); CaseError naming the known cases."""
    from sphbench.cases import get_case as lookup
    return lookup(name)


def describe_case(case, params=None) -> dict:
    """A case's parameters, ladders and metrics; each metric's ``tolerance`` is its bar at ``params`` (the
    defaults where not given), and ``composite`` says whether that bar depends on the parameters."""
    case = _case(case)
    resolved = case.resolve(params or {})
    info = case.describe()
    info["parameters_used"] = dict(params or {})
    info["metrics"] = [{**spec.describe(resolved), "composite": callable(spec.tolerance)} for spec in case.metrics]
    return info


def case_inputs(case, params=None) -> list:
    """What the case's scoring reads from a run at ``params`` (``InputSpec`` records)."""
    case = _case(case)
    return case.inputs(case.resolve(params or {}))


def _case(case):
    return get_case(case) if isinstance(case, str) else case


def overrides_with_scheme(params=None, scheme=None) -> dict:
    """``params`` over what the scheme variant (``"delta+visc"``, ``sphbench.core.scheme``) sets: a parameter
    given explicitly wins, as in a run configuration."""
    params = dict(params or {})
    if not scheme:
        return params
    from sphbench.core.scheme import Scheme
    return {**Scheme.variant_overrides(scheme), **params}


# -------------------------------------------------------------------------------------------------- runs


@dataclass
class Run:
    """One run (or a result file scored again): the result as written, its verdicts, its series by name."""

    case: str
    parameters: dict
    path: Path
    result: object = field(repr=False)   # sphbench.run.result.RunResult
    scoring_error: str = ""       # why a stable run could not be scored ("" when it was)
    xdmf: Path | None = None      # the snapshots' time series for ParaView, where there are snapshots

    @property
    def stable(self) -> bool:
        return self.result.stable

    @property
    def metrics(self) -> list[dict]:
        """``Metric.to_dict()`` rows: name, value, reference, error, tolerance, verdict, unit, source."""
        return self.result.metrics

    @property
    def verdicts(self) -> dict:
        """Metric name -> "pass", "fail", "reported", or "indeterminate" (a chaotic metric: one run is no
        verdict; ``run_ensemble`` judges it)."""
        from sphbench.evaluation.scoring import metric_verdict
        return {m["name"]: metric_verdict(m) for m in self.metrics}

    @property
    def failed(self) -> bool:
        """Whether a barred metric failed (a reported one never does)."""
        return "fail" in self.verdicts.values()

    def metric(self, name) -> dict:
        for m in self.metrics:
            if m["name"] == name:
                return m
        raise UsageError(f"{self.path}: no metric {name!r}; the run has: "
                         f"{', '.join(m['name'] for m in self.metrics) or 'none (not scored)'}")

    @property
    def scene(self) -> dict:
        """The scene as described in the result file (geometry, probes, particles, scheme)."""
        return self.result.scene

    @property
    def probes(self) -> dict:
        """Probe name -> ``Series`` (``time``, ``values``, ``columns``, ``unit``)."""
        return self.result.probes

    def probe(self, name):
        """(time [s], values) of a probe as numpy arrays; values is (n,) or (n, k) for k columns."""
        return self._series(self.result.probes, "probe", name)

    def diagnostic(self, name):
        """(time [s], values) of a diagnostic series (energy, momentum, ...) as numpy arrays."""
        return self._series(self.result.diagnostics, "diagnostic", name)

    def _series(self, table, kind, name):
        if name not in table:
            raise UsageError(f"{self.path}: no {kind} {name!r}; known: {', '.join(sorted(table)) or 'none'}")
        return table[name].time, table[name].values

    def summary(self) -> dict:
        """What ``sphbench run --json`` prints."""
        r = self.result
        return {"case": self.case, "parameters": self.parameters, "particles": r.particles, "ghosts": r.ghosts_mean,
                "steps": r.steps, "rhs_evaluations": r.rhs_evaluations, "setup_time_s": r.setup_time_s,
                "compile_time_s": r.compile_time_s, "loop_time_s": r.loop_time_s, "stable": r.stable,
                "diagnosis": r.diagnosis, "metrics": r.metrics, "output": str(self.path)}


def run_name(case, params) -> str:
    """A run's file stem from every parameter that differs from the case's default (``jet_alpha-70_dx-0.05``),
    so runs of other parameters never share a name."""
    from sphbench.evaluation.ladder import rung_tag
    changed = {p.name: params[p.name] for p in case.parameters if params[p.name] != p.default}
    return f"{case.name}_{rung_tag(changed)}"


def _check_writable(path: Path) -> Path:
    """A folder there, a read-only folder, a name too long for the file system: said before the run."""
    from sphbench.user_paths import writable_file
    return writable_file("--out", path)


def _check_sizes(case, overrides_list) -> None:
    """Each run of a sweep or ladder fits in memory: refused before the first starts, not when its turn comes
    (each run announces its own size when it starts)."""
    from sphbench.workflow.estimate import check_run_size
    for overrides in overrides_list:
        check_run_size(case, case.resolve(overrides), announce=False)


def check_probes(texts) -> None:
    """Bad probe text fails before anything runs (the probes are placed on the scene when it is built)."""
    from sphbench.run.user_probes import parse_probe
    for text in texts:
        parse_probe(text)


def run_case(case, params=None, *, scheme=None, probes=(), out=None, overwrite=False, progress=False,
        device="cpu", references=(), ensemble=None):
    """Run a case and score it; the result file is ``out`` or ``results/<name>.h5`` (named by the parameters
    that differ from the defaults, numbered when the name exists or another run is writing it; an ``out`` that
    another run is writing is refused, one that exists unless ``overwrite`` and it is a sphbench result).

    ``params``: the case's parameters (values, or text as ``--set`` gives them); ``scheme``: a variant string
    (``"delta+visc"``), below ``params``; ``probes``: probe texts (``"gauge:x=2.5"``), recorded, not scored;
    ``progress``: a progress bar on stderr (None: when stderr is a terminal); ``references``: measured series
    of probes (``"P2=tank.csv@shift=0.01"`` or ``user_reference.Reference``), scored beside the case's metrics.
    An interrupted run's checkpoint beside ``out`` is resumed.

    ``ensemble``: K round-off twins of the run instead (``run_ensemble``; ``out`` is then their folder), and the
    ``Ensemble`` is returned."""
    if ensemble is not None:
        return run_ensemble(case, params, ensemble, scheme=scheme, probes=probes, out=out, progress=progress,
                            device=device, references=references)
    from sphbench.evaluation.user_reference import references_of
    case = _case(case)
    overrides = overrides_with_scheme(params, scheme)
    check_probes(probes)
    references = references_of(references)
    resolved = case.resolve(overrides)
    if out is None:
        return _run_to(case, resolved, Path("results") / f"{run_name(case, resolved)}.h5", True, False, probes,
                       progress, device, references)
    return _run_to(case, resolved, Path(out), False, overwrite, probes, progress, device, references)


def _run_to(case, resolved, path, numbered, overwrite, probes, progress, device, references=()) -> Run:
    """Run to ``path``, claimed first (``sphbench.run.outputs``) and held until the result is written: a
    concurrent run to a ``numbered`` name takes the next number, to another path is refused."""
    from sphbench.run.outputs import OutputError, claim_output
    from sphbench.workflow.scored import run_scored
    path = _check_writable(path)   # first: exists() fails on a name too long for the file system
    try:
        claim, notice = claim_output(path, numbered=numbered, overwrite=overwrite)
    except OutputError as err:
        raise UsageError(str(err)) from None
    with claim:
        path = claim.path
        result, scoring_error = run_scored(case, resolved, path, progress=progress, user_probes=tuple(probes),
                                           device=device, references=references,
                                           announce=(lambda: _notice(notice)) if notice else None)
        companion = None
        if result.snapshots:   # the snapshots as a time series ParaView opens
            from sphbench.run.xdmf import write_xdmf
            companion = write_xdmf(path)
    return Run(case.name, resolved, path, result, scoring_error, companion)


def read_result(path):
    """A result file (``RunResult``) checked against its layout and its case (what scoring, plotting, export
    and rerun need); UsageError with the reader's one line when it cannot be used."""
    from sphbench.run.result import ResultFileError, RunResult
    from sphbench.workflow.result_checks import check_result_case
    try:
        result = RunResult.read(path)
        check_result_case(result, path)
        return result
    except ResultFileError as err:
        raise UsageError(str(err)) from None


def rerun(path, *, out=None, overwrite=False, progress=False, device="cpu") -> Run:
    """Repeat a run from the case, parameters and probes stored in its result file."""
    from sphbench import __version__
    result = read_result(path)
    case = get_case(result.case)
    known = {p.name for p in case.parameters}
    dropped = sorted(set(result.parameters) - known)
    if dropped:
        _notice(f"{path}: parameters this version no longer has are left out: {', '.join(dropped)}")
    if result.version != __version__:
        _notice(f"{path} was made by sphbench {result.version}; this is {__version__}: the rerun may differ")
    params = {k: v for k, v in result.parameters.items() if k in known}
    probes = list((result.scene.get("metadata") or {}).get("user_probes", []))
    from sphbench.evaluation.user_reference import still_there
    return run_case(case, params, probes=probes, out=out, overwrite=overwrite, progress=progress, device=device,
                    references=still_there(result))


def score_result(path, references=()) -> Run:
    """Score a result file again with this version's case, and store the metrics in it; with the user
    references stored in it and ``references`` (texts as ``--reference`` takes, stored in it too)."""
    from sphbench.evaluation.user_reference import score_given
    from sphbench.run.result import RunResult
    result = read_result(path)
    case = get_case(result.case)
    result.metrics = [m.to_dict() for m in case.evaluate(result)]
    extra, scene = score_given(result, references)
    result.metrics += extra
    RunResult.write_metrics(path, result.metrics, scene=scene)
    return Run(result.case, result.parameters, Path(path), result)


# ------------------------------------------------------------------------------------------------ ensembles


@dataclass
class Ensemble:
    """Round-off twins of one run (``sphbench.run.twins``), each with its own file, and every metric judged over
    them (``sphbench.evaluation.ensemble``): ``judgements`` are ``EnsembleJudgement.to_dict()`` rows, ``path``
    the summary file."""

    case: str
    parameters: dict    # twin 0's, the plain run's
    runs: list
    judgements: list
    path: Path

    @property
    def stable(self) -> bool:
        return all(r.stable for r in self.runs)

    @property
    def verdicts(self) -> dict:
        """Metric name -> the ensemble's "pass", "fail", "indeterminate" or "reported"."""
        return {j["name"]: j["verdict"] for j in self.judgements}

    @property
    def failed(self) -> bool:
        return "fail" in self.verdicts.values()

    def summary(self) -> dict:
        """What ``sphbench run --ensemble K --json`` prints: the summary file's content and its path."""
        return {**self.content(), "output": str(self.path)}

    def content(self) -> dict:
        """What the summary file holds."""
        return {"case": self.case, "parameters": self.parameters, "twins": len(self.runs),
                "stable": self.stable, "files": [str(r.path) for r in self.runs],
                "twin_stable": [r.stable for r in self.runs], "metrics": self.judgements}


def check_ensemble(size) -> int:
    """The ensemble's size, validated: an integer from 1 to ``twins.MAX_TWINS``."""
    from sphbench.run.twins import MAX_TWINS
    if isinstance(size, bool) or not isinstance(size, int) or not 1 <= size <= MAX_TWINS:
        raise UsageError(f"--ensemble must be an integer from 1 to {MAX_TWINS} (the number of round-off twins), "
                         f"got {size!r}")
    return size


def _reused_or_run(case, params, target, probes, progress, device, references) -> "Run":
    """A ladder's rung or an ensemble's twin: the finished run among ``target`` and its numbered names,
    rescored, not run again; else run to ``target`` (numbered, never overwritten). A run with measured series
    of its own runs again: they are scored as the run ends."""
    from sphbench.workflow.resume import reuse_finished
    finished = None if references else reuse_finished(case, params, target, probes, device)
    if finished:
        _notice(f"{finished[1]} was finished earlier with these parameters: rescored, not rerun")
        return Run(case.name, params, finished[1], finished[0])
    return _run_to(case, params, target, True, False, probes, progress, device, references)


def run_ensemble(case, params, size, *, scheme=None, probes=(), out=None, progress=False, device="cpu",
                 references=(), each=None) -> Ensemble:
    """Run ``size`` round-off twins of a run (twin 0 is the plain run, bit for bit) into the folder ``out``
    (default ``results/<run name>_ensemble``), each file named by its parameters (``<run name>_twin-3.h5``),
    numbered, never overwritten; a twin finished earlier in that folder is rescored, not run again (an
    interrupted ensemble loses nothing finished). Writes the summary ``<run name>_ensemble.json`` there;
    ``each(run)`` is called after every twin."""
    from sphbench.evaluation.ensemble import judge_rows
    from sphbench.evaluation.user_reference import references_of
    from sphbench.run.ensemble_summary import write_summary
    from sphbench.user_paths import writable_folder
    size = check_ensemble(size)
    case = _case(case)
    overrides = overrides_with_scheme(params, scheme)
    if "twin" in overrides:
        raise UsageError("--ensemble runs twins 0 to K-1 itself; leave out --set twin=...")
    check_probes(probes)
    references = references_of(references)
    resolved = case.resolve(overrides)
    _check_sizes(case, [overrides])
    name = run_name(case, resolved)
    outdir = writable_folder("--out", Path(out) if out else Path("results") / f"{name}_ensemble")
    runs = []
    for twin in range(size):
        twin_params = case.resolve({**overrides, "twin": twin})
        target = outdir / f"{run_name(case, twin_params)}.h5"
        runs.append(_reused_or_run(case, twin_params, target, probes, progress, device, references))
        if each is not None:
            each(runs[-1])
    judgements = [j.to_dict() for j in judge_rows([r.metrics for r in runs])] if all(r.metrics for r in runs) \
        else []
    ensemble = Ensemble(case.name, resolved, runs, judgements, Path())
    ensemble.path = write_summary(outdir, name, ensemble.content())
    return ensemble


# ------------------------------------------------------------------------------ ladders and external runs


@dataclass
class Ladder:
    """Runs of a convergence ladder (or external runs scored together) and their observed orders
    (``sphbench.evaluation.ladder.ladder_orders``: one entry per metric and series, ``passed`` True, False or
    None where no order is expected)."""

    case: str
    runs: list
    convergence: list = field(default_factory=list)

    @property
    def summaries(self) -> list[dict]:
        return [r.summary() for r in self.runs]

    @property
    def stable(self) -> bool:
        return all(s["stable"] for s in self.summaries)

    @property
    def failed(self) -> bool:
        """Whether a barred metric of any run, or a judged order, failed."""
        from sphbench.evaluation.scoring import metric_verdict
        return any(metric_verdict(m) == "fail" for s in self.summaries for m in s["metrics"]) or \
            any(c["passed"] is False for c in self.convergence)


def run_ladder(case, name, params=None, *, scheme=None, probes=(), out=None, progress=False, device="cpu",
           each=None, references=()) -> Ladder:
    """Run every rung of a case's ladder (``ci``, ``default``, ``paper``) over ``params`` (a rung's own values
    win) into the folder ``out`` (default ``results/<case>_<ladder>``), each file named by its non-default
    parameters and never overwritten (a rung whose file a run of the ladder finished earlier is rescored, not
    run again); ``each(run)`` is called after every run (the command line prints it)."""
    from sphbench.evaluation.ladder import ladder_orders
    from sphbench.evaluation.user_reference import references_of
    case = _case(case)
    base = overrides_with_scheme(params, scheme)
    check_probes(probes)
    references = references_of(references)
    rungs = case.ladder(name)
    for rung in rungs:   # bad input fails before the first run
        case.resolve({**base, **rung})
    _check_sizes(case, [{**base, **rung} for rung in rungs])
    from sphbench.user_paths import writable_folder
    outdir = writable_folder("--out", Path(out) if out else Path("results") / f"{case.name}_{name}")
    runs = []
    for rung in rungs:
        merged = {**base, **rung}
        resolved = case.resolve(merged)
        # named by every non-default parameter (the user's as well as the rung's), numbered, never overwritten
        target = outdir / f"{run_name(case, resolved)}.h5"
        runs.append(_reused_or_run(case, resolved, target, probes, progress, device, references))
        if each is not None:
            each(runs[-1])
    return Ladder(case.name, runs, ladder_orders(case, [r.summary() for r in runs]))


def score_external(case, folders) -> Ladder:
    """Score other codes' runs of ``case`` (folders of CSV files and a manifest.toml,
    ``sphbench.workflow.external``); several folders are a ladder and get observed orders. The runs are
    ``ExternalRun`` records (``summary()``, ``metrics``, ``manifest``)."""
    from sphbench.workflow.external import ExternalInputError, score_external as score_folder
    from sphbench.evaluation.ladder import ladder_orders
    case = _case(case)
    if isinstance(folders, (str, Path)):
        folders = [folders]
    runs = []
    for folder in folders:
        try:
            runs.append(score_folder(folder, case))
        except ExternalInputError as err:
            raise UsageError(str(err)) from None
    convergence = ladder_orders(case, [r.summary() for r in runs]) if len(runs) > 1 else []
    return Ladder(case.name, runs, convergence)


# ------------------------------------------------------------------------------------------------ sweeps


def plan_sweep(case, *, ladder="ci", schemes=(), params=None, fixed=None, rungs=None, results="results/store",
               device="cpu", ensemble=None) -> list:
    """The sweep's jobs (``sphbench.campaign.sweep.Job``: overrides, resolved parameters, store path), all
    validated: ladder rungs x scheme variants x parameter values; a variant whose runs are another's is named
    on stderr (and in the plan's ``duplicates``) and run once. ``params``: {key: [values]} or
    ``["key=v1,v2", ...]`` as ``--param`` gives them; ``fixed``: parameters every run shares; ``ensemble``: K
    round-off twins of each run (``run_ensemble``)."""
    from sphbench.campaign.store import ResultStore
    from sphbench.campaign.sweep import plan
    if isinstance(params, dict):
        params = [f"{k}={','.join(str(v) for v in values)}" for k, values in params.items()]
    params = list(params or ())
    if ensemble is not None:
        size = check_ensemble(ensemble)
        if "twin" in (fixed or {}) or any(text.partition("=")[0].strip() == "twin" for text in params):
            raise UsageError("--ensemble runs twins 0 to K-1 itself; leave out --param twin=... and --set twin=...")
        params.append("twin=" + ",".join(str(k) for k in range(size)))
    jobs = plan(_case(case), ResultStore(results), ladder=ladder, schemes=list(schemes),
                params=list(params or ()), fixed=fixed, rungs=rungs, device=device)
    if jobs.duplicates:   # one line, so that a variant left out is not taken for a variant forgotten
        _notice("scheme variants that repeat another's runs, run once: " + "; ".join(
            f"{name} = {' / '.join(same)}" for name, same in jobs.duplicates))
    return jobs


def sweep(case, *, ladder="ci", schemes=(), params=None, fixed=None, rungs=None, results="results/store",
          jobs=1, scheduler=None, device="cpu", log=print, ensemble=None) -> dict:
    """Run the sweep's jobs not yet in the store (``plan_sweep``), on ``jobs`` local processes or a Dask
    scheduler; returns the counts and timing that are appended to the store's log, and with ``ensemble`` (K
    twins of each run) ``ensembles``: per configuration its ``label`` and its metrics judged over the twins
    (``EnsembleJudgement.to_dict()`` rows)."""
    from sphbench.campaign.sweep import run_sweep
    if not (isinstance(jobs, int) and jobs >= 1):
        raise UsageError(f"--jobs must be an integer >= 1, got {jobs}")
    planned = plan_sweep(case, ladder=ladder, schemes=schemes, params=params, fixed=fixed, rungs=rungs,
                         results=results, device=device, ensemble=ensemble)
    if device == "cuda":
        from sphbench.gpu.backend import cuda_module
        cuda_module()   # no device: say so before the first run
    _check_sizes(_case(case), [job.overrides for job in planned if not job.path.is_file()])
    summary = run_sweep(planned, workers=jobs, scheduler=scheduler, device=device, log=log)
    if ensemble is not None:
        summary = {**summary, "ensembles": _sweep_ensembles(planned)}
    return summary


def _sweep_ensembles(planned) -> list:
    """The sweep's ensembles as its store holds them: each configuration's metrics judged over its twins."""
    from sphbench.evaluation.ensemble import judge_rows, twin_groups
    from sphbench.evaluation.ladder import rung_tag
    from sphbench.run.result import ResultFileError, RunResult
    runs = []
    for job in planned:
        try:
            runs.append({"parameters": job.parameters, "metrics": RunResult.read_summary(job.path)["metrics"]})
        except (OSError, ResultFileError, KeyError):   # a job that failed: its ensemble is short of a twin
            continue
    out, varying = [], _varying(planned)
    for rest, twins in twin_groups(runs):
        if all(t["metrics"] for t in twins):
            label = rung_tag({k: v for k, v in rest.items() if k in varying})
            out.append({"label": label, "parameters": rest,
                        "metrics": [j.to_dict() for j in judge_rows([t["metrics"] for t in twins])]})
    return out


def _varying(planned) -> set:
    """The parameters that differ between a sweep's jobs, less ``twin``: what names one of its ensembles."""
    keys = {k for job in planned for k in job.parameters}
    return {k for k in keys if k != "twin" and len({repr(job.parameters.get(k)) for job in planned}) > 1}
