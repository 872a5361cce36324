"""numba's compiled kernels live in a folder keyed by every jitted source, so an edit to a callee (kernels.py,
eos.py) cannot leave a stale compiled caller behind."""

import os
import time

import numba.core.config

import sphbench
from sphbench import compiled_cache


def test_the_key_covers_every_jitted_source_and_changes_with_any_of_them(tmp_path):
    files = compiled_cache.jitted_sources()
    names = {p.name for p in files}
    assert {"kernels.py", "eos.py", "physics.py", "walls.py", "neighbours.py", "phases.py"} <= names
    assert "cli.py" not in names   # no jitted code: editing it recompiles nothing
    copies = []
    for path in files:
        copy = tmp_path / path.name
        copy.write_bytes(path.read_bytes())
        copies.append(copy)
    key = compiled_cache.source_key(copies)
    assert key == compiled_cache.source_key(files)
    kernels = next(p for p in copies if p.name == "kernels.py")
    kernels.write_bytes(kernels.read_bytes() + b"\n# an edit\n")
    assert compiled_cache.source_key(copies) != key


def test_numba_caches_in_the_keyed_folder_unless_the_user_chose_one(monkeypatch, tmp_path):
    if os.environ.get("NUMBA_CACHE_DIR"):
        assert sphbench.NUMBA_CACHE is None
    else:
        assert numba.core.config.CACHE_DIR == str(sphbench.NUMBA_CACHE)
        assert sphbench.NUMBA_CACHE.name == compiled_cache.source_key(compiled_cache.jitted_sources())
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(numba.core.config, "CACHE_DIR", str(tmp_path))
    assert compiled_cache.configure() is None and numba.core.config.CACHE_DIR == str(tmp_path)


def test_old_cache_folders_are_pruned_to_the_most_recent(tmp_path):
    folders = []
    for k in range(5):
        folder = tmp_path / f"key{k}"
        folder.mkdir()
        stamp = time.time() - 100 * (5 - k)
        os.utime(folder, (stamp, stamp))
        folders.append(folder)
    compiled_cache._prune(tmp_path, keep=folders[0])
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == ["key0", "key3", "key4"]   # the one in use and the two most recent others
