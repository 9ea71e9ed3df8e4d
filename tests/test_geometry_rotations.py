"""Properties of rtgp_lab.geometry.rotations: quaternions, axis-angle, Euler angles, slerp.

The oracle is scipy.spatial.transform.Rotation, which stores quaternions as (x, y, z, w):
``to_scipy(q) = q[[1, 2, 3, 0]]``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, example, given, note
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp
from strategies import (
    GIMBAL_MARGIN,
    angles,
    axes,
    middle_euler_angles,
    open_half_turn,
    unit_axes,
    unit_quaternions,
    vectors3,
)

from rtgp_lab.geometry import (
    TOLERANCES,
    axis_angle_to_matrix,
    euler_to_matrix,
    matrix_to_axis_angle,
    matrix_to_euler,
    nlerp,
    quat_conjugate,
    quat_from_axis_angle,
    quat_from_matrix,
    quat_inverse,
    quat_mul,
    quat_normalize,
    quat_rotate,
    quat_to_axis_angle,
    quat_to_matrix,
    rotate_axis,
    slerp,
)

ORDERS = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
IDENTITY_Q = np.array([1.0, 0.0, 0.0, 0.0])


def to_scipy(q: np.ndarray) -> np.ndarray:
    """(w, x, y, z) → scipy's (x, y, z, w)."""
    return q[[1, 2, 3, 0]]


def same_rotation(q1: np.ndarray, q2: np.ndarray, atol: float = 1e-12) -> bool:
    """q1 ≡ q2 as rotations: q1 = ±q2 (the double cover)."""
    return bool(np.allclose(q1, q2, atol=atol) or np.allclose(q1, -q2, atol=atol))


def rotation_angle_between(q0: np.ndarray, q1: np.ndarray) -> float:
    """The angle of the rotation q0⁻¹ q1, in [0, π]."""
    return quat_to_axis_angle(quat_mul(quat_conjugate(q0), q1))[1]


def wrap(a: float) -> float:
    """a wrapped to (−π, π]."""
    return math.remainder(a, 2.0 * math.pi)


# --- quaternion algebra ------------------------------------------------------------------------


def test_hamilton_table() -> None:
    """i² = j² = k² = ijk = −1 and ij = k, jk = i, ki = j (the notes' table)."""
    one, i, j, k = np.eye(4)
    for a in (i, j, k):
        np.testing.assert_array_equal(quat_mul(a, a), -one)
    np.testing.assert_array_equal(quat_mul(quat_mul(i, j), k), -one)
    np.testing.assert_array_equal(quat_mul(i, j), k)
    np.testing.assert_array_equal(quat_mul(j, k), i)
    np.testing.assert_array_equal(quat_mul(k, i), j)
    np.testing.assert_array_equal(quat_mul(j, i), -k)


@given(q1=unit_quaternions(), q2=unit_quaternions())
def test_quat_mul_matches_scipy_composition(q1: np.ndarray, q2: np.ndarray) -> None:
    """R(q1 q2) = R(q1) R(q2) = scipy's Rotation(q1) * Rotation(q2)."""
    ours = quat_mul(q1, q2)
    theirs = (Rotation.from_quat(to_scipy(q1)) * Rotation.from_quat(to_scipy(q2))).as_matrix()
    np.testing.assert_allclose(quat_to_matrix(ours), theirs, atol=1e-12)
    np.testing.assert_allclose(quat_to_matrix(ours), quat_to_matrix(q1) @ quat_to_matrix(q2),
                               atol=1e-12)  # fmt: skip


