"""Tests of references.data: loading through SPHBENCH_DATA_DIR, the checksum-and-parse path
of the original files (no network: the cache is pre-filled or the downloader is replaced),
and the errors when nothing works."""

import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from references import data
from references.data import (
    ORIGINALS,
    DataChecksumError,
    DataUnavailable,
    load_martin_moyce_front,
    load_zhou_dambreak,
    martin_moyce_front_dimensional,
)

RHO, G, H_MARIN = 1000.0, 9.81, 0.6


class NetworkBlocked(ConnectionError):
    pass


def _no_network(url, output_file, pooch_obj):
    raise NetworkBlocked(f"network blocked by the test (asked for {url})")


@pytest.fixture(autouse=True)
def fresh_cache(monkeypatch):
    """Every test starts with empty in-memory caches and no network."""
    monkeypatch.setattr(data, "_download", _no_network)
    data.clear_cache()
    yield
    data.clear_cache()


@pytest.fixture
def data_dir():
    env = os.environ.get("SPHBENCH_DATA_DIR")
    if not env:
        pytest.skip("SPHBENCH_DATA_DIR is not set (CI points it at the digitised-data directory)")
    path = Path(env)
    missing = [i.headed for i in ORIGINALS.values() if not (path / i.headed).is_file()]
    missing += [f"original/{i.filename}" for i in ORIGINALS.values()
                if not (path / "original" / i.filename).is_file()]
    if missing:
        pytest.skip(f"SPHBENCH_DATA_DIR={env} lacks {', '.join(missing)}")
    return path


@pytest.fixture
def offline_cache(tmp_path, monkeypatch):
    """No SPHBENCH_DATA_DIR, an empty SPHBENCH_CACHE_DIR in tmp."""
    monkeypatch.delenv("SPHBENCH_DATA_DIR", raising=False)
    cache = tmp_path / "cache"
    monkeypatch.setenv("SPHBENCH_CACHE_DIR", str(cache))
    return cache


def _headed_copies(monkeypatch, data_dir):
    monkeypatch.setenv("SPHBENCH_DATA_DIR", str(data_dir))
    data.clear_cache()
    zhou, mm = load_zhou_dambreak(), load_martin_moyce_front()
    data.clear_cache()
    return zhou, mm


def _assert_same_data(zhou_a, mm_a, zhou_b, mm_b):
    for name in ("h1", "h2", "p2"):
        a, b = getattr(zhou_a, name), getattr(zhou_b, name)
        np.testing.assert_array_equal(a.t, b.t)
        np.testing.assert_array_equal(a.values, b.values)
        assert (a.unit, a.name, a.time_origin_arbitrary) == (b.unit, b.name, b.time_origin_arbitrary)
    np.testing.assert_array_equal(mm_a.t, mm_b.t)
    np.testing.assert_array_equal(mm_a.values, mm_b.values)


# --- through SPHBENCH_DATA_DIR -------------------------------------------------------------------
@pytest.mark.data
def test_zhou_through_data_dir(data_dir, monkeypatch):
    monkeypatch.setenv("SPHBENCH_DATA_DIR", str(data_dir))
    z = load_zhou_dambreak()
    assert z is load_zhou_dambreak()  # parsed once (lru_cache)
    assert (len(z.h1), len(z.h2), len(z.p2)) == (118, 114, 261)
    for s in (z.h1, z.h2, z.p2):
        assert s.t.shape == s.values.shape and s.t.ndim == 1
        assert np.all(np.diff(s.t) > 0), f"{s.name}: time not increasing"
        assert 3.0 < s.t[0] < 3.5 and s.t[-1] < 10.0  # seconds, arbitrary origin ~3.3 s
        assert s.time_origin_arbitrary and s.t_unit == "s"
        assert not s.t.flags.writeable and not s.values.flags.writeable
        assert "Zhou" in s.provenance and "openmps" in s.provenance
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
    assert "SPHBENCH_DATA_DIR" in data.data_source() and str(data_dir) in data.data_source()


@pytest.mark.data
def test_martin_moyce_through_data_dir(data_dir, monkeypatch):
    monkeypatch.setenv("SPHBENCH_DATA_DIR", str(data_dir))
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


@pytest.mark.data
def test_martin_moyce_dimensional(data_dir, monkeypatch):
    monkeypatch.setenv("SPHBENCH_DATA_DIR", str(data_dir))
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
    # MARIN geometry: the front reaches the 3.22 m wall at t sqrt(g/H) ~ 2.4 (Buchner P1 rise: 2.45)
    tt, xx = martin_moyce_front_dimensional(0.6, 1.2)
    t_wall = np.interp(3.22, xx, tt) * math.sqrt(G / 0.6)
    assert t_wall == pytest.approx(2.40, abs=0.02)
    # TrixiParticles's reading (t = T / sqrt(9.81) s, x = 1.2 Z m) outruns Ritter: rejected reading
    trixi_speed = np.polyfit(mm.t[-6:] / math.sqrt(9.81), 1.2 * mm.values[-6:], 1)[0]
    assert trixi_speed > 2 * math.sqrt(G * 0.6)
    # too shallow a column would need a front faster than Ritter
    with pytest.raises(ValueError, match="Ritter"):
        martin_moyce_front_dimensional(0.3, 1.2)
    for bad in [(0.0, 1.0), (1.0, -1.0), (float("nan"), 1.0)]:
        with pytest.raises(ValueError, match="must be"):
            martin_moyce_front_dimensional(*bad)


