"""How reproducible the beach's impact scores are: the same run perturbed at round-off, the spread of each score.

    python benchmarks/beach_spread.py [--dx 0.025] [--starts 7.5,7.5003,7.5006,7.5009] [--out DIR] [--only K]

Each member is the beach case with its shape snapshots starting at one of ``--starts`` (s). The time loop
lands its steps on snapshot times, so a start that is not on the probes' 1 ms grid changes the step
schedule, and with it the trajectory at round-off, and nothing else: the physics, the resolution and the
scores' rules are the same. A breaking wave amplifies round-off, so the spread of a score over the members is
a floor under its uncertainty at that resolution: a verdict against Kimmoun's band that changes from one
member to another is not a property of the scheme.

Every finished run is its own result file (atomically), read back when the script is restarted; ``--only K``
runs the K-th member alone (two processes, one per core, can share the members), and the table is printed
from whatever members are on disk.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from references import kimmoun
from sphbench.cases import get_case
from sphbench.evaluation.scoring import metric_verdict
from sphbench.run.result import RunResult
from _store import run_or_load


def member_path(out: Path, dx: float, start: float) -> Path:
    return out / f"beach_dx{dx:g}_shapes_from{start:.4f}.h5"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.025)
    parser.add_argument("--starts", default="7.5,7.5003,7.5006,7.5009")
    parser.add_argument("--out", default="results/beach_spread")
    parser.add_argument("--only", type=int, help="run only this member (0-based), then print the table")
    args = parser.parse_args(argv)
    starts = [float(s) for s in args.starts.split(",")]
    if args.only is not None and not 0 <= args.only < len(starts):
        parser.error(f"--only must be in [0, {len(starts) - 1}], got {args.only}")
    case = get_case("beach")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    todo = starts if args.only is None else [starts[args.only]]
    for start in todo:
        path = member_path(out, args.dx, start)
        if not path.exists():   # a member on disk is read below, as a summary
            run_or_load(case, case.resolve({"dx": args.dx, "shape_from": start}), path)
    # the table needs each member's scores only: its summary, not its snapshots
    members = [(s, RunResult.read_summary(member_path(out, args.dx, s))) for s in starts
               if member_path(out, args.dx, s).exists()]
    print(f"beach at dx = {args.dx:g} m, {len(members)} of {len(starts)} members on disk")
    print("  " + "  ".join(f"from {s:.4f}: {r['steps']} steps" for s, r in members))
    records = {r.name: r for r in kimmoun.EXPERIMENT}
    names = [m["name"] for m in members[0][1]["metrics"]] if members else []
    print(f"{'metric':<16} {'min':>10} {'median':>10} {'max':>10}  verdicts   band")
    for name in names:
        rows = [{m["name"]: m for m in r["metrics"]}[name] for _, r in members]
        values = np.array([m["value"] if m["value"] is not None else math.nan for m in rows], float)
        verdicts = "".join({"pass": "P", "fail": "F"}.get(metric_verdict(m), "r") for m in rows)
        record = records.get(name)
        band = "" if record is None else f"[{record.low if record.low is not None else '-'}, " \
                                         f"{record.high if record.high is not None else '-'}]"
        print(f"{name:<16} {np.nanmin(values):>10.4g} {np.nanmedian(values):>10.4g} {np.nanmax(values):>10.4g}  "
              f"{verdicts:<9}  {band}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
