"""Exact contacts between spheres and boxes (the narrow phase for analytic shapes).

Every function takes body A then body B and returns None when they are apart, else a
``Manifold``: points (m, 3) world space, one unit normal (3,) pointing from A to B (the
direction in which B must move to separate), depths (m,) ≥ 0 metres along that normal.
Surfaces that only touch give depth 0 (closed shapes, as in the broad phase). A contact point
is the midpoint between the two surfaces' deepest points along the normal.

Boxes: centre x, rotation R (3, 3) whose columns are the box axes in world space, half edges
h (3,).

    sphere–sphere  d = x_b − x_a: n = d/|d|, depth = r_a + r_b − |d|.
    sphere–box     in the box frame, the box point nearest the centre, q = clamp(c, −h, h):
                   outside, n ∝ c − q and depth = r − |c − q|; a centre inside the box leaves
                   through the nearest face i: depth = r + h_i − |c_i|.
    box–box        the separating axis test over 15 axes (A's 3 face normals, B's 3, the 9
                   edge cross products) gives, for overlapping boxes, the axis of least
                   overlap: that is the normal and its overlap the exact penetration depth
                   (for convex polyhedra the minimum over these axes is the minimum
                   translation distance). Contact points: for a face axis, the incident face
                   of the other box (the one most anti-parallel to n) is clipped against the
                   side planes of the reference face (Sutherland–Hodgman), keeping the points
                   below it; for an edge axis, the closest points of the two supporting edges.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from rtgp_lab.collision.tolerances import TOLERANCES


class Manifold(NamedTuple):
    """Contact points (m, 3), the normal (3,) from A to B, depths (m,)."""

    points: np.ndarray
    normal: np.ndarray
    depths: np.ndarray


def _sign(x: float) -> float:
    return 1.0 if x >= 0.0 else -1.0


def sphere_sphere_contact(xa: np.ndarray, ra: float, xb: np.ndarray, rb: float) -> Manifold | None:
    """Two spheres: centres (3,), radii."""
    d = xb - xa
    dist = float(np.linalg.norm(d))
    depth = ra + rb - dist
    if depth < 0.0:
        return None
    # Concentric spheres have no normal; +y (the world's up) is as good as any.
    n = d / dist if dist > TOLERANCES.zero_length else np.array([0.0, 1.0, 0.0])
    point = xa + n * (ra - 0.5 * depth)
    return Manifold(point[None, :], n, np.array([depth]))


def sphere_box_contact(
    c: np.ndarray, r: float, xb: np.ndarray, rb: np.ndarray, hb: np.ndarray
) -> Manifold | None:
    """A sphere (centre c, radius r) against a box (x_b, R_b, h_b); normal sphere → box."""
    local = rb.T @ (c - xb)
    q = np.clip(local, -hb, hb)
    delta = local - q
    dist = float(np.linalg.norm(delta))
    if dist > TOLERANCES.zero_length:
        if dist > r:
            return None
        out = rb @ (delta / dist)  # box → sphere
        depth = r - dist
        surface = xb + rb @ q
    else:
        # The centre is inside the box: push it out through the nearest face.
        gaps = hb - np.abs(local)
        i = int(np.argmin(gaps))
        s = _sign(float(local[i]))
        out = rb[:, i] * s
        depth = r + float(gaps[i])
        on_face = local.copy()
        on_face[i] = s * hb[i]
        surface = xb + rb @ on_face
    deepest = c - r * out  # the sphere's point deepest inside the box
    return Manifold((0.5 * (surface + deepest))[None, :], -out, np.array([depth]))


def _sat_axes(ra: np.ndarray, rb: np.ndarray) -> list[tuple[int, np.ndarray]]:
    """The 15 candidate axes (index, unit axis): 0–2 A's faces, 3–5 B's, 6–14 A_i × B_j."""
    axes = [(i, ra[:, i]) for i in range(3)] + [(3 + j, rb[:, j]) for j in range(3)]
    for i in range(3):
        for j in range(3):
            axis = np.cross(ra[:, i], rb[:, j])
            length = float(np.linalg.norm(axis))
            if length >= TOLERANCES.parallel:  # parallel edges: the face axes decide
                axes.append((6 + 3 * i + j, axis / length))
    return axes


def _clip(polygon: list[np.ndarray], normal: np.ndarray, offset: float) -> list[np.ndarray]:
    """Sutherland–Hodgman: the part of a convex polygon with normal·p ≤ offset."""
    out: list[np.ndarray] = []
    for k, p in enumerate(polygon):
        q = polygon[(k + 1) % len(polygon)]
        dp, dq = float(normal @ p) - offset, float(normal @ q) - offset
        if dp <= 0.0:
            out.append(p)
        if (dp < 0.0) != (dq < 0.0) and dp != dq:
            out.append(p + (q - p) * (dp / (dp - dq)))
    return out


def _face_contact(
    x_ref: np.ndarray,
    r_ref: np.ndarray,
    h_ref: np.ndarray,
    i_ref: int,
    n_out: np.ndarray,
    x_inc: np.ndarray,
    r_inc: np.ndarray,
    h_inc: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Points and depths of the incident box's face clipped to the reference face.

    ``n_out`` is the reference face's outward normal, pointing at the incident box.
    """
    # The incident face: the incident box's face most anti-parallel to n_out.
    j = int(np.argmax(np.abs(r_inc.T @ n_out)))
    s = -_sign(float(r_inc[:, j] @ n_out))
    u, v = (j + 1) % 3, (j + 2) % 3
    centre = x_inc + r_inc[:, j] * (s * h_inc[j])
    eu, ev = r_inc[:, u] * h_inc[u], r_inc[:, v] * h_inc[v]
    polygon = [centre + eu + ev, centre - eu + ev, centre - eu - ev, centre + eu - ev]
    # Clip against the four side planes of the reference face.
    for k in ((i_ref + 1) % 3, (i_ref + 2) % 3):
        axis = r_ref[:, k]
        polygon = _clip(polygon, axis, float(axis @ x_ref) + h_ref[k])
        polygon = _clip(polygon, -axis, float(-axis @ x_ref) + h_ref[k])
    face_offset = float(n_out @ x_ref) + h_ref[i_ref]
    points, depths = [], []
    for p in polygon:
        depth = face_offset - float(n_out @ p)
        if depth >= 0.0:
            points.append(p + n_out * (0.5 * depth))
            depths.append(depth)
    return np.array(points).reshape(-1, 3), np.array(depths)


