"""Rigid bodies: angular motion against closed forms, the particle case against
``integrate``, quaternion drift, and bad input.

Oracles: ``integrate`` with ``forces.Springs`` (the particle code, written separately);
ω = τ t / I and θ = ½ (τ / I) t² under a constant torque about a principal axis; Euler's
equations of a torque-free symmetric body, ω₁ + i ω₂ = (ω₁ + i ω₂)₀ e^{iλt} in the body
frame with λ = (I₃ − I) ω₃ / I; explicit Euler's quaternion norm growing by exactly
√(1 + h²|ω|²/4) per step at constant ω.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rtgp_lab.physics import METHODS
from rtgp_lab.physics.forces import ParticleSystem, Springs
from rtgp_lab.physics.rigid import (
    Drag,
    RigidBody,
    Torque,
    UniformGravity,
    box,
    particle,
    rotation_matrices,
)
from rtgp_lab.physics.rigid import Springs as BodySprings
from rtgp_lab.physics.world import PhysicsSettings, PhysicsWorld


def run(world: PhysicsWorld, steps: int, dt: float) -> PhysicsWorld:
    for _ in range(steps):
        world.step(dt)
    return world


@pytest.mark.parametrize("method", ["euler", "euler_cromer", "euler_richardson", "rk4", "verlet"])
def test_particles_follow_integrate(method):
    """Point masses on springs between their centres: the rigid step is the particle
    method of ``integrate`` (no torque, so the rotation stays put)."""
    x0 = np.array([[0.0, 0.0, 0.0], [1.2, 0.1, 0.0], [0.3, 1.1, 0.2]])
    v0 = np.array([[0.0, 0.5, 0.0], [0.1, 0.0, -0.3], [0.0, 0.0, 0.4]])
    mass = np.array([1.0, 2.0, 0.5])
    ends, rest, k = [(0, 1), (1, 2), (0, 2)], [1.0, 1.0, 1.0], [30.0, 20.0, 10.0]
    system = ParticleSystem(mass, (Springs.of(ends, rest, k),))
    expected = system.integrate(x0, v0, 0.01, 200, method)
    bodies = [particle(f"p{i}", mass[i], x0[i], velocity=tuple(v0[i])) for i in range(3)]
    world = PhysicsWorld(bodies, [BodySprings.of(ends, rest, k)], [],
                         PhysicsSettings(method=method))  # fmt: skip
    run(world, 200, 0.01)
    np.testing.assert_allclose(world.x, expected.x[-1], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(world.v, expected.v[-1], rtol=1e-10, atol=1e-12)
    assert np.array_equal(world.q, np.tile([1.0, 0.0, 0.0, 0.0], (3, 1)))


@pytest.mark.parametrize("method", METHODS)
def test_constant_torque_spins_up_as_closed_form(method):
    """τ about a principal axis from rest: α = τ/I is constant, so every method gets ω
    exactly; the angle ½ α t² is within the method's error."""
    b = box("b", 2.0, (0.3, 0.2, 0.1))
    tau = 0.5
    world = PhysicsWorld([b], [Torque(0, (0.0, 0.0, tau))], [], PhysicsSettings(method=method))
    t = 1.0
    run(world, 100, t / 100)
    alpha = tau / b.inertia[2]
    np.testing.assert_allclose(world.w[0], [0.0, 0.0, alpha * t], rtol=1e-12, atol=1e-14)
    angle = 2.0 * math.atan2(world.q[0, 3], world.q[0, 0])
    exact = 0.5 * alpha * t * t
    tolerance = {"rk4": 1e-6, "verlet": 1e-3, "stormer": 1e-3, "euler_richardson": 1e-3}
    assert abs(angle - exact) < tolerance.get(method, 0.05) * exact


def test_torque_free_symmetric_body_precesses_as_euler_equations_say():
    i1, i3 = 0.5, 0.2
    body = RigidBody("top", 1.0, (i1, i1, i3), "box", (0.3, 0.3, 0.1),
                     omega=(0.3, 0.0, 5.0))  # fmt: skip
    world = PhysicsWorld([body], [], [], PhysicsSettings(method="rk4"))
    dt, steps = 2e-3, 1000
    l0 = world.angular_momentum().copy()
    e0 = world.energies()["energy"]
    run(world, steps, dt)
    t = dt * steps
    w_body = rotation_matrices(world.q)[0].T @ world.w[0]
    lam = (i3 - i1) * 5.0 / i1
    expected = 0.3 * np.exp(1j * lam * t)
    assert abs(complex(w_body[0], w_body[1]) - expected) < 1e-8
    assert abs(w_body[2] - 5.0) < 1e-10
    np.testing.assert_allclose(world.angular_momentum(), l0, atol=1e-9)
    assert abs(world.energies()["energy"] - e0) < 1e-9


