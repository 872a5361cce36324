"""Long-time drift of a tank at rest: what a scheme lets grow where nothing should move.

A run of an at-rest case (``Case.at_rest``) counts as a drift run once it lasts LONG_RUN or more in units of
sqrt(H / g), H the still-water depth (the parameter ``Case.rest_depth`` names). Against t sqrt(g / H), one
line per scheme variant (the finest drift run of each), the report draws:
- the spurious speed, max |u| / sqrt(g H), from the run's diagnostics;
- the water's density band, (rho_max - rho_min) / rho0, from the snapshots, beside the exact hydrostatic
  band over the same heights (``references.hydrostatic``);
- the energy drift, (E(t) - E(0)) / E_pot(0), from the diagnostics' total energy;
- the particle disorder, the coefficient of variation of every particle's nearest-neighbour distance, from
  the snapshots: 0 on the initial lattice.
None of these has a bar: the page reports them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from sphbench.cases.base import G
from sphbench.cases.twophase import WATER
from sphbench.core.scheme import Scheme

LONG_RUN = 100.0   # t sqrt(g / H) from which a run of a tank at rest is a drift run (the goal: 200)


def is_drift_run(case, params: dict) -> bool:
    """Whether a run of the case with these resolved parameters is a drift run."""
    return bool(case.at_rest) and params["t_end"] * math.sqrt(G / params[case.rest_depth]) >= LONG_RUN


def drift_runs(case, summaries) -> dict:
    """{scheme label: summary} of the case's drift runs, the finest of each scheme."""
    chosen = {}
    for s in summaries:
        p = s["parameters"]
        if not is_drift_run(case, p):
            continue
        label = Scheme.variant_label(p)
        if label not in chosen or p["dx"] < chosen[label]["parameters"]["dx"]:
            chosen[label] = s
    return dict(sorted(chosen.items()))


def nearest_neighbour_disorder(xy: np.ndarray) -> float:
    """std / mean of every particle's distance to its nearest neighbour (0 on a square lattice)."""
    from scipy.spatial import cKDTree
    distance, _ = cKDTree(xy).query(xy, k=2)
    nearest = distance[:, 1]
    return float(nearest.std() / nearest.mean())


def exact_density_band(result, depth: float, dx: float) -> float:
    """(rho_max - rho_min) / rho0 of the run's water at rest over its particles' heights, dx/2 to depth - dx/2
    (``references.hydrostatic.HydrostaticColumn``, the EOS from the result's scene; an air layer's weight on
    the water, under 1e-3 of it, left out)."""
    from references.hydrostatic import HydrostaticColumn
    eos = result.scene["eos"]
    column = HydrostaticColumn(depth=depth, rho0=eos["rho0"], c0=eos["c0"], gamma=eos["gamma"],
                               eos="linear" if eos["linear"] else "tait", g=G)
    bottom, top = column.density(np.array([0.5 * dx, depth - 0.5 * dx]))
    return float((bottom - top) / eos["rho0"])


def drift_curves(result, depth: float) -> dict:
    """The four drift curves of one run: {name: (t sqrt(g/H), values)}."""
    clock = math.sqrt(G / depth)
    d = result.diagnostics
    speed, energy = d["max_speed"], d["energy"]
    total = energy.values[:, 3]
    curves = {
        "speed": (speed.time * clock, speed.values[:, 0] / math.sqrt(G * depth)),
        "energy": (energy.time * clock, (total - total[0]) / energy.values[0, 1]),
    }
    times, bands, disorder = [], [], []
    rho0 = result.scene["eos"]["rho0"]
    for snap in result.snapshots:
        rho = snap.arrays["rho"]
        if "phase" in snap.arrays:
            rho = rho[snap.arrays["phase"] == WATER]
        times.append(snap.time * clock)
        bands.append((rho.max() - rho.min()) / rho0)
        disorder.append(nearest_neighbour_disorder(np.column_stack((snap.arrays["x"], snap.arrays["y"]))))
    curves["density_band"] = (np.array(times), np.array(bands))
    curves["disorder"] = (np.array(times), np.array(disorder))
    return curves


PANELS = (("speed", "max |u| / sqrt(g H)", True), ("density_band", "water density band / rho0", False),
          ("energy", "(E - E(0)) / E_pot(0)", False), ("disorder", "nearest-neighbour distance std / mean", False))


def drift_section(case, summaries, figures: Path) -> list[str]:
    """The page's drift section (a table of the final values and one figure), or nothing without drift runs."""
    runs = drift_runs(case, summaries)
    if not runs:
        return []
    import matplotlib.pyplot as plt
    from sphbench.campaign.plotting import save_figure
    from sphbench.run.result import RunResult
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    lines = ["## Long-time drift of the tank at rest", "",
             f"Runs of {LONG_RUN:g} or more in units of sqrt(H / g) (`sphbench.campaign.drift`): the final "
             "values, reported (no bar).", "",
             "| scheme | dx | t sqrt(g/H) | max speed / sqrt(gH) | density band (exact) | energy drift | "
             "disorder | steps | loop time (s) |", "|---|---|---|---|---|---|---|---|---|"]
    band_drawn = False
    for label, summary in runs.items():
        result = RunResult.read(summary["path"])
        depth = summary["parameters"][case.rest_depth]
        curves = drift_curves(result, depth)
        for ax, (name, ylabel, log) in zip(axes.flat, PANELS):
            t, values = curves[name]
            (ax.semilogy if log else ax.plot)(t, np.maximum(values, 1e-12) if log else values, label=label)
            ax.set_ylabel(ylabel, fontsize=8)
        exact = exact_density_band(result, depth, summary["parameters"]["dx"])
        if not band_drawn:
            axes.flat[1].axhline(exact, color="k", ls="--", lw=0.8, label="exact hydrostatic band")
            band_drawn = True
        end = {name: (values[-1] if values.size else math.nan) for name, (_, values) in curves.items()}
        lines.append(f"| {label} | {summary['parameters']['dx']:g} | {curves['speed'][0][-1]:.4g} | "
                     f"{end['speed']:.3g} | {end['density_band']:.3g} ({exact:.3g}) | {end['energy']:.3g} | "
                     f"{end['disorder']:.3g} | {summary['steps']} | {summary['loop_time_s']:.0f} |")
    for ax in axes.flat:
        ax.grid(alpha=0.3, which="both")
    for ax in axes[1]:
        ax.set_xlabel("t sqrt(g / H)")
    axes.flat[0].legend(fontsize=7)
    axes.flat[1].legend(fontsize=7)
    fig.suptitle(f"{case.name}: long-time drift of the tank at rest", fontsize=10)
    path = save_figure(fig, figures / "drift.png")
    return lines + ["", f"![long-time drift]({case.name}/{path.name})", ""]
