"""Rigid bodies under force and torque terms, stepped by any of the six integrators (notes:
"Physics simulation", "Rigid body dynamics").

Shapes (n bodies): x, v, ω (n, 3) float64 world space (m, m/s, rad/s; y up); q (n, 4) the
world_from_body quaternion (w, x, y, z); mass (n,) kg (``math.inf``: static); inertia (n, 3)
the principal moments in body space (kg m²). Every force term returns (F, τ), both (n, 3),
newtons and newton metres about the centre of mass.

The equations of motion, one body:

    x′ = v                     v′ = F / m
    q′ = ½ [0, ω] ⊗ q          ω′ = I_w⁻¹ (τ − ω × I_w ω),   I_w = R I_body Rᵀ, R = R(q/|q|)

(ω × I_w ω is the gyroscopic term: without torque the angular momentum L = I_w ω is
constant in world space while ω wanders, the tennis-racket tumble of the world ``tumble``.)

The state splits into a *position part* (x, q) whose rate needs the velocities, and a
*velocity part* (v, ω) whose rate is the forces. One step of each method on y = (x, q, v, ω),
f(y) = (v, ½ω⊗q, F/m, α) (the particle formulas of ``integrators``, applied to the pair):

    euler              y₁ = y₀ + h f(y₀)
    euler_cromer       (v, ω)₁ = (v, ω)₀ + h (a, α)(y₀); (x, q)₁ moved by the *new* velocities
    euler_richardson   y½ = y₀ + ½ h f(y₀); y₁ = y₀ + h f(y½)
    rk4                k1..k4 on f, weights 1/6, 2/6, 2/6, 1/6
    verlet             kick-drift-kick: (v, ω)½ = (v, ω)₀ + ½ h (a, α)₀, (x, q)₁ moved by
                       (v, ω)½, (a, α)₁ at (x, q)₁ with the predicted velocities (v, ω)₀ +
                       h (a, α)₀, (v, ω)₁ = (v, ω)½ + ½ h (a, α)₁; for a particle this is
                       exactly the velocity Verlet of ``integrators``
    stormer            drift-kick-drift (position Verlet in its one-step form): (x, q)½
                       moved ½ h by (v, ω)₀, (v, ω)₁ = (v, ω)₀ + h (a, α)(y½), then (x, q)₁
                       moved ½ h more by (v, ω)₁

Evaluations of the force sum per step: 1, 1, 2, 4, 2, 1 (the world re-evaluates a₀ every
step: impulses change v between steps, so Verlet's last a₁ is not the next a₀).

The quaternion is integrated as four numbers, so |q| drifts from 1 (by ~½ h² |ω|² per
Euler step). ``renormalize`` divides it out after every step; without it the drift is
measured (``norm_q`` of the trace's ``bodies`` table) and R is taken of q/|q|.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any, Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.physics.integrators import METHODS, Method

ShapeKind = Literal["box", "sphere", "point"]
SHAPES: tuple[str, ...] = ("box", "sphere", "point")

#: Calls of the force sum per rigid step (module docstring).
RIGID_EVALUATIONS: dict[Method, int] = {
    "euler": 1,
    "euler_cromer": 1,
    "euler_richardson": 2,
    "rk4": 4,
    "verlet": 2,
    "stormer": 1,
}

#: The name of each intermediate stage a method evaluates the forces at, in order.
STAGE_NAMES: dict[Method, tuple[str, ...]] = {
    "euler": ("a0",),
    "euler_cromer": ("a0",),
    "euler_richardson": ("a0", "a_half"),
    "rk4": ("k1", "k2", "k3", "k4"),
    "verlet": ("a0", "a1"),
    "stormer": ("a_half",),
}


def _finite_vector(name: str, value: ArrayLike, n: int = 3) -> Any:
    """``value`` as a tuple of n finite floats, or ValueError naming ``name``."""
    try:
        arr = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected {n} numbers, got {value!r}") from None
    if arr.shape != (n,) or not np.isfinite(arr).all():
        raise ValueError(f"{name}: expected {n} finite numbers, got {value!r}")
    return tuple(float(c) for c in arr)


@dataclass(frozen=True)
class RigidBody:
    """One body and its initial state (build with ``box``, ``sphere``, ``particle``).

    Attributes:
        name: a label (unique in a world).
        mass: kg, > 0; ``math.inf`` for a static body (no force moves it).
        inertia: (3,) principal moments in body space, kg m² (> 0 unless static or a point).
        shape: "box" (half_extents), "sphere" (radius) or "point" (drawn as a small sphere;
            its inertia is that of a tiny sphere, so joints at its centre work).
        size: (3,) half extents of a box; (r, r, r) for a sphere or point.
        position, orientation, velocity, omega: the initial state.
    """

    name: str
    mass: float
    inertia: tuple[float, float, float]
    shape: ShapeKind = "box"
    size: tuple[float, float, float] = (0.5, 0.5, 0.5)
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    omega: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        label = f"body {self.name!r}"
        try:
            mass = float(self.mass)
        except (TypeError, ValueError):
            raise ValueError(f"{label}: mass {self.mass!r}: expected a number") from None
        if math.isnan(mass) or mass <= 0.0:
            raise ValueError(f"{label}: mass {self.mass} must be > 0 (math.inf: static)")
        if self.shape not in SHAPES:
            raise ValueError(f"{label}: shape {self.shape!r}: expected one of {', '.join(SHAPES)}")
        object.__setattr__(self, "mass", mass)
        for attr, n in (("inertia", 3), ("size", 3), ("position", 3), ("orientation", 4),
                        ("velocity", 3), ("omega", 3)):  # fmt: skip
            object.__setattr__(
                self, attr, _finite_vector(f"{label}: {attr}", getattr(self, attr), n)
            )
        if math.isfinite(mass) and min(self.inertia) <= 0.0:
            raise ValueError(f"{label}: inertia {self.inertia} must be > 0 on every axis")
        q = np.asarray(self.orientation)
        if abs(float(np.linalg.norm(q)) - 1.0) > 1e-9:
            raise ValueError(f"{label}: orientation {self.orientation} is not a unit quaternion")

    @property
    def static(self) -> bool:
        return math.isinf(self.mass)

    def describe(self) -> dict[str, Any]:
        """JSON-ready; ``RigidBody(**d)`` rebuilds it exactly."""
        return asdict(self)


def box(name: str, mass: float, half_extents: ArrayLike, position: ArrayLike = (0, 0, 0),
        **state: Any) -> RigidBody:  # fmt: skip
    """A solid box, I = (m/3) diag(h_y² + h_z², h_x² + h_z², h_x² + h_y²) (half edges h)."""
    hx, hy, hz = _finite_vector(f"body {name!r}: half_extents", half_extents)
    m = float(mass)
    inertia = (1.0, 1.0, 1.0) if not math.isfinite(m) or m <= 0 else (
        m / 3.0 * (hy * hy + hz * hz), m / 3.0 * (hx * hx + hz * hz), m / 3.0 * (hx * hx + hy * hy)
    )  # fmt: skip
    return RigidBody(name, m, inertia, "box", (hx, hy, hz),
                     _finite_vector(f"body {name!r}: position", position), **state)  # fmt: skip


def sphere(name: str, mass: float, radius: float, position: ArrayLike = (0, 0, 0),
           shape: ShapeKind = "sphere", **state: Any) -> RigidBody:  # fmt: skip
    """A solid sphere, I = (2/5) m r²."""
    m, r = float(mass), float(radius)
    if not (math.isfinite(r) and r > 0):
        raise ValueError(f"body {name!r}: radius {radius} must be finite and > 0")
    i = 0.4 * m * r * r if math.isfinite(m) and m > 0 else 1.0
    return RigidBody(name, m, (i, i, i), shape, (r, r, r),
                     _finite_vector(f"body {name!r}: position", position), **state)  # fmt: skip


def particle(name: str, mass: float, position: ArrayLike, radius: float = 0.05,
             **state: Any) -> RigidBody:  # fmt: skip
    """A point mass (drawn as a sphere of ``radius``; its spin is that of that sphere)."""
    return sphere(name, mass, radius, position, shape="point", **state)


# --- Quaternions, vectorized ------------------------------------------------------------------


def quat_product(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """(n, 4) p ⊗ q (Hamilton product, w first)."""
    pw, px, py, pz = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
    qw, qx, qy, qz = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    ], axis=1)  # fmt: skip


def rotation_matrices(q: np.ndarray) -> np.ndarray:
    """(n, 3, 3) world_from_body R of q/|q| (a drifted q still gives a rotation)."""
    u = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = u[:, 0], u[:, 1], u[:, 2], u[:, 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1),
    ], axis=1)  # fmt: skip


def quat_rate(q: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """(n, 4) q′ = ½ [0, ω] ⊗ q (ω in world space)."""
    spin = np.concatenate([np.zeros((len(q), 1)), omega], axis=1)
    return 0.5 * quat_product(spin, q)


# --- Force terms -----------------------------------------------------------------------------


class BodyForce(Protocol):
    """One term of the force and torque sum of a rigid world."""

    @property
    def name(self) -> str:
        """The term's label (the trace's ``meta["term_names"]``)."""
        ...

    def check(self, names: Sequence[str]) -> None:
        """ValueError (one line) if the term does not fit the world's bodies."""

    def wrench(self, s: BodyState, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(F, τ), each (n, 3), on every body (N, N m about its centre of mass)."""
        ...

    def potential(self, s: BodyState) -> float:
        """The term's potential energy (J); 0 for a dissipative term."""
        ...

    def describe(self) -> dict[str, Any]:
        """JSON-ready, with ``"kind"``; ``force_from_description`` rebuilds it."""
        ...


@dataclass(frozen=True, eq=False)
class BodyState:
    """A state of the world's bodies (arrays are not copied)."""

    x: np.ndarray
    q: np.ndarray
    v: np.ndarray
    w: np.ndarray
    mass: np.ndarray
    inv_mass: np.ndarray

    def rotations(self) -> np.ndarray:
        return rotation_matrices(self.q)

    def point(self, body: np.ndarray, local: np.ndarray) -> np.ndarray:
        """(m, 3) the world positions of body-space points ``local`` of bodies ``body``."""
        return self.x[body] + np.einsum("mij,mj->mi", self.rotations()[body], local)


@dataclass(frozen=True)
class UniformGravity:
    """F_i = m_i g on every dynamic body, U = −Σ m_i g·x_i."""

    g: tuple[float, float, float] = (0.0, -9.81, 0.0)
    name: str = "gravity"

    def check(self, names: Sequence[str]) -> None:
        _finite_vector("gravity: g", self.g)

    def wrench(self, s: BodyState, t: float) -> tuple[np.ndarray, np.ndarray]:
        f = np.where((s.inv_mass > 0)[:, None], s.mass[:, None] * np.asarray(self.g), 0.0)
        return f, np.zeros_like(f)

    def potential(self, s: BodyState) -> float:
        dyn = s.inv_mass > 0
        return -float(np.sum(s.mass[dyn] * (s.x[dyn] @ np.asarray(self.g))))

    def describe(self) -> dict[str, Any]:
        return {"kind": "gravity", "g": list(self.g), "name": self.name}


@dataclass(frozen=True)
class Drag:
    """Linear drag on both motions: F = −k v, τ = −k_angular ω (kg/s, kg m²/s). P ≤ 0."""

    k: float
    k_angular: float = 0.0
    name: str = "drag"

    def check(self, names: Sequence[str]) -> None:
        for label, value in (("k", self.k), ("k_angular", self.k_angular)):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"drag: {label} {value} must be finite and >= 0")

    def wrench(self, s: BodyState, t: float) -> tuple[np.ndarray, np.ndarray]:
        dyn = (s.inv_mass > 0)[:, None]
        return np.where(dyn, -self.k * s.v, 0.0), np.where(dyn, -self.k_angular * s.w, 0.0)

    def potential(self, s: BodyState) -> float:
        return 0.0

    def describe(self) -> dict[str, Any]:
        return {"kind": "drag", "k": self.k, "k_angular": self.k_angular, "name": self.name}


