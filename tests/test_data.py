"""Tests of references.data: the data files shipped in references/data/ (headers, columns, units, SHA-256
manifest), the SPHBENCH_DATA_DIR override, and the errors. Every test runs with no network and no
SPHBENCH_DATA_DIR of the caller's: the autouse fixture removes it and blocks sockets."""

import hashlib
import math
import shutil
import socket
import sys
from pathlib import Path

import numpy as np
import pytest

from references import data
from references.data import (
    MANIFEST_NAME,
    ORIGINALS,
    PACKAGED_DATA_DIR,
    DataChecksumError,
    DataFormatError,
    DataUnavailable,
    load_buchner_pressure,
    load_martin_moyce_front,
    load_zhou_dambreak,
    load_zhou_vof,
    martin_moyce_front_dimensional,
    verify_manifest,
)

RHO, G, H_MARIN = 1000.0, 9.81, 0.6
ROOT = Path(__file__).resolve().parents[1]


def _blocked(*args, **kwargs):
    raise OSError("network blocked by the test")


@pytest.fixture(autouse=True)
def offline(monkeypatch):
    """No SPHBENCH_DATA_DIR, no sockets, empty in-memory caches."""
    monkeypatch.delenv("SPHBENCH_DATA_DIR", raising=False)
    monkeypatch.setattr(socket.socket, "connect", _blocked)
    monkeypatch.setattr(socket, "create_connection", _blocked)
    data.clear_cache()
    yield
    data.clear_cache()


@pytest.fixture
def packaged_copy(tmp_path):
    """A copy of the packaged data directory in tmp (to tamper with)."""
    copy = tmp_path / "copy"
    shutil.copytree(PACKAGED_DATA_DIR, copy)
    return copy


def _write_manifest(folder):
    lines = [f"{hashlib.sha256(p.read_bytes()).hexdigest()}  {p.name}" for p in sorted(folder.glob("*.csv"))]
    (folder / MANIFEST_NAME).write_text("\n".join(lines) + "\n")


def _header(path):
    return [line[1:].strip() for line in path.read_text(encoding="utf-8").splitlines() if line.startswith("#")]


# --- the packaged files --------------------------------------------------------------------------
def test_manifest_lists_exactly_the_packaged_files_and_they_match():
    manifest = (PACKAGED_DATA_DIR / MANIFEST_NAME).read_text().splitlines()
    listed = sorted(line.split()[1] for line in manifest if line.strip())
    on_disk = sorted(p.name for p in PACKAGED_DATA_DIR.iterdir() if p.name != MANIFEST_NAME)
    assert listed == on_disk == sorted(i.headed for i in ORIGINALS.values())
    assert verify_manifest() == listed
    for line in manifest:  # sha256sum format, so `sha256sum -c MANIFEST.sha256` works too
        digest, name = line.split("  ")
        assert hashlib.sha256((PACKAGED_DATA_DIR / name).read_bytes()).hexdigest() == digest


@pytest.mark.data
@pytest.mark.parametrize("key", sorted(ORIGINALS))
def test_every_packaged_file_has_its_header_columns_and_units(key):
    info = ORIGINALS[key]
    path = PACKAGED_DATA_DIR / info.headed
    raw = path.read_bytes()
    assert b"\r" not in raw and raw.endswith(b"\n") and raw.isascii()
    header = _header(path)
    assert header[0] == f"file: {info.headed}"
    fields = {h.split(":", 1)[0] for h in header if ":" in h}
    assert {"columns", "publication", "read from", "source file", "conversion"} <= fields
    units = ", ".join(f"{c} [{u}]" for c, u in zip(info.headed_columns, info.units))
    assert f"columns: {units}" in header
    assert ("EXPERIMENT)" in header[1]) == info.experimental and ("NUMERICAL" in header[1]) != info.experimental
    source = next(h for h in header if h.startswith("source file:"))
    assert info.repository in source and info.commit in source and info.path in source
    assert info.sha256 is None or info.sha256 in source
    assert any(h.startswith("conversion: none") for h in header)
    body = [line for line in path.read_text().splitlines() if line and not line.startswith("#")]
    assert tuple(body[0].split(",")) == info.headed_columns
    rows = np.array([[float(v) for v in line.split(",")] for line in body[1:]])
    assert rows.shape[1] == 2 and np.all(np.isfinite(rows))
    arr, provenance = data._read(key)  # the loader reads the same numbers and checks the same header
    np.testing.assert_array_equal(arr, rows)
    assert f"columns: {units}" in provenance and "SHA-256 checked" in provenance


