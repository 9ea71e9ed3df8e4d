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


# --- intersection tests and spatial structures ----------------------------------------------
#
# Intersection scenes sit within 100 m of the origin with objects from 1 cm to 10 m across:
# products of coordinates stay near 1e4, so float64 round-off (~1e4 · 2.2e-16 ≈ 2e-12) stays
# far below the margins (~1e-6 relative) the properties keep from tangent and touching
# configurations, whose outcome is round-off by nature and is excluded with ``assume``.
SCENE_BOUND = 100.0
OBJECT_SIZE = (0.01, 10.0)


def rotations3() -> st.SearchStrategy[np.ndarray]:
    """(3, 3) rotation matrices from unit quaternions."""
    from rtgp_lab.geometry import quat_to_matrix

    return unit_quaternions().map(lambda q: quat_to_matrix(q)[:3, :3])


@st.composite
def rigid_motions(draw: st.DrawFn) -> np.ndarray:
    """(4, 4) rotation followed by a translation within 100 m."""
    m = np.eye(4)
    m[:3, :3] = draw(rotations3())
    m[:3, 3] = draw(vectors3(SCENE_BOUND))
    return m


@st.composite
def spheres(draw: st.DrawFn) -> tuple[np.ndarray, float]:
    """(center (3,), radius) with radius in [1 cm, 10 m]."""
    return draw(vectors3(SCENE_BOUND)), draw(st.floats(*OBJECT_SIZE))


@st.composite
def boxes(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) AABBs with sides in [1 cm, 10 m]."""
    lo = draw(vectors3(SCENE_BOUND))
    size = np.array([draw(st.floats(*OBJECT_SIZE)) for _ in range(3)])
    return lo, lo + size


@st.composite
def obbs(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(center, axes (3, 3) columns, half) OBBs with half-sides in [5 mm, 5 m]."""
    half = np.array([draw(st.floats(OBJECT_SIZE[0] / 2, OBJECT_SIZE[1] / 2)) for _ in range(3)])
    return draw(vectors3(SCENE_BOUND / 10)), draw(rotations3()), half


@st.composite
def rays(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray]:
    """(origin, direction): origins within 100 m, directions of length 0.1 to √3 (not unit:
    the tests must not rely on it)."""
    return draw(vectors3(SCENE_BOUND)), draw(axes())


@st.composite
def triangles3(draw: st.DrawFn, bound: float = 10.0) -> np.ndarray:
    """(3, 3) triangles with corners within ``bound`` (may be thin; tests assume on area)."""
    return np.stack([draw(vectors3(bound)) for _ in range(3)])


# Small integer coordinates: every product and sum in the triangle/triangle SAT is then exact
# in float64 (|values| < 2^53), so the float test must agree exactly with an exact-arithmetic
# oracle, and coplanar, touching and shared-vertex configurations are frequent.
INT_COORD = 4


@st.composite
def int_triangles(draw: st.DrawFn, bound: int = INT_COORD) -> np.ndarray:
    """(3, 3) float64 triangles with integer corners in [−bound, bound]."""
    coords = st.integers(-bound, bound)
    return np.array([[draw(coords) for _ in range(3)] for _ in range(3)], dtype=np.float64)


# Dyadic coordinates (multiples of 1/4 within ±8) make ties exact: boxes that share faces,
# rays along faces, zero direction components, origins on box boundaries. Drawn as integer
# arrays (hypothesis.extra.numpy), several times faster to generate than nested composites.
def dyadic_vectors(bound: int = 32) -> st.SearchStrategy[np.ndarray]:
    """(3,) vectors of multiples of 1/4 in [−bound/4, bound/4]."""
    from hypothesis.extra.numpy import arrays

    return arrays(np.int64, 3, elements=st.integers(-bound, bound)).map(lambda a: a / 4.0)


