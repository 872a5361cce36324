"""The line a cold numba cache prints while the kernels compile, and its absence on a warm cache."""

import os
import subprocess
import sys
import textwrap

NOTICE = "compiling the solver's kernels"

# a small cached kernel of the solver, compiled (cold cache) or loaded (warm), and another package's function
SCRIPT = textwrap.dedent("""
    import numba
    import numpy as np
    from sphbench.core import kernels
    from sphbench.run.compile_notice import announce_compilation

    announce_compilation()
    numba.njit(lambda x: x + 1.0)(1.0)
    kernels._on_array(np.array([0.1]), 0.2, kernels.WENDLAND, False)
""")


def _run(tmp_path):
    script = tmp_path / "demo.py"
    script.write_text(SCRIPT)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    done = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stderr


def test_a_cold_cache_says_once_that_it_compiles_and_a_warm_one_says_nothing(tmp_path):
    first = _run(tmp_path)
    assert first.count(NOTICE) == 1, first
    assert str(tmp_path / "cache") in first   # where the compiled code goes
    assert _run(tmp_path).count(NOTICE) == 0


def test_other_code_compiling_prints_nothing(tmp_path):
    script = tmp_path / "other.py"
    script.write_text("import numba\nfrom sphbench.run.compile_notice import announce_compilation\n"
                      "announce_compilation()\nnumba.njit(lambda x: x + 1.0)(1.0)\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0 and NOTICE not in done.stderr, done.stderr


def test_without_a_cache_folder_the_line_says_every_run_compiles(monkeypatch):
    import io
    from types import SimpleNamespace

    from sphbench import compiled_cache
    from sphbench.run.compile_notice import _Announcer

    ours = SimpleNamespace(data={"dispatcher": SimpleNamespace(py_func=SimpleNamespace(__module__="sphbench.core"))})
    lines = {}
    for disabled in (False, True):
        monkeypatch.setattr(compiled_cache, "caching_disabled", disabled)
        stream = io.StringIO()
        _Announcer(stream).on_start(ours)
        lines[disabled] = stream.getvalue()
    assert "first run only" in lines[False] and "cached in" in lines[False]
    assert "every run compiles them" in lines[True] and "cached in" not in lines[True]
