"""Loaders for digitised experimental data used as validation references.

The project does not ship the data files. They are found, in this order:

1. ``SPHBENCH_DATA_DIR`` -- a directory holding the *headed* CSV copies: each starts with a
   ``#`` provenance block, then a row of renamed columns (``t_s,h_m``, ``t_s,p_Pa``,
   ``time_nd,x_over_W``), then the values, unchanged from the originals.
2. Otherwise the *original* files are fetched from their public source
   (``https://raw.githubusercontent.com/<repository>/<commit>/<path>``) with :mod:`pooch`,
   verified against their SHA-256 and kept in a user cache: ``SPHBENCH_CACHE_DIR`` if set,
   else ``pooch.os_cache("sphbench")``. Their own formats are parsed (``t, h`` / ``t, p``,
   CRLF line ends, for OpenMPS; ``time,surge_front`` for TrixiParticles.jl).

If neither works, :class:`DataUnavailable` says what was tried and how to fix it. A file that
fails its checksum and cannot be replaced raises :class:`DataChecksumError` (a subclass).
Parsed data are cached in memory (``functools.lru_cache``); :func:`clear_cache` empties it.
No value is altered by these loaders: digitising noise (e.g. the early spikes in the P2
pressure) and arbitrary time origins are kept and flagged, never "fixed".
"""

from __future__ import annotations

import functools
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
    "OriginalFile",
    "ORIGINALS",
    "MARTIN_MOYCE_COLUMN_WIDTH",
    "load_zhou_dambreak",
    "load_martin_moyce_front",
    "martin_moyce_front_dimensional",
    "data_source",
    "cache_dir",
    "clear_cache",
]

DATA_DIR_ENV = "SPHBENCH_DATA_DIR"
CACHE_DIR_ENV = "SPHBENCH_CACHE_DIR"
DOWNLOAD_TIMEOUT_S = 30

#: initial width (and height) a of the Martin & Moyce square column of this data set: 2.25 in
MARTIN_MOYCE_COLUMN_WIDTH = 0.05715


class DataUnavailable(RuntimeError):
    """The data could be found neither in ``SPHBENCH_DATA_DIR`` nor in / through the cache."""


class DataChecksumError(DataUnavailable):
    """A cached or downloaded original does not have the SHA-256 it must have."""


class DataFormatError(DataUnavailable):
    """A data file does not have the columns this loader expects."""


@dataclass(frozen=True)
class OriginalFile:
    """Where one data set lives: its headed copy and its original public file."""

    key: str
    headed: str  #: file name of the headed copy in SPHBENCH_DATA_DIR
    headed_columns: tuple[str, str]
    filename: str  #: file name of the original in the pooch cache
    original_columns: tuple[str, str]
    repository: str
    commit: str
    path: str
    sha256: str
    citation: str  #: publication and digitisation, one paragraph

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

