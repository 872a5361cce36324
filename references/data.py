"""Loaders for digitised experimental data used as validation references.

The data files ship with the package, in ``references/data/``: each is a CSV that starts with a
``#`` header written for this project (columns and units, the publication, where the numbers
were read from and by whom, the source file and any conversion), then a row of column names
(``t_s,h_m``, ``t_s,p_Pa``, ``time_nd,x_over_W``, ...), then the values, character for
character as in the public files they were taken from. ``references/data/MANIFEST.sha256``
(``sha256sum`` format) lists the SHA-256 of every file; a packaged file is checked against it
each time it is read, and a mismatch raises :class:`DataChecksumError` naming the file.

``SPHBENCH_DATA_DIR``, if set, overrides the packaged copy: a file of the same name found there
is read instead (and checked against that directory's own ``MANIFEST.sha256`` if it has one);
a file it lacks is read from the packaged copy. :func:`data_source` says where each data set
came from. No network is used.

Parsed data are cached in memory (``functools.lru_cache``); :func:`clear_cache` empties it.
No value is altered by these loaders: digitising noise (e.g. the early spikes in the P2
pressure) and arbitrary time origins are kept and flagged, never "fixed".
"""

from __future__ import annotations

import functools
import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np

__all__ = [
    "DataUnavailable",
    "DataChecksumError",
    "DataFormatError",
    "Series",
    "ZhouDamBreak",
    "ZhouVoF",
    "BuchnerPressure",
    "OriginalFile",
    "ORIGINALS",
    "PACKAGED_DATA_DIR",
    "MANIFEST_NAME",
    "MARTIN_MOYCE_COLUMN_WIDTH",
    "load_zhou_dambreak",
    "load_zhou_vof",
    "load_buchner_pressure",
    "load_martin_moyce_front",
    "martin_moyce_front_dimensional",
    "data_source",
    "verify_manifest",
    "clear_cache",
]

DATA_DIR_ENV = "SPHBENCH_DATA_DIR"
#: the copy of the data files installed with the package
PACKAGED_DATA_DIR = Path(__file__).resolve().parent / "data"
#: SHA-256 list of the data files, ``sha256sum`` format, in the data directory
MANIFEST_NAME = "MANIFEST.sha256"

#: initial width (and height) a of the Martin & Moyce square column of this data set: 2.25 in
MARTIN_MOYCE_COLUMN_WIDTH = 0.05715


class DataUnavailable(RuntimeError):
    """A data set cannot be read (missing file or directory, bad checksum, bad format)."""


class DataChecksumError(DataUnavailable):
    """A data file does not have the SHA-256 its manifest lists (or is not listed)."""


class DataFormatError(DataUnavailable):
    """A data file does not have the columns this loader expects."""


@dataclass(frozen=True)
class OriginalFile:
    """One data set: its packaged file and the public file its numbers were taken from."""

    key: str
    headed: str  #: file name in references/data/ (and in SPHBENCH_DATA_DIR)
    headed_columns: tuple[str, str]
    units: tuple[str, str]  #: units of the two columns, as the file's ``# columns:`` line gives them
    original_columns: tuple[str, str]  #: column names in the public source file
    repository: str
    commit: str
    path: str
    sha256: str | None  #: SHA-256 of the public source file (None: not recorded)
    citation: str  #: publication and digitisation, one paragraph
    experimental: bool = True  #: False for a published simulation

    @property
    def url(self) -> str:
        return f"https://raw.githubusercontent.com/{self.repository}/{self.commit}/{self.path}"


