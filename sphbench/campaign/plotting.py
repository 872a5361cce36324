"""PNG plots of a result: every probe series (with the case's reference where it has one), the energy
budget, and the final particles coloured by pressure."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sphbench.core.eos import EquationOfState  # noqa: E402
from sphbench.run.result import atomic_target  # noqa: E402


def save_figure(fig, path: Path, tight: bool = False) -> Path:
    """Write a figure as PNG atomically (a reader never sees half a file) and close it; ``tight``: the image
    grows to hold what lies outside the axes (a legend beside them, long tick labels)."""
    path = Path(path)
    with atomic_target(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png", bbox_inches="tight" if tight else None)
    plt.close(fig)
    return path


def plot_result(result, outdir) -> list[Path]:
    from sphbench.cases import get_case

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    case = get_case(result.case)
    references = {}
    try:
        references = case.reference_curves(result)
    except Exception as err:  # data unavailable: plot the run alone, say why
        print(f"sphbench: reference curves unavailable: {err}")
    from sphbench.evaluation.user_reference import curves as user_curves
    references = dict(references)
    for name, drawn in user_curves(result).items():   # the user's measured series, over the probe
        references[name] = [*references.get(name, []), *drawn]
    paths = []
    for name, series in result.probes.items():
        fig, ax = plt.subplots(figsize=(7, 4))
        for k, label in enumerate(series.columns):
            ax.plot(series.time, series.as_2d()[:, k], label=f"SPH {label}")
        for (t_ref, v_ref, label), style in zip(references.get(name, []), ("k.", "r--", "g:", "m-.")):
            ax.plot(t_ref, v_ref, style, ms=3, label=label)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(f"{name} ({series.unit})" if series.unit else name)
        ax.set_title(f"{result.case}: {name}")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        paths.append(save_figure(fig, outdir / f"{result.case}_{name}.png"))
    energy = result.diagnostics.get("energy")
    if energy is not None:
        fig, ax = plt.subplots(figsize=(7, 4))
        values = energy.as_2d()
        for k, label in enumerate(energy.columns):
            ax.plot(energy.time, values[:, k] - values[0, k], label=label)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("E(t) - E(0) (J/m)")
        ax.set_title(f"{result.case}: energy budget")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        paths.append(save_figure(fig, outdir / f"{result.case}_energy.png"))
    fin = result.final_state
    if fin:
        pressure = particle_pressure(result.scene, fin)
        fig, ax = plt.subplots(figsize=(8, 5))
        dx = result.scene.get("dx", 0.01)
        xmin, xmax, ymin, ymax = result.scene.get("domain", (0.0, 1.0, 0.0, 1.0))
        # marker diameter about one particle spacing at this figure's scale (points^2)
        size = (0.8 * 6.0 * 72.0 * dx / max(xmax - xmin, ymax - ymin)) ** 2
        sc = ax.scatter(fin["x"], fin["y"], c=pressure, s=max(size, 0.5), cmap="viridis", linewidths=0)
        for wall in result.scene.get("walls", []):
            (x0, y0), (x1, y1) = wall["start"], wall["end"]
            ax.plot([x0, x1], [y0, y1], "k-", lw=1.5)
        fig.colorbar(sc, ax=ax, label="P (Pa)")
        ax.set_aspect("equal")
        ax.set_title(f"{result.case}: particles at t = {result.t_reached:.3f} s")
        paths.append(save_figure(fig, outdir / f"{result.case}_snapshot.png"))
    paths += case.extra_plots(result, outdir, save_figure)
    return paths


def particle_pressure(scene: dict, state: dict) -> np.ndarray:
    """Pressure of stored particles from the scene's EOS, each phase its own when there are several."""
    def eos_of(info):
        return EquationOfState(info.get("rho0", 1000.0), info.get("c0", 30.0), info.get("gamma", 7.0),
                               info.get("linear", False))
    phases = scene.get("phases") or []
    if len(phases) > 1 and "phase" in state:
        out = np.empty(state["rho"].size)
        for k, info in enumerate(phases):
            m = state["phase"] == k
            out[m] = eos_of(info).pressure(state["rho"][m])
        return out
    return eos_of(scene.get("eos", {})).pressure(state["rho"])