ORIGINALS: MappingProxyType[str, OriginalFile] = MappingProxyType(
    {
        "zhou_h1": OriginalFile(
            "zhou_h1", "zhou1999_H1_x2725_water_height.csv", ("t_s", "h_m"),
            "openmps_zhouetal1999_h1.csv", ("t", "h"), *_OPENMPS,
            "Benchmark/DamBreak/zhouetal1999/h1.csv",
            "056a33c9fa6f930972ae527d2f8a1440412847075a45d1b4316b2763adb525a3", _ZHOU,
        ),
        "zhou_h2": OriginalFile(
            "zhou_h2", "zhou1999_H2_x2228_water_height.csv", ("t_s", "h_m"),
            "openmps_zhouetal1999_h2.csv", ("t", "h"), *_OPENMPS,
            "Benchmark/DamBreak/zhouetal1999/h2.csv",
            "8fb5d4c89b958c6bebd6b63359bf5e74850b66aa612e238af665fb9c88edaf67", _ZHOU,
        ),
        "zhou_p2": OriginalFile(
            "zhou_p2", "zhou1999_P2_wall_pressure.csv", ("t_s", "p_Pa"),
            "openmps_zhouetal1999_p2.csv", ("t", "p"), *_OPENMPS,
            "Benchmark/DamBreak/zhouetal1999/p2.csv",
            "926f5113a2b68b5077acea91323af10fb5063bc16af2167b6a55558a4f4dd9e3", _ZHOU,
        ),
        "martin_moyce_front": OriginalFile(
            "martin_moyce_front", "martin_moyce1952_surge_front_trixi.csv",
            ("time_nd", "x_over_W"), "trixi_exp_surge_front.csv", ("time", "surge_front"),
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


# --- locating, fetching, parsing ---------------------------------------------------------------
_sources: dict[str, str] = {}


def cache_dir() -> Path:
    """Cache for downloaded originals: ``$SPHBENCH_CACHE_DIR`` or ``pooch.os_cache('sphbench')``."""
    env = os.environ.get(CACHE_DIR_ENV)
    if env:
        return Path(env).expanduser()
    import pooch

    return Path(pooch.os_cache("sphbench"))


def _download(url: str, output_file, pooch_obj) -> None:
    """Fetch ``url`` into ``output_file`` (the pooch downloader; tests replace this function)."""
    import pooch

    pooch.HTTPDownloader(progressbar=False, timeout=DOWNLOAD_TIMEOUT_S)(url, output_file, pooch_obj)


def _sha256(path: Path) -> str:
    import pooch

    return pooch.file_hash(str(path), alg="sha256")


def _parse(text: str, columns: tuple[str, str], where: str) -> tuple[list[str], np.ndarray]:
    """Split a CSV text into its ``#`` header lines and an (n, 2) float array."""
    header: list[str] = []
    found = None
    rows: list[tuple[float, float]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            header.append(line[1:].strip())
            continue
        cells = [c.strip() for c in line.split(",")]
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


def _fetch_original(info: OriginalFile) -> Path:
    """Return the verified original in the cache, downloading it if needed (pooch)."""
    import pooch

    folder = cache_dir()
    target = folder / info.filename
    corrupted = None
    if target.is_file():
        got = _sha256(target)
        if got != info.sha256:
            corrupted = got
    try:
        fname = pooch.retrieve(
            info.url,
            known_hash=f"sha256:{info.sha256}",
            fname=info.filename,
            path=folder,
            downloader=_download,
            progressbar=False,
        )
    except ValueError as exc:
        if "hash" not in str(exc).lower():
            raise
        raise DataChecksumError(
            f"the file downloaded from {info.url} does not have the expected SHA-256 "
            f"{info.sha256} ({exc}); the source may have changed. Set {DATA_DIR_ENV} to a "
            "directory holding the headed copies instead."
        ) from exc
    except Exception as exc:
        if corrupted is not None:
            raise DataChecksumError(
                f"the cached file {target} is corrupted: its SHA-256 is {corrupted}, expected "
                f"{info.sha256}; re-downloading it from {info.url} failed "
                f"({type(exc).__name__}: {exc}). Delete the file and allow network access, or set "
                f"{DATA_DIR_ENV} to a directory holding the headed copies."
            ) from exc
        raise
    return Path(fname)


def _read(key: str) -> tuple[np.ndarray, str]:
    """(n, 2) array and provenance text of data set ``key``, from the first source that works."""
    info = ORIGINALS[key]
    tried: list[str] = []
    env = os.environ.get(DATA_DIR_ENV)
    if env:
        path = Path(env).expanduser() / info.headed
        if path.is_file():
            header, arr = _parse(path.read_text(encoding="utf-8"), info.headed_columns, str(path))
            _sources[key] = f"{DATA_DIR_ENV}={env}"
            provenance = "\n".join(header) + f"\nLoaded from {path} ({DATA_DIR_ENV})."
            return arr, provenance
        tried.append(f"{DATA_DIR_ENV}={env} holds no file {info.headed}")
    else:
        tried.append(f"{DATA_DIR_ENV} is not set")
    folder = cache_dir()
    try:
        path = _fetch_original(info)
    except DataChecksumError:
        raise
    except Exception as exc:
        tried.append(
            f"fetching the original {info.url} into the cache {folder / info.filename} failed "
            f"({type(exc).__name__}: {exc})"
        )
        raise DataUnavailable(
            f"cannot load the data set '{key}'. Tried: "
            + "; then ".join(tried)
            + f". To fix: set {DATA_DIR_ENV} to a directory holding the headed CSV copies "
            f"(file {info.headed}), or allow network access to raw.githubusercontent.com so the "
            f"original can be downloaded and checked by SHA-256 (cache: {CACHE_DIR_ENV} or "
            "pooch.os_cache('sphbench'))."
        ) from exc
    _, arr = _parse(path.read_text(encoding="utf-8"), info.original_columns, str(path))
    _sources[key] = f"pooch cache {folder} (originals from GitHub, SHA-256 verified)"
    provenance = (
        f"{info.citation}\nOriginal file: {info.url} (repository {info.repository}, commit "
        f"{info.commit}, path {info.path}), SHA-256 {info.sha256} verified; cached as {path}. "
        f"Columns '{', '.join(info.original_columns)}' read verbatim."
    )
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
    """Short description of where the loaded data came from (env directory or pooch cache)."""
    if not _sources:
        env = os.environ.get(DATA_DIR_ENV)
        where = f"{DATA_DIR_ENV}={env}" if env else f"pooch cache {cache_dir()}"
        return f"no data loaded yet (would look in {where})"
    distinct = sorted(set(_sources.values()))
    if len(distinct) == 1:
        return distinct[0]
    return "; ".join(f"{key}: {src}" for key, src in sorted(_sources.items()))


def clear_cache() -> None:
    """Forget parsed data and recorded sources (e.g. after changing SPHBENCH_DATA_DIR)."""
    load_zhou_dambreak.cache_clear()
    load_martin_moyce_front.cache_clear()
    _sources.clear()