def test_pyproject_ships_the_data_files_as_package_data():
    tomllib = pytest.importorskip("tomllib")
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    globs = config["tool"]["setuptools"]["package-data"]["references"]
    names = [MANIFEST_NAME] + [i.headed for i in ORIGINALS.values()]
    for name in names:
        assert any(Path("data", name).match(g) for g in globs), name
    # and the loader reads them from the package itself, where those globs put them
    import references
    assert PACKAGED_DATA_DIR == Path(references.__file__).resolve().parent / "data"
    for name in names:
        assert (PACKAGED_DATA_DIR / name).is_file(), name


def test_loaders_need_neither_pooch_nor_network(monkeypatch):
    monkeypatch.setitem(sys.modules, "pooch", None)  # `import pooch` would raise
    load_zhou_dambreak(), load_zhou_vof(), load_buchner_pressure(), load_martin_moyce_front()
    assert data.data_source() == f"packaged copy {PACKAGED_DATA_DIR}"


# --- the data sets, from the packaged copy --------------------------------------------------------
@pytest.mark.data
def test_zhou_packaged():
    assert "no data loaded yet" in data.data_source() and str(PACKAGED_DATA_DIR) in data.data_source()
    z = load_zhou_dambreak()
    assert z is load_zhou_dambreak()  # parsed once (lru_cache)
    assert (len(z.h1), len(z.h2), len(z.p2)) == (118, 114, 261)
    for s in (z.h1, z.h2, z.p2):
        assert s.t.shape == s.values.shape and s.t.ndim == 1
        assert np.all(np.diff(s.t) > 0), f"{s.name}: time not increasing"
        assert 3.0 < s.t[0] < 3.5 and s.t[-1] < 10.0  # seconds, arbitrary origin ~3.3 s
        assert s.time_origin_arbitrary and s.t_unit == "s"
        assert not s.t.flags.writeable and not s.values.flags.writeable
        assert "Zhou" in s.provenance and "openmps" in s.provenance and "EXPERIMENT" in s.provenance
    assert z.h1.unit == z.h2.unit == "m" and z.p2.unit == "Pa"
    # water heights: a film before the front arrives, never above the initial column
    for s in (z.h1, z.h2):
        assert s.values.min() >= 0.0 and 0.3 < s.values.max() < z.column_height
        assert s.values[0] < 0.01
    # P2 peak ~5 kPa = 0.86 rho g H
    peak = z.p2.values.max()
    assert 4.5e3 < peak < 5.5e3
    assert peak / (RHO * G * H_MARIN) == pytest.approx(0.86, abs=0.02)
    # the front passes H2 (nearer the column) before H1, then reaches the wall: P2 rises last
    def arrival(s, level):
        return s.t[np.argmax(s.values > level)]
    t_h2, t_h1, t_p2 = arrival(z.h2, 0.015), arrival(z.h1, 0.015), arrival(z.p2, 1000.0)
    assert t_h2 < t_h1 < t_p2
    speed = (z.h1_x - z.h2_x) / (t_h1 - t_h2)
    assert 0.5 * 2 * math.sqrt(G * H_MARIN) < speed < 2 * math.sqrt(G * H_MARIN)  # below Ritter
    # geometry constants
    assert (z.tank_length, z.column_length, z.column_height) == (3.22, 1.2, 0.6)
    assert (z.h1_x, z.h2_x, z.p2_y, z.p2_diameter) == (2.725, 2.228, 0.160, 0.090)
    assert z.p2_extent == pytest.approx((0.115, 0.205))
    assert data.data_source() == f"packaged copy {PACKAGED_DATA_DIR}"
    assert f"Loaded from {PACKAGED_DATA_DIR / ORIGINALS['zhou_p2'].headed}" in z.p2.provenance