_OPENMPS = ("openmps/openmps", "86da127f27aff518650f4b1dc5bd67c191652d03")
_TRIXI = ("trixi-framework/TrixiParticles.jl", "9c25aa60107edda22d28dfb43e470a127a589ad5")
_ZHOU = (
    "Experiment: Z.Q. Zhou, J.O. De Kat, B. Buchner (1999), 'A nonlinear 3-D approach to simulate "
    "green water dynamics on deck', Proc. 7th Int. Conf. Numerical Ship Hydrodynamics, Nantes "
    "(MARIN dam break: tank 3.22 m, water column 1.2 m long x 0.6 m high). Digitised by the "
    "OpenMPS developers (method not stated). Time is as stored, with an arbitrary origin "
    "(~3.3 s at the first sample), not referenced to the gate opening."
)
_VOF = (
    "Simulation (not the experiment): Fluent VoF result of K. Abdolmaleki, K.P. Thiagarajan, "
    "M.T. Morris-Thomas (2004), 'Simulation of the dam break problem and impact flows using a "
    "Navier-Stokes solver', 15th Australasian Fluid Mechanics Conf., Sydney, for the MARIN dam "
    "break of Zhou et al. (1999). Digitised by the OpenMPS developers (method not stated). "
    "Dimensionless: t sqrt(g/H) and h/H or p/(rho g H), H = 0.6 m."
)
_BUCHNER = (
    "Experiment: B. Buchner (2002), 'Green Water on Ship-type Offshore Structures', PhD thesis, "
    "Delft University of Technology (the MARIN dam break of Zhou et al. 1999). Manually "
    "extracted by the TrixiParticles.jl developers. Dimensionless: t sqrt(g/H) and "
    "p/(rho g H), H = 0.6 m (file deleted from that repository in the commit after 9c25aa60)."
)


def _openmps(key, headed, columns, units, original_columns, name, sha, citation, experimental=True):
    return OriginalFile(key, headed, columns, units, original_columns, *_OPENMPS,
                        f"Benchmark/DamBreak/zhouetal1999/{name}", sha, citation, experimental)


ORIGINALS: MappingProxyType[str, OriginalFile] = MappingProxyType(
    {
        "zhou_h1": _openmps(
            "zhou_h1", "zhou1999_H1_x2725_water_height.csv", ("t_s", "h_m"), ("s", "m"), ("t", "h"),
            "h1.csv", "056a33c9fa6f930972ae527d2f8a1440412847075a45d1b4316b2763adb525a3", _ZHOU,
        ),
        "zhou_h2": _openmps(
            "zhou_h2", "zhou1999_H2_x2228_water_height.csv", ("t_s", "h_m"), ("s", "m"), ("t", "h"),
            "h2.csv", "8fb5d4c89b958c6bebd6b63359bf5e74850b66aa612e238af665fb9c88edaf67", _ZHOU,
        ),
        "zhou_p2": _openmps(
            "zhou_p2", "zhou1999_P2_wall_pressure.csv", ("t_s", "p_Pa"), ("s", "Pa"), ("t", "p"),
            "p2.csv", "926f5113a2b68b5077acea91323af10fb5063bc16af2167b6a55558a4f4dd9e3", _ZHOU,
        ),
        "vof_h1": _openmps(
            "vof_h1", "zhou1999_numerical_fluent_abdolmaleki2004_h1.csv", ("t_nd", "h_over_H"),
            ("-", "-"), ("t", "h"), "abdolmalekietal2004_h1.csv", None, _VOF, experimental=False,
        ),
        "vof_h2": _openmps(
            "vof_h2", "zhou1999_numerical_fluent_abdolmaleki2004_h2.csv", ("t_nd", "h_over_H"),
            ("-", "-"), ("t", "h"), "abdolmalekietal2004_h2.csv", None, _VOF, experimental=False,
        ),
        "vof_p2": _openmps(
            "vof_p2", "zhou1999_numerical_fluent_abdolmaleki2004_p2.csv", ("t_nd", "p_over_rhogH"),
            ("-", "-"), ("t", "p"), "abdolmalekietal2004_p2.csv", None, _VOF, experimental=False,
        ),
        "buchner_p1": OriginalFile(
            "buchner_p1", "buchner2002_marin_dambreak_P1.csv", ("t_nd", "p_over_rhogH"), ("-", "-"),
            ("time", "P1"), *_TRIXI, "validation/dam_break_2d/exp_pressure_sensor_P1.csv",
            "da90774923a02f22921e766acbb1d88674386f7611fc1d05ddbde7d4bd1a8962", _BUCHNER,
        ),
        "buchner_p2": OriginalFile(
            "buchner_p2", "buchner2002_marin_dambreak_P2.csv", ("t_nd", "p_over_rhogH"), ("-", "-"),
            ("time", "P2"), *_TRIXI, "validation/dam_break_2d/exp_pressure_sensor_P2.csv",
            "9b17a6402d0b4ea258883bccb3c1242f197671eddbaa5f8e7581006c3852120c", _BUCHNER,
        ),
        "martin_moyce_front": OriginalFile(
            "martin_moyce_front", "martin_moyce1952_surge_front_trixi.csv",
            ("time_nd", "x_over_W"), ("-", "-"), ("time", "surge_front"),
            *_TRIXI, "validation/dam_break_2d/exp_surge_front.csv",
            "e1f9858a2f79d64fd5471206633b63a2b0d2d96aaa6422fa1285314fcd47886a",
            "Experiment: J.C. Martin, W.J. Moyce (1952), 'Part IV. An experimental study of the "
            "collapse of liquid columns on a rigid horizontal plane', Phil. Trans. R. Soc. Lond. A "
            "244:312-324, doi:10.1098/rsta.1952.0006. Manually extracted by the TrixiParticles.jl "
            "developers (file deleted from that repository in the commit after 9c25aa60).",
        ),
    }
)


