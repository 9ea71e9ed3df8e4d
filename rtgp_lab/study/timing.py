"""Timing a study's call: the one helper the studies share."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any


def timed(call: Callable[[], Any], repeats: int, best: bool = False) -> tuple[Any, float]:
    """(call's result, seconds over ``repeats`` runs: the median, or with ``best`` the
    minimum, the least disturbed run on a shared machine)."""
    times, result = [], None
    for _ in range(max(1, repeats)):
        start = time.perf_counter()
        result = call()
        times.append(time.perf_counter() - start)
    return result, (min(times) if best else statistics.median(times))


@contextmanager
def one_thread() -> Iterator[None]:
    """Run the numba kernels on one thread inside the block (a frame time then measures the
    work, not how it splits over a shared machine's cores); the count is restored after."""
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(before)