@given(q=st.tuples(*(st.floats(-10, 10),) * 4).map(np.array))
def test_inverse_and_conjugate(q: np.ndarray) -> None:
    """q q⁻¹ = q⁻¹ q = 1; for unit q, q⁻¹ = q*; |normalize(q)| = 1."""
    assume(np.linalg.norm(q) > 1e-3)
    np.testing.assert_allclose(quat_mul(q, quat_inverse(q)), IDENTITY_Q, atol=1e-12)
    np.testing.assert_allclose(quat_mul(quat_inverse(q), q), IDENTITY_Q, atol=1e-12)
    u = quat_normalize(q)
    assert abs(np.linalg.norm(u) - 1.0) < 1e-15
    np.testing.assert_allclose(quat_inverse(u), quat_conjugate(u), atol=1e-15)


def test_quaternion_batches_broadcast() -> None:
    """quat_mul on (n, 4) against (4,) equals row by row."""
    qs = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0.5, 0.5, 0.5, 0.5]])
    q = np.array([0.0, 0, 1.0, 0])
    batch = quat_mul(qs, q)
    assert batch.shape == (3, 4)
    for row, out in zip(qs, batch, strict=True):
        np.testing.assert_array_equal(quat_mul(row, q), out)
    assert quat_normalize(qs).shape == (3, 4)


# --- round trips -----------------------------------------------------------------------------


@given(q=unit_quaternions())
@example(q=np.array([0.0, 1.0, 0.0, 0.0]))  # 180° about x: trace −1, w = 0
@example(q=np.array([0.0, 0.0, 0.0, 1.0]))  # 180° about z
@example(q=np.array([0.0, 0.6, 0.8, 0.0]))  # 180° about an oblique axis
@example(q=np.array([1.0, 0.0, 0.0, 0.0]))  # identity: trace 3
def test_quat_matrix_round_trip(q: np.ndarray) -> None:
    """quat_from_matrix(quat_to_matrix(q)) = ±q, for every trace (Shepperd)."""
    back = quat_from_matrix(quat_to_matrix(q))
    note(f"q = {q}, back = {back}, trace = {np.trace(quat_to_matrix(q))}")
    assert same_rotation(back, q)
    assert back[0] >= 0.0


@given(q=unit_quaternions())
def test_quat_to_matrix_matches_scipy(q: np.ndarray) -> None:
    """quat_to_matrix(q) = Rotation.from_quat(xyzw).as_matrix(); and back up to sign."""
    rot = Rotation.from_quat(to_scipy(q))
    np.testing.assert_allclose(quat_to_matrix(q), rot.as_matrix(), atol=1e-12)
    assert same_rotation(quat_from_matrix(rot.as_matrix()), rot.as_quat()[[3, 0, 1, 2]])


@given(q=unit_quaternions(), v=vectors3())
def test_quat_rotate_equals_matrix(q: np.ndarray, v: np.ndarray) -> None:
    """q v q⁻¹ = R(q) v, and as the explicit product of pure quaternions."""
    expected = quat_to_matrix(q) @ v
    np.testing.assert_allclose(quat_rotate(q, v), expected, atol=1e-12 * (1 + np.abs(v).max()))
    pure = np.concatenate([[0.0], v])
    sandwich = quat_mul(quat_mul(q, pure), quat_conjugate(q))
    np.testing.assert_allclose(sandwich[1:], expected, atol=1e-12 * (1 + np.abs(v).max()))


@given(axis=unit_axes(), angle=st.floats(0.0, math.pi))
@example(axis=np.array([1.0, 0.0, 0.0]), angle=math.pi)
@example(axis=np.array([0.0, 0.6, 0.8]), angle=math.pi - 1e-9)
@example(axis=np.array([0.0, 0.6, 0.8]), angle=1e-9)
@example(axis=np.array([1.0, 1.0, 1.0]) / math.sqrt(3.0), angle=1e-12)  # found: at zero_angle
def test_axis_angle_round_trips(axis: np.ndarray, angle: float) -> None:
    """axis-angle → quaternion → axis-angle and axis-angle → matrix → axis-angle are identities
    for θ in (0, π); at θ = π the axis is defined up to sign (u and −u give the same rotation),
    and below TOLERANCES.zero_angle the rotation is reported as the identity."""
    for u, theta in (
        quat_to_axis_angle(quat_from_axis_angle(axis, angle)),
        matrix_to_axis_angle(axis_angle_to_matrix(axis, angle)),
    ):
        note(f"u = {u}, theta = {theta!r}")
        assert abs(theta - angle) <= 1e-12 + TOLERANCES.zero_angle
        if angle > 1e-6:
            sign = 1.0 if angle < math.pi - 1e-6 else float(np.sign(u @ axis))
            np.testing.assert_allclose(u, sign * axis, atol=1e-12 / min(angle, 1.0) + 1e-9)
        np.testing.assert_allclose(
            axis_angle_to_matrix(u, theta), axis_angle_to_matrix(axis, angle), atol=1e-12
        )


