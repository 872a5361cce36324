"""Shared test set-up.

Under pytest-xdist (README's `pytest` runs `-n auto`, at most 4 workers, one test file per worker at a time),
each worker runs numba on one thread: two workers on a 2-core machine then use both cores without
oversubscribing them (two processes of two threads each wait on each other's parallel regions). A thread
count the user set is kept; tests of thread scaling start their own processes with explicit counts.
"""

import os

if os.environ.get("PYTEST_XDIST_WORKER"):
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
