"""Collision response: impulses with restitution and Coulomb friction, rotation, positional
correction (notes: "Collision Response", "Example-1 Collision of 2 objects", "Friction").

Shapes (n bodies, c contact points):
    body state: position, velocity, omega (n, 3) world space; inv_mass (n,);
        inv_inertia (n, 3, 3) world-space I⁻¹ = R I_body⁻¹ Rᵀ (zeros for static bodies).
    contacts: body_a, body_b (c,) int64; point, normal (c, 3) world space, the normal unit
        and from A to B; depth (c,) metres; restitution (c,) in [0, 1]; friction (c,) μ ≥ 0.

At a contact point p with r_a = p − x_a, r_b = p − x_b, the relative velocity and its normal
and tangential parts are

    v_rel = (v_b + ω_b × r_b) − (v_a + ω_a × r_a),   v_n = v_rel · n  (< 0: approaching),
    v_t = v_rel − v_n n                                (the slip of B over A at p)

and the impulse j n (on B; −j n on A) that makes the normal velocity −e v_n is the notes'
formula with the rotational terms of a rigid body:

    j = −(1 + e) v_n / k(n),
    k(d) = 1/m_a + 1/m_b + d · [(I_a⁻¹ (r_a × d)) × r_a + (I_b⁻¹ (r_b × d)) × r_b]

    v_a ← v_a − j n / m_a,   ω_a ← ω_a − I_a⁻¹ (r_a × j n)
    v_b ← v_b + j n / m_b,   ω_b ← ω_b + I_b⁻¹ (r_b × j n)

(k(d) is the inverse effective mass of the point along the unit direction d.) For one point
this is exact, conserves linear momentum Σ m v and angular momentum Σ (x × m v + I ω) about
any fixed point (the two impulses are equal, opposite and act at the same point), and for
0 ≤ e ≤ 1 does not increase the kinetic energy. Several points (a box lying on a face) are
solved by sequential impulses (Catto 2005): sweep the points ``iterations`` times, each
time applying the change Δj that brings v_n to its target −e v_n⁰ (v_n⁰ the approach speed
before the solve), clamping the accumulated impulse of every point at ≥ 0 (contacts push,
never pull). Below ``restitution_threshold`` the target is 0: a resting contact does not
bounce on the speed gravity gave it in one step. With e > 0 at several points a sweep can
overshoot the target at one point while fixing another, so the kinetic energy may rise
slightly; the sweeps are a relaxation, not an exact simultaneous solution.

Coulomb friction (the notes' F_k = μ F_⊥, as impulses). Right after its normal update, in
every sweep but the first, each point with μ > 0 gets a tangential impulse that opposes its
slip: with t = v_t / |v_t|, the change that would stop the slip along t is

    Δj_t = −v_t / k(t)            (k(t): the effective mass along t, rotation included)

added to the point's accumulated friction impulse j_t, a 3-vector in the contact plane
(a 2D vector: no fixed tangent axes, so the cone is round, not a pyramid). j_t is then kept
in the friction cone of the normal impulse accumulated so far,

    |j_t| ≤ μ j        (j_t ← j_t μ j / |j_t| when it is outside),

and the change applied at p like the normal one. Inside the cone the point sticks (v_t is
driven to 0); on its edge it slides, and the friction impulse is μ j against the slip
(unless the body's other points hold it: a point on the edge that no longer slips faster
than ``TOLERANCES.stick_speed`` sticks). One μ serves as the static and the kinetic
coefficient (μ_s = μ_k): a point sticks while the impulse needed to stop it fits in the
cone. The pair's μ combines the bodies' as
√(μ_a μ_b) (``World``; Box2D's rule: 0 if either surface is frictionless, μ for two equal
surfaces). With μ = 0 the friction update is skipped: the normal impulses are exactly those
of the frictionless solver.

The first sweep is normal impulses only (unless it is the only one): it spreads the load
over the points. A normal impulse at one corner of a box also turns the box, so the other
corners slip for a moment; friction answering that slip would stay locked in as friction
impulses that cancel each other between the points (on a box resting on a face, ~84% of
the cone when friction starts in the first sweep, ~6% from the second), which wastes the
cone and lets a box on a slope creep.

The sweeps are projected Gauss–Seidel on the quadratic F(λ) = ½ λᵀ A λ + λ · (u⁰ − b) of
all accumulated impulses λ (A: the effective masses of all points, u⁰ the velocities
before, b the targets −e v_n⁰ along n, 0 along t); for e = 0, F is the change of kinetic
energy. A normal update is an exact minimization along n, so normal impulses alone never
raise F; friction updates can (the cone moves with j: when a point's normal impulse drops,
its friction impulse is cut back), and on strongly coupled points (far apart, far from the
centres of mass, large μ) the sweeps can settle into a cycle whose last state has F > 0,
more energy than before the solve. A guard ends the solve: when F(λ) > 0 every impulse is
scaled by the s ∈ [0, 1] that minimizes F(s λ) = s g + ½ s² h along the line from no
impulse (F = 0) to λ; s λ stays in every cone. Hence with e = 0 friction never adds
kinetic energy. In the built-in worlds the guard never fires; random two-body contacts
with centres of mass metres from the points and μ > 1 made it fire about once in 10⁵
solves. Momentum is conserved by every update.

Positional correction (linear projection with slop): the penetration left after a step is
removed by moving the bodies apart along n by fraction·max(depth − slop, 0), shared in
proportion to the inverse masses. It changes positions only, never velocities, so it adds no
kinetic energy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from rtgp_lab.collision.tolerances import TOLERANCES


@dataclass(frozen=True)
class ResponseSettings:
    """How contacts are resolved.

    Attributes:
        iterations: sequential-impulse sweeps over the contact points (one suffices for a
            single point without friction; 10 settles a box resting on a face). Friction
            acts from the second sweep on (module docstring).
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
def _inverse_effective_mass(inv_mass, inv_inertia, position, a, b, p, d):  # pragma: no cover
    """1/m_a + 1/m_b + d · [(I_a⁻¹ (r_a × d)) × r_a + (I_b⁻¹ (r_b × d)) × r_b], d unit."""
    ra, rb = p - position[a], p - position[b]
    ang_a = _cross(_matvec(inv_inertia[a], _cross(ra, d)), ra)
    ang_b = _cross(_matvec(inv_inertia[b], _cross(rb, d)), rb)
    return inv_mass[a] + inv_mass[b] + _dot(ang_a + ang_b, d)


