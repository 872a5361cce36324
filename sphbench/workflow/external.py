"""Score any code's results: a folder of CSV files and a manifest, read into the :class:`RunResult` that the
case's own ``score()`` reads unchanged, so another code's run gets the same metrics, bars and verdicts as a
sphbench run (``sphbench score CASE --external DIR [DIR ...]``).

The folder (the interchange format; what each case reads is declared once, ``Case.inputs``, and printed by
``sphbench describe CASE --inputs``)::

    manifest.toml          the case, its parameters, the code, the resolution, the cost (below)
    <probe>.csv            one per probe the case reads, in ``sphbench export``'s layout: '#' comment lines,
                           then the header ``time_s,<column> [<unit>],...`` and one row per sample
                           (``<case>_<probe>.csv``, the name ``sphbench export`` writes, is read too)
    <probe>_points.csv     where a probe has one column per sensor point (the jet's wall pressure): the
                           header ``x [m],y [m]`` and one row per column of <probe>.csv, in order
    <diagnostic>.csv       a diagnostic series a case reads (the two-phase dam break's energy), as a probe;
                           or the columns of ``diagnostics.csv`` / ``<case>_diagnostics.csv``, the table
                           ``sphbench export`` writes (labels ``<column>`` or ``<series>.<column>``)
    final_state.csv        the particles at the end of the run: the header ``x [m],y [m],u [m/s],v [m/s],
                           rho [kg/m^3],phase,...`` (no time column) and one row per particle
    snapshots/NNN.csv      particle snapshots, each as final_state.csv with a comment ``# time_s: T``

``manifest.toml`` (a template: the values are placeholders)::

    case = "dambreak"
    omit = ["front"]                # optional: inputs this run does not provide (their metrics: not scored)

    [code]
    name = "MySPH"                  # required
    version = "1.0"                 # required; any other key (scheme = "...", url = "...") is kept

    [run]
    dx = 0.012                      # required, m: the initial spacing (the case's parameter dx; [parameters]
                                    # may repeat it, equal)
    particles = 100000              # required (0 where not known)
    wall_time_s = 3600.0            # required (0 where not known)
    hardware = "1 GPU, model ..."   # required: the GPU or the CPU it ran on
    cores = 16                      # optional: CPU cores (and/or gpus = 1)
    t_reached = 2.1                 # optional: the simulated time reached (default: the parameter t_end)

    [parameters]                    # the case's parameters the run used (sphbench describe CASE); the rest
    t_end = 2.1                     # are the case's defaults, and all are checked against its ranges

    [scheme]                        # optional: the code's own numerical scheme, recorded as given (sphbench's
    kernel = "Wendland C2"          # kernel, diffusion, viscosity, cfl... are not the run's: they go here,
    cfl = 0.2                       # never in [parameters])

Columns are found by their labels (``describe --inputs``); a file with one value column for an input of one
may label it freely, and a column the case does not read may be left out (optional ones: NaN). Units are never
converted: a column must be in exactly the unit the case reads, a sphbench series' combined unit (``"m, m/s,
m^2"``) is accepted for each of its columns, and a dimensionless column has no unit (or ``[-]``). Time must be
finite and strictly increasing; NaN in a value column is kept and scored as the case scores NaN (a gauge that
finds no water); an empty cell is NaN; inf is refused. An omitted input is scored as zeros and the metrics it
feeds are then reported as not scored; so are those of a series that cannot be scored as given (with the
reason): one that does not cover the span the case scores (``InputSpec.span``), is sampled more coarsely than
the case needs (``InputSpec.every``: its median interval), or holds no value but NaN. Every other problem is an :class:`ExternalInputError`, one line naming the file and what is wrong.

:func:`export_external` writes a sphbench result (or any :class:`RunResult`) as such a folder.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sphbench.evaluation.tables import ExternalInputError, read_table
from sphbench.run.config import parameter_table
from sphbench.run.result import RunResult, Series, Snapshot, safe_file_name, atomic_target
from sphbench.run.schema import read_utf8

MANIFEST = "manifest.toml"
FINAL_STATE = "final_state.csv"
SNAPSHOTS = "snapshots"
DIAGNOSTICS = "diagnostics.csv"
POINTS_SUFFIX = "_points.csv"
SNAPSHOT_TIME = "time_s"   # the comment key of a snapshot's time: ``# time_s: 1.25``

TOP_KEYS = ("case", "code", "run", "parameters", "scheme", "omit")
# sphbench's numerical choices among a case's parameters: another code's scheme is its own ([scheme])
SCHEME_KEYS = ("kernel", "diffusion", "delta", "viscosity", "cfl", "dt", "reinit_every", "snapshots")
RUN_KEYS = ("dx", "particles", "wall_time_s", "hardware", "cores", "gpus", "t_reached")
RUN_REQUIRED = ("dx", "particles", "wall_time_s", "hardware")
DIMENSIONLESS = ("", "-", "1")
INTEGER_ARRAYS = ("phase", "id")
# how many samples an omitted time series is replaced by (its metrics are then reported as not scored)
_PLACEHOLDER_SAMPLES = 101


# --------------------------------------------------------------------------------------------- manifest
@dataclass
class Manifest:
    """The manifest of an external run."""

    path: Path
    case: str
    parameters: dict
    code: dict
    run: dict
    omit: tuple = ()
    scheme: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        """``code version (hardware)``: how the run is named in tables and plots."""
        return f"{self.code['name']} {self.code['version']} ({self.run['hardware']})"

    def describe(self) -> dict:
        return {"manifest": str(self.path), "code": dict(self.code), "run": dict(self.run),
                "scheme": dict(self.scheme), "omit": list(self.omit), "label": self.label}


def _number(path, key, value, kind=float, low=None, inclusive=True):
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if kind is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    if ok:
        value = kind(value)
        ok = math.isfinite(value) and (low is None or (value >= low if inclusive else value > low))
    if not ok:
        what = "an integer" if kind is int else "a finite number"
        bound = "" if low is None else f" {'>=' if inclusive else '>'} {low:g}"
        raise ExternalInputError(f"{path}: {key} must be {what}{bound}, got {value!r}")
    return value


def read_manifest(folder) -> Manifest:
    """The folder's ``manifest.toml``, checked for its keys and their types (not yet against the case)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ExternalInputError(f"{folder}: not a directory (an external run is a folder with {MANIFEST})")
    path = folder / MANIFEST
    if not path.is_file():
        raise ExternalInputError(f"{path}: no such file (every external run folder needs its manifest)")
    try:
        data = tomllib.loads(read_utf8(path, ExternalInputError))
    except tomllib.TOMLDecodeError as err:
        raise ExternalInputError(f"{path}: not valid TOML: {err}") from None
    unknown = sorted(set(data) - set(TOP_KEYS))
    if unknown:
        raise ExternalInputError(f"{path}: unknown key {unknown[0]!r}; allowed: {', '.join(TOP_KEYS)}")
    if not isinstance(data.get("case"), str) or not data["case"]:
        raise ExternalInputError(f"{path}: 'case' must be given as a string (sphbench list names the cases)")
    for table in ("code", "run"):
        if not isinstance(data.get(table), dict):
            raise ExternalInputError(f"{path}: the table [{table}] is missing")
    code = dict(data["code"])
    for key in ("name", "version"):
        if not isinstance(code.get(key), str) or not code[key].strip():
            raise ExternalInputError(f"{path}: [code] {key} must be given as a non-empty string")
    run = dict(data["run"])
    unknown = sorted(set(run) - set(RUN_KEYS))
    if unknown:
        raise ExternalInputError(f"{path}: unknown key [run] {unknown[0]}; allowed: {', '.join(RUN_KEYS)}")
    missing = [k for k in RUN_REQUIRED if k not in run]
    if missing:
        raise ExternalInputError(f"{path}: [run] lacks {', '.join(missing)} (required: {', '.join(RUN_REQUIRED)})")
    run["dx"] = _number(path, "[run] dx", run["dx"], low=0.0, inclusive=False)
    run["particles"] = _number(path, "[run] particles", run["particles"], int, low=0)
    run["wall_time_s"] = _number(path, "[run] wall_time_s", run["wall_time_s"], low=0.0)
    if not isinstance(run["hardware"], str) or not run["hardware"].strip():
        raise ExternalInputError(f"{path}: [run] hardware must be a non-empty string (the GPU or CPU it ran on)")
    for key in ("cores", "gpus"):
        if key in run:
            run[key] = _number(path, f"[run] {key}", run[key], int, low=0)
    if "t_reached" in run:
        run["t_reached"] = _number(path, "[run] t_reached", run["t_reached"], low=0.0, inclusive=False)
    params = parameter_table(data, str(path), ExternalInputError)
    numerical = [k for k in SCHEME_KEYS if k in params]
    if numerical:
        raise ExternalInputError(f"{path}: [parameters] {numerical[0]} is sphbench's numerical scheme, not the "
                                 "case's; give the code's own in [scheme]")
    scheme = data.get("scheme", {})
    if not isinstance(scheme, dict) or not all(isinstance(v, (str, int, float, bool, list)) for v in scheme.values()):
        raise ExternalInputError(f"{path}: [scheme] must be a table of plain values (kernel = \"...\", cfl = 0.2)")
    if "dx" in params:
        if isinstance(params["dx"], bool) or not isinstance(params["dx"], (int, float)) or \
                not math.isclose(float(params["dx"]), run["dx"], rel_tol=1e-12):
            raise ExternalInputError(f"{path}: [parameters] dx = {params['dx']!r} differs from [run] dx = "
                                     f"{run['dx']:g}")
    params["dx"] = run["dx"]
    omit = data.get("omit", [])
    if not isinstance(omit, list) or not all(isinstance(o, str) for o in omit):
        raise ExternalInputError(f"{path}: 'omit' must be a list of input names such as [\"front\"]")
    return Manifest(path, data["case"], params, code, run, tuple(omit), dict(scheme))


