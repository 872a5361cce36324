"""The record of one simulation run, stored as one HDF5 file.

A :class:`RunResult` holds everything a benchmark run produces: the resolved
case parameters, the scene and solver descriptions, timings and counters, the
probe and diagnostic time series, snapshots, the final particle state and the
scores.  ``RunResult.write(path)`` stores it atomically, ``RunResult.read(path)``
loads it back, ``RunResult.write_metrics(path, metrics)`` rewrites only the
scores of an existing file and ``RunResult.to_csv(directory)`` exports the time
series for spreadsheet users.

File layout (``format = "sphbench-result"``, ``format_version = 2``; version 1 files, whose snapshots
store x and y apart, are read too)::

    /                    attrs: format, format_version, case, version, created,
                                wall_time_s, setup_time_s, compile_time_s, loop_time_s,
                                particles, ghosts_mean, steps, rhs_evaluations,
                                t_reached, stable                      (scalars)
                                parameters, scene, solver, diagnosis,
                                machine, metrics                (JSON strings)
    /probes/<key>        datasets time (n,), values (n,) or (n, k)
                         attrs name, columns (JSON list), unit, description
    /diagnostics/<key>   same as probes
    /snapshots/000000    attr time; xy (n, 2) positions, one dataset per other particle
                         array (u, v, rho, p, mass, id, phase)
    /snapshots/vertices  0 ... n-1, the particles as XDMF's polyvertex topology
    /final_state         one dataset per particle array

Arrays with more than 1000 elements are gzip-compressed (level 4).  Groups keep
insertion order, so probes come back in the order they were added.  JSON
attributes may contain ``NaN``/``Infinity`` (Python's json extension), so NaN
scores survive the round trip.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import io
import json
import os
import platform
import re
import secrets
import shutil
import socket
from dataclasses import dataclass, field
from datetime import datetime, timezone
from importlib.metadata import PackageNotFoundError, version as _pkg_version
from pathlib import Path
from typing import Any, Iterator

import h5py
import numpy as np

from sphbench.run.schema import Checks

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "ResultFileError",
    "Series",
    "Snapshot",
    "RunResult",
    "machine_info",
]

FORMAT = "sphbench-result"
FORMAT_VERSION = 2   # 2: snapshot positions as one (n, 2) dataset xy, /snapshots/vertices

#: arrays with more elements than this are stored gzip-compressed
_COMPRESS_ABOVE = 1000
_GZIP_LEVEL = 4
#: oldest HDF5 file format that allows attributes over 64 KiB (large scenes)
_LIBVER = ("v108", "latest")

_JSON_ATTRS = ("parameters", "scene", "solver", "diagnosis", "machine", "metrics")


class ResultFileError(ValueError):
    """A file cannot be read as a sphbench result (one-line message naming it)."""


# --------------------------------------------------------------------------- #
# helpers
# --------------------------------------------------------------------------- #


def _json_default(obj: Any) -> Any:
    """Convert what ``json`` does not know: numpy scalars/arrays, paths, sets."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if isinstance(obj, (set, frozenset)):
        return sorted(obj, key=repr)
    raise TypeError(f"object of type {type(obj).__name__} is not JSON serialisable")


def _dumps(obj: Any) -> str:
    return json.dumps(obj, default=_json_default)


def _now_iso() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _default_version() -> str:
    from sphbench import __version__

    return __version__


def _dist_version(name: str) -> str | None:
    try:
        return _pkg_version(name)
    except PackageNotFoundError:
        return None


def machine_info() -> dict:
    """Describe this machine for ``RunResult.machine`` (does not import numba)."""
    return {
        "python": platform.python_version(),
        "implementation": platform.python_implementation(),
        "numpy": np.__version__,
        "numba": _dist_version("numba"),
        "h5py": h5py.__version__,
        "cpu_count": os.cpu_count(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "hostname": socket.gethostname(),
    }


def _check_key(kind: str, key: str) -> None:
    if not isinstance(key, str) or not key or "/" in key or key in (".", ".."):
        raise ValueError(f"{kind} key {key!r} is not usable as an HDF5 name "
                         "(must be a non-empty string without '/')")


def _fsync_dir(directory: Path) -> None:
    """Make a rename durable (POSIX); silently skipped where unsupported."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_target(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success fsync it and
    ``os.replace`` it onto ``path``, on failure remove it and re-raise.

    The caller must have closed whatever it wrote to the temporary path by the
    end of the ``with`` block.
    """
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    # the final suffix kept last: writers that choose a format by extension (ffmpeg, pillow) see the right one;
    # host and pid in the name: what a killed process left is removed by a later run (run.outputs.remove_stale)
    tmp = final.parent / f".{final.stem}.tmp-{host_tag()}-{os.getpid()}-{secrets.token_hex(4)}{final.suffix}"
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, final)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    _fsync_dir(final.parent)