def _closest_on_segments(
    p: np.ndarray, d: np.ndarray, half_p: float, q: np.ndarray, e: np.ndarray, half_q: float
) -> tuple[np.ndarray, np.ndarray]:
    """Closest points of segments p + s d (|s| ≤ half_p) and q + t e (|t| ≤ half_q), d, e unit."""
    w = p - q
    b = float(d @ e)
    denom = 1.0 - b * b
    dw, ew = float(d @ w), float(e @ w)
    s = (b * ew - dw) / denom if denom > TOLERANCES.parallel else 0.0
    s = float(np.clip(s, -half_p, half_p))
    t = float(np.clip(ew + b * s, -half_q, half_q))
    s = float(np.clip(b * t - dw, -half_p, half_p))
    return p + d * s, q + e * t


def box_box_contact(
    xa: np.ndarray, ra: np.ndarray, ha: np.ndarray, xb: np.ndarray, rb: np.ndarray, hb: np.ndarray
) -> Manifold | None:
    """Two boxes (module docstring); None when some axis separates them."""
    t = xb - xa
    best_axis, best_overlap, best_index = np.zeros(3), np.inf, -1
    for index, axis in _sat_axes(ra, rb):
        reach_a = float(ha @ np.abs(ra.T @ axis))
        reach_b = float(hb @ np.abs(rb.T @ axis))
        overlap = reach_a + reach_b - abs(float(t @ axis))
        if overlap < 0.0:
            return None  # a separating axis
        if overlap < best_overlap:  # strict: ties keep the earlier (face) axis
            best_axis, best_overlap, best_index = axis, overlap, index
    n = best_axis * _sign(float(t @ best_axis))  # from A to B
    if best_index < 3:
        points, depths = _face_contact(xa, ra, ha, best_index, n, xb, rb, hb)
    elif best_index < 6:
        points, depths = _face_contact(xb, rb, hb, best_index - 3, -n, xa, ra, ha)
    else:
        i, j = divmod(best_index - 6, 3)
        # The supporting edges: A's edge along A_i furthest towards B, B's along B_j towards A.
        pa = xa + sum(ra[:, u] * (_sign(float(ra[:, u] @ n)) * ha[u]) for u in range(3) if u != i)
        pb = xb - sum(rb[:, v] * (_sign(float(rb[:, v] @ n)) * hb[v]) for v in range(3) if v != j)
        ca, cb = _closest_on_segments(pa, ra[:, i], float(ha[i]), pb, rb[:, j], float(hb[j]))
        points, depths = (0.5 * (ca + cb))[None, :], np.array([best_overlap])
    if len(points) == 0:
        # Clipping lost every point to round-off: fall back to the box centres' midpoint.
        points, depths = (0.5 * (xa + xb))[None, :], np.array([best_overlap])
    return Manifold(points, n, depths)
