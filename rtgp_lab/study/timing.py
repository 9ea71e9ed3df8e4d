"""Timing a study's call: the one helper the studies share."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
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
