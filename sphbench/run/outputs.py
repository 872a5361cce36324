"""Claiming a result's path before the run that writes it, so two runs never write one file.

A run claims its result path with an exclusive lock on a hidden file beside it (``.NAME.lock``, an ``flock``
that the kernel drops when the process ends, however it ends), takes it before it computes anything and holds
it until the result is written. The final name only ever holds a complete result (``atomic_target``), so a
killed run leaves no result, and the same command comes back to the same name (and resumes its checkpoint).

- a default name (``results/<run name>.h5``) that exists, or that another live run holds, is numbered
  (``_2``, ``_3``, ...);
- an explicit ``--out`` that another live run holds is refused; one that exists is refused unless
  ``--overwrite``, which replaces only a regular file that is a sphbench result (never a symlink, a device,
  a directory or another file);
- a result is named ``*.h5`` or ``*.hdf5``, so that its companions (``.xdmf``, ``.checkpoint``, the export
  folder of its stem) never take its own name.

Interrupted runs: SIGTERM is turned into an exception while a claim is held (``sphbench.run.interrupt``), so
that the temporary files of ``atomic_target`` and the lock are removed on the way out as they are on Ctrl-C.
What a SIGKILL leaves behind (a lock file, a ``.NAME.tmp-HOST-PID-*`` file, a checkpoint beside the result it
led to) is removed by the next run in that folder: temporary files only where their process (named in the file
name) is dead on this host, locks only where no process holds them.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import re
import stat
import sys
from dataclasses import dataclass
from pathlib import Path

from sphbench.run.interrupt import restore_sigterm, start_sigterm_raising
from sphbench.run.result import ResultFileError, RunResult, host_tag

RESULT_SUFFIXES = (".h5", ".hdf5")
CHECKPOINT_SUFFIX = ".checkpoint"
#: ``atomic_target``'s temporary names: ``.<stem>.tmp-<host>-<pid>-<hex><suffix>``
_TEMPORARY = re.compile(r"^\..+\.tmp-(?P<host>[A-Za-z0-9_.-]*?)-(?P<pid>\d+)-[0-9a-f]{8}(\.[^.]*)?$")


class OutputError(ValueError):
    """An output path that cannot be used (one line naming it and what is allowed)."""


def checkpoint_path(result_path) -> Path:
    """Where a run to ``result_path`` keeps its checkpoint."""
    result_path = Path(result_path)
    return result_path.with_name(result_path.name + CHECKPOINT_SUFFIX)


def _lock_path(path: Path) -> Path:
    return path.with_name(f".{path.name}.lock")


@dataclass
class Claim:
    """A result path held by this process until ``release()`` (or the process's end)."""

    path: Path
    _fd: int
    _restore: object = None

    def release(self) -> None:
        if self._fd < 0:
            return
        with contextlib.suppress(OSError):   # unlinked while held: a waiting claimant sees a new inode
            os.unlink(_lock_path(self.path))
        os.close(self._fd)
        self._fd = -1
        restore_sigterm(self._restore)
        self._restore = None

    def __enter__(self) -> "Claim":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def _try_lock(path: Path) -> int | None:
    """A file descriptor holding the exclusive lock of ``path``'s lock file, or None if a live process holds
    it. The lock file is checked to be the one still at its path after locking (another process may have
    removed it in between: it unlinks it while holding it)."""
    lock = _lock_path(path)
    while True:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            os.close(fd)
            if err.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                return None
            raise
        try:
            same = os.fstat(fd).st_ino == os.stat(lock).st_ino
        except FileNotFoundError:
            same = False
        if same:
            os.ftruncate(fd, 0)
            os.write(fd, f"{host_tag()} {os.getpid()}\n".encode())
            return fd
        os.close(fd)


def _holder(path: Path) -> str:
    """Who holds ``path``'s lock, as its lock file says (``host pid``)."""
    try:
        host, pid = _lock_path(path).read_text().split()
        return f"process {pid} on {host}"
    except (OSError, ValueError):
        return "another process"


def try_claim(path) -> Claim | None:
    """The claim of ``path``, or None where another live process holds it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = _try_lock(path)
    if fd is None:
        return None
    return Claim(path, fd, start_sigterm_raising())


def check_result_name(path, what="--out") -> None:
    """A result's own name must not be one its companions take (``.xdmf``, ``.checkpoint``, the stem)."""
    path = Path(path)
    if path.suffix.lower() not in RESULT_SUFFIXES:
        raise OutputError(f"{what}: {path}: a result file is named *.h5 or *.hdf5 (its .xdmf, .checkpoint and "
                          "export folder are named after it)")


def check_replaceable(path: Path, what="--out") -> None:
    """``--overwrite`` replaces a regular file that is a sphbench result, nothing else."""
    mode = os.lstat(path).st_mode
    if stat.S_ISLNK(mode):
        raise OutputError(f"{what}: {path} is a symbolic link; --overwrite replaces result files only (give "
                          "the link's target)")
    if stat.S_ISDIR(mode):
        raise OutputError(f"{what}: {path} is a directory, expected a .h5 file path")
    if not stat.S_ISREG(mode):
        raise OutputError(f"{what}: {path} is not a regular file (a device, pipe or socket); --overwrite "
                          "replaces result files only")
    try:
        with RunResult.open_file(path):
            pass
    except ResultFileError as err:
        raise OutputError(f"{what}: {path} is not a sphbench result, --overwrite replaces results only "
                          f"({err})") from None


def claim_explicit(path, overwrite=False, what="--out") -> Claim:
    """The claim of a path the user named: refused when another run holds it, or when it exists and
    ``overwrite`` is off or it is not a sphbench result file."""
    path = Path(path)
    check_result_name(path, what)
    if os.path.lexists(path) and not overwrite:   # before taking a lock: the common mistake, said plainly
        raise OutputError(f"{what}: {path} exists; choose another path or pass --overwrite to replace it")
    remove_stale(path.parent)
    claim = try_claim(path)
    if claim is None:
        raise OutputError(f"{what}: {path} is being written by another run ({_holder(path)}); choose another "
                          "path")
    try:   # checked again under the claim: another run may have finished it meanwhile
        if os.path.lexists(path):
            if not overwrite:
                raise OutputError(f"{what}: {path} exists; choose another path or pass --overwrite to replace it")
            check_replaceable(path, what)
    except BaseException:
        claim.release()
        raise
    return claim


def claim_numbered(path) -> tuple[Claim, str]:
    """The claim of ``path`` or of the first of ``stem_2.h5``, ``stem_3.h5``, ... that neither exists nor is
    held by another run; and why ``path`` itself was not taken ("" when it was)."""
    path = Path(path)
    remove_stale(path.parent)
    candidate, k, why = path, 1, ""
    while True:
        if not os.path.lexists(candidate):
            claim = try_claim(candidate)
            if claim is not None:
                if os.path.lexists(candidate):   # finished by another run between the two looks
                    claim.release()
                else:
                    return claim, why
            elif not why:
                why = f"being written by another run ({_holder(candidate)})"
        elif not why:
            why = "exists"
        k += 1
        candidate = path.with_name(f"{path.stem}_{k}{path.suffix}")


def claim_output(path, *, numbered: bool, overwrite=False) -> tuple[Claim, str]:
    """The claim of a run's result path (numbered: a default name, else the user's ``--out``) and the notice
    to print once the run starts ("" when there is none): a numbered name says why it is not ``path``."""
    path = Path(path)
    if not numbered:
        return claim_explicit(path, overwrite), ""
    claim, why = claim_numbered(path)
    return claim, (f"{path} {why}; writing {claim.path}" if why else "")


# ----------------------------------------------------------------------------------------- leftovers
def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:   # another user's live process
        return True
    return True


def remove_stale(directory) -> list[Path]:
    """Remove what killed runs left in ``directory``: temporary files of dead processes of this host, lock
    files no process holds, and checkpoints older than the result they led to (a run killed between writing
    its result and removing its checkpoint). Returns what was removed; a folder that cannot be read or written
    is left as it is."""
    directory = Path(directory)
    removed = []
    try:
        names = os.listdir(directory)
    except OSError:
        return removed
    here = host_tag()
    for name in names:
        path = directory / name
        with contextlib.suppress(OSError):
            match = _TEMPORARY.match(name)
            if match and match["host"] == here and not _alive(int(match["pid"])):
                path.unlink()
                removed.append(path)
            elif name.startswith(".") and name.endswith(".lock") and name != ".lock":
                fd = os.open(path, os.O_RDWR)
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    path.unlink()   # unlinked while held: see _try_lock
                    removed.append(path)
                except OSError:
                    pass
                finally:
                    os.close(fd)
            elif name.endswith(CHECKPOINT_SUFFIX):
                result = directory / name[:-len(CHECKPOINT_SUFFIX)]
                if result.is_file() and path.stat().st_mtime <= result.stat().st_mtime:
                    fd = _try_lock(result)   # not while a run (--overwrite) holds the result
                    if fd is not None:
                        try:
                            path.unlink()
                            removed.append(path)
                        finally:
                            os.unlink(_lock_path(result))
                            os.close(fd)
    return removed


def notice(message: str) -> None:
    print(f"sphbench: {message}", file=sys.stderr)
