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


STOPPED_SWEEP = """
import sys
from pathlib import Path
sys.path.insert(0, sys.argv[1])
from _store import run_or_load
from sphbench.cases import get_case
case = get_case("hydrostatic")
run_or_load(case, case.resolve({"dx": 0.1, "t_end": 5.0}), Path(sys.argv[2]))
"""


def test_a_sweep_stopped_by_sigterm_says_where_its_checkpoint_is_in_one_line(tmp_path):
    import signal
    import time
    out = tmp_path / "h.h5"
    checkpoint = tmp_path / "h.h5.checkpoint"
    proc = subprocess.Popen([sys.executable, "-c", STOPPED_SWEEP, str(BENCHMARKS), str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240   # a deadline on the wait, not a speed bar: the first compilation
    while not checkpoint.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM, stderr[-2000:]
    assert "Traceback" not in stderr
    assert f"checkpoint: {checkpoint}; rerun the same command to resume" in stderr.strip().splitlines()[-1]
    assert checkpoint.exists() and not out.exists()
