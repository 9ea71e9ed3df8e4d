"""Shared hypothesis strategies for the geometry properties.

Every bound below carries the reason for its value. The common thread: tests compare float64
results with tolerances around 1e-9, so inputs are kept where float64 round-off stays far below
that (magnitudes up to ~1e3, condition numbers up to ~1e4), and degenerate inputs that have no
answer (zero axes, singular scales, collinear up vectors) are excluded here or with ``assume``.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from rtgp_lab.geometry import compose, rotate_axis, scale, shear, translate

# World coordinates of a lesson scene are metres, within a kilometre of the origin. Products
# of such values with unit-size rotation entries keep absolute round-off near 1e3 · 2.2e-16
# per operation, far below the 1e-9 tolerances of the tests.
COORD_BOUND = 1e3


def finite_floats(bound: float = COORD_BOUND) -> st.SearchStrategy[float]:
    """Finite floats in [-bound, bound] (no NaN, no infinity: those have their own tests)."""
    return st.floats(-bound, bound, allow_nan=False, allow_infinity=False)


def vectors3(bound: float = COORD_BOUND) -> st.SearchStrategy[np.ndarray]:
    """(3,) float64 vectors with components in [-bound, bound]."""
    return st.tuples(*(finite_floats(bound),) * 3).map(np.array)


# An axis is only a direction. Components in [-1, 1] with length >= 0.1 cover every direction
# while keeping the normalization well conditioned (no near-zero vectors, whose direction is
# pure round-off).
AXIS_MIN_NORM = 0.1


def axes() -> st.SearchStrategy[np.ndarray]:
    """(3,) non-degenerate direction vectors (not normalized), length in [0.1, sqrt(3)]."""
    return vectors3(1.0).filter(lambda v: float(np.linalg.norm(v)) >= AXIS_MIN_NORM)


def unit_axes() -> st.SearchStrategy[np.ndarray]:
    """(3,) unit vectors."""
    return axes().map(lambda v: v / np.linalg.norm(v))


def unit_quaternions() -> st.SearchStrategy[np.ndarray]:
    """(4,) unit quaternions (w, x, y, z): a 4-vector of length >= 0.1, normalized.

    Not uniform on the sphere, which the properties do not need; both signs of w occur, so the
    double cover (q and -q) is exercised.
    """
    four = st.tuples(*(finite_floats(1.0),) * 4).map(np.array)
    return four.filter(lambda q: float(np.linalg.norm(q)) >= AXIS_MIN_NORM).map(
        lambda q: q / np.linalg.norm(q)
    )


# Angles span two full turns each way, so wrap-around in both directions is exercised; beyond
# that sin and cos lose about |angle| · 2.2e-16 absolute precision, for no new behaviour.
ANGLE_BOUND = 2.0 * math.pi


def angles(bound: float = ANGLE_BOUND) -> st.SearchStrategy[float]:
    """Angles in radians in [-bound, bound]."""
    return finite_floats(bound)


def open_half_turn() -> st.SearchStrategy[float]:
    """Angles in the open interval (-pi, pi): the range of yaw and roll after decomposition."""
    return st.floats(-math.pi, math.pi, exclude_min=True, exclude_max=True)


# Away from gimbal lock the first and last Euler angles are recovered to about
# 2.2e-16 / cos(middle); a margin of 1e-3 rad from ±90° keeps that below 1e-12.
GIMBAL_MARGIN = 1e-3


def middle_euler_angles() -> st.SearchStrategy[float]:
    """Middle (pitch-like) Euler angles in [-pi/2 + margin, pi/2 - margin]."""
    half = math.pi / 2.0 - GIMBAL_MARGIN
    return st.floats(-half, half)


# Scale factors of magnitude 0.1 to 10, either sign (reflections included): a product of a few
# of them has a condition number up to ~1e4, so inverses stay accurate to ~1e-12.
def scale_factors() -> st.SearchStrategy[float]:
    """Non-zero scale factors with |s| in [0.1, 10]."""
    magnitude = st.floats(0.1, 10.0)
    return st.tuples(magnitude, st.booleans()).map(lambda ms: -ms[0] if ms[1] else ms[0])


# Shear factors up to 2 (a tilt of atan(2) ≈ 63°) keep a shear's condition number below ~6.
SHEAR_BOUND = 2.0


@st.composite
def elementary_transforms(draw: st.DrawFn) -> np.ndarray:
    """One (4, 4) translate, rotate_axis, per-axis scale or shear."""
    kind = draw(st.sampled_from(["translate", "rotate", "scale", "shear"]))
    if kind == "translate":
        return translate(draw(vectors3(100.0)))
    if kind == "rotate":
        return rotate_axis(draw(axes()), draw(angles()))
    if kind == "scale":
        return scale([draw(scale_factors()) for _ in range(3)])
    names = ("xy", "xz", "yx", "yz", "zx", "zy")
    which = draw(st.sampled_from(names))
    factor = draw(finite_floats(SHEAR_BOUND))
    return shear(**{which: factor})


def affine_matrices(max_parts: int = 4) -> st.SearchStrategy[np.ndarray]:
    """(4, 4) affine compositions of 1 to ``max_parts`` elementary transforms."""
    return st.lists(elementary_transforms(), min_size=1, max_size=max_parts).map(
        lambda ms: compose(*ms)
    )


# Camera parameters. fovy from ~3° to ~177°: at the extremes 1/tan(fovy/2) is ~38 or ~0.03,
# still well conditioned. Aspect from 1:5 to 5:1 covers portrait to ultra-wide. near from 1 cm
# to 10 m; far/near up to 1e5, where NDC z near the far plane carries ~1e5 · 2.2e-16 error.
FOVY_MARGIN = 0.05
FAR_OVER_NEAR_MAX = 1e5


@st.composite
def perspective_params(draw: st.DrawFn) -> tuple[float, float, float, float]:
    """(fovy, aspect, near, far) for ``perspective``."""
    fovy = draw(st.floats(FOVY_MARGIN, math.pi - FOVY_MARGIN))
    aspect = draw(st.floats(0.2, 5.0))
    near = draw(st.floats(0.01, 10.0))
    far = near * draw(st.floats(1.01, FAR_OVER_NEAR_MAX))
    return fovy, aspect, near, far


@st.composite
def ortho_params(draw: st.DrawFn) -> tuple[float, float, float, float, float, float]:
    """(left, right, bottom, top, near, far) for ``orthographic``: boxes from 1 cm to 200 m wide,
    within 100 m of the axis; near may be negative (glOrtho allows a box behind the eye)."""
    left = draw(finite_floats(100.0))
    right = left + draw(st.floats(0.01, 200.0))
    bottom = draw(finite_floats(100.0))
    top = bottom + draw(st.floats(0.01, 200.0))
    near = draw(finite_floats(100.0))
    far = near + draw(st.floats(0.01, 1000.0))
    return left, right, bottom, top, near, far


@st.composite
def viewport_params(draw: st.DrawFn) -> tuple[float, float, float, float, float, float]:
    """(x, y, width, height, depth_near, depth_far): integer pixel rectangles up to 8192 wide
    (GL_MAX_VIEWPORT_DIMS is at least that on current GPUs) and any depth range in [0, 1],
    reversed ranges included (glDepthRange(1, 0) is legal)."""
    x = draw(st.integers(-4096, 4096))
    y = draw(st.integers(-4096, 4096))
    width = draw(st.integers(1, 8192))
    height = draw(st.integers(1, 8192))
    depth_near = draw(st.floats(0.0, 1.0))
    depth_far = draw(st.floats(0.0, 1.0))
    return float(x), float(y), float(width), float(height), depth_near, depth_far


# Camera placements: eye and target within 100 m, at least 1 cm apart (so the view direction
# is defined to ~1e-12), with an up hint that is not parallel to the view direction (checked
# with ``assume`` in the tests, where the angle is known).
def camera_positions() -> st.SearchStrategy[np.ndarray]:
    """(3,) eye or target positions within 100 m of the origin."""
    return vectors3(100.0)
