"""The pipeline's threads: numba's threading layer for the parallel kernels (import before
the first one), and OpenBLAS kept to one thread (``serial_blas``).

The OpenMP layer, its threads waiting passively (``OMP_WAIT_POLICY=PASSIVE``: asleep
between regions, not spinning), or where numba has no OpenMP the workqueue layer. A frame
runs six parallel regions (classify, clip, setup, binning, bands, present), most under a
millisecond on a small scene. OpenMP's calling thread takes a share of each region itself;
the workqueue's waits while its workers are woken, run and wake it again, and on two cores
that cost near_plane's frame 7.1-8.1 against 5.5-5.7 ms. Spinning OpenMP threads (its
default) cost a region up to 10 ms when the other core was busy (llvmpipe's threads, a test
run), hence the passive wait. A user's NUMBA_THREADING_LAYER (or _PRIORITY) and
OMP_WAIT_POLICY win. Every parallel kernel writes disjoint outputs per iteration, so results
do not depend on the layer or the number of threads.

Waking the sleeping threads costs a region 10-80 µs here, more than a small scene's work in
it: the textured scene's 16 triangles took 47-77 µs in each of classify, clip and setup, and
binning 193 µs. A stage over fewer than ``SMALL`` items runs on the calling thread alone
(``for_size``: numba's thread count for the calling thread, set and put back, 2-3 µs).
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import os
from collections.abc import Iterator

import numba

from rtgp_lab.jit_cache import init as _drop_stale_kernels

_drop_stale_kernels()  # (before a kernel is loaded; numba's entry point does it too)

if not {"NUMBA_THREADING_LAYER", "NUMBA_THREADING_LAYER_PRIORITY"} & set(os.environ):
    numba.config.THREADING_LAYER = "default"  # type: ignore[attr-defined]
    numba.config.THREADING_LAYER_PRIORITY = ["omp", "workqueue", "tbb"]  # type: ignore[attr-defined]
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # (read when OpenMP starts)


#: Items (vertices, triangles, pieces) below which a stage's kernel runs on one thread.
SMALL = 2048


@contextlib.contextmanager
def one_thread() -> Iterator[None]:
    """Run the numba kernels called inside on the calling thread alone (a study's frame time
    then measures the work, not how it splits over a shared machine's cores); the count is
    put back after."""
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(before)


@contextlib.contextmanager
def for_size(n_items: int) -> Iterator[None]:
    """Run the parallel kernels called inside on the calling thread alone when they go over
    fewer than ``SMALL`` items (the module docstring), on every thread otherwise."""
    if n_items >= SMALL:
        yield
        return
    with one_thread():
        yield


# OpenBLAS's worker threads keep spinning after numpy's ``@`` on the vertex arrays, taking
# the core the numba kernels need: the icosphere's vertex stage took 130 ms a frame with
# them and 9 ms without on this two-core machine. Giving the threads back after each frame
# woke them to spin again (0.6 ms of CPU a frame), so the process keeps one. The
# per-element arithmetic of a product does not depend on how many threads split its rows,
# so the bits stay the same.
_SET_NAMES = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads",
              "openblas_set_num_threads64_", "openblas_set_num_threads")  # fmt: skip


@functools.cache
def serial_blas() -> int:
    """Put every OpenBLAS this process has loaded (numpy's, scipy's) on one thread, once
    per process; a user's ``OPENBLAS_NUM_THREADS`` or ``OMP_NUM_THREADS`` wins. Returns how
    many libraries it set (0 where there is none or no /proc/self/maps)."""
    if any(k in os.environ for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")):
        return 0
    try:
        with open("/proc/self/maps") as maps:
            paths = {line.split()[-1] for line in maps if "openblas" in line.lower()}
    except OSError:
        return 0
    done = 0
    for path in sorted(paths):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for name in _SET_NAMES:
            if hasattr(lib, name):
                getattr(lib, name)(1)
                done += 1
                break
    return done
