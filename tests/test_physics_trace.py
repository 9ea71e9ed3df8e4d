"""The physics trace and ``rtgp physics``: replay equals the recording, two runs save the
same bytes, the stages and forces add up to what the step did, and bad input is one line,
exit 2, nothing written."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rtgp_lab.cli import main
from rtgp_lab.physics import METHODS
from rtgp_lab.physics.record import PhysicsTrace
from rtgp_lab.physics.rigid import STAGE_NAMES, UniformGravity
from rtgp_lab.physics.world import PhysicsSettings, PhysicsWorld, replay
from rtgp_lab.physics.worlds import WORLDS, make_world
from rtgp_lab.trace.store import TraceError, write_trace


def equal_traces(a: PhysicsTrace, b: PhysicsTrace) -> bool:
    return all(np.array_equal(a.table(t)[c], b.table(t)[c]) for t in a.tables for c in a.table(t))


#: Small worlds for the properties (the cloth has 342 springs: a test of its own below).
QUICK = ("pendulum", "chain", "ragdoll", "tumble", "hinge")


@st.composite
def runs(draw):
    name = draw(st.sampled_from(QUICK))
    solver = "relax" if name == "chain" and draw(st.booleans()) else "impulses"
    s = PhysicsSettings(
        method=draw(st.sampled_from(METHODS)), solver=solver,
        iterations=draw(st.integers(1, 4)), warm_start=draw(st.booleans()),
        substeps=draw(st.integers(1, 2)), renormalize=draw(st.booleans()),
    )  # fmt: skip
    return name, s, draw(st.integers(1, 4))


@settings(max_examples=25)
@given(runs())
def test_replay_equals_the_recording(run):
    name, s, steps = run
    world = make_world(name, s)
    for _ in range(steps):
        world.step(WORLDS[name].dt)
    assert equal_traces(world.trace, replay(world.trace))


@settings(max_examples=10)
@given(runs())
def test_two_runs_save_identical_bytes_and_load_back(tmp_path_factory, run):
    name, s, steps = run
    paths = []
    for k in range(2):
        world = make_world(name, s)
        for _ in range(steps):
            world.step(WORLDS[name].dt)
        path = tmp_path_factory.mktemp("t") / f"run{k}.npz"
        world.trace.save(path)
        paths.append(path)
    assert paths[0].read_bytes() == paths[1].read_bytes()
    loaded = PhysicsTrace.load(paths[0])
    assert equal_traces(loaded, world.trace)
    assert equal_traces(loaded, replay(loaded))


@pytest.mark.parametrize("method", METHODS)
def test_stages_and_forces_add_up_to_the_step(method):
    """RK4's k1..k4 (and every method's stages) are recorded with the state they were
    evaluated at; the terms' forces sum to m a of the stage, and for a world without joints
    the step is the method's formula applied to the recorded stages (RK4: the 1/6, 2/6, 2/6,
    1/6 weights)."""
    tumbling = make_world("tumble").bodies  # a spinning box
    world = PhysicsWorld(tumbling, [UniformGravity()], [], PhysicsSettings(method=method))
    h = 0.01
    world.step(h)
    st_ = world.trace.step_table("stages", 0)
    assert len(st_["stage"]) == len(STAGE_NAMES[method])
    forces = world.trace.step_table("forces", 0)
    m = world.bodies[0].mass
    for k in range(len(STAGE_NAMES[method])):
        f = forces["force_y"][forces["stage"] == k].sum()
        assert math.isclose(f, m * st_["a_y"][k], rel_tol=1e-14)
    b = world.trace.step_table("bodies", 0)
    if method == "rk4":
        v = [st_["v_y"][k] for k in range(4)]
        expected = b["x0_y"][0] + h / 6 * (v[0] + 2 * v[1] + 2 * v[2] + v[3])
        assert math.isclose(b["x1_y"][0], expected, rel_tol=1e-14)
        a = st_["a_y"]
        v1 = b["v0_y"][0] + h / 6 * (a[0] + 2 * a[1] + 2 * a[2] + a[3])
        assert math.isclose(b["v1_y"][0], v1, rel_tol=1e-14)
    assert int(world.trace.table("steps")["evaluations"][0]) == len(STAGE_NAMES[method])


def test_iterations_table_reads_as_convergence():
    world = make_world("chain", PhysicsSettings(iterations=6))
    world.step(1 / 60)
    world.step(1 / 60)
    it = world.trace.step_table("iterations", 1)
    assert len(it["joint"]) == 6 * len(world.joints)
    assert set(it["iteration"].tolist()) == set(range(6))


def test_cloth_runs_and_keeps_its_pins():
    world = make_world("cloth")
    for _ in range(20):
        world.step(WORLDS["cloth"].dt)
    assert world.joint_errors().max() < 1e-9
    assert world.trace.table("steps")["potential_spring"][-1] > 0


def test_foreign_and_damaged_files_are_trace_errors(tmp_path):
    world = make_world("pendulum")
    world.step(0.01)
    path = tmp_path / "p.npz"
    world.trace.save(path)
    data = path.read_bytes()
    (tmp_path / "cut.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(TraceError):
        PhysicsTrace.load(tmp_path / "cut.npz")
    write_trace(tmp_path / "c.npz", {"format": "rtgp-collision-trace", "schema_version": 3}, {})
    with pytest.raises(TraceError, match="expected 'rtgp-physics-trace'"):
        PhysicsTrace.load(tmp_path / "c.npz")


# --- rtgp physics ------------------------------------------------------------------------


def test_out_writes_the_trace_and_a_summary(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["physics", "chain", "--steps", "20", "--iterations", "4", "--correction", "split"]
    assert main([*argv, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    trace = PhysicsTrace.load(out / "physics.npz")
    s = trace.table("steps")
    assert trace.n_steps == 20 and trace.meta["settings"]["iterations"] == 4
    assert trace.meta["settings"]["correction"] == "split"
    assert f"worst |C| {s['worst_position_error'].max():.3g}" in text
    assert f"{int(s['evaluations'].sum())} evaluations" in text
    again = tmp_path / "again"
    assert main(["physics", str(out / "physics.npz"), "--out", str(again)]) == 0
    assert "equal to the recording" in capsys.readouterr().out
    assert (again / "physics.npz").read_bytes() == (out / "physics.npz").read_bytes()


def world_file(tmp_path, **change):
    meta = {
        "bodies": [
            {"name": "a", "mass": 1.0, "inertia": [1, 1, 1], "position": [0, 0, 0]},
            {"name": "b", "mass": 2.0, "inertia": [1, 1, 1], "position": [1, 0, 0]},
        ],
        "terms": [
            {"kind": "gravity", "g": [0, -9.81, 0]},
            {"kind": "springs", "ends": [[0, 1]], "rest_length": [1.0], "stiffness": [10.0]},
        ],
        "joints": [{"kind": "distance", "a": 0, "b": -1, "length": 1.0, "local_b": [0, 1, 0]}],
    }
    for path, value in change.items():
        section, index, key = path.split("__")
        meta[section][int(index)][key] = value
    p = tmp_path / "w.json"
    p.write_text(json.dumps(meta))
    return p


def test_a_world_file_runs(tmp_path, capsys):
    assert main(["physics", str(world_file(tmp_path)), "--steps", "5", "--out",
                 str(tmp_path / "o")]) == 0  # fmt: skip
    assert "w: 2 bodies, 1 joints, 2 force terms; 5 frames" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("edit", "args", "message"),
    [
        ({}, ["nowhere"], "world 'nowhere': expected a built-in world"),
        ({}, ["chain", "--method", "leapfrog"], "--method 'leapfrog': expected one of euler"),
        ({}, ["chain", "--solver", "magic"], "--solver 'magic': expected impulses or relax"),
        ({}, ["chain", "--correction", "x"], "--correction 'x': expected baumgarte or split"),
        ({}, ["chain", "--iterations", "0"], "--iterations '0': expected a whole number"),
        ({}, ["chain", "--baumgarte", "nan"], "--baumgarte 'nan': expected a number in [0, 1]"),
        ({}, ["chain", "--dt", "nan"], "--dt 'nan'"),
        ({"bodies__0__mass": -1.0}, [], "body 'a': mass -1.0 must be > 0"),
        ({"bodies__1__mass": float("nan")}, [], "body 'b': mass nan must be > 0"),
        ({"bodies__0__position": [0, float("nan"), 0]}, [], "body 'a': position"),
        ({"terms__1__rest_length": [0.0]}, [], "spring 0 has rest length 0.0: must be > 0"),
        ({"joints__0__b": 7}, [], "joins bodies 0 and 7, but the world has 2"),
        ({"joints__0__kind": "weld"}, [], "kind 'weld': expected one of distance"),
        ({"bodies__0__mas": 3}, [], "body 0: unknown field 'mas' (expected name, mass,"),
        ({"bodies__0__mass": "heavy"}, [], "body 'a': mass 'heavy': expected a number"),
    ],
)
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, edit, args, message):
    out = tmp_path / "out"
    argv = ["physics", *(args or [str(world_file(tmp_path, **edit))]), "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err, err
    assert not out.exists()


def test_list_and_the_screen_needs_a_terminal(capsys):
    assert main(["physics", "--list"]) == 0
    text = capsys.readouterr().out
    assert all(name in text for name in WORLDS)
    assert main(["physics", "chain"]) == 2
    assert "needs a terminal; --out DIR" in capsys.readouterr().err


def test_a_body_without_its_inertia_is_named(tmp_path, capsys):
    path = world_file(tmp_path)
    meta = json.loads(path.read_text())
    del meta["bodies"][1]["inertia"]
    path.write_text(json.dumps(meta))
    assert main(["physics", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "body 1: the field 'inertia' is required" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
