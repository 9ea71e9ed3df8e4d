"""Rotations: quaternions, axis-angle and Euler angles (notes: "Euler Angles",
"Axis/Angle Rotation", "Quaternions").

Shapes:
    quaternions: (4,) float64 in (w, x, y, z) order, scalar first, q = w + x i + y j + z k,
        the notes' [a, p]; batches are (n, 4). scipy's Rotation uses (x, y, z, w): reorder
        with ``q[[1, 2, 3, 0]]`` going to scipy and ``q[[3, 0, 1, 2]]`` coming back.
    rotation matrices: (3, 3) float64 acting on column vectors, det = +1.
    axes: (3,) float64, normalized on input; angles in radians, right-handed.

A unit quaternion q = (cos(θ/2), sin(θ/2)·u) rotates by θ about u, and so does −q (the double
cover). Functions returning a quaternion from a rotation give the one with w >= 0.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.geometry import _validate as check
from rtgp_lab.geometry.tolerances import TOLERANCES
from rtgp_lab.geometry.transforms import _rotation3, rotate_axis

# ---------------------------------------------------------------------------------------------
# Quaternion algebra (the notes' Hamilton product, conjugate, i² = j² = k² = ijk = −1)


def quat_mul(q1: ArrayLike, q2: ArrayLike) -> np.ndarray:
    """The Hamilton product q1 q2 = [a1 a2 − p1·p2, p1 × p2 + a1 p2 + a2 p1].

    As rotations, q1 q2 applies q2 first, then q1 (like matrices: R(q1 q2) = R(q1) R(q2)).

    Args:
        q1: (4,) or (n, 4) quaternions (w, x, y, z).
        q2: (4,) or (n, 4) quaternions (w, x, y, z); broadcasts against ``q1``.

    Returns:
        (4,) or (n, 4) float64 quaternions.
    """
    a = check.quaternions(q1, "quat_mul", "q1")
    b = check.quaternions(q2, "quat_mul", "q2")
    a1, p1 = a[..., :1], a[..., 1:]
    a2, p2 = b[..., :1], b[..., 1:]
    w = a1 * a2 - np.sum(p1 * p2, axis=-1, keepdims=True)
    v = np.cross(p1, p2) + a1 * p2 + a2 * p1
    return np.concatenate([w, v], axis=-1)


def quat_conjugate(q: ArrayLike) -> np.ndarray:
    """q* = [a, −p]; for a unit quaternion the inverse rotation.

    Args:
        q: (4,) or (n, 4) quaternions (w, x, y, z).

    Returns:
        Same shape, float64.
    """
    return check.quaternions(q, "quat_conjugate", "q") * np.array([1.0, -1.0, -1.0, -1.0])


def quat_normalize(q: ArrayLike) -> np.ndarray:
    """q / |q|.

    Args:
        q: (4,) or (n, 4) quaternions (w, x, y, z), non-zero.

    Returns:
        Same shape, float64, unit length.
    """
    q = check.quaternions(q, "quat_normalize", "q")
    return check.unit(q, TOLERANCES.zero_norm, "quat_normalize", "q")


def quat_inverse(q: ArrayLike) -> np.ndarray:
    """q⁻¹ = q* / |q|², so that q q⁻¹ = 1.

    Args:
        q: (4,) or (n, 4) quaternions (w, x, y, z), non-zero.

    Returns:
        Same shape, float64.
    """
    q = check.quaternions(q, "quat_inverse", "q")
    n2 = np.sum(q * q, axis=-1, keepdims=True)
    if np.any(n2 < TOLERANCES.zero_norm**2):
        raise ValueError(f"quat_inverse: q must be non-zero, got {q.tolist()}")
    return quat_conjugate(q) / n2


def _canonical(q: np.ndarray) -> np.ndarray:
    """The representative of ±q with w >= 0."""
    return np.where(q[..., :1] < 0.0, -q, q)


# ---------------------------------------------------------------------------------------------
# Quaternion <-> axis-angle <-> matrix


def quat_from_axis_angle(axis: ArrayLike, angle: float) -> np.ndarray:
    """The notes' q = cos(θ/2) + (u_x i + u_y j + u_z k) sin(θ/2).

    Args:
        axis: (3,) rotation axis, any non-zero length (it is normalized).
        angle: θ in radians, right-handed about ``axis``.

    Returns:
        (4,) float64 unit quaternion (w, x, y, z).
    """
    u = check.vector3(axis, "quat_from_axis_angle", "axis")
    u = check.unit(u, TOLERANCES.zero_norm, "quat_from_axis_angle", "axis")
    half = 0.5 * check.scalar(angle, "quat_from_axis_angle", "angle")
    return np.concatenate([[np.cos(half)], np.sin(half) * u])


def quat_to_axis_angle(q: ArrayLike) -> tuple[np.ndarray, float]:
    """Axis and angle of the rotation by ``q``: θ = 2·atan2(|p|, w), u = p / |p|.

    atan2 keeps full precision at every angle, where acos(w) loses half the digits near 0.
    The sign of q is chosen so that w >= 0, which puts θ in [0, π].

    Args:
        q: (4,) quaternion (w, x, y, z), non-zero (it is normalized).

    Returns:
        (3,) unit axis and the angle θ in [0, π] radians. Below TOLERANCES.zero_angle the
        rotation is the identity: axis (1, 0, 0), angle 0.
    """
    q = check.array_of_shape(q, (4,), "quat_to_axis_angle", "q")
    q = _canonical(check.unit(q, TOLERANCES.zero_norm, "quat_to_axis_angle", "q"))
    sin_half = float(np.linalg.norm(q[1:]))
    angle = 2.0 * float(np.arctan2(sin_half, q[0]))
    if angle < TOLERANCES.zero_angle:
        return np.array([1.0, 0.0, 0.0]), 0.0
    return q[1:] / sin_half, angle


def quat_to_matrix(q: ArrayLike) -> np.ndarray:
    """The rotation matrix of ``q`` (R v = q v q⁻¹ for the pure quaternion v).

    With s = 2 / |q|² (s = 2 for a unit quaternion)::

        [ 1 − s(y² + z²)   s(xy − wz)       s(xz + wy)     ]
        [ s(xy + wz)       1 − s(x² + z²)   s(yz − wx)     ]
        [ s(xz − wy)       s(yz + wx)       1 − s(x² + y²) ]

    Args:
        q: (4,) quaternion (w, x, y, z), non-zero.

    Returns:
        (3, 3) float64 rotation matrix.
    """
    q = check.array_of_shape(q, (4,), "quat_to_matrix", "q")
    n2 = float(q @ q)
    if n2 < TOLERANCES.zero_norm**2:
        raise ValueError(f"quat_to_matrix: q must be non-zero, got {q.tolist()}")
    w, x, y, z = q
    s = 2.0 / n2
    return np.array(
        [
            [1.0 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y)],
            [s * (x * y + w * z), 1.0 - s * (x * x + z * z), s * (y * z - w * x)],
            [s * (x * z - w * y), s * (y * z + w * x), 1.0 - s * (x * x + y * y)],
        ]
    )


def quat_from_matrix(m: ArrayLike) -> np.ndarray:
    """The unit quaternion of a rotation matrix, by Shepperd's method.

    From ``quat_to_matrix``: 4w² = 1 + tr, 4x² = 1 + m00 − m11 − m22, 4y² = 1 − m00 + m11 − m22,
    4z² = 1 − m00 − m11 + m22. Take the square root of the largest of the four (it is at
    least 1/4, so never near zero and never a cancellation), then the other three from the
    off-diagonal sums and differences, e.g. 4wx = m21 − m12 and 4xy = m01 + m10. This is
    accurate for every trace, including the 180° rotations where tr = −1 and w = 0.

    Args:
        m: (3, 3) rotation matrix (checked against TOLERANCES.rotation_orthonormality).

    Returns:
        (4,) float64 unit quaternion (w, x, y, z) with w >= 0.
    """
    m = check.rotation3(m, TOLERANCES.rotation_orthonormality, "quat_from_matrix")
    m00, m11, m22 = m[0, 0], m[1, 1], m[2, 2]
    four_sq = np.array(
        [1.0 + m00 + m11 + m22, 1.0 + m00 - m11 - m22, 1.0 - m00 + m11 - m22, 1.0 - m00 - m11 + m22]
    )
    k = int(np.argmax(four_sq))
    big = 0.5 * np.sqrt(four_sq[k])  # the largest |component|
    f = 0.25 / big  # turns 4·big·other into other
    if k == 0:  # w largest
        q = [big, f * (m[2, 1] - m[1, 2]), f * (m[0, 2] - m[2, 0]), f * (m[1, 0] - m[0, 1])]
    elif k == 1:  # x largest
        q = [f * (m[2, 1] - m[1, 2]), big, f * (m[0, 1] + m[1, 0]), f * (m[0, 2] + m[2, 0])]
    elif k == 2:  # y largest
        q = [f * (m[0, 2] - m[2, 0]), f * (m[0, 1] + m[1, 0]), big, f * (m[1, 2] + m[2, 1])]
    else:  # z largest
        q = [f * (m[1, 0] - m[0, 1]), f * (m[0, 2] + m[2, 0]), f * (m[1, 2] + m[2, 1]), big]
    q_arr = np.array(q)
    return _canonical(q_arr / np.linalg.norm(q_arr))


def quat_rotate(q: ArrayLike, v: ArrayLike) -> np.ndarray:
    """v' = q v q⁻¹, computed as v + 2w(p × v) + 2p × (p × v) for the normalized q = [w, p].

    Args:
        q: (4,) quaternion (w, x, y, z), non-zero (it is normalized).
        v: (n, 3) or (3,) vectors.

    Returns:
        Rotated vectors, the shape of ``v``.
    """
    q = check.array_of_shape(q, (4,), "quat_rotate", "q")
    q = check.unit(q, TOLERANCES.zero_norm, "quat_rotate", "q")
    v = check.rows3(v, "quat_rotate", "v")
    w, p = q[0], q[1:]
    pv = np.cross(p, v)
    return v + 2.0 * w * pv + 2.0 * np.cross(p, pv)


def axis_angle_to_matrix(axis: ArrayLike, angle: float) -> np.ndarray:
    """The (3, 3) rotation by ``angle`` about ``axis`` (Rodrigues, see ``rotate_axis``).

    Args:
        axis: (3,) rotation axis, any non-zero length.
        angle: radians, right-handed about ``axis``.

    Returns:
        (3, 3) float64 rotation matrix.
    """
    return rotate_axis(axis, angle)[:3, :3]


def matrix_to_axis_angle(m: ArrayLike) -> tuple[np.ndarray, float]:
    """Axis and angle of a rotation matrix, robust near 0 and near π.

    The textbook route θ = acos((tr − 1)/2), u = (m21 − m12, m02 − m20, m10 − m01)/(2 sin θ)
    fails at both ends: acos loses half its digits where its argument is near ±1, and at
    θ = π the skew part vanishes while the axis is still defined (by the symmetric part).
    Going through ``quat_from_matrix`` (Shepperd) and ``quat_to_axis_angle`` (atan2) covers
    both: near π the largest diagonal term gives the axis, near 0 the trace does.

    Args:
        m: (3, 3) rotation matrix.

    Returns:
        (3,) unit axis and the angle in [0, π] radians; axis (1, 0, 0) and 0 for the identity.
    """
    m = check.rotation3(m, TOLERANCES.rotation_orthonormality, "matrix_to_axis_angle")
    return quat_to_axis_angle(quat_from_matrix(m))


# ---------------------------------------------------------------------------------------------
# Interpolation


def _interp_inputs(
    q0: ArrayLike, q1: ArrayLike, t: ArrayLike, func: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """Normalized q0, q1 on the same hemisphere (shortest arc), t as (n, 1), and t's scalarness."""
    a = check.array_of_shape(q0, (4,), func, "q0")
    b = check.array_of_shape(q1, (4,), func, "q1")
    a = check.unit(a, TOLERANCES.zero_norm, func, "q0")
    b = check.unit(b, TOLERANCES.zero_norm, func, "q1")
    if a @ b < 0.0:  # −q1 is the same rotation, and the shorter way round
        b = -b
    t_arr = check.require_finite(check.as_float_array(t, func, "t"), func, "t")
    if t_arr.ndim > 1:
        raise ValueError(f"{func}: t must be a scalar or have shape (n,), got {t_arr.shape}")
    return a, b, t_arr.reshape(-1, 1), t_arr.ndim == 0