# --- the originals: checksum and parse, without network -----------------------------------------
@pytest.mark.data
def test_originals_from_prefilled_cache_equal_headed_copies(data_dir, offline_cache, monkeypatch):
    zhou_ref, mm_ref = _headed_copies(monkeypatch, data_dir)
    monkeypatch.delenv("SPHBENCH_DATA_DIR")
    offline_cache.mkdir()
    for info in ORIGINALS.values():  # the names pooch is told to use in the cache
        shutil.copyfile(data_dir / "original" / info.filename, offline_cache / info.filename)
    zhou, mm = load_zhou_dambreak(), load_martin_moyce_front()  # pooch verifies, no download
    _assert_same_data(zhou, mm, zhou_ref, mm_ref)
    assert "pooch cache" in data.data_source() and str(offline_cache) in data.data_source()
    info = ORIGINALS["zhou_p2"]
    assert info.sha256 in zhou.p2.provenance and info.url in zhou.p2.provenance
    assert zhou.p2.description == zhou_ref.p2.description


@pytest.mark.data
def test_download_path_with_a_fake_server(data_dir, offline_cache, monkeypatch):
    zhou_ref, mm_ref = _headed_copies(monkeypatch, data_dir)
    monkeypatch.delenv("SPHBENCH_DATA_DIR")
    by_url = {i.url: data_dir / "original" / i.filename for i in ORIGINALS.values()}
    asked = []

    def fake_server(url, output_file, pooch_obj):
        asked.append(url)
        payload = by_url[url].read_bytes()
        if hasattr(output_file, "write"):
            output_file.write(payload)
        else:
            Path(output_file).write_bytes(payload)

    monkeypatch.setattr(data, "_download", fake_server)
    zhou, mm = load_zhou_dambreak(), load_martin_moyce_front()
    _assert_same_data(zhou, mm, zhou_ref, mm_ref)
    assert sorted(asked) == sorted(by_url)
    for info in ORIGINALS.values():
        assert info.url == (f"https://raw.githubusercontent.com/{info.repository}/{info.commit}/"
                            f"{info.path}")
        assert (offline_cache / info.filename).is_file()
    # a second process-level load reads the verified cache and downloads nothing
    data.clear_cache()
    monkeypatch.setattr(data, "_download", _no_network)
    load_zhou_dambreak(), load_martin_moyce_front()


@pytest.mark.data
def test_corrupted_cached_file_raises_checksum_error(data_dir, offline_cache):
    offline_cache.mkdir()
    for info in ORIGINALS.values():
        shutil.copyfile(data_dir / "original" / info.filename, offline_cache / info.filename)
    bad = offline_cache / ORIGINALS["zhou_h2"].filename
    bad.write_bytes(bad.read_bytes().replace(b"0.12", b"0.13", 1))
    with pytest.raises(DataChecksumError) as err:
        load_zhou_dambreak()
    msg = str(err.value)
    assert isinstance(err.value, DataUnavailable)
    assert str(bad) in msg and "SHA-256" in msg and ORIGINALS["zhou_h2"].sha256 in msg
    assert "SPHBENCH_DATA_DIR" in msg


def test_downloaded_file_with_wrong_hash_raises_checksum_error(offline_cache, monkeypatch):
    def tampering_server(url, output_file, pooch_obj):
        payload = b"t, h\r\n1.0, 2.0\r\n"
        if hasattr(output_file, "write"):
            output_file.write(payload)
        else:
            Path(output_file).write_bytes(payload)

    monkeypatch.setattr(data, "_download", tampering_server)
    with pytest.raises(DataChecksumError, match="SHA-256"):
        load_martin_moyce_front()
    assert not (offline_cache / ORIGINALS["martin_moyce_front"].filename).exists()


# --- nothing works --------------------------------------------------------------------------------
def test_no_data_dir_and_no_network_raises_data_unavailable(offline_cache):
    with pytest.raises(DataUnavailable) as err:
        load_zhou_dambreak()
    msg = str(err.value)
    assert not isinstance(err.value, DataChecksumError)
    assert "SPHBENCH_DATA_DIR is not set" in msg  # what was tried ...
    assert ORIGINALS["zhou_h1"].url in msg and "network blocked" in msg
    assert "set SPHBENCH_DATA_DIR" in msg and "allow network" in msg  # ... and how to fix it
    with pytest.raises(DataUnavailable, match="SPHBENCH_DATA_DIR"):
        load_martin_moyce_front()
    assert "no data loaded yet" in data.data_source()


def test_data_dir_without_the_file_falls_back_then_explains(tmp_path, offline_cache, monkeypatch):
    empty = tmp_path / "empty"
    empty.mkdir()
    monkeypatch.setenv("SPHBENCH_DATA_DIR", str(empty))
    with pytest.raises(DataUnavailable) as err:
        load_martin_moyce_front()
    msg = str(err.value)
    assert f"SPHBENCH_DATA_DIR={empty} holds no file martin_moyce1952_surge_front_trixi.csv" in msg
    assert ORIGINALS["martin_moyce_front"].url in msg


def test_headed_file_with_unexpected_columns_is_a_format_error(tmp_path, offline_cache, monkeypatch):
    monkeypatch.setenv("SPHBENCH_DATA_DIR", str(tmp_path))
    (tmp_path / ORIGINALS["martin_moyce_front"].headed).write_text(
        "# a provenance line\ntime,surge_front\n0.4,1.1\n"
    )
    with pytest.raises(data.DataFormatError, match="expected columns time_nd, x_over_W"):
        load_martin_moyce_front()