@dataclass(frozen=True, eq=False)
class Series:
    """One digitised time series. Arrays are read-only (they are shared by the cache)."""

    name: str
    t: np.ndarray  #: time, in ``t_unit`` (seconds unless stated)
    values: np.ndarray
    unit: str  #: unit of ``values``
    description: str
    provenance: str
    time_origin_arbitrary: bool
    t_unit: str = "s"

    def __len__(self) -> int:
        return len(self.t)


@dataclass(frozen=True, eq=False)
class ZhouDamBreak:
    """MARIN dam break (Zhou, De Kat & Buchner 1999), 2-D section; x from the reservoir back wall.

    The impact wall is at ``x = tank_length``; the water column initially fills
    ``0 <= x <= column_length``, ``0 <= y <= column_height``.
    """

    h1: Series  #: water height (m) at x = h1_x
    h2: Series  #: water height (m) at x = h2_x
    p2: Series  #: pressure (Pa) on the impact wall, sensor disc centred p2_y above the floor
    tank_length: float = 3.22  #: m
    column_length: float = 1.2  #: m, horizontal extent of the initial water column
    column_height: float = 0.6  #: m, initial water depth H
    h1_x: float = 2.725  #: m
    h2_x: float = 2.228  #: m
    p2_y: float = 0.160  #: m, height of the centre of the P2 sensor on the impact wall
    p2_diameter: float = 0.090  #: m, diameter of the P2 sensor disc

    @property
    def p2_extent(self) -> tuple[float, float]:
        """Vertical span (m) of the P2 sensor disc on the wall."""
        return (self.p2_y - self.p2_diameter / 2, self.p2_y + self.p2_diameter / 2)


@dataclass(frozen=True, eq=False)
class ZhouVoF:
    """Published VoF simulation of the MARIN dam break (Abdolmaleki et al. 2004): NOT the experiment.

    All dimensionless (``t_unit = unit = '-'``): ``t sqrt(g/H)`` from the release, ``h/H`` and
    ``p/(rho g H)`` with ``H = column_height``; probes as in :class:`ZhouDamBreak`.
    """

    h1: Series
    h2: Series
    p2: Series
    column_height: float = 0.6  #: m, the H of the scaling


@dataclass(frozen=True, eq=False)
class BuchnerPressure:
    """Impact-wall pressures of the MARIN dam break from Buchner (2002): experiment, dimensionless.

    ``t sqrt(g/H)`` (release origin as digitised) and ``p/(rho g H)``, ``H = column_height``.
    """

    p1: Series  #: sensor centred p1_y above the floor
    p2: Series  #: sensor centred p2_y above the floor (not Zhou's P2, which is at 0.160 m)
    p1_y: float = 0.160  #: m
    p2_y: float = 0.584  #: m
    column_height: float = 0.6  #: m


