"""Whether a wall-pressure reading is acoustic or hydrodynamic: two runs that differ only in sound speed.

Water meeting a wall at speed U in a weakly compressible model raises a water-hammer spike of rho c0 U
(Joukowsky), which lasts about 2 L / c0 (L the length of water brought to rest) and scales with the model's
sound speed c0, chosen for the time step (about ten times the flow's speed), not the water's 1500 m/s: the
spike is the model's, and a transducer of the real flow does not read it. The hydrodynamic pressure of the
impact (the flow turning: of order rho U^2) does not depend on c0. A peak P = A c0 + B read at two sound
speeds gives both parts exactly: A = (P_a - P_b) / (c0_a - c0_b), and the acoustic share of the peak at c0_a
is A c0_a / P_a. A share above one half says the reading is mostly the model's acoustics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sphbench.run.probes import first_order_response

ACOUSTIC_MAJORITY = 0.5   # a peak whose acoustic share is above this is "acoustic"


@dataclass(frozen=True)
class SoundSpeedSplit:
    """A peak read at two sound speeds, split into its acoustic (proportional to c0) and hydrodynamic parts."""

    c0: tuple          # (c0_a, c0_b), m/s
    peak: tuple        # (P_a, P_b), Pa
    acoustic_slope: float   # A = dP / dc0, Pa s/m: rho U for a water hammer
    hydrodynamic: float     # B, Pa: the part that does not change with c0

    @property
    def acoustic_share(self) -> float:
        """A c0_a / P_a: the fraction of the first run's peak that scales with the sound speed."""
        return self.acoustic_slope * self.c0[0] / self.peak[0] if self.peak[0] else math.nan

    @property
    def verdict(self) -> str:
        share = self.acoustic_share
        if not math.isfinite(share):
            return "undetermined"
        return "acoustic" if share > ACOUSTIC_MAJORITY else "hydrodynamic"

    def implied_speed(self, rho0: float) -> float:
        """A / rho0: the speed U of a water hammer rho0 c0 U that the acoustic part amounts to (m/s)."""
        return self.acoustic_slope / rho0


def split_by_sound_speed(peak_a: float, c0_a: float, peak_b: float, c0_b: float) -> SoundSpeedSplit:
    """The split of a peak read at sound speeds ``c0_a`` and ``c0_b`` (module docstring); ValueError unless
    the sound speeds differ and the peaks are finite."""
    for name, value in (("peak_a", peak_a), ("peak_b", peak_b), ("c0_a", c0_a), ("c0_b", c0_b)):
        if not math.isfinite(value):
            raise ValueError(f"{name}: must be finite, got {value!r}")
    if not (c0_a > 0 and c0_b > 0) or math.isclose(c0_a, c0_b, rel_tol=1e-6):
        raise ValueError(f"c0: the two runs need two different positive sound speeds, got {c0_a:g} and {c0_b:g} m/s")
    slope = (peak_a - peak_b) / (c0_a - c0_b)
    return SoundSpeedSplit((c0_a, c0_b), (peak_a, peak_b), slope, peak_a - slope * c0_a)


def peak_in(t, p, window=None) -> tuple[float, float]:
    """(time, value) of the largest finite sample with window[0] <= t <= window[1] (the whole series by
    default); ValueError where there is none."""
    t = np.asarray(t, dtype=float)
    p = np.asarray(p, dtype=float)
    keep = np.isfinite(p)
    if window is not None:
        keep &= (t >= window[0]) & (t <= window[1])
    if not keep.any():
        where = "" if window is None else f" in [{window[0]:g}, {window[1]:g}] s"
        raise ValueError(f"window: no finite pressure sample{where}")
    k = int(np.flatnonzero(keep)[np.argmax(p[keep])])
    return float(t[k]), float(p[k])


def transducer_reading(t, p, tau: float) -> np.ndarray:
    """What a first-order transducer of time constant ``tau`` (s) reads of the series ``p`` sampled at ``t``
    (linear between samples), starting in equilibrium with the first sample: the same response as a
    ``WallSensor`` probe's ``response_time``, for a series another code wrote."""
    t = np.asarray(t, dtype=float)
    p = np.asarray(p, dtype=float)
    if not tau > 0:
        raise ValueError(f"tau: a transducer's time constant must be > 0 s, got {tau!r}")
    out = np.empty_like(p)
    out[0] = p[0]
    for k in range(1, p.size):
        out[k] = first_order_response(out[k - 1], p[k - 1], p[k], t[k] - t[k - 1], tau)
    return out


# the parameters through which the cases set their sound speed, and the time step that follows from it
SOUND_SPEED_PARAMETERS = ("c0", "sound_speed_factor", "c_water_factor", "background_ratio", "dt")


def _c0(result) -> float:
    return float(result.scene["eos"]["c0"])


def wall_sensors(result) -> list[str]:
    """The names of a result's wall-pressure sensors (``WallSensor`` probes, built-in or ``--probe pressure``)."""
    return [p["name"] for p in result.scene.get("probes", []) if p.get("kind") == "WallSensor"]


def compare_sound_speeds(a, b, probes=None, window=None) -> list[dict]:
    """For each wall sensor of two results of one set-up that differ only in sound speed, the peak's split
    (``split_by_sound_speed``): rows of probe, c0, peak time and value per run, acoustic share, implied speed
    and verdict. ValueError naming what does not match."""
    if a.case != b.case:
        raise ValueError(f"results: one set-up at two sound speeds is needed, got cases {a.case!r} and {b.case!r}")
    differ = sorted(k for k in set(a.parameters) | set(b.parameters)
                    if k not in SOUND_SPEED_PARAMETERS and a.parameters.get(k) != b.parameters.get(k))
    if differ:
        raise ValueError("results: they differ in more than the sound speed: " + ", ".join(
            f"{k} = {a.parameters.get(k)!r} and {b.parameters.get(k)!r}" for k in differ))
    names = list(probes) if probes else wall_sensors(a)
    if not names:
        raise ValueError("--probe: the results have no wall-pressure sensor; name a pressure probe")
    rows = []
    for name in names:
        for r in (a, b):
            if name not in r.probes:
                raise ValueError(f"--probe: {name!r} is not a probe of the result of {r.case}; it has "
                                 + ", ".join(sorted(r.probes)))
        (ta, pa), (tb, pb) = (peak_in(r.probes[name].time, np.asarray(r.probes[name].values, float)
                                      .reshape(r.probes[name].time.size, -1)[:, 0], window) for r in (a, b))
        split = split_by_sound_speed(pa, _c0(a), pb, _c0(b))
        rows.append({"probe": name, "c0": split.c0, "peak_time": (ta, tb), "peak": split.peak,
                     "acoustic_share": split.acoustic_share,
                     "implied_speed": split.implied_speed(float(a.scene["eos"]["rho0"])),
                     "verdict": split.verdict})
    return rows
