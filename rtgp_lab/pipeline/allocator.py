"""Keep freed memory in the process from one frame to the next (glibc's malloc).

A frame allocates its stage arrays afresh (setup alone writes about 400 bytes per piece).
By default glibc hands large freed blocks back to the kernel, so the next frame touches new
pages again, and a first touch costs about 3 µs per 4 KiB page on the virtual machines this
lab is measured on: 13 of the 24 ms that setup took on the 81,920-triangle icosphere.
Raising the mmap threshold to its maximum (32 MiB) and the trim threshold to 1 GiB keeps
such blocks for reuse. Blocks above 32 MiB (a million pieces' barycentrics are 72 MB) would
still be mapped afresh and faulted in again each frame (1,426 faults, 53 of the 474 ms of the
million-triangle bench scene on one thread), so mapping is turned off altogether
(``M_MMAP_MAX`` = 0): every block then comes from the heap, which glibc still extends by
mapping when it cannot grow in place. The process's resident memory then stays at its
largest frame's.

A user's own ``MALLOC_MMAP_THRESHOLD_``, ``MALLOC_MMAP_MAX_`` or ``MALLOC_TRIM_THRESHOLD_``
wins; elsewhere than glibc nothing changes.
"""

from __future__ import annotations

import ctypes
import functools
import os

_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
_M_MMAP_MAX = -4
MMAP_THRESHOLD = 32 << 20
TRIM_THRESHOLD = 1 << 30


@functools.cache
def keep_freed_pages() -> bool:
    """Tune glibc once per process (module docstring); True when it took effect."""
    if any(
        k in os.environ
        for k in ("MALLOC_MMAP_THRESHOLD_", "MALLOC_MMAP_MAX_", "MALLOC_TRIM_THRESHOLD_")
    ):
        return False
    try:
        libc = ctypes.CDLL("libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # not glibc
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    return all(
        mallopt(option, value)
        for option, value in (
            (_M_MMAP_THRESHOLD, MMAP_THRESHOLD),
            (_M_TRIM_THRESHOLD, TRIM_THRESHOLD),
            (_M_MMAP_MAX, 0),
        )
    )
