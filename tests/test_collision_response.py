"""Collision response: conservation laws of the impulse, restitution, positional correction.

For two bodies and contact points p with normal n (from A to B), impulses +j n on B and −j n
on A at p conserve

    linear momentum    P = m_a v_a + m_b v_b
    angular momentum   L_O = Σ (x − O) × m v + I_w ω   about any fixed point O,

and for one point with 0 ≤ e ≤ 1 the kinetic energy T = Σ ½ m v² + ½ ω·I_w ω does not
increase, while the normal velocity becomes −e v_n (the notes' definition of C_r).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, example, given, note
from hypothesis import strategies as st

from rtgp_lab.collision import (
    ResponseSettings,
    box_inertia,
    positional_correction,
    resolve_contacts,
    sphere_inertia,
)
from rtgp_lab.geometry import quat_to_matrix
from tests.strategies import unit_axes, unit_quaternions, vectors3

# Masses from 0.1 to 10 kg (ratios up to 100: the lighter body's velocity change is then
# ~100 times the heavier's, still far from float64 trouble); sizes 0.1 to 2 m; speeds up to
# 10 m/s and spins up to 10 rad/s. Momenta are then ~1e2 and the round-off of a solve ~1e-13.
masses = st.floats(0.1, 10.0)
sizes = st.floats(0.1, 2.0)
NO_THRESHOLD = ResponseSettings(iterations=10, restitution_threshold=0.0)


@st.composite
def rigid_body(draw: st.DrawFn) -> dict[str, np.ndarray | float]:
    """Mass, world-space inertia (a sphere or a box, randomly oriented) and state."""
    m = draw(masses)
    if draw(st.booleans()):
        inertia = sphere_inertia(m, draw(sizes))
    else:
        rot = quat_to_matrix(draw(unit_quaternions()))
        inertia = rot @ box_inertia(m, [draw(sizes), draw(sizes), draw(sizes)]) @ rot.T
    return {
        "m": m,
        "I": inertia,
        "x": draw(vectors3(2.0)),
        "v": draw(vectors3(10.0)),
        "w": draw(vectors3(10.0)),
    }


def _solve(a: dict, b: dict, points: np.ndarray, normal: np.ndarray, e: float,
           settings: ResponseSettings = NO_THRESHOLD):  # fmt: skip
    c = len(points)
    inv_i = np.stack([np.linalg.inv(a["I"]), np.linalg.inv(b["I"])])
    return resolve_contacts(
        np.stack([a["x"], b["x"]]), np.stack([a["v"], b["v"]]), np.stack([a["w"], b["w"]]),
        np.array([1 / a["m"], 1 / b["m"]]), inv_i, np.zeros(c, np.int64), np.ones(c, np.int64),
        points, np.tile(normal, (c, 1)), np.full(c, e), settings,
    )  # fmt: skip


def _momenta(a: dict, b: dict, v: np.ndarray, w: np.ndarray, origin: np.ndarray):
    p = a["m"] * v[0] + b["m"] * v[1]
    angular = sum(
        np.cross(body["x"] - origin, body["m"] * v[k]) + body["I"] @ w[k]
        for k, body in enumerate((a, b))
    )
    energy = sum(
        0.5 * body["m"] * v[k] @ v[k] + 0.5 * w[k] @ body["I"] @ w[k]
        for k, body in enumerate((a, b))
    )
    return p, angular, energy


@given(rigid_body(), rigid_body(), vectors3(2.0), unit_axes(), st.floats(0.0, 1.0), vectors3(5))
def test_single_impulse_conserves_momentum_and_does_not_add_energy(
    a: dict, b: dict, point: np.ndarray, normal: np.ndarray, e: float, origin: np.ndarray
) -> None:
    """P' = P, L_O' = L_O, T' ≤ T, and v_n' = −e v_n when approaching (v_n < 0)."""
    r = _solve(a, b, point[None], normal, e)
    v0, w0 = np.stack([a["v"], b["v"]]), np.stack([a["w"], b["w"]])
    p0, l0, t0 = _momenta(a, b, v0, w0, origin)
    p1, l1, t1 = _momenta(a, b, r.velocity, r.omega, origin)
    note(f"v_n {r.vn_before[0]:.6g} -> {r.vn_after[0]:.6g}, j = {r.impulse[0]:.6g}")
    scale = 1.0 + np.abs(p0).max() + np.abs(l0).max()
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(l1, l0, rtol=0, atol=1e-10 * scale)
    assert t1 <= t0 * (1 + 1e-12) + 1e-12
    if r.vn_before[0] < 0:
        assert math.isclose(r.vn_after[0], -e * r.vn_before[0], rel_tol=1e-9, abs_tol=1e-9)
        # For e = 1 the collision is elastic: T' = T.
        if e == 1.0:
            assert math.isclose(t1, t0, rel_tol=1e-9, abs_tol=1e-9)
    else:
        assert r.impulse[0] == 0.0  # separating: no impulse


def _sphere_at_rest(v: list[float]) -> dict:
    return {"m": 1.0, "I": sphere_inertia(1.0, 1.0), "x": np.zeros(3), "v": np.array(v),
            "w": np.zeros(3)}  # fmt: skip


@given(rigid_body(), rigid_body(), unit_axes(), st.floats(0.0, 1.0))
# v_n = (v_b − v_a)·n ≈ −1e-303: subnormal round-off, below any absolute scale of the impact.
@example(_sphere_at_rest([1, 1, 0]), _sphere_at_rest([1, 0, 0]),
         np.array([1.0, 1.32732906e-303, 0.0]), 0.0)  # fmt: skip
def test_notes_formula_for_a_central_impact(a: dict, b: dict, normal: np.ndarray, e: float):
    """Point on the line of centres, no spin, spheres: j = (1 + e) m_a m_b (−v_n)/(m_a + m_b)
    (the notes' linear impulse)."""
    a, b = dict(a), dict(b)
    a["I"], b["I"] = sphere_inertia(a["m"], 1.0), sphere_inertia(b["m"], 1.0)
    a["w"], b["w"] = np.zeros(3), np.zeros(3)
    b["x"] = a["x"] + 2.0 * normal
    r = _solve(a, b, (a["x"] + normal)[None], normal, e)
    vn = float((b["v"] - a["v"]) @ normal)
    assume(vn < 0)
    expected = (1 + e) * a["m"] * b["m"] * (-vn) / (a["m"] + b["m"])
    # v_n = (v_b − v_a)·n cancels when the velocities nearly agree: its round-off is
    # ~1e-16·(|v_a| + |v_b|), so the impulse is compared to that absolute scale too.
    scale = 1e-12 * (a["m"] + b["m"]) * (1 + np.abs(a["v"]).sum() + np.abs(b["v"]).sum())
    assert math.isclose(r.impulse[0], expected, rel_tol=1e-9, abs_tol=scale)
    np.testing.assert_allclose(r.omega, 0.0, atol=1e-12)


@given(rigid_body(), rigid_body(), st.lists(vectors3(1.0), min_size=2, max_size=4),
       unit_axes(), vectors3(5))  # fmt: skip
def test_several_points_conserve_momentum_and_e0_removes_energy(
    a: dict, b: dict, points: list[np.ndarray], normal: np.ndarray, origin: np.ndarray
) -> None:
    """Sequential impulses at several points: P' = P, L_O' = L_O; with e = 0, T' ≤ T
    (every Δj moves v_n towards 0, which can only remove energy)."""
    r = _solve(a, b, np.array(points), normal, 0.0)
    v0, w0 = np.stack([a["v"], b["v"]]), np.stack([a["w"], b["w"]])
    p0, l0, t0 = _momenta(a, b, v0, w0, origin)
    p1, l1, t1 = _momenta(a, b, r.velocity, r.omega, origin)
    scale = 1.0 + np.abs(p0).max() + np.abs(l0).max()
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(l1, l0, rtol=0, atol=1e-10 * scale)
    assert t1 <= t0 * (1 + 1e-12) + 1e-12
    assert np.all(r.impulse >= 0.0)


@given(rigid_body(), vectors3(2.0), unit_axes(), st.floats(0.0, 1.0))
def test_static_body_does_not_move(a: dict, point: np.ndarray, normal: np.ndarray, e: float):
    """Against a static body (1/m = 0, I⁻¹ = 0) only the dynamic one changes; v_n' = −e v_n."""
    c = 1
    r = resolve_contacts(
        np.stack([np.zeros(3), a["x"]]), np.stack([np.zeros(3), a["v"]]),
        np.stack([np.zeros(3), a["w"]]), np.array([0.0, 1 / a["m"]]),
        np.stack([np.zeros((3, 3)), np.linalg.inv(a["I"])]), np.zeros(c, np.int64),
        np.ones(c, np.int64), point[None], normal[None], np.array([e]), NO_THRESHOLD,
    )  # fmt: skip
    np.testing.assert_array_equal(r.velocity[0], 0.0)
    np.testing.assert_array_equal(r.omega[0], 0.0)
    if r.vn_before[0] < 0:
        assert math.isclose(r.vn_after[0], -e * r.vn_before[0], rel_tol=1e-9, abs_tol=1e-9)


def test_restitution_threshold_stops_small_bounces() -> None:
    """Below the threshold the target normal velocity is 0, not −e v_n."""
    settings = ResponseSettings(restitution_threshold=0.1)
    args = (
        np.array([[0.0, 0, 0], [0, 1, 0]]),  # position: a static body below, a dynamic one
        np.array([[0.0, 0, 0], [0, -0.05, 0]]),  # velocity: approaching at 5 cm/s
        np.zeros((2, 3)),
        np.array([0.0, 1.0]),
        np.zeros((2, 3, 3)),
        np.array([0]),
        np.array([1]),
        np.array([[0.0, 0.5, 0]]),
        np.array([[0.0, 1, 0]]),
        np.array([1.0]),
    )
    assert abs(resolve_contacts(*args, settings).vn_after[0]) < 1e-15
    assert math.isclose(resolve_contacts(*args, NO_THRESHOLD).vn_after[0], 0.05)


def test_positional_correction_splits_by_inverse_mass() -> None:
    """Δx = fraction·(depth − slop) along n, shared as 1/m_a : 1/m_b; a static body stays."""
    settings = ResponseSettings(slop=0.01, correction=0.5)
    pos = np.array([[0.0, 0, 0], [0, 1, 0], [0, 3, 0]])
    inv_mass = np.array([1.0, 3.0, 0.0])
    new, distance = positional_correction(
        pos, inv_mass, np.array([0, 1]), np.array([1, 2]), np.array([[0.0, 1, 0], [0, 1, 0]]),
        np.array([0.21, 0.005]), settings,
    )  # fmt: skip
    np.testing.assert_allclose(distance, [0.1, 0.0])
    np.testing.assert_allclose(new[0], [0, -0.025, 0])
    np.testing.assert_allclose(new[1], [0, 1.075, 0])
    np.testing.assert_array_equal(new[2], pos[2])
