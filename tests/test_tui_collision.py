"""The collision screen driven through Textual's pilot: the step keys, event jumps, the
filter, the table cursor following a pair, the timeline click, the counters toggle, help, the
3D snapshot screen (its picture function replaced by a fake) and loading in a worker."""

from __future__ import annotations

import numpy as np
import pytest
from test_tui import drive
from textual.pilot import Pilot

from rtgp_lab.collision.worlds import WORLDS, make_world, simulate
from rtgp_lab.tui.collision.app import CollisionApp
from rtgp_lab.tui.collision.model import CollisionModel
from rtgp_lab.tui.screens.help_screen import HelpScreen
from rtgp_lab.tui.widgets.row_table import RowTable
from rtgp_lab.tui.widgets.step_strip import StepStrip
from rtgp_lab.tui.widgets.text_view import TextView

STEPS = 40


@pytest.fixture(scope="module")
def trace():
    world = make_world("chain")
    simulate(world, STEPS, WORLDS["chain"].dt)
    return world.trace


def detail(app: CollisionApp) -> str:
    return app.query_one("#detail", TextView).plain


def test_step_keys_and_jumps(trace):
    app = CollisionApp(CollisionModel(trace))

    async def body(pilot: Pilot, app: CollisionApp) -> None:
        m = app.model
        assert m is not None and m.step == 0
        await pilot.press("n", "n", "n")
        assert m.step == 3 and "step 3/39" in app.status_line
        await pilot.press("N", "N")
        assert m.step == 1
        await pilot.press("G")
        assert m.step == STEPS - 1
        await pilot.press("n")
        assert m.step == STEPS - 1 and "at the last step" in app.status_line
        await pilot.press("g", "right_square_bracket")
        assert m.step == m.events[m.events > 0][0]
        assert "start touching" in app.status_line or "starts touching" in app.status_line
        await pilot.press("left_square_bracket")
        assert m.step == 0

    drive(app, body)


