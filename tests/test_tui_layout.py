"""The debugger's layout at every width from 80 to 200 columns (tui/layout.py), and through the
pilot at six terminal sizes: every stage's fixed and key columns (its first column preset) are
on screen, the stage list folds into a strip rather than squeeze the table, and the frame's
panel does not jump between neighbouring widths.
"""

from __future__ import annotations

import pytest
from test_tui import drive
from textual.pilot import Pilot

import rtgp_lab
from rtgp_lab.tui.app import DebuggerApp
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.layout import NAV_W, TABLE_MIN, plan
from rtgp_lab.tui.model import DebuggerModel
from rtgp_lab.tui.stages import STAGES
from rtgp_lab.tui.table_source import ViewSource
from rtgp_lab.tui.views import VIEWS, key_width, preset_columns, presets
from rtgp_lab.tui.widgets.row_table import RowTable
from rtgp_lab.tui.widgets.stage_nav import StageNavigator

SIZES = [(80, 24), (100, 30), (119, 40), (120, 40), (160, 48), (200, 60)]


@pytest.fixture(scope="module")
def data():
    scene = rtgp_lab.load_scene("textured")  # every stage has rows, texturing included
    return FrameData.from_trace(rtgp_lab.render(scene, 160, 120, trace="fragments").trace, "t")


def test_every_width_keeps_the_key_columns_and_no_cliff():
    assert TABLE_MIN == max(key_width(v) for v in VIEWS.values()) <= 80
    for height in (24, 30, 40, 48, 60):
        previous = None
        for width in range(80, 201):
            p = plan(width, height)
            assert p.table_w >= TABLE_MIN, (width, height)
            assert p.strip == (width - NAV_W < TABLE_MIN or p.nav_w == width)
            assert p.table_w + (0 if p.strip else p.nav_w) == width
            assert p.fb_w + p.formula_w + (40 if p.inspector else 0) == width
            if previous is not None:
                # One column wider never shrinks the frame or the formula panel's height.
                assert p.fb_w >= previous.fb_w and p.bottom_h == previous.bottom_h
                if p.strip == previous.strip:
                    assert p.table_w == previous.table_w + 1
            previous = p


def _header(table: RowTable) -> str:
    return table.render_line(table.header_lines - 1).text


@pytest.mark.parametrize("size", SIZES, ids=[f"{w}x{h}" for w, h in SIZES])
def test_each_stage_shows_its_key_columns(data, size):
    app = DebuggerApp(model=DebuggerModel(data))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        table = app.query_one(RowTable)
        nav = app.query_one(StageNavigator)
        assert nav.strip == (size[0] - NAV_W < TABLE_MIN)
        for k, stage in enumerate(STAGES):
            if k < 10:
                await pilot.press(str((k + 1) % 10))
            else:  # past the number keys: by its key at the goto prompt
                await pilot.press("colon", *stage.key, "enter")
            await pilot.pause()
            assert m.stage_key == stage.key
            view = m.view
            key = preset_columns(view, presets(view)[0])
            assert m.preset == presets(view)[0]
            # The table is wholly on screen and wide enough for the key columns ...
            assert table.region.right <= size[0] and table.size.width >= key_width(view)
            shown = table._visible_columns(ViewSource(m), table.size.width)
            assert [c.name for c in shown[: len(key)]] == [c.name for c in key], stage.key
            # ... and their headers are drawn, in order, after the fixed columns'.
            header, at = _header(table), 0
            for c in (*view.fixed, *key):
                at = header.find(c.header[: c.width], at)
                assert at >= 0, (stage.key, c.name, header)
                at += 1
        # The vertex stage's presets choose the space: c shows window coordinates.
        await pilot.press("2", "c")
        assert m.preset.name == "window" and "window" in _header_groups(table)

    drive(app, body, size)


def _header_groups(table: RowTable) -> str:
    return table.render_line(0).text


def test_the_selection_tint_survives_zooming_out():
    """One selected pixel of a 640x480 frame tints exactly the terminal pixel over it at
    1:13 (any-pooling), where mean pooling would have averaged it away."""
    import numpy as np

    from rtgp_lab.tui.halfblock import Viewport

    mask = np.zeros((480, 640), dtype=bool)
    mask[241, 333] = True
    vp = Viewport.fit(48, 18, 640, 480)
    assert vp.scale < 0.1
    hit = vp.sample_mask(mask)
    assert hit.shape == (36, 48) and hit.sum() == 1
    cy, cx = np.argwhere(hit)[0]
    assert vp.image_pixel(int(cx), int(cy)) == pytest.approx((333, 241), abs=1 / vp.scale)
