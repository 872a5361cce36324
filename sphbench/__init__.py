"""sphbench: validation benchmarks for 2D weakly-compressible SPH of violent wave impacts."""

from importlib.metadata import PackageNotFoundError, version as _version

try:
    __version__ = _version("sphbench")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

from sphbench import compiled_cache as _compiled_cache

# before any module decorates a kernel: numba's cache folder follows the jitted sources (compiled_cache)
NUMBA_CACHE = _compiled_cache.configure()
