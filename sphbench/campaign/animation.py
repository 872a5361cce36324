"""An animation of a result's snapshots (``sphbench plot FILE --animate``): the particles coloured by pressure,
phase or speed, the walls drawn, the time shown; MP4 with ffmpeg, else a GIF with pillow."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sphbench.campaign.plotting import particle_pressure, plt
from sphbench.run.result import atomic_target

COLOURS = ("pressure", "phase", "speed")


def _field(result, snap, colour):
    a = snap.arrays
    if colour == "phase":
        return a.get("phase", np.zeros(a["x"].size)), "phase (0 = water)"
    if colour == "speed":
        return np.hypot(a["u"], a["v"]), "|u| (m/s)"
    p = a["p"] if "p" in a else particle_pressure(result.scene, a)
    return p, "P (Pa)"


def _limits(result):
    """The walls' box and every snapshot's particles, with a margin of two spacings."""
    xs = [s.arrays["x"] for s in result.snapshots]
    ys = [s.arrays["y"] for s in result.snapshots]
    for wall in result.scene.get("walls", []):
        xs.append(np.array([wall["start"][0], wall["end"][0]]))
        ys.append(np.array([wall["start"][1], wall["end"][1]]))
    x, y = np.concatenate(xs), np.concatenate(ys)
    pad = 2.0 * result.scene.get("dx", 0.0)
    return x.min() - pad, x.max() + pad, y.min() - pad, y.max() + pad


def writer_kind(requested=None) -> str:
    """'mp4' where matplotlib finds ffmpeg, else 'gif' (pillow); ``requested`` forces one."""
    from matplotlib import animation
    if requested == "mp4" and not animation.writers.is_available("ffmpeg"):
        raise ValueError("--format mp4 needs ffmpeg on the PATH; use --format gif")
    if requested:
        return requested
    return "mp4" if animation.writers.is_available("ffmpeg") else "gif"


def animate_result(result, out, colour="pressure", fps=10, kind=None) -> Path:
    """Write the animation of ``result``'s snapshots to ``out`` (suffix set by the writer); returns the path."""
    from matplotlib import animation
    if colour not in COLOURS:
        raise ValueError(f"--colour must be one of {', '.join(COLOURS)}, got {colour!r}")
    if not result.snapshots:
        raise ValueError("the result has no snapshots to animate (run with --set snapshots=N, N >= 2)")
    kind = writer_kind(kind)
    out = Path(out).with_suffix("." + kind)
    values = [_field(result, s, colour)[0] for s in result.snapshots]
    lo = min(float(np.min(v)) for v in values)
    hi = max(float(np.max(v)) for v in values)
    xmin, xmax, ymin, ymax = _limits(result)
    width = 8.0
    height = min(max(width * (ymax - ymin) / (xmax - xmin), 2.5), 8.0) + 1.0
    fig, ax = plt.subplots(figsize=(width, height))
    dx = result.scene.get("dx", 0.01)
    size = max((0.8 * width * 72.0 * dx / (xmax - xmin)) ** 2, 0.5)   # a marker about one spacing wide
    first = result.snapshots[0]
    dots = ax.scatter(first.arrays["x"], first.arrays["y"], c=values[0], s=size, vmin=lo, vmax=hi, cmap="viridis",
                      linewidths=0)
    for wall in result.scene.get("walls", []):
        (x0, y0), (x1, y1) = wall["start"], wall["end"]
        moving = (wall.get("motion") or {}).get("kind", "fixed") not in ("fixed", "Fixed")
        ax.plot([x0, x1], [y0, y1], "k--" if moving else "k-", lw=1.5,
                label="moving wall, drawn at t = 0" if moving else None)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=8)
    fig.colorbar(dots, ax=ax, label=_field(result, first, colour)[1])
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    title = ax.set_title("")

    def frame(k):
        snap = result.snapshots[k]
        dots.set_offsets(np.column_stack((snap.arrays["x"], snap.arrays["y"])))
        dots.set_array(values[k])
        title.set_text(f"{result.case}: t = {snap.time:.4f} s")
        return dots, title

    movie = animation.FuncAnimation(fig, frame, frames=len(result.snapshots), blit=False)
    writer = animation.FFMpegWriter(fps=fps) if kind == "mp4" else animation.PillowWriter(fps=fps)
    with atomic_target(out) as tmp:
        movie.save(str(tmp), writer=writer, dpi=100)
    plt.close(fig)
    return out