def _unit_ok(unit, column, spec) -> bool:
    if unit == column.unit:
        return True
    if spec.series_unit and unit == spec.series_unit:
        return True
    return column.unit in DIMENSIONLESS and unit in DIMENSIONLESS


def _check_unit(table, j, column, spec):
    unit = table.units[j]
    if not _unit_ok(unit, column, spec):
        shown = f"in {unit!r}" if unit else "without a unit"
        need = f"{column.unit!r}" if column.unit else "no unit (dimensionless)"
        raise ExternalInputError(f"{table.path}: column {table.labels[j]!r} is {shown}; the case reads it in "
                                 f"{need} (units are not converted)")


def _columns(table, spec, prefixes=("",)) -> np.ndarray:
    """The declared columns of ``spec`` from ``table`` (rows x columns; an absent optional column is NaN),
    unit-checked. A label is the column's name, or with one of ``prefixes`` (``energy.total``)."""
    n = table.data.shape[0]
    values = np.full((n, len(spec.columns)), math.nan)
    for k, column in enumerate(spec.columns):
        j = next((table.index(p + column.name) for p in prefixes if p + column.name in table.labels), None)
        if j is None and len(spec.columns) == 1 and len(table.labels) == 2 and prefixes == ("",):
            j = 1   # a file of one value column for an input of one: its label is free
        if j is None:
            if column.required:
                have = ", ".join(table.labels[1:]) or "none"
                raise ExternalInputError(f"{table.path}: no column {column.name!r} (the case reads "
                                         f"{column.name} [{column.unit or '-'}] for "
                                         f"{', '.join(spec.metrics)}; columns: {have})")
            continue
        _check_unit(table, j, column, spec)
        values[:, k] = table.data[:, j]
    return values


