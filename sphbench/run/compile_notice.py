"""One line on stderr when numba compiles sphbench's kernels instead of loading them from its cache.

On a cold cache (a fresh install, or the first run after an edit to a jitted source: ``compiled_cache``) the
first run compiles for minutes before its progress bar appears. numba broadcasts a ``numba:compile`` event
only for a real compilation, never for a function loaded from its cache, so a listener on it says so exactly
when it happens, and a warm cache prints nothing.
"""

from __future__ import annotations

import sys

from numba.core import config, event

_listener = None


def _is_ours(dispatcher) -> bool:
    module = getattr(getattr(dispatcher, "py_func", None), "__module__", "") or ""
    return module == "sphbench" or module.startswith("sphbench.")


class _Announcer(event.Listener):
    """Prints the line on the first compilation of a sphbench function, then stays silent."""

    def __init__(self, stream):
        self.stream = stream
        self.done = False

    def on_start(self, ev):
        if self.done or not _is_ours((ev.data or {}).get("dispatcher")):
            return
        self.done = True
        from sphbench import compiled_cache
        if compiled_cache.caching_disabled:
            line = ("sphbench: compiling the solver's kernels (about 2 min of CPU, longer on a busy machine; no "
                    "writable cache folder, so every run compiles them)")
        else:
            where = config.CACHE_DIR or "__pycache__ beside the sources"
            line = (f"sphbench: compiling the solver's kernels (first run only, about 2 min of CPU, longer on a "
                    f"busy machine; cached in {where})")
        print(line, file=self.stream or sys.stderr, flush=True)

    def on_end(self, ev):
        pass


def announce_compilation(stream=None) -> None:
    """From now on, say once per process when numba compiles a sphbench kernel (``stream``: stderr)."""
    global _listener
    if _listener is None:
        _listener = _Announcer(stream)
        event.register("numba:compile", _listener)
