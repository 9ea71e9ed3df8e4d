"""Collision response: impulses with restitution, rotation, positional correction (notes:
"Collision Response", "Example-1 Collision of 2 objects").

Shapes (n bodies, c contact points):
    body state: position, velocity, omega (n, 3) world space; inv_mass (n,);
        inv_inertia (n, 3, 3) world-space I⁻¹ = R I_body⁻¹ Rᵀ (zeros for static bodies).
    contacts: body_a, body_b (c,) int64; point, normal (c, 3) world space, the normal unit
        and from A to B; depth (c,) metres; restitution (c,) in [0, 1].

At a contact point p with r_a = p − x_a, r_b = p − x_b, the relative normal velocity is

    v_n = ((v_b + ω_b × r_b) − (v_a + ω_a × r_a)) · n        (< 0: approaching)

and the impulse j n (on B; −j n on A) that makes the normal velocity −e v_n is the notes'
formula with the rotational terms of a rigid body:

    j = −(1 + e) v_n / (1/m_a + 1/m_b + n · [(I_a⁻¹ (r_a × n)) × r_a + (I_b⁻¹ (r_b × n)) × r_b])

    v_a ← v_a − j n / m_a,   ω_a ← ω_a − I_a⁻¹ (r_a × j n)
    v_b ← v_b + j n / m_b,   ω_b ← ω_b + I_b⁻¹ (r_b × j n)

For one point this is exact, conserves linear momentum Σ m v and angular momentum
Σ (x × m v + I ω) about any fixed point (the two impulses are equal, opposite and act at the
same point), and for 0 ≤ e ≤ 1 does not increase the kinetic energy. Several points (a box
lying on a face) are solved by sequential impulses (Catto 2005): sweep the points
``iterations`` times, each time applying the change Δj that brings v_n to its target
−e v_n⁰ (v_n⁰ the approach speed before the solve), clamping the accumulated impulse of
every point at ≥ 0 (contacts push, never pull). Below ``restitution_threshold`` the target is
0: a resting contact does not bounce on the speed gravity gave it in one step. Momentum is
conserved by every sweep; the energy bound holds for one point and, for several, when e = 0
(each Δj then moves a normal velocity towards 0). With e > 0 at several points a sweep can
overshoot the target at one point while fixing another, so the kinetic energy may rise
slightly; the sweeps are a relaxation, not an exact simultaneous solution.

Positional correction (linear projection with slop): the penetration left after a step is
removed by moving the bodies apart along n by fraction·max(depth − slop, 0), shared in
proportion to the inverse masses. It changes positions only, never velocities, so it adds no
kinetic energy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class ResponseSettings:
    """How contacts are resolved.

    Attributes:
        iterations: sequential-impulse sweeps over the contact points (one suffices for a
            single point; 10 settles a box resting on a face).
        restitution_threshold: approach speeds below this (m/s) get e = 0. 0.1 m/s is the
            speed gravity gives in ~10 ms, so resting bodies settle while any drop of more
            than half a millimetre still bounces. ``World.step`` raises it to 2 |g| dt when
            that is larger (dt > 5 ms at 9.81 m/s²): a resting body approaches its support
            at |g| dt every step, which must not count as an impact.
        slop: penetration (m) left uncorrected so that resting contacts persist from step
            to step instead of flickering (1 mm at metre scale).
        correction: fraction of the penetration beyond the slop removed per step (0.8: most
            of it, without overshooting when several contacts push one body).
    """

    iterations: int = 10
    restitution_threshold: float = 0.1
    slop: float = 0.001
    correction: float = 0.8


@njit(cache=True)
def _cross(a, b):  # pragma: no cover
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


@njit(cache=True)
def _dot(a, b):  # pragma: no cover
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def _matvec(m, v):  # pragma: no cover
    return np.array(
        [
            m[0, 0] * v[0] + m[0, 1] * v[1] + m[0, 2] * v[2],
            m[1, 0] * v[0] + m[1, 1] * v[1] + m[1, 2] * v[2],
            m[2, 0] * v[0] + m[2, 1] * v[1] + m[2, 2] * v[2],
        ]
    )


@njit(cache=True)
def _point_velocity(velocity, omega, position, body, p):  # pragma: no cover
    """v + ω × (p − x) of one body at world point p."""
    return velocity[body] + _cross(omega[body], p - position[body])


@njit(cache=True)
def solve_impulses(
    position, velocity, omega, inv_mass, inv_inertia, body_a, body_b, point, normal,
    restitution, iterations, threshold, impulse, vn_before, vn_after,
):  # pragma: no cover  # fmt: skip
    """Sequential impulses; updates ``velocity``, ``omega`` in place, fills the (c,) outputs."""
    c = body_a.shape[0]
    target = np.zeros(c)
    inv_k = np.zeros(c)
    # The approach speed of each point before the solve, its target and its effective mass.
    for k in range(c):
        a, b, p, n = body_a[k], body_b[k], point[k], normal[k]
        va = _point_velocity(velocity, omega, position, a, p)
        vb = _point_velocity(velocity, omega, position, b, p)
        vn = _dot(vb - va, n)
        vn_before[k] = vn
        if vn < -threshold:
            target[k] = -restitution[k] * vn
        ra, rb = p - position[a], p - position[b]
        ang_a = _cross(_matvec(inv_inertia[a], _cross(ra, n)), ra)
        ang_b = _cross(_matvec(inv_inertia[b], _cross(rb, n)), rb)
        k_n = inv_mass[a] + inv_mass[b] + _dot(ang_a + ang_b, n)
        inv_k[k] = 1.0 / k_n if k_n > 0.0 else 0.0
        impulse[k] = 0.0
    for _ in range(iterations):
        for k in range(c):
            a, b, p, n = body_a[k], body_b[k], point[k], normal[k]
            va = _point_velocity(velocity, omega, position, a, p)
            vb = _point_velocity(velocity, omega, position, b, p)
            vn = _dot(vb - va, n)
            # Δj brings v_n to its target; the accumulated impulse stays ≥ 0.
            accumulated = max(impulse[k] + (target[k] - vn) * inv_k[k], 0.0)
            dj = accumulated - impulse[k]
            impulse[k] = accumulated
            ra, rb = p - position[a], p - position[b]
            velocity[a] = velocity[a] - n * (dj * inv_mass[a])
            omega[a] = omega[a] - _matvec(inv_inertia[a], _cross(ra, n * dj))
            velocity[b] = velocity[b] + n * (dj * inv_mass[b])
            omega[b] = omega[b] + _matvec(inv_inertia[b], _cross(rb, n * dj))
    for k in range(c):
        a, b, p, n = body_a[k], body_b[k], point[k], normal[k]
        va = _point_velocity(velocity, omega, position, a, p)
        vb = _point_velocity(velocity, omega, position, b, p)
        vn_after[k] = _dot(vb - va, n)


@dataclass(frozen=True)
class ImpulseResult:
    """The velocities after the solve and one row per contact point.

    Attributes:
        velocity, omega: (n, 3) the new linear and angular velocities.
        impulse: (c,) accumulated impulse j ≥ 0 (N s), applied as +j n on B and −j n on A.
        vn_before, vn_after: (c,) relative normal velocity before and after (m/s).
    """

    velocity: np.ndarray
    omega: np.ndarray
    impulse: np.ndarray
    vn_before: np.ndarray
    vn_after: np.ndarray


def resolve_contacts(
    position: np.ndarray,
    velocity: np.ndarray,
    omega: np.ndarray,
    inv_mass: np.ndarray,
    inv_inertia: np.ndarray,
    body_a: np.ndarray,
    body_b: np.ndarray,
    point: np.ndarray,
    normal: np.ndarray,
    restitution: np.ndarray,
    settings: ResponseSettings = ResponseSettings(),
) -> ImpulseResult:
    """Impulses at every contact point (module docstring); the inputs are not modified.

    Args:
        position: (n, 3) centres of mass; velocity, omega: (n, 3) world space.
        inv_mass: (n,) 1/m (0 static); inv_inertia: (n, 3, 3) world-space I⁻¹.
        body_a, body_b: (c,) the bodies of each contact point.
        point: (c, 3) world-space contact points; normal: (c, 3) unit, from A to B.
        restitution: (c,) e in [0, 1].
        settings: iterations and the restitution threshold.

    Returns:
        ImpulseResult.
    """
    c = len(body_a)
    v = np.array(velocity, dtype=np.float64, order="C")
    w = np.array(omega, dtype=np.float64, order="C")
    impulse, before, after = np.zeros(c), np.zeros(c), np.zeros(c)
    if c:
        solve_impulses(
            np.ascontiguousarray(position, dtype=np.float64),
            v,
            w,
            np.ascontiguousarray(inv_mass, dtype=np.float64),
            np.ascontiguousarray(inv_inertia, dtype=np.float64),
            np.ascontiguousarray(body_a, dtype=np.int64),
            np.ascontiguousarray(body_b, dtype=np.int64),
            np.ascontiguousarray(point, dtype=np.float64),
            np.ascontiguousarray(normal, dtype=np.float64),
            np.ascontiguousarray(restitution, dtype=np.float64),
            settings.iterations,
            settings.restitution_threshold,
            impulse,
            before,
            after,
        )
    return ImpulseResult(v, w, impulse, before, after)


def positional_correction(
    position: np.ndarray,
    inv_mass: np.ndarray,
    body_a: np.ndarray,
    body_b: np.ndarray,
    normal: np.ndarray,
    depth: np.ndarray,
    settings: ResponseSettings = ResponseSettings(),
) -> tuple[np.ndarray, np.ndarray]:
    """Linear projection with slop, one correction per manifold (module docstring).

    Args:
        position: (n, 3) centres of mass.
        inv_mass: (n,) 1/m (0 static).
        body_a, body_b: (p,) the manifolds' bodies; normal: (p, 3) unit, A to B;
            depth: (p,) the manifolds' deepest penetration (m).
        settings: slop and correction fraction.

    Returns:
        (new positions (n, 3), the correction distance of each manifold (p,)).
    """
    pos = np.array(position, dtype=np.float64)
    amount = settings.correction * np.maximum(np.asarray(depth) - settings.slop, 0.0)
    total = inv_mass[body_a] + inv_mass[body_b]
    share = np.where(total > 0.0, amount / np.where(total > 0.0, total, 1.0), 0.0)
    # Every manifold's shift is computed from the same positions (Jacobi), then added.
    np.add.at(pos, body_a, -normal * (share * inv_mass[body_a])[:, None])
    np.add.at(pos, body_b, normal * (share * inv_mass[body_b])[:, None])
    return pos, np.where(total > 0.0, amount, 0.0)
