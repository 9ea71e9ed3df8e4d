"""The World: restitution measured back from bounces, conservation, traces and the cost model."""

from __future__ import annotations

import math
import zipfile

import numpy as np
import pytest
import trimesh

from rtgp_lab.collision import (
    MID_OUTCOMES,
    World,
    WorldSettings,
    WorldTrace,
    box_body,
    mesh_body,
    sphere_body,
)
from rtgp_lab.collision.response import ResponseSettings
from rtgp_lab.geometry import quat_from_axis_angle
from rtgp_lab.trace.store import TraceError

GROUND_TOP = 0.0


def _ground(restitution: float = 1.0, friction: float = 0.5):
    return box_body([10, 0.5, 10], math.inf, [0, GROUND_TOP - 0.5, 0], restitution=restitution,
                    friction=friction)  # fmt: skip


def bounce(e: float, drop: float, dt: float, radius: float = 0.1) -> tuple[float, float, float]:
    """Drop a ball from height ``drop`` (its bottom above the ground); return (H, h, v_impact)
    with h the apex of the first rebound."""
    ball = sphere_body(radius, 1.0, [0, GROUND_TOP + radius + drop, 0], restitution=e)
    world = World([_ground(), ball])
    fall = math.sqrt(2 * drop / 9.81)
    steps = int(2.2 * fall / dt) + 10
    impact, v_impact, apex = None, 0.0, -math.inf
    for _ in range(steps):
        tables = world.step(dt)
        if impact is None and len(tables["impulses"]["impulse"]):
            impact = world.step_index
            v_impact = float(-tables["impulses"]["vn_before"][0])
            continue
        if impact is not None:
            if len(tables["impulses"]["impulse"]) and world.step_index > impact + 5:
                break  # the second impact
            apex = max(apex, float(world.position[1, 1]) - radius - GROUND_TOP)
    return drop, apex, v_impact


@pytest.mark.parametrize("e", [0.3, 0.8, 1.0])
def test_restitution_measured_back_from_a_bounce(e: float) -> None:
    """C_r = √(h/H) (the notes' bounce formula) recovers the ball's e.

    Tolerance: the step is discrete. The contact is seen up to one step late, so the ball
    is up to v dt below the ground; positional correction lifts it by 0.8 (depth − slop);
    semi-implicit Euler misplaces a free-flight apex by up to v dt / 2 and the impact speed
    by as much. Together |h − e²H| ≤ 2 v dt + slop, hence
        |√(h/H) − e| ≈ |h − e²H| / (2 e H) ≤ (2 v dt + slop) / (2 e H).
    """
    dt = 1.0 / 500.0
    slop = ResponseSettings().slop
    big_h, h, v = bounce(e, 1.0, dt)
    measured = math.sqrt(h / big_h)
    tolerance = (2 * v * dt + slop) / (2 * e * big_h)
    assert abs(measured - e) <= tolerance, (measured, e, tolerance)
    assert tolerance < 0.05  # the bound is informative: well below the spread of e tested


def test_elastic_spheres_conserve_momentum_and_energy() -> None:
    """No gravity, e = 1, μ = 0, an off-centre hit between spheres: Σ m v and the energy are
    kept (with friction the hit would also spin them up and dissipate some energy)."""
    settings = WorldSettings(gravity=(0.0, 0.0, 0.0), response=ResponseSettings(
        restitution_threshold=0.0))  # fmt: skip
    a = sphere_body(0.5, 2.0, [0, 0, 0], restitution=1.0, friction=0.0, velocity=[1.0, 0, 0])
    b = sphere_body(0.3, 0.5, [2.0, 0.4, 0.1], restitution=1.0, friction=0.0,
                    velocity=[-2.0, 0, 0])  # fmt: skip
    world = World([a, b], settings)
    p0 = (world.mass[:, None] * world.velocity).sum(axis=0)
    e0 = world.kinetic_energy()
    for _ in range(200):
        world.step(0.005)
    assert len(world.trace.table("impulses")["impulse"]) >= 1
    np.testing.assert_allclose((world.mass[:, None] * world.velocity).sum(axis=0), p0,
                               atol=1e-12)  # fmt: skip
    assert world.kinetic_energy() == pytest.approx(e0, rel=1e-9)
    assert not np.allclose(world.velocity[0], [1.0, 0, 0])  # they did collide