# -------------------------------------------------------------------------------------------- inputs
def _find(folder, case, name):
    """The file of an input: ``<name>.csv`` or ``<case>_<name>.csv`` (None if neither; both is an error)."""
    found = [folder / safe_file_name(f) for f in (f"{name}.csv", f"{case}_{name}.csv")]
    found = [p for p in found if p.is_file()]
    if len(found) > 1:
        raise ExternalInputError(f"{found[1]}: {found[0].name} holds the same input {name!r}; keep one")
    return found[0] if found else None


def _candidates(case, name, suffix=".csv") -> str:
    return f"{safe_file_name(name + suffix)} or {safe_file_name(f'{case}_{name}{suffix}')}"


def _series_from(table, spec, prefixes=("",), drop_empty=False) -> Series:
    values = _columns(table, spec, prefixes)
    time = table.data[:, 0]
    if drop_empty:   # a row of the shared diagnostics table where this series has no sample
        keep = ~np.all(np.isnan(values), axis=1)
        time, values = time[keep], values[keep]
        if not time.size:
            raise ExternalInputError(f"{table.path}: the columns of {spec.name!r} hold no sample")
    units = {c.unit for c in spec.columns}
    unit = spec.series_unit or (units.pop() if len(units) == 1 else "")
    return Series(spec.name, time, values, columns=[c.name for c in spec.columns], unit=unit, description=spec.doc)


def _points_probe(folder, case, spec, table) -> tuple[Series, list]:
    """A probe with one column per sensor point and its points file."""
    for j in range(1, len(table.labels)):
        _check_unit(table, j, spec.columns[0], spec)
    if len(table.labels) < 2:
        raise ExternalInputError(f"{table.path}: no value column (one per sensor point)")
    path = _find(folder, case, spec.name + POINTS_SUFFIX[:-4])
    if path is None:
        raise ExternalInputError(f"{folder / safe_file_name(spec.name + POINTS_SUFFIX)}: no such file (the sensor "
                                 f"points of {table.path.name}: x [m], y [m], one row per column)")
    pts = read_table(path, time=False)
    xy = []
    for axis in ("x", "y"):
        j = pts.index(axis)
        if j is None:
            raise ExternalInputError(f"{path}: no column {axis!r} (the header must be x [m],y [m])")
        if pts.units[j] != "m":
            raise ExternalInputError(f"{path}: column {axis!r} is in {pts.units[j]!r}; the case reads it in 'm' "
                                     "(units are not converted)")
        xy.append(pts.data[:, j])
    xy = np.column_stack(xy)
    if not np.isfinite(xy).all():
        raise ExternalInputError(f"{path}: the points must be finite numbers")
    k = len(table.labels) - 1
    if xy.shape[0] != k:
        raise ExternalInputError(f"{path}: {xy.shape[0]} points, but {table.path.name} has {k} value columns "
                                 "(one point per column, in order)")
    series = Series(spec.name, table.data[:, 0], table.data[:, 1:], columns=table.labels[1:],
                    unit=spec.columns[0].unit, description=spec.doc)
    return series, xy.tolist()


