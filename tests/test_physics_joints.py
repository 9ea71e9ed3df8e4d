"""Joints: the solver's properties (hypothesis) and joint motions against closed forms.

Oracles: the physical pendulum's small-swing period 2π √(I_p / (m g d)); a door on a hinge
under a torque about the hinge line, θ = ½ τ t² / (I_c + m d²); a block on a frictionless
slider keeping its speed along the rail. Properties: a single joint's errors never grow
across solver iterations; joints and internal springs conserve Σ m v; without bias the
solver never adds kinetic energy; damping never adds energy (RK4 below ω₀h = 1, where its
step is a contraction in the energy norm); the relaxation solver ends with the chain's rods
at their lengths to what its iterations allow.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, note, settings
from hypothesis import strategies as st

from rtgp_lab.physics import METHODS
from rtgp_lab.physics.joints import cone, distance, hinge, point, slider
from rtgp_lab.physics.rigid import (
    Drag,
    RigidBody,
    Torque,
    UniformGravity,
    box,
    particle,
    rigid_step,
)
from rtgp_lab.physics.rigid import Springs as BodySprings
from rtgp_lab.physics.world import PhysicsSettings, PhysicsWorld

unit = st.floats(-1.0, 1.0, allow_nan=False)
masses = st.floats(0.1, 10.0)
vec = st.tuples(unit, unit, unit)


def quaternion(draw) -> tuple[float, float, float, float]:
    q = np.array([draw(st.floats(0.2, 1.0)), draw(unit), draw(unit), draw(unit)])
    return tuple(q / np.linalg.norm(q))


@st.composite
def single_joint_worlds(draw):
    """Two boxes (or a box and the fixed world) joined by one joint near its rest pose, with
    random velocities."""
    solver = draw(st.sampled_from(["impulses", "relax"]))
    kinds = ["distance", "point", "hinge", "slider", "cone"]
    kind = draw(st.sampled_from(kinds if solver == "impulses" else kinds[:2]))
    to_world = draw(st.booleans())
    b0 = box("a", draw(masses), (0.3, 0.2, 0.1), draw(vec), orientation=quaternion(draw),
             velocity=draw(vec), omega=draw(vec))  # fmt: skip
    b1 = box("b", draw(masses), (0.1, 0.3, 0.2), np.add(draw(vec), (1.0, 0.0, 0.0)),
             orientation=quaternion(draw), velocity=draw(vec), omega=draw(vec))  # fmt: skip
    bodies = [b0] if to_world else [b0, b1]
    other = -1 if to_world else 1
    la, lb = draw(vec), draw(vec)
    axis = np.add(draw(vec), (0.0, 0.0, 2.0))
    axis = tuple(axis / np.linalg.norm(axis))
    joint = {
        "distance": lambda: distance(0, other, draw(st.floats(0.5, 2.0)), la, lb),
        "point": lambda: point(0, other, la, lb),
        "hinge": lambda: hinge(0, other, la, lb, axis, (0.0, 0.0, 1.0)),
        "slider": lambda: slider(0, other, la, lb, axis),
        "cone": lambda: cone(0, other, axis, (0.0, 0.0, 1.0), draw(st.floats(0.05, 1.0))),
    }[kind]()
    settings = PhysicsSettings(
        method=draw(st.sampled_from(METHODS)), solver=solver, iterations=8,
        warm_start=draw(st.booleans()), baumgarte=draw(st.floats(0.0, 1.0)),
    )  # fmt: skip
    return PhysicsWorld(bodies, [UniformGravity()], [joint], settings)


@settings(max_examples=100)
@given(single_joint_worlds(), st.integers(1, 3))
def test_single_joint_error_never_grows_across_iterations(world, steps):
    """The error each solver drives to zero: the velocity residual |J u + b| (impulses) and
    the position error |C| (relaxation). (The position error the impulses would leave,
    |C + h J u|, is not monotone: with β = 0 it goes to |C|, which can exceed where the
    bodies were heading.)"""
    for _ in range(steps):
        world.step(0.01)
    it = world.trace.step_table("iterations", steps - 1)
    col = "velocity_error" if world.settings.solver == "impulses" else "position_error"
    e = it[col]
    note(f"{world.joints[0].kind} {world.settings.solver}: {e}")
    assert np.all(np.diff(e) <= 1e-9 * (1.0 + float(e.max())))


@st.composite
def free_worlds(draw):
    """Bodies joined to each other (never to the world) by joints and springs; no gravity,
    no drag: only internal forces."""
    n = draw(st.integers(2, 4))
    bodies = [
        box(f"b{i}", draw(masses), (0.2, 0.1, 0.15), (1.2 * i, draw(unit), draw(unit)),
            orientation=quaternion(draw), velocity=draw(vec), omega=draw(vec))
        for i in range(n)
    ]  # fmt: skip
    joints = []
    la, lb = (0.6, 0.0, 0.0), (-0.6, 0.0, 0.0)
    for i in range(n - 1):
        kind = draw(st.sampled_from(["distance", "point", "hinge", "slider", "cone", "none"]))
        make = {
            "distance": lambda i=i: distance(i, i + 1, 1.2),
            "point": lambda i=i: point(i, i + 1, la, lb),
            "hinge": lambda i=i: hinge(i, i + 1, la, lb, (0, 0, 1), (0, 0, 1)),
            "slider": lambda i=i: slider(i, i + 1, la, lb, (1, 0, 0)),
            "cone": lambda i=i: cone(i, i + 1, (1, 0, 0), (1, 0, 0), 0.5),
            "none": lambda i=i: None,
        }[kind]
        j = make()
        if j is not None:
            joints.append(j)
    springs = BodySprings.of([(0, n - 1)], 1.0, draw(st.floats(0.0, 50.0)),
                             draw(st.floats(0.0, 2.0)), local_a=draw(vec))  # fmt: skip
    settings = PhysicsSettings(method=draw(st.sampled_from(METHODS)),
                               iterations=draw(st.integers(1, 6)),
                               substeps=draw(st.integers(1, 2)))  # fmt: skip
    return PhysicsWorld(bodies, [springs], joints, settings)


@settings(max_examples=60)
@given(free_worlds())
def test_joints_and_internal_springs_conserve_momentum(world):
    """Σ m v is kept to round-off: relative to Σ m |v|, the largest it reached (a violated
    joint's Baumgarte bias can speed the bodies up), and to the number of updates."""
    p0 = world.momentum().copy()
    scale = float(np.sum(world.dyn.mass * np.linalg.norm(world.v, axis=1)))
    for _ in range(5):
        world.step(0.01)
        scale = max(scale, float(np.sum(world.dyn.mass * np.linalg.norm(world.v, axis=1))))
    np.testing.assert_allclose(world.momentum(), p0, atol=1e-12 * (1.0 + scale))


@settings(max_examples=60)
@given(free_worlds())
def test_without_bias_the_solver_never_adds_kinetic_energy(world):
    """β = 0 and no warm start, no forces: each joint update is an M-orthogonal projection
    of the velocities (a limit row a partial one), so ½ uᵀ M u, with M at the pose the solver
    used, never rises."""
    settings = PhysicsSettings(world.settings.method, iterations=5, warm_start=False,
                               baumgarte=0.0)  # fmt: skip
    world = PhysicsWorld(world.bodies, [], world.joints, settings)
    x0, q0, v0, w0 = world.x.copy(), world.q.copy(), world.v.copy(), world.w.copy()

    def kinetic(v: np.ndarray, w: np.ndarray) -> float:
        i_w = world.dyn.inertia_world(q0)
        lin = 0.5 * float(np.sum(world.dyn.mass * np.sum(v * v, axis=1)))
        return lin + 0.5 * float(np.einsum("ni,nij,nj->", w, i_w, w))

    # No forces: the free step changes (v, ω) by the gyroscopic term only; compare with it.
    _, _, vt, wt = rigid_step(settings.method, world.dyn, x0, q0, v0, w0, 0.0, 0.01)
    world.step(0.01)
    after = kinetic(world.v, world.w)
    before = kinetic(vt, wt)
    assert after <= before + 1e-12 * (1.0 + before)


@settings(max_examples=60)
@given(st.floats(0.5, 50.0), st.floats(0.1, 5.0), st.floats(0.0, 1.0), st.floats(0.05, 1.0),
       vec, st.floats(-0.8, 0.8))  # fmt: skip
def test_damping_never_adds_energy(k, m, zeta, omega_h, direction, speed):
    """A body on an anchored damped spring, moving along it with an amplitude below the
    rest length (so the spring stays linear: it never passes through its anchor), stepped
    by RK4 at ω₀ h ≤ 1: its energy never rises from one step to the next."""
    d = np.add(direction, (0.0, 0.0, 1.5))
    d /= np.linalg.norm(d)
    omega0 = math.sqrt(k / m)
    c = 2.0 * zeta * math.sqrt(k * m)
    h = omega_h / omega0
    ball = particle("ball", m, 1.3 * d, velocity=tuple(speed * omega0 * d))  # A < 0.86 L
    spring = BodySprings.of([(0, -1)], 1.0, k, c)
    world = PhysicsWorld([ball], [spring, Drag(0.1 * c)], [], PhysicsSettings("rk4"))
    energies = [world.energies()["energy"]]
    for _ in range(20):
        world.step(h)
        energies.append(world.energies()["energy"])
    e = np.array(energies)
    assert np.all(np.diff(e) <= 1e-12 * (1.0 + e[0]))


@given(st.floats(0.0, 5.0), st.floats(0.0, 5.0), vec, vec, vec, vec)
def test_dissipative_terms_have_no_positive_power(c, k_drag, v0, w0, v1, w1):
    """Spring damping (k = 0) and drag only take energy: Σ F·v + τ·ω ≤ 0 at any state."""
    bodies = [box("a", 1.0, (0.2, 0.2, 0.2), (0, 0, 0), velocity=v0, omega=w0),
              box("b", 2.0, (0.2, 0.3, 0.2), (1, 0.3, 0), velocity=v1, omega=w1)]  # fmt: skip
    terms = [BodySprings.of([(0, 1)], 1.0, 0.0, c, local_a=(0.1, 0.2, 0.0),
                            local_b=(0.0, -0.1, 0.2)), Drag(k_drag, k_drag)]  # fmt: skip
    world = PhysicsWorld(bodies, terms)
    s = world.dyn.state(world.x, world.q, world.v, world.w)
    for term in terms:
        f, tau = term.wrench(s, 0.0)
        assert float(np.sum(f * world.v) + np.sum(tau * world.w)) <= 1e-12


def period(signal: np.ndarray, dt: float) -> float:
    """Mean period from the upward zero crossings (linear interpolation)."""
    up = np.flatnonzero((signal[:-1] < 0) & (signal[1:] >= 0))
    t = (up + signal[up] / (signal[up] - signal[up + 1])) * dt
    return float(np.mean(np.diff(t)))


def test_pendulum_of_one_joint_has_the_physical_pendulum_period():
    length, m, g, amp = 1.0, 1.0, 9.81, 0.05
    rod = box("rod", m, (0.02, length / 2, 0.02),
              (length / 2 * math.sin(amp), 1.0 - length / 2 * math.cos(amp), 0.0),
              orientation=(math.cos(amp / 2), 0.0, 0.0, math.sin(amp / 2)))  # fmt: skip
    world = PhysicsWorld([rod], [UniformGravity()], [point(0, -1, (0, length / 2, 0), (0, 1, 0))],
                         PhysicsSettings(iterations=4))  # fmt: skip
    dt = 4e-3
    xs = []
    for _ in range(1250):
        world.step(dt)
        xs.append(world.x[0, 0])
    i_pivot = rod.inertia[2] + m * (length / 2) ** 2
    expected = 2 * math.pi * math.sqrt(i_pivot / (m * g * length / 2))
    expected *= 1 + amp**2 / 16  # the finite-amplitude correction
    assert abs(period(np.array(xs), dt) - expected) < 2e-3 * expected
    assert world.trace.table("steps")["worst_position_error"].max() < 1e-5


def test_hinged_door_turns_as_torque_over_moment_about_the_hinge():
    frame = box("frame", math.inf, (0.05, 0.5, 0.05))
    door = box("door", 5.0, (0.4, 0.5, 0.02), (0.45, 0.0, 0.0))
    world = PhysicsWorld(
        [frame, door], [Torque(1, (0.0, 2.0, 0.0))],
        [hinge(1, 0, (-0.45, 0, 0), (0, 0, 0), (0, 1, 0), (0, 1, 0))], PhysicsSettings("rk4"),
    )  # fmt: skip
    t, n = 1.0, 1000
    for _ in range(n):
        world.step(t / n)
    angle = 2.0 * math.atan2(world.q[1, 2], world.q[1, 0])
    i_hinge = door.inertia[1] + 5.0 * 0.45**2
    assert abs(angle - 0.5 * 2.0 / i_hinge * t * t) < 0.01 * angle
    assert world.joint_errors()[0] < 1e-4


def test_block_on_a_slider_keeps_its_speed_along_the_rail():
    rail = box("rail", math.inf, (1.0, 0.02, 0.02))
    block = box("block", 1.0, (0.1, 0.1, 0.1), velocity=(0.7, 0.0, 0.0), omega=(0.0, 0.0, 0.0))
    world = PhysicsWorld([rail, block], [UniformGravity()],
                         [slider(1, 0, (0, 0, 0), (0, 0, 0), (1, 0, 0))])  # fmt: skip
    for _ in range(100):
        world.step(0.01)
    assert abs(world.x[1, 0] - 0.7) < 1e-9
    assert abs(world.x[1, 1]) < 1e-3 and abs(world.v[1, 0] - 0.7) < 1e-12


def test_cone_limit_holds_the_swing():
    torso = box("torso", math.inf, (0.2, 0.3, 0.1))
    arm = box("arm", 1.0, (0.2, 0.05, 0.05), (0.4, 0.3, 0.0), velocity=(0.0, -3.0, 0.0))
    limit = math.radians(30)
    world = PhysicsWorld(
        [torso, arm], [UniformGravity()],
        [point(1, 0, (-0.2, 0, 0), (0.2, 0.3, 0)), cone(0, 1, (1, 0, 0), (1, 0, 0), limit)],
        PhysicsSettings(iterations=20),
    )  # fmt: skip
    for _ in range(200):
        world.step(1 / 120)
    errors = world.trace.table("joints")
    cone_error = errors["position_error"][errors["joint"] == 1]
    assert cone_error.max() < math.radians(6) and cone_error[-50:].max() < math.radians(1)


@pytest.mark.parametrize("solver", ["impulses", "relax"])
def test_chain_solvers_converge_with_iterations(solver):
    """More iterations leave a smaller rod error on the swinging chain (its second second),
    for both solvers; sub-steps shrink it further."""
    from rtgp_lab.physics.worlds import chain_parts

    def worst(iterations: int, substeps: int = 1) -> tuple[float, float]:
        bodies, terms, joints = chain_parts()
        settings = PhysicsSettings(solver=solver, iterations=iterations, substeps=substeps)
        world = PhysicsWorld(bodies, terms, joints, settings)
        for _ in range(120):
            world.step(1 / 60)
        s = world.trace.table("steps")
        return (float(s["worst_position_error"][60:].max()),
                float(s["worst_velocity_error"][60:].max()))  # fmt: skip

    few, many, sub = worst(2), worst(16), worst(8, substeps=4)
    assert many[0] < 0.5 * few[0] and sub[0] < 0.5 * many[0]
    if solver == "impulses":
        assert many[1] < 0.1 * few[1]


def test_relax_rejects_rigid_joints():
    bodies = [box("a", 1.0, (1, 1, 1)), box("b", 1.0, (1, 1, 1), (3, 0, 0))]
    with pytest.raises(ValueError, match="relax solver projects distance and point joints"):
        PhysicsWorld(bodies, [], [hinge(0, 1, (1, 0, 0), (-1, 0, 0), (0, 0, 1), (0, 0, 1))],
                     PhysicsSettings(solver="relax"))  # fmt: skip


@pytest.mark.parametrize(
    ("joint", "message"),
    [
        (point(0, 5, (0, 0, 0), (0, 0, 0), name="elbow"), "joint 'elbow': joins bodies 0 and 5"),
        (distance(0, 0, 1.0), "joins body 0 to itself"),
        (distance(0, -1, 0.0), "length 0.0 must be finite and > 0"),
        (cone(0, -1, (1, 0, 0), (1, 0, 0), 4.0), "angle 4.0 must be in (0, π)"),
        (hinge(0, -1, (0, 0, 0), (0, 0, 0), (2, 0, 0), (1, 0, 0)), "is not a unit vector"),
        (point(0, -1, (0, float("nan"), 0), (0, 0, 0)), "local_a"),
    ],
)
def test_bad_joints_are_one_line(joint, message):
    with pytest.raises(ValueError) as info:
        PhysicsWorld([box("a", 1.0, (1, 1, 1))], [], [joint])
    assert message in str(info.value) and "\n" not in str(info.value)


def test_rigid_body_names_are_unique():
    with pytest.raises(ValueError, match="the name 'a' is used twice"):
        PhysicsWorld([box("a", 1.0, (1, 1, 1)), RigidBody("a", 1.0, (1, 1, 1))])


def test_a_resting_box_carries_its_weight_on_its_contacts():
    """After it settles, the ground's normal impulses per step sum to m g h (the weight
    over one step), spread over the four corners; the box stays within the slop."""
    from rtgp_lab.physics.contacts import SLOP
    from rtgp_lab.physics.worlds import stack_parts

    bodies, terms, joints = stack_parts(height=1)
    world = PhysicsWorld(bodies, terms, joints, PhysicsSettings(contacts=True))
    h = 1 / 60
    for _ in range(60):
        world.step(h)
    c = world.trace.step_table("contacts", 59)
    assert len(c["impulse"]) == 4
    assert math.isclose(float(c["impulse"].sum()), 1.0 * 9.81 * h, rel_tol=1e-3)
    assert float(c["depth"].max()) < SLOP and np.abs(world.v).max() < 1e-6


def test_a_small_pyramid_settles_and_replays():
    from rtgp_lab.physics.world import replay
    from rtgp_lab.physics.worlds import pyramid_parts

    world = PhysicsWorld(*pyramid_parts(base=3), PhysicsSettings(contacts=True, iterations=8))
    start = world.x.copy()
    for _ in range(40):
        world.step(1 / 60)
    assert np.linalg.norm(world.x - start, axis=1).max() < 0.02
    again = replay(world.trace)
    for name in ("contacts", "bodies", "steps"):
        for col, values in world.trace.table(name).items():
            assert np.array_equal(values, again.table(name)[col]), (name, col)
