"""Coulomb friction in the impulse response, against closed forms.

A body sliding on level ground with speed v0 feels the friction force μ m g against its
motion (the notes' F_k = μ_k F_⊥, with F_⊥ = m g), so it decelerates at a = μ g and stops
after t = v0 / (μ g), having slid v0² / (2 μ g). On a slope of angle θ gravity pulls it down
the slope with m g sin θ and presses it on with m g cos θ: it stays put while
tan θ ≤ μ (one μ, static = kinetic), else it accelerates at g (sin θ − μ cos θ). A solid
sphere (I = 2/5 m r²) thrown without spin slides while friction slows it and spins it up;
its angular momentum about the contact point is kept (friction acts there, gravity and the
normal impulse are vertical through it), so it rolls from v = 5/7 v0 on, after
t = 2 v0 / (7 μ g). In general with spin ω0 about the rolling axis (ω_z, rolling in +x has
ω_z = −v/r), v = (5 v0 − 2 r ω0)/7 once the slip v + ω_z r, which friction shrinks by
(7/2) μ g per second, reaches 0.

The discrete step (semi-implicit Euler: velocity first, then position) turns the stopping
distance into the sum Σ v_k dt of the speeds after each step, v_k = v0 − k μ g dt, which is
v0²/(2 μ g) − v0 dt/2 + μ g dt² f(1 − f)/2 with f the fraction of a step left at the stop:
|d − (v0²/(2 μ g) − v0 dt/2)| ≤ μ g dt²/8.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import example, given, note
from hypothesis import strategies as st

from rtgp_lab.collision import World, WorldSettings, box_body, resolve_contacts, sphere_body
from rtgp_lab.collision.response import ResponseSettings
from rtgp_lab.collision.worlds import WORLDS, make_world, simulate
from rtgp_lab.geometry import quat_from_axis_angle, quat_to_matrix
from tests.strategies import unit_axes, vectors3
from tests.test_collision_response import NO_THRESHOLD, _momenta, rigid_body

G = 9.81
#: Bodies start sunk this far into their support (well inside the 1 mm slop): the contact is
#: found from the first step and positional correction never moves them.
SINK = 1e-6


def _level_ground(mu: float) -> object:
    return box_body([20, 0.5, 20], math.inf, [0, -0.5, 0], restitution=0.0, friction=mu,
                    name="ground")  # fmt: skip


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


def test_a_vertical_bounce_is_not_changed_by_friction() -> None:
    """The built-in bounce (a ball dropped straight down) has no slip: with μ = 0.5 (the
    default) its trace equals the frictionless one bit for bit, so every restitution figure
    stays as it was."""
    spec = WORLDS["bounce"]
    frictionless = World([dataclasses.replace(b, friction=0.0) for b in spec.bodies()])
    with_friction = make_world("bounce")
    assert all(b.friction == 0.5 for b in with_friction.bodies)
    for world in (frictionless, with_friction):
        simulate(world, 200, spec.dt)
    for table in ("bodies", "impulses"):
        for col, values in frictionless.trace.table(table).items():
            if col != "friction":
                np.testing.assert_array_equal(with_friction.trace.table(table)[col], values, col)
    assert np.all(with_friction.trace.table("impulses")["jt"] == 0.0)


def _slide(mu: float, v0: float, dt: float) -> tuple[np.ndarray, np.ndarray, World]:
    """A box launched along x on level ground; (x, v_x) after every step until it stopped."""
    h = 0.1
    box = box_body([0.2, h, 0.2], 1.0, [0, h - SINK, 0], restitution=0.0, friction=mu,
                   velocity=[v0, 0, 0], name="box")  # fmt: skip
    world = World([_level_ground(mu), box])
    x, v = [], []
    for _ in range(int(1.2 * v0 / (mu * G) / dt) + 2):
        world.step(dt)
        x.append(world.position[1, 0])
        v.append(world.velocity[1, 0])
    return np.array(x), np.array(v), world


@pytest.mark.parametrize(("mu", "dt"), [(0.3, 1 / 120), (0.5, 1 / 240), (0.8, 1 / 60)])
def test_a_sliding_box_decelerates_at_mu_g_and_stops_after_v0_squared_over_2_mu_g(
    mu: float, dt: float
) -> None:
    """a = μ g while it slides (every point on the cone's edge), the stop within a step of
    v0/(μ g), the distance v0²/(2 μ g) − v0 dt/2 within μ g dt²/8 (module docstring) and so
    within v0 dt of v0²/(2 μ g); then it sticks."""
    v0 = 2.0
    x, v, world = _slide(mu, v0, dt)
    moving = np.flatnonzero(v > 1e-6)
    stop = int(moving[-1]) + 1  # the step that stopped it
    # While every corner slides, the friction impulse is μ Σ j exactly (the cone's edge) and
    # Σ j is the m g dt that holds the box up, to the ~1e-5 by which the four corners'
    # sweeps leave it rocking. (The last sliding step ends within a step of rest: there the
    # corners are not all on the cone's edge any more.)
    slowing = -np.diff(np.r_[v0, v[: stop - 1]]) * box_mass(world)
    imp = world.trace.table("impulses")
    normal = np.bincount(imp["step"], weights=imp["impulse"])[: stop - 1]
    np.testing.assert_allclose(slowing, mu * normal, rtol=1e-9)
    np.testing.assert_allclose(slowing / dt, mu * G, rtol=1e-4)
    assert abs((stop + 1) * dt - v0 / (mu * G)) <= dt
    distance, closed_form = float(x[stop]), v0**2 / (2 * mu * G)
    assert abs(distance - (closed_form - v0 * dt / 2)) <= mu * G * dt**2 / 8 + 1e-6
    assert abs(distance - closed_form) <= v0 * dt
    assert imp["sliding"][imp["step"] < stop - 1].all()
    assert not imp["sliding"][imp["step"] >= stop].any()
    assert abs(float(x[-1]) - distance) < 1e-6  # at rest from then on


def test_without_friction_the_box_keeps_sliding() -> None:
    """μ = 0: no horizontal impulse at all, v stays v0 exactly (the frictionless result)."""
    box = box_body([0.2, 0.1, 0.2], 1.0, [0, 0.1 - SINK, 0], restitution=0.0, friction=0.0,
                   velocity=[2.0, 0, 0])  # fmt: skip
    world = World([_level_ground(0.0), box])
    for _ in range(120):
        world.step(1 / 120)
    assert world.velocity[1, 0] == 2.0
    assert not world.trace.table("impulses")["jt"].any()


def box_mass(world: World) -> float:
    return float(world.mass[1])


def _incline(theta: float, mu: float, steps: int, dt: float) -> tuple[np.ndarray, World]:
    """A box resting on a static slab tilted by theta about z; its position along the slope
    (down positive) and speed down the slope after every step."""
    q = quat_from_axis_angle([0, 0, 1], theta)
    up = quat_to_matrix(q) @ np.array([0.0, 1.0, 0.0])
    down = quat_to_matrix(q) @ np.array([-1.0, 0.0, 0.0])
    h = 0.1
    slope = box_body([5, 0.5, 5], math.inf, -0.5 * up, orientation=q, restitution=0.0,
                     friction=mu, name="slope")  # fmt: skip
    box = box_body([0.2, h, 0.2], 1.0, (h - SINK) * up, orientation=q, restitution=0.0,
                   friction=mu, name="box")  # fmt: skip
    world = World([slope, box])
    out = []
    for _ in range(steps):
        world.step(dt)
        out.append((world.position[1] @ down, world.velocity[1] @ down))
    return np.array(out), world


@pytest.mark.parametrize(("degrees", "mu"), [(20.0, 0.5), (10.0, 0.2)])
def test_a_box_on_a_slope_stays_when_tan_theta_is_below_mu(degrees: float, mu: float) -> None:
    """tan 20° = 0.36 < 0.5, tan 10° = 0.18 < 0.2: after landing (10 steps) it moves less
    than 10 µm in a second and every point sticks."""
    theta, dt = math.radians(degrees), 1 / 240
    assert math.tan(theta) < mu
    s, world = _incline(theta, mu, 250, dt)
    assert abs(s[-1, 0] - s[9, 0]) < 1e-5
    imp = world.trace.table("impulses")
    assert not imp["sliding"][imp["step"] >= 10].any()


@pytest.mark.parametrize(("degrees", "mu"), [(35.0, 0.5), (30.0, 0.3), (10.0, 0.1)])
def test_a_box_on_a_steeper_slope_accelerates_at_g_sin_minus_mu_cos(
    degrees: float, mu: float
) -> None:
    """tan θ > μ: dv/dt = g (sin θ − μ cos θ) down the slope, every point sliding."""
    theta, dt = math.radians(degrees), 1 / 240
    assert math.tan(theta) > mu
    s, world = _incline(theta, mu, 240, dt)
    expected = G * (math.sin(theta) - mu * math.cos(theta))
    np.testing.assert_allclose(np.diff(s[10:, 1]) / dt, expected, rtol=1e-6)
    imp = world.trace.table("impulses")
    assert imp["sliding"][imp["step"] >= 10].all()


@pytest.mark.parametrize(
    ("mu", "v0", "radius", "spin", "dt"),
    [
        (0.5, 2.0, 0.1, 0.0, 1 / 240),  # thrown sliding, no spin: 5/7 v0
        (0.2, 3.0, 0.25, 0.0, 1 / 120),
        (0.5, 2.0, 0.1, 10.0, 1 / 240),  # backspin ω0 = v0/(2r): 4/7 v0
        (0.5, 2.0, 0.1, -40.0, 1 / 240),  # topspin ω0 = −2 v0/r: faster, 9/7 v0
    ],
)
def test_a_sliding_ball_rolls_at_five_sevenths(
    mu: float, v0: float, radius: float, spin: float, dt: float
) -> None:
    """Rolling (no slip at the contact point) from v = (5 v0 − 2 r ω0)/7 on (5/7 v0 without
    spin),
    reached within a step of t = 2 |v0 + ω0 r| / (7 μ g), then kept (no rolling
    resistance). Tolerance: the contact point is SINK/2 inside the ball, so the lever arm
    is r − SINK/2 and v is off by ~(2/7)(SINK/r) v0 (~3e-6 relative)."""
    ball = sphere_body(radius, 1.0, [0, radius - SINK, 0], restitution=0.0, friction=mu,
                       velocity=[v0, 0, 0], angular_velocity=[0, 0, spin])  # fmt: skip
    world = World([_level_ground(mu), ball])
    slip0 = v0 + spin * radius
    t_roll = 2 * abs(slip0) / (7 * mu * G)
    rolled = None
    for k in range(int(2 * t_roll / dt) + 2):
        slip = world.step(dt)["impulses"]["vt_after"]  # at the contact point, after the step
        if rolled is None and slip[0] < 1e-9 * v0:
            rolled = (k + 1) * dt, float(world.velocity[1, 0])
    assert rolled is not None
    t, v = rolled
    assert abs(t - t_roll) <= dt
    assert v == pytest.approx((5 * v0 - 2 * radius * spin) / 7, rel=1e-5)
    assert world.velocity[1, 0] == pytest.approx(v, rel=1e-12)  # it keeps rolling


def test_pile_impulses_obey_the_cone() -> None:
    """Every point of the pile (boxes, balls, meshes, walls): μ = √(μ_a μ_b), j_t ⊥ n,
    |j_t| ≤ μ j, and |j_t| = μ j where it slides; friction settles the pile (it ends with
    less kinetic energy than without friction)."""
    world = make_world("pile")
    simulate(world, 90, WORLDS["pile"].dt)
    imp, c = world.trace.table("impulses"), world.trace.table("contacts")
    mu = np.array([b.friction for b in world.bodies])
    np.testing.assert_array_equal(imp["friction"], np.sqrt(mu[imp["body_a"]] * mu[imp["body_b"]]))
    jt = np.stack([imp[f"jt_{x}"] for x in "xyz"], axis=1)
    normal = np.stack([c[f"normal_{x}"] for x in "xyz"], axis=1)
    np.testing.assert_allclose(np.linalg.norm(jt, axis=1), imp["jt"], rtol=1e-15, atol=0)
    np.testing.assert_allclose(np.sum(jt * normal, axis=1), 0.0, atol=1e-12)
    cone = imp["friction"] * imp["impulse"]
    assert np.all(imp["jt"] <= cone * (1 + 1e-12) + 1e-15)
    np.testing.assert_allclose(imp["jt"][imp["sliding"]], cone[imp["sliding"]], rtol=1e-12)
    assert (~imp["sliding"]).any() and imp["sliding"].any()
    frictionless = World([dataclasses.replace(b, friction=0.0) for b in world.bodies])
    simulate(frictionless, 90, WORLDS["pile"].dt)
    assert world.kinetic_energy() < frictionless.kinetic_energy()


def test_bodies_check_their_friction() -> None:
    with pytest.raises(ValueError, match="friction must be finite and ≥ 0"):
        sphere_body(0.1, 1.0, [0, 0, 0], friction=-0.1)
    with pytest.raises(ValueError, match="friction"):
        box_body([0.1, 0.1, 0.1], 1.0, [0, 0, 0], friction=math.inf)
    settings = WorldSettings(response=ResponseSettings(iterations=1))
    # With a single sweep friction acts in it (otherwise from the second sweep on).
    ball = sphere_body(0.1, 1.0, [0, 0.1 - SINK, 0], velocity=[1.0, 0, 0])
    world = World([_level_ground(0.5), ball], settings)
    world.step(1 / 120)
    assert world.trace.table("impulses")["jt"][0] > 0.0
