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


def test_with_no_writable_cache_folder_kernels_compile_uncached_with_one_line(tmp_path):
    """Neither the user's cache folder nor the temporary folder takes files (here: each is a regular file):
    numba would refuse to decorate the kernels ("cannot cache function"); they compile in memory instead."""
    import subprocess
    import sys
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("")
    code = ("import tempfile; tempfile.tempdir = %r\n"
            "import numpy as np, sphbench, numba.core.config as c\n"
            "from sphbench.core import kernels\n"
            "print(sphbench.NUMBA_CACHE, float(kernels._on_array(np.array([0.5]), 1.0, 0, False)[0]) > 0)\n" % str(blocker))
    env = {**os.environ, "XDG_CACHE_HOME": str(blocker)}
    env.pop("NUMBA_CACHE_DIR", None)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["None", "True"]
    warning = run.stderr.strip().splitlines()
    assert len(warning) == 1 and "no writable folder for compiled kernels" in warning[0], run.stderr


def test_a_read_only_cache_folder_falls_back_to_the_temporary_folder(tmp_path, monkeypatch):
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(compiled_cache.tempfile, "tempdir", str(tmp_path))
    monkeypatch.setattr(numba.core.config, "CACHE_DIR", numba.core.config.CACHE_DIR)
    folder = compiled_cache.configure()
    assert folder.parent == compiled_cache.temporary_root() and folder.parent.parent == tmp_path
    assert numba.core.config.CACHE_DIR == str(folder)