def _particles(table, spec) -> dict:
    """The particle arrays of a final state or snapshot: the declared ones unit-checked, the others as given."""
    arrays = {}
    declared = {c.name: c for c in spec.columns}
    for j, label in enumerate(table.labels):
        column = declared.get(label)
        if column is not None:
            _check_unit(table, j, column, spec)
        arrays[label] = table.data[:, j].copy()
    for column in spec.columns:
        if column.required and column.name not in arrays:
            raise ExternalInputError(f"{table.path}: no column {column.name!r} (the case reads "
                                     f"{column.name} [{column.unit or '-'}] for {', '.join(spec.metrics)}; "
                                     f"columns: {', '.join(table.labels)})")
    for name in INTEGER_ARRAYS:
        if name in arrays:
            a = arrays[name]
            if not (np.isfinite(a).all() and np.array_equal(a, np.round(a))):
                raise ExternalInputError(f"{table.path}: column {name!r} must hold integers"
                                         + (" (0 water, 1 air)" if name == "phase" else ""))
            arrays[name] = a.astype(np.int64)
    return arrays


def _snapshots(directory, spec) -> list:
    files = sorted(p for p in directory.iterdir() if p.suffix == ".csv" and p.is_file())
    snaps = []
    for path in files:
        table = read_table(path, time=False)
        times = [c.split(":", 1)[1].strip() for c in table.comments
                 if c.split(":", 1)[0].strip() == SNAPSHOT_TIME and ":" in c]
        if len(times) != 1:
            raise ExternalInputError(f"{path}: needs one comment line '# {SNAPSHOT_TIME}: T' (the snapshot's time "
                                     "in s)")
        try:
            t = float(times[0])
        except ValueError:
            raise ExternalInputError(f"{path}: '# {SNAPSHOT_TIME}: {times[0]}' is not a number") from None
        if not math.isfinite(t):
            raise ExternalInputError(f"{path}: the snapshot's time must be finite, got {times[0]}")
        snaps.append((t, path, Snapshot(t, _particles(table, spec))))
    snaps.sort(key=lambda s: s[0])
    for (t0, p0, _), (t1, p1, _) in zip(snaps, snaps[1:]):
        if t1 == t0:
            raise ExternalInputError(f"{p1}: the same time ({t1!r} s) as {p0.name}")
    return [s for _, _, s in snaps]


def _why_unscorable(series, spec, where) -> str | None:
    """Why the case cannot score ``series`` (from the file ``where``) as given, or None: it holds no value but
    NaN, is sampled more coarsely than ``spec.every`` (its median interval) or misses part of the span the
    case scores (``spec.span``, to within one such interval: the case's windows are set by its t_end, so a
    run that stopped early is not scored on them)."""
    values = series.as_2d()
    required = [k for k, c in enumerate(spec.columns) if c.required] if not spec.points else None
    held = values if required is None or values.shape[1] != len(spec.columns) else values[:, required]
    if not np.isfinite(held).any():
        return f"{where} holds no value but NaN"
    t = series.time
    interval = float(np.median(np.diff(t))) if t.size > 1 else math.inf
    if spec.every is not None and interval > spec.every * (1.0 + 1e-6):
        return (f"{where} is sampled every {interval:.4g} s (median); the case needs every {spec.every:g} s or "
                "finer")
    start, end = spec.span or (None, None)
    slack = spec.every if spec.every is not None else (interval if math.isfinite(interval) else 0.0)
    slack += 1e-9 * max(1.0, abs(t[-1]))
    if start is not None and t[0] > start + slack:
        return f"{where} starts at {float(t[0]):g} s; the case scores it from {start:g} s"
    if end is not None and t[-1] < end - slack:
        return f"{where} ends at {float(t[-1]):g} s; the case scores it up to {end:g} s"
    return None


def _placeholder(spec, t_reached, dx):
    """What stands for an omitted input while the case scores (its metrics are then reported as not
    scored): zeros over the run, two particles (one of each phase)."""
    if spec.kind in ("probe", "diagnostic"):
        t = np.linspace(0.0, t_reached, _PLACEHOLDER_SAMPLES)[1:]
        return Series(spec.name, t, np.zeros((t.size, len(spec.columns))),
                      columns=[c.name for c in spec.columns])
    if spec.kind == "final_state":
        names = [c.name for c in spec.columns]
        arrays = {n: np.array([dx, 2.0 * dx]) for n in names}
        arrays.update({n: np.zeros(2) for n in ("u", "v") if n in arrays})
        if "rho" in arrays:
            arrays["rho"] = np.full(2, 1000.0)
        if "phase" in arrays:
            arrays["phase"] = np.array([0, 1])
        return arrays
    return []