def nlerp(q0: ArrayLike, q1: ArrayLike, t: ArrayLike) -> np.ndarray:
    """Normalized linear interpolation: normalize((1 − t) q0 + t q1), along the shortest arc.

    Cheap and it stays on the unit sphere, but it cuts the chord, so the angle does not grow
    linearly in t: the motion is fastest at the middle of the arc (see ``slerp``).

    Args:
        q0: (4,) quaternion at t = 0.
        q1: (4,) quaternion at t = 1 (or −q1, whichever is nearer q0).
        t: scalar or (n,) interpolation parameters.

    Returns:
        (4,) for scalar t, else (n, 4) float64 unit quaternions.
    """
    a, b, t_col, scalar_t = _interp_inputs(q0, q1, t, "nlerp")
    q = (1.0 - t_col) * a + t_col * b
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return q[0] if scalar_t else q


def slerp(q0: ArrayLike, q1: ArrayLike, t: ArrayLike) -> np.ndarray:
    """Spherical linear interpolation along the shortest arc, at constant angular velocity.

    With Ω the 4D angle between q0 and q1 (half the rotation angle between them)::

        slerp(t) = sin((1 − t) Ω) / sin Ω · q0 + sin(t Ω) / sin Ω · q1

    Ω is computed as 2·atan2(|q1 − q0|, |q1 + q0|), accurate at every angle (acos of the dot
    product is not, near 0). When Ω < TOLERANCES.slerp_nlerp_angle the two are nearly
    parallel and ``nlerp`` is used: there it agrees with slerp to far below float64 precision.

    Args:
        q0: (4,) quaternion at t = 0.
        q1: (4,) quaternion at t = 1 (or −q1, whichever is nearer q0).
        t: scalar or (n,) interpolation parameters; values outside [0, 1] extrapolate.

    Returns:
        (4,) for scalar t, else (n, 4) float64 unit quaternions.
    """
    a, b, t_col, scalar_t = _interp_inputs(q0, q1, t, "slerp")
    omega = 2.0 * np.arctan2(np.linalg.norm(b - a), np.linalg.norm(b + a))
    if omega < TOLERANCES.slerp_nlerp_angle:
        return nlerp(a, b, t)
    sin_omega = np.sin(omega)
    q = (np.sin((1.0 - t_col) * omega) * a + np.sin(t_col * omega) * b) / sin_omega
    return q[0] if scalar_t else q