@njit(cache=True)
def _apply(
    velocity, omega, inv_mass, inv_inertia, position, a, b, p, d, amount,
):  # pragma: no cover  # fmt: skip
    """The impulse amount·d at p: +amount·d on B, −amount·d on A (velocities in place)."""
    ra, rb = p - position[a], p - position[b]
    velocity[a] = velocity[a] - d * (amount * inv_mass[a])
    omega[a] = omega[a] - _matvec(inv_inertia[a], _cross(ra, d * amount))
    velocity[b] = velocity[b] + d * (amount * inv_mass[b])
    omega[b] = omega[b] + _matvec(inv_inertia[b], _cross(rb, d * amount))


@njit(cache=True)
def _relative_velocity(velocity, omega, position, a, b, p):  # pragma: no cover
    """v_rel = (v_b + ω_b × r_b) − (v_a + ω_a × r_a) at p."""
    return _point_velocity(velocity, omega, position, b, p) - _point_velocity(
        velocity, omega, position, a, p
    )


@njit(cache=True)
def _tangential(velocity, omega, position, a, b, p, n):  # pragma: no cover
    """v_t = v_rel − (v_rel · n) n at p, and its length |v_t|."""
    v = _relative_velocity(velocity, omega, position, a, b, p)
    vt = v - n * _dot(v, n)
    return vt, np.sqrt(_dot(vt, vt))