# ------------------------------------------------------------------------------------------------ runs
@dataclass
class ExternalRun:
    """An external run read: its manifest, the result the case scores, and (once scored) the metrics."""

    folder: Path
    manifest: Manifest
    result: RunResult
    omitted: tuple = ()
    metrics: list = field(default_factory=list)
    unscored: dict = field(default_factory=dict)   # input name -> why its series cannot be scored as given

    def summary(self) -> dict:
        """The shape of ``sphbench run --json``'s summary (feeds ``sphbench.evaluation.ladder.ladder_orders``)."""
        r = self.result
        # the case's parameters, not sphbench's numerical scheme the scoring filled in (the code's: [scheme])
        params = {k: v for k, v in r.parameters.items() if k not in SCHEME_KEYS}
        return {"case": r.case, "parameters": params, "particles": r.particles, "steps": r.steps,
                "setup_time_s": r.setup_time_s, "compile_time_s": r.compile_time_s, "loop_time_s": r.loop_time_s,
                "wall_time_s": r.wall_time_s,
                "stable": r.stable, "diagnosis": r.diagnosis, "metrics": [m.to_dict() for m in self.metrics],
                "output": str(self.folder), "external": self.manifest.describe()}


def read_external(folder, case=None) -> ExternalRun:
    """Read an external run's folder into the result its case scores. ``case``: the case it must be run for
    (a Case or a name; by default the manifest's)."""
    from sphbench.cases import get_case
    from sphbench.cases.base import CaseError
    folder = Path(folder)
    manifest = read_manifest(folder)
    try:
        named = get_case(manifest.case)
    except CaseError as err:
        raise ExternalInputError(f"{manifest.path}: {err}") from None
    if case is not None:
        expected = case if isinstance(case, str) else case.name
        if named.name != expected:
            raise ExternalInputError(f"{manifest.path}: names case {named.name!r}, not {expected!r}")
    case = named
    try:
        params = case.resolve(manifest.parameters)
    except CaseError as err:
        raise ExternalInputError(f"{manifest.path}: {err}") from None
    specs = case.inputs(params)
    names = [s.name for s in specs]
    for name in manifest.omit:
        if name not in names:
            raise ExternalInputError(f"{manifest.path}: omit names {name!r}, which the case does not read; its "
                                     f"inputs: {', '.join(names)}")
    t_reached = manifest.run.get("t_reached", params["t_end"])
    probes, diagnostics, final_state, snapshots, points = {}, {}, {}, [], []
    omitted, unscored = [], {}
    shared = None
    for spec in specs:
        if spec.name in manifest.omit:
            if not spec.optional:
                omitted.append(spec.name)
            continue
        if spec.kind in ("probe", "diagnostic"):
            path = _find(folder, case.name, spec.name)
            prefixes, drop = ("",), False
            if path is None and spec.kind == "diagnostic":
                if shared is None:   # the table sphbench export writes, read once
                    where = _find(folder, case.name, DIAGNOSTICS[:-4])
                    shared = read_table(where) if where else False
                if shared and any(p + c.name in shared.labels for c in spec.columns if c.required
                                  for p in (f"{spec.name}.", "")):
                    path, prefixes, drop = shared.path, (f"{spec.name}.", ""), True
            if path is None:
                if spec.optional:
                    continue
                where = _candidates(case.name, spec.name) + (f" (or its columns in {DIAGNOSTICS})"
                                                            if spec.kind == "diagnostic" else "")
                raise ExternalInputError(f"{folder}: no {spec.kind} file {where}: the case reads {spec.name} for "
                                         f"{', '.join(spec.metrics)} (list it in {MANIFEST}'s omit to score "
                                         "without it)")
            table = shared if drop else read_table(path)
            if spec.points:
                series, xy = _points_probe(folder, case.name, spec, table)
                points.append({"name": spec.name, "kind": "external", "unit": series.unit, "points": xy})
            else:
                series = _series_from(table, spec, prefixes, drop)
            why = _why_unscorable(series, spec, table.path.name if not drop else
                                  f"{table.path.name}'s {spec.name} columns")
            if why is not None:
                if not spec.optional:
                    unscored[spec.name] = why
                continue
            (probes if spec.kind == "probe" else diagnostics)[spec.name] = series
        elif spec.kind == "final_state":
            path = _find(folder, case.name, FINAL_STATE[:-4])
            if path is None:
                if spec.optional:
                    continue
                raise ExternalInputError(f"{folder / FINAL_STATE}: no such file: the case reads the final particle "
                                         f"state for {', '.join(spec.metrics)} (list final_state in {MANIFEST}'s "
                                         "omit to score without it)")
            final_state = _particles(read_table(path, time=False), spec)
        elif spec.kind == "snapshots":
            directory = folder / SNAPSHOTS
            if not directory.is_dir():
                if spec.optional:
                    continue
                raise ExternalInputError(f"{directory}: no such folder: the case reads snapshots for "
                                         f"{', '.join(spec.metrics)} (list snapshots in {MANIFEST}'s omit)")
            snapshots = _snapshots(directory, spec)
    # what an omitted input leaves out is scored as zeros and then reported as not scored
    for spec in specs:
        if spec.name in omitted or spec.name in unscored:
            stand_in = _placeholder(spec, t_reached, params["dx"])
            if spec.kind == "probe":
                probes[spec.name] = stand_in
                if spec.points:
                    points.append({"name": spec.name, "kind": "external", "points": [[0.0, 0.0]]})
            elif spec.kind == "diagnostic":
                diagnostics[spec.name] = stand_in
            elif spec.kind == "final_state":
                final_state = stand_in
            else:
                snapshots = stand_in
    run = manifest.run
    result = RunResult(case=case.name, parameters=params, scene={"probes": points, "external": str(folder)},
                       solver={"code": manifest.code["name"], "code_version": manifest.code["version"],
                               **{k: v for k, v in manifest.code.items() if k not in ("name", "version")},
                               "scheme": dict(manifest.scheme)},
                       wall_time_s=run["wall_time_s"], loop_time_s=run["wall_time_s"], particles=run["particles"],
                       t_reached=t_reached, stable=True, probes=probes, diagnostics=diagnostics,
                       snapshots=snapshots, final_state=final_state,
                       machine={k: run[k] for k in ("hardware", "cores", "gpus") if k in run})
    return ExternalRun(folder, manifest, result, tuple(omitted), unscored=unscored)


