"""A checksum beside a result file, so that a store lists only what is complete and unchanged.

``<file>.sha256`` holds one line in ``sha256sum``'s format (``<hex>  <file name>``; ``sha256sum -c`` checks it),
written atomically once the result is complete. :func:`verify` tells ``ok`` (the content matches), ``corrupt``
(it does not, or the file is not a complete result) and, for a file without a checksum (written by an older
version, or by a run killed between its result and its checksum), opens it fully as a result and records its
checksum when it reads.
"""

from __future__ import annotations

import contextlib
import hashlib
from pathlib import Path

SUFFIX = ".sha256"
OK, CORRUPT = "ok", "corrupt"
_CHUNK = 1 << 20


def sidecar(path) -> Path:
    path = Path(path)
    return path.with_name(path.name + SUFFIX)


def digest(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(_CHUNK), b""):
            h.update(block)
    return h.hexdigest()


def record(path) -> Path:
    """Write ``path``'s checksum beside it (atomically)."""
    from sphbench.run.result import atomic_target
    path = Path(path)
    with atomic_target(sidecar(path)) as tmp:
        tmp.write_text(f"{digest(path)}  {path.name}\n", encoding="utf-8")
    return sidecar(path)


def recorded(path) -> str | None:
    """The checksum recorded for ``path`` (None where there is none or it is unreadable)."""
    try:
        text = sidecar(path).read_text(encoding="utf-8").split()
    except (OSError, UnicodeDecodeError):
        return None
    return text[0] if text and len(text[0]) == 64 else None


def mismatch(path) -> str:
    """Why ``path`` does not match its recorded checksum ("" where it does, or where none is recorded)."""
    expected = recorded(path)
    if expected is None:
        return ""
    try:
        actual = digest(path)
    except OSError as err:
        return f"cannot read it ({err.strerror})"
    return "" if actual == expected else f"its content does not match its checksum {sidecar(path).name}"


def verify(path) -> tuple[str, str]:
    """(``ok`` or ``corrupt``, why) for a result file; one without a checksum is read in full and, when it
    reads, checksummed (best effort: a read-only store stays as it is)."""
    from sphbench.run.result import ResultFileError, RunResult
    path = Path(path)
    if recorded(path) is not None:
        why = mismatch(path)
        return (CORRUPT, why) if why else (OK, "")
    try:
        RunResult.read(path)
    except ResultFileError as err:
        return CORRUPT, str(err).removeprefix(f"{path}: ")
    with contextlib.suppress(OSError):
        record(path)
    return OK, ""
