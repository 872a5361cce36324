"""A user's own measurements scored against a run's probe (``sphbench run|score --reference PROBE=FILE.csv``).

    --reference P2=tank_test.csv                       the measured series of probe P2 (built-in or --probe)
    --reference P2=tank_test.csv@shift=0.02            the file's clock = the run's clock + 0.02 s
    --reference P2=tank_test.csv@window=0.2:0.9        scored over t = 0.2-0.9 s of the run's clock
    --reference P2=tank_test.csv@column=p1,rms_bar=500 the file's column p1; the RMS error must be <= 500 Pa

or, in a run configuration (``sphbench.run.config``)::

    [references]
    P2 = "tank_test.csv"                               # relative to the configuration's folder
    H1 = { file = "h1.csv", shift = 0.02, window = [0.2, 0.9], rms_bar = 0.01 }

The file is in ``sphbench export``'s layout (``RunResult.to_csv``; read by ``evaluation.external.read_table``):
``#`` comments, a header ``time_s,<column> [<unit>],...``, strictly increasing finite times. The column scored
is the probe's own column label (``column=`` names another), in the probe's unit (units are not converted);
its values are finite, NaN or an empty cell being a missing sample. Scored on the run's clock, over the window
(default: where the shifted file and the run overlap): the RMS error (the run's samples against the file
interpolated there), the peak (the largest value) and its time, simulated beside measured, and the impulse
(the time integral). Each is reported, with no verdict, unless the user gives its bar (``rms_bar``,
``peak_bar``, ``peak_time_bar``, ``impulse_bar``: the largest allowed difference). The reference's path,
shift, window, column, bars and SHA-256 are stored in the result (``scene.metadata["user_references"]``), so
``sphbench score FILE.h5`` scores it again and says whether the file has changed or gone since.
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from references._validate import NOT_FINITE, as_real
from sphbench.evaluation.tables import ExternalInputError, read_table
from sphbench.evaluation.scoring import Metric, series_errors
from sphbench.run import checksum

QUANTITIES = ("rms", "peak", "peak_time", "impulse")
BARS = tuple(f"{q}_bar" for q in QUANTITIES)
KEYS = ("shift", "window", "column", *BARS)
FORM = "PROBE=FILE.csv[@KEY=VALUE,...] with KEY one of " + ", ".join(KEYS)
SUFFIX = "_user_"   # a reference's metrics are PROBE_user_rms, PROBE_user_peak, ...
SOURCE = "the user's own measured series ({path})"
EXPORT_NAME = "{case}_user_references.csv"


class UserReferenceError(ValueError):
    """A reference that cannot be used; one line naming it."""


@dataclass(frozen=True)
class Reference:
    probe: str
    path: Path                 # absolute
    shift: float = 0.0         # the file's clock = the run's clock + shift (s)
    window: tuple | None = None   # (t0, t1) on the run's clock, s
    column: str | None = None  # the file's column; None: the probe's own label
    bars: tuple = ()           # ((quantity, largest allowed difference), ...)
    sha256: str = ""

    @property
    def where(self) -> str:
        return f"--reference {self.probe}={self.path}"

    def bar(self, quantity):
        return dict(self.bars).get(quantity)

    def describe(self) -> dict:
        return {"probe": self.probe, "path": str(self.path), "shift": self.shift,
                "window": None if self.window is None else list(self.window), "column": self.column,
                "bars": dict(self.bars), "sha256": self.sha256}

    @classmethod
    def from_dict(cls, d) -> "Reference":
        return cls(d["probe"], Path(d["path"]), float(d.get("shift", 0.0)),
                   None if d.get("window") is None else tuple(d["window"]), d.get("column"),
                   tuple(sorted((d.get("bars") or {}).items())), d.get("sha256", ""))


# ----------------------------------------------------------------------------------------------- parsing
def _number(where, key, value):
    number, problem = as_real(value)
    if problem:
        raise UserReferenceError(f"{where}: {key} must be {'finite' if problem == NOT_FINITE else 'a number'}, "
                                 f"got {value!r}")
    return number


def _window(where, value):
    if isinstance(value, str):
        lo, colon, hi = value.partition(":")
        if not colon:
            raise UserReferenceError(f"{where}: window must be T0:T1 (s, the run's clock), got {value!r}")
        value = (lo, hi)
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise UserReferenceError(f"{where}: window must be two times [T0, T1] (s, the run's clock), got {value!r}")
    window = (_number(where, "window", value[0]), _number(where, "window", value[1]))
    if not window[0] < window[1]:
        raise UserReferenceError(f"{where}: window must have T0 < T1, got {window[0]:g}:{window[1]:g}")
    return window


def make_reference(where, probe, file, options, base=None) -> Reference:
    """A Reference from its parts (``options``: KEY -> text or number), its file read and checked."""
    if not probe or not isinstance(file, str) or not file.strip():
        raise UserReferenceError(f"{where}: expected {FORM}")
    unknown = sorted(set(options) - set(KEYS))
    if unknown:
        raise UserReferenceError(f"{where}: unknown key {unknown[0]!r}; allowed: {', '.join(KEYS)}")
    shift = _number(where, "shift", options["shift"]) if "shift" in options else 0.0
    window = _window(where, options["window"]) if "window" in options else None
    column = options.get("column")
    if column is not None and (not isinstance(column, str) or not column.strip()):
        raise UserReferenceError(f"{where}: column must be a column label of the file, got {column!r}")
    bars = []
    for key in BARS:
        if key in options:
            bar = _number(where, key, options[key])
            if bar < 0.0:
                raise UserReferenceError(f"{where}: {key} must be >= 0 (the largest allowed difference), got "
                                         f"{bar:g}")
            bars.append((key[:-len("_bar")], bar))
    path = Path(os.path.expanduser(file.strip()))
    if not path.is_absolute():
        path = (Path(base) if base is not None else Path.cwd()) / path
    path = path.resolve()
    _read(where, path)
    return Reference(probe, path, shift, window, column.strip() if column else None, tuple(sorted(bars)),
                     checksum.digest(path))


def parse_reference(text: str, base=None) -> Reference:
    """``PROBE=FILE.csv[@KEY=VALUE,...]`` -> Reference; a relative path is taken from ``base`` or the working
    directory. The options follow the last '@' that is followed by a known key (a path may hold '@')."""
    where = f"--reference {text!r}"
    probe, eq, rest = text.partition("=")
    if not eq:
        raise UserReferenceError(f"{where}: expected {FORM}")
    file, options = rest, {}
    at = rest.rfind("@")
    key = rest[at + 1:].partition("=")[0].strip() if at >= 0 and "=" in rest[at + 1:] else None
    if key is not None and key not in KEYS and not Path(rest.strip()).exists():
        raise UserReferenceError(f"{where}: unknown key {key!r} after '@'; allowed: {', '.join(KEYS)}")
    if key in KEYS:
        file = rest[:at]
        for item in rest[at + 1:].split(","):
            key, eq, value = (s.strip() for s in item.partition("="))
            if not eq or key not in KEYS:
                raise UserReferenceError(f"{where}: {item.strip()!r} is not KEY=VALUE with KEY one of "
                                         f"{', '.join(KEYS)}")
            if key in options:
                raise UserReferenceError(f"{where}: {key} is given twice; give it once")
            options[key] = value
    return make_reference(where, probe.strip(), file, options, base)


def references_of(items) -> list[Reference]:
    """References from texts (``--reference``'s) or Reference objects, one per probe."""
    return merged((), [r if isinstance(r, Reference) else parse_reference(r) for r in items or ()])


def from_table(table, where, base) -> list[Reference]:
    """A TOML ``[references]`` table (PROBE = "FILE.csv" or PROBE = {file = "FILE.csv", shift = ..., ...})."""
    if not isinstance(table, dict):
        raise UserReferenceError(f"{where}: 'references' must be a table ([references], PROBE = \"FILE.csv\")")
    out = []
    for probe, value in table.items():
        here = f"{where}: references.{probe}"
        if isinstance(value, str):
            out.append(make_reference(here, probe, value, {}, base))
        elif isinstance(value, dict):
            options = {k: v for k, v in value.items() if k != "file"}
            if not isinstance(value.get("file"), str):
                raise UserReferenceError(f"{here}: 'file' must be given as a path string")
            out.append(make_reference(here, probe, value["file"], options, base))
        else:
            raise UserReferenceError(f"{here}: must be a path string or a table {{file = \"FILE.csv\", ...}}")
    return out


def merged(first, then) -> list[Reference]:
    """``first`` with ``then``'s references added, one per probe (``then``'s wins: the command line over a
    configuration, a score's --reference over the ones stored)."""
    out = {r.probe: r for r in first}
    seen = set()
    for r in then:
        if r.probe in seen:
            raise UserReferenceError(f"--reference: probe {r.probe!r} is given two references; give one")
        seen.add(r.probe)
        out[r.probe] = r
    return list(out.values())


# ---------------------------------------------------------------------------------------- reading a file
def _read(where, path):
    try:
        table = read_table(path)
    except ExternalInputError as err:
        raise UserReferenceError(f"{where}: {err}") from None
    if len(table.labels) < 2:
        raise UserReferenceError(f"{where}: {path} has no column beside time_s")
    if table.data.shape[0] < 2:
        raise UserReferenceError(f"{where}: {path} has {table.data.shape[0]} row; a series needs at least 2")
    return table


def _column(where, table, ref, columns, unit):
    """The values of the file's column scored against the probe (its label ``ref.column`` or one of the
    probe's ``columns``), checked: in the probe's unit, with at least 2 values (NaN: a missing sample)."""
    wanted = [ref.column] if ref.column else list(columns)
    j = next((table.labels.index(c) for c in wanted if c in table.labels), None)
    if j is None or j == 0:
        named = f"no column {ref.column!r}" if ref.column else f"no column named as the probe's ({', '.join(columns)})"
        raise UserReferenceError(f"{where}: {table.path} has {named}; its columns: {', '.join(table.labels[1:])} "
                                 "(column=LABEL picks one)")
    label = table.labels[j]
    if label not in columns and len(columns) > 1:
        raise UserReferenceError(f"{where}: the probe has the columns {', '.join(columns)}; name the file's "
                                 f"column {label!r} as the one it measures")
    if table.units[j] != unit:
        shown = f"in {table.units[j]!r}" if table.units[j] else "without a unit"
        raise UserReferenceError(f"{where}: column {label!r} of {table.path} is {shown}; the probe records "
                                 f"{unit!r} (write the header as '{label} [{unit}]'; units are not converted)")
    values = table.data[:, j]   # the reader refuses inf; NaN (or an empty cell) is a missing sample
    if np.isfinite(values).sum() < 2:
        raise UserReferenceError(f"{where}: {table.path}: column {label!r} has fewer than 2 values")
    return label, values


def _measured(where, ref, columns, unit):
    """(label, times on the run's clock, values) of the file's finite samples."""
    table = _read(where, ref.path)
    label, values = _column(where, table, ref, columns, unit)
    keep = np.isfinite(values)
    return label, table.data[keep, 0] - ref.shift, values[keep]


def _span(where, ref, t_run, t_file):
    """The window scored: the reference's own, else the overlap of the run (``t_run``: its first and last
    sample times) and the shifted file; refused where it holds fewer than 2 samples of either."""
    lo, hi = max(t_run[0], t_file[0]), min(t_run[-1], t_file[-1])
    window = ref.window or (lo, hi)
    inside = (t_file >= max(window[0], lo) - 1e-12) & (t_file <= min(window[1], hi) + 1e-12)
    if not lo < hi or inside.sum() < 2:
        shown = "" if ref.window is None else f" in the window {window[0]:g}-{window[1]:g} s"
        raise UserReferenceError(f"{where}: the run (t = {t_run[0]:g}-{t_run[-1]:g} s) and {ref.path.name} "
                                 f"shifted onto its clock (t = {t_file[0]:g}-{t_file[-1]:g} s, shift "
                                 f"{ref.shift:g} s) share fewer than 2 of the file's samples{shown}")
    return window


def attach(scene, references) -> None:
    """Check each reference against the scene's probes (name, column, unit) and its clock (0 to t_end), and
    record it in the scene's metadata so the result carries it; before anything runs."""
    references = list(references or ())
    if not references:
        return
    probes = {p.name: p for p in scene.probes}
    for ref in references:
        if ref.probe not in probes:
            raise UserReferenceError(f"{ref.where}: the scene has no probe {ref.probe!r}; its probes: "
                                     f"{', '.join(probes)}")
        probe = probes[ref.probe]
        _, t_file, _ = _measured(ref.where, ref, probe.columns, probe.unit)
        _span(ref.where, ref, np.array([0.0, scene.t_end]), t_file)
    scene.metadata = {**scene.metadata, "user_references": [r.describe() for r in references]}


def check_against(result, references) -> None:
    """Check references given to ``score`` against the result's probes and the times it ran."""
    for ref in references:
        series = _series(result, ref)
        _, t_file, _ = _measured(ref.where, ref, series.columns, series.unit)
        _span(ref.where, ref, series.time[[0, -1]], t_file)


def stored(result) -> list[Reference]:
    """The references a result file carries; a hand-edited entry that cannot be read is one line."""
    entries = (result.scene.get("metadata") or {}).get("user_references", [])
    try:
        return [Reference.from_dict(d) for d in entries]
    except (KeyError, TypeError, ValueError, AttributeError) as err:
        raise UserReferenceError(f"the result's scene metadata 'user_references' cannot be read ({type(err).__name__}: "
                                 f"{err}); each entry needs probe, path, shift, window, column, bars") from None


def still_there(result, warn=None) -> list[Reference]:
    """The stored references whose files are still there (a rerun's); a note on ``warn`` (stderr) for each
    one left out."""
    import sys
    out = []
    for ref in stored(result):
        if ref.path.is_file():
            out.append(ref)
        else:
            print(f"sphbench: reference {ref.probe}={ref.path}: the file is gone; left out of the rerun",
                  file=warn or sys.stderr)
    return out


def store(result, references) -> dict:
    """The result's scene description with ``references`` as its user references (for the file)."""
    metadata = {**(result.scene.get("metadata") or {}), "user_references": [r.describe() for r in references]}
    return {**result.scene, "metadata": metadata}


# ------------------------------------------------------------------------------------------------ scoring
def _series(result, ref):
    if ref.probe not in result.probes:
        raise UserReferenceError(f"{ref.where}: the result has no probe {ref.probe!r}; its probes: "
                                 f"{', '.join(result.probes)}")
    return result.probes[ref.probe]


def _trapezoid(y, x):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x))) if x.size > 1 else 0.0


