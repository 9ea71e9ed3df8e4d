"""The debugger as a learner drives it (issue 17): the six tasks, each in at most five
keystrokes from the screen ``rtgp`` (or ``rtgp tui SCENE`` / ``rtgp collide pile``) opens on,
the prompts' one-line errors, key bursts, and the modal screens owning their keys.

A prompt counts as its sigil and Enter; the text typed into it (``pixel 120,60``) is the
task's given, as a click on the pixel would be.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_tui import drive, loaded
from textual import events
from textual.pilot import Pilot
from textual.widgets import Input

import rtgp_lab
from rtgp_lab.collision.worlds import WORLDS, make_world, simulate
from rtgp_lab.tui.app import DebuggerApp
from rtgp_lab.tui.collision.app import CollisionApp
from rtgp_lab.tui.collision.model import CollisionModel
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.follow import Selection
from rtgp_lab.tui.model import DebuggerModel
from rtgp_lab.tui.screens.snapshot_screen import SnapshotScreen
from rtgp_lab.tui.screens.texture_screen import TextureScreen
from rtgp_lab.tui.stages import STAGE_KEYS
from rtgp_lab.tui.widgets.formula_panel import FormulaPanel
from rtgp_lab.tui.widgets.framebuffer_view import FramebufferView
from rtgp_lab.tui.widgets.pixel_inspector import PixelInspector
from rtgp_lab.tui.widgets.prompt import Prompt
from rtgp_lab.tui.widgets.row_table import RowTable
from rtgp_lab.tui.widgets.stage_nav import StageNavigator
from rtgp_lab.tui.widgets.text_view import TextView

W, H = 160, 120


@pytest.fixture(scope="module")
def frames():
    cache: dict[str, FrameData] = {}

    def get(name: str) -> FrameData:
        if name not in cache:
            trace = rtgp_lab.render(rtgp_lab.load_scene(name), W, H, trace="fragments").trace
            cache[name] = FrameData.from_trace(trace, name)
        return cache[name]

    return get


def formula(app: DebuggerApp) -> str:
    return app.query_one(FormulaPanel).plain


def header(app: DebuggerApp) -> str:
    table = app.query_one(RowTable)
    return table.render_line(table.header_lines - 1).text


def table_lines(table: RowTable) -> list[str]:
    """The table's row lines (below its headers), as text."""
    lines = [table.render_line(y).text for y in range(table.header_lines, table.size.height)]
    return [line for line in lines if "│" in line]


async def type_prompt(pilot: Pilot, sigil: str, text: str) -> None:
    """The sigil (one keystroke), the given text, Enter (one keystroke)."""
    await pilot.press(sigil, *text, "enter")
    await pilot.pause()


