"""Value noise: a pseudo-random value at every lattice point, blended with the quintic fade.

    v(c) = 2·P[hash(c)] / 255 − 1 ∈ [−1, 1]        (``lattice.lattice_hash``)
    n(p) = Σ_c Π_k (c_k ? s(f_k) : 1 − s(f_k)) · v(c),   s(t) = 6t⁵ − 15t⁴ + 10t³

A convex blend of values in [−1, 1], so it is bounded by ±1 (unlike gradient noise) but it
is not 0 on the lattice, and its energy sits at lower frequencies: the lattice shows as
blobs aligned with the axes. Shapes: points (N, 2) or (N, 3) floats, values (N,).
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.procedural.lattice import blend_corners, check_points, dquintic, lattice_hash, quintic


def value_noise(points: np.ndarray) -> np.ndarray:
    """(N,) value noise at ``points`` (N, 2) or (N, 3) (module docstring)."""
    p = check_points(points)

    def corner(c: tuple[int, ...], cells: np.ndarray, rel: np.ndarray):
        return 2.0 * lattice_hash(cells) / 255.0 - 1.0, np.zeros_like(rel)

    return blend_corners(p, quintic, dquintic, corner, gradient=False)[0]
