"""Probes a user adds to any case, written as text: recorded in the result file and exported, never scored.

    gauge:x=2.5                          water height at x (a wire gauge: the wetted length of the vertical
                                         line from the floor under x up to the lid over it, or to the
                                         domain's top), m
    pressure:x=3.22,y=0.16,size=0.09     mean pressure over a sensor of that size (m, along the wall) centred
                                         at (x, y), which must lie on one of the scene's walls, Pa
    pressure:x=3.22,y=0.16,response=1e-3 the same, and beside it (column NAME_transducer) what a transducer of
                                         that first-order time constant (s) reads; sample faster than it
                                         (--set probe_interval=...) to resolve what it filters
    point:x=1,y=0.2                      velocity, pressure and density at (x, y) by SPH interpolation

Every kind takes an optional ``name=`` (default: the kind and coordinates, e.g. ``gauge_x2.5``): a letter, then
letters, digits, '_', '.' or '-', at most NAME_LENGTH characters in all, so that the file names ``export`` and
``plot`` make of it always work. A text that cannot be read (unknown kind or key, a key given twice, missing
coordinate, a number that is not one, a point outside the domain, a gauge over no floor, a pressure point
off every wall) raises ``ProbeSpecError``, one line naming the probe.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from sphbench.run.probes import Probe, WallSensor, WireGauge

# kind -> (required coordinates, optional keys)
KINDS = {
    "gauge": (("x",), ("name",)),
    "pressure": (("x", "y"), ("size", "response", "name")),
    "point": (("x", "y"), ("name",)),
}
NAME_LENGTH = 64   # a point probe adds "_velocity" and export "CASE_" + ".csv": far below a file name's 255
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_.-]*$")


class ProbeSpecError(ValueError):
    """A user probe's text that cannot be used; the message names the probe."""


@dataclass(frozen=True)
class ProbeSpec:
    text: str
    kind: str
    values: dict     # coordinate or size -> float
    name: str


def parse_probe(text: str) -> ProbeSpec:
    """``KIND:key=value,...`` -> ProbeSpec (coordinates checked for presence and finiteness only)."""
    where = f"--probe {text!r}"
    kind, sep, rest = text.partition(":")
    kind = kind.strip()
    if kind not in KINDS:
        raise ProbeSpecError(f"{where}: unknown kind {kind!r}; expected one of {', '.join(KINDS)} "
                             "(e.g. gauge:x=2.5)")
    required, optional = KINDS[kind]
    fields = {}
    for item in filter(None, (part.strip() for part in rest.split(","))) if sep else ():
        key, eq, value = item.partition("=")
        key = key.strip()
        if not eq:
            raise ProbeSpecError(f"{where}: {item!r} is not KEY=VALUE")
        if key not in required + optional:
            raise ProbeSpecError(f"{where}: unknown key {key!r}; {kind} takes {', '.join(required + optional)}")
        if key in fields:
            raise ProbeSpecError(f"{where}: {key} is given twice ({fields[key]!r} and {value.strip()!r}); give "
                                 "it once")
        fields[key] = value.strip()
    missing = [k for k in required if k not in fields]
    if missing:
        raise ProbeSpecError(f"{where}: missing {', '.join(missing)} (a {kind} needs {', '.join(required)})")
    values = {}
    for key in required + ("size", "response"):
        if key in fields:
            try:
                values[key] = float(fields[key])
            except ValueError:
                raise ProbeSpecError(f"{where}: {key} must be a number, got {fields[key]!r}") from None
            if not math.isfinite(values[key]):
                raise ProbeSpecError(f"{where}: {key} must be finite, got {fields[key]!r}")
    if "size" in values and values["size"] <= 0:
        raise ProbeSpecError(f"{where}: size must be > 0 m, got {values['size']:g}")
    if "response" in values and values["response"] <= 0:
        raise ProbeSpecError(f"{where}: response must be > 0 s (a transducer's time constant), got "
                             f"{values['response']:g}")
    # a generated name drops the exponent's '+' (1e+09 -> 1e09): a number far off is refused by the domain,
    # not by its name
    name = fields.get("name") or kind + "_" + "_".join(f"{k}{values[k]:g}".replace("+", "") for k in required)
    if len(name) > NAME_LENGTH:
        raise ProbeSpecError(f"{where}: the name is {len(name)} characters long; at most {NAME_LENGTH}")
    if not _NAME.match(name):
        raise ProbeSpecError(f"{where}: name {name!r} must start with a letter and hold only letters, digits, "
                             "'_', '.' and '-'")
    return ProbeSpec(text, kind, values, name)


@dataclass
class PointSample(Probe):
    """One field (``u``, ``v``, ``p`` or ``rho``) at one point by Shepard interpolation; NaN where the point
    is outside the fluid (colour < 1/2)."""

    name: str
    x: float
    y: float
    fields: tuple = ("u", "v")
    unit: str = "m/s"

    @property
    def columns(self):
        return [f"{self.name}_{f}" for f in self.fields]

    def evaluate(self, ctx):
        out = np.empty(len(self.fields))
        for k, f in enumerate(self.fields):
            value, colour = ctx.sample([self.x], [self.y], f)
            out[k] = value[0] if colour[0] >= 0.5 else math.nan
        return out

    def describe(self):
        return {**super().describe(), "point": [self.x, self.y], "fields": list(self.fields)}


