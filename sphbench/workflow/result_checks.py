"""A result file checked against its case, for the commands that score, plot, export or rerun it: what the
case's own scoring will read must be there, or the file is refused in one line naming it."""

from __future__ import annotations

from sphbench import __version__
from sphbench.cases import get_case
from sphbench.cases.base import CaseError
from sphbench.run.result import ResultFileError
from sphbench.run.schema import Checks


def check_result_case(result, path) -> None:
    """What a result must hold for its case's commands (score, plot, export, rerun): a known case, parameters
    its case accepts (each within its range, of its type), a scene whose probe list export reads, and every
    input the case's scoring reads (``Case.inputs``) present with samples; ResultFileError naming ``path``."""
    check = Checks(path, ResultFileError)
    try:
        case = get_case(result.case)
    except CaseError as err:
        check.fail(f"attribute 'case': {err}")
    known = {p.name: p for p in case.parameters}
    unknown = sorted(set(result.parameters) - set(known))
    # a file of another version may hold a parameter since dropped (rerun leaves it out); of this one, never
    if unknown and result.version == __version__:
        check.fail(f"parameter {unknown[0]!r} is not one of case {case.name!r}'s (sphbench describe "
                   f"{case.name} lists them)")
    try:
        params = case.resolve({key: known[key].check(value) for key, value in result.parameters.items()
                               if key in known})
    except CaseError as err:
        check.fail(f"parameters: {err}")
    probes = result.scene.get("probes", [])
    for k, probe in enumerate(check.listing("scene 'probes'", probes, of=dict, of_name="a probe (a JSON object)")):
        if "points" in probe:
            check.array(f"scene probe {probe.get('name', k)!r} points", probe["points"], ndim=(2,), width=2)
    metadata = check.mapping("scene 'metadata'", result.scene.get("metadata") or {})
    check.listing("scene metadata 'user_probes'", metadata.get("user_probes", []), of=str, of_name="a probe text")
    for spec in case.inputs(params):
        if spec.optional:
            continue
        feeds = ", ".join(spec.metrics)
        if spec.kind in ("probe", "diagnostic"):
            series = (result.probes if spec.kind == "probe" else result.diagnostics).get(spec.name)
            if series is None:
                check.fail(f"no {spec.kind} {spec.name!r} (case {case.name!r} scores {feeds} from it)")
            if not series.time.size:
                check.fail(f"{spec.kind} {spec.name!r} holds no sample (case {case.name!r} scores {feeds} from it)")
        elif spec.kind == "final_state":
            missing = [c.name for c in spec.columns if c.required and c.name not in result.final_state]
            if missing:
                check.fail(f"no final_state {' or '.join(missing)} (case {case.name!r} scores {feeds} from it)")
