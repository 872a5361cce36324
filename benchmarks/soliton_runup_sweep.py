"""Maximum run-up of a solitary wave on a vertical wall against a/h, at one or more resolutions: SPH beside the
theories (thesis Fig. 4.x).

    python benchmarks/soliton_runup_sweep.py [--dx DX[,DX...]] [--flume-length L] [--theory first|grimshaw|exact]
                                             [--ratios 0.1,0.2,...] [--energy-budget] [--out DIR]

The thesis's sweep (Table 4.1: dx = 0.0025 m on the 5 m flume, 80 000 particles, a/h = 0.3 to 0.75) takes
hours per amplitude on two cores; the default (the ci flume, dx = 0.0125 m) takes about a minute each.

Each run is the ``soliton`` case at the given resolution; every finished run is written to its own result file
(atomically, with a checkpoint while it runs), and a run already on disk is read back instead of recomputed,
so an interrupted sweep resumes. Writes ``runup_sweep.png`` (run-up / h against a/h, a marker per resolution,
with the linear, Byatt-Smith, Su & Mirie and fully nonlinear references; beside it, with several resolutions,
the run-up against particles per depth) and prints a table. Whether each wave broke before the wall is in the
table too (the thesis: breaking from a/h = 0.75). ``--energy-budget`` runs with the energy budget and prints,
for each run, where the wave's energy went (``soliton_energy.py``).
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
from soliton_energy import table as energy_table


def _crests(case, params, result):
    """The highest elevation over the run at each of the case's wave gauges, / h (x in m): how much of a
    reaches the wall at this resolution. The gauge nearest the wall also sees the reflected crest pass over the
    incident tail."""
    h = params["depth"]
    heights = ((x, np.nanmax(np.asarray(result.probes[f"gauge_{x:g}"].values)[:, 0])) for x in case.gauges(params))
    return ", ".join(f"{x:g} m {(top - h) / h:.3f}" for x, top in heights)


def _su_mirie_or_exact(case, ratio, h):
    return case.runup_reference(ratio * h, h)[0] / h


def _plot(case, rows, out: Path):
    import matplotlib.pyplot as plt
    from references.soliton import runup_fully_nonlinear
    resolutions = sorted({r["per_depth"] for r in rows})
    ladder = len(resolutions) > 1
    fig, axes = plt.subplots(1, 2 if ladder else 1, figsize=(11 if ladder else 6, 4.5), squeeze=False)
    ax = axes[0, 0]
    eps = np.linspace(0.02, 0.8, 100)
    for theory, style, label in (("linear", "k:", "linear, 2a"), ("byatt_smith", "g--", "Byatt-Smith (1971)"),
                                 ("su_mirie", "b-", "Su & Mirie (1980)")):
        ax.plot(eps, runup(eps, 1.0, theory), style, label=label)
    exact = [(e, runup_fully_nonlinear(e, 1.0)) for e in (0.1, 0.2, 0.3, 0.4)]
    ax.plot(*zip(*exact), "ks", label="fully nonlinear collision")
    for k, n in enumerate(resolutions):
        mine = [r for r in rows if r["per_depth"] == n]
        ax.plot([r["ratio"] for r in mine], [r["runup"] for r in mine], "os^vD"[k % 5], mfc="none",
                label=f"SPH, {n:.0f} per depth (dx = {mine[0]['dx']:g} m)")
    broken = [r for r in rows if r["broke"] == 1.0]
    if broken:   # a breaker's jet up the wall, not a solitary wave's run-up
        ax.plot([r["ratio"] for r in broken], [r["runup"] for r in broken], "rx", ms=9, label="broke before the wall")
    ax.set_xlabel("a / h")
    ax.set_ylabel("maximum run-up / h")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    if ladder:
        ax = axes[0, 1]
        h = rows[0]["depth"]
        for ratio in sorted({r["ratio"] for r in rows}):
            mine = sorted((r for r in rows if r["ratio"] == ratio), key=lambda r: r["per_depth"])
            line, = ax.plot([r["per_depth"] for r in mine], [r["runup"] for r in mine], "o-", label=f"a/h = {ratio:g}")
            ax.axhline(_su_mirie_or_exact(case, ratio, h), color=line.get_color(), ls="--", lw=0.8)
            ax.plot([r["per_depth"] for r in mine if r["broke"] == 1.0],
                    [r["runup"] for r in mine if r["broke"] == 1.0], "rx", ms=9)
        ax.axvline(40.0, color="k", ls=":", lw=0.8, label="the thesis's 40 per depth")
        ax.set_xscale("log")
        ticks = sorted(set(resolutions) | {40.0})
        ax.set_xticks(ticks, [f"{n:g}" for n in ticks])
        ax.minorticks_off()
        ax.set_xlabel("particles per depth, h / dx")
        ax.set_ylabel("maximum run-up / h (dashed: the case's reference; x: broke)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
    return save_figure(fig, out / "runup_sweep.png")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", default="0.0125", help="one resolution or a comma-separated ladder (m)")
    parser.add_argument("--flume-length", type=float, default=2.5)
    parser.add_argument("--theory", default="first", help="the wave the piston generates")
    parser.add_argument("--ratios", default="0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.75")
    parser.add_argument("--energy-budget", action="store_true", help="run with the energy budget, and say "
                        "where each wave's energy went")
    parser.add_argument("--out", default="results/soliton_runup_sweep")
    args = parser.parse_args(argv)
    try:
        spacings = [float(d) for d in args.dx.split(",")]
        ratios = [float(r) for r in args.ratios.split(",")]
    except ValueError as err:
        parser.error(f"--dx and --ratios take comma-separated numbers: {err}")
    case = get_case("soliton")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for dx in spacings:
        for ratio in ratios:
            params = case.resolve({"dx": dx, "amplitude_ratio": ratio, "flume_length": args.flume_length,
                                   "wave_theory": args.theory})
            name = f"soliton_a{ratio:g}_dx{dx:g}_L{args.flume_length:g}_{args.theory}"
            name += "_budget" if args.energy_budget else ""
            result = run_or_load(case, params, out / f"{name}.h5", energy_budget=args.energy_budget)
            metrics = {m["name"]: m for m in result.metrics}
            rise = metrics.get("runup", {}).get("value", float("nan"))
            broke = metrics.get("broke", {}).get("value", float("nan"))
            h = params["depth"]
            rows.append({"dx": dx, "ratio": ratio, "depth": h, "per_depth": round(h / dx, 6), "broke": broke,
                         "runup": rise / h if rise is not None else float("nan")})
            print(f"dx = {dx:<8g} a/h = {ratio:<5g} run-up/h = {rows[-1]['runup']:.4f} (reference "
                  f"{_su_mirie_or_exact(case, ratio, h):.4f})  broke = {broke}  stable = {result.stable}  "
                  f"crest/h at the gauges: {_crests(case, params, result)}  {result.steps} steps, "
                  f"{result.wall_time_s:.0f} s", flush=True)
            if args.energy_budget and result.stable:
                print("    " + "\n    ".join(energy_table(case, params, result)), flush=True)
    print(_plot(case, rows, out), file=sys.stderr)   # stdout is the table


if __name__ == "__main__":
    main()
