"""The one tolerance record of the collision package.

Every threshold that decides a branch of the collision code (parallel or not, touching or
not, resting or bouncing) lives here, named, with the reason for its value.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CollisionTolerances:
    """Thresholds used by ``rtgp_lab.collision``.

    Attributes:
        parallel: two unit vectors whose cross product is shorter than this are parallel.
            The box–box separating-axis test then skips the edge × edge axis (its face axes
            already decide the case); 1e-9 is far above the ~1e-16 round-off of unit vectors
            and far below any angle a scene means (1e-9 rad).
        zero_length: a normal or direction shorter than this (metres) has no direction; the
            code falls back to a documented default. Scenes are metre-scale, so 1e-12 m is
            pure round-off.
        plane_side: a vertex within this distance (metres) of a triangle's plane counts as
            on the plane when the intersection segment of two triangles is computed; it keeps
            the segment of two triangles that touch along an edge from vanishing by
            round-off. Coordinates up to 1e3 m carry ~1e-13 m of round-off, so 1e-10 m is
            safely above it.
        flat_half_extent: an open mesh gets the inertia of its bounding box; a flat one
            (a single quad) would have a zero edge and a singular inertia tensor, so each half
            edge is at least this (1 µm: far below any body of a lesson, far above zero).
        stick_speed: a contact point whose friction impulse ends on the cone's edge slides
            only if it still slips faster than this (m/s) after the impulses; slower, the
            body's other points hold it and it sticks. Ten sweeps leave ~1e-6 m/s of slip
            on a box at rest on a slope (the sweeps' residue, not sliding); 0.1 mm/s is well
            above that and below any sliding a lesson shows (μ g dt ≈ 4 cm/s per step).
    """

    parallel: float = 1e-9
    zero_length: float = 1e-12
    plane_side: float = 1e-10
    flat_half_extent: float = 1e-6
    stick_speed: float = 1e-4


TOLERANCES = CollisionTolerances()