@st.composite
def dyadic_box_sets(draw: st.DrawFn, max_boxes: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """(lo (n, 3), hi (n, 3)) for 1 to ``max_boxes`` dyadic boxes, flat ones included."""
    from hypothesis.extra.numpy import arrays

    n = draw(st.integers(1, max_boxes))
    lo = draw(arrays(np.int64, (n, 3), elements=st.integers(-32, 32))) / 4.0
    size = draw(arrays(np.int64, (n, 3), elements=st.integers(0, 12))) / 4.0
    return lo, lo + size


@st.composite
def dyadic_rays(draw: st.DrawFn, count: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """(origins (k, 3), directions (k, 3)) dyadic rays; directions are non-zero but may have
    zero components (rays parallel to box faces)."""
    from hypothesis.extra.numpy import arrays

    origins = draw(arrays(np.int64, (count, 3), elements=st.integers(-48, 48))) / 4.0
    dirs = draw(arrays(np.int64, (count, 3), elements=st.integers(-8, 8))) / 4.0
    dirs[~dirs.any(axis=1)] = [1.0, 0.0, 0.0]
    return origins, dirs


#: Texture footprints: derivatives (du/dx, dv/dx, du/dy, dv/dy) in uv units per pixel. Each
#: axis is 1/64 .. 1/4 of the texture per pixel (on an 8-texel texture 1/8 .. 2 texels: from
#: magnified to a few texels, so the EWA's box stays small), in any direction, the y axis
#: up to 60° off perpendicular (anisotropy up to 4 · 1/sin 30° = 8, never degenerate).
FOOTPRINT_LENGTH = (1.0 / 64.0, 1.0 / 4.0)
FOOTPRINT_SHEAR = math.pi / 3.0


@st.composite
def footprints(draw: st.DrawFn) -> np.ndarray:
    lo, hi = FOOTPRINT_LENGTH
    rx = draw(st.floats(lo, hi))
    ry = draw(st.floats(lo, hi))
    theta = draw(st.floats(0.0, 2.0 * math.pi))
    phi = theta + math.pi / 2.0 + draw(st.floats(-FOOTPRINT_SHEAR, FOOTPRINT_SHEAR))
    return np.array([rx * math.cos(theta), rx * math.sin(theta),
                     ry * math.cos(phi), ry * math.sin(phi)])  # fmt: skip


# --- Particle systems (physics) --------------------------------------------------------------
# A few point masses joined by damped springs, some tied to anchors. Masses in [0.5, 2] kg and
# stiffness in [1, 50] N/m keep the fastest mode below ω = √(2 · 4 springs · 50 / 0.5) ≈ 28
# rad/s (Gershgorin on M⁻¹K, at most 4 springs per particle here), so h = 1e-3 s is
# ω h < 0.03, deep inside every method's stable range, and RK4's energy error per step
# (~(ω h)⁶/72 of E) is ~1e-11: far below the dissipation the properties look for. Rest
# lengths in [0.5, 2] m and coordinates within 2 m keep springs away from zero length.
PARTICLE_MASS = (0.5, 2.0)
SPRING_STIFFNESS = (1.0, 50.0)
SPRING_DAMPING = (0.0, 1.0)
DRAG = (0.0, 0.5)


@st.composite
def spring_networks(draw: st.DrawFn, anchors: bool = True, damping: bool = True
                    ) -> tuple[np.ndarray, list[tuple[int, int]], np.ndarray, np.ndarray,
                               np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """(mass (n,), ends [(a, b)], rest (m,), k (m,), c (m,), x (n, 3), v (n, 3)): a ring of
    2–5 particles (each at most 2 ring springs), optionally one anchored spring per particle;
    c = 0 everywhere unless ``damping``."""
    n = draw(st.integers(2, 5))
    ends = [(i, (i + 1) % n) for i in range(n if n > 2 else 1)]
    if anchors:
        ends += [(i, -1) for i in range(n) if draw(st.booleans())]
    m = len(ends)

    def column(bounds: tuple[float, float], size: int) -> np.ndarray:
        return np.array(draw(st.lists(st.floats(*bounds), min_size=size, max_size=size)))

    mass = column(PARTICLE_MASS, n)
    rest, k = column((0.5, 2.0), m), column(SPRING_STIFFNESS, m)
    c = column(SPRING_DAMPING, m) if damping else np.zeros(m)
    x = column((-2.0, 2.0), 3 * n).reshape(n, 3)
    v = column((-2.0, 2.0), 3 * n).reshape(n, 3)
    return mass, ends, rest, k, c, x, v
