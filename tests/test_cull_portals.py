"""Portal culling (pipeline/portals.py, cull = portals, the built-in scene rooms): it never
culls a draw that owns a pixel of the frame (an id render of the whole scene is the
oracle: rendered alone, draws behind walls do have pixels), the image is the image without
culling bit for bit, the walk narrows a corridor's rectangles as the doors' own projections
do, and the trace records the walk per cell."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from rtgp_lab.cli import main
from rtgp_lab.geometry.camera import look_at, perspective
from rtgp_lab.pipeline.cull import cull_objects
from rtgp_lab.pipeline.frame import load_trace, render
from rtgp_lab.scene import SceneError, scene_from_dict, scene_to_dict
from rtgp_lab.scene.builtin import ROOM, rooms_scene
from rtgp_lab.scene.model import Camera, Cell, Material, Mesh, Portal, Scene

W, H = 96, 72


def _from(scene: Scene, eye: np.ndarray, target: np.ndarray) -> Scene:
    camera = Camera(look_at(eye, target, [0.0, 1.0, 0.0]),
                    perspective(math.radians(70.0), W / H, 0.2, 100.0))  # fmt: skip
    return replace(scene, camera=camera)


def _id_scene(scene: Scene) -> Scene:
    """Every draw unlit in a colour of its own (id + 1 in red and green)."""
    out = []
    for d, m in enumerate(scene.meshes):
        rgba = np.array([((d + 1) % 256) / 255, ((d + 1) // 256) / 255, 0.0, 1.0])
        out.append(replace(m, colors=np.tile(rgba, (len(m.positions), 1)), normals=None,
                           material=Material(shading="unlit")))  # fmt: skip
    return replace(scene, meshes=tuple(out), lights=())


def _owners(scene: Scene) -> set[int]:
    c = render(_id_scene(scene), W, H).color.astype(np.int64)
    ids = c[..., 0] + 256 * c[..., 1] - 1
    return set(np.unique(ids[ids >= 0]).tolist())


@pytest.mark.parametrize("seed", range(3))
def test_never_culls_a_draw_with_a_pixel(seed: int) -> None:
    """From a random eye in a random room: no draw that owns a pixel of the id render is
    culled, the culled frame is the plain one bit for bit, and the portals cull draws the
    frustum kept, some of which do put pixels in the frame when rendered alone (behind
    walls: only the cells make that call)."""
    rng = np.random.default_rng(seed)
    base = rooms_scene()
    room = base.cells[int(rng.integers(len(base.cells)))]
    eye = rng.uniform(room.lo + 0.5, room.hi - 0.5)
    target = eye + np.r_[rng.normal(size=3) * [1.0, 0.2, 1.0]]
    scene = _from(base, eye, target)
    record = cull_objects(scene, "portals")
    assert record.portal_culled is not None and record.portal_culled.any()
    assert not (set(np.flatnonzero(record.culled).tolist()) & _owners(scene))
    plain, culled = render(scene, W, H), render(scene, W, H, cull="portals")
    assert np.array_equal(plain.color, culled.color) and np.array_equal(plain.depth, culled.depth)
    behind_walls = 0
    for d in np.flatnonzero(record.portal_culled)[:12]:
        alone = replace(scene, meshes=(scene.meshes[d],), cells=(), portals=())
        behind_walls += render(alone, W, H).counters["fragments"] > 0
    assert behind_walls > 0


def _corridor(n: int) -> Scene:
    """n unit cells in a row along +x, a door in every wall between them, off centre by
    turns; the eye in the first, looking down the row."""
    cells = tuple(Cell(f"c{i}", np.array([i, 0.0, 0.0]), np.array([i + 1, 1.0, 1.0]))
                  for i in range(n))  # fmt: skip
    offsets = [0.35, 0.45, 0.3, 0.4, 0.35][: n - 1]
    door = np.array([[0.0, 0.2, 0.0], [0.0, 0.2, 0.3], [0.0, 0.6, 0.3], [0.0, 0.6, 0.0]])
    portals = tuple(Portal((i - 1, i), door + np.array([i, 0.0, z]))
                    for i, z in zip(range(1, n), offsets, strict=True))  # fmt: skip
    camera = Camera(look_at([0.1, 0.45, 0.5], [5.0, 0.45, 0.5], [0.0, 1.0, 0.0]),
                    perspective(math.radians(90.0), W / H, 0.05, 20.0))  # fmt: skip
    cube = Mesh("m", np.array([[1.5, 0.4, 0.5], [1.6, 0.4, 0.5], [1.5, 0.5, 0.5]]),
                np.array([[0, 1, 2]]))  # fmt: skip
    return Scene("corridor", camera, (cube,), cells=cells, portals=portals)


def test_walk_narrows_down_a_corridor() -> None:
    """Down a row of cells, cell k's rectangle is the screen cut by the NDC bounds of doors
    1..k, projected here by hand (clip = P V [p, 1], divided by w) and widened by the
    margin; each is inside the one before; the table has a row per cell, in walk order,
    with its depth."""
    scene = _corridor(6)
    record = cull_objects(scene, "portals")
    rows = record.portal_rows
    assert rows is not None
    assert rows["cell"].tolist() == list(range(6)) and rows["depth"].tolist() == list(range(6))
    assert rows["portal"].tolist() == [-1, 0, 1, 2, 3, 4]
    m = scene.camera.clip_from_view @ scene.camera.view_from_world
    expected = np.array([-1.0, 1.0, -1.0, 1.0])
    for k, portal in enumerate(scene.portals, start=1):
        clip = np.c_[portal.corners, np.ones(4)] @ m.T
        ndc = clip[:, :2] / clip[:, 3:]
        door = [ndc[:, 0].min() - 1e-5, ndc[:, 0].max() + 1e-5, ndc[:, 1].min() - 1e-5,
                ndc[:, 1].max() + 1e-5]  # fmt: skip
        expected = np.array([max(expected[0], door[0]), min(expected[1], door[1]),
                             max(expected[2], door[2]), min(expected[3], door[3])])  # fmt: skip
        got = np.array([rows[c][k] for c in ("x0", "x1", "y0", "y1")])
        if expected[0] > expected[1] or expected[2] > expected[3]:
            pytest.fail("the test corridor must stay open")
        assert got == pytest.approx(expected, abs=1e-12)
        before = np.array([rows[c][k - 1] for c in ("x0", "x1", "y0", "y1")])
        assert before[0] <= got[0] and got[1] <= before[1]
        assert before[2] <= got[2] and got[3] <= before[3]


def test_trace_tables_counters_and_roundtrip(tmp_path) -> None:
    """A primitives trace of the rooms holds the culling table's portal columns and the
    portals table; the counters equal a recount (triangles of the culled draws, cells in
    the table); a saved trace replays to the same culling; the scene's cells and portals
    survive scene_to_dict and back."""
    scene = rooms_scene()
    frame = render(scene, W, H, trace="primitives", cull="portals")
    plain = render(scene, W, H).counters
    assert frame.trace is not None
    table, walk = frame.trace.table("culling"), frame.trace.table("portals")
    c = frame.counters
    culled = np.flatnonzero(table["portal_culled"])
    assert c["objects_portal_culled"] == len(culled) > 0
    assert np.all(table["cell"][culled] >= 0)
    assert c["cells_reached"] == len(set(np.asarray(walk["cell"]).tolist())) >= 2
    assert c["triangles_not_submitted"] == plain["triangles"] - c["triangles"]
    path = tmp_path / "t.npz"
    frame.trace.save(path)
    again = load_trace(path).replay("primitives")
    assert np.array_equal(again.table("culling")["portal_culled"], table["portal_culled"])
    back = scene_from_dict(scene_to_dict(scene))
    assert [x.name for x in back.cells] == [x.name for x in scene.cells]
    assert all(np.array_equal(a.corners, b.corners) and a.cells == b.cells
               for a, b in zip(back.portals, scene.portals, strict=True))  # fmt: skip


def test_eye_in_no_cell_culls_nothing_by_portals() -> None:
    scene = _from(rooms_scene(), np.array([-5.0, 1.5, 4.0]), np.array([10.0, 1.5, 4.0]))
    record = cull_objects(scene, "portals")
    assert record.portal_culled is not None and not record.portal_culled.any()
    assert record.blocker == "the eye is in no cell"


def test_bad_cells_and_portals(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    cell = {"name": "a", "lo": [0, 0, 0], "hi": [1, 1, 1]}
    door = [[1, 0, 0], [1, 0, 1], [1, 1, 1]]
    cases: list[tuple[dict, str, str]] = [
        ({"cell": [cell], "portal": [{"cells": ["a", "b"], "corners": door}]},
         "portal[0].cells", "two different cell names (a)"),
        ({"cell": [cell, cell]}, "cell[1].name", "a name no other cell has"),
        ({"cell": [{**cell, "hi": [1, -1, 1]}]}, "cell[0].hi", "a corner above lo"),
        ({"cell": [cell, {**cell, "name": "b"}],
          "portal": [{"cells": ["a", "b"], "corners": door[:2]}]},
         "portal[0].corners", "3 or more corners"),
        ({"cell": [{**cell, "lo": [0, "x", 0]}]}, "cell[0].lo[1]", "number"),
    ]  # fmt: skip
    for d, where, expected in cases:
        with pytest.raises(SceneError) as caught:
            scene_from_dict(d)
        assert caught.value.path == where and expected in caught.value.expected
    toml = tmp_path / "bad.toml"
    toml.write_text(
        '[[cell]]\nname = "a"\nlo = [0, 0, 0]\nhi = [1, 1, 1]\n[[portal]]\n'
        'cells = ["a", "z"]\ncorners = [[1, 0, 0], [1, 0, 1], [1, 1, 1]]\n'
    )
    assert main(["render", str(toml), "--cull", "portals", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "portal[0].cells" in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()


def test_rooms_are_closed_but_for_the_doors() -> None:
    """The rooms scene's premise: every portal lies in a wall plane between its two cells'
    boxes (they share the face it is on), inside the face."""
    scene = rooms_scene()
    for p in scene.portals:
        a, b = (scene.cells[i] for i in p.cells)
        shared = np.isclose(a.hi, b.lo) | np.isclose(b.hi, a.lo)
        (axis,) = np.flatnonzero(shared)
        plane = a.hi[axis] if np.isclose(a.hi[axis], b.lo[axis]) else a.lo[axis]
        assert np.allclose(p.corners[:, axis], plane)
        assert np.all(p.corners >= np.minimum(a.lo, b.lo)) and np.all(p.corners <= a.hi + ROOM)