@given(axis=axes(), angle=angles())
def test_axis_angle_matches_scipy_rotvec(axis: np.ndarray, angle: float) -> None:
    """axis_angle_to_matrix(u, θ) = Rotation.from_rotvec(θ u).as_matrix()."""
    u = axis / np.linalg.norm(axis)
    np.testing.assert_allclose(
        axis_angle_to_matrix(axis, angle), Rotation.from_rotvec(angle * u).as_matrix(), atol=1e-12
    )
    q = quat_from_axis_angle(axis, angle)
    assert same_rotation(q, Rotation.from_rotvec(angle * u).as_quat()[[3, 0, 1, 2]])


def test_identity_axis_angle() -> None:
    """The identity has angle 0 and the documented axis +x."""
    u, theta = matrix_to_axis_angle(np.eye(3))
    assert theta == 0.0
    np.testing.assert_array_equal(u, [1.0, 0.0, 0.0])


# --- Euler angles ------------------------------------------------------------------------------


def _by_order(order: str, yaw: float, pitch: float, roll: float) -> list[float]:
    by_axis = {"x": pitch, "y": yaw, "z": roll}
    return [by_axis[c] for c in order]


@pytest.mark.parametrize("order", ORDERS)
@given(yaw=angles(), pitch=angles(), roll=angles())
def test_euler_matches_scipy_intrinsic(order: str, yaw: float, pitch: float, roll: float) -> None:
    """euler_to_matrix(yaw, pitch, roll, order) = Rotation.from_euler(order.upper(), ...)."""
    theirs = Rotation.from_euler(order.upper(), _by_order(order, yaw, pitch, roll)).as_matrix()
    np.testing.assert_allclose(euler_to_matrix(yaw, pitch, roll, order), theirs, atol=1e-12)


def test_default_order_is_yaw_pitch_roll() -> None:
    """Default order "yxz": R = R_y(yaw) R_x(pitch) R_z(roll)."""
    from rtgp_lab.geometry import rotate_x, rotate_y, rotate_z

    expected = (rotate_y(0.3) @ rotate_x(-0.2) @ rotate_z(1.1))[:3, :3]
    np.testing.assert_allclose(euler_to_matrix(0.3, -0.2, 1.1), expected, atol=1e-15)


@pytest.mark.parametrize("order", ORDERS)
@given(first=open_half_turn(), middle=middle_euler_angles(), last=open_half_turn())
def test_euler_round_trip_away_from_lock(
    order: str, first: float, middle: float, last: float
) -> None:
    """matrix_to_euler(euler_to_matrix(a)) = a for |middle| < 90° − margin, not locked."""
    by_axis = dict(zip(order, (first, middle, last), strict=True))
    yaw, pitch, roll = by_axis["y"], by_axis["x"], by_axis["z"]
    y2, p2, r2, locked = matrix_to_euler(euler_to_matrix(yaw, pitch, roll, order), order)
    note(f"in {(yaw, pitch, roll)}, out {(y2, p2, r2)}")
    assert not locked
    tol = 1e-12 / math.cos(middle)
    for a, b in ((yaw, y2), (pitch, p2), (roll, r2)):
        assert abs(wrap(a - b)) < tol