@pytest.mark.data
def test_vof_packaged():
    v = load_zhou_vof()
    assert (len(v.h1), len(v.h2), len(v.p2)) == (131, 129, 99)
    for s in (v.h1, v.h2, v.p2):
        assert s.unit == s.t_unit == "-" and not s.time_origin_arbitrary
        assert 0.0 <= s.t[0] < 0.05 and 8.5 < s.t[-1] < 12.0  # t sqrt(g/H) from the release
        assert np.all(np.diff(s.t) >= 0)
        assert "NUMERICAL" in s.provenance and "Abdolmaleki" in s.provenance
    assert np.count_nonzero(np.diff(v.h2.t) == 0) == 1  # the one vertical step, as digitised
    for s in (v.h1, v.h2):
        assert -0.05 < s.values.min() and s.values.max() < 1.0  # h/H
    assert v.p2.values.max() == pytest.approx(0.52, abs=0.01)  # p/(rho g H)
    # same order of events as the experiment: H2, then H1, then the wall
    t_h2, t_h1, t_p2 = (s.t[np.argmax(s.values > 0.1)] for s in (v.h2, v.h1, v.p2))
    assert t_h2 < t_h1 < t_p2


@pytest.mark.data
def test_buchner_packaged():
    b = load_buchner_pressure()
    assert (len(b.p1), len(b.p2)) == (98, 47) and (b.p1_y, b.p2_y) == (0.160, 0.584)
    for s in (b.p1, b.p2):
        assert s.unit == s.t_unit == "-" and np.all(np.diff(s.t) > 0)
        assert "Buchner" in s.provenance and "TrixiParticles" in s.provenance
    # P1 (as high as Zhou's P2) peaks at 0.88 rho g H, like Zhou's 0.86; the higher P2 sensor sees less, later
    assert b.p1.values.max() == pytest.approx(0.877, abs=0.005)
    assert b.p2.values.max() < 0.3 * b.p1.values.max()
    t_p1 = b.p1.t[np.argmax(b.p1.values > 0.1)]
    assert t_p1 == pytest.approx(2.49, abs=0.01)
    assert b.p2.t[np.argmax(b.p2.values > 0.1)] > t_p1


@pytest.mark.data
def test_martin_moyce_packaged():
    mm = load_martin_moyce_front()
    assert mm is load_martin_moyce_front()
    assert mm.t.shape == mm.values.shape == (10,)
    assert mm.unit == "-" and mm.t_unit == "-" and not mm.time_origin_arbitrary
    assert np.all(np.diff(mm.t) > 0) and np.all(np.diff(mm.values) > 0)
    assert 1.0 < mm.values[0] < 1.2 and mm.values[-1] == pytest.approx(3.0, abs=0.01)
    # MM's grid: Z = 1 + k/9 (1/4 in steps over a = 2.25 in)
    k = (mm.values - 1.0) * 9
    assert np.all(np.abs(k - np.round(k)) < 0.12)
    # the square-column series of Martin & Moyce (n^2 = 1, a = 2.25 in), as tabulated elsewhere
    t_n1 = [0.43, 0.62, 0.80, 0.97, 1.14, 1.29, 1.45, 1.62, 1.76, 1.93]
    np.testing.assert_allclose(mm.t, t_n1, atol=0.01)
    # Ritter: in these variables the dry-bed front speed is at most dZ/dT = 2
    slope = np.polyfit(mm.t[-6:], mm.values[-6:], 1)[0]
    assert 0.6 * 2 < slope < 0.8 * 2
    assert "Martin" in mm.provenance and "0.05715" in mm.provenance


