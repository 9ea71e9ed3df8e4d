"""The pipeline's threads: numba's threading layer for the parallel kernels (import before
the first one), and OpenBLAS kept to one thread around the vertex stage (``serial_blas``).

A parallel region per stage under the OpenMP layer cost up to 10 ms when the other core was
busy (llvmpipe's threads, a test run); the workqueue layer does not spin. A user's
NUMBA_THREADING_LAYER wins. Every parallel kernel writes disjoint outputs per iteration, so
results do not depend on the layer or the number of threads.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numba

if "NUMBA_THREADING_LAYER" not in os.environ:
    numba.config.THREADING_LAYER = "workqueue"  # type: ignore[attr-defined]


# OpenBLAS's worker threads keep spinning after numpy's ``@`` on the vertex arrays, taking
# the core the numba kernels need: the icosphere's vertex stage took 130 ms a frame with
# them and 9 ms without on this two-core machine. The per-element arithmetic of a product
# does not depend on how many threads split its rows, so the bits stay the same.
_SET_NAMES = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads",
              "openblas_set_num_threads64_", "openblas_set_num_threads")  # fmt: skip
_blas: list[tuple[Any, Any]] | None = None


def _openblas() -> list[tuple[Any, Any]]:
    """(set, get) thread-count functions of every OpenBLAS this process has loaded (numpy's
    own among them), found once; empty where there is none or no /proc/self/maps."""
    global _blas
    if _blas is None:
        import ctypes

        _blas = []
        try:
            with open("/proc/self/maps") as maps:
                paths = {line.split()[-1] for line in maps if "openblas" in line.lower()}
        except OSError:
            paths = set()
        for path in sorted(paths):
            try:
                lib = ctypes.CDLL(path)
            except OSError:
                continue
            for name in _SET_NAMES:
                get = name.replace("set_num_threads", "get_num_threads")
                if hasattr(lib, name) and hasattr(lib, get):
                    getattr(lib, get).restype = ctypes.c_int
                    _blas.append((getattr(lib, name), getattr(lib, get)))
                    break
    return _blas


@contextmanager
def serial_blas() -> Iterator[None]:
    """Run the block with OpenBLAS on one thread, then give it back its thread count."""
    saved = [(set_n, get_n()) for set_n, get_n in _openblas()]
    for set_n, n in saved:
        if n != 1:
            set_n(1)
    try:
        yield
    finally:
        for set_n, n in saved:
            if n != 1:
                set_n(n)
