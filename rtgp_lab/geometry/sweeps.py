"""Dynamic intersection tests: moving spheres over one frame (notes: "Dynamic intersection
tests": sphere/plane, sphere/sphere).

Positions move linearly over the frame, p(t) = p₀ + t·v for t ∈ [0, 1] (v is the motion over
the whole frame, i.e. velocity × frame time). Each test returns the time of first contact in
[0, 1], 0 when the volumes already touch at the start, or None when they do not meet during
the frame. Shapes: centers and velocities (3,), radii scalars, plane (4,) (n, d) for
n·x + d = 0 (n need not be unit length).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike


def sphere_plane_sweep(
    center0: ArrayLike, center1: ArrayLike, radius: float, plane: ArrayLike
) -> float | None:
    """First contact of a sphere moving from ``center0`` to ``center1`` with a plane.

    With s(t) = (n·c(t) + d)/|n| the signed distance of the centre, linear in t:
    touching at t = 0 when |s₀| ≤ r; otherwise the sphere starts on one side (s₀ > r, say)
    and first touches when s(t) = r, t = (s₀ − r)/(s₀ − s₁), provided s₁ ≤ r (the notes:
    no contact if the centre ends farther than r on the same side). Mirrored for s₀ < −r.
    """
    c0, c1, pl = (np.asarray(x, dtype=np.float64) for x in (center0, center1, plane))
    n_len = float(np.linalg.norm(pl[:3]))
    s0 = (float(pl[:3] @ c0) + float(pl[3])) / n_len
    s1 = (float(pl[:3] @ c1) + float(pl[3])) / n_len
    r = float(radius)
    if abs(s0) <= r:
        return 0.0
    side = 1.0 if s0 > 0 else -1.0  # fold the negative side onto the positive
    s0, s1 = side * s0, side * s1
    if s1 > r:
        return None
    return (s0 - r) / (s0 - s1)


def sphere_sphere_sweep(
    center_a: ArrayLike,
    motion_a: ArrayLike,
    radius_a: float,
    center_b: ArrayLike,
    motion_b: ArrayLike,
    radius_b: float,
) -> float | None:
    """First contact of two moving spheres, reduced to a ray against a sphere (the notes).

    Relative motion: B stands still and A moves by v = v_A − v_B. Growing B by r_A shrinks A
    to its centre, a point on the ray l + t v with l = c_A − c_B. Contact when
    |l + t v|² = (r_A + r_B)²: a t² + b t + c = 0 with a = v·v, b = 2 l·v,
    c = l·l − (r_A + r_B)². Roots by the stable q = −½(b + sign(b)√(b² − 4ac)):
    t₀ = q/a, t₁ = c/q; the first contact is the smaller.
    """
    ca, va, cb, vb = (
        np.asarray(x, dtype=np.float64) for x in (center_a, motion_a, center_b, motion_b)
    )
    l_vec = ca - cb
    v = va - vb
    r_sum = float(radius_a) + float(radius_b)
    c = float(l_vec @ l_vec) - r_sum * r_sum
    if c <= 0:
        return 0.0  # already touching or overlapping
    a = float(v @ v)
    b = 2.0 * float(l_vec @ v)
    if a == 0.0 or b >= 0.0:
        return None  # no relative motion, or moving apart
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return None  # the relative path misses the grown sphere
    q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
    t = min(q / a, c / q)
    return t if t <= 1.0 else None