def score_one(result, ref: Reference) -> list[Metric]:
    """The four quantities of one reference, each barred only by the user's bar for it."""
    series = _series(result, ref)
    label, t_file, measured = _measured(ref.where, ref, series.columns, series.unit)
    run = series.as_2d()[:, list(series.columns).index(label) if label in series.columns else 0]   # or its one
    keep = np.isfinite(run)   # a dry gauge's top, a point in the air
    t_run, run = series.time[keep], run[keep]
    if t_run.size < 2:
        raise UserReferenceError(f"{ref.where}: the probe has fewer than 2 finite samples")
    window = _span(ref.where, ref, t_run, t_file)
    lo, hi = max(window[0], t_run[0], t_file[0]), min(window[1], t_run[-1], t_file[-1])
    run_in = (t_run >= lo - 1e-12) & (t_run <= hi + 1e-12)
    if run_in.sum() < 2:
        raise UserReferenceError(f"{ref.where}: the run has fewer than 2 samples of {ref.probe} in t = "
                                 f"{lo:g}-{hi:g} s (it samples every {np.median(np.diff(t_run)):g} s); widen the "
                                 "window")
    rms = series_errors(t_run, run, t_file, measured, window=(lo, hi)).l2
    file_in = (t_file >= lo - 1e-12) & (t_file <= hi + 1e-12)
    tr, vr, tf, vf = t_run[run_in], run[run_in], t_file[file_in], measured[file_in]
    k, m = int(np.argmax(vr)), int(np.argmax(vf))
    impulse, impulse_file = _trapezoid(vr, tr), _trapezoid(vf, tf)
    span = f"t = {lo:.4g}-{hi:.4g} s of the run's clock (the file's clock = the run's + {ref.shift:g} s)"
    unit, source, name = series.unit, SOURCE.format(path=ref.path), f"{ref.probe}{SUFFIX}"
    column = label if label in series.columns else f"{series.columns[0]} (the file's {label})"

    def metric(quantity, value, measured_value, error, unit_, description):
        bar = ref.bar(quantity)
        why = "" if bar is not None else "; reported: no bar but the user's"
        return Metric(f"{name}{quantity}", value, measured_value, error, bar, unit=unit_, source=source + why,
                      description=description)

    return [
        metric("rms", rms, None, rms, unit, f"RMS error of {column} against {ref.path.name} over {span}"),
        metric("peak", float(vr[k]), float(vf[m]), abs(float(vr[k] - vf[m])), unit,
               f"largest {column} over {span}, simulated beside measured"),
        metric("peak_time", float(tr[k]), float(tf[m]), abs(float(tr[k] - tf[m])), "s",
               f"time of the largest {column} on the run's clock, simulated beside measured, over {span}"),
        metric("impulse", impulse, impulse_file, abs(impulse - impulse_file), f"{unit} s" if unit else "s",
               f"time integral of {column} over {span}, simulated beside measured"),
    ]