def _write_array(group: h5py.Group, name: str, data: Any) -> None:
    arr = np.asarray(data)
    if arr.size > _COMPRESS_ABOVE:
        group.create_dataset(name, data=arr, compression="gzip",
                             compression_opts=_GZIP_LEVEL)
    else:
        group.create_dataset(name, data=arr)


def safe_file_name(text: str) -> str:
    """``text`` with every character but letters, digits, '_', '.' and '-' replaced by '_' (a file name)."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", text)


def host_tag() -> str:
    """This host's name as it goes into temporary file names (no '-': the name's fields are '-'-separated)."""
    return safe_file_name(socket.gethostname()).replace("-", "_")[:32] or "host"


# --------------------------------------------------------------------------- #
# data model
# --------------------------------------------------------------------------- #


@dataclass(eq=False)
class Series:
    """A time series: ``values[i]`` is sampled at ``time[i]`` seconds.

    ``values`` is (n,) for one quantity or (n, k) for k quantities sharing a
    time base (e.g. pressure at k sensors); ``columns`` labels them and
    defaults to ``[name]`` for 1-D values and ``name[0] ... name[k-1]``
    otherwise.  Both arrays are stored as float64.
    """

    name: str
    time: np.ndarray
    values: np.ndarray
    columns: list[str] | None = None
    unit: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        where = f"Series {self.name!r}"
        try:
            self.time = np.asarray(self.time, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{where}: field 'time' is not numeric: {exc}") from None
        try:
            self.values = np.asarray(self.values, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{where}: field 'values' is not numeric: {exc}") from None
        if self.time.ndim != 1:
            raise ValueError(f"{where}: field 'time' must be 1-D, got shape {self.time.shape}")
        if self.values.ndim not in (1, 2):
            raise ValueError(f"{where}: field 'values' must be (n,) or (n, k), "
                             f"got shape {self.values.shape}")
        if self.values.shape[0] != self.time.shape[0]:
            raise ValueError(f"{where}: field 'values' has {self.values.shape[0]} rows "
                             f"but 'time' has {self.time.shape[0]} samples")
        k = 1 if self.values.ndim == 1 else self.values.shape[1]
        if self.columns is None:
            self.columns = [self.name] if self.values.ndim == 1 else \
                [f"{self.name}[{i}]" for i in range(k)]
        else:
            self.columns = [str(c) for c in self.columns]
        if len(self.columns) != k:
            raise ValueError(f"{where}: field 'columns' has {len(self.columns)} labels "
                             f"but 'values' has {k} column(s)")

    def column(self, label: str) -> np.ndarray:
        """The samples of one column, as a 1-D array."""
        i = self.columns.index(label)
        return self.values if self.values.ndim == 1 else self.values[:, i]

    def as_2d(self) -> np.ndarray:
        """``values`` as (n, k), whatever its stored shape."""
        return self.values.reshape(self.time.shape[0], -1)


@dataclass(eq=False)
class Snapshot:
    """The particle fields (x, y, u, v, rho, p, ...) at one instant."""

    time: float
    arrays: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.time = float(self.time)
        self.arrays = {str(k): np.asarray(v) for k, v in self.arrays.items()}


@dataclass(eq=False)
class RunResult:
    """Everything one run produced; build it incrementally, then ``write`` it."""

    case: str
    parameters: dict = field(default_factory=dict)
    scene: dict = field(default_factory=dict)
    solver: dict = field(default_factory=dict)
    version: str = field(default_factory=_default_version)
    created: str = field(default_factory=_now_iso)
    wall_time_s: float = 0.0
    setup_time_s: float = 0.0     # without compile_time_s: building the solver, the first outputs
    compile_time_s: float = 0.0   # compiling the kernels or loading them from numba's cache (runner.simulate)
    loop_time_s: float = 0.0
    particles: int = 0
    ghosts_mean: float = 0.0
    steps: int = 0
    rhs_evaluations: int = 0
    t_reached: float = 0.0
    stable: bool = True
    diagnosis: dict | None = None
    probes: dict[str, Series] = field(default_factory=dict)
    diagnostics: dict[str, Series] = field(default_factory=dict)
    snapshots: list[Snapshot] = field(default_factory=list)
    final_state: dict[str, np.ndarray] = field(default_factory=dict)
    metrics: list[dict] = field(default_factory=list)
    machine: dict = field(default_factory=dict)

    # ------------------------------------------------------------------ write

    def write(self, path: str | os.PathLike) -> Path:
        """Write the result to ``path`` atomically; returns the path.

        Everything goes to a temporary file in the same directory which is
        fsynced and then renamed onto ``path``; if anything fails, the
        temporary file is removed and a previous file at ``path`` is untouched.
        """
        path = Path(path)
        for kind, table in (("probe", self.probes), ("diagnostic", self.diagnostics)):
            for key in table:
                _check_key(kind, key)
        for key in self.final_state:
            _check_key("final_state", key)
        for snap in self.snapshots:
            for key in snap.arrays:
                _check_key("snapshot array", key)
        # serialise JSON first: a bad parameter fails before any file exists
        json_attrs = {name: _dumps(getattr(self, name)) for name in _JSON_ATTRS}

        with atomic_target(path) as tmp:
            with h5py.File(tmp, "w", libver=_LIBVER, track_order=True) as f:
                self._write_root(f, json_attrs)
                self._write_series_group(f.create_group("probes", track_order=True),
                                         self.probes)
                self._write_series_group(f.create_group("diagnostics", track_order=True),
                                         self.diagnostics)
                self._write_snapshots(f.create_group("snapshots"))
                final = f.create_group("final_state", track_order=True)
                for name, arr in self.final_state.items():
                    _write_array(final, name, arr)
        return path

    def _write_root(self, f: h5py.File, json_attrs: dict[str, str]) -> None:
        a = f.attrs
        a["format"] = FORMAT
        a["format_version"] = FORMAT_VERSION
        a["case"] = str(self.case)
        a["version"] = str(self.version)
        a["created"] = str(self.created)
        for name in ("wall_time_s", "setup_time_s", "compile_time_s", "loop_time_s",
                     "ghosts_mean", "t_reached"):
            a[name] = float(getattr(self, name))
        for name in ("particles", "steps", "rhs_evaluations"):
            a[name] = int(getattr(self, name))
        a["stable"] = bool(self.stable)
        for name, text in json_attrs.items():
            a[name] = text

    @staticmethod
    def _write_series_group(group: h5py.Group, table: dict[str, Series]) -> None:
        for key, series in table.items():
            g = group.create_group(key)
            _write_array(g, "time", series.time)
            _write_array(g, "values", series.values)
            g.attrs["name"] = series.name
            g.attrs["columns"] = _dumps(list(series.columns))
            g.attrs["unit"] = series.unit
            g.attrs["description"] = series.description

    def _write_snapshots(self, group: h5py.Group) -> None:
        for i, snap in enumerate(self.snapshots):
            g = group.create_group(f"{i:06d}", track_order=True)
            g.attrs["time"] = float(snap.time)
            arrays = dict(snap.arrays)
            if "x" in arrays and "y" in arrays:   # one (n, 2) dataset: the geometry an XDMF file points at
                _write_array(g, "xy", np.column_stack((arrays.pop("x"), arrays.pop("y"))))
            for name, arr in arrays.items():
                _write_array(g, name, arr)
        if self.snapshots:   # the particles as XDMF's polyvertex topology: 0 ... n-1
            first = next(iter(self.snapshots[0].arrays.values()), np.empty(0))
            _write_array(group, "vertices", np.arange(np.asarray(first).shape[0], dtype=np.int64))

    @classmethod
    def write_metrics(cls, path: str | os.PathLike, metrics: list[dict], scene: dict | None = None) -> None:
        """Replace the metrics of an existing result file (and its scene description, when given: the
        references a score adds), atomically.

        The file is checked (``ResultFileError`` as for :meth:`read`), copied
        next to itself, modified, and renamed back over the original. A symbolic
        link is written through (its target is replaced, the link stays), and a
        store's checksum of the file (``sphbench.run.checksum``) is renewed.
        """
        from sphbench.run import checksum
        path = Path(os.path.realpath(path))
        text = _dumps(list(metrics))
        with cls.open_file(path):
            pass  # validates existence, HDF5-ness, format and version
        recorded = checksum.sidecar(path).is_file()
        with atomic_target(path) as tmp:
            shutil.copyfile(path, tmp)
            with contextlib.suppress(OSError):
                shutil.copymode(path, tmp)
            with h5py.File(tmp, "r+") as f:
                f.attrs["metrics"] = text
                if scene is not None:
                    f.attrs["scene"] = _dumps(scene)
        if recorded:
            checksum.record(path)

    # ------------------------------------------------------------------- read

    @staticmethod
    @contextlib.contextmanager
    def open_file(path: Path) -> Iterator[h5py.File]:
        """Open a result file read-only, or raise ResultFileError."""
        if not path.exists():
            raise ResultFileError(f"{path}: no such file")
        if not path.is_file():
            raise ResultFileError(f"{path}: not a file")
        try:
            is_hdf5 = h5py.is_hdf5(path)
        except OSError as exc:
            raise ResultFileError(f"{path}: cannot read ({exc})") from None
        if not is_hdf5:
            raise ResultFileError(f"{path}: not an HDF5 file")
        try:
            f = h5py.File(path, "r")
        except OSError as exc:
            msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ResultFileError(f"{path}: cannot open HDF5 file ({msg})") from None
        with f:
            fmt = f.attrs.get("format")
            if isinstance(fmt, bytes):
                fmt = fmt.decode("utf-8", "replace")
            if fmt != FORMAT:
                raise ResultFileError(f"{path}: HDF5 file but not a sphbench result "
                                      f"(format attribute {'missing' if fmt is None else repr(fmt)})")
            try:
                fv = int(f.attrs.get("format_version"))
            except (TypeError, ValueError):
                raise ResultFileError(f"{path}: sphbench result without a valid "
                                      "format_version") from None
            if fv > FORMAT_VERSION:
                raise ResultFileError(f"{path}: format_version {fv} is newer than this "
                                      f"sphbench supports ({FORMAT_VERSION}); upgrade sphbench")
            yield f

    @classmethod
    def read(cls, path: str | os.PathLike) -> "RunResult":
        """Load a result file, checked against its layout (``_ResultReader``: every attribute and dataset of
        its type and shape); raises ResultFileError, one line naming the file and what is wrong, if it is not
        one. ``sphbench.workflow.result_checks.check_result_case`` checks it against its case."""
        path = Path(path)
        with cls.open_file(path) as f:
            try:
                result = _ResultReader(f, path).result(cls)
            except ResultFileError:
                raise
            except (KeyError, OSError, ValueError, TypeError) as exc:   # h5py cannot read it back (damaged)
                msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                raise ResultFileError(f"{path}: malformed sphbench result ({msg})") from None
        return result

    @classmethod
    def read_summary(cls, path: str | os.PathLike) -> dict:
        """The run's scalars and JSON attributes only (no arrays): what tables and indexes need, fast."""
        path = Path(path)
        with cls.open_file(path) as f:
            reader = _ResultReader(f, path)
            return {"case": reader.text("case"), "version": reader.text("version"), "created": reader.text("created"),
                    **reader.scalars(), "path": str(path),
                    **{name: reader.json_attr(name) for name in ("parameters", "diagnosis", "metrics", "machine")}}

    # ----------------------------------------------------------------- export

    def to_csv(self, directory: str | os.PathLike) -> list[Path]:
        """Export the time series as CSV files into ``directory``.

        One file ``<case>_<probe key>.csv`` per probe series and one
        ``<case>_diagnostics.csv`` holding all diagnostics (on the union of
        their sample times; NaN where a series has no sample).  Each file starts
        with ``#`` comment lines (case, version, created, description), then a
        header ``time_s,<label> [<unit>],...`` and comma-separated rows.  Names
        have characters outside ``[A-Za-z0-9_.-]`` replaced by ``_``.  Each file
        is written atomically.  Returns the paths written.
        """
        directory = Path(directory)
        jobs: list[tuple[Path, list[str], list[str], np.ndarray, np.ndarray]] = []
        for key, s in self.probes.items():
            comments = [f"series: {s.name}", f"unit: {s.unit}"]
            comments += [f"description: {line}" for line in s.description.splitlines()]
            labels = [_label(c, s.unit) for c in s.columns]
            jobs.append((directory / safe_file_name(f"{self.case}_{key}.csv"),
                         comments, labels, s.time, s.as_2d()))
        if self.diagnostics:
            jobs.append((directory / safe_file_name(f"{self.case}_diagnostics.csv"),
                         *self._diagnostics_table()))

        names = [p.name for p, *_ in jobs]
        clashes = sorted({n for n in names if names.count(n) > 1})
        if clashes:
            raise ValueError(f"CSV export: several series map to {', '.join(clashes)}; "
                             "rename the probes")

        written = []
        for path, comments, labels, time, table in jobs:
            head = ["sphbench result export",
                    f"case: {self.case}",
                    f"version: {self.version}",
                    f"created: {self.created}"] + comments
            _write_csv(path, head, ["time_s"] + labels, time, table)
            written.append(path)
        return written

    def _diagnostics_table(self) -> tuple[list[str], list[str], np.ndarray, np.ndarray]:
        series = list(self.diagnostics.values())
        same = all(s.time.shape == series[0].time.shape
                   and np.array_equal(s.time, series[0].time) for s in series)
        time = series[0].time if same else np.unique(np.concatenate([s.time for s in series]))
        blocks, labels, comments = [], [], []
        all_cols = [c for s in series for c in s.columns]
        for s in series:
            block = s.as_2d()
            if not same:
                full = np.full((time.shape[0], block.shape[1]), np.nan)
                full[np.searchsorted(time, s.time)] = block
                block = full
            blocks.append(block)
            for c in s.columns:
                label = c if all_cols.count(c) == 1 else f"{s.name}.{c}"
                labels.append(_label(label, s.unit))
            text = " ".join(s.description.splitlines())
            comments.append(f"{s.name}: {text}" if text else f"{s.name}")
        table = np.hstack(blocks) if blocks else np.empty((time.shape[0], 0))
        return ["series: diagnostics"] + [f"description: {c}" for c in comments], \
            labels, time, table

    # ---------------------------------------------------------------- summary

    def summary(self) -> dict:
        """A plain-JSON digest of the run (feeds ``sphbench ... --json``)."""
        digest = {
            "case": self.case,
            "parameters": self.parameters,
            "particles": self.particles,
            "ghosts_mean": self.ghosts_mean,
            "steps": self.steps,
            "rhs_evaluations": self.rhs_evaluations,
            "setup_time_s": self.setup_time_s,
            "compile_time_s": self.compile_time_s,
            "loop_time_s": self.loop_time_s,
            "stable": self.stable,
            "diagnosis": self.diagnosis,
            "metrics": self.metrics,
        }
        return json.loads(_dumps(digest))


