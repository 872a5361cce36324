"""Breaking threshold of a solitary wave on a flat bed: bisection on a/h with the soliton case's breaking test.

    python benchmarks/soliton_breaking_sweep.py [--dx DX] [--flume-length L] [--theory first|grimshaw|exact]
                                                [--low 0.6] [--high 0.78] [--tolerance 0.01] [--out DIR]

A wave "broke" when a particle outran the wave (speed above the celerity c) before the crest reached the wall:
an overturning crest (the case's ``broke`` metric). The thesis finds the threshold between a/h = 0.70 and 0.75
at dx = 0.0025 m on the 5 m flume (McCowan's limit 0.78; the exact highest solitary wave 0.833). Bisection
halves the bracket [low, high] (its top run first) until it is narrower than the tolerance; every run lands in
its own result file and is read back when the sweep is restarted. Runs that blow up count as broken and are
listed as such.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from sphbench.cases import get_case
from _store import run_or_load


def breaks(case, ratio, args, out: Path):
    trial = {"dx": args.dx, "amplitude_ratio": ratio, "flume_length": args.flume_length, "wave_theory": args.theory}
    # long enough for the crest to reach the wall (the breaking test looks before that): 0.5 s after it
    t_wall = case.crest_time(case.resolve(trial), args.flume_length)
    params = case.resolve({**trial, "t_end": round(t_wall + 0.5, 2)})
    name = f"soliton_a{ratio:.4f}_dx{args.dx:g}_L{args.flume_length:g}_{args.theory}.h5"
    result = run_or_load(case, params, out / name)
    if not result.stable:
        verdict = True
    else:
        verdict = {m["name"]: m for m in result.metrics}["broke"]["value"] == 1.0
    print(f"a/h = {ratio:.4f}: {'broke' if verdict else 'did not break'}"
          f"{'' if result.stable else ' (unstable: ' + result.diagnosis['message'] + ')'}, "
          f"{result.particles} particles, {result.steps} steps, {result.wall_time_s:.0f} s", flush=True)
    return verdict


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.0125)
    parser.add_argument("--flume-length", type=float, default=5.0)
    parser.add_argument("--theory", default="first", help="the wave the piston generates")
    parser.add_argument("--low", type=float, default=0.6)
    parser.add_argument("--high", type=float, default=0.78)
    parser.add_argument("--tolerance", type=float, default=0.01)
    parser.add_argument("--out", default="results/soliton_breaking_sweep")
    args = parser.parse_args(argv)
    if not 0.0 < args.low < args.high <= 0.78:
        parser.error(f"--low and --high must satisfy 0 < low < high <= 0.78, got {args.low}, {args.high}")
    case = get_case("soliton")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    low, high = args.low, args.high
    # the top first: where it does not break there is no threshold to bisect, and the low end is not needed
    if not breaks(case, high, args, out):
        print(f"no breaking up to a/h = {high:g} at dx = {args.dx:g} m (the thesis: from 0.75 at dx = 0.0025 m)")
        return 0
    if breaks(case, low, args, out):
        print(f"the wave already breaks at the bracket's low end a/h = {low:g}: lower --low")
        return 1
    while high - low > args.tolerance:
        mid = round(0.5 * (low + high), 4)
        low, high = (low, mid) if breaks(case, mid, args, out) else (mid, high)
    steps = math.ceil(math.log2((args.high - args.low) / args.tolerance))
    print(f"breaking threshold: {low:.4f} < a/h <= {high:.4f} (dx = {args.dx:g} m, {steps} bisections; "
          "the thesis: 0.70 < a/h <= 0.75)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
