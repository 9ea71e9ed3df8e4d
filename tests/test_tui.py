"""The debugger driven through Textual's pilot (App.run_test): every view, following a
selection, stepping forward and back, the pixel inspector, help, the command palette and the
mouse. The default scene is rendered once at 160x120; each test gets a fresh model.
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable

import numpy as np
import pytest
from textual.pilot import Pilot

import rtgp_lab
from rtgp_lab.tui.app import DebuggerApp
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.follow import Selection
from rtgp_lab.tui.model import DebuggerModel
from rtgp_lab.tui.screens.help_screen import HelpScreen
from rtgp_lab.tui.stages import STAGES
from rtgp_lab.tui.widgets.formula_panel import FormulaPanel
from rtgp_lab.tui.widgets.framebuffer_view import FramebufferView
from rtgp_lab.tui.widgets.pixel_inspector import PixelInspector
from rtgp_lab.tui.widgets.row_table import RowTable

W, H = 160, 120
Body = Callable[[Pilot, DebuggerApp], Awaitable[None]]


@pytest.fixture(scope="module")
def data():
    scene = rtgp_lab.load_scene("default")
    return FrameData.from_trace(rtgp_lab.render(scene, W, H, trace="fragments").trace, "default")


def drive(app: DebuggerApp, body: Body, size: tuple[int, int] = (80, 24)) -> None:
    async def run() -> None:
        async with app.run_test(size=size) as pilot:
            await loaded(pilot, app)
            await body(pilot, app)

    asyncio.run(run())


async def loaded(pilot: Pilot, app: DebuggerApp) -> None:
    """Wait until the app shows its frame (or its load error): the load worker starts after
    the first refresh, so waiting for the workers alone can return before it began."""
    for _ in range(2400):
        await app.workers.wait_for_complete()
        await pilot.pause()
        if app.model is not None or app.load_error is not None:
            break
        await pilot.pause(0.05)
    await pilot.pause()


def table_text(app: DebuggerApp) -> str:
    table = app.query_one(RowTable)
    return "\n".join(table.render_line(y).text for y in range(table.size.height))


def test_loads_in_a_worker_and_quits():
    app = DebuggerApp("default", (W, H))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        assert app.model is not None
        assert app.query_one("#body").display
        assert "default" in app.title
        await pilot.press("q")

    drive(app, body)
    assert app.return_code in (0, None)


def test_a_bad_source_is_reported_not_raised():
    app = DebuggerApp("no_such_scene", (W, H))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        assert app.model is None
        assert app.load_error and "no_such_scene" in app.load_error
        await pilot.press("n", "question_mark")  # nothing to step; help still opens
        assert isinstance(app.screen, HelpScreen)

    drive(app, body)


def test_opens_at_a_stage(data):
    app = DebuggerApp(model=DebuggerModel(data), stage="clipping")

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        assert app.model is not None and app.model.stage_key == "clipping"
        assert "clipping" in str(app.query_one("#table-box").border_title)

    drive(app, body)


def test_each_stage_view(data):
    app = DebuggerApp(model=DebuggerModel(data))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        assert app.model is not None
        for k, stage in enumerate(STAGES):
            if k < 10:
                await pilot.press(str((k + 1) % 10))
            else:  # past the number keys: by its key at the goto prompt
                await pilot.press("colon", *stage.key, "enter")
            assert app.model.stage_key == stage.key
            box = app.query_one("#table-box")
            assert stage.title in str(box.border_title)
            text = table_text(app)
            first = app.model.view.all_columns[0]
            assert first.header in text, stage.key
        # The table moves with the keys and only formats the rows on screen.
        await pilot.press("9", "down", "down", "pagedown")
        assert app.model.row == 2 + app.query_one(RowTable).page
        await pilot.press("end")
        assert app.model.row == app.model.n_rows() - 1
        assert len(app.query_one(RowTable).visible_rows()) <= app.query_one(RowTable).size.height

    drive(app, body, (160, 48))


def test_selection_follows_a_vertex_to_its_triangles(data):
    app = DebuggerApp(model=DebuggerModel(data))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("2")  # vertex shading
        for _ in range(537):
            m.move_row(1)
        await pilot.press("down", "up")  # select vertex 537 through the widget
        assert m.selection is not None and m.selection.kind == "vertex"
        assert m.selection.id == 537
        assert "vertex 537" in app.query_one(FormulaPanel).plain
        await pilot.press("f")  # to its triangles
        assert m.stage_key == "projection"
        p = m.data.tables["primitives"]
        uses = np.flatnonzero((p["v0"] == 537) | (p["v1"] == 537) | (p["v2"] == 537))
        assert m.row == uses[0]
        assert "●" in table_text(app)
        await pilot.press("b")
        assert m.stage_key == "vertex" and m.row == 537
        await pilot.press("b")
        assert m.stage_key == "application" and m.row == 1  # its draw: the sphere

    drive(app, body)


def test_selection_follows_a_triangle_to_its_fragments_and_pixel(data):
    app = DebuggerApp(model=DebuggerModel(data))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("3", "home")  # triangle 0, the clipped floor
        await pilot.press("down", "up")
        assert m.selection is not None and m.selection.id == 0
        await pilot.press("f")
        assert m.stage_key == "clipping"
        formula = app.query_one(FormulaPanel).plain
        # The triangle is still followed; the formula explains the row under the cursor.
        assert "following triangle 0" in formula and "clip vertex 0 of triangle 0" in formula
        assert m.selection == Selection("prim", 0) and m.focus == Selection("cv", 0)
        await pilot.press("7")  # traversal: the cursor lands on the triangle's first fragment
        f = m.data.tables["fragments"]
        assert f["prim_id"][m.row] == 0
        await pilot.press("down")
        frag = m.row
        assert m.pixel == (int(f["x"][frag]), int(f["row"][frag]))
        assert "E_k(P)" in app.query_one(FormulaPanel).plain

    drive(app, body)


def test_stepping_forward_and_back(data):
    app = DebuggerApp(model=DebuggerModel(data))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        fb = app.query_one(FramebufferView)
        final = fb.image.copy() if fb.image is not None else None
        await pilot.press("n")  # wraps to the start
        assert m.cursor < m.timeline.end and m.segment == "vertices"
        assert "wrapped" in app.status_line
        await pilot.press(*("right_curly_bracket",) * 3)  # to the end of each segment
        assert m.cursor == m.timeline.bounds[3]
        start = fb.image.copy() if fb.image is not None else None
        shown = []
        for _ in range(5):
            await pilot.press("n")
            shown.append((m.cursor, fb.image.copy() if fb.image is not None else None))
        assert m.segment == "fragments" and m.stage_key == "traversal"
        assert not np.array_equal(shown[-1][1], start)
        for cursor, image in reversed(shown[:-1]):
            await pilot.press("N")
            assert m.cursor == cursor
            assert np.array_equal(fb.image, image)
        await pilot.press("u")
        assert m.unit == "fragment"
        before = m.cursor
        await pilot.press("n")
        assert m.cursor == before + 1
        await pilot.press("G")
        assert m.cursor == m.timeline.end and np.array_equal(fb.image, final)
        await pilot.press("left_curly_bracket")
        assert m.cursor == m.timeline.bounds[3]

    drive(app, body)


def test_pixel_inspector_and_framebuffer_keys(data):
    app = DebuggerApp(model=DebuggerModel(data))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        fb = app.query_one(FramebufferView)
        fb.focus()
        await pilot.pause()
        assert m.pixel == (80, 60)
        assert fb.viewport is not None and fb.viewport.scale < 1
        cell = round(1 / fb.viewport.scale)  # image pixels per terminal pixel
        await pilot.press("right", "right", "left")  # one terminal pixel per press
        assert m.pixel == (80 + cell, 60)
        await pilot.press("shift+left")  # one image pixel
        assert m.pixel == (79 + cell, 60)
        m.set_pixel(120, 60)
        app.refresh_views()
        await pilot.press("enter")  # select pixel (120, 60): near_red over far_green
        assert m.selection is not None and m.selection.kind == "pixel"
        text = app.query_one(PixelInspector).plain
        assert "pixel (120, 60) · 2 fragments" in text
        assert "near_red" in text and "fail" in text
        fit = fb.viewport.scale if fb.viewport is not None else 0
        await pilot.press("plus", "plus")
        assert fb.zoom == 2 and fb.viewport is not None
        assert fb.viewport.scale == pytest.approx(4 * fit)
        assert fb.viewport.contains(120, 60)
        await pilot.press("z")
        assert fb.zoom == 0
        await pilot.press("0")  # a stage key here too
        assert m.stage_key == "merge" and fb.zoom == 0
        fb.focus()
        await pilot.press("o")
        assert m.overlay == "depth"
        await pilot.press("m")  # the framebuffer fills the screen
        assert app.screen.maximized is fb
        await pilot.press("escape")
        assert app.screen.maximized is None
        await pilot.press("i")  # narrow screen: the inspector replaces the formula panel
        assert app.query_one(PixelInspector).display
        assert not app.query_one(FormulaPanel).display

    drive(app, body)


def test_mouse_selects_rows_and_pixels(data):
    app = DebuggerApp(model=DebuggerModel(data))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("2")
        table = app.query_one(RowTable)
        await pilot.click(RowTable, offset=(10, table.header_lines + 3))
        assert m.selection is not None and m.selection.kind == "vertex"
        assert m.selection.id == table.top + 3
        await pilot.click(FramebufferView, offset=(20, 5))
        assert m.selection.kind == "pixel"
        assert m.pixel != (80, 60)
        await pilot.click("#nav", offset=(4, 0))
        assert m.stage_key == "application"

    drive(app, body, (160, 48))


def test_help_screen_lists_every_binding(data):
    app = DebuggerApp(model=DebuggerModel(data))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        await pilot.press("question_mark")
        assert isinstance(app.screen, HelpScreen)
        rows = {(where, what) for where, _, what in app.screen.rows}
        for b in DebuggerApp.BINDINGS:
            assert ("everywhere", b.tooltip or b.description) in rows  # type: ignore[union-attr]
        assert ("framebuffer", "select pixel") in rows
        await pilot.press("escape")
        assert not isinstance(app.screen, HelpScreen)

    drive(app, body)


def test_command_palette_runs_our_commands(data):
    app = DebuggerApp(model=DebuggerModel(data))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"overlay: triangle")
        await pilot.pause(0.3)
        await pilot.press("enter")
        await pilot.pause()
        assert m.overlay == "triangle"

    drive(app, body)


def test_snapshot_screen_renders_in_a_worker_and_writes_png(data, monkeypatch, tmp_path):
    import rtgp_lab.snapshot as snap
    from rtgp_lab.tui.screens.snapshot_screen import SnapshotScreen
    from rtgp_lab.tui.widgets.picture import Picture

    calls = []

    def fake(trace, view="world", prim=None, vertex=None, size=(800, 600)):
        calls.append((view, prim, vertex))
        img = np.zeros((60, 80, 3), dtype=np.uint8)
        img[:, :40] = (255, 0, 0) if view == "world" else (0, 0, 255)
        return img

    monkeypatch.setattr(snap, "snapshot", fake)
    monkeypatch.chdir(tmp_path)
    app = DebuggerApp(model=DebuggerModel(data))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        await pilot.press("3", "down")  # select triangle 1
        await pilot.press("s")
        assert isinstance(app.screen, SnapshotScreen)
        await app.screen.workers.wait_for_complete()
        await pilot.pause()
        picture = app.screen.query_one(Picture)
        assert picture.image is not None and picture.image[0, 0, 0] == 255
        await pilot.press("v")
        await app.screen.workers.wait_for_complete()
        await pilot.pause()
        assert picture.image is not None and picture.image[0, 0, 2] == 255
        await pilot.press("w")
        await pilot.press("escape")
        assert not isinstance(app.screen, SnapshotScreen)

    drive(app, body)
    assert calls == [("world", 1, None), ("ndc", 1, None)]
    assert (tmp_path / "rtgp-default-ndc.png").is_file()
