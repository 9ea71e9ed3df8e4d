"""Collision traces that stand alone: bodies rebuilt from their descriptions, the volumes the
phases used, exact replay, identical bytes for the same world, clear errors for bad files.

Oracles: the broad-phase pairs of every step are recomputed by an all-pairs numpy interval
test over the recorded volumes table (not the numba kernels); replay is compared with the
original tables column by column; two independent runs are compared byte for byte.
"""

from __future__ import annotations

import json
import math
import zipfile

import numpy as np
import pytest
import trimesh

from rtgp_lab.collision import (
    Body,
    World,
    WorldSettings,
    WorldTrace,
    box_body,
    mesh_body,
    sphere_body,
)
from rtgp_lab.collision.record import TABLES
from rtgp_lab.collision.world import replay
from rtgp_lab.geometry import quat_from_axis_angle
from rtgp_lab.trace.store import TraceError

STEPS = 40
DT = 1 / 120


def _bodies() -> list[Body]:
    rock = trimesh.creation.icosphere(subdivisions=1, radius=0.3)
    q = quat_from_axis_angle([1, 2, 0.5], 0.7)
    return [
        box_body([4, 0.5, 4], math.inf, [0, -0.5, 0], name="ground"),
        box_body([0.2, 0.3, 0.25], 1.5, [0.1, 0.5, 0], orientation=q, name="crate"),
        sphere_body(0.2, 0.8, [0.15, 1.2, 0.05], restitution=0.7, friction=0.3, name="ball"),
        mesh_body(rock.vertices, rock.faces, 2.0, [-1.0, 0.4, 0.3], orientation=q, name="rock"),
        sphere_body(0.15, 1.0, [2.5, 2.5, 2.5], velocity=[-1, 0, 0], name="far"),
    ]


def _run(method: str = "sap") -> World:
    world = World(_bodies(), WorldSettings(broad_phase=method), name="test")  # type: ignore[arg-type]
    for _ in range(STEPS):
        world.step(DT)
    return world


@pytest.fixture(scope="module")
def world() -> World:
    return _run()


def _assert_tables_equal(a: WorldTrace, b: WorldTrace) -> None:
    for name in TABLES:
        if name == "timings":
            continue
        for col, values in a.table(name).items():
            np.testing.assert_array_equal(b.table(name)[col], values, err_msg=f"{name}.{col}")


def test_bodies_rebuild_exactly_from_their_descriptions() -> None:
    """from_description(describe(b)) has b's shape, mass properties, state and volumes, bit
    for bit, also through JSON."""
    for body in _bodies():
        again = Body.from_description(json.loads(json.dumps(body.describe())))
        assert (again.kind, again.name, again.mass, again.radius, again.friction) == (
            body.kind,
            body.name,
            body.mass,
            body.radius,
            body.friction,
        )
        for attr in (
            "half_extents",
            "vertices",
            "faces",
            "inertia",
            "position",
            "orientation",
            "velocity",
            "angular_velocity",
        ):
            np.testing.assert_array_equal(getattr(again, attr), getattr(body, attr), attr)
        np.testing.assert_array_equal(again.local_sphere[0], body.local_sphere[0])
        assert again.local_sphere[1] == body.local_sphere[1]
        for x, y in zip(again.local_obb, body.local_obb, strict=True):
            np.testing.assert_array_equal(x, y)


def test_bad_descriptions_are_value_errors() -> None:
    d = _bodies()[3].describe()
    with pytest.raises(ValueError, match="lacks 'faces'"):
        Body.from_description({k: v for k, v in d.items() if k != "faces"})
    with pytest.raises(ValueError, match="kind"):
        Body.from_description({**d, "kind": "torus"})
    with pytest.raises(ValueError, match="lacks 'friction'"):
        Body.from_description({k: v for k, v in d.items() if k != "friction"})
    with pytest.raises(ValueError, match="friction must be finite"):
        Body.from_description({**d, "friction": -1.0})
    with pytest.raises(ValueError, match="index the vertices"):
        Body.from_description({**d, "faces": [[0, 1, 999]]})
    with pytest.raises(ValueError, match="position must have shape"):
        Body.from_description({**d, "position": [0, 1]})


def test_volumes_are_the_ones_the_broad_phase_used(world: World) -> None:
    """Every step: brute force over the recorded AABBs (closed intervals, all n(n−1)/2 pairs)
    gives exactly the broad_pairs rows of that step; n_u = the rows marked updated."""
    t = world.trace
    n = len(world.bodies)
    i, j = np.triu_indices(n, k=1)
    steps = t.table("steps")
    for s in range(t.n_steps):
        v = t.step_table("volumes", s)
        np.testing.assert_array_equal(v["body"], np.arange(n))
        lo = np.stack([v[f"aabb_lo_{c}"] for c in "xyz"], axis=1)
        hi = np.stack([v[f"aabb_hi_{c}"] for c in "xyz"], axis=1)
        overlap = ((lo[i] <= hi[j]) & (lo[j] <= hi[i])).all(axis=1)
        expected = np.stack([i[overlap], j[overlap]], axis=1)
        b = t.step_table("broad_pairs", s)
        np.testing.assert_array_equal(np.stack([b["body_a"], b["body_b"]], axis=1), expected)
        assert v["updated"].sum() == steps["n_u"][s]
    assert t.table("broad_pairs")["step"].size > STEPS  # the pairs are not trivially empty