# --- locating, checking, parsing ----------------------------------------------------------------
_sources: dict[str, str] = {}


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _read_manifest(folder: Path) -> dict[str, str] | None:
    """``{file name: SHA-256}`` from ``folder/MANIFEST.sha256``; None if the folder has none."""
    manifest = folder / MANIFEST_NAME
    if not manifest.is_file():
        return None
    entries: dict[str, str] = {}
    for lineno, raw in enumerate(manifest.read_text(encoding="utf-8").splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        digest, _, name = line.partition(" ")
        name = name.strip().lstrip("*")  # sha256sum's binary-mode marker
        digest = digest.lower()
        if len(digest) != 64 or not name or any(c not in "0123456789abcdef" for c in digest):
            raise DataChecksumError(f"{manifest}, line {lineno}: expected '<sha256>  <file name>', got {raw!r}")
        entries[name] = digest
    return entries


def _check_sha256(path: Path, manifest: dict[str, str], manifest_path: Path) -> None:
    """Raise :class:`DataChecksumError` (one line, naming the file) unless ``path`` matches its entry."""
    expected = manifest.get(path.name)
    if expected is None:
        raise DataChecksumError(f"{path}: not listed in {manifest_path}, so its SHA-256 cannot be checked")
    got = _sha256(path)
    if got != expected:
        raise DataChecksumError(
            f"{path}: SHA-256 {got} does not match {expected} listed in {manifest_path}; the file "
            "was changed (restore it or reinstall sphbench)"
        )


def verify_manifest(folder: str | os.PathLike | None = None) -> list[str]:
    """Check every file listed in ``folder``'s manifest (default: the packaged copy).

    Returns the names checked; raises :class:`DataChecksumError` at the first missing or
    altered file, and :class:`DataUnavailable` if the folder has no manifest.
    """
    where = PACKAGED_DATA_DIR if folder is None else Path(folder).expanduser()
    manifest = _read_manifest(where)
    if manifest is None:
        raise DataUnavailable(f"{where / MANIFEST_NAME}: no such manifest")
    for name in manifest:
        path = where / name
        if not path.is_file():
            raise DataChecksumError(f"{path}: listed in {where / MANIFEST_NAME} but missing")
        _check_sha256(path, manifest, where / MANIFEST_NAME)
    return sorted(manifest)


def content_lines(text: str, comments: list):
    """(line number from 1, line) of each line of a CSV text that holds cells: blank lines are skipped, and
    the text of each ``#`` line is appended to ``comments``. The packaged data and other codes' CSV files
    (``sphbench.evaluation.tables``) are read alike."""
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            comments.append(stripped[1:].strip())
            continue
        yield number, line


def _parse(text: str, columns: tuple[str, str], where: str) -> tuple[list[str], np.ndarray]:
    """Split a CSV text into its ``#`` header lines and an (n, 2) float array."""
    header: list[str] = []
    found = None
    rows: list[tuple[float, float]] = []
    for lineno, raw in content_lines(text, header):
        cells = [c.strip() for c in raw.strip().split(",")]
        if found is None:
            found = tuple(cells)
            if found != columns:
                raise DataFormatError(
                    f"{where}: expected columns {', '.join(columns)}; found {', '.join(found)}"
                )
            continue
        try:
            if len(cells) != 2:
                raise ValueError
            rows.append((float(cells[0]), float(cells[1])))
        except ValueError:
            raise DataFormatError(f"{where}, line {lineno}: expected two numbers, got {raw!r}") from None
    if found is None or not rows:
        raise DataFormatError(f"{where}: no data rows (expected columns {', '.join(columns)})")
    arr = np.array(rows, dtype=float)
    arr.setflags(write=False)
    return header, arr


def _locate(info: OriginalFile) -> tuple[Path, str, bool]:
    """(path, source description, packaged?) of data set ``info``: the override first."""
    env = os.environ.get(DATA_DIR_ENV)
    note = ""
    if env:
        folder = Path(env).expanduser()
        if not folder.is_dir():
            raise DataUnavailable(
                f"{DATA_DIR_ENV}={env} is not a directory; unset it to use the data installed with "
                f"sphbench ({PACKAGED_DATA_DIR})"
            )
        path = folder / info.headed
        if path.is_file():
            return path, f"{DATA_DIR_ENV}={env}", False
        note = f" ({DATA_DIR_ENV}={env} holds no {info.headed})"
    path = PACKAGED_DATA_DIR / info.headed
    if not path.is_file():
        raise DataUnavailable(
            f"{path}: the packaged data file is missing (an incomplete installation: reinstall "
            f"sphbench, or set {DATA_DIR_ENV} to a directory holding {info.headed})"
        )
    return path, f"packaged copy {PACKAGED_DATA_DIR}{note}", True


def _check_units(header: list[str], info: OriginalFile, where: Path, required: bool) -> None:
    """The header's ``columns: NAME [UNIT], NAME [UNIT]`` line must match the registry."""
    expected = ", ".join(f"{c} [{u}]" for c, u in zip(info.headed_columns, info.units))
    lines = [h for h in header if h.startswith("columns:")]
    if not lines:
        if required:
            raise DataFormatError(f"{where}: no '# columns: {expected}' header line")
        return
    found = lines[0].removeprefix("columns:").strip()
    if found != expected:
        raise DataFormatError(f"{where}: header says columns {found}; expected {expected}")


def _read(key: str) -> tuple[np.ndarray, str]:
    """(n, 2) array and provenance text of data set ``key`` (override directory, else packaged)."""
    info = ORIGINALS[key]
    path, source, packaged = _locate(info)
    manifest_path = path.parent / MANIFEST_NAME
    manifest = _read_manifest(path.parent)
    if manifest is None and packaged:
        raise DataChecksumError(f"{manifest_path}: the packaged manifest is missing (reinstall sphbench)")
    if manifest is not None:
        _check_sha256(path, manifest, manifest_path)
        checked = f"SHA-256 checked against {manifest_path}"
    else:
        checked = f"SHA-256 not checked: {path.parent} has no {MANIFEST_NAME}"
    header, arr = _parse(path.read_text(encoding="utf-8"), info.headed_columns, str(path))
    _check_units(header, info, path, required=packaged)
    _sources[key] = source
    provenance = "\n".join(header) + f"\nLoaded from {path} ({source}); {checked}."
    return arr, provenance


# --- public loaders -----------------------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def load_zhou_dambreak() -> ZhouDamBreak:
    """Water heights H1, H2 and wall pressure P2 of the MARIN dam break (Zhou et al. 1999).

    Times are in seconds with an ARBITRARY origin (the digitised axis starts at ~3.3 s): align
    them before comparing (``time_origin_arbitrary=True``). P2 is in Pa (peak ~5060 Pa =
    0.86 rho g H for rho = 1000 kg/m^3, g = 9.81 m/s^2, H = 0.6 m); its early spikes are
    digitising noise and are kept as stored.
    """
    h1, prov1 = _read("zhou_h1")
    h2, prov2 = _read("zhou_h2")
    p2, prov3 = _read("zhou_p2")
    return ZhouDamBreak(
        h1=Series("H1", h1[:, 0], h1[:, 1], "m",
                  "water height at x = 2.725 m from the reservoir back wall (probe H1)", prov1, True),
        h2=Series("H2", h2[:, 0], h2[:, 1], "m",
                  "water height at x = 2.228 m from the reservoir back wall (probe H2)", prov2, True),
        p2=Series("P2", p2[:, 0], p2[:, 1], "Pa",
                  "pressure on the impact wall, 90 mm sensor disc centred 0.160 m above the floor",
                  prov3, True),
    )


@functools.lru_cache(maxsize=None)
def load_zhou_vof() -> ZhouVoF:
    """The published Fluent VoF simulation of the MARIN dam break (Abdolmaleki et al. 2004).

    NUMERICAL, not experimental: the yardstick the dam-break tolerances are built on. Dimensionless
    and as stored: ``t`` is ``t sqrt(g/H)``, values ``h/H`` (H1, H2) and ``p/(rho g H)`` (P2), with
    ``H = 0.6 m``. The digitised time is not strictly increasing everywhere (H2 has two rows at
    the same time); sort and de-duplicate before interpolating.
    """
    series = []
    for key, name, unit_desc, where in (
        ("vof_h1", "H1", "h/H", "water height at x = 2.725 m (probe H1)"),
        ("vof_h2", "H2", "h/H", "water height at x = 2.228 m (probe H2)"),
        ("vof_p2", "P2", "p/(rho g H)", "pressure on the impact wall, sensor centred 0.160 m above the floor"),
    ):
        arr, prov = _read(key)
        series.append(Series(name, arr[:, 0], arr[:, 1], "-",
                             f"VoF (Fluent) simulation, {unit_desc}: {where}", prov, False, t_unit="-"))
    return ZhouVoF(*series)


@functools.lru_cache(maxsize=None)
def load_buchner_pressure() -> BuchnerPressure:
    """Impact-wall pressures P1 (0.160 m) and P2 (0.584 m) of the MARIN dam break, Buchner (2002).

    Experimental, dimensionless and as stored: ``t`` is ``t sqrt(g/H)``, values ``p/(rho g H)``,
    ``H = 0.6 m``. Buchner's P2 is higher on the wall than Zhou's P2.
    """
    p1, prov1 = _read("buchner_p1")
    p2, prov2 = _read("buchner_p2")
    return BuchnerPressure(
        p1=Series("P1", p1[:, 0], p1[:, 1], "-",
                  "p/(rho g H) on the impact wall, sensor centred 0.160 m above the floor", prov1, False,
                  t_unit="-"),
        p2=Series("P2", p2[:, 0], p2[:, 1], "-",
                  "p/(rho g H) on the impact wall, sensor centred 0.584 m above the floor", prov2, False,
                  t_unit="-"),
    )


@functools.lru_cache(maxsize=None)
def load_martin_moyce_front() -> Series:
    r"""Dam-break surge-front position of Martin & Moyce (1952), dimensionless, as stored.

    ``t`` is the stored ``time`` column ``T``; ``values`` is the stored ``surge_front``
    column ``Z = x/a``, the front's distance from the back wall over the initial column
    width ``a`` (Z = 1 at release); ``t_unit = '-'``. Nothing is rescaled.

    Scaling (conclusion)
    --------------------
    These are Martin & Moyce's data for a **square** column (``n**2 = height/width = 1``,
    ``a = 2.25 in = 0.05715 m``) in their own variables: ``Z = x/a`` and
    ``T = n t sqrt(g/a)``, which for ``n = 1`` is ``t sqrt(g/a) = t sqrt(g/H)``. They are
    NOT ``t [s] * sqrt(9.81)`` against ``x/W`` for a ``W = 1.2 m``, ``H = 0.6 m`` column,
    which is how TrixiParticles.jl plots them.

    Evidence
    --------
    * How TrixiParticles.jl uses the file: validation/dam_break_2d/plot_dam_break_results.jl
      and plot_surge_front.jl set ``H = 0.6`` and ``W = 2H``, and plot the simulated front
      as ``time .* sqrt(9.81)`` against ``max_x ./ W`` over this file's
      ``time, surge_front``. Their pressure plots use ``sqrt(9.81/H)``; the surge-front plot
      does not. ``t sqrt(9.81)`` is ``t sqrt(g/a)`` with ``a = 1 m``, not the 1.2 m they use
      for x, so this looks like a slip in units.
    * Which experiment it is: all ten points match the Martin & Moyce ``n**2 = 1``,
      ``a = 2.25 in`` series tabulated in other codes, to within 0.008 in T and 0.007 in Z
      (digitising scatter). One example is tumaer/jax-sph validation/ref/dambreak_data.py:
      T = 0.43, 0.62, 0.80, 0.97, 1.14, 1.29, 1.45, 1.62, 1.76, 1.93 at Z = 1.11, 1.22, ...,
      3.00, plotted as "x_front / H" against "t[-]" for a square column. The Z values fall
      on MM's grid of 1/9 steps (1/4 in over a = 2.25 in). The file does not fit MM's
      ``n**2 = 2`` Table 2 (T = t sqrt(2g/a) = 0.41, 0.84, 1.19, ..., 2.51 at the same Z, as
      tabulated e.g. in chaos-polymtl/lethe examples/multiphysics/dam-break/dam-break-2d.py):
      there the ratio of times wanders from 0.67 to 1.05.
    * Physics: Ritter's dry-bed solution caps the front speed at ``2 sqrt(g H)``, which is
      ``dZ/dT = 2`` for a square column. The file's late slope, fitted over the last six
      points, is ``dZ/dT = 1.41``, i.e. 0.70 of the cap. That is plausible for a real front
      slowed by the bed. TrixiParticles's reading (x = 1.2 Z m, t = T/sqrt(9.81) s,
      H = 0.6 m) makes the same fit 5.30 m/s, faster than Ritter's 4.85 m/s, which is
      impossible. It also puts the last point at x = 3.6 m, beyond the 3.22 m tank.

    Use :func:`martin_moyce_front_dimensional` to get seconds and metres.
    """
    arr, prov = _read("martin_moyce_front")
    return Series(
        "martin_moyce_front",
        arr[:, 0],
        arr[:, 1],
        "-",
        "dam-break surge-front position Z = x/a against T = t sqrt(g/a), square column "
        "(height = width = a = 2.25 in = 0.05715 m); Martin & Moyce (1952), experimental",
        prov,
        False,
        t_unit="-",
    )


def martin_moyce_front_dimensional(H: float, W: float, g: float = 9.81) -> tuple[np.ndarray, np.ndarray]:
    """Martin & Moyce front as (t in s, x in m) for a column of height ``H`` and width ``W``.

    ``x = Z W`` is measured from the back wall, and ``t = T sqrt(W/g)``. This is Froude
    similarity with the column width as the length scale, which is the stored variables'
    own definition with ``a = W``.

    Assumption: the data are the square-column series (see :func:`load_martin_moyce_front`),
    so for ``H = W`` the conversion is exact, apart from scale effects of the 2.25 in
    experiment. For ``H != W`` it assumes that, over the stored range ``Z <= 3``, the front
    depends on the width and not the height. Two checks support this:

    * MM's own ``n**2 = 2`` column, at the same ``a``, reaches each Z at 0.92-1.06 times the
      physical time of this series (1.2 <= Z <= 3; the first point is 0.67).
    * For the MARIN geometry (H = 0.6 m, W = 1.2 m) the converted front reaches the wall
      (x = 3.22 m) at t sqrt(g/H) = 2.40. Buchner's P1 wall pressure rises at 2.45.

    MM's n-scaling ``t = T W / sqrt(g H)`` would give 3.39 there instead. It matches the
    MARIN speed between probes H2 and H1 better (3.5 m/s against the measured ~3.1 m/s; this
    width scaling gives 4.9 m/s), but it is too late overall. So below ``H/W = 1`` the timing
    is good and the late speed is overestimated.

    Physics guard: the converted speed (a straight-line fit over the last six points, which
    is about ``1.41 sqrt(g W)``) must stay below Ritter's ``2 sqrt(g H)``. Otherwise, roughly
    for ``H/W < 0.5``, a ``ValueError`` is raised.
    """
    values = {}
    for name, value, unit in (("H", H, "m"), ("W", W, "m"), ("g", g, "m/s^2")):
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a real number ({unit}), got {value!r}") from None
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be > 0 ({unit}), got {value}")
        values[name] = v
    H, W, g = values["H"], values["W"], values["g"]
    s = load_martin_moyce_front()
    t = np.array(s.t, dtype=float) * math.sqrt(W / g)
    x = np.array(s.values, dtype=float) * W
    speed = float(np.polyfit(t[-6:], x[-6:], 1)[0])
    ritter = 2.0 * math.sqrt(g * H)
    if speed > ritter:
        raise ValueError(
            f"H/W = {H / W:.3g} is too shallow for this width-scaled conversion: the converted "
            f"front would move at {speed:.3g} m/s, faster than Ritter's bound 2 sqrt(g H) = "
            f"{ritter:.3g} m/s (needs roughly H/W >= 0.5)"
        )
    return t, x


def data_source() -> str:
    """Where the loaded data came from: the packaged copy or ``SPHBENCH_DATA_DIR`` (per data set if mixed)."""
    if not _sources:
        env = os.environ.get(DATA_DIR_ENV)
        where = f"{DATA_DIR_ENV}={env}, then " if env else ""
        return f"no data loaded yet (would read {where}the packaged copy {PACKAGED_DATA_DIR})"
    distinct = sorted(set(_sources.values()))
    if len(distinct) == 1:
        return distinct[0]
    return "; ".join(f"{key}: {src}" for key, src in sorted(_sources.items()))


def clear_cache() -> None:
    """Forget parsed data and recorded sources (e.g. after changing SPHBENCH_DATA_DIR)."""
    load_zhou_dambreak.cache_clear()
    load_zhou_vof.cache_clear()
    load_buchner_pressure.cache_clear()
    load_martin_moyce_front.cache_clear()
    _sources.clear()
