"""Benchmarks time one process: the test suite's xdist workers (pyproject addopts) are switched off here, or
pytest-benchmark would disable itself."""

import pytest


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config):
    if hasattr(config.option, "dist"):
        config.option.dist = "no"
        config.option.numprocesses = None
