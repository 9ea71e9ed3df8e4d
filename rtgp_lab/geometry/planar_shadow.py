"""Projected planar shadows: the matrix that flattens a caster onto a receiver plane.

A plane P = (n, d) holds the points x with n·x + d = 0; a light is the homogeneous point
L = (l, 1) (point light) or (−dir, 0) (directional, ``shadow_volume.homogeneous_light``).
The shadow matrix

    S = (P·L) I − L Pᵀ

sends a homogeneous point X to the point where the line through L and X meets the plane:
P·(S X) = (P·L)(P·X) − (P·L)(P·X) = 0, and S X is a combination of X and L. It is a
projection (S S = (P·L) S), so drawn after world_from_model it flattens the caster onto the
plane; the shadow's triangles overlap one another where the caster's do seen from the
light, so a shadow blended over the receiver darkens those pixels twice unless the stencil
lets each pixel be drawn once (``scene/shadows.py``: ref 1 where the receiver is, zero
after the first shadow fragment). Pure numpy.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def plane_from_point_normal(point: ArrayLike, normal: ArrayLike) -> np.ndarray:
    """(4,) P = (n, −n·p) of the plane through ``point`` with ``normal`` (unit length)."""
    n = np.asarray(normal, dtype=np.float64).reshape(3)
    length = float(np.linalg.norm(n))
    if not np.isfinite(length) or length == 0.0:
        raise ValueError(f"planar shadow: the normal must be finite and non-zero, got {n.tolist()}")
    n = n / length
    return np.append(n, -float(n @ np.asarray(point, dtype=np.float64).reshape(3)))


def shadow_matrix(plane: ArrayLike, light: ArrayLike) -> np.ndarray:
    """(4, 4) S = (P·L) I − L Pᵀ (module docstring): world -> its shadow on ``plane``.

    Raises:
        ValueError: P·L = 0 (a point light on the plane, or a directional light parallel
            to it: the shadow is at infinity or the whole plane).
    """
    p = np.asarray(plane, dtype=np.float64).reshape(4)
    lit = np.asarray(light, dtype=np.float64).reshape(4)
    dot = float(p @ lit)
    if dot == 0.0 or not np.isfinite(dot):
        raise ValueError(
            f"planar shadow: the light {lit.tolist()} lies on (or runs parallel to) the "
            f"plane {p.tolist()}; P·L must be finite and non-zero"
        )
    return dot * np.eye(4) - np.outer(lit, p)
