"""Ctrl-C (SIGINT) and SIGTERM during a time loop: finish the step, write the checkpoint, stop cleanly.

A KeyboardInterrupt raised inside a numba-compiled call surfaces as a SystemError with a traceback, and a
signal's default action loses the steps since the last checkpoint. While the loop runs, ``StopRequests``
replaces the handlers by one that only records the signal; the loop asks ``requested`` between steps, saves
its checkpoint and raises ``Interrupted``, which the command line reports in one line (exit 128 + signal).
A second signal while the step finishes restores the previous handler and re-raises it, for a user who
cannot wait. Outside the main thread (a Dask worker's thread) signals cannot be caught and nothing changes.

Outside the time loop, while a result's path is claimed (``sphbench.run.outputs``) or a sweep runs,
``sigterm_raises`` turns SIGTERM into ``Terminated`` (a SystemExit), so that ``finally`` blocks remove
temporary files and locks as they do on Ctrl-C.
"""

from __future__ import annotations

import contextlib
import signal
import threading

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(Exception):
    """The time loop stopped on a signal after a complete step; ``checkpoint`` holds it (or is None)."""

    def __init__(self, signum, t, step, checkpoint):
        self.signum, self.t, self.step, self.checkpoint = signum, t, step, checkpoint
        where = f"interrupted at t = {t:.6g} s (step {step})"
        if checkpoint is None:
            tail = "no checkpoint was asked for: the run starts afresh"
        else:
            tail = f"checkpoint: {checkpoint}; rerun the same command to resume"
        super().__init__(f"{where}; {tail}")

    def __reduce__(self):   # travels back from a worker process with its fields (args holds the message only)
        return Interrupted, (self.signum, self.t, self.step, self.checkpoint)

    @property
    def exit_status(self) -> int:
        return 128 + int(self.signum)


class StopRequests:
    """Context manager: while active, SIGINT and SIGTERM set ``requested`` (the signal's number) instead of
    interrupting the step in flight."""

    def __init__(self):
        self.requested = None
        self._previous = {}

    def _handle(self, signum, frame):
        if self.requested is not None:   # a second signal: the previous behaviour, now
            signal.signal(signum, self._previous.get(signum, signal.SIG_DFL))
            signal.raise_signal(signum)
            return
        self.requested = signum

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for signum in SIGNALS:
                self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc):
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        self._previous = {}
        return False


class Terminated(SystemExit):
    """SIGTERM, raised in the main thread so that ``finally`` blocks and ``atomic_target`` clean up."""

    def __init__(self):
        super().__init__(128 + signal.SIGTERM)


def _raise_terminated(signum, frame):
    raise Terminated()


def start_sigterm_raising():
    """Install the SIGTERM handler (main thread only, and only over the default one); returns what to restore
    (None: nothing was changed)."""
    if threading.current_thread() is not threading.main_thread():
        return None
    if signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        return None
    signal.signal(signal.SIGTERM, _raise_terminated)
    return signal.SIG_DFL


def restore_sigterm(previous) -> None:
    if previous is not None and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, previous)


@contextlib.contextmanager
def sigterm_raises():
    """While inside, SIGTERM raises :class:`Terminated` (a SystemExit) instead of killing the process."""
    previous = start_sigterm_raising()
    try:
        yield
    finally:
        restore_sigterm(previous)
