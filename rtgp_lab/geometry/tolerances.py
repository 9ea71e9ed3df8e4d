"""The one tolerance record of the geometry package.

Every threshold that decides a branch (fast path or fallback, locked or free, singular or not)
lives here, named, with the reason for its value, so that a learner can find and vary it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class GeometryTolerances:
    """Thresholds used by ``rtgp_lab.geometry``.

    Attributes:
        singular_rcond: a matrix whose reciprocal condition number (smallest over largest
            singular value) is below this is treated as singular by ``inverse`` and
            ``normal_matrix``. The inverse of a matrix with condition number k carries a
            relative error of about k·2.2e-16, so at 1e-12 already ~4 of 16 digits are gone.
        rotation_orthonormality: largest entry of |RᵀR − I| and largest |det R − 1| accepted
            by the functions that take a rotation matrix (``quat_from_matrix``,
            ``matrix_to_axis_angle``, ``matrix_to_euler``). Loose enough for matrices that went
            through float32 (~1e-7 per entry), tight enough to reject a scale or a shear.
        zero_norm: vectors (axes, plane normals) and quaternions with a norm below this cannot
            be normalized and are rejected.
        zero_angle: rotations with an angle (radians) below this are the identity for
            ``quat_to_axis_angle``: the axis is then undefined and reported as +x.
        slerp_nlerp_angle: when the 4D angle between two quaternions (radians, half the
            rotation angle between them) is below this, ``slerp`` uses ``nlerp``. nlerp's angular
            error grows like Ω³/60 (measured), about 2e-20 here, far below float64 resolution,
            while sin Ω in slerp's denominator is still far from underflow.
        gimbal_lock_angle: ``matrix_to_euler`` reports gimbal lock when the middle angle is
            within this many radians of ±90°, that is when |cos(middle)| < sin(this). Near the
            lock the first and last angles are determined to about 2.2e-16 / cos(middle), so at
            1e-6 rad they still have ~10 correct digits.
        ray_parallel: Möller–Trumbore and ray–polygon treat a ray as parallel to the
            triangle's plane (and report a miss) when |d · n| < this · |d| · |n|, that is when
            the angle between ray and plane is below ~1e-12 rad; t would then carry a relative
            error of about 2.2e-16 / 1e-12 = 2e-4.
        sat_axis: a separating-axis candidate u × v (OBB–OBB, triangle–triangle) is dropped
            when |u × v| < this · |u| · |v|, i.e. for (nearly) parallel edges: such an axis is
            round-off, and the face axes already decide those configurations (Ericson, Real-Time
            Collision Detection, 4.4.1). Integer and dyadic inputs never come this close
            unless exactly parallel.
        obb_parallel: the epsilon added to |R_ij| in the OBB–OBB test (Gottschalk; Ericson
            4.4.1) so that near-parallel edge pairs, whose cross axis is all round-off, cannot
            report a false separation.
    """

    singular_rcond: float = 1e-12
    rotation_orthonormality: float = 1e-6
    zero_norm: float = 1e-12
    zero_angle: float = 1e-12
    slerp_nlerp_angle: float = 1e-6
    gimbal_lock_angle: float = 1e-6
    ray_parallel: float = 1e-12
    sat_axis: float = 1e-12
    obb_parallel: float = 1e-12


TOLERANCES = GeometryTolerances()
