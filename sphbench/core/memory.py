"""Keep freed memory in the process, so that an evaluation's temporaries cost no page faults.

Every right-hand side evaluation allocates its temporaries (the ghosts, the cell list, the sorted fields, the
pair sums: about twenty arrays of one number per particle) and frees them at its end. glibc's malloc serves
an allocation above its mmap threshold (128 KiB at start: about 16 000 particles) with a fresh mapping, and
hands freed memory at the top of its heap back to the system above its trim threshold; either way the next
evaluation writes into pages the kernel must map again, one fault per 4 KiB page. Measured on the dam break
with 20 000 particles (2 threads, 344 steps): 359 000 page faults and 5.7-5.8 s of loop against 30 000 and
5.1-5.3 s with the thresholds raised; one evaluation alone 7.2 -> 5.0 ms on one thread.

``keep_freed_memory`` raises both thresholds once per process (glibc only; elsewhere it does nothing): memory
freed by one evaluation is reused by the next, and the process keeps its peak heap instead of returning it
between evaluations. A user's own MALLOC_MMAP_THRESHOLD_ or MALLOC_TRIM_THRESHOLD_ wins.
"""

from __future__ import annotations

import ctypes
import functools
import os

_M_TRIM_THRESHOLD = -1   # glibc's mallopt parameters (malloc.h)
_M_MMAP_THRESHOLD = -3
MMAP_THRESHOLD = 32 * 2 ** 20    # glibc's largest on 64-bit: arrays up to 4 million numbers come from the heap
TRIM_THRESHOLD = 512 * 2 ** 20   # freed memory kept at the top of the heap, at most


@functools.cache   # once per process
def keep_freed_memory() -> bool:
    """Raise glibc's mmap and trim thresholds (once per process); True where they are raised."""
    if "MALLOC_MMAP_THRESHOLD_" in os.environ or "MALLOC_TRIM_THRESHOLD_" in os.environ:
        return False
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError, TypeError):   # not a glibc process (macOS, Windows)
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    # mallopt returns 1 on success; a libc that only stubs it (musl) returns 0
    return (mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD) == 1
            and mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD) == 1)