# ---------------------------------------------------------------------------------------------
# Euler angles

_AXIS_INDEX = {"x": 0, "y": 1, "z": 2}
_TAIT_BRYAN_ORDERS = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")


def _order_indices(order: str, func: str) -> tuple[int, int, int]:
    if order not in _TAIT_BRYAN_ORDERS:
        raise ValueError(
            f"{func}: order must be one of {', '.join(_TAIT_BRYAN_ORDERS)} (the axes of the "
            f"three intrinsic rotations, first to last), got {order!r}"
        )
    i, j, k = (_AXIS_INDEX[c] for c in order)
    return i, j, k


def euler_to_matrix(yaw: float, pitch: float, roll: float, order: str = "yxz") -> np.ndarray:
    """The rotation of three Euler angles in a y-up world (Tait–Bryan angles).

    Each angle belongs to one axis, whatever the order: yaw turns about y (heading), pitch
    about x (nose up and down), roll about z (the view direction, −z in OpenGL).

    ``order`` names the axes of the three rotations as **intrinsic** rotations, first to last:
    for the default "yxz", yaw about y, then pitch about the new x, then roll about the newest
    z. The matrix is R = R_first @ R_second @ R_third, here R = R_y(yaw) R_x(pitch) R_z(roll)
    (the same matrix read as **extrinsic**, fixed-axis rotations goes the other way: roll about
    the world z first, then pitch about the world x, then yaw about the world y). This equals
    scipy's ``Rotation.from_euler(order.upper(), angles_in_that_order)``.

    Args:
        yaw: radians about y.
        pitch: radians about x.
        roll: radians about z.
        order: one of "xyz", "xzy", "yxz", "yzx", "zxy", "zyx".

    Returns:
        (3, 3) float64 rotation matrix.
    """
    func = "euler_to_matrix"
    i, j, k = _order_indices(order, func)
    by_axis = (
        check.scalar(pitch, func, "pitch"),
        check.scalar(yaw, func, "yaw"),
        check.scalar(roll, func, "roll"),
    )
    return _rotation3(i, by_axis[i]) @ _rotation3(j, by_axis[j]) @ _rotation3(k, by_axis[k])


