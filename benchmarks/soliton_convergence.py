"""Convergence of the soliton flume over a dx ladder: crest amplitude, run-up and maximum wall pressure.

    python benchmarks/soliton_convergence.py [--ladder paper|default|ci] [--out DIR]

The ``paper`` ladder is the thesis's Table 4.1 (a/h = 0.25 on the 5 m flume, dx = 0.0025 to 0.001 m with its
time steps: 80 000 to 500 000 particles, hours to days per run on two cores); ``ci`` takes about six minutes.
Prints, per run, the particle count, steps, wall time and the three quantities; then their observed orders:
the three-grid (Richardson) order of the values themselves on the finest three runs (self-convergence, blind
to the theory's own error) and the log-log slope of the error against the reference (the target wave's
amplitude, the fully nonlinear run-up), which levels off where the generation error of Goring's first-order
paddle dominates. Writes ``soliton_convergence.png``. Runs resume from their result files.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from sphbench.cases import get_case
from sphbench.campaign.plotting import save_figure
from sphbench.evaluation.scoring import OscillatoryConvergenceError, observed_order, richardson
from _store import run_or_load

QUANTITIES = (("amplitude_error", "crest at 2 m (m)"), ("runup", "maximum run-up (m)"),
              ("wall_pressure_max", "maximum wall pressure (Pa)"))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ladder", default="paper", choices=("ci", "default", "paper"))
    parser.add_argument("--out", default="results/soliton_convergence")
    args = parser.parse_args(argv)
    case = get_case("soliton")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    # the convergence series only: the paper ladder's amplitude sweep belongs to the run-up sweep
    rungs = [r for r in case.ladder(args.ladder) if "amplitude_ratio" not in r]
    rows = []
    for rung in rungs:
        params = case.resolve(rung)
        result = run_or_load(case, params, out / f"soliton_{args.ladder}_dx{params['dx']:g}.h5")
        if not result.stable:
            print(f"dx = {params['dx']:g}: UNSTABLE: {result.diagnosis['message']}")
            continue
        metrics = {m["name"]: m for m in result.metrics}
        rows.append((params["dx"], result, metrics))
        print(f"dx = {params['dx']:<8g} {result.particles:>7d} particles {result.steps:>7d} steps "
              f"{result.wall_time_s:>8.0f} s  " + "  ".join(f"{name} = {metrics[name]['value']:.6g}"
                                                            for name, _ in QUANTITIES), flush=True)
    if len(rows) < 3:
        print("fewer than three stable runs: no order")
        return 1
    dx = np.array([r[0] for r in rows])
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(QUANTITIES), figsize=(4 * len(QUANTITIES), 3.6))
    for ax, (name, label) in zip(axes, QUANTITIES):
        values = np.array([r[2][name]["value"] for r in rows])
        line = f"{name}: "
        try:
            est = richardson(dx[-3:], values[-3:])
            line += f"self-convergence order {est.order:.2f}, extrapolated {est.value:.6g}"
            ax.axhline(est.value, color="0.5", ls=":", label="Richardson extrapolation")
        except OscillatoryConvergenceError as err:
            line += f"no self-convergence order ({err})"
        reference = rows[0][2][name]["reference"]
        if reference is not None:
            errors = np.array([r[2][name]["error"] for r in rows])
            line += f"; error against the reference: order {observed_order(dx, errors).order:.2f}"
            ax.axhline(reference, color="k", ls="--", label="reference")
        print(line + f" (expected {next(m.expected_order for m in case.metrics if m.name == name)})")
        ax.plot(dx, values, "o-", label="SPH")
        ax.set_xlabel("dx (m)")
        ax.set_title(label, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    print(save_figure(fig, out / "soliton_convergence.png"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