def evaluate_omitting(case, result, omitted=(), unscored=None) -> list:
    """``case.evaluate(result)``, the metrics fed by an ``omitted`` input, or by one ``unscored`` names
    (input -> why), reported as not scored."""
    unscored = unscored or {}
    if not omitted and not unscored:
        return case.evaluate(result)
    with np.errstate(invalid="ignore", divide="ignore"):   # the stand-ins' zeros: 0 / 0, discarded below
        metrics = case.evaluate(result)
    specs = {s.name: s for s in case.inputs(result.parameters)}
    lost = {}
    for name in (*omitted, *unscored):
        for metric in specs[name].metrics:
            lost.setdefault(metric, []).append(name)

    def why(metric):
        gone = [n for n in lost[metric] if n in omitted]
        reasons = [f"the run does not provide {', '.join(gone)} (omitted)"] if gone else []
        return "; ".join(reasons + [unscored[n] for n in lost[metric] if n in unscored])
    return [case.not_scored(m.name, why(m.name)) if m.name in lost else m for m in metrics]


def score_external(folder, case=None) -> ExternalRun:
    """Read and score an external run (:func:`read_external`); its ``metrics`` are the case's."""
    run = read_external(folder, case)
    from sphbench.cases import get_case
    case = get_case(run.result.case)
    try:
        run.metrics = evaluate_omitting(case, run.result, run.omitted, run.unscored)
    except (ValueError, KeyError, IndexError, ZeroDivisionError, FloatingPointError, np.linalg.LinAlgError) as err:
        msg = str(err).splitlines()[0] if str(err) else type(err).__name__
        if run.omitted or run.unscored:
            raise ExternalInputError(f"{run.manifest.path}: the case cannot score without "
                                     f"{', '.join((*run.omitted, *run.unscored))} (omitted or not scorable): "
                                     f"{msg}") from None
        raise ExternalInputError(f"{folder}: the case's scoring cannot use these files: {msg}") from None
    return run


# ----------------------------------------------------------------------------------------------- export
def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        value = float(value)
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)   # a TOML basic string: the same escapes
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def manifest_text(case, parameters, code, version, dx, particles, wall_time_s, hardware, cores=None, gpus=None,
                  t_reached=None, omit=(), code_extra=None, scheme=None) -> str:
    """The text of a ``manifest.toml``. ``parameters`` that are sphbench's numerical scheme (``SCHEME_KEYS``:
    a sphbench run's) go to [scheme], beside ``scheme``."""
    lines = ["# an external run for sphbench score CASE --external DIR (sphbench.workflow.external)",
             f"case = {_toml_value(case)}"]
    if omit:
        lines.append(f"omit = {_toml_value(list(omit))}")
    lines += ["", "[code]", f"name = {_toml_value(code)}", f"version = {_toml_value(version)}"]
    lines += [f"{k} = {_toml_value(v)}" for k, v in (code_extra or {}).items()]
    lines += ["", "[run]", f"dx = {_toml_value(float(dx))}", f"particles = {int(particles)}",
              f"wall_time_s = {_toml_value(float(wall_time_s))}", f"hardware = {_toml_value(hardware)}"]
    for key, value in (("cores", cores), ("gpus", gpus)):
        if value is not None:
            lines.append(f"{key} = {int(value)}")
    if t_reached is not None:
        lines.append(f"t_reached = {_toml_value(float(t_reached))}")
    lines += ["", "[parameters]"]
    lines += [f"{k} = {_toml_value(v)}" for k, v in parameters.items() if k != "dx" and k not in SCHEME_KEYS]
    scheme = {**{k: v for k, v in parameters.items() if k in SCHEME_KEYS}, **(scheme or {})}
    if scheme:
        lines += ["", "[scheme]"] + [f"{k} = {_toml_value(v)}" for k, v in scheme.items()]
    return "\n".join(lines) + "\n"


