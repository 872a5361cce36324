"""Fingerprints of every case's trajectory, to prove that a refactoring or an optimisation changed no bit.

    python benchmarks/state_fingerprints.py --write before.json     # on the old code
    python benchmarks/state_fingerprints.py --check before.json     # on the new code: exit 1 on any change

Each case runs at its ci ladder's coarsest resolution for a few steps, with its default scheme and with the
variants that switch other kernels on (delta-SPH, the Wendland kernel with artificial viscosity), and the
SHA-256 of its final state, probe series and diagnostics is recorded. Equal fingerprints mean bitwise
equal runs: the arithmetic and its order are unchanged. A fingerprint depends on the machine's libm and on
numba's version, so compare files written on one machine.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # this tree's sphbench, not an installed one
from sphbench.cases import CASES  # noqa: E402
from sphbench.run.runner import simulate  # noqa: E402

STEPS = 12
VARIANTS = {
    "default": {},
    "delta": {"diffusion": "delta"},
    "wendland_viscous": {"kernel": "wendland", "viscosity": 0.05},
}
EXTRA = {"beach": {"two_phase": {"model": "two_phase"}},
         "bubble": {"chen": {"interface": "chen"}, "cohesion": {"interface": "cohesion"}},
         "dambreak2": {"chen": {"interface": "chen"}, "cohesion": {"interface": "cohesion"}},
         "hydrostatic2": {"chen": {"interface": "chen"}}}


def fingerprint(case, overrides) -> str:
    params = case.resolve({**case.ladder("ci")[0], **overrides})
    scene = case.build(params)
    dt = scene.time_step()
    scene.t_end = STEPS * dt
    scene.output_interval = 3 * dt
    scene.snapshot_times = ()
    result = simulate(scene, case=case.name, parameters=params, progress=False)
    digest = hashlib.sha256()
    for key in sorted(result.final_state):
        digest.update(key.encode())
        digest.update(np.ascontiguousarray(result.final_state[key]).tobytes())
    for group in (result.probes, result.diagnostics):
        for name in sorted(group):
            digest.update(name.encode())
            digest.update(np.ascontiguousarray(group[name].values).tobytes())
    return digest.hexdigest()


def all_fingerprints(names):
    out = {}
    for name in names:
        case = CASES[name]
        for label, overrides in {**VARIANTS, **EXTRA.get(name, {})}.items():
            key = f"{name}/{label}"
            out[key] = fingerprint(case, overrides)
            print(f"{key:<28} {out[key][:16]}", flush=True)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = ap.add_mutually_exclusive_group(required=True)
    group.add_argument("--write", metavar="FILE", help="record the fingerprints")
    group.add_argument("--check", metavar="FILE", help="compare with recorded fingerprints")
    ap.add_argument("--cases", nargs="+", default=sorted(CASES), choices=sorted(CASES))
    args = ap.parse_args(argv)
    found = all_fingerprints(args.cases)
    if args.write:
        with open(args.write, "w") as fh:
            json.dump(found, fh, indent=1, sort_keys=True)
        return 0
    with open(args.check) as fh:
        recorded = json.load(fh)
    changed = sorted(k for k in found if k in recorded and recorded[k] != found[k])
    missing = sorted(k for k in found if k not in recorded)
    for k in changed:
        print(f"CHANGED {k}")
    for k in missing:
        print(f"not recorded: {k}")
    print(f"{len(found) - len(changed) - len(missing)} identical, {len(changed)} changed, {len(missing)} not recorded")
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
