"""Maximum run-up of a solitary wave on a vertical wall against a/h: SPH beside the theories (thesis Fig. 4.x).

    python benchmarks/soliton_runup_sweep.py [--dx DX] [--flume-length L] [--theory first|grimshaw|exact]
                                             [--ratios 0.1,0.2,...] [--out DIR]

The thesis's sweep (Table 4.1: dx = 0.0025 m on the 5 m flume, 80 000 particles, a/h = 0.3 to 0.75) takes
hours per amplitude on two cores; the default (the ci flume, dx = 0.0125 m) takes about a minute each.

Each run is the ``soliton`` case at the given resolution; every finished run is written to its own result file
(atomically), and a run already on disk is read back instead of recomputed, so an interrupted sweep resumes.
Writes ``runup_sweep.png`` (run-up / h against a/h with the linear, Byatt-Smith, Su & Mirie and fully
nonlinear references) and prints a table. Whether each wave broke before the wall is in the table too (the
thesis: breaking from a/h = 0.75).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from references.soliton import runup
from sphbench.cases import get_case
from sphbench.campaign.plotting import save_figure
from _store import run_or_load


def _crests(case, params, result):
    """The highest elevation over the run at each of the case's wave gauges, / h (x in m): how much of a
    reaches the wall at this resolution. The gauge nearest the wall also sees the reflected crest pass over the
    incident tail."""
    h = params["depth"]
    heights = ((x, np.nanmax(np.asarray(result.probes[f"gauge_{x:g}"].values)[:, 0])) for x in case.gauges(params))
    return ", ".join(f"{x:g} m {(top - h) / h:.3f}" for x, top in heights)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.0125)
    parser.add_argument("--flume-length", type=float, default=2.5)
    parser.add_argument("--theory", default="first", help="the wave the piston generates")
    parser.add_argument("--ratios", default="0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.75")
    parser.add_argument("--out", default="results/soliton_runup_sweep")
    args = parser.parse_args(argv)
    case = get_case("soliton")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for ratio in (float(r) for r in args.ratios.split(",")):
        params = case.resolve({"dx": args.dx, "amplitude_ratio": ratio, "flume_length": args.flume_length,
                               "wave_theory": args.theory})
        name = f"soliton_a{ratio:g}_dx{args.dx:g}_L{args.flume_length:g}_{args.theory}.h5"
        result = run_or_load(case, params, out / name)
        metrics = {m["name"]: m for m in result.metrics}
        rise = metrics.get("runup", {}).get("value", float("nan"))
        broke = metrics.get("broke", {}).get("value", float("nan"))
        rows.append((ratio, rise / params["depth"] if rise is not None else float("nan"), broke, result.stable))
        print(f"a/h = {ratio:<5g} run-up/h = {rows[-1][1]:.4f}  broke = {broke}  stable = {result.stable}  "
              f"crest/h at the gauges: {_crests(case, params, result)}")
    import matplotlib.pyplot as plt
    eps = np.linspace(0.02, 0.8, 100)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for theory, style, label in (("linear", "k:", "linear, 2a"), ("byatt_smith", "g--", "Byatt-Smith (1971)"),
                                 ("su_mirie", "b-", "Su & Mirie (1980)")):
        ax.plot(eps, runup(eps, 1.0, theory), style, label=label)
    from references.soliton import runup_fully_nonlinear
    exact = [(e, runup_fully_nonlinear(e, 1.0)) for e in (0.1, 0.2, 0.3, 0.4)]
    ax.plot(*zip(*exact), "ks", label="fully nonlinear collision")
    ax.plot([r[0] for r in rows], [r[1] for r in rows], "ro", label=f"SPH, dx = {args.dx:g} m")
    ax.set_xlabel("a / h")
    ax.set_ylabel("maximum run-up / h")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    print(save_figure(fig, out / "runup_sweep.png"), file=sys.stderr)   # stdout is the table


if __name__ == "__main__":
    main()