# The six tasks ---------------------------------------------------------------------------------
def test_a_the_triangle_covering_a_pixel_and_its_depth_test(frames):
    """(a) `:pixel 120,60⏎` — 2 keystrokes: the merging table at the pixel's fragments."""
    app = DebuggerApp(model=DebuggerModel(frames("default")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        await type_prompt(pilot, "colon", "pixel 120,60")
        assert m.stage_key == "merge" and m.selection == Selection("pixel", 60 * W + 120)
        text = formula(app)
        assert "pixel (120, 60)" in text
        assert "tri 1281 (near_red)" in text and "pass" in text  # the covering triangle
        assert "tri 1282 (far_green)" in text and "fail" in text  # behind it: fails
        for head in ("test", "stored", "pass"):  # the depth test's columns
            assert head in header(app)
        merge = m.data.tables["merge"]
        assert (int(merge["x"][m.row]), int(merge["y"][m.row])) == (120, H - 1 - 60)
        assert m.selection_mask() is not None and m.selection_mask()[60, 120]

    drive(app, body)


def test_b_one_vertex_from_model_space_to_window(frames):
    """(b) `:vertex 17⏎` — 2 keystrokes (or `2`, 1 keystroke, for the vertex under the
    cursor): every space from model to window with its numbers."""
    app = DebuggerApp(model=DebuggerModel(frames("default")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("2")
        assert m.focus == Selection("vertex", 0) and "vertex 0 ·" in formula(app)
        await type_prompt(pilot, "colon", "vertex 17")
        assert m.stage_key == "vertex" and m.row == 17 and m.focus == Selection("vertex", 17)
        text = formula(app)
        for space in ("model  =", "world  =", "view   =", "clip   =", "ndc    =", "window ="):
            assert space in text, space
        v = m.data.tables["vertices"]
        assert f"{float(v['window_x'][17]):.3f}" in text

    drive(app, body, (120, 40))


def test_c_a_triangle_clipped_by_the_near_plane(frames):
    """(c) `4 /plane == near⏎` — 3 keystrokes: a new vertex made on the near plane and t."""
    app = DebuggerApp(model=DebuggerModel(frames("near_plane")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("4")
        await type_prompt(pilot, "slash", "plane == near")
        cv = m.data.tables["clip_vertices"]
        assert m.stage_key == "clipping" and int(cv["plane"][m.row]) == 4  # near
        assert int(cv["vertex_id"][m.row]) == -1  # a new vertex
        text = formula(app)
        assert "made on the near plane" in text and "P = N + t·(F − N)" in text
        assert f"{float(cv['t'][m.row]):.3f}"[:4] in text
        for head in ("plane", "t", "x", "y", "z", "w"):
            assert head in header(app).split()
        n_near = int((np.asarray(cv["plane"]) == 4).sum())
        assert f"match 1 of {n_near}" in app.status_line
        first = m.row
        await pilot.press("greater_than_sign")
        assert int(cv["plane"][m.row]) == 4 and m.row > first

    drive(app, body)


def test_d_the_history_of_an_overlapped_pixel(frames):
    """(d) `:pixel 120,60⏎ i` — 3 keystrokes at 80x24 (the inspector has a panel from 150
    columns): both fragments, in draw order, with their tests."""
    app = DebuggerApp(model=DebuggerModel(frames("default")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        await type_prompt(pilot, "colon", "pixel 120,60")
        await pilot.press("i")
        inspector = app.query_one(PixelInspector)
        assert inspector.display and inspector.region.width > 0
        text = inspector.plain
        assert "pixel (120, 60) · 2 fragments" in text
        assert text.index("near_red") < text.index("far_green") and "fail" in text

    drive(app, body)


def test_e_the_mip_level_a_fragment_read_and_its_lambda(frames):
    """(e) `8` — 1 keystroke in `rtgp tui textured`: the sample's λ and levels (`t` then
    shows them on the mip chain)."""
    app = DebuggerApp(model=DebuggerModel(frames("textured")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("8")
        assert m.focus == Selection("sample", 0)
        t = m.data.tables["texture_samples"]
        text = formula(app)
        assert "λ" in text and "level" in text
        assert f"{float(t['lam'][0]):.2f}"[:3] in text
        for head in ("λ", "λ'", "a", "b"):  # λ, λ' and the levels a and b
            assert head in header(app).split()
        await pilot.press("t")
        assert isinstance(app.screen, TextureScreen) and app.screen.view.row == 0

    drive(app, body)


def test_f_collide_pile_a_narrow_pair_and_a_broad_drop():
    """(f) `/ /` then `/ / End` — 5 keystrokes in `rtgp collide pile`: the pair that reached
    the narrow phase, then (back on all pairs) the last pair, dropped by the broad phase."""
    world = make_world("pile")
    simulate(world, 2, WORLDS["pile"].dt)
    app = CollisionApp(CollisionModel(world.trace))

    async def body(pilot: Pilot, app: CollisionApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("slash", "slash")
        assert m.filter == "narrow" and m.current is not None
        detail = app.query_one("#detail", TextView).plain
        assert "3 narrow" in detail  # its narrow-phase test, with the numbers
        await pilot.press("slash", "slash", "end")
        assert m.filter == "all"
        k = m.current
        assert k is not None and int(m.pairs.pair[k]) < 0  # not in the broad-phase list
        detail = app.query_one("#detail", TextView).plain
        assert "dropped: " in detail and "apart" in detail and "never see this pair" in detail

    drive(app, body, (160, 48))


# Prompts -----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("sigil", "text", "says"),
    [
        ("colon", "tri 99999", "no triangle 99999: the frame has"),
        ("colon", "pixel 12", "pixel takes x,y"),
        ("colon", "pixel 500,5", "outside the 160x120 frame"),
        ("colon", "teapot 3", "unknown target 'teapot'"),
        ("slash", "depth_pass == false and", "expected a column name"),
        ("slash", "dpeth_pass == false", "no column 'dpeth_pass'"),
        ("slash", "x >> 3", "expected a number or a word"),
        ("slash", "written == maybe", "written holds numbers"),
    ],
)
def test_a_bad_prompt_says_what_was_wrong_in_one_line(frames, sigil, text, says):
    app = DebuggerApp(model=DebuggerModel(frames("default")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("0")  # merging: its columns for the finds
        before = (m.stage_key, m.row, m.selection)
        await type_prompt(pilot, sigil, text)
        prompt = app.query_one(Prompt)
        message = str(prompt.query_one("#prompt-message").render())
        assert prompt.is_open and says in message and "\n" not in message
        assert (m.stage_key, m.row, m.selection) == before
        await pilot.press("escape")
        assert not prompt.is_open

    drive(app, body)


def test_find_filters_by_an_expression_over_the_columns(frames):
    app = DebuggerApp(model=DebuggerModel(frames("default")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("3")
        await type_prompt(pilot, "slash", "status == clipped")
        p = m.data.tables["primitives"]
        assert m.row == int(np.flatnonzero(np.asarray(p["status"]) == 1)[0])
        await pilot.press("0")
        await type_prompt(pilot, "slash", "depth_pass == false and x > 100")
        merge = m.data.tables["merge"]
        want = np.flatnonzero(~np.asarray(merge["depth_pass"]) & (np.asarray(merge["x"]) > 100))
        assert m.search is not None and np.array_equal(m.search.rows, want)
        assert m.row == int(want[0])
        await pilot.press("greater_than_sign", "greater_than_sign", "less_than_sign")
        assert m.row == int(want[1])
        await pilot.press("less_than_sign", "less_than_sign")  # wraps to the last match
        assert m.row == int(want[-1])
        # F: only the matches are shown; the arrows and Home move among them.
        await pilot.press("F", "home")
        table = app.query_one(RowTable)
        assert table.source is not None and table.source.n_rows == len(want)
        assert m.row == int(want[0])
        await pilot.press("down")
        assert m.row == int(want[1])
        shown = [int(line.split("│")[0].split()[-1]) for line in table_lines(table)]
        assert shown == [int(r) for r in want[: len(shown)]]  # frag ids are merge rows
        assert f"only the {len(want)} where" in str(app.query_one("#table-box").border_title)
        await pilot.press("F")
        assert table.source is not None and table.source.n_rows == m.n_rows()
        assert m.row == int(want[1])

    drive(app, body)


# Opening, the cursor row, Enter, the draw list ---------------------------------------------------
def test_opens_with_the_cursor_row_explained_and_says_where_the_step_cursor_is(frames):
    app = DebuggerApp(model=DebuggerModel(frames("default")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        assert "end of frame (n restarts)" in app.status_line
        assert m.focus == Selection("draw", 0) and "draw 0 · floor" in formula(app)
        await pilot.press("down", "enter")  # draw 1: the frame after it
        frag_draw = m.data.tables["fragments"]["draw_id"]
        assert m.timeline.done(m.cursor, "fragments") == int((frag_draw <= 1).sum())
        assert m.stage_key == "application" and "after draw 1" in app.status_line
        fb = app.query_one(FramebufferView)
        assert fb.mask is not None and fb.mask.sum() == int((frag_draw == 1).sum())
        await pilot.press("3", "enter")  # Enter in a table follows the row
        assert m.selection == Selection("prim", 1)  # the sphere's first triangle
        assert STAGE_KEYS.index(m.stage_key) > STAGE_KEYS.index("projection")

    drive(app, body)


def test_brackets_move_by_stage(frames):
    app = DebuggerApp(model=DebuggerModel(frames("default")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        seen = []
        for _ in STAGE_KEYS:
            await pilot.press("right_square_bracket")
            seen.append(m.stage_key)
        assert seen == [*STAGE_KEYS[1:], STAGE_KEYS[0]]
        await pilot.press("left_square_bracket")
        assert m.stage_key == STAGE_KEYS[-1]

    drive(app, body)


# Bursts ----------------------------------------------------------------------------------------
def _burst(app: DebuggerApp, key: str, n: int) -> None:
    """Queue ``n`` presses at once, as a held key or a fast typist sends them."""
    for _ in range(n):
        app.post_message(events.Key(key, None))


def test_ten_presses_in_one_burst_move_ten_stages_and_ten_rows(frames, monkeypatch):
    app = DebuggerApp(model=DebuggerModel(frames("default")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        chosen: list[str] = []
        set_stage = m.set_stage

        def spy(key: str) -> None:
            chosen.append(key)
            set_stage(key)

        monkeypatch.setattr(m, "set_stage", spy)
        app.query_one(StageNavigator).focus()
        await pilot.pause()
        _burst(app, "down", len(STAGE_KEYS))
        await pilot.pause()
        await pilot.pause()
        assert chosen == [*STAGE_KEYS[1:], STAGE_KEYS[0]]  # a move a stage, wrapping once
        await pilot.press("2")
        app.query_one(RowTable).focus()
        await pilot.pause()
        _burst(app, "down", 10)
        await pilot.pause()
        await pilot.pause()
        assert m.row == 10 and m.focus == Selection("vertex", 10)

    drive(app, body)


def test_a_burst_typed_after_the_sigil_reaches_the_prompt(frames):
    app = DebuggerApp(model=DebuggerModel(frames("default")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        before = (m.stage_key, m.pixel, m.overlay, dict(m.presets))
        app.post_message(events.Key("slash", "/"))
        for ch in "plane == right":  # p, l, n would be debugger keys
            app.post_message(events.Key("space" if ch == " " else ch, ch))
        await pilot.pause()
        await pilot.pause()
        assert app.query_one(Input).value == "plane == right"
        assert (m.stage_key, m.pixel, m.overlay, dict(m.presets)) == before

    drive(app, body)


# Modal screens own their keys ------------------------------------------------------------------
def _state(app: DebuggerApp) -> tuple:
    m = app.model
    assert m is not None
    fb = app.query_one(FramebufferView)
    return (
        m.stage_key,
        m.unit,
        m.overlay,
        m.cursor,
        m.pixel,
        dict(m.presets),
        dict(m.columns),
        fb.zoom,
        app.screen_stack[0].has_class("-inspect"),
        app.query_one(Prompt).is_open,
    )


def _debugger_keys() -> list[str]:
    keys = []
    for b in DebuggerApp.BINDINGS:
        for k in str(getattr(b, "key", "")).split(","):
            if k not in ("q", "escape", "question_mark"):
                keys.append(k)
    return keys


def test_the_texture_view_keys_never_reach_the_debugger(frames):
    """Every debugger key pressed in the texture view leaves the debugger exactly as it was;
    so do the texture view's own keys, but for its n / N, which pick the next textured
    fragment: the debugger's selection (and with it the pixel cursor) follows by design."""
    app = DebuggerApp(model=DebuggerModel(frames("textured")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        await pilot.press("8", "t")
        assert isinstance(app.screen, TextureScreen)
        before = _state(app)  # the view selected its sample (the pixel cursor moved to it)
        m = app.model
        assert m is not None
        selected = (m.selection, m.focus, m.pixel)
        own = [k for b in TextureScreen.BINDINGS for k in str(getattr(b, "key", "")).split(",")]
        for k in [k for k in _debugger_keys() if k not in own]:
            await pilot.press(k)
            assert isinstance(app.screen, TextureScreen), k
        assert _state(app) == before and (m.selection, m.focus, m.pixel) == selected
        own = [k for k in own if k not in ("escape", "q")]
        assert {"n", "N", "r", "z", "right_square_bracket"} <= set(own)
        for k in own:
            await pilot.press(k)
            assert isinstance(app.screen, TextureScreen), k
        await pilot.press("escape")
        if isinstance(app.screen, TextureScreen):  # m maximized one of its panels
            await pilot.press("escape")
        assert not isinstance(app.screen, TextureScreen)
        moved = lambda state: state[:4] + state[5:]  # noqa: E731 (the pixel follows n / N)
        assert moved(_state(app)) == moved(before)

    drive(app, body)


def test_the_snapshot_keys_never_reach_the_debugger(frames, monkeypatch, tmp_path):
    import rtgp_lab.snapshot as snap

    monkeypatch.setattr(snap, "snapshot", lambda *a, **k: np.zeros((30, 40, 3), dtype=np.uint8))
    monkeypatch.chdir(tmp_path)
    app = DebuggerApp(model=DebuggerModel(frames("default")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        await pilot.press("3", "down")
        before = (_state(app), m.selection, m.focus)
        await pilot.press("s")
        assert isinstance(app.screen, SnapshotScreen)
        await app.screen.workers.wait_for_complete()
        own = [k for b in SnapshotScreen.BINDINGS for k in str(getattr(b, "key", "")).split(",")]
        for k in [k for k in own if k not in ("escape", "q")] + _debugger_keys():
            await pilot.press(k)
            await app.screen.workers.wait_for_complete()
            assert isinstance(app.screen, SnapshotScreen), k
        await pilot.press("escape")
        if isinstance(app.screen, SnapshotScreen):  # m maximized its picture
            await pilot.press("escape")
        assert (_state(app), m.selection, m.focus) == before
        assert list(tmp_path.glob("rtgp-default-*.png"))  # its own w did write

    drive(app, body)


def test_q_quits_from_the_texture_view(frames):
    app = DebuggerApp(model=DebuggerModel(frames("textured")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        await loaded(pilot, app)
        await pilot.press("8", "t")
        assert isinstance(app.screen, TextureScreen)
        await pilot.press("q")
        await pilot.pause()
        assert not app.is_running

    drive(app, body)


def test_overlay_markers_keep_their_legend_colours_zoomed_out(frames):
    """The clipped overlay's new vertices (cyan) and outlines (yellow) are drawn after the
    frame is shrunk, so at 80x24 (1:7) they show in exactly the legend's colours."""
    app = DebuggerApp(model=DebuggerModel(frames("default")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        m = app.model
        assert m is not None
        m.set_overlay("clipped")
        app.refresh_views()
        await pilot.pause()
        fb = app.query_one(FramebufferView)
        assert fb.viewport is not None and fb.viewport.scale < 0.2
        colours = set()
        for y in range(fb.size.height):
            for seg in fb.render_line(y):
                for c in (seg.style.color, seg.style.bgcolor) if seg.style else ():
                    if c is not None and c.triplet is not None:
                        colours.add(tuple(c.triplet))
        legend = {label: rgb for label, rgb in m.painter.legend("clipped") if rgb}
        assert (60, 230, 240) in colours and (240, 210, 40) in colours, legend

    drive(app, body)


def test_the_study_screen_runs_a_study_and_shows_its_table_and_chart(frames, monkeypatch):
    """y opens the studies; Enter runs the highlighted one in a worker (here a fake study
    that reports a table and one chart through the studies' report()); the debugger's keys
    do nothing there."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rtgp_lab.study import registry
    from rtgp_lab.study.figures import report, save_figure
    from rtgp_lab.tui.screens.study_screen import StudyScreen

    def chart(result, out):
        fig, ax = plt.subplots()
        ax.loglog([1, 10, 100], [1, 0.1, 0.01], label="fake method")
        ax.set(title="error against time")
        return save_figure(fig, out / "fake.png")

    def fake(out):
        return report({"ok": 1}, lambda r: "method  error\nfake    0.01", chart, out)

    monkeypatch.setattr(registry, "STUDIES", {"fake": fake, **registry.STUDIES})
    app = DebuggerApp(model=DebuggerModel(frames("default")))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        before = _state(app)
        await pilot.press("y")
        assert isinstance(app.screen, StudyScreen)
        await pilot.press("home", "enter")
        await app.screen.workers.wait_for_complete()
        await pilot.pause()
        text = app.screen.query_one(TextView).plain
        assert "method  error" in text and "error against time" in text
        assert "fake method" in text and "done in" in str(
            app.screen.query_one("#study-caption").render()
        )
        for k in ("n", "o", "u", "c", "2", "right_square_bracket"):
            await pilot.press(k)
        await pilot.press("escape")
        assert not isinstance(app.screen, StudyScreen) and _state(app) == before

    drive(app, body, (120, 40))