def test_free_spin_keeps_angular_momentum() -> None:
    """Between collisions L = I_w ω is constant (ω is re-derived from L after each turn)."""
    box = box_body([0.5, 0.2, 0.1], 1.0, [0, 0, 0], angular_velocity=[0.3, 2.0, 0.5])
    world = World([box], WorldSettings(gravity=(0.0, 0.0, 0.0)))
    l0 = world.inertia_world()[0] @ world.omega[0]
    for _ in range(300):
        world.step(0.01)
    np.testing.assert_allclose(world.inertia_world()[0] @ world.omega[0], l0, atol=1e-12)
    assert not np.allclose(world.omega[0], [0.3, 2.0, 0.5])  # ω itself precesses


@pytest.mark.parametrize(
    ("friction", "iterations", "tilt"), [(0.0, 10, 1e-9), (0.5, 10, 1e-7), (0.5, 30, 1e-9)]
)
def test_box_settles_on_the_ground(friction: float, iterations: int, tilt: float) -> None:
    """A box dropped flat with e = 0 comes to rest on its face, within the slop.

    Frictionless it stays square (tilt 1e-9). With friction the sweeps couple the four
    corners (a normal impulse at one corner turns the box, the others slip, friction answers):
    10 sweeps, started from zero every step, leave ω ~ 1e-8 rad/s, which turns the box by
    ~1e-8 rad in the 2 s; 30 sweeps converge (ω ~ 1e-17)."""
    box = box_body([0.5, 0.25, 0.5], 2.0, [0.1, 0.6, 0.0], restitution=0.0, friction=friction)
    settings = WorldSettings(response=ResponseSettings(iterations=iterations))
    world = World([_ground(0.0, friction), box], settings)
    for _ in range(240):
        world.step(1.0 / 120.0)
    assert abs(world.position[1, 1] - 0.25) < 2 * ResponseSettings().slop
    np.testing.assert_allclose(world.velocity[1], 0.0, atol=1e-6)
    np.testing.assert_allclose(np.abs(world.orientation[1]), [1, 0, 0, 0], atol=tilt)


def _scene() -> list:
    q = quat_from_axis_angle([1, 0, 1], 0.6)
    cube = trimesh.creation.box(extents=[0.6, 0.6, 0.6])
    return [
        _ground(0.5),
        box_body([0.3, 0.3, 0.3], 1.0, [0, 0.35, 0], orientation=q, restitution=0.5),
        sphere_body(0.25, 1.0, [0.1, 1.0, 0.05], restitution=0.7),
        sphere_body(0.2, 1.0, [2.0, 0.3, 0], restitution=0.7, velocity=[-1, 0, 0]),
        mesh_body(cube.vertices, cube.faces, 1.0, [-1.5, 0.31, 0.2], restitution=0.5),
        box_body([0.1, 0.1, 0.1], 0.5, [3.0, 3.0, 3.0]),
    ]


def _run(method: str, steps: int = 40) -> World:
    world = World(_scene(), WorldSettings(broad_phase=method))  # type: ignore[arg-type]
    for _ in range(steps):
        world.step(1.0 / 120.0)
    return world


@pytest.fixture(scope="module")
def sap_world() -> World:
    return _run("sap")


def test_broad_phase_methods_give_the_same_simulation(sap_world: World) -> None:
    """The broad phase only changes the cost: trajectories are identical."""
    for method in ("brute", "grid"):
        other = _run(method)
        np.testing.assert_array_equal(other.position, sap_world.position)
        np.testing.assert_array_equal(other.orientation, sap_world.orientation)
        assert other.trace.table("steps")["broad_tests"].sum() != 0


