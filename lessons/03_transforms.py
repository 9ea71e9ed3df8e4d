"""Lesson 03: transformations (notes: "Transformations and Projections", first half).

Five small experiments, each printing its numbers with the formula behind them:

1. Composition order: T·R and R·T send the same point to different places.
2. The inverse of a composition is the composition of the inverses in reverse order.
3. Normals under a non-uniform scale need the inverse transpose; the naive transform is off.
4. Gimbal lock: at pitch 90° yaw and roll turn about the same axis; a degree of freedom is lost.
5. slerp turns at constant angular velocity; nlerp does not (a 150° arc).

Run: ``python lessons/03_transforms.py [--out DIR | --no-figures]``; the chart goes to
``DIR/slerp_vs_nlerp.png`` (default folder ``./out/lesson_03``).
"""

from __future__ import annotations

import math
import pathlib

import numpy as np

from rtgp_lab.geometry import (
    compose,
    euler_to_matrix,
    inverse,
    matrix_to_euler,
    nlerp,
    normal_matrix,
    quat_conjugate,
    quat_from_axis_angle,
    quat_mul,
    quat_to_axis_angle,
    rotate_axis,
    rotate_z,
    scale,
    slerp,
    transform_points,
    transform_vectors,
    translate,
)
from rtgp_lab.lesson import lesson_main

ARC_DEG = 150.0  # the interpolated rotation of part 5
T_SAMPLES = 2001  # samples of t in [0, 1] for the angular-velocity measurement


def composition_order() -> dict[str, float]:
    """Part 1: T·R p versus R·T p for p = (1, 0, 0), T = translate(2, 0, 0), R = R_z(90°)."""
    t, r = translate([2.0, 0.0, 0.0]), rotate_z(math.pi / 2)
    p = np.array([1.0, 0.0, 0.0])
    tr = transform_points(compose(t, r), p)  # R first, then T
    rt = transform_points(compose(r, t), p)  # T first, then R
    print("1. Composition order (matrices act right to left)")
    print(f"   T·R p = T(R p) = T(0, 1, 0) = {np.round(tr, 12).tolist()}")
    print(f"   R·T p = R(T p) = R(3, 0, 0) = {np.round(rt, 12).tolist()}")
    distance = float(np.linalg.norm(tr - rt))
    print(f"   |T·R p − R·T p| = {distance:.6f}  (= √8: matrix products do not commute)\n")
    return {
        "tr_x": float(tr[0]),
        "tr_y": float(tr[1]),
        "rt_x": float(rt[0]),
        "rt_y": float(rt[1]),
        "tr_vs_rt_distance": distance,
    }


def inverse_of_composition() -> dict[str, float]:
    """Part 2: (T R S)⁻¹ = S⁻¹ R⁻¹ T⁻¹."""
    t = translate([1.0, -2.0, 3.0])
    r = rotate_axis([1.0, 1.0, 0.0], 0.8)
    s = scale([2.0, 0.5, 3.0])
    m = compose(t, r, s)
    direct = inverse(m)
    reversed_product = compose(inverse(s), inverse(r), inverse(t))
    error = float(np.abs(direct - reversed_product).max())
    residual = float(np.abs(direct @ m - np.eye(4)).max())
    print("2. Inverse of a composition M = T·R·S")
    print(f"   max |M⁻¹ − S⁻¹·R⁻¹·T⁻¹| = {error:.3g}   (reverse order, each inverted)")
    print(f"   max |M⁻¹·M − I|          = {residual:.3g}   (affine fast path: [A⁻¹, −A⁻¹t])\n")
    return {"inverse_composition_error": error, "inverse_residual": residual}