@dataclass(frozen=True)
class Torque:
    """A constant applied torque τ (N m, world space) on one body; no force."""

    body: int
    torque: tuple[float, float, float]
    name: str = "torque"

    def check(self, names: Sequence[str]) -> None:
        _finite_vector("torque: torque", self.torque)
        if not 0 <= self.body < len(names):
            raise ValueError(f"torque: body {self.body} does not exist (0..{len(names) - 1})")

    def wrench(self, s: BodyState, t: float) -> tuple[np.ndarray, np.ndarray]:
        tau = np.zeros_like(s.x)
        if s.inv_mass[self.body] > 0:
            tau[self.body] = self.torque
        return np.zeros_like(s.x), tau

    def potential(self, s: BodyState) -> float:
        return 0.0

    def describe(self) -> dict[str, Any]:
        return {"kind": "torque", "body": self.body, "torque": list(self.torque), "name": self.name}


@dataclass(frozen=True, eq=False)
class Springs:
    """m damped Hooke springs, each between a point of body a and a point of body b or a
    fixed world point (b = −1): d = p_a − p_b, n = d/|d|, pull T = k (|d| − L) +
    c (ṗ_a − ṗ_b)·n; F = −T n at p_a and +T n at p_b, with their torques r × F.
    U = Σ ½ k (|d| − L)². The pair of forces sums to zero: momentum is conserved.

    Attributes (build with ``Springs.of``):
        a, b: (m,) body indices (b = −1: ``anchor`` is the fixed end, world space).
        rest_length: (m,) L > 0 (a spring of length 0 has no direction at rest).
        stiffness, damping: (m,) k ≥ 0 (N/m), c ≥ 0 (N s/m).
        local_a, local_b: (m, 3) body-space attachment points (local_b unused if b = −1).
        anchor: (m, 3) the fixed ends.
    """

    a: np.ndarray
    b: np.ndarray
    rest_length: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    local_a: np.ndarray
    local_b: np.ndarray
    anchor: np.ndarray
    name: str = "springs"

    @classmethod
    def of(cls, ends: ArrayLike, rest_length: ArrayLike, stiffness: ArrayLike,
           damping: ArrayLike = 0.0, local_a: ArrayLike = 0.0, local_b: ArrayLike = 0.0,
           anchor: ArrayLike = 0.0, name: str = "springs") -> Springs:  # fmt: skip
        """Springs from (a, b) pairs; scalars broadcast to every spring.

        Raises:
            ValueError (one line) naming the spring: L ≤ 0 (a zero-length spring), k < 0,
            c < 0, a non-finite value.
        """
        pairs = np.asarray(ends, dtype=np.int64).reshape(-1, 2)
        m = len(pairs)

        def column(label: str, value: ArrayLike, shape: tuple[int, ...]) -> np.ndarray:
            try:
                arr = np.broadcast_to(np.asarray(value, dtype=np.float64), shape).copy()
            except (TypeError, ValueError):
                raise ValueError(
                    f"{name}: {label}: expected one value or one per spring ({m}), got {value!r}"
                ) from None
            if not np.isfinite(arr).all():
                i = int(np.argmax(~np.isfinite(arr.reshape(m, -1)).all(axis=1)))
                raise ValueError(f"{name}: spring {i}: {label} must be finite")
            return arr

        rest = column("rest length", rest_length, (m,))
        k, c = column("stiffness", stiffness, (m,)), column("damping", damping, (m,))
        if (rest <= 0).any():
            i = int(np.argmax(rest <= 0))
            raise ValueError(f"{name}: spring {i} has rest length {rest[i]}: must be > 0")
        for label, arr in (("stiffness", k), ("damping", c)):
            if (arr < 0).any():
                i = int(np.argmax(arr < 0))
                raise ValueError(f"{name}: spring {i} has {label} {arr[i]}: must be >= 0")
        return cls(pairs[:, 0].copy(), pairs[:, 1].copy(), rest, k, c,
                   column("local_a", local_a, (m, 3)), column("local_b", local_b, (m, 3)),
                   column("anchor", anchor, (m, 3)), name)  # fmt: skip

    def check(self, names: Sequence[str]) -> None:
        n = len(names)
        bad = (self.a < 0) | (self.a >= n) | (self.b < -1) | (self.b >= n)
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(
                f"{self.name}: spring {i} joins bodies {self.a[i]} and {self.b[i]}, but the "
                f"world has {n} (0..{n - 1}; −1 = a fixed anchor)"
            )
        same = self.a == self.b
        if same.any():
            raise ValueError(f"{self.name}: spring {int(np.argmax(same))} joins a body to itself")

    def ends(self, s: BodyState) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                          np.ndarray, np.ndarray]:  # fmt: skip
        """(p_a, p_b, ṗ_a, ṗ_b, r_a, r_b) per spring, world space."""
        rot = s.rotations()
        fixed = (self.b < 0)[:, None]
        b = np.where(self.b < 0, 0, self.b)
        r_a = np.einsum("mij,mj->mi", rot[self.a], self.local_a)
        r_b = np.where(fixed, 0.0, np.einsum("mij,mj->mi", rot[b], self.local_b))
        p_a = s.x[self.a] + r_a
        u_a = s.v[self.a] + np.cross(s.w[self.a], r_a)
        p_b = np.where(fixed, self.anchor, s.x[b] + r_b)
        u_b = np.where(fixed, 0.0, s.v[b] + np.cross(s.w[b], r_b))
        return p_a, p_b, u_a, u_b, r_a, r_b

    def tension(self, s: BodyState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(pull T (m,), n (m, 3), |d| (m,))."""
        p_a, p_b, u_a, u_b, _, _ = self.ends(s)
        d = p_a - p_b
        length = np.linalg.norm(d, axis=1)
        tiny = length < 1e-12
        n = np.where(tiny[:, None], [1.0, 0.0, 0.0], d / np.where(tiny, 1.0, length)[:, None])
        rate = np.einsum("mi,mi->m", u_a - u_b, n)
        return self.stiffness * (length - self.rest_length) + self.damping * rate, n, length

    def wrench(self, s: BodyState, t: float) -> tuple[np.ndarray, np.ndarray]:
        _, _, _, _, r_a, r_b = self.ends(s)
        pull, n, _ = self.tension(s)
        f_a = -pull[:, None] * n
        f, tau = np.zeros_like(s.x), np.zeros_like(s.x)
        np.add.at(f, self.a, f_a)
        np.add.at(tau, self.a, np.cross(r_a, f_a))
        tied = self.b >= 0
        np.add.at(f, self.b[tied], -f_a[tied])  # Newton's third law
        np.add.at(tau, self.b[tied], np.cross(r_b[tied], -f_a[tied]))
        static = (s.inv_mass == 0)[:, None]
        return np.where(static, 0.0, f), np.where(static, 0.0, tau)

    def potential(self, s: BodyState) -> float:
        _, _, length = self.tension(s)
        return float(np.sum(0.5 * self.stiffness * (length - self.rest_length) ** 2))

    def describe(self) -> dict[str, Any]:
        return {
            "kind": "springs", "name": self.name, "ends": np.stack([self.a, self.b], 1).tolist(),
            "rest_length": self.rest_length.tolist(), "stiffness": self.stiffness.tolist(),
            "damping": self.damping.tolist(), "local_a": self.local_a.tolist(),
            "local_b": self.local_b.tolist(), "anchor": self.anchor.tolist(),
        }  # fmt: skip


def force_from_description(d: dict[str, Any]) -> BodyForce:
    """The force term ``describe()`` wrote; ValueError if malformed."""
    d = dict(d)
    kind = d.pop("kind", None)
    try:
        if kind == "gravity":
            return UniformGravity(tuple(d["g"]), d.get("name", "gravity"))
        if kind == "drag":
            return Drag(**d)
        if kind == "torque":
            return Torque(int(d["body"]), tuple(d["torque"]), d.get("name", "torque"))
        if kind == "springs":
            ends = d.pop("ends")
            return Springs.of(ends if ends else np.zeros((0, 2)), **d)
    except (KeyError, TypeError) as exc:
        raise ValueError(f"force term {kind!r}: malformed ({exc})") from None

    raise ValueError(
        f"force term: unknown kind {kind!r} (expected gravity, drag, torque or springs)"
    )


# --- Evaluating and stepping ------------------------------------------------------------------


#: One recorded force evaluation: the state, each term's (F, τ), and (a, α).
Evaluation = tuple[BodyState, list[tuple[np.ndarray, np.ndarray]], np.ndarray, np.ndarray]


@dataclass
class Dynamics:
    """The bodies' constants and force terms: what the rate f(y) needs.

    Attributes:
        mass, inv_mass: (n,) (inv_mass 0 for static bodies).
        inertia, inv_inertia: (n, 3) principal moments and their inverses (0 if static).
        terms: the force terms.
        evaluations: calls of ``wrench_sum`` so far.
        record: when not None, every evaluation appends (stage state, per-term wrenches).
    """

    mass: np.ndarray
    inv_mass: np.ndarray
    inertia: np.ndarray
    inv_inertia: np.ndarray
    terms: tuple[BodyForce, ...]
    evaluations: int = 0
    record: list[Evaluation] | None = field(default=None)

    def state(self, x: np.ndarray, q: np.ndarray, v: np.ndarray, w: np.ndarray) -> BodyState:
        return BodyState(x, q, v, w, self.mass, self.inv_mass)

    def inv_inertia_world(self, q: np.ndarray) -> np.ndarray:
        """(n, 3, 3) I_w⁻¹ = R diag(1/I) Rᵀ (zeros for static bodies)."""
        r = rotation_matrices(q)
        return np.einsum("nij,nj,nkj->nik", r, self.inv_inertia, r)

    def inertia_world(self, q: np.ndarray) -> np.ndarray:
        r = rotation_matrices(q)
        return np.einsum("nij,nj,nkj->nik", r, self.inertia, r)

    def accelerations(self, x: np.ndarray, q: np.ndarray, v: np.ndarray, w: np.ndarray,
                      t: float) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
        """(a, α): a = ΣF/m, α = I_w⁻¹ (Στ − ω × I_w ω); zero for static bodies."""
        self.evaluations += 1
        s = self.state(x, q, v, w)
        parts = [term.wrench(s, t) for term in self.terms]
        force = sum((p[0] for p in parts), np.zeros_like(x))
        torque = sum((p[1] for p in parts), np.zeros_like(x))
        r = rotation_matrices(q)
        i_w = np.einsum("nij,nj,nkj->nik", r, self.inertia, r)
        i_inv = np.einsum("nij,nj,nkj->nik", r, self.inv_inertia, r)
        gyro = np.cross(w, np.einsum("nij,nj->ni", i_w, w))
        alpha = np.einsum("nij,nj->ni", i_inv, torque - gyro)
        a = force * self.inv_mass[:, None]
        if self.record is not None:
            self.record.append((s, parts, a, alpha))
        return a, alpha


Step = Callable[[Dynamics, np.ndarray, np.ndarray, np.ndarray, np.ndarray, float, float],
                tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]  # fmt: skip


def rigid_step(method: Method, dyn: Dynamics, x: np.ndarray, q: np.ndarray, v: np.ndarray,
               w: np.ndarray, t: float, h: float
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """One step of ``method`` (module docstring) from (x, q, v, ω) at t; the new state."""
    f = dyn.accelerations
    if method == "euler":
        a, al = f(x, q, v, w, t)
        return x + h * v, q + h * quat_rate(q, w), v + h * a, w + h * al
    if method == "euler_cromer":
        a, al = f(x, q, v, w, t)
        v1, w1 = v + h * a, w + h * al
        return x + h * v1, q + h * quat_rate(q, w1), v1, w1
    if method == "euler_richardson":
        a, al = f(x, q, v, w, t)
        xm, qm = x + 0.5 * h * v, q + 0.5 * h * quat_rate(q, w)
        vm, wm = v + 0.5 * h * a, w + 0.5 * h * al
        am, alm = f(xm, qm, vm, wm, t + 0.5 * h)
        return x + h * vm, q + h * quat_rate(qm, wm), v + h * am, w + h * alm
    if method == "rk4":
        k1 = (v, quat_rate(q, w), *f(x, q, v, w, t))
        y2 = (x + 0.5 * h * k1[0], q + 0.5 * h * k1[1], v + 0.5 * h * k1[2], w + 0.5 * h * k1[3])
        k2 = (y2[2], quat_rate(y2[1], y2[3]), *f(*y2, t + 0.5 * h))
        y3 = (x + 0.5 * h * k2[0], q + 0.5 * h * k2[1], v + 0.5 * h * k2[2], w + 0.5 * h * k2[3])
        k3 = (y3[2], quat_rate(y3[1], y3[3]), *f(*y3, t + 0.5 * h))
        y4 = (x + h * k3[0], q + h * k3[1], v + h * k3[2], w + h * k3[3])
        k4 = (y4[2], quat_rate(y4[1], y4[3]), *f(*y4, t + h))
        y0 = (x, q, v, w)
        return tuple(
            y0[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(4)
        )
    if method == "verlet":
        a, al = f(x, q, v, w, t)
        vh, wh = v + 0.5 * h * a, w + 0.5 * h * al
        x1, q1 = x + h * vh, q + h * quat_rate(q, wh)
        a1, al1 = f(x1, q1, v + h * a, w + h * al, t + h)
        return x1, q1, vh + 0.5 * h * a1, wh + 0.5 * h * al1
    if method == "stormer":
        xm, qm = x + 0.5 * h * v, q + 0.5 * h * quat_rate(q, w)
        am, alm = f(xm, qm, v, w, t + 0.5 * h)
        v1, w1 = v + h * am, w + h * alm
        return xm + 0.5 * h * v1, qm + 0.5 * h * quat_rate(qm, w1), v1, w1
    raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