@pytest.mark.parametrize("order", ORDERS)
@given(first=open_half_turn(), last=open_half_turn(), sign=st.sampled_from([-1.0, 1.0]),
       offset=st.floats(0.0, 0.9 * TOLERANCES.gimbal_lock_angle))  # fmt: skip
@example(first=0.5, last=-0.7, sign=1.0, offset=0.0)
def test_gimbal_lock_is_detected(
    order: str, first: float, last: float, sign: float, offset: float
) -> None:
    """At middle = ±90° (within the tolerance): locked, last angle = 0, and the recovered angles
    still give the same matrix (to within the tolerance times the folded angle)."""
    middle = sign * (math.pi / 2 - offset)
    by_axis = dict(zip(order, (first, middle, last), strict=True))
    m = euler_to_matrix(by_axis["y"], by_axis["x"], by_axis["z"], order)
    yaw, pitch, roll, locked = matrix_to_euler(m, order)
    assert locked
    out = {"y": yaw, "x": pitch, "z": roll}
    assert out[order[2]] == 0.0
    assert abs(abs(out[order[1]]) - math.pi / 2) <= TOLERANCES.gimbal_lock_angle
    np.testing.assert_allclose(euler_to_matrix(yaw, pitch, roll, order), m, atol=1e-12 + 4 * offset)


def test_gimbal_lock_folds_roll_into_yaw() -> None:
    """Order yxz at pitch +90°: R(yaw, 90°, roll) = R(yaw − roll, 90°, 0); at −90°, yaw + roll."""
    y, p, r, locked = matrix_to_euler(euler_to_matrix(0.5, math.pi / 2, -0.7))
    assert locked and r == 0.0
    assert abs(y - 1.2) < 1e-12 and abs(p - math.pi / 2) < 1e-12
    y, p, r, locked = matrix_to_euler(euler_to_matrix(0.5, -math.pi / 2, -0.7))
    assert locked and abs(y - (-0.2)) < 1e-12


def test_just_outside_the_lock_tolerance_is_not_locked() -> None:
    """Middle angle 90° − 10·tolerance: not locked, and the round trip holds."""
    pitch = math.pi / 2 - 10 * TOLERANCES.gimbal_lock_angle
    y, p, r, locked = matrix_to_euler(euler_to_matrix(0.5, pitch, -0.7))
    assert not locked
    assert abs(y - 0.5) < 1e-8 and abs(r + 0.7) < 1e-8 and abs(p - pitch) < 1e-12


# --- interpolation -----------------------------------------------------------------------------

T_GRID = np.linspace(0.0, 1.0, 11)


