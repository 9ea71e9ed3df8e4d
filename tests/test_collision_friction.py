"""Coulomb friction in the impulse solver: the conservation laws hold, the impulses stay in
their cones, no energy is added without restitution, and μ = 0 is the frictionless solve.
"""

from __future__ import annotations

import numpy as np
from hypothesis import example, given, note
from hypothesis import strategies as st

from rtgp_lab.collision import resolve_contacts
from tests.strategies import unit_axes, vectors3
from tests.test_collision_response import NO_THRESHOLD, _momenta, rigid_body


def _solve(a: dict, b: dict, points: np.ndarray, normal: np.ndarray, mu: float | None):
    c = len(points)
    return resolve_contacts(
        np.stack([a["x"], b["x"]]), np.stack([a["v"], b["v"]]), np.stack([a["w"], b["w"]]),
        np.array([1 / a["m"], 1 / b["m"]]),
        np.stack([np.linalg.inv(a["I"]), np.linalg.inv(b["I"])]), np.zeros(c, np.int64),
        np.ones(c, np.int64), points, np.tile(normal, (c, 1)), np.zeros(c), NO_THRESHOLD,
        friction=None if mu is None else np.full(c, mu),
    )  # fmt: skip


def _body(m: float, inertia: list, x: list, v: list, w: list) -> dict:
    return {"m": m, "I": np.array(inertia), "x": np.array(x), "v": np.array(v), "w": np.array(w)}


# Two points 1.6 m apart, far from both centres of mass, μ = 1.4: the sweeps cycle between
# two states and the last one had 3 % more kinetic energy than before; the guard at the end
# of the solve scales it back (response module docstring).
CYCLING = (
    _body(3.317, [[3.311, 1.165, -1.333], [1.165, 4.079, -0.112], [-1.333, -0.112, 3.395]],
          [-1.19, 0.848, -0.557], [-2.875, 6.86, 1.944], [-8.45, 9.82, 4.331]),
    _body(3.082, [[2.71, 0.695, -0.974], [0.695, 2.336, 1.197], [-0.974, 1.197, 1.474]],
          [1.149, 0.946, 0.637], [-1.919, -8.035, 3.459], [-9.637, -9.648, 0.436]),
    [np.array([0.219, -0.884, 0.104]), np.array([-0.226, 0.732, 0.261])],
    np.array([0.863, 0.204, 0.463]) / np.linalg.norm([0.863, 0.204, 0.463]),
    1.397,
    np.zeros(3),
)  # fmt: skip


@given(rigid_body(), rigid_body(), st.lists(vectors3(1.0), min_size=1, max_size=4),
       unit_axes(), st.floats(0.0, 2.0), vectors3(5))  # fmt: skip
@example(*CYCLING)
def test_friction_keeps_momentum_stays_in_the_cone_and_adds_no_energy(
    a: dict, b: dict, points: list[np.ndarray], normal: np.ndarray, mu: float, origin: np.ndarray
) -> None:
    """e = 0, any μ in [0, 2], one to four points: P' = P, L_O' = L_O, T' ≤ T; every
    friction impulse lies in the contact plane (j_t · n = 0) and in its cone |j_t| ≤ μ j,
    on its edge where the point slides."""
    r = _solve(a, b, np.array(points), normal, mu)
    v0, w0 = np.stack([a["v"], b["v"]]), np.stack([a["w"], b["w"]])
    p0, l0, t0 = _momenta(a, b, v0, w0, origin)
    p1, l1, t1 = _momenta(a, b, r.velocity, r.omega, origin)
    jt = np.linalg.norm(r.tangent_impulse, axis=1)
    note(f"T {t0:.6g} -> {t1:.6g}, j {r.impulse}, |j_t| {jt}, sliding {r.sliding}")
    scale = 1.0 + np.abs(p0).max() + np.abs(l0).max()
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(l1, l0, rtol=0, atol=1e-10 * scale)
    assert t1 <= t0 * (1 + 1e-12) + 1e-12
    np.testing.assert_allclose(r.tangent_impulse @ normal, 0.0, atol=1e-12 * (1 + jt.max()))
    assert np.all(jt <= mu * r.impulse * (1 + 1e-12) + 1e-15)
    slides = r.sliding & (mu > 0)
    np.testing.assert_allclose(jt[slides], mu * r.impulse[slides], rtol=1e-12, atol=1e-15)


@given(rigid_body(), rigid_body(), st.lists(vectors3(1.0), min_size=1, max_size=4),
       unit_axes(), st.floats(0.0, 1.0))  # fmt: skip
def test_zero_friction_is_the_frictionless_solve(
    a: dict, b: dict, points: list[np.ndarray], normal: np.ndarray, e: float
) -> None:
    """μ = 0 at every point gives the frictionless solve bit for bit (the friction update is
    skipped, not applied as zero) and no friction impulse."""
    frictionless = _solve(a, b, np.array(points), normal, None)
    zero = _solve(a, b, np.array(points), normal, 0.0)
    for field in ("velocity", "omega", "impulse", "vn_before", "vn_after", "vt_after"):
        np.testing.assert_array_equal(getattr(zero, field), getattr(frictionless, field))
    assert np.all(zero.tangent_impulse == 0.0)