def test_the_table_cursor_follows_a_pair_through_the_steps(trace):
    app = CollisionApp(CollisionModel(trace))

    async def body(pilot: Pilot, app: CollisionApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("down", "down", "down", "down")  # ground · plank-a
        assert m.followed == (0, 5) and "ground · plank-a" in detail(app)
        assert "dropped by the broad phase" in detail(app)
        await pilot.press("n", "n", "n")
        k = m.current
        assert k is not None and (m.pairs.body_a[k], m.pairs.body_b[k]) == (0, 5)
        assert "ground · plank-a" in str(app.query_one("#detail").border_title)
        table = app.query_one(RowTable)
        text = "\n".join(table.render_line(y).text for y in range(table.size.height))
        assert "plank-a" in text and "▶" in text

    drive(app, body)


def test_filter_cycles_and_counts(trace):
    app = CollisionApp(CollisionModel(trace))

    async def body(pilot: Pilot, app: CollisionApp) -> None:
        m = app.model
        assert m is not None
        counts = m.filter_counts()
        for name in ("broad", "narrow", "contact", "all"):
            await pilot.press("slash")
            assert m.filter == name and len(m.rows) == counts[name]
            assert f"pairs · {name}: {counts[name]} of" in str(
                app.query_one("#table-box").border_title
            )

    drive(app, body)


def test_timeline_click_counters_toggle_and_bars(trace):
    app = CollisionApp(CollisionModel(trace))

    async def body(pilot: Pilot, app: CollisionApp) -> None:
        m = app.model
        assert m is not None
        strip = app.query_one(StepStrip)
        await pilot.click(StepStrip, offset=(strip.size.width - 1, 0))
        assert m.step == STEPS - 1
        await pilot.click(StepStrip, offset=(0, 0))
        assert m.step == 0
        counters = app.query_one("#counters", TextView)
        assert not counters.display  # narrow screen: the pair's tests first
        await pilot.press("i")
        assert counters.display and not app.query_one("#detail").display
        assert "t = n_v c_v + n_p c_p + n_u c_u" in counters.plain
        await pilot.press("o")
        assert m.metric == "broad" and "broad-phase pairs per step" in str(
            app.query_one("#strip-box").border_title
        )

    drive(app, body)


def test_wide_layout_shows_every_panel(trace):
    app = CollisionApp(CollisionModel(trace))

    async def body(pilot: Pilot, app: CollisionApp) -> None:
        for panel in ("#strip-box", "#table-box", "#detail", "#counters"):
            assert app.query_one(panel).display
        table = app.query_one(RowTable)
        header = table.render_line(1).text
        for name in ("AABBs", "spheres, OBBs", "exact test", "impulse"):
            assert name in header  # all four phases side by side at 160 columns

    drive(app, body, (160, 48))


def test_help_lists_every_binding(trace):
    app = CollisionApp(CollisionModel(trace))

    async def body(pilot: Pilot, app: CollisionApp) -> None:
        await pilot.press("question_mark")
        assert isinstance(app.screen, HelpScreen)
        rows = {what for _, _, what in app.screen.rows}
        for b in CollisionApp.BINDINGS:
            assert b.tooltip in rows  # type: ignore[union-attr]
        await pilot.press("escape")
        assert not isinstance(app.screen, HelpScreen)
        await pilot.press("q")

    drive(app, body)


def test_snapshot_screen_renders_and_follows_the_steps(trace, monkeypatch, tmp_path):
    import rtgp_lab.snapshot.collision as pictures
    from rtgp_lab.tui.screens.collision_snapshot_screen import CollisionSnapshotScreen
    from rtgp_lab.tui.widgets.picture import Picture

    calls = []

    class Fake:
        def __init__(self, step: int, view: str) -> None:
            self.image = np.zeros((60, 80, 3), dtype=np.uint8)
            self.image[:, :, 0] = 10 * step
            self.image[:, :, 2] = 255 if view == "pair" else 0

    def fake(trace, step, pair=None, view="world", size=(800, 600)):
        calls.append((step, pair, view))
        return Fake(step, view)

    monkeypatch.setattr(pictures, "collision_picture", fake)
    monkeypatch.chdir(tmp_path)
    app = CollisionApp(CollisionModel(trace))

    async def body(pilot: Pilot, app: CollisionApp) -> None:
        await pilot.press("down", "n", "s")
        assert isinstance(app.screen, CollisionSnapshotScreen)
        await app.screen.workers.wait_for_complete()
        await pilot.pause()
        picture = app.screen.query_one(Picture)
        assert picture.image is not None and picture.image[0, 0, 0] == 10
        await pilot.press("v")
        await app.screen.workers.wait_for_complete()
        await pilot.pause()
        assert picture.image is not None and picture.image[0, 0, 2] == 255
        await pilot.press("n")  # the app's step key re-renders the picture for step 2
        await app.screen.workers.wait_for_complete()
        await pilot.pause()
        assert picture.image is not None and picture.image[0, 0, 0] == 20
        await pilot.press("s")  # no second snapshot screen on top
        await pilot.press("w", "escape")
        assert not isinstance(app.screen, CollisionSnapshotScreen)

    drive(app, body)
    assert calls == [(1, (0, 2), "world"), (1, (0, 2), "pair"), (2, (0, 2), "pair")]
    assert (tmp_path / "rtgp-chain-step2-pair.png").is_file()


def test_loads_in_a_worker_and_reports_errors(trace):
    steps = []

    def loader(progress):
        progress("stepping", 1, 2)
        steps.append(1)
        return trace

    app = CollisionApp(loader=loader, name="chain")

    async def body(pilot: Pilot, app: CollisionApp) -> None:
        assert app.model is not None and steps == [1]
        assert app.query_one("#body").display

    drive(app, body)

    def broken(progress):
        raise ValueError("world.npz: truncated")

    app = CollisionApp(loader=broken, name="bad")

    async def body2(pilot: Pilot, app: CollisionApp) -> None:
        assert app.model is None and app.load_error == "world.npz: truncated"
        await pilot.press("n", "s", "question_mark")  # nothing to step; help still opens
        assert isinstance(app.screen, HelpScreen)

    drive(app, body2)


def test_command_palette_runs_our_commands(trace):
    app = CollisionApp(CollisionModel(trace))

    async def body(pilot: Pilot, app: CollisionApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"filter: pairs in contact")
        await pilot.pause(0.3)
        await pilot.press("enter")
        await pilot.pause()
        assert m.filter == "contact"

    drive(app, body)


def test_column_cursor_scrolls_the_phases_into_view(trace):
    """At 80 columns the narrow and response columns are off screen; l brings them in (the
    impulse, then friction), h goes back, and the help line under the table names the phase
    under the cursor."""
    app = CollisionApp(CollisionModel(trace))

    async def body(pilot: Pilot, app: CollisionApp) -> None:
        table = app.query_one(RowTable)
        assert "impulse" not in table.render_line(1).text
        await pilot.press("l", "l", "l")
        assert "impulse" in table.render_line(1).text
        assert str(app.query_one("#column-help").render()).startswith("response ·")
        await pilot.press("l")
        assert "friction" in table.render_line(1).text
        assert "|j_t| ≤ μ j" in str(app.query_one("#column-help").render())
        await pilot.press("h", "h", "h", "h", "h")
        assert "AABBs" in table.render_line(1).text

    drive(app, body)
