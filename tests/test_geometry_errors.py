"""Bad input to rtgp_lab.geometry raises ValueError with a message naming the function, the
argument and what was expected."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from rtgp_lab import geometry as g

NAN = float("nan")
INF = float("inf")

# The limit far → ∞ of the OpenGL perspective: row 2 = (0, 0, −1, −2n); its far plane
# r3 − r2 = (0, 0, 0, 2n) has no normal.
INFINITE_FAR_GL = g.perspective(1.0, 1.0, 0.1, 10.0)
INFINITE_FAR_GL[2, 2:] = (-1.0, -0.2)

# (call, regex the message must match)
BAD_CALLS: list[tuple[str, Callable[[], Any], str]] = [
    ("translate shape", lambda: g.translate([1, 2]), r"translate: t must have shape \(3,\)"),
    ("translate nan", lambda: g.translate([1, NAN, 2]), r"translate: t must be finite"),
    ("translate text", lambda: g.translate("abc"), r"translate: t must be numeric"),
    ("scale shape", lambda: g.scale([1, 2]), r"scale: s must be a scalar or have shape \(3,\)"),
    ("scale inf", lambda: g.scale(INF), r"scale: s must be finite"),
    ("rotate_x array", lambda: g.rotate_x([1.0, 2.0]), r"rotate_x: angle must be a scalar"),
    ("rotate_y nan", lambda: g.rotate_y(NAN), r"rotate_y: angle must be finite"),
    ("rotate_axis zero", lambda: g.rotate_axis([0, 0, 0], 1.0), r"rotate_axis: axis .*non-zero"),
    ("rotate_axis shape", lambda: g.rotate_axis([0, 1], 1.0), r"axis must have shape \(3,\)"),
    ("shear nan", lambda: g.shear(zy=NAN), r"shear: zy must be finite"),
    ("reflect zero", lambda: g.reflect([0, 0, 0]), r"reflect: normal .*non-zero"),
    ("compose shape", lambda: g.compose(np.eye(4), np.eye(3)), r"compose: ms\[1\] .*\(4, 4\)"),
    ("inverse singular", lambda: g.inverse(g.scale([1, 0, 1])), r"inverse: .* is singular"),
    (
        "inverse singular projective",
        lambda: g.inverse(np.ones((4, 4))),
        r"inverse: m is singular",
    ),
    ("inverse nan", lambda: g.inverse(np.full((4, 4), NAN)), r"inverse: m must be finite"),
    (
        "transform_points shape",
        lambda: g.transform_points(np.eye(4), np.zeros((2, 4))),
        r"transform_points: p must have shape \(n, 3\) or \(3,\), got \(2, 4\)",
    ),
    (
        "transform_points w=0",
        lambda: g.transform_points(g.perspective(1, 1, 0.1, 10), [[0, 0, 0]]),
        r"map to w = 0",
    ),
    (
        "transform_vectors projective",
        lambda: g.transform_vectors(g.perspective(1, 1, 0.1, 10), [1, 0, 0]),
        r"transform_vectors: m must be affine",
    ),
    (
        "normal_matrix singular",
        lambda: g.normal_matrix(g.scale([1, 1, 0])),
        r"normal_matrix: .* is singular",
    ),
    ("normal_matrix shape", lambda: g.normal_matrix(np.eye(2)), r"\(4, 4\) or \(3, 3\)"),
    ("quat_mul shape", lambda: g.quat_mul([1, 0, 0], [1, 0, 0, 0]), r"quat_mul: q1 .*\(w, x"),
    ("quat_inverse zero", lambda: g.quat_inverse([0, 0, 0, 0]), r"quat_inverse: q must be"),
    ("quat_normalize zero", lambda: g.quat_normalize(np.zeros(4)), r"quat_normalize: q must"),
    ("quat_to_matrix zero", lambda: g.quat_to_matrix(np.zeros(4)), r"quat_to_matrix: q must"),
    (
        "quat_from_matrix scale",
        lambda: g.quat_from_matrix(2 * np.eye(3)),
        r"quat_from_matrix: m must be a rotation matrix",
    ),
    (
        "quat_from_matrix reflection",
        lambda: g.quat_from_matrix(np.diag([1.0, 1.0, -1.0])),
        r"det = -1",
    ),
    (
        "quat_from_matrix 4x4",
        lambda: g.quat_from_matrix(np.eye(4)),
        r"quat_from_matrix: m must have shape \(3, 3\)",
    ),
    ("slerp t 2d", lambda: g.slerp([1, 0, 0, 0], [1, 0, 0, 0], np.zeros((2, 2))), r"slerp: t"),
    ("slerp t nan", lambda: g.slerp([1, 0, 0, 0], [1, 0, 0, 0], NAN), r"slerp: t must be finite"),
    ("nlerp q1 zero", lambda: g.nlerp([1, 0, 0, 0], [0, 0, 0, 0], 0.5), r"nlerp: q1 .*non-zero"),
    ("euler order", lambda: g.euler_to_matrix(0, 0, 0, "xyx"), r"order must be one of"),
    ("euler nan", lambda: g.euler_to_matrix(0, NAN, 0), r"euler_to_matrix: pitch must be finite"),
    (
        "matrix_to_euler order",
        lambda: g.matrix_to_euler(np.eye(3), "YXZ"),
        r"matrix_to_euler: order",
    ),
    (
        "matrix_to_axis_angle shear",
        lambda: g.matrix_to_axis_angle(g.shear(xy=0.5)[:3, :3]),
        r"must be a rotation matrix",
    ),
    ("look_at shape", lambda: g.look_at([0, 0], [0, 0, -1], [0, 1, 0]), r"look_at: eye .*\(3,\)"),
    ("look_at coincident", lambda: g.look_at([1, 1, 1], [1, 1, 1], [0, 1, 0]), r"target - eye"),
    ("look_at parallel", lambda: g.look_at([0, 0, 0], [0, 5, 0], [0, 1, 0]), r"up parallel"),
    ("perspective fovy", lambda: g.perspective(math.pi, 1, 0.1, 10), r"fovy must be in \(0, pi\)"),
    ("perspective aspect inf", lambda: g.perspective(1, INF, 0.1, 10), r"aspect must be finite"),
    ("perspective near>far", lambda: g.perspective(1, 1, 10, 1), r"0 < near < far"),
    ("reversed near", lambda: g.perspective_reversed_z(1, 1, 0.0), r"near must be finite and > 0"),
    ("reversed far", lambda: g.perspective_reversed_z(1, 1, 1.0, 0.5), r"near < far"),
    ("ortho empty", lambda: g.orthographic(0, 0, 0, 1, 0, 1), r"orthographic: empty box"),
    ("ortho nan", lambda: g.orthographic(0, 1, 0, 1, 0, NAN), r"bounds must be finite"),
    ("viewport size", lambda: g.viewport(0, 0, 0, 10), r"viewport: width and height must be > 0"),
    (
        "frustum_planes infinite far",
        lambda: g.frustum_planes(INFINITE_FAR_GL),
        r"frustum_planes: the far plane",
    ),
    (
        "frustum_corners shape",
        lambda: g.frustum_corners(np.eye(3)),
        r"frustum_corners: clip_from_world must have shape \(4, 4\)",
    ),
]


@pytest.mark.parametrize(
    ("call", "message"), [c[1:] for c in BAD_CALLS], ids=[c[0] for c in BAD_CALLS]
)
def test_bad_input_raises_a_clear_value_error(call: Callable[[], Any], message: str) -> None:
    """Each bad call raises ValueError whose message matches the expected text."""
    with pytest.raises(ValueError, match=message):
        call()
