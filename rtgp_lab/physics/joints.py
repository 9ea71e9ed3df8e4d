"""Joints between rigid bodies as constraint rows (notes: "Constraints").

Each joint is a position constraint C(x, q) = 0 (equality rows) or C ≤ 0 (a limit row),
linearized at the start of the step: its rows J (r, 12) act on the velocities of the two
bodies (v_a, ω_a, v_b, ω_b), so that Ċ = J u. Body index −1 is the fixed world (a static
frame at the origin). Anchor points r are body-space, p = x + R r in the world.

    distance(a, b, r_a, r_b, L)     1 row   C = |p_b − p_a| − L, along n = (p_b − p_a)/|…|
    point(a, b, r_a, r_b)           3 rows  C = p_b − p_a (a ball-and-socket: p_a = p_b)
    hinge(a, b, r_a, r_b, e_a, e_b) 5 rows  the point rows, and the axes e_a (on A) and e_b
                                            (on B) kept parallel: C = (e_a × e_b)·t_k for the
                                            two directions t_1, t_2 ⊥ e_a
    slider(a, b, r_a, r_b, e_a)     5 rows  the relative orientation locked (3 rows, C = the
                                            rotation vector 2 vec(q_b q₀⁻¹ q_a⁻¹) of the
                                            drift from the initial relative orientation q₀),
                                            and d = p_b − p_a kept on the axis e_a: C = d·t_k
    cone(a, b, e_a, e_b, θ_max)     1 limit row  C = θ − θ_max ≤ 0, θ the angle between
                                            the world axes of e_a and e_b (a swing limit)

Rows of one joint's Jacobian, written for a unit direction t and anchor offsets r_a = R_a
r_a_local, r_b = R_b r_b_local (ṗ = v + ω × r, and (ω × r)·t = ω·(r × t)):

    linear  (p_b − p_a)·t:   J = [−t, −r_a × t, t, r_b × t]
    angular (ω_b − ω_a)·t:   J = [0, −t, 0, t]
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Literal

import numpy as np

from rtgp_lab.physics.rigid import _finite_vector, quat_product

JointKind = Literal["distance", "point", "hinge", "slider", "cone"]
JOINT_KINDS: tuple[str, ...] = ("distance", "point", "hinge", "slider", "cone")

#: A cone whose two axes are closer than this (radians) to parallel has no swing direction.
PARALLEL = 1e-9


@dataclass(frozen=True)
class Joint:
    """One joint (module docstring). Build with the functions below.

    Attributes:
        kind: one of ``JOINT_KINDS``.
        a, b: the bodies (b = −1: the fixed world; ``local_b`` is then a world point).
        local_a, local_b: the anchors in body space.
        axis_a, axis_b: unit axes in body space (hinge, slider, cone).
        length: the rod's length L (distance).
        angle: the cone's half angle θ_max (radians, in (0, π)).
        rest: (4,) the initial relative orientation q₀ = q_a⁻¹ q_b (slider; set by the world).
        name: a label.
    """

    kind: JointKind
    a: int
    b: int
    local_a: tuple[float, float, float] = (0.0, 0.0, 0.0)
    local_b: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis_a: tuple[float, float, float] = (1.0, 0.0, 0.0)
    axis_b: tuple[float, float, float] = (1.0, 0.0, 0.0)
    length: float = 0.0
    angle: float = 0.0
    rest: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    name: str = ""

    def check(self, n: int) -> None:
        """ValueError (one line) naming the joint if it does not fit n bodies."""
        label = f"joint {self.name or self.kind!r}"
        if self.kind not in JOINT_KINDS:
            raise ValueError(
                f"{label}: kind {self.kind!r}: expected one of {', '.join(JOINT_KINDS)}"
            )
        if not 0 <= self.a < n or not -1 <= self.b < n:
            raise ValueError(
                f"{label}: joins bodies {self.a} and {self.b}, but the world has {n} "
                f"(0..{n - 1}; −1 = the fixed world)"
            )
        if self.a == self.b:
            raise ValueError(f"{label}: joins body {self.a} to itself")
        for attr in ("local_a", "local_b", "axis_a", "axis_b"):
            _finite_vector(f"{label}: {attr}", getattr(self, attr))
        for attr in ("axis_a", "axis_b"):
            if abs(float(np.linalg.norm(getattr(self, attr))) - 1.0) > 1e-9:
                raise ValueError(f"{label}: {attr} {getattr(self, attr)} is not a unit vector")
        if self.kind == "distance" and not (math.isfinite(self.length) and self.length > 0):
            raise ValueError(f"{label}: length {self.length} must be finite and > 0")
        if self.kind == "cone" and not (0.0 < self.angle < math.pi):
            raise ValueError(f"{label}: angle {self.angle} must be in (0, π) radians")

    @property
    def limit(self) -> bool:
        """An inequality (C ≤ 0) rather than equalities."""
        return self.kind == "cone"

    def describe(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_description(cls, d: dict[str, Any]) -> Joint:
        try:
            values: dict[str, Any] = {
                k: tuple(v) if isinstance(v, list) else v for k, v in d.items()
            }
            return cls(**values)
        except TypeError as exc:
            raise ValueError(f"joint: malformed description ({exc})") from None


def _v(value: Any) -> tuple[float, float, float]:
    return tuple(float(c) for c in value)  # type: ignore[return-value]


def distance(a: int, b: int, length: float, local_a: Any = (0, 0, 0), local_b: Any = (0, 0, 0),
             name: str = "") -> Joint:  # fmt: skip
    return Joint("distance", a, b, _v(local_a), _v(local_b), length=float(length), name=name)


def point(a: int, b: int, local_a: Any, local_b: Any, name: str = "") -> Joint:
    return Joint("point", a, b, _v(local_a), _v(local_b), name=name)


def hinge(a: int, b: int, local_a: Any, local_b: Any, axis_a: Any, axis_b: Any,
          name: str = "") -> Joint:  # fmt: skip
    return Joint("hinge", a, b, _v(local_a), _v(local_b), _v(axis_a), _v(axis_b), name=name)


def slider(a: int, b: int, local_a: Any, local_b: Any, axis_a: Any, name: str = "") -> Joint:
    return Joint("slider", a, b, _v(local_a), _v(local_b), _v(axis_a), _v(axis_a), name=name)


def cone(a: int, b: int, axis_a: Any, axis_b: Any, angle: float, name: str = "") -> Joint:
    return Joint("cone", a, b, axis_a=_v(axis_a), axis_b=_v(axis_b), angle=float(angle), name=name)


def perpendiculars(e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors t_1, t_2 with (e, t_1, t_2) right-handed and orthonormal."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(e[0]) < 0.6 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(e, helper)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(e, t1)


@dataclass(frozen=True, eq=False)
class Rows:
    """A joint linearized at one pose: ``jac`` (r, 12) over (v_a, ω_a, v_b, ω_b) and the
    position error ``c`` (r,)."""

    jac: np.ndarray
    c: np.ndarray


def _pose(x: np.ndarray, q: np.ndarray, r: np.ndarray, body: int) -> tuple[np.ndarray, ...]:
    """(x, q, R) of a body, or of the fixed world for −1."""
    if body < 0:
        return np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]), np.eye(3)
    return x[body], q[body], r[body]


def linear_row(t: np.ndarray, r_a: np.ndarray, r_b: np.ndarray) -> np.ndarray:
    return np.concatenate([-t, -np.cross(r_a, t), t, np.cross(r_b, t)])


def angular_row(t: np.ndarray) -> np.ndarray:
    return np.concatenate([np.zeros(3), -t, np.zeros(3), t])


def joint_rows(j: Joint, x: np.ndarray, q: np.ndarray, rot: np.ndarray) -> Rows:
    """The joint's rows and error at the pose (x, q, rot = rotation matrices)."""
    xa, qa, ra = _pose(x, q, rot, j.a)
    xb, qb, rb = _pose(x, q, rot, j.b)
    r_a = ra @ np.asarray(j.local_a)
    r_b = rb @ np.asarray(j.local_b)
    d = (xb + r_b) - (xa + r_a)
    eye = np.eye(3)
    if j.kind == "distance":
        length = float(np.linalg.norm(d))
        n = d / length if length > 1e-12 else np.array([1.0, 0.0, 0.0])
        return Rows(linear_row(n, r_a, r_b)[None, :], np.array([length - j.length]))
    point_rows = [linear_row(eye[k], r_a, r_b) for k in range(3)]
    if j.kind == "point":
        return Rows(np.array(point_rows), d.copy())
    ea = ra @ np.asarray(j.axis_a)
    if j.kind == "hinge":
        eb = rb @ np.asarray(j.axis_b)
        t1, t2 = perpendiculars(ea)
        cross = np.cross(ea, eb)
        jac = np.array([*point_rows, angular_row(t1), angular_row(t2)])
        return Rows(jac, np.concatenate([d, [cross @ t1, cross @ t2]]))
    if j.kind == "slider":
        t1, t2 = perpendiculars(ea)
        # Ċ of d·t with t turning with A: d·(ω_a × t) = −ω_a·(d × t): A's lever is r_a + d.
        rows = [linear_row(t, r_a + d, r_b) for t in (t1, t2)]
        q_err = quat_product(
            quat_product(qb[None], _conj(np.asarray(j.rest))[None]), _conj(qa)[None]
        )[0]
        if q_err[0] < 0:
            q_err = -q_err
        rotation = 2.0 * q_err[1:]
        jac = np.array([*[angular_row(eye[k]) for k in range(3)], *rows])
        return Rows(jac, np.concatenate([rotation, [d @ t1, d @ t2]]))
    # cone: the swing angle between the two axes, limited.
    eb = rb @ np.asarray(j.axis_b)
    cross = np.cross(ea, eb)
    s = float(np.linalg.norm(cross))
    theta = math.atan2(s, float(ea @ eb))
    if s < PARALLEL:
        return Rows(np.zeros((1, 12)), np.array([theta - j.angle]))
    return Rows(angular_row(cross / s)[None, :], np.array([theta - j.angle]))


def _conj(q: np.ndarray) -> np.ndarray:
    return np.array([q[0], -q[1], -q[2], -q[3]]) / float(q @ q)


def relative_rest(qa: np.ndarray, qb: np.ndarray) -> tuple[float, float, float, float]:
    """q₀ = q_a⁻¹ q_b, with which a slider's error is zero at the given orientations."""
    r = quat_product(_conj(qa)[None], qb[None])[0]
    return tuple(float(c) for c in r / np.linalg.norm(r))  # type: ignore[return-value]
