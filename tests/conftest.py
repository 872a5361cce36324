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
# the quick tier (``pytest -m quick``): every test but the ci validation runs, the CUDA simulator's and the slow
# reference solves
NOT_QUICK = ("validation", "gpu_sim", "slow")


@pytest.hookimpl(tryfirst=True)   # before ``-m`` selects: the quick marker must be on the items by then
def pytest_collection_modifyitems(config, items):
    skip = pytest.mark.skip(reason='needs numba-cuda: pip install -e ".[test,gpu-sim]"')
    for item in items:
        if not any(name in item.keywords for name in NOT_QUICK):
            item.add_marker(pytest.mark.quick)
        if "gpu_sim" in item.keywords and not HAVE_NUMBA_CUDA:
            item.add_marker(skip)
