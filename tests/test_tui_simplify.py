"""The simplification screen: stepping its keys walks the recorded collapses forward and
back (Textual's pilot), the mesh at step k is the input with k collapses applied (a
brute-force replay that merges vertices by the record's edges alone), the panels show the
record's numbers, and ``rtgp simplify`` refuses bad input in one line."""

from __future__ import annotations

import re

import numpy as np
import pytest
from test_tui import drive
from textual.pilot import Pilot

from rtgp_lab.cli import main
from rtgp_lab.mesh.shapes import torus_slab
from rtgp_lab.mesh.simplify import Simplification, simplify_recorded
from rtgp_lab.scene.meshes import icosphere, plane
from rtgp_lab.tui.simplify.app import SimplifyApp
from rtgp_lab.tui.simplify.model import SimplifyModel
from rtgp_lab.tui.widgets.text_view import TextView


def _icosphere():
    m = icosphere(2)
    return m.positions, m.indices


def _plane():
    m = plane((2.0, 1.0), (6, 4))  # a boundary: its rim collapses remove one face
    return m.positions, m.indices


#: name -> (the mesh, the target faces)
MESHES = {
    "icosphere": (_icosphere, 60),
    "plane": (_plane, 12),
    "two_torus": (lambda: torus_slab(2), 40),
}


@pytest.fixture(scope="module", params=list(MESHES))
def case(request):
    make, target = MESHES[request.param]
    vertices, faces = make()
    record = simplify_recorded(vertices, faces, target)
    assert len(record.collapses) > 6
    return vertices, faces, record


def brute_force(vertices, faces, record: Simplification, k: int):
    """The mesh after the first k collapses, from the edges and positions alone: every
    vertex follows its merges to the vertex that absorbed it, a face dies once two of its
    corners meet, the survivors are compacted in input order."""
    pos = np.array(vertices, dtype=np.float64)
    owner = np.arange(len(pos))
    for c in record.collapses[:k]:
        owner[owner == c.remove] = c.keep
        pos[c.keep] = c.position
    tri = owner[np.asarray(faces)]
    live = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    kept = tri[live]
    used = np.unique(kept)
    new = np.full(len(pos), -1)
    new[used] = np.arange(len(used))
    return pos[used], new[kept]


def numbers(text: str) -> list[float]:
    return [float(v) for v in re.findall(r"[-+]?\d+\.?\d*(?:e[-+]?\d+)?", text)]


def test_the_mesh_at_every_step_is_k_collapses_replayed(case):
    vertices, faces, record = case
    m = SimplifyModel(vertices, faces, record)
    for k in range(len(record.collapses) + 1):
        m.step_to(k)
        v, f = m.mesh()
        bv, bf = brute_force(vertices, faces, record, k)
        np.testing.assert_array_equal(f, bf)
        np.testing.assert_array_equal(v, bv)
        assert len(f) == m.face_counts[k]
    # The last step is what the simplification's own loop left.
    np.testing.assert_array_equal(m.mesh()[1], record.faces)
    np.testing.assert_array_equal(m.mesh()[0], record.vertices)


def test_keys_step_forward_and_back(case):
    vertices, faces, record = case
    model = SimplifyModel(vertices, faces, record, "mesh")
    app = SimplifyApp(model)
    k = min(7, len(record.collapses))

    async def body(pilot: Pilot, app: SimplifyApp) -> None:
        m = app.model
        await pilot.press(*["n"] * k)
        assert m.step == k and f"collapse {k}/{m.n_collapses}" in app.status_line
        c = record.collapses[k - 1]
        panel = app.query_one("#collapse", TextView).plain
        edge = next(x for x in panel.splitlines() if x.startswith("edge (v_a, v_b)"))
        assert numbers(edge.split("=")[1])[:2] == [c.keep, c.remove]
        cost = next(x for x in panel.splitlines() if x.startswith("cost"))
        assert numbers(cost.split("=")[1])[0] == pytest.approx(c.cost, rel=1e-5, abs=1e-300)
        new = next(x for x in panel.splitlines() if x.startswith("v̄ ="))
        np.testing.assert_allclose(numbers(new.split("=")[1])[:3], c.position, rtol=1e-4,
                                   atol=1e-4 * np.abs(vertices).max())  # fmt: skip
        removed = next(x for x in panel.splitlines() if x.startswith("faces removed"))
        assert tuple(int(x) for x in numbers(removed.split(":")[1])) == c.faces_removed
        stats = app.query_one("#stats", TextView).plain
        v, f = brute_force(vertices, faces, record, k)
        assert f"faces {len(f)} " in stats and f"vertices {len(v)} " in stats
        await pilot.press(*["N"] * k)
        assert m.step == 0
        assert np.array_equal(m.pos, np.asarray(vertices, dtype=np.float64))
        assert np.array_equal(m.tri, faces) and m.alive.all()
        await pilot.press("N")
        assert m.step == 0 and "at the input" in app.status_line
        await pilot.press("G")
        assert m.step == m.n_collapses
        np.testing.assert_array_equal(m.mesh()[1], record.faces)
        await pilot.press("n")
        assert "at the result" in app.status_line
        await pilot.press("g")
        assert m.step == 0 and np.array_equal(m.tri, faces)

    drive(app, body, size=(140, 40))