def matrix_to_euler(m: ArrayLike, order: str = "yxz") -> tuple[float, float, float, bool]:
    """Euler angles of a rotation matrix, inverse of ``euler_to_matrix``, with gimbal lock.

    For R = R_i(a) R_j(b) R_k(c) (i, j, k = ``order``) and s = +1 when (i, j, k) is a cyclic
    permutation of (x, y, z), −1 otherwise, multiplying out gives

        R[i, k] = s·sin b,   (R[j, k], R[k, k]) ∝ (−s·sin a, cos a),
                              (R[i, j], R[i, i]) ∝ (−s·sin c, cos c),  both scaled by cos b.

    so b = atan2(s·R[i, k], hypot(R[i, i], R[i, j])) in [−π/2, π/2], and a and c in (−π, π].

    Gimbal lock: when the middle angle b is within TOLERANCES.gimbal_lock_angle of ±90°, the
    first and last axes line up and only a ± c is determined (the notes' lost degree of
    freedom). Then the last angle is set to 0 and the first absorbs the whole turn, read from
    R e_j = R_i(a) e_j: a = atan2(s·R[k, j], R[j, j]). For the default order that means
    roll = 0 and yaw takes yaw − roll (at pitch +90°) or yaw + roll (at −90°).

    Args:
        m: (3, 3) rotation matrix.
        order: one of "xyz", "xzy", "yxz", "yzx", "zxy", "zyx".

    Returns:
        (yaw, pitch, roll, gimbal_locked): radians about y, x, z, and whether the middle
        angle was at ±90° (then the angle about the last axis of ``order`` is 0).
    """
    func = "matrix_to_euler"
    i, j, k = _order_indices(order, func)
    r = check.rotation3(m, TOLERANCES.rotation_orthonormality, func)
    s = 1.0 if order in ("xyz", "yzx", "zxy") else -1.0
    cos_b = float(np.hypot(r[i, i], r[i, j]))
    b = float(np.arctan2(s * r[i, k], cos_b))
    locked = cos_b < np.sin(TOLERANCES.gimbal_lock_angle)
    if locked:
        a = float(np.arctan2(s * r[k, j], r[j, j]))
        c = 0.0
    else:
        a = float(np.arctan2(-s * r[j, k], r[k, k]))
        c = float(np.arctan2(-s * r[i, j], r[i, i]))
    by_axis = [0.0, 0.0, 0.0]
    by_axis[i], by_axis[j], by_axis[k] = a, b, c
    pitch, yaw, roll = by_axis
    return yaw, pitch, roll, bool(locked)