@njit(cache=True)
def _friction_step(
    position, velocity, omega, inv_mass, inv_inertia, a, b, p, n, limit, jt,
):  # pragma: no cover  # fmt: skip
    """One Coulomb update at p (module docstring): Δ = −v_t / k_t added to the accumulated
    tangential impulse ``jt`` (3,), which is then kept in the disk |j_t| ≤ ``limit`` = μ j_n;
    updates ``jt`` and the velocities in place; returns whether the cone clamped it."""
    if limit == 0.0 and _dot(jt, jt) == 0.0:
        return True  # no normal impulse (yet): no friction, the cone is a point
    vt, speed = _tangential(velocity, omega, position, a, b, p, n)
    candidate = jt.copy()  # v_t = 0: nothing to oppose, only the cone to respect
    if speed > 0.0:
        k_t = _inverse_effective_mass(inv_mass, inv_inertia, position, a, b, p, vt / speed)
        if k_t > 0.0:
            candidate = jt - vt / k_t
    size = np.sqrt(_dot(candidate, candidate))
    clamped = size > limit
    if clamped:
        candidate = candidate * (limit / size)
    change = candidate - jt
    if _dot(change, change) > 0.0:
        _apply(velocity, omega, inv_mass, inv_inertia, position, a, b, p, change, 1.0)
        jt[:] = candidate
    return clamped


@njit(cache=True)
def _scale_back(
    position, velocity, omega, inv_mass, inv_inertia, body_a, body_b, point, normal,
    target, u0, impulse, tangent_impulse,
):  # pragma: no cover  # fmt: skip
    """The guard against a cycling solve (module docstring): F(s λ) = s g + ½ s² h along the
    line from no impulse to the sweeps' λ; when F(λ) > 0 scale every impulse to the best s."""
    c = body_a.shape[0]
    g, h = 0.0, 0.0
    for k in range(c):
        a, b, p, n = body_a[k], body_b[k], point[k], normal[k]
        j = n * impulse[k] + tangent_impulse[k]
        g += _dot(j, u0[k] - n * target[k])
        h += _dot(j, _relative_velocity(velocity, omega, position, a, b, p) - u0[k])
    if g + 0.5 * h <= 1e-12 * (abs(g) + abs(h)):
        return 1.0  # F(λ) ≤ 0 (beyond round-off): the sweeps did not climb F
    keep = min(max(-g / h, 0.0), 1.0) if h > 0.0 else 0.0
    for k in range(c):
        j = normal[k] * impulse[k] + tangent_impulse[k]
        _apply(velocity, omega, inv_mass, inv_inertia, position, body_a[k], body_b[k],
               point[k], j, keep - 1.0)  # fmt: skip
        impulse[k] *= keep
        tangent_impulse[k] = tangent_impulse[k] * keep
    return keep


@njit(cache=True)
def solve_impulses(
    position, velocity, omega, inv_mass, inv_inertia, body_a, body_b, point, normal,
    restitution, friction, iterations, threshold, stick_speed, impulse, vn_before, vn_after,
    tangent_impulse, vt_before, vt_after, sliding,
):  # pragma: no cover  # fmt: skip
    """Sequential impulses; updates ``velocity``, ``omega`` in place, fills the outputs."""
    c = body_a.shape[0]
    target = np.zeros(c)
    inv_k = np.zeros(c)
    u0 = np.zeros((c, 3))
    # The approach speed of each point before the solve, its target and its effective mass.
    for k in range(c):
        a, b, p, n = body_a[k], body_b[k], point[k], normal[k]
        va = _point_velocity(velocity, omega, position, a, p)
        vb = _point_velocity(velocity, omega, position, b, p)
        u0[k] = vb - va
        vn = _dot(vb - va, n)
        vn_before[k] = vn
        if vn < -threshold:
            target[k] = -restitution[k] * vn
        k_n = _inverse_effective_mass(inv_mass, inv_inertia, position, a, b, p, n)
        inv_k[k] = 1.0 / k_n if k_n > 0.0 else 0.0
        impulse[k] = 0.0
        vt_before[k] = _tangential(velocity, omega, position, a, b, p, n)[1]
        tangent_impulse[k] = 0.0
        sliding[k] = False
    for sweep in range(iterations):
        for k in range(c):
            a, b, p, n = body_a[k], body_b[k], point[k], normal[k]
            va = _point_velocity(velocity, omega, position, a, p)
            vb = _point_velocity(velocity, omega, position, b, p)
            vn = _dot(vb - va, n)
            # Δj brings v_n to its target; the accumulated impulse stays ≥ 0.
            accumulated = max(impulse[k] + (target[k] - vn) * inv_k[k], 0.0)
            dj = accumulated - impulse[k]
            impulse[k] = accumulated
            _apply(velocity, omega, inv_mass, inv_inertia, position, a, b, p, n, dj)
            if friction[k] == 0.0 or (sweep == 0 and iterations > 1):
                continue  # the first sweep spreads the normal load (module docstring)
            # Then friction, inside the cone of the normal impulse accumulated so far.
            sliding[k] = _friction_step(
                position, velocity, omega, inv_mass, inv_inertia, a, b, p, n,
                friction[k] * impulse[k], tangent_impulse[k],
            )  # fmt: skip
    if np.any(friction > 0.0):
        _scale_back(
            position, velocity, omega, inv_mass, inv_inertia, body_a, body_b, point, normal,
            target, u0, impulse, tangent_impulse,
        )  # fmt: skip
    for k in range(c):
        a, b, p, n = body_a[k], body_b[k], point[k], normal[k]
        va = _point_velocity(velocity, omega, position, a, p)
        vb = _point_velocity(velocity, omega, position, b, p)
        vn_after[k] = _dot(vb - va, n)
        vt_after[k] = _tangential(velocity, omega, position, a, b, p, n)[1]
        # It slides if friction is at its limit (or absent) and it still slips.
        edge = sliding[k] or friction[k] == 0.0
        sliding[k] = edge and vt_after[k] > stick_speed


