"""Where numba keeps the compiled kernels: a folder keyed by a hash of every jitted source file.

numba's own on-disk cache checks the source file of the function it compiled, not the files that function
calls: an edit to ``kernels.py`` or ``eos.py`` would leave a stale compiled ``pair_rhs`` (from ``physics.py``)
in use. Keying the whole cache folder by the contents of all the files that hold jitted code makes any such
edit start from an empty folder, at the cost of one full compilation. A ``NUMBA_CACHE_DIR`` the user sets is
left alone. The three most recently used folders are kept; older ones are removed.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
import tempfile
from pathlib import Path

KEEP = 3
_PACKAGES = ("sphbench",)


def jitted_sources(root: Path | None = None) -> list[Path]:
    """The package's source files that define numba-compiled code, in a stable order."""
    root = Path(root) if root else Path(__file__).resolve().parent.parent
    files = []
    for package in _PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            text = path.read_text(encoding="utf-8", errors="replace")
            if "njit" in text or "overload" in text:   # overload: the compile-time choices (core.specialise)
                files.append(path)
    return files


def source_key(files) -> str:
    """A short hash of the files' names and contents."""
    digest = hashlib.sha256()
    for path in files:
        digest.update(Path(path).name.encode())
        digest.update(Path(path).read_bytes())
    return digest.hexdigest()[:16]


def cache_root() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "sphbench" / "numba"


def temporary_root() -> Path | None:
    """The fallback where the user's cache folder cannot be written: one per user in the temporary folder
    (None where there is no usable temporary folder either)."""
    try:
        base = tempfile.gettempdir()
    except OSError:   # FileNotFoundError: "no usable temporary directory"
        return None
    return Path(base) / f"sphbench-numba-{os.getuid() if hasattr(os, 'getuid') else 'user'}"


def _usable(folder: Path) -> bool:
    """The folder exists (made if need be) and takes a new file: numba writes its index files there."""
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        os.utime(folder)   # most recently used
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError:
        return False
    return True


def configure() -> Path | None:
    """Point numba's cache at the folder of the current sources (before any kernel is decorated); returns it,
    or None where the user chose NUMBA_CACHE_DIR or no folder can be written.

    Where the user's cache folder is read-only the temporary folder serves; where that fails too the kernels
    are compiled afresh in every process (numba would otherwise refuse to decorate them: "cannot cache
    function"), and one line says so."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    key = source_key(jitted_sources())
    roots = [root for root in (cache_root(), temporary_root()) if root is not None]
    for root in roots:
        folder = root / key
        if _usable(folder):
            from numba.core import config
            config.CACHE_DIR = str(folder)
            _prune(folder.parent, keep=folder)
            return folder
    _disable_caching()
    print(f"sphbench: warning: no writable folder for compiled kernels ({', '.join(map(str, roots))} "
          "tried): they are compiled afresh in every run", file=sys.stderr)
    return None


caching_disabled = False   # set where no folder could be written: every process compiles the kernels


def _disable_caching():
    """``cache=True`` kernels compiled without an on-disk cache: the dispatcher keeps its null cache."""
    global caching_disabled
    caching_disabled = True
    from numba.core.dispatcher import Dispatcher
    Dispatcher.enable_caching = lambda self: None


def _prune(root: Path, keep: Path):
    try:
        folders = sorted((p for p in root.iterdir() if p.is_dir()), key=lambda p: p.stat().st_mtime, reverse=True)
    except OSError:
        return
    for old in [p for p in folders if p != keep][KEEP - 1:]:
        shutil.rmtree(old, ignore_errors=True)
