"""One numba compile at a time across the test workers of a checkout (pytest-xdist).

numba's on-disk cache (``__pycache__/*.nbi`` index, ``*.nbc`` data beside the sources) is
written with atomic renames, but not under a lock: two processes that compile two
signatures of one kernel at once can both take data file 1 and leave the index naming the
other's code, and on a cold cache (every fresh checkout, so every CI run) both workers
compile the same pipeline kernels at the same time, twice the work for the same wall time.

``serialize_compiles`` wraps ``Dispatcher.compile`` so that the outermost compile in a
process holds an exclusive ``flock`` on a lock file of this checkout. A worker that waits
for it then finds the other's result in the cache and loads it instead of compiling again.
With a warm cache the lock is held only while a kernel is loaded. In a process the flock is
taken inside numba's reentrant compiler lock, which serializes threads (Textual's workers)
already, so the two locks are always taken in one order; the flock goes with a dead worker.
"""

from __future__ import annotations

import fcntl
import hashlib
import tempfile
from pathlib import Path
from typing import Any


def lock_path(checkout: Path) -> Path:
    """The lock file of ``checkout`` (in the temporary folder, one per checkout path)."""
    digest = hashlib.sha1(str(checkout.resolve()).encode()).hexdigest()[:16]
    return Path(tempfile.gettempdir()) / f"rtgp_lab-numba-compile-{digest}.lock"


def serialize_compiles(checkout: Path) -> None:
    """Make every numba compile in this process hold the checkout's lock (call once)."""
    from numba.core.compiler_lock import global_compiler_lock
    from numba.core.dispatcher import Dispatcher

    handle = open(lock_path(checkout), "a")  # held open for the process
    compile_one = Dispatcher.compile
    depth = 0

    def compile_locked(self: Any, sig: Any) -> Any:
        nonlocal depth
        with global_compiler_lock:  # reentrant: before the flock, as in numba's compile
            if depth == 0:
                fcntl.flock(handle, fcntl.LOCK_EX)
            depth += 1
            try:
                return compile_one(self, sig)
            finally:
                depth -= 1
                if depth == 0:
                    fcntl.flock(handle, fcntl.LOCK_UN)

    Dispatcher.compile = compile_locked  # type: ignore[method-assign]
