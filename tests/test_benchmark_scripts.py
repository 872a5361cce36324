"""Every script in benchmarks/ still imports: they run for hours, rarely, and outside the test suite, so a
renamed function they import (``plotting._save`` once) would otherwise break them unseen."""

import subprocess
import sys
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"
SCRIPTS = sorted(p for p in BENCHMARKS.glob("*.py") if p.name not in ("conftest.py", "_store.py"))

IMPORT_ALL = """
import importlib.util, sys
sys.path.insert(0, sys.argv[1])
for path in sys.argv[2:]:
    spec = importlib.util.spec_from_file_location(path.rsplit("/", 1)[-1][:-3], path)
    spec.loader.exec_module(importlib.util.module_from_spec(spec))
"""


def test_every_benchmark_script_imports():
    assert len(SCRIPTS) >= 10
    done = subprocess.run([sys.executable, "-c", IMPORT_ALL, str(BENCHMARKS), *map(str, SCRIPTS)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