def test_trace_provenance_links_the_phases(sap_world: World) -> None:
    """mid rows = broad rows (same step, pair, bodies); every contact's pair was kept by the
    mid phase; impulses line up with contacts; triangle pairs belong to kept pairs."""
    t = sap_world.trace
    broad, mid = t.table("broad_pairs"), t.table("mid_phase")
    for col in ("step", "pair", "body_a", "body_b"):
        np.testing.assert_array_equal(broad[col], mid[col])
    kept = {(s, p) for s, p, o in zip(mid["step"], mid["pair"], mid["outcome"], strict=True)
            if o == 0}  # fmt: skip
    contacts, impulses = t.table("contacts"), t.table("impulses")
    assert len(contacts["pair"]) > 0
    assert {(s, p) for s, p in zip(contacts["step"], contacts["pair"], strict=True)} <= kept
    for col in ("step", "pair", "contact", "body_a", "body_b"):
        np.testing.assert_array_equal(contacts[col], impulses[col])
    tri = t.table("triangle_pairs")
    assert len(tri["pair"]) > 0
    assert {(s, p) for s, p in zip(tri["step"], tri["pair"], strict=True)} <= kept
    assert set(mid["outcome"].tolist()) <= set(MID_OUTCOMES)
    assert 3 not in mid["outcome"]  # the ground is the only static body


def test_cost_model_counts(sap_world: World) -> None:
    """n_v = broad + mid + BVH tests; n_u = every body on step 0, then the dynamic ones;
    n_p = triangle pairs tested + one per analytic pair that reached the narrow phase."""
    t = sap_world.trace
    steps = t.table("steps")
    np.testing.assert_array_equal(
        steps["n_v"], steps["broad_tests"] + steps["mid_tests"] + steps["bvh_tests"]
    )
    assert steps["n_u"][0] == 6 and np.all(steps["n_u"][1:] == 5)
    tri = t.table("triangle_pairs")
    tri_per_step = np.bincount(tri["step"], minlength=len(steps["step"]))
    assert np.all(steps["n_p"] >= tri_per_step)
    timings = t.table("timings")
    np.testing.assert_array_equal(timings["step"], steps["step"])
    for term in ("time_v", "time_p", "time_u"):
        assert np.all(timings[term] >= 0.0)


def test_trace_save_load_round_trip(sap_world: World, tmp_path) -> None:
    path = tmp_path / "world.npz"
    sap_world.trace.save(path)
    loaded = WorldTrace.load(path)
    for name, table in sap_world.trace.tables.items():
        if name == "timings":
            continue
        for col, values in table.items():
            np.testing.assert_array_equal(loaded.table(name)[col], values, err_msg=name + col)
    assert loaded.meta["bodies"][1]["kind"] == "box"
    assert not loaded.has_timings and sap_world.trace.has_timings  # left out by default
    again = tmp_path / "again.npz"
    loaded.save(again)
    assert again.read_bytes() == path.read_bytes()  # deterministic bytes


def test_trace_load_errors(sap_world: World, tmp_path) -> None:
    path = tmp_path / "world.npz"
    sap_world.trace.save(path)
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(path.read_bytes()[:200])
    with pytest.raises(TraceError, match=r"truncated|not a trace"):
        WorldTrace.load(truncated)
    foreign = tmp_path / "foreign.npz"
    with zipfile.ZipFile(foreign, "w") as zf:
        zf.writestr("meta.json", '{"format": "rtgp-trace", "schema_version": 1}')
    with pytest.raises(TraceError, match="rtgp-collision-trace"):
        WorldTrace.load(foreign)


def test_step_rejects_a_bad_dt() -> None:
    with pytest.raises(ValueError, match="dt"):
        World([_ground()]).step(0.0)


@pytest.mark.parametrize("dt", [1.0 / 60.0, 1.0 / 30.0])
def test_a_resting_ball_does_not_hop_at_large_steps(dt: float) -> None:
    """A bouncy ball (e = 0.8) resting on the ground stays at rest at 60 and 30 steps/s.

    Each step gravity gives it |g| dt towards the ground (0.16 and 0.33 m/s: above the
    0.1 m/s restitution threshold); with e applied to that it would hop (by 3 cm, at
    0.76 m/s, at dt = 1/60 before World.step raised the threshold to 2 |g| dt)."""
    ball = sphere_body(0.25, 1.0, [0.0, 0.25, 0.0], restitution=0.8)
    world = World([_ground(1.0), ball])
    heights, speeds = [], []
    for _ in range(120):
        world.step(dt)
        heights.append(world.position[1, 1])
        speeds.append(abs(world.velocity[1, 1]))
    assert max(abs(h - 0.25) for h in heights) <= ResponseSettings().slop
    assert max(speeds) <= 9.81 * dt
