"""The debugger's model without a screen: build-up, timeline, following, views, formulas.

Properties, each as an equation:
    buildup(F) == the rendered frame (colour, depth, triangle id, overdraw)
    buildup(k) after any walk == buildup(k) reached directly (stepping back = forward)
    stops are increasing, segment bounds are stops of every unit, next(prev(c)) == c at stops
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import rtgp_lab
from rtgp_lab.tui.buildup import FrameBuildup
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.follow import Related, Selection
from rtgp_lab.tui.formulas import explain
from rtgp_lab.tui.halfblock import HalfBlockPainter, Viewport
from rtgp_lab.tui.model import DebuggerModel
from rtgp_lab.tui.overlays import OVERLAYS
from rtgp_lab.tui.stages import STAGE_KEYS, compact
from rtgp_lab.tui.timeline import UNITS
from rtgp_lab.tui.views import describe

W, H = 160, 120


@pytest.fixture(scope="module")
def frame():
    scene = rtgp_lab.load_scene("default")
    return rtgp_lab.render(scene, W, H, trace="fragments")


@pytest.fixture(scope="module")
def data(frame):
    return FrameData.from_trace(frame.trace, "default")


@pytest.fixture
def model(data):
    return DebuggerModel(data)


def test_buildup_at_the_end_is_the_rendered_frame(frame, data):
    b = FrameBuildup(data)
    b.seek(b.n)
    assert np.array_equal(b.image(), frame.color)
    assert np.array_equal(b.prim.reshape(H, W), frame.prim_id)
    assert np.array_equal(b.overdraw.reshape(H, W), frame.overdraw)
    np.testing.assert_allclose(b.depth.reshape(H, W), frame.depth, atol=1e-7)


def test_buildup_back_and_forth_equals_direct(data):
    walked, direct = FrameBuildup(data), FrameBuildup(data)
    rng = np.random.default_rng(7)
    for k in rng.integers(0, walked.n + 1, size=25):
        walked.seek(int(k))
        fresh = FrameBuildup(data)
        fresh.seek(int(k))
        for name in ("color", "depth", "prim", "overdraw", "fails"):
            assert np.array_equal(getattr(walked, name), getattr(fresh, name)), (name, k)
    direct.seek(0)
    assert (direct.color == direct.clear_color).all()


def test_buildup_one_fragment_changes_its_pixel_only(data):
    b = FrameBuildup(data)
    b.seek(0)
    before = b.color.copy()
    b.seek(1)
    changed = np.flatnonzero((b.color != before).any(axis=1))
    assert set(changed) <= {int(b.pix[0])}
    assert b.overdraw[b.pix[0]] == int(b.written[0])


def test_timeline_stops(model):
    tl = model.timeline
    assert tl.end == sum(tl.sizes.values())
    for unit in UNITS:
        c, seen = 0, [0]
        while c < tl.end:
            c = tl.next(c, unit)
            seen.append(c)
        assert seen == sorted(set(seen)), unit
        for bound in tl.bounds[1:]:
            assert int(bound) in seen, (unit, bound)
        for a, b in itertools.pairwise(seen):
            assert tl.prev(b, unit) == a
    assert tl.next_stage(0) == tl.sizes["vertices"]
    assert tl.prev_stage(tl.end) == tl.bounds[3]


def test_step_forward_then_back_restores_the_image(model):
    model.goto(model.timeline.bounds[3])  # all geometry done, no fragment merged
    model.set_unit("triangle")
    images = [model.image().copy()]
    for _ in range(6):
        model.step(1)
        images.append(model.image().copy())
    assert any(not np.array_equal(images[0], im) for im in images[1:])
    for expected in reversed(images[:-1]):
        model.step(-1)
        assert np.array_equal(model.image(), expected)


def test_stepping_selects_the_work_done_and_its_stage(model):
    model.goto(0)
    model.set_unit("vertex")
    model.step(1)
    assert model.selection == Selection("vertex", 0)
    assert model.stage_key == "vertex"
    model.jump_stage(1)  # to the end of the vertices
    model.step(1)
    assert model.selection is not None and model.selection.kind == "prim"
    assert model.stage_key == "projection"
    model.goto(model.timeline.bounds[3])
    model.set_unit("fragment")
    model.step(1)
    f = model.data.tables["fragments"]
    assert model.selection == Selection("frag", 0)
    assert model.pixel == (int(f["x"][0]), int(f["row"][0]))
    assert model.stage_key == "traversal"


def test_step_to_a_row(model):
    model.set_stage("merge")
    model.move_row(to=42)
    assert model.step_to_row()
    assert model.timeline.done(model.cursor, "fragments") == 43
    assert model.buildup.k == 43 and model.selection is not None and model.selection.id == 42


def test_the_frame_after_a_draw(model):
    """A row of the draw list runs the frame to the end of that draw's fragments."""
    model.set_stage("application")
    model.move_row(to=2)
    assert model.step_to_row()
    frag_draw = model.data.tables["fragments"]["draw_id"]
    done = model.timeline.done(model.cursor, "fragments")
    assert done == int((frag_draw <= 2).sum()) and frag_draw[done - 1] == 2
    assert model.stage_key == "application" and model.selection == Selection("draw", 2)
    assert "after draw 2" in model.message


