"""Forces as composable terms of a particle system (notes: "Forces in Physic simulation").

Shapes (n particles, m springs): x, v (n, 3) float64, metres and m/s, world space (y up);
mass (n,) kg; every term's force (n, 3) newtons.

    Gravity(g)                    F_i = m_i g                        U = −Σ m_i g·x_i
    LinearDrag(k)                 F_i = −k v_i   (the notes' F_vis = μ_vis v)      U = 0
    QuadraticDrag(k)              F_i = −k |v_i| v_i                             U = 0
    Springs(a, b, L, k, c)        Hooke with damping along the spring, d = x_a − x_b,
                                  n = d/|d|: F_a = −(k (|d| − L) + c (v_a − v_b)·n) n,
                                  F_b = −F_a; b = −1 ties a to a fixed anchor point instead
                                  U = Σ ½ k (|d| − L)²

A ``ParticleSystem`` sums its terms: ``accel(x, v, t) = Σ F / m`` is what ``integrate``
takes. Every term also reports its potential energy and its power Σ F·v, so a trace can show
where energy goes: the drags and a spring's damping have P ≤ 0 (they only take energy), and
a spring's internal pair of forces sums to zero (momentum is conserved).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.physics.integrators import Method, Trajectory, integrate
from rtgp_lab.physics.tolerances import TOLERANCES

#: The body index of a spring end fixed to its anchor point.
ANCHOR = -1


class ForceTerm(Protocol):
    """One term of the force sum."""

    name: str

    def check(self, n: int) -> None:
        """Raise ValueError (one line) if the term does not fit a system of n particles."""

    def force(self, x: np.ndarray, v: np.ndarray, t: float, mass: np.ndarray) -> np.ndarray:
        """(n, 3) the force on every particle (N)."""
        ...

    def potential(self, x: np.ndarray, mass: np.ndarray) -> float:
        """The term's potential energy (J); 0 for a dissipative term."""
        ...


def _finite(name: str, value: float, minimum: float = 0.0, strict: bool = False) -> float:
    value = float(value)
    if not math.isfinite(value) or value < minimum or (strict and value == minimum):
        bound = ">" if strict else ">="
        raise ValueError(f"{name}: must be finite and {bound} {minimum}, got {value}")
    return value


@dataclass(frozen=True)
class Gravity:
    """F_i = m_i g, U = −Σ m_i g·x_i; g (3,) m/s² (default (0, −9.81, 0), y up)."""

    g: tuple[float, float, float] = (0.0, -9.81, 0.0)
    name: str = "gravity"

    def check(self, n: int) -> None:
        if len(self.g) != 3 or not all(math.isfinite(c) for c in self.g):
            raise ValueError(f"gravity: g must be 3 finite numbers, got {self.g}")

    def force(self, x: np.ndarray, v: np.ndarray, t: float, mass: np.ndarray) -> np.ndarray:
        return mass[:, None] * np.asarray(self.g)

    def potential(self, x: np.ndarray, mass: np.ndarray) -> float:
        return -float(np.sum(mass * (x @ np.asarray(self.g))))


@dataclass(frozen=True)
class LinearDrag:
    """Viscous drag F_i = −k v_i (k in kg/s), the notes' F_vis = μ_vis v against the motion."""

    k: float
    name: str = "linear drag"

    def check(self, n: int) -> None:
        _finite("linear drag: k", self.k)

    def force(self, x: np.ndarray, v: np.ndarray, t: float, mass: np.ndarray) -> np.ndarray:
        return -self.k * v

    def potential(self, x: np.ndarray, mass: np.ndarray) -> float:
        return 0.0


@dataclass(frozen=True)
class QuadraticDrag:
    """Fluid drag at high Reynolds number, F_i = −k |v_i| v_i (k in kg/m: ½ ρ C_d A)."""

    k: float
    name: str = "quadratic drag"

    def check(self, n: int) -> None:
        _finite("quadratic drag: k", self.k)

    def force(self, x: np.ndarray, v: np.ndarray, t: float, mass: np.ndarray) -> np.ndarray:
        return -self.k * np.linalg.norm(v, axis=1, keepdims=True) * v

    def potential(self, x: np.ndarray, mass: np.ndarray) -> float:
        return 0.0


