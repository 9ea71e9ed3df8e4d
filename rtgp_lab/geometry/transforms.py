"""Affine 4x4 builders and their composition (notes: "Affine Transformations in the 3D").

Shapes:
    matrices: (4, 4) float64, acting on column vectors: p' = M @ [x, y, z, 1]ᵀ.
    points, vectors: (n, 3) or (3,) float64; results keep the input's shape.

Matrices are named by the spaces they connect, ``b_from_a``, and compose right to left:
``world_from_model = compose(translate(t), rotate_y(a), scale(s))`` scales first, then
rotates, then translates. As the notes put it: to translate, then rotate, then scale, write
Scale·Rotate·Translate; the first operation stands rightmost.

Angles are radians; rotations are right-handed (counter-clockwise looking down the axis
towards the origin), with the notes' matrices R_yz(ψ), R_zx(θ), R_xy(φ).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.geometry import _validate as check
from rtgp_lab.geometry.tolerances import TOLERANCES


def _embed(linear: np.ndarray) -> np.ndarray:
    """The (4, 4) affine matrix with upper 3x3 ``linear`` and no translation."""
    m = np.eye(4)
    m[:3, :3] = linear
    return m


def translate(t: ArrayLike) -> np.ndarray:
    """Translation by ``t``: the notes' matrix with (d_x, d_y, d_z) in the last column.

    Args:
        t: (3,) offset, in the units of the space being moved.

    Returns:
        (4, 4) float64 matrix.
    """
    m = np.eye(4)
    m[:3, 3] = check.vector3(t, "translate", "t")
    return m


def scale(s: ArrayLike) -> np.ndarray:
    """Scale by ``s`` about the origin: diag(s_x, s_y, s_z, 1).

    A factor of -1 is the notes' reflection across the other axes (``scale((1, -1, 1))``
    reflects across the xz-plane); a zero factor is allowed but makes the matrix singular.

    Args:
        s: a scalar (uniform scale) or (3,) per-axis factors.

    Returns:
        (4, 4) float64 matrix.
    """
    a = check.as_float_array(s, "scale", "s")
    if a.shape == ():
        a = np.full(3, float(a))
    elif a.shape != (3,):
        raise ValueError(f"scale: s must be a scalar or have shape (3,), got {a.shape}")
    check.require_finite(a, "scale", "s")
    return _embed(np.diag(a))


def _rotation3(axis: int, angle: float) -> np.ndarray:
    """The (3, 3) right-handed rotation by ``angle`` about coordinate axis 0, 1 or 2."""
    c, s = np.cos(angle), np.sin(angle)
    i, j = (axis + 1) % 3, (axis + 2) % 3  # the plane rotated: yz for x, zx for y, xy for z
    r = np.eye(3)
    r[i, i], r[i, j] = c, -s
    r[j, i], r[j, j] = s, c
    return r


def rotate_x(angle: float) -> np.ndarray:
    """Rotation about +x (the notes' R_yz(ψ)): y' = cψ·y − sψ·z, z' = sψ·y + cψ·z.

    Args:
        angle: radians, counter-clockwise looking from +x towards the origin.

    Returns:
        (4, 4) float64 matrix.
    """
    return _embed(_rotation3(0, check.scalar(angle, "rotate_x", "angle")))


def rotate_y(angle: float) -> np.ndarray:
    """Rotation about +y (the notes' R_zx(θ)): z' = cθ·z − sθ·x, x' = sθ·z + cθ·x.

    Args:
        angle: radians, counter-clockwise looking from +y towards the origin.

    Returns:
        (4, 4) float64 matrix.
    """
    return _embed(_rotation3(1, check.scalar(angle, "rotate_y", "angle")))


def rotate_z(angle: float) -> np.ndarray:
    """Rotation about +z (the notes' R_xy(φ)): x' = cφ·x − sφ·y, y' = sφ·x + cφ·y.

    Args:
        angle: radians, counter-clockwise looking from +z towards the origin.

    Returns:
        (4, 4) float64 matrix.
    """
    return _embed(_rotation3(2, check.scalar(angle, "rotate_z", "angle")))


def rotate_axis(axis: ArrayLike, angle: float) -> np.ndarray:
    """Rotation by ``angle`` about ``axis`` through the origin (Rodrigues' formula).

    R = I + sin θ·K + (1 − cos θ)·K², where K is the cross-product matrix of the unit axis
    (K v = u × v), so R v = v cos θ + (u × v) sin θ + u (u·v)(1 − cos θ).

    Args:
        axis: (3,) direction, any non-zero length (it is normalized).
        angle: radians, counter-clockwise looking from the tip of ``axis``.

    Returns:
        (4, 4) float64 matrix.
    """
    u = check.vector3(axis, "rotate_axis", "axis")
    u = check.unit(u, TOLERANCES.zero_norm, "rotate_axis", "axis")
    theta = check.scalar(angle, "rotate_axis", "angle")
    k = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return _embed(np.eye(3) + np.sin(theta) * k + (1.0 - np.cos(theta)) * (k @ k))


def shear(
    xy: float = 0.0,
    xz: float = 0.0,
    yx: float = 0.0,
    yz: float = 0.0,
    zx: float = 0.0,
    zy: float = 0.0,
) -> np.ndarray:
    """The notes' 3D shear matrix; ``ab`` displaces coordinate b in proportion to a.

    The notes' layout (row = output coordinate, column = input coordinate)::

        [ 1     sh_yx  sh_zx  0 ]      x' = x + yx·y + zx·z
        [ sh_xy 1      sh_zy  0 ]      y' = y + xy·x + zy·z
        [ sh_xz sh_yz  1      0 ]      z' = z + xz·x + yz·y
        [ 0     0      0      1 ]

    so ``xy`` fills M[1, 0], ``xz`` M[2, 0], ``yx`` M[0, 1], ``yz`` M[2, 1], ``zx`` M[0, 2]
    and ``zy`` M[1, 2]. The notes' 2D "horizontal shear" sh_x is ``shear(yx=sh_x)`` and the
    "vertical shear" sh_y is ``shear(xy=sh_y)``; sh = 1 / tan θ tilts by the angle θ.

    Args:
        xy, xz, yx, yz, zx, zy: shear factors (dimensionless).

    Returns:
        (4, 4) float64 matrix.
    """
    m = np.eye(4)
    entries = {(1, 0): ("xy", xy), (2, 0): ("xz", xz), (0, 1): ("yx", yx),
               (2, 1): ("yz", yz), (0, 2): ("zx", zx), (1, 2): ("zy", zy)}  # fmt: skip
    for (row, col), (name, value) in entries.items():
        m[row, col] = check.scalar(value, "shear", name)
    return m


def reflect(normal: ArrayLike) -> np.ndarray:
    """Reflection across the plane through the origin with normal ``normal``: I − 2·n nᵀ.

    With n a coordinate axis this is the notes' scale by −1 along that axis
    (``reflect((0, 1, 0)) == scale((1, -1, 1))``, the reflection across the xz-plane). The
    notes' 2D "reflection across the origin" is a rotation by 180° in 3D, not a reflection.

    Args:
        normal: (3,) plane normal, any non-zero length (it is normalized).

    Returns:
        (4, 4) float64 matrix, an involution with det = −1.
    """
    n = check.vector3(normal, "reflect", "normal")
    n = check.unit(n, TOLERANCES.zero_norm, "reflect", "normal")
    return _embed(np.eye(3) - 2.0 * np.outer(n, n))


def compose(*ms: ArrayLike) -> np.ndarray:
    """The product of the matrices, right to left: compose(a, b, c) == a @ b @ c.

    ``c`` is applied first. With no argument the result is the identity.

    Args:
        *ms: (4, 4) matrices.

    Returns:
        (4, 4) float64 matrix.
    """
    out = np.eye(4)
    for i, m in enumerate(ms):
        out = out @ check.matrix4(m, "compose", f"ms[{i}]")
    return out


def is_affine(m: np.ndarray) -> bool:
    """True when the bottom row of (4, 4) ``m`` is exactly (0, 0, 0, 1)."""
    return bool(np.array_equal(m[3], (0.0, 0.0, 0.0, 1.0)))


def _require_invertible(a: np.ndarray, func: str, what: str) -> None:
    """ValueError unless ``a`` is well conditioned (see TOLERANCES.singular_rcond)."""
    sv = np.linalg.svd(a, compute_uv=False)
    if not sv[0] > 0.0 or sv[-1] / sv[0] < TOLERANCES.singular_rcond:
        raise ValueError(
            f"{func}: {what} is singular (singular values {np.array2string(sv, precision=3)}); "
            "a zero scale, a degenerate shear or a projection onto a plane has no inverse"
        )


def inverse(m: ArrayLike) -> np.ndarray:
    """The inverse of a (4, 4) transform; for ``b_from_a`` it is ``a_from_b``.

    Affine fast path (bottom row 0 0 0 1): with m = [A t; 0 1], m⁻¹ = [A⁻¹  −A⁻¹t; 0 1], so
    only the 3x3 part A is inverted (the notes' "inverse of each transformation in the reverse
    order" in one step). Projective matrices (perspective) fall back to a general inverse.

    Args:
        m: (4, 4) matrix.

    Returns:
        (4, 4) float64 matrix.

    Raises:
        ValueError: when ``m`` is singular or nearly so (TOLERANCES.singular_rcond).
    """
    m = check.matrix4(m, "inverse")
    if is_affine(m):
        a = m[:3, :3]
        _require_invertible(a, "inverse", "the upper 3x3 of m")
        a_inv = np.linalg.inv(a)
        out = _embed(a_inv)
        out[:3, 3] = -a_inv @ m[:3, 3]
        return out
    _require_invertible(m, "inverse", "m")
    return np.linalg.inv(m)


def transform_points(m: ArrayLike, p: ArrayLike) -> np.ndarray:
    """Points through ``m`` with the homogeneous divide: p' = (M [p; 1])_xyz / (M [p; 1])_w.

    Args:
        m: (4, 4) matrix ``b_from_a``.
        p: (n, 3) or (3,) points in space a.

    Returns:
        Points in space b, the shape of ``p``.

    Raises:
        ValueError: when a point maps to w = 0 (to infinity), e.g. the eye under a perspective.
    """
    m = check.matrix4(m, "transform_points")
    p = check.rows3(p, "transform_points", "p")
    ph = p @ m[:3, :3].T + m[:3, 3]
    w = p @ m[3, :3] + m[3, 3]
    if np.any(w == 0.0):
        bad = np.flatnonzero(np.atleast_1d(w == 0.0))
        raise ValueError(f"transform_points: points {bad.tolist()} map to w = 0 (infinity)")
    return ph / w[..., None]


def transform_vectors(m: ArrayLike, v: ArrayLike) -> np.ndarray:
    """Directions through an affine ``m``: v' = A v with A the upper 3x3 (w = 0, no translation).

    Tangents and edge vectors transform like this; normals do not (use ``normal_matrix``).

    Args:
        m: (4, 4) affine matrix ``b_from_a``.
        v: (n, 3) or (3,) directions in space a.

    Returns:
        Directions in space b, the shape of ``v``.

    Raises:
        ValueError: when ``m`` is projective: it does not map directions to directions.
    """
    m = check.matrix4(m, "transform_vectors")
    v = check.rows3(v, "transform_vectors", "v")
    if not is_affine(m):
        raise ValueError(
            "transform_vectors: m must be affine (bottom row 0 0 0 1); a projective matrix "
            f"does not map directions to directions, got bottom row {m[3].tolist()}"
        )
    return v @ m[:3, :3].T


def normal_matrix(m: ArrayLike) -> np.ndarray:
    """The matrix that carries surface normals: N = (A⁻¹)ᵀ with A the upper 3x3 of ``m``.

    A tangent t goes to A t; a normal must stay perpendicular to it, n'ᵀ(A t) = 0 for all t
    with nᵀt = 0, which holds for n' = A⁻ᵀ n since (A⁻ᵀ n)ᵀ A t = nᵀ A⁻¹ A t = nᵀ t. For a
    rotation A⁻ᵀ = A; under a non-uniform scale the naive A n is wrong. The result is not
    normalized: renormalize the transformed normals.

    Args:
        m: (4, 4) matrix ``b_from_a`` (or its (3, 3) linear part).

    Returns:
        (3, 3) float64 matrix.
    """
    a = check.as_float_array(m, "normal_matrix", "m")
    if a.shape not in ((4, 4), (3, 3)):
        raise ValueError(f"normal_matrix: m must have shape (4, 4) or (3, 3), got {a.shape}")
    a = check.require_finite(a, "normal_matrix", "m")[:3, :3]
    _require_invertible(a, "normal_matrix", "the upper 3x3 of m")
    return np.linalg.inv(a).T