def test_step_at_the_end_wraps(model):
    assert model.cursor == model.timeline.end
    model.step(1)
    assert 0 < model.cursor < model.timeline.end
    assert "wrapped" in model.message


def test_following_a_triangle_through_the_stages(model):
    model.set_stage("projection")
    model.move_row(to=0)  # the floor: clipped into several pieces
    rel = model.related
    assert list(rel.rows("vertices")) == [0, 1, 2]
    assert rel.count("clip_vertices") > 3
    assert rel.count("setup") > 1
    assert rel.count("traversal") == int((model.data.tables["fragments"]["prim_id"] == 0).sum())
    visited = []
    while model.follow(1) and model.stage_key not in visited:
        visited.append(model.stage_key)
    assert visited[:2] == ["clipping", "screen"]
    assert "traversal" in visited and "merge" in visited
    assert not model.follow(1)  # a triangle ends at merging
    model.move_row(to=5)  # a fragment: past merging comes its pixel
    assert model.follow(1) and "pixel" in model.message


def test_following_a_fragment_to_its_sources(model):
    model.set_stage("merge")
    model.move_row(to=100)
    f = model.data.tables["fragments"]
    assert model.pixel == (int(f["x"][100]), int(f["row"][100]))
    assert model.follow(-1)
    assert model.stage_key == "shading"
    model.set_stage("setup")
    assert model.row == int(f["piece_id"][100])
    model.set_stage("vertex")
    p = model.data.tables["primitives"]
    assert model.row == min(int(p[f"v{k}"][int(f["prim_id"][100])]) for k in range(3))


def test_a_vertex_relates_to_its_triangles(data):
    p = data.tables["primitives"]
    rel = Related(data, Selection("vertex", 537))
    uses = np.flatnonzero((p["v0"] == 537) | (p["v1"] == 537) | (p["v2"] == 537))
    assert list(rel.rows("primitives")) == list(uses)
    mask = rel.contains("primitives", np.arange(len(p["prim_id"])))
    assert list(np.flatnonzero(mask)) == list(uses)


def test_a_pixel_relates_to_its_history(model):
    model.set_pixel(120, 60)  # where near_red covers far_green
    model.select_pixel()
    events = model.pixel_history()
    assert len(events) == 2 and events[0].depth_pass and not events[1].depth_pass
    assert model.related.count("merge") == 2
    assert "fail" in explain(model).plain


def test_every_view_formats_its_rows(model):
    for key in STAGE_KEYS:
        model.set_stage(key)
        view = model.view
        n = model.n_rows()
        rows = np.arange(min(n, 5))
        for col in view.all_columns:
            cells = model.formatter.cells(view, col, rows)
            assert all(len(c) == col.width for c in cells), (key, col.name)
            assert describe(view, col)


def test_formulas_show_the_numbers(model):
    checks = {
        Selection("draw", 1): "world_from_model",
        Selection("vertex", 537): "clip   = clip_from_model · model",
        Selection("prim", 0): "clipped against",
        Selection("prim", 5): "cull back → culled",
        Selection("cv", 3): "t = d_N / (d_N − d_F)",
        Selection("piece", 0): "e0 = 8995·",
        Selection("frag", 100): "ω_k = (λ_k / w_k) / Σ_j (λ_j / w_j)",
    }
    for sel, text in checks.items():
        model.select(sel)
        assert text in explain(model).plain, sel
    model.select(None)
    assert "Nothing selected" in explain(model).plain


def test_overlays_and_units_cycle(model):
    seen = set()
    for _ in OVERLAYS:
        img = model.image()
        assert img.shape == (H, W, 3) and img.dtype == np.uint8
        seen.add(model.overlay)
        model.cycle_overlay()
    assert seen == set(OVERLAYS)
    units = set()
    for _ in UNITS:
        units.add(model.unit)
        model.cycle_unit()
    assert units == set(UNITS)


def test_halfblock_view_fits_and_marks_the_cursor():
    img = np.zeros((120, 160, 3), dtype=np.uint8)
    img[:, 80:] = 200
    vp = Viewport.fit(40, 15, 160, 120)
    pic = vp.sample(img, cursor=(10, 10))
    assert pic.shape == (30, 40, 3)
    assert (pic == (255, 255, 0)).all(axis=2).sum() == 1
    strips = HalfBlockPainter().strips(pic)
    assert len(strips) == 15 and all(s.cell_length == 40 for s in strips)
    zoomed = Viewport.fit(40, 15, 160, 120, zoom=3, centre=(150.0, 110.0))
    assert zoomed.contains(150, 110) and not zoomed.contains(0, 0)


def test_compact_counters():
    assert [compact(n) for n in (654, 17250, 172750, 1_300_000)] == ["654", "17.2k", "172k", "1.3M"]
