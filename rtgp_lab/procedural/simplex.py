"""Simplex noise (Perlin 2001) in 2-D and 3-D: radial kernels on a simplex lattice.

Space is skewed so that the simplex lattice (triangles in 2-D, tetrahedra in 3-D) becomes the
integer lattice; the point's simplex is found by ordering the fractions; each of its d + 1
corners c contributes a radially symmetric ramp

    n(p) = K · Σ_c max(0, r² − |p − c|²)⁴ · g(c)·(p − c)

with skew F = (√(d+1) − 1)/d and unskew G = (1 − 1/√(d+1))/d, r² = ½, gradients from
Perlin's improved set (``perlin.IMPROVED_GRADIENTS``; in 2-D their (x, y) parts), and K
(``SCALE``: 70 in 2-D, 76 in 3-D) chosen so that the measured range is just inside ±1.
(Perlin's and Gustavson's 3-D kernel uses r² = 0.6; its support then reaches past the
simplex's neighbours and the noise has small jumps. ½ keeps it continuous.)
Only d + 1 corners are visited instead of 2^d, and the kernels are C³, so there are no
lattice-aligned creases. Shapes: points (N, 2) or (N, 3) floats, values (N,).
"""

from __future__ import annotations

import math

import numpy as np

from rtgp_lab.procedural.lattice import check_points, lattice_hash
from rtgp_lab.procedural.perlin import IMPROVED_GRADIENTS

RADIUS2 = 0.5
#: K per dimension: the measured maximum |n| over 10⁶ samples is then just under 1.
SCALE = {2: 70.0, 3: 76.0}


def simplex(points: np.ndarray) -> np.ndarray:
    """(N,) simplex noise at ``points`` (N, 2) or (N, 3) (module docstring)."""
    p = check_points(points)
    d = p.shape[1]
    skew = (math.sqrt(d + 1) - 1) / d
    unskew = (1 - 1 / math.sqrt(d + 1)) / d
    cell = np.floor(p + skew * p.sum(axis=1, keepdims=True)).astype(np.int64)
    rel = p - (cell - unskew * cell.sum(axis=1, keepdims=True))  # p − corner 0, unskewed
    # The simplex: walk from corner 0 to corner d, one axis at a time, largest fraction first.
    order = np.argsort(-rel, axis=1, kind="stable")
    corner = np.zeros_like(cell)
    rows = np.arange(len(p))
    value = np.zeros(len(p))
    for step in range(d + 1):
        if step:
            corner[rows, order[:, step - 1]] += 1
        offset = rel - corner + unskew * step  # p − corner, in unskewed space
        t = np.maximum(0.0, RADIUS2 - np.einsum("nk,nk->n", offset, offset))
        g = IMPROVED_GRADIENTS[lattice_hash(cell + corner, extra=(0,) * (3 - d)) & 15][:, :d]
        value += t**4 * np.einsum("nk,nk->n", g, offset)
    return SCALE[d] * value