def test_tumble_flips_but_keeps_angular_momentum():
    """The intermediate-axis spin is unstable: ω's body component along y reverses, while
    L = I_w ω stays put (RK4 at h = 1/600)."""
    from rtgp_lab.physics.worlds import make_world

    world = make_world("tumble")
    l0 = world.angular_momentum().copy()
    signs = []
    for _ in range(1500):
        world.step(1 / 600)
        signs.append(np.sign((rotation_matrices(world.q)[0].T @ world.w[0])[1]))
    assert min(signs) < 0 < max(signs)  # it flipped
    np.testing.assert_allclose(world.angular_momentum(), l0, atol=1e-6)


def test_explicit_euler_quaternion_drift_is_measured_and_renormalized():
    """A free sphere keeps ω (no gyroscopic torque), so each Euler step multiplies |q| by
    √(1 + h² |ω|² / 4) exactly; with renormalizing, q stays unit and the trace still shows
    the per-step drift."""
    w0, h, n = np.array([1.0, 2.0, 2.0]), 0.01, 50
    body = RigidBody("s", 1.0, (0.4, 0.4, 0.4), "sphere", (1, 1, 1), omega=tuple(w0))
    factor = math.sqrt(1.0 + h * h * float(w0 @ w0) / 4.0)
    free = run(PhysicsWorld([body], [], [], PhysicsSettings("euler", renormalize=False)), n, h)
    assert abs(np.linalg.norm(free.q[0]) - factor**n) < 1e-12
    kept = run(PhysicsWorld([body], [], [], PhysicsSettings("euler")), n, h)
    assert abs(np.linalg.norm(kept.q[0]) - 1.0) < 1e-15
    np.testing.assert_allclose(kept.trace.table("bodies")["norm_q"], factor, rtol=1e-14)


def test_gravity_and_drag_on_a_falling_box():
    """Terminal fall v = v_t (1 − e^(−k t/m)), v_t = m g / k (RK4)."""
    m, k = 2.0, 0.8
    world = PhysicsWorld([box("b", m, (0.1, 0.1, 0.1))], [UniformGravity(), Drag(k)], [],
                         PhysicsSettings("rk4"))  # fmt: skip
    run(world, 200, 0.01)
    vt = m * 9.81 / k
    assert abs(world.v[0, 1] + vt * (1.0 - math.exp(-k * 2.0 / m))) < 1e-8


def test_static_bodies_do_not_move():
    ground = box("ground", math.inf, (1.0, 0.1, 1.0))
    ball = box("ball", 1.0, (0.1, 0.1, 0.1), (0.0, 1.0, 0.0))
    world = run(PhysicsWorld([ground, ball], [UniformGravity()]), 10, 0.01)
    assert np.array_equal(world.x[0], [0.0, 0.0, 0.0]) and world.x[1, 1] < 1.0


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: box("b", -1.0, (1, 1, 1)), "mass -1.0 must be > 0"),
        (lambda: box("b", float("nan"), (1, 1, 1)), "mass nan must be > 0"),
        (lambda: box("b", 1.0, (1, float("nan"), 1)), "half_extents"),
        (lambda: particle("p", 1.0, (0, 0, float("inf"))), "position"),
        (lambda: BodySprings.of([(0, 1)], 0.0, 1.0), "spring 0 has rest length 0.0"),
        (lambda: BodySprings.of([(0, 1)], 1.0, -2.0), "spring 0 has stiffness -2.0"),
        (lambda: PhysicsWorld([box("a", 1, (1, 1, 1))], [BodySprings.of([(0, 3)], 1.0, 1.0)]),
         "joins bodies 0 and 3"),
        (lambda: PhysicsWorld([box("a", 1, (1, 1, 1))], [Torque(2, (0, 0, 1))]), "body 2"),
        (lambda: PhysicsSettings(method="leapfrog"), "method 'leapfrog': expected one of"),
        (lambda: PhysicsSettings(iterations=0), "iterations 0"),
        (lambda: PhysicsSettings(baumgarte=float("nan")), "baumgarte nan"),
    ],
)  # fmt: skip
def test_bad_input_is_one_line(make, message):
    with pytest.raises(ValueError, match=None) as info:
        make()
    text = str(info.value)
    assert message in text and "\n" not in text