@pytest.mark.parametrize(
    "argv, words",
    [
        (["icosphere", "--target", "0"], "--target '0'"),
        (["icosphere", "--target", "1281"], "from 1 to 1280"),
        (["icosphere", "--target", "nan%"], "--target 'nan%'"),
        (["icosphere"], "--target is required"),
        (["teapot_of_doom", "--target", "5"], "'teapot_of_doom': not a built-in mesh"),
        (["missing.obj", "--target", "5"], "no such file"),
    ],
)
def test_bad_input_is_one_line_exit_2(argv, words, capsys):
    assert main(["simplify", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err and err.startswith("rtgp simplify: error:")


def test_the_screen_needs_a_terminal(monkeypatch, capsys):
    import rtgp_lab.commands.args as cli_args
    import rtgp_lab.tui.simplify as screen

    assert main(["simplify", "icosphere", "--target", "1270"]) == 2
    assert "the simplification screen needs a terminal" in capsys.readouterr().err
    opened: list[SimplifyModel] = []
    monkeypatch.setattr(cli_args, "interactive", lambda: True)
    monkeypatch.setattr(screen, "run", lambda model: opened.append(model) or 0)
    assert main(["simplify", "icosphere", "--target", "1270"]) == 0
    model = opened[0]  # the mesh and target of the command line, simplified
    assert model.title == "icosphere" and len(model.mesh()[1]) == 1280
    model.step_to(model.n_collapses)
    assert len(model.mesh()[1]) == 1270


def test_the_snapshot_draws_the_mesh_and_the_new_vertex(case):
    """Yellow (the new vertex) shows only when a point is given; the blue surface always
    (lit, so only its hue is checked)."""
    from rtgp_lab.snapshot.mesh import mesh_picture
    from rtgp_lab.snapshot.pictures import SELECTED

    vertices, faces, record = case
    m = SimplifyModel(vertices, faces, record)
    m.step_to(3)
    v, f = m.mesh()
    size = (160, 120)
    bare = mesh_picture(v, f, None, size=size).astype(int)
    marked = mesh_picture(v, f, record.collapses[2].position, size=size).astype(int)
    assert bare.shape == (120, 160, 3)

    def near(image, colour, tol=40):
        target = np.round(np.asarray(colour) * 255)
        return np.all(np.abs(image - target) <= tol, axis=2)

    assert not near(bare, SELECTED).any() and near(marked, SELECTED).any()
    blue = bare[..., 2] - bare[..., 0] > 30
    assert blue.sum() > 0.05 * blue.size


def test_the_snapshot_key_draws_the_mesh_at_the_step(case, monkeypatch):
    """s at step 3 draws exactly the mesh at step 3 with collapse 3's new vertex."""
    import rtgp_lab.snapshot.mesh as snap
    from rtgp_lab.tui.screens.snapshot_screen import SnapshotScreen

    vertices, faces, record = case
    drawn = []

    def fake(v, f, point, size):
        drawn.append((v, f, point))
        return np.zeros((30, 40, 3), dtype=np.uint8)

    monkeypatch.setattr(snap, "mesh_picture", fake)
    app = SimplifyApp(SimplifyModel(vertices, faces, record))

    async def body(pilot: Pilot, app: SimplifyApp) -> None:
        await pilot.press("n", "n", "n", "s")
        assert isinstance(app.screen, SnapshotScreen)
        await app.screen.workers.wait_for_complete()
        await pilot.pause()
        await pilot.press("escape")
        assert not isinstance(app.screen, SnapshotScreen) and app.model.step == 3

    drive(app, body, size=(140, 40))
    ((v, f, point),) = drawn
    bv, bf = brute_force(vertices, faces, record, 3)
    np.testing.assert_array_equal(v, bv)
    np.testing.assert_array_equal(f, bf)
    np.testing.assert_array_equal(point, record.collapses[2].position)