def _inside(scene, spec, x, y=None):
    xmin, xmax, ymin, ymax = scene.domain
    if not xmin <= x <= xmax or (y is not None and not ymin <= y <= ymax):
        at = f"x = {x:g}" if y is None else f"({x:g}, {y:g})"
        raise ProbeSpecError(f"--probe {spec.text!r}: {at} m is outside the scene's domain x in [{xmin:g}, "
                             f"{xmax:g}], y in [{ymin:g}, {ymax:g}] m")


def _wall_at(scene, spec):
    """(wall, distance along it from its start) of the wall that (x, y) lies on, within a tenth of dx."""
    px, py = spec.values["x"], spec.values["y"]
    best = None
    for wall in scene.walls:
        rel = np.array([px - wall.start[0], py - wall.start[1]])
        s = float(rel @ wall.tangent)
        off = abs(float(rel @ wall.normal))
        if -1e-12 <= s <= wall.length + 1e-12 and off <= 0.1 * scene.dx and (best is None or off < best[2]):
            best = (wall, s, off)
    if best is None:
        names = ", ".join(f"{w.name or '?'} ({w.start[0]:g}, {w.start[1]:g})-({w.end[0]:g}, {w.end[1]:g})"
                          for w in scene.walls)
        raise ProbeSpecError(f"--probe {spec.text!r}: ({px:g}, {py:g}) m lies on no wall (within 0.1 dx); "
                             f"walls: {names}")
    return best[0], best[1]


def _height_on(wall, x):
    """y of ``wall`` at abscissa x, or None where the wall is vertical or does not span x."""
    (x0, y0), (x1, y1) = wall.start, wall.end
    if x0 == x1 or not min(x0, x1) <= x <= max(x0, x1):
        return None
    return y0 + (x - x0) / (x1 - x0) * (y1 - y0)


def gauge_line(scene, spec):
    """(bottom, top) of a gauge's vertical line at x: from the floor under x (the highest wall there with the
    fluid above it) up to the lowest wall above the floor with the fluid below it (a lid), or to the domain's
    top; across the whole domain in a scene without walls. The line never enters a wall or the ghosts behind
    it, which would read as water."""
    x = spec.values["x"]
    _, _, ymin, ymax = scene.domain
    if not scene.walls:   # a free jet: no floor, and no ghosts to read through
        return ymin, ymax
    crossings = [(y, wall.normal[1]) for wall in scene.walls if (y := _height_on(wall, x)) is not None]
    floors = [y for y, up in crossings if up > 0.0]
    if not floors:
        raise ProbeSpecError(f"--probe {spec.text!r}: there is no floor under x = {x:g} m (no wall there with "
                             "the fluid above it)")
    bottom = max(floors)
    lids = [y for y, up in crossings if up < 0.0 and y > bottom]
    return bottom, min(lids, default=ymax)


def build_probes(spec: ProbeSpec, scene) -> list[Probe]:
    """The probe objects of one spec on ``scene`` (checked against its domain and walls)."""
    v = spec.values
    if spec.kind == "gauge":
        _inside(scene, spec, v["x"])
        bottom, top = gauge_line(scene, spec)
        return [WireGauge(spec.name, v["x"], bottom, top, 0.1 * scene.dx)]
    _inside(scene, spec, v["x"], v["y"])
    if spec.kind == "pressure":
        wall, centre = _wall_at(scene, spec)
        size = v.get("size", scene.dx)
        if centre - 0.5 * size < -1e-12 or centre + 0.5 * size > wall.length + 1e-12:
            raise ProbeSpecError(f"--probe {spec.text!r}: a sensor {size:g} m long centred there overhangs the "
                                 f"wall {wall.name!r} ({wall.length:g} m long, centre at {centre:g} m from its "
                                 "start)")
        if not wall.name:
            raise ProbeSpecError(f"--probe {spec.text!r}: the wall there has no name to attach a sensor to")
        return [WallSensor(spec.name, wall.name, centre, size, response_time=v.get("response", 0.0))]
    return [PointSample(f"{spec.name}_velocity", v["x"], v["y"], ("u", "v"), "m/s"),
            PointSample(f"{spec.name}_pressure", v["x"], v["y"], ("p",), "Pa"),
            PointSample(f"{spec.name}_density", v["x"], v["y"], ("rho",), "kg/m^3")]


def add_user_probes(scene, texts) -> list[str]:
    """Parse ``texts``, append their probes to ``scene`` and record the texts in its metadata (so a rerun
    repeats them); returns the names of the probes added."""
    texts = list(texts or ())
    if not texts:
        return []
    scene.probes = list(scene.probes)
    taken = {p.name for p in scene.probes}
    added = []
    for text in texts:
        spec = parse_probe(text)
        for probe in build_probes(spec, scene):
            if probe.name in taken:
                raise ProbeSpecError(f"--probe {text!r}: the name {probe.name!r} is already a probe of this "
                                     "scene; give another with name=")
            taken.add(probe.name)
            scene.probes.append(probe)
            added.append(probe.name)
    scene.metadata = {**scene.metadata, "user_probes": texts}
    return added