@pytest.mark.data
def test_martin_moyce_dimensional():
    mm = load_martin_moyce_front()
    a = data.MARTIN_MOYCE_COLUMN_WIDTH
    t, x = martin_moyce_front_dimensional(a, a)
    np.testing.assert_allclose(t, mm.t * math.sqrt(a / G), rtol=1e-15)
    np.testing.assert_allclose(x, mm.values * a, rtol=1e-15)
    assert t.flags.writeable  # a copy, not the cached array
    # Froude similarity: doubling the size multiplies x by 2 and t by sqrt(2)
    t2, x2 = martin_moyce_front_dimensional(2 * a, 2 * a)
    np.testing.assert_allclose(t2, t * math.sqrt(2), rtol=1e-14)
    np.testing.assert_allclose(x2, 2 * x, rtol=1e-14)
    # never faster than Ritter's 2 sqrt(gH) for the columns it accepts
    for H, W in [(a, a), (0.6, 0.6), (0.6, 1.2), (1.0, 0.5)]:
        tt, xx = martin_moyce_front_dimensional(H, W)
        assert np.polyfit(tt[-6:], xx[-6:], 1)[0] < 2 * math.sqrt(G * H)
        assert xx[0] > W and np.all(np.diff(xx) > 0)
    # MARIN geometry: the front reaches the 3.22 m wall at t sqrt(g/H) ~ 2.4 (Buchner P1 rise: ~2.45)
    tt, xx = martin_moyce_front_dimensional(0.6, 1.2)
    t_wall = np.interp(3.22, xx, tt) * math.sqrt(G / 0.6)
    assert t_wall == pytest.approx(2.40, abs=0.02)
    assert abs(t_wall - load_buchner_pressure().p1.t[np.argmax(load_buchner_pressure().p1.values > 0.05)]) < 0.1
    # TrixiParticles's reading (t = T / sqrt(9.81) s, x = 1.2 Z m) outruns Ritter: rejected reading
    trixi_speed = np.polyfit(mm.t[-6:] / math.sqrt(9.81), 1.2 * mm.values[-6:], 1)[0]
    assert trixi_speed > 2 * math.sqrt(G * 0.6)
    # too shallow a column would need a front faster than Ritter
    with pytest.raises(ValueError, match="Ritter"):
        martin_moyce_front_dimensional(0.3, 1.2)
    for bad in [(0.0, 1.0), (1.0, -1.0), (float("nan"), 1.0)]:
        with pytest.raises(ValueError, match="must be"):
            martin_moyce_front_dimensional(*bad)


# --- the manifest check ---------------------------------------------------------------------------
def _tamper(path):
    text = path.read_text()
    head, sep, body = text.partition("\nt_s,h_m\n")
    assert sep and "0.1" in body
    path.write_text(head + sep + body.replace("0.1", "0.2", 1))


def test_tampered_packaged_file_fails_naming_the_file(packaged_copy, monkeypatch):
    monkeypatch.setattr(data, "PACKAGED_DATA_DIR", packaged_copy)
    bad = packaged_copy / ORIGINALS["zhou_h2"].headed
    _tamper(bad)
    with pytest.raises(DataChecksumError) as err:
        load_zhou_dambreak()
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(f"{bad}: SHA-256")
    assert isinstance(err.value, DataUnavailable)
    assert str(packaged_copy / MANIFEST_NAME) in msg
    load_martin_moyce_front()  # the other files still load
    with pytest.raises(DataChecksumError, match=ORIGINALS["zhou_h2"].headed):
        verify_manifest(packaged_copy)


def test_tampered_file_in_an_override_with_a_manifest_fails(packaged_copy, monkeypatch):
    bad = packaged_copy / ORIGINALS["zhou_h1"].headed
    _tamper(bad)
    monkeypatch.setenv("SPHBENCH_DATA_DIR", str(packaged_copy))
    with pytest.raises(DataChecksumError, match=f"^{bad}: SHA-256"):
        load_zhou_dambreak()


def test_missing_or_incomplete_packaged_manifest_fails(packaged_copy, monkeypatch):
    monkeypatch.setattr(data, "PACKAGED_DATA_DIR", packaged_copy)
    manifest = packaged_copy / MANIFEST_NAME
    lines = manifest.read_text().splitlines()
    manifest.write_text("\n".join(line for line in lines if "surge_front" not in line) + "\n")
    with pytest.raises(DataChecksumError, match="martin_moyce1952_surge_front_trixi.csv: not listed"):
        load_martin_moyce_front()
    manifest.write_text("not a checksum line\n")
    with pytest.raises(DataChecksumError, match="line 1: expected"):
        load_martin_moyce_front()
    manifest.unlink()
    with pytest.raises(DataChecksumError, match="manifest is missing"):
        load_martin_moyce_front()
    with pytest.raises(DataUnavailable, match="no such manifest"):
        verify_manifest(packaged_copy)


