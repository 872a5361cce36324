"""Shared test set-up.

Under pytest-xdist (README's `pytest` runs `-n auto`, at most 4 workers, one test file per worker at a time),
each worker runs numba on one thread: two workers on a 2-core machine then use both cores without
oversubscribing them (two processes of two threads each wait on each other's parallel regions). A thread
count the user set is kept; tests of thread scaling start their own processes with explicit counts.
"""

import importlib.util
import os

import pytest

if os.environ.get("PYTEST_XDIST_WORKER"):
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

# the GPU tests without a GPU run on numba-cuda's simulator and its NVVM (the gpu-sim extra); the light install
# leaves it out
HAVE_NUMBA_CUDA = importlib.util.find_spec("numba_cuda") is not None


def pytest_collection_modifyitems(config, items):
    if HAVE_NUMBA_CUDA:
        return
    skip = pytest.mark.skip(reason='needs numba-cuda: pip install -e ".[test,gpu-sim]"')
    for item in items:
        if "gpu_sim" in item.keywords:
            item.add_marker(skip)
