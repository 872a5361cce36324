"""Writes ``dambreak-vof/``: the published Fluent VoF run of the MARIN dam break (Abdolmaleki et al. 2004,
packaged in references/data/) as another code's run in the interchange folder format, so that

    sphbench score dambreak --external examples/external/dambreak-vof

scores it the way it scores any code. The series are dimensionless on the release clock; the folder holds
them in the units ``sphbench describe dambreak --inputs`` asks for: time in s, H1 and H2 in m, P2 in Pa. The
series has no surge front, so the manifest omits it. Run it again after a change to the packaged data:

    python examples/external/make_dambreak_vof.py
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from references.data import load_zhou_vof
from sphbench.cases.dambreak import G, RHO

FOLDER = Path(__file__).resolve().parent / "dambreak-vof"
MANIFEST_TEXT = """\
# The Fluent VoF run of the MARIN dam break (Abdolmaleki et al. 2004), as digitised by the OpenMPS developers
# (references/data/zhou1999_numerical_fluent_abdolmaleki2004_*.csv); written by make_dambreak_vof.py
case = "dambreak"
omit = ["front"]   # the publication gives no surge front

[code]
name = "Fluent"
version = "VoF (Abdolmaleki et al. 2004), digitised"

[run]
dx = 0.01   # not stated with the digitised series
particles = 0
wall_time_s = 0.0
hardware = "not stated"

[parameters]
column_height = 0.6
"""


def series_csv(series, name: str, unit: str, scale: float, column_height: float) -> str:
    """One probe's CSV: the digitised points in time order, a repeated time kept once, in SI units."""
    order = np.argsort(series.t, kind="stable")
    t, v = np.asarray(series.t)[order], np.asarray(series.values)[order]
    keep = np.concatenate(([True], np.diff(t) > 0))   # the digitised H2 repeats a time
    seconds = t[keep] / math.sqrt(G / column_height)
    rows = "".join(f"{a!r},{b!r}\n" for a, b in zip(seconds.tolist(), (v[keep] * scale).tolist()))
    return f"# {series.description}\ntime_s,{name} [{unit}]\n{rows}"


def folder_files() -> dict[str, str]:
    """{file name: text} of the whole folder."""
    vof = load_zhou_vof()
    H = vof.column_height
    files = {name + ".csv": series_csv(getattr(vof, name.lower()), name, unit, scale, H)
             for name, unit, scale in (("H1", "m", H), ("H2", "m", H), ("P2", "Pa", RHO * G * H))}
    files["manifest.toml"] = MANIFEST_TEXT
    return files


def main() -> int:
    FOLDER.mkdir(exist_ok=True)
    for name, text in folder_files().items():
        (FOLDER / name).write_text(text, encoding="utf-8")
    print(FOLDER)
    return 0


if __name__ == "__main__":
    sys.exit(main())