def _label(column: str, unit: str) -> str:
    return f"{column} [{unit}]" if unit else column


def _fmt(x: float) -> str:
    return repr(float(x))  # shortest round-trip text; nan, inf, -inf as such


def _write_csv(path: Path, comments: list[str], header: list[str],
               time: np.ndarray, table: np.ndarray) -> None:
    buf = io.StringIO()
    for line in comments:
        buf.write(f"# {line}\n")
    csv.writer(buf, lineterminator="\n").writerow(header)
    for t, row in zip(time.tolist(), table.tolist()):
        buf.write(",".join([_fmt(t)] + [_fmt(v) for v in row]))
        buf.write("\n")
    with atomic_target(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(buf.getvalue())


# --------------------------------------------------------------------------- #
# reading: the file's declared layout, checked
# --------------------------------------------------------------------------- #

_FLOAT_ATTRS = ("wall_time_s", "setup_time_s", "compile_time_s", "loop_time_s", "ghosts_mean", "t_reached")
_INT_ATTRS = ("particles", "steps", "rhs_evaluations")
_JSON_DEFAULTS = {"parameters": {}, "scene": {}, "solver": {}, "diagnosis": None, "machine": {}, "metrics": []}


class _ResultReader:
    """A result file read by its layout (module docstring): every attribute and dataset checked for its type
    and shape as it is read (``sphbench.run.schema``), ResultFileError naming the file otherwise."""

    def __init__(self, f: h5py.File, path: Path):
        self.f = f
        self.check = Checks(path, ResultFileError)

    def text(self, name: str, attrs=None, where: str = "attribute") -> str:
        attrs = self.f.attrs if attrs is None else attrs
        return self.check.text(f"{where} {name!r}", attrs[name]) if name in attrs else ""

    def scalars(self) -> dict:
        a, c = self.f.attrs, self.check
        out = {name: c.number(f"attribute {name!r}", a[name], low=0.0) if name in a else 0.0
               for name in _FLOAT_ATTRS}
        out.update({name: c.number(f"attribute {name!r}", a[name], integer=True, low=0) if name in a else 0
                    for name in _INT_ATTRS})
        out["stable"] = c.flag("attribute 'stable'", a["stable"]) if "stable" in a else True
        return out

    def json_attr(self, name: str):
        if name not in self.f.attrs:
            return copy.deepcopy(_JSON_DEFAULTS[name])
        where = f"attribute {name!r}"
        value = self.check.json(where, self.f.attrs[name])
        if name == "metrics":
            return self.check.listing(where, value, of=dict, of_name="a metric (a JSON object)")
        if name == "diagnosis" and value is None:
            return None
        return self.check.mapping(where, value)

    def group(self, name: str, parent=None) -> h5py.Group | None:
        parent = self.f if parent is None else parent
        if name not in parent:
            return None
        g = parent[name]
        if not isinstance(g, h5py.Group):
            self.check.fail(f"{g.name} must be a group, not a dataset")
        return g

    def dataset(self, group: h5py.Group, name: str):
        if name not in group:
            self.check.fail(f"{group.name} lacks its dataset {name!r}")
        ds = group[name]
        if not isinstance(ds, h5py.Dataset):
            self.check.fail(f"{ds.name} must be a dataset, not a group")
        return ds[()]

    def series_table(self, name: str) -> dict[str, Series]:
        table: dict[str, Series] = {}
        group = self.group(name)
        for key in (group or {}):
            g = self.group(key, group)
            where = g.name
            time = self.check.times(f"{where}/time", self.dataset(g, "time"))
            values = self.check.array(f"{where}/values", self.dataset(g, "values"), ndim=(1, 2),
                                      length=time.shape[0])
            columns = None
            if "columns" in g.attrs:
                columns = self.check.listing(f"{where} attribute 'columns'",
                                             self.check.json(f"{where} attribute 'columns'", g.attrs["columns"]),
                                             of=str, of_name="a string")
                k = 1 if values.ndim == 1 else values.shape[1]
                if len(columns) != k:
                    self.check.fail(f"{where} attribute 'columns' has {len(columns)} labels but its values "
                                    f"{k} column(s)")
            table[key] = Series(name=self.text("name", g.attrs, f"{where} attribute") or key, time=time,
                                values=values, columns=columns, unit=self.text("unit", g.attrs, f"{where} attribute"),
                                description=self.text("description", g.attrs, f"{where} attribute"))
        return table

    def particle_arrays(self, g: h5py.Group, n: int | None = None, skip=()) -> dict[str, np.ndarray]:
        """The arrays of a particle group but ``skip``, each (n,) with one n (``n`` given: that one)."""
        arrays = {}
        for name in g:
            if name in skip:
                continue
            a = self.check.array(f"{g.name}/{name}", self.dataset(g, name), length=n)
            n = a.shape[0]
            arrays[name] = a
        return arrays

    def snapshots(self) -> list[Snapshot]:
        group = self.group("snapshots")
        if group is None:
            return []
        out = []
        for key in sorted((k for k in group if k.isdigit()), key=int):
            g = self.group(key, group)
            if "time" not in g.attrs:
                self.check.fail(f"{g.name} has no attribute 'time'")
            t = self.check.number(f"{g.name} attribute 'time'", g.attrs["time"])
            if "xy" in g:   # format 2 stores the positions as one (n, 2) dataset
                xy = self.check.array(f"{g.name}/xy", self.dataset(g, "xy"), ndim=(2,), width=2)
                others = self.particle_arrays(g, xy.shape[0], skip=("xy",))
                arrays = {"x": xy[:, 0].copy(), "y": xy[:, 1].copy(), **others}
            else:
                arrays = self.particle_arrays(g)
            out.append(Snapshot(time=t, arrays=arrays))
        counts = [next(iter(s.arrays.values()), np.empty(0)).shape[0] for s in out]
        if len(set(counts)) > 1:   # one particle set throughout (XDMF's one topology, the animation's frames)
            k = next(k for k, c in enumerate(counts) if c != counts[0])
            self.check.fail(f"snapshot {k} holds {counts[k]} particles, snapshot 0 {counts[0]}")
        if out and "vertices" in group:
            self.check.array("/snapshots/vertices", self.dataset(group, "vertices"), length=counts[0], integer=True)
        return out

    def result(self, cls) -> "RunResult":
        final = self.group("final_state")
        return cls(case=self.text("case"), version=self.text("version"), created=self.text("created"),
                   **self.scalars(), **{name: self.json_attr(name) for name in _JSON_ATTRS},
                   probes=self.series_table("probes"), diagnostics=self.series_table("diagnostics"),
                   snapshots=self.snapshots(), final_state=self.particle_arrays(final) if final else {})

