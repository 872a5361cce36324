"""The largest stable CFL number of a case and scheme, by bisection on the solver's own instability detection.

A run is stable when it reaches ``t_end`` without the stability monitor stopping it (NaN, density out of its
band, Mach number above 0.5, a particle through a wall). The bracket [low, high] is first checked at both
ends; each bisection halves it, so ``ceil(log2((high - low) / tolerance))`` more runs find the limit. A short
``t_end`` keeps the probes cheap: instabilities of a too-large time step grow within tens of steps. The bracket
reaches STABILITY_CFL_LIMIT = 2.9, past the cases' own CFL range (2) and past classical RK4's limit on the
imaginary axis (2 sqrt(2) = 2.83), so a scheme stable up to RK4's limit shows a finite bound.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from sphbench.campaign.store import config_key
from sphbench.core.limits import RUN_CFL_LIMIT, STABILITY_CFL_LIMIT
from sphbench.run import checksum
from sphbench.run.schema import Checks, StoreFileError, read_json


@dataclass
class StabilityProbe:
    cfl: float
    stable: bool
    steps: int
    message: str = ""


@dataclass
class StabilityLimit:
    case: str
    overrides: dict
    low: float            # largest CFL found stable (NaN if even the bracket's low end is unstable)
    high: float           # smallest CFL found unstable (NaN if the bracket's high end is stable)
    probes: list = field(default_factory=list)

    @property
    def limit(self) -> float:
        """The estimate: the largest CFL seen stable."""
        return self.low

    def to_dict(self) -> dict:
        return {"case": self.case, "overrides": self.overrides, "low": self.low, "high": self.high,
                "probes": [asdict(p) for p in self.probes]}


def _run(case, overrides, cfl, device="cpu"):
    """One probe. A CFL above the cases' RUN_CFL_LIMIT (up to the scheme's STABILITY_CFL_LIMIT) passes the
    case's parameter check at that limit and is then set: stability runs alone may go beyond it."""
    from sphbench.run.runner import simulate
    params = case.resolve({**overrides, "cfl": min(cfl, RUN_CFL_LIMIT), "dt": 0.0})
    params["cfl"] = cfl
    result = simulate(case.build(params), case=case.name, parameters=params, progress=False, device=device)
    return StabilityProbe(cfl, bool(result.stable), int(result.steps),
                          "" if result.stable else result.diagnosis["message"])


def largest_stable_cfl(case, overrides=None, *, low=0.25, high=STABILITY_CFL_LIMIT, tolerance=0.05,
                       log=None, device="cpu") -> StabilityLimit:
    if not 0.0 < low < high <= STABILITY_CFL_LIMIT:
        raise ValueError(f"low, high: must satisfy 0 < low < high <= {STABILITY_CFL_LIMIT:g}, got {low!r}, {high!r}")
    if not tolerance > 0.0:
        raise ValueError(f"tolerance: must be positive, got {tolerance!r}")
    overrides = dict(overrides or {})
    out = StabilityLimit(case.name, overrides, math.nan, math.nan)

    def probe(cfl):
        p = _run(case, overrides, cfl, device)
        out.probes.append(p)
        if log:
            log(f"  CFL {cfl:.4g}: {'stable' if p.stable else 'unstable (' + p.message + ')'}, {p.steps} steps")
        return p.stable

    if not probe(low):
        out.high = low
        return out
    if probe(high):
        out.low = high
        return out
    while high - low > tolerance:
        mid = 0.5 * (low + high)
        low, high = (mid, high) if probe(mid) else (low, mid)
    out.low, out.high = low, high
    return out


def stability_path(root, case_name: str, overrides: dict) -> Path:
    """Where a stability limit lives in a results store: ``<root>/stability/<case>_<key>.json``."""
    return Path(root) / "stability" / f"{case_name}_{config_key(case_name, overrides)}.json"


def save_limit(root, limit: StabilityLimit) -> Path:
    from sphbench.run.result import atomic_target
    path = stability_path(root, limit.case, limit.overrides)
    with atomic_target(path) as tmp:
        tmp.write_text(json.dumps(limit.to_dict(), indent=1), encoding="utf-8")
    checksum.record(path)   # as the store's runs: a file changed or cut short is not read as a limit
    return path


def load_limits(root) -> list[dict]:
    """The limits stored under ``root`` (``StabilityLimit.to_dict``), each checked against that layout and
    against its checksum where one is recorded; StoreFileError naming the file and what is wrong otherwise."""
    folder = Path(root) / "stability"
    limits = []
    for path in sorted(folder.glob("*.json")) if folder.is_dir() else ():
        limits.append(_checked_limit(read_json(path), Checks(path, StoreFileError)))
        why = checksum.mismatch(path)   # a value changed that still reads
        if why:
            Checks(path, StoreFileError).fail(f"{why} (delete both to bisect it again)")
    return limits


def _checked_limit(data, check: Checks) -> dict:
    lim = check.mapping("the limit", data)
    for key in ("case", "overrides", "low", "high", "probes"):
        if key not in lim:
            check.fail(f"no {key!r} (a stability limit holds case, overrides, low, high and probes)")
    check.text("'case'", lim["case"])
    check.mapping("'overrides'", lim["overrides"])
    for key in ("low", "high"):   # NaN: no stable (low) or no unstable (high) CFL in the bracket
        if not (isinstance(lim[key], float) and math.isnan(lim[key])):
            check.number(f"{key!r}", lim[key], low=0.0)
    for k, probe in enumerate(check.listing("'probes'", lim["probes"], of=dict, of_name="a probe (a JSON object)")):
        missing = sorted({"cfl", "stable", "steps"} - set(probe))
        if missing:
            check.fail(f"probes[{k}] has no {missing[0]!r}")
        check.number(f"probes[{k}] 'cfl'", probe["cfl"], low=0.0)
        check.flag(f"probes[{k}] 'stable'", probe["stable"])
        check.number(f"probes[{k}] 'steps'", probe["steps"], integer=True, low=0)
        check.text(f"probes[{k}] 'message'", probe.get("message", ""))
    return lim
