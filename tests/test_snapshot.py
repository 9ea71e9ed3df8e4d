"""3D snapshots with pyvista off-screen, and ``rtgp snapshot``: pictures that show something
(not one flat colour), the selection in the highlight colour, clear errors."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import rtgp_lab
from rtgp_lab.cli import main
from rtgp_lab.pipeline.cull import cull_objects
from rtgp_lab.snapshot import save_png, snapshot
from rtgp_lab.snapshot.geometry import (
    clipping,
    culled_geometry,
    default_prim,
    scene_geometry,
    truncated_frustum,
)

pytest.importorskip("pyvista")


@pytest.fixture(scope="module")
def trace():
    scene = rtgp_lab.load_scene("default")
    return rtgp_lab.render(scene, 160, 120, trace="primitives").trace


def test_geometry_for_the_pictures(trace):
    geo = scene_geometry(trace)
    assert geo.points.shape[1] == 3 and geo.faces.shape[1] == 3
    corners, shown, far = truncated_frustum(geo)
    assert corners.shape == (8, 3) and 0 < shown <= far == pytest.approx(50.0)
    prim = default_prim(trace)
    assert trace.table("primitives")["status"][prim] == 1  # the clipped floor
    c = clipping(trace, prim)
    assert len(c.pieces_ndc) >= 1 and len(c.new_ndc) >= 1
    assert (np.abs(c.pieces_ndc) <= 1 + 1e-5).all()  # the pieces lie in the view volume
    assert c.edges_ndc and all(len(e) >= 2 for e in c.edges_ndc)


@pytest.mark.parametrize("view", ["world", "ndc"])
def test_pictures_show_the_scene_and_the_selection(trace, view):
    img = snapshot(trace, view, prim=1281, size=(320, 240))
    assert img.shape == (240, 320, 3) and img.dtype == np.uint8
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50  # not a flat picture
    if view == "world":
        yellow = (img[:, :, 0] > 200) & (img[:, :, 1] > 170) & (img[:, :, 2] < 80)
        assert yellow.sum() > 5  # the highlighted triangle


def test_cli_writes_a_png(tmp_path, capsys):
    out = tmp_path / "x.png"
    assert main(["snapshot", "default", "--out", str(out), "--size", "320x240"]) == 0
    assert out.is_file() and "wrote" in capsys.readouterr().out
    with Image.open(out) as im:
        assert im.size == (320, 240)
    ndc = tmp_path / "n.png"
    assert main(["snapshot", "default", "--out", str(ndc), "--view", "ndc"]) == 0
    assert ndc.is_file()


def test_cli_snapshot_of_a_saved_trace(tmp_path, trace):
    path = tmp_path / "t.npz"
    trace.save(path)
    out = tmp_path / "t.png"
    assert main(["snapshot", str(path), "--out", str(out), "--size", "200x150"]) == 0
    assert out.is_file()


def test_cli_errors_are_one_line(tmp_path, capsys):
    assert main(["snapshot", "default", "--out", str(tmp_path / "no" / "x.png")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["snapshot", "default", "--out", str(tmp_path / "x.jpg")]) == 2
    assert main(["snapshot", "default", "--out", str(tmp_path / "x.png"), "--prim", "99999"]) == 2
    assert "triangles 0.." in capsys.readouterr().err
    assert main(["snapshot", "no_such_scene", "--out", str(tmp_path / "x.png")]) == 2


def test_save_png_round_trip(tmp_path):
    img = np.zeros((4, 5, 3), dtype=np.uint8)
    img[1, 2] = (10, 20, 30)
    save_png(img, tmp_path / "a.png")
    assert np.array_equal(np.asarray(Image.open(tmp_path / "a.png")), img)


def test_culled_draws_are_drawn_greyed() -> None:
    """A culled frame's world picture adds the draws culling kept from the vertex stage:
    the culled draws of the record (cull_objects apart), their triangles all there, in
    world space (inside the rooms' boxes), greyed; a frame without culling has none."""
    scene = rtgp_lab.load_scene("rooms")
    trace = rtgp_lab.render(scene, 64, 48, trace="primitives", cull="portals").trace
    draws, points, faces = culled_geometry(trace)
    record = cull_objects(scene, "portals")
    assert draws.tolist() == np.flatnonzero(record.culled).tolist()
    assert len(faces) == sum(len(scene.meshes[d].indices) for d in draws)
    lo = np.min([c.lo for c in scene.cells], axis=0)
    hi = np.max([c.hi for c in scene.cells], axis=0)
    assert np.all((points >= lo - 1e-9) & (points <= hi + 1e-9))
    img = snapshot(trace, "world", size=(320, 240))
    grey = (np.abs(img[..., 0].astype(int) - img[..., 1]) < 4) & (img[..., 0] > 60)
    plain = snapshot(rtgp_lab.render(scene, 64, 48, trace="primitives").trace, "world",
                     size=(320, 240))  # fmt: skip
    assert not np.array_equal(img, plain) and grey.sum() > 100
    assert len(culled_geometry(rtgp_lab.render(scene, 16, 12, trace="primitives").trace)[2]) == 0