def score(result) -> tuple[list[Metric], list[str]]:
    """(metrics, notes) of the references stored in ``result``; a note (one line each) says where a file has
    changed since it was given (scored as it is now) or is gone (not scored)."""
    metrics, notes = [], []
    for ref in stored(result):
        if not ref.path.is_file():
            notes.append(f"reference {ref.probe}={ref.path}: the file is gone; not scored")
            continue
        now = checksum.digest(ref.path)
        if ref.sha256 and now != ref.sha256:
            notes.append(f"reference {ref.probe}={ref.path}: the file has changed since it was given (sha256 "
                         f"{ref.sha256[:12]} then, {now[:12]} now); scored as it is now")
        metrics += score_one(result, ref)
    return metrics, notes


def score_given(result, texts, warn=None) -> tuple[list[dict], dict | None]:
    """``sphbench score FILE --reference ...``: (metric rows, the scene to store or None) of the references
    stored in ``result`` and those given (a given one replaces a stored one of the same probe); the notes of
    :func:`score` go to ``warn`` (stderr)."""
    import sys
    given = [parse_reference(text) for text in texts]
    check_against(result, given)
    scene = None
    if given:
        scene = store(result, merged(stored(result), given))
        result.scene = scene
    metrics, notes = score(result)
    for note in notes:
        print(f"sphbench: {note}", file=warn or sys.stderr)
    return [m.to_dict() for m in metrics], scene


