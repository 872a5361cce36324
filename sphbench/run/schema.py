"""What a file read from disk must hold, checked where it is read.

A :class:`Checks` names one file and the one-line error type of the module reading it (``ResultFileError``,
``CheckpointError``, ``ConfigError``, ``ExternalInputError``); each check returns the value in the type the
code downstream expects, or raises that error as ``"<file>: <what> must be <allowed>, got <value>"``. So a
hand-edited file is refused at its boundary in one line instead of failing deep in scoring or plotting.

The readers: :func:`read_utf8` (a text file in another encoding or binary: the line and byte), :func:`read_json`
and :func:`read_json_lines` (an append-only log whose last line was cut short: skipped with a warning). A
result file against its case is ``sphbench.workflow.result_checks``, a layer up, where the cases are known.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any, NoReturn

import numpy as np


def _plain(value: Any) -> Any:
    """A numpy scalar as the Python value it holds; bytes decoded (h5py returns either for attributes)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    return value


def _shown(value: Any) -> str:
    text = repr(_plain(value))
    return text if len(text) <= 60 else text[:57] + "..."


class Checks:
    """Checks of the contents of one file, each failing as ``error(f"{where}: ...")``."""

    def __init__(self, where, error: type[Exception]):
        self.where = str(where)
        self.error = error

    def fail(self, what: str) -> NoReturn:
        raise self.error(f"{self.where}: {what}")

    # ------------------------------------------------------------------ scalars
    def number(self, name: str, value: Any, *, integer: bool = False, low: float | None = None,
               high: float | None = None) -> float | int:
        """A finite number (an integer with ``integer``) in [low, high]; a bool or a string is not one."""
        v = _plain(value)
        ok = isinstance(v, int) if integer else isinstance(v, (int, float))
        ok = ok and not isinstance(v, bool) and math.isfinite(v)
        ok = ok and (low is None or v >= low) and (high is None or v <= high)
        if not ok:
            kind = "an integer" if integer else "a finite number"
            bounds = ([] if low is None else [f">= {low:g}"]) + ([] if high is None else [f"<= {high:g}"])
            self.fail(f"{name} must be {kind}{' ' + ' and '.join(bounds) if bounds else ''}, got {_shown(value)}")
        return int(v) if integer else float(v)

    def flag(self, name: str, value: Any) -> bool:
        v = _plain(value)
        if not isinstance(v, bool):
            self.fail(f"{name} must be true or false, got {_shown(value)}")
        return v

    def text(self, name: str, value: Any) -> str:
        v = _plain(value)
        if not isinstance(v, str):
            self.fail(f"{name} must be a string, got {_shown(value)}")
        return v

    # ------------------------------------------------------------------ containers
    def json(self, name: str, text: Any) -> Any:
        """A JSON document stored as a string (NaN and Infinity allowed, as the writer stores them)."""
        try:
            return json.loads(self.text(name, text))
        except json.JSONDecodeError as err:
            self.fail(f"{name} is not valid JSON ({err.msg} at character {err.pos})")

    def mapping(self, name: str, value: Any) -> dict:
        if not isinstance(value, dict):
            self.fail(f"{name} must be a mapping (a JSON object), got {type(value).__name__}")
        return value

    def listing(self, name: str, value: Any, of: type | tuple | None = None, of_name: str = "") -> list:
        """A list, each item of type ``of`` (``of_name`` says what that is)."""
        if not isinstance(value, list):
            self.fail(f"{name} must be a list, got {type(value).__name__}")
        if of is not None:
            for k, item in enumerate(value):
                if not isinstance(item, of):
                    self.fail(f"{name}[{k}] must be {of_name or getattr(of, '__name__', of)}, got {_shown(item)}")
        return value

    # ------------------------------------------------------------------ arrays
    def array(self, name: str, value: Any, *, ndim: tuple = (1,), length: int | None = None,
              width: int | None = None, finite: bool = False, integer: bool = False) -> np.ndarray:
        """A numeric array (its dtype kept) of ``ndim`` dimensions; ``length`` rows, ``width`` columns (2-D),
        ``finite`` values, ``integer`` values."""
        a = np.asarray(value)
        if a.dtype.kind not in "biuf":
            self.fail(f"{name} must hold numbers, got {a.dtype} data")
        if a.ndim not in ndim:
            shapes = " or ".join({1: "(n,)", 2: "(n, k)" if width is None else f"(n, {width})"}.get(d, f"{d}-D")
                                 for d in ndim)
            self.fail(f"{name} must have shape {shapes}, got {a.shape}")
        if width is not None and a.ndim == 2 and a.shape[1] != width:
            self.fail(f"{name} must have shape (n, {width}), got {a.shape}")
        if length is not None and a.shape[0] != length:
            self.fail(f"{name} has {a.shape[0]} rows where {length} are expected")
        if finite and a.size and not np.isfinite(a).all():
            self.fail(f"{name} must be finite (holds {np.count_nonzero(~np.isfinite(a))} non-finite values)")
        if integer and a.dtype.kind == "f" and a.size and not np.array_equal(a, np.round(a)):
            self.fail(f"{name} must hold integers")
        return a

    def times(self, name: str, value: Any) -> np.ndarray:
        """Sample times: 1-D, finite, strictly increasing."""
        t = self.array(name, value, finite=True)
        back = np.nonzero(np.diff(t) <= 0.0)[0]
        if back.size:
            k = back[0] + 1
            self.fail(f"{name} must increase strictly; sample {k} ({float(t[k])!r} s) follows {float(t[k - 1])!r} s")
        return t


class StoreFileError(ValueError):
    """A file of a results store (``sweeps.jsonl``, a stability limit) that is not what its writer writes."""


def read_json(path, error: type[Exception] = StoreFileError) -> Any:
    """A JSON file's document; ``error`` naming the file and the line and column where it breaks."""
    path = Path(path)
    text = read_utf8(path, error)
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise error(f"{path}: not valid JSON ({err.msg} at line {err.lineno}, column {err.colno})") from None


def read_json_lines(path, error: type[Exception] = StoreFileError, warn=None) -> list[tuple[int, Any]]:
    """(line number, document) of each line of an append-only log of one JSON document per line. A last line
    without its newline that does not parse is an append cut short: skipped, with ``warn`` (stderr by
    default) naming it; any other line that does not parse is ``error`` naming the file and the line."""
    path = Path(path)
    lines = read_utf8(path, error).split("\n")
    out = []
    for k, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            out.append((k, json.loads(line)))
        except json.JSONDecodeError as err:
            if k == len(lines):   # no newline after it: the writer stopped mid-line
                (warn or _to_stderr)(f"sphbench: {path} line {k}: skipping a last line cut short ({err.msg})")
                continue
            raise error(f"{path} line {k}: not valid JSON ({err.msg} at column {err.colno})") from None
    return out


def read_utf8(path, error: type[Exception], where: str | None = None) -> str:
    """The text of a file that must be UTF-8 (a leading byte-order mark dropped); ``error`` naming ``where``
    (the path by default) and, for another encoding or a binary file, the line and offset of the first byte
    that is not UTF-8."""
    where = str(path) if where is None else where
    try:
        data = Path(path).read_bytes()
    except OSError as err:
        raise error(f"{where}: cannot read it ({err.strerror or err})") from None
    try:
        return data.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        raise error(f"{where}: not UTF-8 text (line {line}: byte {err.start} is 0x{data[err.start]:02x}); save "
                    "it as UTF-8") from None


def _to_stderr(message: str) -> None:
    print(message, file=sys.stderr)