def normals_under_nonuniform_scale(sx: float = 2.0) -> dict[str, float]:
    """Part 3: the normal of the 45° line x + y = c under scale(sx, 1, 1)."""
    m = scale([sx, 1.0, 1.0])
    n = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    tangent = transform_vectors(m, [1.0, -1.0, 0.0])  # tangents transform with A
    naive = transform_vectors(m, n)  # wrong: A n
    correct = normal_matrix(m) @ n  # right: A⁻ᵀ n
    naive_u, correct_u, tangent_u = (v / np.linalg.norm(v) for v in (naive, correct, tangent))
    error_deg = math.degrees(math.acos(float(np.clip(naive_u @ correct_u, -1.0, 1.0))))
    expected_deg = math.degrees(math.atan(sx) - math.atan(1.0 / sx))
    print(f"3. Normals under scale({sx:g}, 1, 1) of the surface x + y = c, n = (1, 1, 0)/√2")
    print(f"   tangent A·(1, −1, 0)       = {tangent.tolist()}")
    print(f"   naive   A·n, unit          = {np.round(naive_u, 6).tolist()}"
          f"   · unit tangent = {naive_u @ tangent_u:+.6f}")  # fmt: skip
    print(f"   correct A⁻ᵀ·n, unit        = {np.round(correct_u, 6).tolist()}"
          f"   · unit tangent = {correct_u @ tangent_u:+.6f}")  # fmt: skip
    print(f"   error of the naive normal  = {error_deg:.4f}°"
          f"  (= atan(s) − atan(1/s) = {expected_deg:.4f}°)\n")  # fmt: skip
    return {
        "naive_normal_error_deg": error_deg,
        "naive_normal_expected_deg": expected_deg,
        "naive_normal_dot_tangent": float(naive_u @ tangent_u),
        "correct_normal_dot_tangent": float(correct_u @ tangent_u),
    }


def _euler_jacobian(yaw: float, pitch: float, roll: float, h: float = 1e-6) -> np.ndarray:
    """(9, 3) central-difference Jacobian of the matrix entries w.r.t. (yaw, pitch, roll)."""
    cols = []
    for i in range(3):
        d = np.zeros(3)
        d[i] = h
        plus = euler_to_matrix(*(np.array([yaw, pitch, roll]) + d))
        minus = euler_to_matrix(*(np.array([yaw, pitch, roll]) - d))
        cols.append(((plus - minus) / (2 * h)).ravel())
    return np.stack(cols, axis=1)


def gimbal_lock() -> dict[str, float]:
    """Part 4: order yxz, R = R_y(yaw) R_x(pitch) R_z(roll), near and at pitch = 90°."""
    print("4. Gimbal lock, R = R_y(yaw)·R_x(pitch)·R_z(roll) (intrinsic y, x, z)")
    # Yaw turns about the world y; roll about R_y R_x ẑ, and ŷ · R_x(p) ẑ = −sin p.
    print("   angle between the yaw and roll axes = acos(−sin pitch);")
    print("   smallest singular value of ∂R/∂(yaw, pitch, roll) = 2·√((1 − |sin pitch|)/2)")
    out: dict[str, float] = {}
    for pitch_deg in (0.0, 45.0, 89.0, 90.0):
        pitch = math.radians(pitch_deg)
        sv = np.linalg.svd(_euler_jacobian(0.3, pitch, 0.2), compute_uv=False)
        rank = int(np.sum(sv > 1e-6 * sv[0]))
        axes_angle = math.degrees(math.acos(-math.sin(pitch)))
        predicted = 2.0 * math.sqrt((1.0 - abs(math.sin(pitch))) / 2.0)
        print(f"   pitch {pitch_deg:4.0f}°: axes {axes_angle:6.2f}° apart, "
              f"σ_min = {sv[-1]:.3e} (formula {predicted:.3e}), rank {rank}")  # fmt: skip
        out[f"gimbal_sigma_min_pitch_{pitch_deg:.0f}"] = float(sv[-1])
        out[f"gimbal_rank_pitch_{pitch_deg:.0f}"] = float(rank)
    a = euler_to_matrix(math.radians(30), math.pi / 2, 0.0)
    b = euler_to_matrix(math.radians(50), math.pi / 2, math.radians(20))
    same = float(np.abs(a - b).max())
    yaw, pitch, roll, locked = matrix_to_euler(b)
    print(f"   max |R(30°, 90°, 0°) − R(50°, 90°, 20°)| = {same:.3g}: only yaw − roll matters")
    print(f"   matrix_to_euler(R(50°, 90°, 20°)) = yaw {math.degrees(yaw):.4f}°, "
          f"pitch {math.degrees(pitch):.4f}°, roll {math.degrees(roll):.4f}°, "
          f"locked = {locked}\n")  # fmt: skip
    out["gimbal_same_rotation_error"] = same
    out["gimbal_locked_yaw_deg"] = math.degrees(yaw)
    out["gimbal_locked"] = float(locked)
    return out


def _swept_angles(qs: np.ndarray, q0: np.ndarray) -> np.ndarray:
    """The rotation angle of q0⁻¹ q for each row q of ``qs`` (radians)."""
    return np.array([quat_to_axis_angle(quat_mul(quat_conjugate(q0), q))[1] for q in qs])