def test_volumes_follow_the_poses(world: World) -> None:
    """The bounding sphere is the pose applied to the body-space sphere: c_w = x + R c."""
    from rtgp_lab.geometry import quat_to_matrix

    t = world.trace
    for s in (0, 17, STEPS - 1):
        x, q = t.poses(s)
        v = t.step_table("volumes", s)
        for b, body in enumerate(world.bodies):
            c = x[b] + quat_to_matrix(q[b]) @ body.local_sphere[0]
            got = np.array([v[f"sphere_{a}"][b] for a in "xyz"])
            np.testing.assert_allclose(got, c, atol=1e-12)
            assert v["sphere_radius"][b] == body.local_sphere[1]


def test_bodies_table_holds_the_state_at_the_end_of_each_step() -> None:
    """Row s of the bodies table = the world's state right after step s, even though the
    world later changes its state arrays in place (the trace keeps copies)."""
    world = World(_bodies())
    after = []
    for _ in range(12):
        world.step(DT)
        after.append(
            [a.copy() for a in (world.position, world.orientation, world.velocity, world.omega)]
        )
    for s, (x, q, v, w) in enumerate(after):
        b = world.trace.step_table("bodies", s)
        for prefix, state, comps in (
            ("position", x, "xyz"),
            ("orientation", q, "wxyz"),
            ("velocity", v, "xyz"),
            ("omega", w, "xyz"),
        ):
            got = np.stack([b[f"{prefix}_{c}"] for c in comps], axis=1)
            np.testing.assert_array_equal(got, state, err_msg=f"step {s} {prefix}")


def test_replay_of_a_saved_trace_equals_the_original(world: World, tmp_path) -> None:
    """Load the file, rebuild the world from it alone, re-run the recorded steps: every
    table equals the original's; half a replay equals the first half."""
    path = tmp_path / "w.npz"
    world.trace.save(path)
    loaded = WorldTrace.load(path)
    assert loaded.meta["name"] == "test" and not loaded.has_timings
    again = replay(loaded)
    _assert_tables_equal(world.trace, again)
    assert again.has_timings  # a replay measures its own times
    half = replay(loaded, steps=STEPS // 2)
    assert half.n_steps == STEPS // 2
    rows = world.trace.rows("contacts", STEPS // 2)
    np.testing.assert_array_equal(
        half.table("contacts")["depth"], world.trace.table("contacts")["depth"][: rows.start]
    )


def test_same_world_saved_twice_gives_identical_bytes(world: World, tmp_path) -> None:
    """Two independent runs of the same world, saved: the same bytes (no wall times inside);
    with timings=True the file holds them and loads them back."""
    a, b = tmp_path / "a.npz", tmp_path / "b.npz"
    world.trace.save(a)
    _run().trace.save(b)
    assert a.read_bytes() == b.read_bytes()
    with zipfile.ZipFile(a) as zf:
        assert not any(n.startswith("timings/") for n in zf.namelist())
    timed = tmp_path / "timed.npz"
    world.trace.save(timed, timings=True)
    loaded = WorldTrace.load(timed)
    assert loaded.has_timings
    np.testing.assert_array_equal(
        loaded.table("timings")["time_p"], world.trace.table("timings")["time_p"]
    )


def test_rows_of_a_step(world: World) -> None:
    t = world.trace
    for name in ("contacts", "volumes", "mid_phase"):
        col = t.table(name)["step"]
        for s in (0, 5, STEPS - 1):
            assert np.all(col[t.rows(name, s)] == s)
            assert t.rows(name, s).stop - t.rows(name, s).start == int((col == s).sum())
    with pytest.raises(IndexError, match=r"steps 0\.\.39"):
        t.rows("contacts", STEPS)


def _rewrite(src, dst, meta_change=None, drop=()):
    """Copy a trace file, editing meta.json and leaving out members."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for name in zin.namelist():
            if any(name.startswith(d) for d in drop):
                continue
            data = zin.read(name)
            if name == "meta.json" and meta_change is not None:
                meta = json.loads(data)
                meta_change(meta)
                data = json.dumps(meta).encode()
            zout.writestr(name, data)


def test_old_foreign_and_corrupt_files_are_trace_errors(world: World, tmp_path) -> None:
    path = tmp_path / "w.npz"
    world.trace.save(path)
    old = tmp_path / "old.npz"
    _rewrite(path, old, lambda m: m.update(schema_version=1))
    with pytest.raises(TraceError, match="schema version 1 is not supported"):
        WorldTrace.load(old)
    before_friction = tmp_path / "v2.npz"
    _rewrite(path, before_friction, lambda m: m.update(schema_version=2))
    with pytest.raises(TraceError, match="schema version 2 is not supported"):
        WorldTrace.load(before_friction)
    no_volumes = tmp_path / "no_volumes.npz"
    _rewrite(path, no_volumes, drop=("volumes/",))
    with pytest.raises(TraceError, match="lacks the tables volumes"):
        WorldTrace.load(no_volumes)
    bad_body = tmp_path / "bad_body.npz"
    _rewrite(path, bad_body, lambda m: m["bodies"][3].pop("vertices"))
    with pytest.raises(TraceError, match="lacks 'vertices'"):
        WorldTrace.load(bad_body)
    bad_settings = tmp_path / "bad_settings.npz"
    _rewrite(path, bad_settings, lambda m: m["settings"].update(broad_phase="octree"))
    with pytest.raises(TraceError, match="broad_phase"):
        WorldTrace.load(bad_settings)
    extra_body = tmp_path / "extra.npz"
    _rewrite(path, extra_body, lambda m: m["bodies"].append(m["bodies"][1]))
    with pytest.raises(TraceError, match="volumes"):
        WorldTrace.load(extra_body)
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    with pytest.raises(TraceError, match=r"truncated\.npz"):
        WorldTrace.load(truncated)