def test_packaged_file_with_wrong_units_is_a_format_error(packaged_copy, monkeypatch):
    monkeypatch.setattr(data, "PACKAGED_DATA_DIR", packaged_copy)
    path = packaged_copy / ORIGINALS["zhou_p2"].headed
    path.write_text(path.read_text().replace("# columns: t_s [s], p_Pa [Pa]", "# columns: t_s [s], p_Pa [kPa]"))
    _write_manifest(packaged_copy)  # checksums right, header wrong
    with pytest.raises(DataFormatError, match=r"header says columns t_s \[s\], p_Pa \[kPa\]; expected"):
        load_zhou_dambreak()


def test_missing_packaged_file_is_data_unavailable(packaged_copy, monkeypatch):
    monkeypatch.setattr(data, "PACKAGED_DATA_DIR", packaged_copy)
    (packaged_copy / ORIGINALS["buchner_p2"].headed).unlink()
    with pytest.raises(DataUnavailable, match="buchner2002_marin_dambreak_P2.csv: the packaged data file is missing"):
        load_buchner_pressure()


# --- the SPHBENCH_DATA_DIR override ----------------------------------------------------------------
def test_override_directory_is_read_first_and_packaged_copy_fills_the_gaps(tmp_path, monkeypatch):
    info = ORIGINALS["martin_moyce_front"]
    rows = [line for line in (PACKAGED_DATA_DIR / info.headed).read_text().splitlines()
            if not line.startswith("#")]
    rows[1] = "0.5,1.2"  # a different first point: proves which file was read
    (tmp_path / info.headed).write_text("# my own copy\n" + "\n".join(rows) + "\n")
    monkeypatch.setenv("SPHBENCH_DATA_DIR", str(tmp_path))
    assert f"SPHBENCH_DATA_DIR={tmp_path}, then the packaged copy" in data.data_source()
    mm = load_martin_moyce_front()
    assert (mm.t[0], mm.values[0]) == (0.5, 1.2)
    assert "my own copy" in mm.provenance and "SHA-256 not checked" in mm.provenance
    assert data.data_source() == f"SPHBENCH_DATA_DIR={tmp_path}"
    z = load_zhou_dambreak()  # not in the override: from the packaged copy, and said so
    assert len(z.h1) == 118
    src = data.data_source()
    assert f"martin_moyce_front: SPHBENCH_DATA_DIR={tmp_path}" in src
    assert f"zhou_h1: packaged copy {PACKAGED_DATA_DIR} (SPHBENCH_DATA_DIR={tmp_path} holds no" in src
    data.clear_cache()
    monkeypatch.delenv("SPHBENCH_DATA_DIR")
    assert load_martin_moyce_front().t[0] == pytest.approx(0.43012)


def test_override_with_the_packaged_copy_gives_the_same_data(packaged_copy, monkeypatch):
    ref = [load_zhou_dambreak(), load_zhou_vof(), load_buchner_pressure(), load_martin_moyce_front()]
    data.clear_cache()
    monkeypatch.setenv("SPHBENCH_DATA_DIR", str(packaged_copy))
    got = [load_zhou_dambreak(), load_zhou_vof(), load_buchner_pressure(), load_martin_moyce_front()]
    assert data.data_source() == f"SPHBENCH_DATA_DIR={packaged_copy}"
    pairs = [(getattr(a, n), getattr(b, n)) for a, b in zip(ref[:3], got[:3]) for n in ("h1", "h2", "p2", "p1")
             if hasattr(a, n)] + [(ref[3], got[3])]
    assert len(pairs) == 9
    for a, b in pairs:
        np.testing.assert_array_equal(a.t, b.t)
        np.testing.assert_array_equal(a.values, b.values)
        assert "SHA-256 checked" in b.provenance and str(packaged_copy) in b.provenance


def test_override_that_is_not_a_directory_is_an_error(tmp_path, monkeypatch):
    monkeypatch.setenv("SPHBENCH_DATA_DIR", str(tmp_path / "nowhere"))
    with pytest.raises(DataUnavailable, match="nowhere is not a directory; unset it"):
        load_zhou_dambreak()


def test_override_file_with_unexpected_columns_is_a_format_error(tmp_path, monkeypatch):
    monkeypatch.setenv("SPHBENCH_DATA_DIR", str(tmp_path))
    (tmp_path / ORIGINALS["martin_moyce_front"].headed).write_text(
        "# a provenance line\ntime,surge_front\n0.4,1.1\n"
    )
    with pytest.raises(DataFormatError, match="expected columns time_nd, x_over_W"):
        load_martin_moyce_front()