def curves(result) -> dict:
    """{probe: [(t on the run's clock, values, label)]}: each stored reference's measured series, for plots."""
    out = {}
    for ref in stored(result):
        if not ref.path.is_file() or ref.probe not in result.probes:
            continue
        series = result.probes[ref.probe]
        try:
            label, t, values = _measured(ref.where, ref, series.columns, series.unit)
        except UserReferenceError:
            continue   # score says why; a plot draws what it can
        shift = f", shift {ref.shift:g} s" if ref.shift else ""
        out.setdefault(ref.probe, []).append((t, values, f"measured: {ref.path.name} ({label}{shift})"))
    return out


# ------------------------------------------------------------------------------------------------- export
def export_rows(result) -> list[list[str]]:
    """One row per stored reference quantity scored in the result's metrics."""
    metrics = {m["name"]: m for m in result.metrics}
    rows = []
    for ref in stored(result):
        for quantity in QUANTITIES:
            m = metrics.get(f"{ref.probe}{SUFFIX}{quantity}")
            if m is None:
                continue
            cells = [m.get("value"), m.get("reference"), m.get("error"), m.get("tolerance")]
            rows.append([ref.probe, quantity, *("" if v is None else repr(float(v)) for v in cells),
                         m.get("verdict", ""), m.get("unit", ""), str(ref.path), repr(ref.shift),
                         "" if ref.window is None else f"{ref.window[0]!r}:{ref.window[1]!r}"])
    return rows


def export(result, directory, taken=()) -> list[Path]:
    """``<case>_user_references.csv`` beside export's probe files (``taken``, never overwritten): each
    reference's scores (no references: no file)."""
    from sphbench.run.result import atomic_target, safe_file_name
    rows = export_rows(result)
    if not rows:
        return []
    path = Path(directory) / safe_file_name(EXPORT_NAME.format(case=result.case))
    if path in [Path(p) for p in taken]:
        raise UserReferenceError(f"export: a probe's CSV file is {path}, where the references' scores go; "
                                 "rename the probe (rerun with another name=)")
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_target(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(f"# sphbench user references: {result.case}, version {result.version}\n")
            writer = csv.writer(fh, lineterminator="\n")
            writer.writerow(["probe", "quantity", "simulated", "measured", "error", "bar", "verdict", "unit",
                             "file", "shift_s", "window_s"])
            writer.writerows(rows)
    return [path]
