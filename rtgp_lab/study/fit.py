"""Fits shared by the studies."""

from __future__ import annotations

import numpy as np


def slope(sizes: list[int], values: list[float]) -> float:
    """Least-squares slope of log(value) against log(n): the exponent of a power law
    (NaN with fewer than two points or a value that is not positive)."""
    y = np.asarray(values, dtype=np.float64)
    if len(y) < 2 or not np.all(y > 0):
        return float("nan")
    return float(np.polyfit(np.log(np.asarray(sizes, dtype=np.float64)), np.log(y), 1)[0])