def slerp_versus_nlerp(out: pathlib.Path | None) -> dict[str, float]:
    """Part 5: interpolate from the identity to a 150° turn about y."""
    arc = math.radians(ARC_DEG)
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    q1 = quat_from_axis_angle([0.0, 1.0, 0.0], arc)
    t = np.linspace(0.0, 1.0, T_SAMPLES)
    angle_slerp = _swept_angles(slerp(q0, q1, t), q0)
    angle_nlerp = _swept_angles(nlerp(q0, q1, t), q0)
    # Angular velocity dθ/dt by second-order finite differences; the mean is the arc itself.
    omega_slerp = np.gradient(angle_slerp, t, edge_order=2)
    omega_nlerp = np.gradient(angle_nlerp, t, edge_order=2)
    dev_slerp = float(np.abs(omega_slerp / arc - 1.0).max())
    dev_nlerp = float(np.abs(omega_nlerp / arc - 1.0).max())
    lag_deg = math.degrees(float(np.abs(angle_nlerp - t * arc).max()))
    half = arc / 2.0  # Ω, the 4D angle between q0 and q1
    predicted = 1.0 - math.sin(half) / half
    print(
        f"5. Interpolating a {ARC_DEG:g}° turn (4D angle Ω = {ARC_DEG / 2:g}°), {T_SAMPLES} samples"
    )
    print(f"   slerp: max |ω(t)/ω̄ − 1| = {dev_slerp:.2e}   (θ(t) = t·{ARC_DEG:g}°, constant ω)")
    print(f"   nlerp: max |ω(t)/ω̄ − 1| = {dev_nlerp:.4f}   (formula 1 − sin Ω/Ω = {predicted:.4f},"
          " at t = 0 and 1)")  # fmt: skip
    print(f"          ω(½)/ω̄ = {omega_nlerp[T_SAMPLES // 2] / arc:.4f}"
          f"   (formula tan(Ω/2)/(Ω/2) = {math.tan(half / 2) / (half / 2):.4f})")  # fmt: skip
    print(f"          max |θ_nlerp(t) − t·{ARC_DEG:g}°| = {lag_deg:.3f}°"
          "   (θ = 2·atan2(t sin Ω, 1 − t + t cos Ω))")  # fmt: skip
    figures: dict[str, float] = {
        "slerp_velocity_deviation": dev_slerp,
        "nlerp_velocity_deviation": dev_nlerp,
        "nlerp_velocity_deviation_predicted": predicted,
        "nlerp_max_angle_lag_deg": lag_deg,
    }
    if out is not None:
        path = _chart_interpolation(out, t, angle_slerp, angle_nlerp, omega_slerp, omega_nlerp)
        print(f"   chart: {path}")
    print()
    return figures


def _chart_interpolation(
    out: pathlib.Path,
    t: np.ndarray,
    angle_slerp: np.ndarray,
    angle_nlerp: np.ndarray,
    omega_slerp: np.ndarray,
    omega_nlerp: np.ndarray,
) -> pathlib.Path:
    """Angle and angular velocity against t, as ``out/slerp_vs_nlerp.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, (ax_angle, ax_omega) = plt.subplots(1, 2, figsize=(10, 4))
    ax_angle.plot(t, np.degrees(angle_slerp), label="slerp")
    ax_angle.plot(t, np.degrees(angle_nlerp), label="nlerp", linestyle="--")
    ax_angle.set(xlabel="t", ylabel="angle from q0 (degrees)", title=f"{ARC_DEG:g}° arc")
    ax_angle.legend()
    ax_omega.plot(t, np.degrees(omega_slerp), label="slerp")
    ax_omega.plot(t, np.degrees(omega_nlerp), label="nlerp", linestyle="--")
    ax_omega.set(xlabel="t", ylabel="dθ/dt (degrees per unit t)", title="angular velocity")
    ax_omega.legend()
    fig.tight_layout()
    path = out / "slerp_vs_nlerp.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the five parts; write the chart to ``out`` unless it is None.

    Returns:
        The printed key figures by name.
    """
    figures: dict[str, float] = {}
    figures |= composition_order()
    figures |= inverse_of_composition()
    figures |= normals_under_nonuniform_scale()
    figures |= gimbal_lock()
    figures |= slerp_versus_nlerp(out)
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("03", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
