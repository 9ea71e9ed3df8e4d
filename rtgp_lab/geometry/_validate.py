"""Argument checks shared by the geometry modules.

Each check converts its input to float64 and raises ValueError naming the function, the
argument and the expected shape, so that a wrong call fails where it is made.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def as_float_array(x: ArrayLike, func: str, name: str) -> np.ndarray:
    """``x`` as a float64 array, or ValueError if it is not numeric."""
    try:
        return np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{func}: {name} must be numeric, got {x!r}") from err


def require_finite(a: np.ndarray, func: str, name: str) -> np.ndarray:
    """``a`` unchanged, or ValueError if any entry is NaN or infinite."""
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{func}: {name} must be finite, got {a.tolist()}")
    return a


def scalar(x: ArrayLike, func: str, name: str) -> float:
    """A finite float, or ValueError."""
    a = as_float_array(x, func, name)
    if a.shape != ():
        raise ValueError(f"{func}: {name} must be a scalar, got shape {a.shape}")
    require_finite(a, func, name)
    return float(a)


def array_of_shape(x: ArrayLike, shape: tuple[int, ...], func: str, name: str) -> np.ndarray:
    """A finite float64 array of exactly ``shape``, or ValueError."""
    a = as_float_array(x, func, name)
    if a.shape != shape:
        raise ValueError(f"{func}: {name} must have shape {shape}, got {a.shape}")
    return require_finite(a, func, name)


def matrix4(x: ArrayLike, func: str, name: str = "m") -> np.ndarray:
    """A finite (4, 4) float64 matrix, or ValueError."""
    return array_of_shape(x, (4, 4), func, name)


def matrix3(x: ArrayLike, func: str, name: str = "m") -> np.ndarray:
    """A finite (3, 3) float64 matrix, or ValueError."""
    return array_of_shape(x, (3, 3), func, name)


def vector3(x: ArrayLike, func: str, name: str) -> np.ndarray:
    """A finite (3,) float64 vector, or ValueError."""
    return array_of_shape(x, (3,), func, name)


def rows3(x: ArrayLike, func: str, name: str) -> np.ndarray:
    """A finite (n, 3) or (3,) float64 array, or ValueError."""
    a = as_float_array(x, func, name)
    if a.shape[-1:] != (3,) or a.ndim > 2:
        raise ValueError(f"{func}: {name} must have shape (n, 3) or (3,), got {a.shape}")
    return require_finite(a, func, name)


def quaternions(x: ArrayLike, func: str, name: str) -> np.ndarray:
    """A finite (4,) or (n, 4) float64 array of (w, x, y, z) quaternions, or ValueError."""
    a = as_float_array(x, func, name)
    if a.shape[-1:] != (4,) or a.ndim > 2:
        raise ValueError(
            f"{func}: {name} must have shape (4,) or (n, 4) in (w, x, y, z) order, got {a.shape}"
        )
    return require_finite(a, func, name)


def unit(v: np.ndarray, zero_norm: float, func: str, name: str) -> np.ndarray:
    """``v / |v|`` along the last axis, or ValueError if any norm is below ``zero_norm``."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    if np.any(n < zero_norm):
        raise ValueError(f"{func}: {name} must have a non-zero length, got {v.tolist()}")
    return v / n


def rotation3(x: ArrayLike, orthonormality: float, func: str, name: str = "m") -> np.ndarray:
    """A finite (3, 3) rotation matrix (RᵀR = I, det R = +1), or ValueError."""
    m = matrix3(x, func, name)
    off = float(np.max(np.abs(m.T @ m - np.eye(3))))
    det = float(np.linalg.det(m))
    if off > orthonormality or abs(det - 1.0) > orthonormality:
        raise ValueError(
            f"{func}: {name} must be a rotation matrix (RᵀR = I, det = +1); "
            f"got max |RᵀR − I| = {off:.3g}, det = {det:.6g}"
        )
    return m
