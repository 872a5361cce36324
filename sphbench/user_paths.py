"""Checks of the places a user names (--out, --results, --scheduler) before any work starts, and the one line
an OSError on such a place becomes.

A run that starts and only then meets a read-only folder, a file where a folder belongs or a name longer than
the file system allows loses its work; these checks say so up front, in one line naming the option.
"""

from __future__ import annotations

import errno
import os
import socket
import tempfile
from pathlib import Path
from urllib.parse import urlsplit

from sphbench.usage import UsageError

# the longest suffix sphbench adds to a name it is given: a result's checkpoint and the atomic writes'
# temporary companion (".NAME.tmp-PID-XXXXXXXX.h5")
COMPANION_SUFFIX = len(".checkpoint") + len(".tmp-4194304-00000000.h5") + 1
SCHEDULER_SCHEMES = ("tcp", "tls")
CONNECT_TIMEOUT_S = 5.0


class PathError(UsageError):
    """A place the user named that cannot serve: the message names the option and the path."""


def os_error_line(err: OSError) -> str:
    """An OSError as one line naming its path (what the file system said about it)."""
    name = err.filename if err.filename is not None else None
    if err.errno == errno.ENAMETOOLONG and name is not None:
        return f"{str(name)[:60]}...: a name in this path is too long for the file system ({_longest(name)} characters)"
    if name is not None:
        other = f" -> {err.filename2}" if getattr(err, "filename2", None) else ""
        return f"{name}{other}: {err.strerror or err}"
    return str(err)


def _longest(path) -> int:
    return max((len(part) for part in Path(path).parts), default=0)


def _existing_ancestor(path: Path) -> Path:
    """The nearest folder above ``path`` (or ``path`` itself) that exists, skipping names too long to look up."""
    for probe in (path, *path.parents):
        if all(len(part) <= 255 for part in probe.parts) and probe.exists():
            return probe
    return Path(".")


def _name_max(folder: Path) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def _check_names(option: str, path: Path, ancestor: Path, extra: int = 0):
    """Every name in ``path`` within the file system's limit, the last one with ``extra`` characters to spare
    (a file's companions add to its name)."""
    limit = _name_max(ancestor if ancestor.is_dir() else ancestor.parent)
    for k, part in enumerate(path.parts):
        spare = extra if k == len(path.parts) - 1 else 0
        if len(part) + spare > limit:
            why = f" (sphbench adds up to {spare} for its companion files)" if spare else ""
            raise PathError(f"{option}: the name {part[:24]}... is {len(part)} characters; this file system "
                            f"allows {limit - spare} here{why}")


def _check_ancestor(option: str, path: Path, expect: str) -> Path:
    """Names the file system takes, ``path`` a folder or a file as ``expect`` says, and the nearest existing
    folder above it taking a new file (tried, not judged from the mode bits: the superuser passes those on a
    read-only file system too)."""
    ancestor = _existing_ancestor(path)
    _check_names(option, path, ancestor, extra=COMPANION_SUFFIX if expect == "file" else 0)
    if ancestor == path and path.is_dir() != (expect == "folder"):
        raise PathError(f"{option}: {path} is a {'file' if expect == 'folder' else 'folder'}; expected a {expect}")
    if not ancestor.is_dir():
        if ancestor == path:   # an existing file to be replaced: its folder takes the new one
            ancestor = path.parent
        else:
            raise PathError(f"{option}: cannot write to {path} ({ancestor} is a file, not a folder)")
    try:
        with tempfile.TemporaryFile(dir=ancestor):
            pass
    except OSError as err:
        raise PathError(f"{option}: cannot write to {path} (folder {ancestor}: {err.strerror})") from None
    return ancestor


def writable_folder(option: str, path) -> Path:
    """``path`` is, or can be made, a folder sphbench writes files into."""
    _check_ancestor(option, Path(path), "folder")
    return Path(path)


def writable_file(option: str, path) -> Path:
    """``path`` is, or can be made, a file sphbench writes (atomically, beside its checkpoint and temporary
    companions), or an existing one it rewrites so."""
    _check_ancestor(option, Path(path), "file")
    return Path(path)


def check_scheduler(address: str) -> str:
    """A Dask scheduler's address, ``tcp://host:port`` (or tls://), answering a connection now: a wrong one is
    said in one line at once, not after distributed's 30 s of retries."""
    parts = urlsplit(address)
    try:
        port = parts.port
    except ValueError:
        port = None
    if parts.scheme not in SCHEDULER_SCHEMES or not parts.hostname or port is None:
        raise PathError(f"--scheduler: expected an address such as tcp://host:8786, got {address!r}")
    try:
        with socket.create_connection((parts.hostname, port), timeout=CONNECT_TIMEOUT_S):
            pass
    except OSError as err:
        why = err.strerror or type(err).__name__
        raise PathError(f"--scheduler {address}: no scheduler answers there ({why})") from None
    return address