@given(q0=unit_quaternions(), q1=unit_quaternions())
@example(q0=IDENTITY_Q, q1=np.array([-1.0, 0.0, 0.0, 0.0]))  # same rotation, opposite sign
@example(q0=IDENTITY_Q, q1=np.array([1.0, 1e-9, 0.0, 0.0]) / math.hypot(1.0, 1e-9))
def test_slerp_unit_norm_and_endpoints(q0: np.ndarray, q1: np.ndarray) -> None:
    """|slerp(t)| = 1; slerp(0) = q0; slerp(1) = ±q1 (the shortest arc may flip q1)."""
    qs = slerp(q0, q1, T_GRID)
    np.testing.assert_allclose(np.linalg.norm(qs, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(slerp(q0, q1, 0.0), q0, atol=1e-14)
    assert same_rotation(slerp(q0, q1, 1.0), q1, atol=1e-14)
    assert slerp(q0, q1, 0.5).shape == (4,)


@given(q0=unit_quaternions(), q1=unit_quaternions())
def test_slerp_has_constant_angular_velocity(q0: np.ndarray, q1: np.ndarray) -> None:
    """angle(q0⁻¹ slerp(t)) = t · angle(q0⁻¹ q1): the angle grows linearly in t."""
    total = rotation_angle_between(q0, q1)
    qs = slerp(q0, q1, T_GRID)
    swept = np.array([rotation_angle_between(q0, q) for q in qs])
    note(f"total = {total}, swept = {swept}")
    np.testing.assert_allclose(swept, T_GRID * total, atol=1e-9)


@given(q0=unit_quaternions(), q1=unit_quaternions())
def test_slerp_matches_scipy(q0: np.ndarray, q1: np.ndarray) -> None:
    """slerp(q0, q1, t) = scipy's Slerp over the same key rotations (as matrices)."""
    keys = Rotation.from_quat(np.stack([to_scipy(q0), to_scipy(q1)]))
    theirs = Slerp([0.0, 1.0], keys)(T_GRID).as_matrix()
    ours = np.stack([quat_to_matrix(q) for q in slerp(q0, q1, T_GRID)])
    np.testing.assert_allclose(ours, theirs, atol=1e-9)


@given(q0=unit_quaternions(), q1=unit_quaternions())
def test_nlerp_unit_norm_and_endpoints(q0: np.ndarray, q1: np.ndarray) -> None:
    """|nlerp(t)| = 1; nlerp(0) = q0; nlerp(1) = ±q1."""
    qs = nlerp(q0, q1, T_GRID)
    np.testing.assert_allclose(np.linalg.norm(qs, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(nlerp(q0, q1, 0.0), q0, atol=1e-14)
    assert same_rotation(nlerp(q0, q1, 1.0), q1, atol=1e-14)


@given(axis=unit_axes(), total=st.floats(math.radians(30), math.radians(179)))
@example(axis=np.array([0.0, 1.0, 0.0]), total=math.radians(150))
def test_nlerp_angular_velocity_is_not_constant(axis: np.ndarray, total: float) -> None:
    """nlerp sweeps angle(t) = 2·atan2(t sin Ω, 1 − t + t cos Ω), Ω = total/2, not t·total:
    ahead of the linear angle after the middle, behind before it, equal at t = ½."""
    q0 = IDENTITY_Q
    q1 = quat_from_axis_angle(axis, total)
    omega = total / 2
    swept = np.array([rotation_angle_between(q0, q) for q in nlerp(q0, q1, T_GRID)])
    closed = 2 * np.arctan2(T_GRID * math.sin(omega), 1 - T_GRID + T_GRID * math.cos(omega))
    np.testing.assert_allclose(swept, closed, atol=1e-12)
    deviation = swept - T_GRID * total
    note(f"deviation = {deviation}")
    assert abs(deviation[5]) < 1e-12  # t = ½: symmetric
    assert np.all(deviation[1:5] < -1e-4)  # behind before the middle
    assert np.all(deviation[6:10] > 1e-4)  # ahead after it


def test_slerp_uses_nlerp_below_the_threshold() -> None:
    """Nearly parallel quaternions: slerp = nlerp (the fallback), still unit length."""
    q1 = quat_from_axis_angle([0, 0, 1], 0.5 * TOLERANCES.slerp_nlerp_angle)
    t = np.array([0.0, 0.3, 1.0])
    np.testing.assert_array_equal(slerp(IDENTITY_Q, q1, t), nlerp(IDENTITY_Q, q1, t))


@given(axis=unit_axes(), angle=st.floats(-math.pi, math.pi))
def test_rotate_axis_and_quaternion_agree(axis: np.ndarray, angle: float) -> None:
    """rotate_axis(u, θ) upper 3x3 = quat_to_matrix(quat_from_axis_angle(u, θ))."""
    np.testing.assert_allclose(
        rotate_axis(axis, angle)[:3, :3],
        quat_to_matrix(quat_from_axis_angle(axis, angle)),
        atol=1e-12,
    )


def test_gimbal_margin_is_consistent_with_tolerance() -> None:
    """The strategies' margin from ±90° is far outside the lock tolerance."""
    assert GIMBAL_MARGIN > 100 * TOLERANCES.gimbal_lock_angle
