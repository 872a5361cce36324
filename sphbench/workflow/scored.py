"""A case's run as the user asks for it: its scene built (with the user's probes and references, and an
ensemble twin's round-off start), its size checked before any allocation, simulated with a checkpoint,
scored by its case and written atomically."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from sphbench.cases.base import MetricDeclarationError
from sphbench.evaluation import user_reference
from sphbench.run import twins
from sphbench.run.result import RunResult
from sphbench.run import runner
from sphbench.run.user_probes import add_user_probes
from sphbench.workflow.estimate import check_run_size


def run_scored(case, params, path, progress=None, user_probes=(), device="cpu",
               references=(), announce=None, energy_budget=False) -> tuple[RunResult, str]:
    """Build the case's scene, simulate it, score a stable run and write the result file (atomically).

    ``user_probes``: probe texts (``sphbench.run.user_probes``) added to the scene: recorded, not scored.
    ``references``: a user's measured series of probes (``sphbench.evaluation.user_reference.Reference``),
    checked before the run and scored after it beside the case's metrics.
    ``announce``: called once the scene is built, as the run starts (what the caller says only then).
    ``energy_budget``: record the work of the walls, the viscosity and the diffusion beside the energy (the
    ``energy_budget`` diagnostic), in a case that does not already; a scene with cohesion, Chen's interface or
    the weighted interface refuses it (their work is not in the budget).

    Returns the result and why it could not be scored ("" when scored, or unstable): a run whose scoring
    fails (e.g. its data set is missing) is still written, to be scored later with ``sphbench score``.
    """
    checkpoint = Path(path).with_name(Path(path).name + ".checkpoint")
    check_run_size(case, params)   # before any particle array: refuse what cannot fit, announce what is large
    scene = case.build(params)
    if energy_budget and not scene.energy_budget:   # replace: the scene checks the budget against its physics
        scene = dataclasses.replace(scene, energy_budget=True)
    twins.perturb(scene, params.get("twin", 0))   # an ensemble's twin k > 0 starts off by round-off
    add_user_probes(scene, user_probes)
    user_reference.attach(scene, references)
    if announce:
        announce()
    result = runner.simulate(scene, case=case.name, parameters=params, progress=progress, checkpoint=checkpoint,
                             device=device)
    scoring_error = ""
    if result.stable:
        try:
            result.metrics = [m.to_dict() for m in case.evaluate(result)]
        except MetricDeclarationError:   # a bug in the case, not in the run: say so loudly
            result.write(path)
            raise
        except Exception as err:   # a missing data set must not lose the run
            scoring_error = str(err)
        try:   # checked before the run; a file changed meanwhile must not lose it either
            result.metrics += [m.to_dict() for m in user_reference.score(result)[0]]
        except user_reference.UserReferenceError as err:
            scoring_error = "; ".join(filter(None, (scoring_error, str(err))))
    result.write(path)
    checkpoint.unlink(missing_ok=True)   # the result is on disk: nothing left to resume
    return result, scoring_error
