"""The debugger's culling stage (Textual's pilot): per draw the test that decided, culled or
kept and why, read from the culling table of a frame rendered with culling; a frame without
culling lists every draw kept untested."""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable

import numpy as np
from textual.pilot import Pilot

import rtgp_lab
from rtgp_lab.geometry.camera import FRUSTUM_PLANE_NAMES
from rtgp_lab.pipeline.cull import cull_objects
from rtgp_lab.tui.app import DebuggerApp
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.model import DebuggerModel
from rtgp_lab.tui.widgets.row_table import RowTable

W, H = 96, 72


def _table_text(app: DebuggerApp) -> str:
    table = app.query_one(RowTable)
    return "\n".join(table.render_line(y).text for y in range(table.size.height))


def _drive(data: FrameData, body: Callable[[Pilot, DebuggerApp], Awaitable[None]]) -> None:
    app = DebuggerApp(model=DebuggerModel(data))

    async def run() -> None:
        async with app.run_test(size=(160, 48)) as pilot:
            await pilot.pause()
            await body(pilot, app)

    asyncio.run(run())


def test_culling_stage_says_which_test_culled_each_draw() -> None:
    """The rooms with portal culling: the stage's rows are the draws; each one's result is
    the record's (cull_objects, computed apart), the reason names the plane a frustum-culled
    draw is outside and the cell of a portal-culled one; the navigator shows the stage with
    its counters and the goto prompt reaches it by key; the cursor walks its rows."""
    scene = rtgp_lab.load_scene("rooms")
    frame = rtgp_lab.render(scene, W, H, trace="fragments", cull="portals")
    data = FrameData.from_trace(frame.trace, "rooms")
    record = cull_objects(scene, "portals")
    c = data.tables["culling"]
    assert np.array_equal(c["result"] == "culled", record.culled)
    for d in np.flatnonzero(record.outcome == 0):
        assert c["test"][d] in ("frustum box", f"BVH node {record.node[d]}")
        assert FRUSTUM_PLANE_NAMES[record.plane[d]] in c["reason"][d]
    assert record.cell is not None and record.portal_culled is not None
    for d in np.flatnonzero(record.portal_culled):
        assert c["test"][d] == "portals" and scene.cells[record.cell[d]].name in c["reason"][d]

    portal_culled = record.portal_culled

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        assert app.model is not None
        await pilot.press("colon", *"culling", "enter")
        assert app.model.stage_key == "culling"
        assert app.model.n_rows() == len(scene.meshes)
        text = _table_text(app)
        assert "portals" in text and "culled" in text and "kept" in text
        first = int(np.flatnonzero(portal_culled)[0])
        await pilot.press(*("down",) * first)
        assert app.model.row == first
        line = next(x for x in _table_text(app).splitlines() if f" {first} │" in x)
        assert "portals" in line and "culled" in line

    _drive(data, body)


def test_a_frame_without_culling_keeps_every_draw() -> None:
    scene = rtgp_lab.load_scene("triangles")
    data = FrameData.from_trace(rtgp_lab.render(scene, 32, 24, trace="fragments").trace, "t")
    c = data.tables["culling"]
    assert len(c["draw_id"]) == len(scene.meshes)
    assert set(c["result"].tolist()) == {"kept"} and set(c["test"].tolist()) == {"none"}