@dataclass(frozen=True, eq=False)
class Springs:
    """m damped Hooke springs, between two particles or from a particle to an anchor.

    Attributes:
        body_a: (m,) int, the first end's particle.
        body_b: (m,) int, the second end's particle, or ``ANCHOR`` (−1) for a fixed point.
        rest_length: (m,) L > 0 (metres; a spring of length 0 has no direction at rest).
        stiffness: (m,) k ≥ 0 (N/m).
        damping: (m,) c ≥ 0 (N s/m), along the spring only.
        anchor: (m, 3) the fixed end of anchored springs (ignored where body_b ≥ 0).
    """

    body_a: np.ndarray
    body_b: np.ndarray
    rest_length: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    anchor: np.ndarray
    name: str = "springs"

    @classmethod
    def of(cls, ends: Sequence[tuple[int, int]], rest_length: ArrayLike, stiffness: ArrayLike,
           damping: ArrayLike = 0.0, anchor: ArrayLike | None = None,
           name: str = "springs") -> Springs:  # fmt: skip
        """Springs from (a, b) pairs; scalars broadcast to every spring.

        Raises:
            ValueError (one line): wrong shapes, L ≤ 0, k < 0, c < 0, a spring from a
            particle to itself.
        """
        pairs = np.asarray(ends, dtype=np.int64).reshape(-1, 2)
        m = len(pairs)

        def column(label: str, value: ArrayLike) -> np.ndarray:
            arr = np.broadcast_to(np.asarray(value, dtype=np.float64), (m,)).copy()
            if not np.isfinite(arr).all():
                raise ValueError(f"{name}: {label} must be finite")
            return arr

        rest = column("rest_length", rest_length)
        k, c = column("stiffness", stiffness), column("damping", damping)
        fixed = np.zeros((m, 3)) if anchor is None else np.asarray(anchor, dtype=np.float64)
        fixed = np.broadcast_to(fixed, (m, 3)).copy()
        if (rest <= 0).any():
            i = int(np.argmax(rest <= 0))
            raise ValueError(f"{name}: spring {i} has rest length {rest[i]}: must be > 0")
        if (k < 0).any() or (c < 0).any():
            raise ValueError(f"{name}: stiffness and damping must be >= 0")
        same = pairs[:, 0] == pairs[:, 1]
        if same.any():
            raise ValueError(f"{name}: spring {int(np.argmax(same))} joins a particle to itself")
        if not np.isfinite(fixed).all():
            raise ValueError(f"{name}: anchor must be finite")
        return cls(pairs[:, 0].copy(), pairs[:, 1].copy(), rest, k, c, fixed, name)

    def check(self, n: int) -> None:
        a, b = self.body_a, self.body_b
        bad = (a < 0) | (a >= n) | (b < ANCHOR) | (b >= n)
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(
                f"{self.name}: spring {i} joins particles {a[i]} and {b[i]}, "
                f"but there are {n} (0..{n - 1}; −1 = anchor)"
            )

    def _geometry(self, x: np.ndarray, v: np.ndarray | None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
        """Per spring: d = x_a − x_b, its length, unit direction n and rate (v_a − v_b)·n."""
        anchored = self.body_b == ANCHOR
        xb = np.where(anchored[:, None], self.anchor, x[self.body_b])
        d = x[self.body_a] - xb
        length = np.linalg.norm(d, axis=1)
        # Coincident ends: no direction; act along +x (TOLERANCES.zero_length).
        tiny = length < TOLERANCES.zero_length
        n = np.where(tiny[:, None], [1.0, 0.0, 0.0], d / np.where(tiny, 1.0, length)[:, None])
        rate = np.zeros(len(d))
        if v is not None:
            vb = np.where(anchored[:, None], 0.0, v[self.body_b])
            rate = np.einsum("ij,ij->i", v[self.body_a] - vb, n)
        return d, length, n, rate

    def tension(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """(m,) k (|d| − L) + c (v_a − v_b)·n: the pull (N) each spring exerts (> 0 when
        stretched or opening)."""
        _, length, _, rate = self._geometry(x, v)
        return self.stiffness * (length - self.rest_length) + self.damping * rate

    def force(self, x: np.ndarray, v: np.ndarray, t: float, mass: np.ndarray) -> np.ndarray:
        _, length, n, rate = self._geometry(x, v)
        pull = self.stiffness * (length - self.rest_length) + self.damping * rate
        f_a = -pull[:, None] * n
        out = np.zeros_like(x)
        np.add.at(out, self.body_a, f_a)
        tied = self.body_b != ANCHOR
        np.add.at(out, self.body_b[tied], -f_a[tied])  # Newton's third law
        return out

    def potential(self, x: np.ndarray, mass: np.ndarray) -> float:
        _, length, _, _ = self._geometry(x, None)
        return float(np.sum(0.5 * self.stiffness * (length - self.rest_length) ** 2))


@dataclass(frozen=True, eq=False)
class ParticleSystem:
    """Point masses (3 degrees of freedom each) under a sum of force terms.

    Attributes:
        mass: (n,) kg, finite and > 0.
        terms: the force terms, summed in order.
    """

    mass: np.ndarray
    terms: tuple[ForceTerm, ...] = field(default=())

    def __post_init__(self) -> None:
        mass = np.asarray(self.mass, dtype=np.float64).reshape(-1)
        bad = ~np.isfinite(mass) | (mass <= 0)
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(f"mass: particle {i} has mass {mass[i]}: must be finite and > 0")
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "terms", tuple(self.terms))
        for term in self.terms:
            term.check(len(mass))

    @property
    def n(self) -> int:
        return len(self.mass)

    def check_state(self, x: ArrayLike, v: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """x, v as (n, 3) float64; ValueError naming the argument if not."""
        out = []
        for label, value in (("x", x), ("v", v)):
            arr = np.asarray(value, dtype=np.float64)
            if arr.shape != (self.n, 3):
                raise ValueError(f"{label}: expected shape ({self.n}, 3), got {arr.shape}")
            if not np.isfinite(arr).all():
                raise ValueError(f"{label}: must be finite (no NaN or infinity)")
            out.append(arr)
        return out[0], out[1]

    def names(self) -> list[str]:
        """The terms' names, a repeated one numbered (" 2", " 3", ...)."""
        out: list[str] = []
        for term in self.terms:
            name, k = term.name, 2
            while name in out:
                name, k = f"{term.name} {k}", k + 1
            out.append(name)
        return out

    def forces(self, x: np.ndarray, v: np.ndarray, t: float = 0.0) -> dict[str, np.ndarray]:
        """Each term's (n, 3) force by name (``names``)."""
        return {
            name: term.force(x, v, t, self.mass)
            for name, term in zip(self.names(), self.terms, strict=True)
        }

    def accel(self, x: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        """(n, 3) a = Σ F / m: the function ``integrate`` takes."""
        total = np.zeros_like(x)
        for term in self.terms:
            total += term.force(x, v, t, self.mass)
        return total / self.mass[:, None]

    def kinetic_energy(self, v: np.ndarray) -> float:
        """Σ ½ m |v|² (J)."""
        return 0.5 * float(np.sum(self.mass * np.sum(v * v, axis=1)))

    def potential_energies(self, x: np.ndarray) -> dict[str, float]:
        """Each term's potential energy (J) by name (the drags' are 0)."""
        return {
            name: term.potential(x, self.mass)
            for name, term in zip(self.names(), self.terms, strict=True)
        }

    def energy(self, x: np.ndarray, v: np.ndarray) -> float:
        """Kinetic plus every potential (J)."""
        return self.kinetic_energy(v) + sum(self.potential_energies(x).values())

    def momentum(self, v: np.ndarray) -> np.ndarray:
        """(3,) Σ m v (kg m/s)."""
        return np.sum(self.mass[:, None] * v, axis=0)

    def power(self, x: np.ndarray, v: np.ndarray, t: float = 0.0) -> dict[str, float]:
        """Each term's Σ_i F_i·v_i (W): the rate it puts energy in (< 0: takes it out)."""
        return {name: float(np.sum(f * v)) for name, f in self.forces(x, v, t).items()}

    def integrate(self, x0: ArrayLike, v0: ArrayLike, h: float, steps: int,
                  method: Method) -> Trajectory:  # fmt: skip
        """``integrate(self.accel, x0, v0, h, steps, method)``, x0 and v0 checked (n, 3)."""
        x, v = self.check_state(x0, v0)
        return integrate(self.accel, x, v, h, steps, method)
