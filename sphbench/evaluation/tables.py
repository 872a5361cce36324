"""The interchange format's CSV tables: ``#`` comment lines, a header of ``label [unit]`` cells, one row per
sample (``time_s`` first for a time series); an empty cell is NaN, inf is refused. Read by the external runs'
folders (``sphbench.workflow.external``) and a user's measured series (``sphbench.evaluation.user_reference``)
alike; every problem is an :class:`ExternalInputError`, one line naming the file and what is wrong.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from references.data import content_lines
from sphbench.run.schema import read_utf8


class ExternalInputError(ValueError):
    """An external run's folder (or a user's table) that cannot be scored: one line naming the file and what is
    wrong."""


@dataclass
class Table:
    """A CSV file read: its ``#`` comments, column labels and units, and its numbers (rows x columns)."""

    path: Path
    comments: list
    labels: list
    units: list
    data: np.ndarray
    lines: list = field(default_factory=list)   # the file's line number of each row

    def index(self, label):
        return self.labels.index(label) if label in self.labels else None


_HEADER = re.compile(r"(.*?)\s*\[([^\[\]]*)\]\s*")


def _split_label(cell: str) -> tuple[str, str]:
    m = _HEADER.fullmatch(cell.strip())
    return (m[1].strip(), m[2].strip()) if m else (cell.strip(), "")


def read_table(path, time=True) -> Table:
    """A CSV file of the interchange format; with ``time``, its first column must be ``time_s`` (finite,
    strictly increasing, at least one row)."""
    path = Path(path)
    text = read_utf8(path, ExternalInputError)   # a spreadsheet's byte-order mark dropped
    comments, header, rows, lines = [], None, [], []
    for number, line in content_lines(text, comments):
        cells = next(csv.reader([line]))
        if header is None:
            header = cells
            continue
        if len(cells) != len(header):
            raise ExternalInputError(f"{path}: line {number} has {len(cells)} fields, the header {len(header)}")
        rows.append(cells)
        lines.append(number)
    if header is None:
        raise ExternalInputError(f"{path}: no header line (expected "
                                 f"{'time_s,<column> [<unit>],...' if time else '<column> [<unit>],...'})")
    labels, units = map(list, zip(*(_split_label(c) for c in header)))
    seen = set()
    for label in labels:
        if not label:
            raise ExternalInputError(f"{path}: the header has an empty column label")
        if label in seen:
            raise ExternalInputError(f"{path}: column {label!r} appears twice in the header")
        seen.add(label)
    data = _numbers(path, rows, lines, len(header))
    inf = np.argwhere(np.isinf(data))
    if inf.size:   # NaN is a missing value; inf is no measurement
        i, j = inf[0]
        raise ExternalInputError(f"{path}: line {lines[i]}: column {labels[j]!r} is {float(data[i, j])!r}; values "
                                 "must be finite or NaN (missing)")
    table = Table(path, comments, labels, units, data, lines)
    if time:
        first = (labels[0], units[0])
        if first not in (("time_s", ""), ("time", "s"), ("time_s", "s")):
            raise ExternalInputError(f"{path}: the first column is {header[0].strip()!r}; it must be time_s "
                                     "(seconds)")
        if not rows:
            raise ExternalInputError(f"{path}: no data rows")
        t = data[:, 0]
        bad = np.nonzero(~np.isfinite(t))[0]
        if bad.size:
            raise ExternalInputError(f"{path}: line {lines[bad[0]]}: time_s is {float(t[bad[0]])!r}; times must be "
                                     "finite")
        back = np.nonzero(np.diff(t) <= 0.0)[0]
        if back.size:
            k = back[0] + 1
            raise ExternalInputError(f"{path}: line {lines[k]}: time_s {float(t[k])!r} after {float(t[k - 1])!r}; "
                                     "times must be strictly increasing")
    return table


def _numbers(path, rows, lines, width) -> np.ndarray:
    if not rows:
        return np.empty((0, width))
    try:
        return np.array(rows, dtype=np.float64)
    except ValueError:
        pass
    out = np.empty((len(rows), width))
    for i, row in enumerate(rows):
        for j, cell in enumerate(row):
            cell = cell.strip()
            if not cell:
                out[i, j] = math.nan   # an empty cell is a missing value
                continue
            try:
                out[i, j] = float(cell)
            except ValueError:
                raise ExternalInputError(f"{path}: line {lines[i]}: {cell!r} is not a number") from None
    return out