def _write_text(path: Path, text: str) -> Path:
    with atomic_target(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
    return path


def _fmt(x) -> str:
    return repr(float(x))   # shortest round-trip text; nan, inf as such


def _csv_text(comments, header, columns) -> str:
    buf = io.StringIO()
    for line in comments:
        buf.write(f"# {line}\n")
    csv.writer(buf, lineterminator="\n").writerow(header)
    rows = zip(*[np.asarray(c, dtype=np.float64).tolist() for c in columns]) if columns else ()
    for row in rows:
        buf.write(",".join(_fmt(v) for v in row) + "\n")
    return buf.getvalue()


def _unit_for(series_unit, column, spec) -> str:
    """The unit written for a declared column: its own where the series states it (alone, or as sphbench's
    combined unit) or states none; otherwise the series' (which scoring then refuses, as it should)."""
    if series_unit in ("", column.unit) or (spec.series_unit and series_unit == spec.series_unit):
        return column.unit
    return series_unit


def _label(name, unit) -> str:
    return f"{name} [{unit}]" if unit else name


#: the first comment line of every file export_external writes says so, and of which result
EXPORT_MARK = "written by sphbench"
EXPORT_OF = "export of result"


def export_id(result: RunResult) -> str:
    """A result's identity in its export's files (case, creation time, parameters, steps), so that exporting
    the same result again replaces its own files and nothing else."""
    key = json.dumps([result.case, str(result.created), result.parameters, result.steps], sort_keys=True,
                     default=str)
    return hashlib.sha256(key.encode()).hexdigest()[:16]


def _export_of(path: Path) -> str | None:
    """The result id an exported file names ("" for an export without one), None for a file no sphbench
    export wrote (another code's, the user's) or a symbolic link."""
    if path.is_symlink() or not path.is_file():
        return None
    try:
        with open(path, encoding="utf-8") as fh:
            head = fh.readline()
    except (OSError, UnicodeDecodeError):
        return None
    if not (head.startswith("#") and EXPORT_MARK in head):
        return None
    return head.split(f"{EXPORT_OF} ", 1)[1].strip() if EXPORT_OF in head else ""


def _check_export_folder(folder: Path, names: set, ident: str, overwrite: bool) -> list[Path]:
    """The files of an earlier export in ``folder`` that the new one replaces or removes; a ValueError,
    before anything is written, for a folder holding anything else: without ``overwrite`` anything but this
    result's own export, with it a file at one of ``names`` (the paths to write) that no sphbench export
    wrote (another code's run is never written over)."""
    if not folder.exists() and not folder.is_symlink():
        return []
    if folder.is_symlink() or not folder.is_dir():
        raise ValueError(f"--external {folder}: not a directory")
    earlier, needed = [], names | {name.parent for name in names}   # a link at a folder written into: refused
    for entry in sorted(folder.rglob("*")):
        inside = entry.relative_to(folder)
        if inside == Path(SNAPSHOTS) and entry.is_dir() and not entry.is_symlink():
            continue
        of = _export_of(entry) if len(inside.parts) == 1 or inside.parts[0] == SNAPSHOTS else None
        if of == ident:
            earlier.append(entry)
            continue
        if of is None and (entry in needed or not overwrite):
            raise ValueError(f"--external {folder}: holds {inside}, which no sphbench export wrote; export into "
                             "a new or empty folder (another code's files are never written over)")
        if of is not None and not overwrite:
            raise ValueError(f"--external {folder}: holds {inside}, an export of another result; pass "
                             "--overwrite to replace it, or export into a new or empty folder")
        if of is not None:
            earlier.append(entry)
    return earlier


def export_external(result: RunResult, folder, code="sphbench", version=None, hardware=None, cores=None,
                    gpus=None, wall_time_s=None, particles=None, overwrite=False) -> list[Path]:
    """Write ``result`` as an external run's folder (the interchange format above): the inputs its case
    reads (``Case.inputs``), each column in the unit the case declares, and a ``manifest.toml`` naming the
    code (sphbench by default, its version and this machine). Returns the paths written.

    The folder is new, empty, or this result's earlier export, whose files the new one replaces (those it does
    not write again are removed); ``overwrite`` also replaces what other sphbench exports wrote there. Files
    no sphbench export wrote are never written over: such a folder is refused (ValueError) before anything is
    written (with ``overwrite``: where one has a name the export writes; the others stay)."""
    from sphbench import __version__
    from sphbench.cases import get_case
    case = get_case(result.case)
    params = {**{p.name: p.default for p in case.parameters}, **result.parameters}
    folder = Path(folder)
    files = {}   # path: text, checked against the folder before any is written
    ident = export_id(result)
    head = [f"{code} run of {case.name}, {EXPORT_MARK} {__version__} (sphbench.workflow.external), "
            f"{EXPORT_OF} {ident}"]
    for spec in case.inputs(params):
        if spec.kind in ("probe", "diagnostic"):
            table = result.probes if spec.kind == "probe" else result.diagnostics
            series = table.get(spec.name)
            if series is None:
                if spec.optional:
                    continue
                raise ValueError(f"{result.case}: the result has no {spec.kind} {spec.name!r} (the case reads it "
                                 f"for {', '.join(spec.metrics)})")
            values = series.as_2d()
            if spec.points:
                unit = _unit_for(series.unit, spec.columns[0], spec)
                header = ["time_s"] + [_label(c, unit) for c in series.columns]
                columns = [series.time] + [values[:, j] for j in range(values.shape[1])]
                pts = next((p for p in result.scene.get("probes", []) if p.get("name") == spec.name), None) or \
                    next(p for p in result.scene.get("probes", []) if len(p.get("points", ())) == values.shape[1])
                xy = np.asarray(pts["points"], dtype=float).reshape(-1, 2)
                files[folder / safe_file_name(spec.name + POINTS_SUFFIX)] = _csv_text(
                    head + [f"sensor points of {spec.name}.csv, one per column"], ["x [m]", "y [m]"],
                    [xy[:, 0], xy[:, 1]])
            else:
                header, columns = ["time_s"], [series.time]
                if len(series.columns) == len(spec.columns) and not set(series.columns) & \
                        {c.name for c in spec.columns}:   # labelled otherwise (e.g. P10[0]): by position
                    series = Series(series.name, series.time, values, columns=[c.name for c in spec.columns],
                                    unit=series.unit, description=series.description)
                for column in spec.columns:
                    if column.name not in series.columns:
                        if column.required:
                            raise ValueError(f"{result.case}: {spec.kind} {spec.name!r} has no column "
                                             f"{column.name!r}")
                        continue
                    header.append(_label(column.name, _unit_for(series.unit, column, spec)))
                    columns.append(series.column(column.name))
            comments = head + [f"{spec.kind}: {spec.name}"] + \
                [f"description: {line}" for line in (series.description or spec.doc).splitlines()]
            files[folder / safe_file_name(f"{spec.name}.csv")] = _csv_text(comments, header, columns)
        elif spec.kind == "final_state":
            files[folder / FINAL_STATE] = _particle_csv(result.final_state, spec, head)
        elif spec.kind == "snapshots":
            if not result.snapshots and spec.optional:
                continue
            for k, snap in enumerate(result.snapshots):
                files[folder / SNAPSHOTS / f"{k:03d}.csv"] = _particle_csv(
                    snap.arrays, spec, head + [f"{SNAPSHOT_TIME}: {_fmt(snap.time)}"])
    machine = result.machine or {}
    if hardware is None:
        hardware = f"{machine.get('machine', 'unknown')} CPU, {machine.get('cpu_count', '?')} cores " \
                   f"({machine.get('hostname', 'unknown host')})"
    text = manifest_text(case.name, params, code, version or result.version, params["dx"],
                         particles if particles is not None else result.particles,
                         # the run's own time: compiling numba's kernels is this code's cost, not the run's
                         result.wall_time_s - result.compile_time_s if wall_time_s is None else wall_time_s,
                         hardware, cores=cores,
                         gpus=gpus, t_reached=result.t_reached if result.t_reached > 0 else None)
    files[folder / MANIFEST] = "".join(f"# {line}\n" for line in head) + text
    earlier = _check_export_folder(folder, set(files), ident, overwrite)
    written = [_write_text(path, text) for path, text in files.items()]
    for stale in set(earlier) - set(written):   # the earlier export's files this one does not have
        stale.unlink(missing_ok=True)
    return written


def _particle_csv(arrays, spec, comments) -> str:
    header, columns = [], []
    for column in spec.columns:
        if column.name not in arrays:
            if column.required:
                raise ValueError(f"the particle arrays have no {column.name!r} (the case reads it for "
                                 f"{', '.join(spec.metrics)})")
            continue
        header.append(_label(column.name, column.unit))
        columns.append(arrays[column.name])
    return _csv_text(comments, header, columns)
