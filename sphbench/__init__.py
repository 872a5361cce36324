"""sphbench: validation benchmarks for 2D weakly-compressible SPH of violent wave impacts."""

from importlib.metadata import PackageNotFoundError, version as _version

try:
    __version__ = _version("sphbench")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

from sphbench import compiled_cache as _compiled_cache

# before any module decorates a kernel: numba's cache folder follows the jitted sources (compiled_cache)
NUMBA_CACHE = _compiled_cache.configure()

# the Python interface (sphbench.api), imported on first use so that `import sphbench` stays cheap
_API = ("Ensemble", "Ladder", "Run", "UsageError", "case_inputs", "describe_case", "get_case", "input_errors",
        "list_cases", "plan_sweep", "read_result", "rerun", "run_case", "run_ensemble", "run_ladder", "score_external",
        "score_result", "sweep")


def __getattr__(name):
    if name in _API:
        from sphbench import api
        return getattr(api, name)
    raise AttributeError(f"module 'sphbench' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_API])