@dataclass(frozen=True)
class ImpulseResult:
    """The velocities after the solve and one row per contact point.

    Attributes:
        velocity, omega: (n, 3) the new linear and angular velocities.
        impulse: (c,) accumulated normal impulse j ≥ 0 (N s), applied as +j n on B and
            −j n on A.
        vn_before, vn_after: (c,) relative normal velocity before and after (m/s).
        tangent_impulse: (c, 3) accumulated friction impulse j_t ⊥ n (N s, world space),
            +j_t on B and −j_t on A; |j_t| ≤ μ j.
        vt_before, vt_after: (c,) slip speed |v_t| before and after (m/s).
        sliding: (c,) the point slides: its last friction update ended on the cone's edge
            (|j_t| = μ j; μ = 0: always) and it still slips faster than
            ``TOLERANCES.stick_speed``. False: it sticks (|j_t| < μ j and v_t driven to 0,
            or held by the body's other points).
    """

    velocity: np.ndarray
    omega: np.ndarray
    impulse: np.ndarray
    vn_before: np.ndarray
    vn_after: np.ndarray
    tangent_impulse: np.ndarray
    vt_before: np.ndarray
    vt_after: np.ndarray
    sliding: np.ndarray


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
    *,
    friction: np.ndarray | None = None,
) -> ImpulseResult:
    """Impulses at every contact point (module docstring); the inputs are not modified.

    Args:
        position: (n, 3) centres of mass; velocity, omega: (n, 3) world space.
        inv_mass: (n,) 1/m (0 static); inv_inertia: (n, 3, 3) world-space I⁻¹.
        body_a, body_b: (c,) the bodies of each contact point.
        point: (c, 3) world-space contact points; normal: (c, 3) unit, from A to B.
        restitution: (c,) e in [0, 1].
        settings: iterations and the restitution threshold.
        friction: (c,) Coulomb coefficient μ ≥ 0 of each point; None: 0 everywhere
            (frictionless: the normal impulses alone, exactly as without friction).

    Returns:
        ImpulseResult.
    """
    c = len(body_a)
    v = np.array(velocity, dtype=np.float64, order="C")
    w = np.array(omega, dtype=np.float64, order="C")
    impulse, before, after = np.zeros(c), np.zeros(c), np.zeros(c)
    jt, vt_before, vt_after = np.zeros((c, 3)), np.zeros(c), np.zeros(c)
    sliding = np.zeros(c, dtype=np.bool_)
    mu = np.zeros(c) if friction is None else np.ascontiguousarray(friction, dtype=np.float64)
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
            mu,
            settings.iterations,
            settings.restitution_threshold,
            TOLERANCES.stick_speed,
            impulse,
            before,
            after,
            jt,
            vt_before,
            vt_after,
            sliding,
        )
    return ImpulseResult(v, w, impulse, before, after, jt, vt_before, vt_after, sliding)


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
