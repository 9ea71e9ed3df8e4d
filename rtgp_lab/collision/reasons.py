"""Why a bounding-volume test dropped a pair: the separating axis and the gap along it.

The broad and mid phases answer yes or no; a learner wants the reason. These functions
recompute, from the same volumes, the numbers behind each answer.

Shapes (k pairs):
    AABBs: lo_a, hi_a, lo_b, hi_b (k, 3) world space.
    OBBs: centre (k, 3), axes (k, 3, 3) unit axes as columns, half (k, 3) (as ``mid.py``).

AABBs (closed intervals, ``boxes.py``): on axis i the intervals [lo_a, hi_a] and
[lo_b, hi_b] are apart by

    g_i = max(lo_b,i − hi_a,i, lo_a,i − hi_b,i)

metres when g_i > 0 (one lies wholly beyond the other); g_i ≤ 0 means they overlap and −g_i
is how far one would have to move along i to separate them. The boxes overlap iff every
g_i ≤ 0; a dropped pair's reason is the axis with the largest gap.

OBBs: the separating axis test of ``geometry.overlaps.obb_obb`` (15 axes: A's face normals
a0 a1 a2, B's b0 b1 b2, the edge products a_i × b_j), with the same arithmetic and the same
``obb_parallel`` epsilon, so this says "separated" exactly when ``obb_obb`` says "apart".
The reported axis is the first that separates, in that order; its gap is

    (|t·L| − (r_a(L) + r_b(L))) / |L|,   r(L) = Σ h_i |axis_i·L|,

in metres along the unit axis (|L| = 1 for face normals, |a_i × b_j| for edge products).
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.geometry.tolerances import TOLERANCES

AXES = "xyz"

#: Names of the 15 OBB axes in the order the test tries them.
OBB_AXIS_NAMES: tuple[str, ...] = (
    *(f"a{i}" for i in range(3)),
    *(f"b{j}" for j in range(3)),
    *(f"a{i}×b{j}" for i in range(3) for j in range(3)),
)


def aabb_gaps(lo_a: np.ndarray, hi_a: np.ndarray, lo_b: np.ndarray, hi_b: np.ndarray):
    """(k, 3) g_i per axis (module docstring): > 0 apart by that much, ≤ 0 overlapping."""
    return np.maximum(np.asarray(lo_b) - hi_a, np.asarray(lo_a) - hi_b)


def aabb_reason(gaps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(axis (k,) int8, gap (k,)): the axis of the largest gap, −1 where every g_i ≤ 0."""
    gaps = np.asarray(gaps).reshape(-1, 3)
    axis = np.argmax(gaps, axis=1)
    gap = gaps[np.arange(len(gaps)), axis]
    return np.where(gap > 0.0, axis, -1).astype(np.int8), gap


def obb_separation(
    centre_a: np.ndarray,
    axes_a: np.ndarray,
    half_a: np.ndarray,
    centre_b: np.ndarray,
    axes_b: np.ndarray,
    half_b: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The first separating axis of each OBB pair.

    Returns:
        (axis (k,) int8 index into OBB_AXIS_NAMES, −1 when the boxes overlap;
         gap (k,) metres along the unit axis, NaN when they overlap;
         direction (k, 3) the unit axis in world space, NaN when they overlap).
    """
    ca, aa, ha = (np.asarray(x, dtype=np.float64) for x in (centre_a, axes_a, half_a))
    cb, ab, hb = (np.asarray(x, dtype=np.float64) for x in (centre_b, axes_b, half_b))
    k = ca.shape[0]
    r = np.einsum("...ki,...kj->...ij", aa, ab)
    t = np.einsum("...ki,...k->...i", aa, cb - ca)
    abs_r = np.abs(r) + TOLERANCES.obb_parallel
    # Per axis: (|t·L| as obb_obb computes it, r_a + r_b, |L|, L in A's frame).
    excess = np.zeros((k, 15))
    length = np.ones((k, 15))
    local = np.zeros((k, 15, 3))  # L in A's frame (world direction = A_axes @ L)
    for i in range(3):  # A's face normals
        rb = (hb * abs_r[:, i, :]).sum(-1)
        excess[:, i] = np.abs(t[:, i]) - (ha[:, i] + rb)
        local[:, i, i] = 1.0
    for j in range(3):  # B's face normals
        ra = (ha * abs_r[:, :, j]).sum(-1)
        excess[:, 3 + j] = np.abs((t * r[:, :, j]).sum(-1)) - (ra + hb[:, j])
        local[:, 3 + j] = r[:, :, j]
    for i in range(3):  # edge pairs a_i × b_j
        i1, i2 = (i + 1) % 3, (i + 2) % 3
        for j in range(3):
            j1, j2 = (j + 1) % 3, (j + 2) % 3
            n = 6 + 3 * i + j
            ra = ha[:, i1] * abs_r[:, i2, j] + ha[:, i2] * abs_r[:, i1, j]
            rb = hb[:, j1] * abs_r[:, i, j2] + hb[:, j2] * abs_r[:, i, j1]
            dist = t[:, i2] * r[:, i1, j] - t[:, i1] * r[:, i2, j]
            excess[:, n] = np.abs(dist) - (ra + rb)
            e_i = np.zeros((k, 3))
            e_i[:, i] = 1.0
            local[:, n] = np.cross(e_i, r[:, :, j])
            length[:, n] = np.linalg.norm(local[:, n], axis=1)
    separated = excess > 0.0
    first = np.where(separated.any(axis=1), np.argmax(separated, axis=1), -1)
    rows = np.arange(k)
    pick = np.maximum(first, 0)
    gap = np.where(first >= 0, excess[rows, pick] / length[rows, pick], np.nan)
    unit = local[rows, pick] / length[rows, pick][:, None]
    direction = np.einsum("kij,kj->ki", aa, unit)
    direction[first < 0] = np.nan
    return first.astype(np.int8), gap, direction


def projection_interval(corners: np.ndarray, direction: np.ndarray) -> tuple[float, float]:
    """[min, max] of the points ``corners`` (m, 3) projected on ``direction`` (3,)."""
    p = np.asarray(corners) @ np.asarray(direction)
    return float(p.min()), float(p.max())


def box_corners(centre: np.ndarray, axes: np.ndarray, half: np.ndarray) -> np.ndarray:
    """(8, 3) corners c + Σ ±h_i u_i of one box (axes as columns)."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return np.asarray(centre) + (signs * np.asarray(half)) @ np.asarray(axes).T
