"""World-space bounding volumes and the mid phase (notes: "Mid-phase").

Shapes (n bodies, k pairs):
    WorldVolumes: aabb_lo, aabb_hi (n, 3); sphere_centre (n, 3), sphere_radius (n,);
        obb_centre (n, 3), obb_axes (n, 3, 3) (the body axes in world space, as columns),
        obb_half (n, 3). All world space, metres.
    pairs: (k, 2) int64 body indices from the broad phase.

Each body carries body-space volumes (``Body.local_sphere``, ``Body.local_obb`` with centre
c, axes U as columns, half extents h). Updating them to the body's pose is the notes' n_u
work: with R = R(q) and x the position,

    sphere:  c_w = x + R c,  r_w = r
    OBB:     c_w = x + R c,  axes = R U,  half = h
    AABB:    c_w ± |R U| h   (|·| entrywise: the tightest AABB of the OBB; exact for boxes)

The mid phase runs cheap-to-expensive bounding-volume tests on each broad-phase pair and
drops a pair at the first test that separates it:

    1. bounding spheres: |c_a − c_b| ≤ r_a + r_b;
    2. OBBs: the separating axis test over 15 axes (``geometry.intersect.obb_obb``).

Outcomes: KEPT (0), DROPPED_SPHERE (1), DROPPED_OBB (2); a pair of two static bodies is
DROPPED_STATIC (3) before any test (they can never respond). Kept pairs go to the narrow
phase.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rtgp_lab.collision.bodies import Body
from rtgp_lab.geometry.intersect import obb_obb, sphere_sphere

KEPT, DROPPED_SPHERE, DROPPED_OBB, DROPPED_STATIC = 0, 1, 2, 3
#: Outcome code -> what it means (the trace schema and lessons print these).
MID_OUTCOMES: dict[int, str] = {
    KEPT: "kept (to the narrow phase)",
    DROPPED_SPHERE: "dropped by the bounding spheres",
    DROPPED_OBB: "dropped by the OBBs",
    DROPPED_STATIC: "dropped: both bodies static",
}


@dataclass(frozen=True)
class WorldVolumes:
    """The world-space bounding volumes of every body at one instant (module docstring)."""

    aabb_lo: np.ndarray
    aabb_hi: np.ndarray
    sphere_centre: np.ndarray
    sphere_radius: np.ndarray
    obb_centre: np.ndarray
    obb_axes: np.ndarray
    obb_half: np.ndarray


def world_volumes(
    bodies: Sequence[Body],
    positions: np.ndarray,
    rotations: np.ndarray,
    previous: WorldVolumes | None = None,
    update: np.ndarray | None = None,
) -> WorldVolumes:
    """Bounding volumes at the given poses.

    Args:
        bodies: the n bodies.
        positions: (n, 3) world-space centres of mass.
        rotations: (n, 3, 3) world_from_body rotation matrices (``quat_to_matrix``).
        previous: volumes to start from; only the rows in ``update`` are recomputed.
        update: (u,) body indices to recompute (default: all n). len(update) is n_u.

    Returns:
        A new WorldVolumes (``previous`` is not modified).
    """
    n = len(bodies)
    rows = np.arange(n) if update is None or previous is None else np.asarray(update)
    if previous is None:
        out = {
            name: np.zeros(shape)
            for name, shape in (
                ("aabb_lo", (n, 3)),
                ("aabb_hi", (n, 3)),
                ("sphere_centre", (n, 3)),
                ("sphere_radius", (n,)),
                ("obb_centre", (n, 3)),
                ("obb_axes", (n, 3, 3)),
                ("obb_half", (n, 3)),
            )
        }
    else:
        out = {name: getattr(previous, name).copy() for name in WorldVolumes.__dataclass_fields__}
    for b in rows.tolist():
        body = bodies[b]
        rot = rotations[b]
        x = positions[b]
        s_centre, s_radius = body.local_sphere
        o_centre, o_axes, o_half = body.local_obb
        out["sphere_centre"][b] = x + rot @ s_centre
        out["sphere_radius"][b] = s_radius
        centre = x + rot @ o_centre
        axes = rot @ o_axes
        out["obb_centre"][b] = centre
        out["obb_axes"][b] = axes
        out["obb_half"][b] = o_half
        reach = np.abs(axes) @ o_half
        out["aabb_lo"][b] = centre - reach
        out["aabb_hi"][b] = centre + reach
    return WorldVolumes(**out)


@dataclass(frozen=True)
class MidPhaseResult:
    """One row per broad-phase pair (k rows), in the broad phase's order.

    Attributes:
        body_a, body_b: (k,) int64 the pair's bodies (a < b).
        centre_distance: (k,) |c_a − c_b| of the bounding spheres (m).
        radius_sum: (k,) r_a + r_b (m); the spheres overlap when distance ≤ sum.
        obb_tested: (k,) bool, the OBB test ran (the spheres overlapped).
        outcome: (k,) int8 KEPT, DROPPED_SPHERE or DROPPED_OBB.
        tests: bounding-volume tests made (k sphere tests + the OBB tests).
    """

    body_a: np.ndarray
    body_b: np.ndarray
    centre_distance: np.ndarray
    radius_sum: np.ndarray
    obb_tested: np.ndarray
    outcome: np.ndarray
    tests: int

    @property
    def kept(self) -> np.ndarray:
        """(m, 2) int64 the pairs that go on to the narrow phase."""
        keep = self.outcome == KEPT
        return np.stack([self.body_a[keep], self.body_b[keep]], axis=1)


def mid_phase(
    volumes: WorldVolumes, pairs: np.ndarray, static: np.ndarray | None = None
) -> MidPhaseResult:
    """Bounding spheres, then OBBs, on every pair (module docstring).

    Args:
        volumes: the bodies' world-space volumes.
        pairs: (k, 2) int64 body pairs from the broad phase.
        static: (n,) bool, the bodies that never move (default: none).

    Returns:
        MidPhaseResult with one row per pair.
    """
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    a, b = pairs[:, 0], pairs[:, 1]
    both_static = np.zeros(len(pairs), dtype=bool) if static is None else static[a] & static[b]
    ca, cb = volumes.sphere_centre[a], volumes.sphere_centre[b]
    distance = np.linalg.norm(cb - ca, axis=1)
    radius_sum = volumes.sphere_radius[a] + volumes.sphere_radius[b]
    # 1. Bounding spheres.
    spheres = np.asarray(
        sphere_sphere(ca, volumes.sphere_radius[a], cb, volumes.sphere_radius[b]), dtype=bool
    ).reshape(-1)
    spheres &= ~both_static
    # 2. OBBs, only where the spheres overlap.
    obb = np.zeros(len(pairs), dtype=bool)
    if spheres.any():
        ta, tb = a[spheres], b[spheres]
        obb[spheres] = obb_obb(
            volumes.obb_centre[ta],
            volumes.obb_axes[ta],
            volumes.obb_half[ta],
            volumes.obb_centre[tb],
            volumes.obb_axes[tb],
            volumes.obb_half[tb],
        )
    outcome = np.where(~spheres, DROPPED_SPHERE, np.where(obb, KEPT, DROPPED_OBB))
    outcome = np.where(both_static, DROPPED_STATIC, outcome).astype(np.int8)
    return MidPhaseResult(
        a.copy(),
        b.copy(),
        distance,
        radius_sum,
        spheres.copy(),
        outcome,
        int((~both_static).sum() + spheres.sum()),
    )
