"""DebuggerApp: the step-through debugger over a frame's trace.

    ┌ title bar: the frame, the step cursor, the last action's message ──────────────────┐
    │ stages (counters) │ the stage's table: ▶ step row, ● related to the selection      │
    │ framebuffer (▀)   │ formula panel: the cursor row's equation  │ pixel inspector    │
    │ : goto / find prompt (when open)                                                   │
    └ footer: main keys ─────────────────────────────────────────────────────────────────┘

``tui/layout.py`` sizes the panels: the table keeps every stage's key columns at any width
from 80 columns (the stage list folds into a strip above it when both do not fit); the
inspector has its own panel when the formula keeps room beside it, else ``i`` swaps them.
The screen appears at once; the frame renders (or a trace loads and replays) in a worker
thread with a progress bar. Keys become DebuggerModel calls, then every panel redraws from
the model (``refresh_views``); widgets hold only their own view state (scroll, zoom).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from textual import events, work
from textual.app import App, ComposeResult, SystemCommand
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widget import Widget
from textual.widgets import Footer, Static

from rtgp_lab.tui.keymap import key, keymap_rows
from rtgp_lab.tui.screens.help_screen import HelpScreen, binding_rows
from rtgp_lab.tui.stages import STAGES
from rtgp_lab.tui.widgets.formula_panel import FormulaPanel
from rtgp_lab.tui.widgets.framebuffer_view import FramebufferView
from rtgp_lab.tui.widgets.loading_panel import LoadingPanel, load_then_install
from rtgp_lab.tui.widgets.pixel_inspector import PixelInspector
from rtgp_lab.tui.widgets.prompt import Prompt
from rtgp_lab.tui.widgets.row_table import RowTable
from rtgp_lab.tui.widgets.stage_nav import NavLine, StageNavigator

if TYPE_CHECKING:
    from rtgp_lab.tui.layout import Plan
    from rtgp_lab.tui.model import DebuggerModel

CSS = """
#titlebar { height: 1; background: $panel; color: $text; text-style: bold; padding: 0 1; }
#loading { height: 1fr; padding: 1 2; }
#loading-bar { width: 60; }
#body { height: 1fr; display: none; }
.panel { border-top: solid $panel-lighten-2; border-title-color: $text-muted; }
.panel:focus, .panel:focus-within { border-top: solid $accent; border-title-color: $text; }
#column-help, #fb-status, #fb-legend {
    height: 1; color: $text-muted; text-wrap: nowrap; text-overflow: ellipsis;
}
#top { height: 1fr; }
#bottom { height: 12; }
#nav { width: 27; height: 1fr; }
#table-box { width: 1fr; }
#fb-box { width: 28; }
#fb { height: 1fr; }
#table { height: 1fr; }
#formula { width: 1fr; }
#inspector { width: 40; display: none; }
Screen.-strip #top { layout: vertical; }
Screen.-strip #nav { width: 1fr; height: 1; border-top: none; }
Screen.-side #inspector { display: block; }
Screen.-inspect #inspector { display: block; width: 1fr; }
Screen.-inspect #formula { display: none; }
Screen.-side.-inspect #inspector { width: 40; }
Screen.-side.-inspect #formula { display: block; }
"""

INTRO = (
    "rtgp step-through debugger. The stage list mirrors the notes' pipeline; each stage "
    "shows its trace rows. Moving in a table selects a row: ● marks the rows linked to it "
    "in every stage, the formula panel shows its equation with the actual numbers. The step "
    "cursor (n / N) replays the frame one unit of work at a time; the framebuffer shows the "
    "frame as built up to it."
)


class DebuggerApp(App[None]):
    """The debugger; give it a source to load (scene, built-in name, trace) or a model."""

    TITLE = "rtgp"
    CSS = CSS
    BINDINGS: ClassVar[list[BindingType]] = [
        key("q", "quit", "quit the debugger"),
        key("question_mark", "help"),
        # Priority: a burst typed right after the sigil reaches the prompt, not the panels.
        Binding("colon", "prompt('goto')", "go to", priority=True,
                tooltip="go to: pixel 320,240 · tri 1280 · vertex 17 · frag 5000 · draw 2 · "
                "cv 3 · piece 12 · sample 40 · a stage"),
        key("slash", "prompt('find')", priority=True,
                tooltip="find rows of the table by an expression over its columns: "
                "status == clipped, depth_pass == false and x > 300 (> < next, previous)"),
        Binding("F", "toggle_filter", "only matches", show=False,
                tooltip="show only the rows of the last find, or every row again"),
        Binding("greater_than_sign", "find_next(1)", "next match", show=False,
                tooltip="the next row of the last find"),
        Binding("less_than_sign", "find_next(-1)", "previous match", show=False,
                tooltip="the previous row of the last find"),
        key("n", "step(1)", "step forward one unit of work (at the end: back to the start)"),
        key("N", "step(-1)", "step back one unit of work", show=False),
        key("right_square_bracket", "next_stage(1)", show=False,
            tooltip="the next stage's table (the selection is followed into it)"),
        key("left_square_bracket", "next_stage(-1)", "the previous stage's table", show=False),
        Binding("right_curly_bracket", "jump_stage(1)", "segment ▶", show=False,
                tooltip="step cursor to the end of its segment (vertices, triangles, pieces, "
                "fragments)"),
        Binding("left_curly_bracket", "jump_stage(-1)", "◀ segment", show=False,
                tooltip="step cursor back to the start of its segment"),
        Binding("u", "cycle_unit", "unit", show=False,
                tooltip="the step unit: vertex, triangle, fragment, draw"),
        Binding("c", "cycle_preset(1)", "cols",
                tooltip="the table's next column preset (the first is the stage's key columns; "
                "the last, all, scrolls with ← →)"),
        Binding("C", "cycle_preset(-1)", "columns back", show=False,
                tooltip="the table's previous column preset"),
        key("o", "cycle_overlay(1)", show=False, tooltip="framebuffer overlay: colour, depth, "
            "triangle id, overdraw, depth fail, culled, clipped, λ level"),
        Binding("O", "cycle_overlay(-1)", "overlay back", show=False,
                tooltip="the previous overlay"),
        Binding("f", "follow(1)", "follow",
                tooltip="follow the selection to the next stage holding its products"),
        Binding("b", "follow(-1)", "sources", show=False,
                tooltip="follow the selection back to its sources"),
        key("g", "goto(0)", "step cursor to the start", show=False),
        Binding("x", "step_to_row", "run to row", show=False,
                tooltip="step cursor to just after the table's row (a draw: the frame after it)"),
        key("G", "goto(1)", "step cursor to the end (the finished frame)", show=False),
        key("i", "toggle_inspector", show=False,
            tooltip="the pixel inspector in place of the formulas (when it has no panel)"),
        Binding("p", "pick_pixel", "pick pixel", show=False,
                tooltip="select the pixel under the pixel cursor (its history everywhere)"),
        Binding("t", "texture", "texture",
                tooltip="texture view: the mip chain and the selected sample's footprint "
                "(in the framebuffer: the pixel cursor's)"),
        key("s", "snapshot('world')", "3D snapshot: world space, camera frustum, the selection",
            show=False),
        Binding("S", "snapshot('ndc')", "3D NDC", show=False,
                tooltip="3D snapshot: NDC, the view volume, clipping of the selection"),
        key("m", "screen.maximize", show=False),
        key("y", "studies", show=False),
        Binding("escape", "screen.minimize", "restore", show=False,
                tooltip="restore a maximized panel"),
        *(
            Binding(str((k + 1) % 10), f"stage({k})", f"stage {k + 1}", show=False,
                    tooltip=f"show the stage '{STAGES[k].title}'")
            for k in range(min(len(STAGES), 10))
        ),
    ]  # fmt: skip

    def __init__(
        self,
        source: str = "default",
        size: tuple[int, int] = (640, 480),
        model: DebuggerModel | None = None,
        stage: str | None = None,
        cull: str = "none",
    ) -> None:
        """Open ``source`` rendered at ``size`` with culling ``cull`` (or show ``model``), at
        ``stage`` (a key of ``stages.STAGES``, e.g. ``clipping``; default: the application
        stage)."""
        super().__init__()
        self.source = source
        self.cull = cull
        self.frame_size = size
        self.model: DebuggerModel | None = model
        self.start_stage = stage
        self.load_error: str | None = None
        self.status_line = ""
        self._legend_for: str | None = None
        self.layout_plan: Plan | None = None
        # A multi-pass frame: the frame's own model, and each earlier pass's, built when
        # the navigator first shows it; ``shown_pass`` is the pass on screen (None: the
        # frame).
        self.frame_model: DebuggerModel | None = None
        self.pass_models: dict[int, DebuggerModel] = {}
        self.shown_pass: int | None = None

    # Layout -------------------------------------------------------------------------------
    def compose(self) -> ComposeResult:
        yield Static("rtgp", id="titlebar")
        yield LoadingPanel(id="loading")
        with Vertical(id="body"):
            with Horizontal(id="top"):
                yield StageNavigator(id="nav", classes="panel")
                with Vertical(id="table-box", classes="panel"):
                    yield RowTable(id="table")
                    yield Static("", id="column-help")
            with Horizontal(id="bottom"):
                with Vertical(id="fb-box", classes="panel"):
                    yield FramebufferView(id="fb")
                    yield Static("", id="fb-status")
                    yield Static("", id="fb-legend")
                yield FormulaPanel(id="formula", classes="panel")
                yield PixelInspector(id="inspector", classes="panel")
        yield Prompt(id="prompt")
        # Compact: every key the footer shows fits in 80 columns (? lists the rest).
        yield Footer(compact=True)

    def on_resize(self, event: events.Resize) -> None:
        self.apply_layout(event.size.width, event.size.height)
        # The zoom label and the table's columns depend on the panels' new sizes.
        self.call_after_refresh(self.refresh_views)

    def apply_layout(self, width: int, height: int) -> None:
        """Size the panels for the terminal (``layout.plan``)."""
        from rtgp_lab.tui.layout import plan

        aspect = self.frame_size[0] / max(self.frame_size[1], 1)
        if self.model is not None:
            aspect = self.model.data.width / max(self.model.data.height, 1)
        p = plan(width, height, aspect)
        self.layout_plan = p
        main = self.screen_stack[0]
        main.set_class(p.strip, "-strip")
        main.set_class(p.inspector, "-side")
        self.query_one("#bottom").styles.height = p.bottom_h
        self.query_one("#fb-box").styles.width = p.fb_w
        nav = self.query_one(StageNavigator)
        if nav.strip != p.strip:
            nav.strip = p.strip
            nav.refresh(layout=True)

    def on_mount(self) -> None:
        self.query_one("#nav").border_title = "stages"
        self.query_one("#inspector").border_title = "pixel inspector"
        self.query_one("#formula").border_title = "formula"
        if self.model is not None:
            self.install(self.model)
        else:
            self._status(f"loading {self.source}")
            # Paint the first screen before the worker's imports start competing for the GIL.
            self.call_after_refresh(self.load_frame)

    @work(thread=True, exclusive=True, group="load")
    def load_frame(self) -> None:
        """Render or load the source off the UI thread, reporting each phase."""
        from rtgp_lab.pipeline.frame import RenderError
        from rtgp_lab.scene.errors import SceneError
        from rtgp_lab.trace.store import TraceError
        from rtgp_lab.tui.source import Progress, load_model

        def load(progress: Progress) -> DebuggerModel:
            return load_model(self.source, self.frame_size, progress, self.cull)

        errors = (SceneError, TraceError, RenderError, ValueError, KeyError, OSError)
        load_then_install(self, self.source, load, self.install, errors)

    def install(self, model: DebuggerModel) -> None:
        """Show ``model``: hide the loading panel, draw every panel."""
        self.model = model
        self.frame_model = model
        if self.start_stage is not None:
            model.set_stage(self.start_stage)
        self.title = f"rtgp · {model.data.title}"
        self.query_one(LoadingPanel).display = False
        self.query_one("#body").display = True
        self.query_one(RowTable).focus()
        self.refresh_views()
        self.warm_overlays()

    @work(thread=True, exclusive=True, group="warm")
    def warm_overlays(self) -> None:
        """Compute the culled, clipped and λ level overlays' data now, so switching is
        instant."""
        if self.model is not None:
            self.model.geometry.culled_mask()
            self.model.geometry.clipped_marks()
            self.model.painter.lod_rgb()

    # Drawing ------------------------------------------------------------------------------
    def _status(self, text: str) -> None:
        """The title bar: the frame's name, then ``text`` (the step cursor, a message).

        A Static updated without layout: a Header would lay the whole screen out again on
        every change of its subtitle, which costs more than the rest of a key press.
        """
        line = f"{self.title} — {text}"
        if line != self.status_line:
            self.status_line = line
            self.query_one("#titlebar", Static).update(line, layout=False)

    def nav_lines(self) -> list[NavLine]:
        from rtgp_lab.tui.stages import GROUPS, compact

        assert self.model is not None
        m = self.model
        counters = m.data.counters
        lines: list[NavLine] = []
        frame = self.frame_model or m
        if frame.passes:  # a multi-pass frame: its passes in the order they are drawn
            lines.append(NavLine("passes"))
            kinds = [t.meta.get("pass", {}).get("kind", "depth") for t in frame.passes]
            order = [k for k, kind in enumerate(kinds) if kind != "post"]
            after = [k for k, kind in enumerate(kinds) if kind == "post"]
            for n, k in enumerate([*order, None, *after]):
                if k is None:  # the scene's own draws
                    lines.append(NavLine(f"{n} frame", "pass:frame",
                                         f"{frame.data.width}x{frame.data.height}",
                                         self.shown_pass is None))  # fmt: skip
                    continue
                t = frame.passes[k]
                declared = t.meta.get("pass")  # a declared pass; else a shadow map's
                name = (
                    declared["name"]
                    if declared
                    else t.scene().name.rpartition(" / ")[2].removeprefix("shadow pass of ")
                )
                size = f"{t.width}x{t.height}" if t.width != t.height else f"{t.width}²"
                lines.append(NavLine(f"{n} {kinds[k]} {name}", f"pass:{k}", size,
                                     self.shown_pass == k))  # fmt: skip
        for group in GROUPS:
            stages = [s for s in STAGES if s.group == group]
            if len(stages) == 1 and stages[0].title != group:
                # A group of one stage (the application) is a single line.
                s = stages[0]
                lines.append(NavLine(group, s.key, compact(counters.get(s.counters[0][1], 0))))
                continue
            lines.append(NavLine(group))
            for s in stages:
                counter = compact(counters.get(s.counters[0][1], 0)) if s.counters else ""
                lines.append(NavLine(s.title, s.key, counter, s.segment == m.segment))
        return lines

    def refresh_views(self, table: bool = True, pixel: bool = True) -> None:
        """Redraw every panel from the model."""
        from rtgp_lab.tui.table_source import ViewSource
        from rtgp_lab.tui.widgets.pixel_inspector import history_text

        m = self.model
        if m is None:
            return
        label = m.step_label().removeprefix("step: ")
        # The last action's message first: on a narrow screen it is what must not be cut.
        self._status((f"{m.message} · " if m.message else "") + label)
        self.query_one(StageNavigator).show(self.nav_lines(), m.stage_key)
        if table:
            src = ViewSource(m)
            self.query_one(RowTable).show(src)
            _set_title(self.query_one("#table-box"), src.title())
            self.query_one("#column-help", Static).update(src.column_help(), layout=False)
        fb = self.query_one(FramebufferView)
        fb.show(m.image(), m.pixel, m.image_pool, m.selection_mask(), m.painter.marks(m.overlay))
        x, row = m.pixel
        _set_title(self.query_one("#fb-box"), f"frame · {m.overlay}")
        status = f"({x}, {row}) {fb.zoom_label()} · {m.pixel_value()}"
        self.query_one("#fb-status", Static).update(status, layout=False)
        self._legend(m.overlay)
        self._formula()
        if pixel:
            names = [mesh.name for mesh in m.data.scene.meshes]
            self.query_one(PixelInspector).show(
                history_text(m.pixel, m.pixel_history(), names, m.pixel_value())
            )

    def _formula(self) -> None:
        """The formula panel's text, drawn for its content size less the line of its
        "… more lines" note (the lobe's plot fits it, shown whole when scrolled to)."""
        from rtgp_lab.tui.formulas import explain

        if self.model is not None:
            panel = self.query_one(FormulaPanel)
            panel.show(explain(self.model, panel.size.width, panel.size.height - 1))

    def _legend(self, overlay: str) -> None:
        """The overlay's colours under the framebuffer, and how the selection shows."""
        from rich.text import Text

        if self._legend_for == overlay or self.model is None:
            return
        self._legend_for = overlay
        text = Text()
        for label, rgb in self.model.painter.legend(overlay):
            if rgb is not None:
                text.append("██", style=f"rgb({rgb[0]},{rgb[1]},{rgb[2]})")
            text.append(f"{label} ")
        text.append("· lighter: the selection", style="italic")
        self.query_one("#fb-legend", Static).update(text, layout=False)

    # Actions ------------------------------------------------------------------------------
    def action_step(self, direction: int) -> None:
        if self.model is not None:
            self.model.step(direction)
            self.refresh_views()

    def action_next_stage(self, direction: int) -> None:
        if self.model is not None:
            self.model.next_stage(direction)
            self.refresh_views()

    def action_toggle_filter(self) -> None:
        if self.model is not None:
            self.model.toggle_filter()
            self.refresh_views()

    def action_find_next(self, direction: int) -> None:
        if self.model is not None:
            self.model.find_next(direction)
            self.refresh_views()

    def action_prompt(self, kind: str) -> None:
        """Open the goto (``:``) or find (``/``) prompt above the footer."""
        if self.model is not None:
            self.query_one(Prompt).open(kind)

    def on_prompt_submitted(self, message: Prompt.Submitted) -> None:
        from rtgp_lab.tui.query import QueryError

        m = self.model
        prompt = self.query_one(Prompt)
        if m is None:
            return
        try:
            if message.kind == "goto":
                m.go(message.text)
            else:
                m.find(message.text)
        except QueryError as exc:
            prompt.error(str(exc))
            return
        prompt.close()
        self.query_one(RowTable).focus()
        self.refresh_views()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """The debugger's keys act only on the debugger's own screen: a key pressed in the
        texture view, a snapshot or the help never changes the debugger behind it."""
        if len(self.screen_stack) > 1 and action in _SCREEN_ACTIONS:
            return False
        if action == "prompt" and self.query_one(Prompt).is_open:
            return False  # the key is typed into the open prompt
        return True

    def action_jump_stage(self, direction: int) -> None:
        if self.model is not None:
            self.model.jump_stage(direction)
            self.refresh_views()

    def action_goto(self, end: int) -> None:
        if self.model is not None:
            self.model.goto(self.model.timeline.end if end else 0)
            self.refresh_views()

    def action_step_to_row(self) -> None:
        if self.model is not None:
            self.model.step_to_row()
            self.refresh_views()

    def action_cycle_unit(self) -> None:
        if self.model is not None:
            self.model.cycle_unit()
            self.refresh_views(table=False, pixel=False)

    def action_set_unit(self, unit: str) -> None:
        if self.model is not None:
            self.model.set_unit(unit)
            self.refresh_views(table=False, pixel=False)

    def action_cycle_preset(self, direction: int) -> None:
        if self.model is not None:
            self.model.cycle_preset(direction)
            self.refresh_views(pixel=False)

    def action_cycle_overlay(self, direction: int) -> None:
        if self.model is not None:
            self.model.cycle_overlay(direction)
            self.refresh_views(table=False, pixel=False)

    def action_set_overlay(self, mode: str) -> None:
        if self.model is not None:
            self.model.set_overlay(mode)
            self.refresh_views(table=False, pixel=False)

    def action_follow(self, direction: int) -> None:
        if self.model is not None:
            self.model.follow(direction)
            self.refresh_views()

    def action_stage(self, index: int) -> None:
        from rtgp_lab.tui.stages import STAGE_KEYS

        if self.model is not None and 0 <= index < len(STAGE_KEYS):
            self.model.set_stage(STAGE_KEYS[index])
            self.refresh_views()

    def action_show_stage(self, key: str) -> None:
        if self.model is not None:
            self.model.set_stage(key)
            self.refresh_views()

    def action_toggle_inspector(self) -> None:
        self.screen.toggle_class("-inspect")

    def action_pick_pixel(self) -> None:
        if self.model is not None:
            self.model.select_pixel()
            self.refresh_views()

    def action_studies(self) -> None:
        """The study screen (its keys are its own)."""
        from rtgp_lab.tui.screens.study_screen import StudyScreen

        if not isinstance(self.screen, StudyScreen):
            self.push_screen(StudyScreen())

    def action_help(self) -> None:
        self.push_screen(HelpScreen(self.key_rows(), INTRO))

    def key_rows(self) -> list[tuple[str, str, str]]:
        """Every binding of the app and its widgets, for the help screen."""
        rows = keymap_rows()
        rows += binding_rows(
            [
                ("everywhere", self.BINDINGS),
                ("stage table", RowTable.BINDINGS),
                ("stage list", StageNavigator.BINDINGS),
                ("framebuffer", FramebufferView.BINDINGS),
                ("3D snapshot", _snapshot_bindings()),
                ("texture view", _texture_bindings()),
            ]
        )
        rows += [
            ("everywhere", "Tab ⇧Tab", "move the focus between panels"),
            (
                "everywhere",
                "^p",
                "command palette: stages, overlays, units, texture view, snapshots",
            ),
            ("mouse", "click", "select a table row, a stage, or a framebuffer pixel"),
            ("mouse", "wheel", "move in the table"),
        ]
        return rows

    def action_texture(self) -> None:
        """Open the texture screen on the selected texture sample, or (from the
        framebuffer, or with nothing textured selected) the pixel cursor's."""
        from rtgp_lab.tui.screens.texture_screen import TextureScreen

        m = self.model
        if m is None or isinstance(self.screen, TextureScreen):
            return
        row, why = m.texture_sample(at_pixel=isinstance(self.focused, FramebufferView))
        if row is None:
            m.message = why
            self.notify(why, title="texture view", severity="warning")
            self.refresh_views(table=False, pixel=False)
            return
        self.push_screen(TextureScreen(m, row), lambda _: self.refresh_views())

    def action_snapshot(self, view: str) -> None:
        from rtgp_lab.tui.screens.snapshot_screen import SnapshotScreen

        m = self.model
        if m is None:
            return
        prim, vertex = self._snapshot_selection()

        def render(which: str) -> np.ndarray:
            from rtgp_lab.snapshot import snapshot

            return snapshot(m.data.trace, which, prim=prim, vertex=vertex, size=(960, 720))

        self.push_screen(SnapshotScreen(render, m.data.scene.name, view))

    def _snapshot_selection(self) -> tuple[int | None, int | None]:
        """The triangle (and vertex) the 3D pictures highlight, from the selection."""
        from rtgp_lab.tui.follow import Related

        m = self.model
        if m is None or m.focus is None:
            return None, None
        sel = m.focus  # the row under the cursor (or the picked pixel)
        related = m.related if sel == m.selection else Related(m.data, sel)
        prims = related.ids["primitives"]
        prim = int(prims[0]) if len(prims) else None
        return prim, (sel.id if sel.kind == "vertex" else None)

    # Widget messages ----------------------------------------------------------------------
    def on_row_table_moved(self, message: RowTable.Moved) -> None:
        if self.model is not None:
            self.model.move_shown(message.delta, message.to)
            self.refresh_views()

    def on_framebuffer_view_resized(self, message: FramebufferView.Resized) -> None:
        """The zoom label depends on the panel's size: redraw the status under it."""
        self.refresh_views(table=False, pixel=False)

    def on_formula_panel_resized(self, message: FormulaPanel.Resized) -> None:
        """The lobe's plot is drawn to fit the panel: ask for the text again."""
        self._formula()

    def on_row_table_chosen(self, message: RowTable.Chosen) -> None:
        """Enter: in the draw list, the frame after the draw; elsewhere, follow the row."""
        m = self.model
        if m is None:
            return
        if m.view.name == "draws":
            m.step_to_row()
        else:
            m.move_row(0)  # the cursor row becomes the followed selection
            m.follow(1)
        self.refresh_views()

    def on_row_table_column_moved(self, message: RowTable.ColumnMoved) -> None:
        if self.model is not None:
            self.model.move_column(message.delta)
            self.refresh_views(pixel=False)

    def show_pass(self, which: str) -> None:
        """Show pass ``which`` of a multi-pass frame (its index, or ``frame``): the same
        stages, tables and overlays over that pass's trace."""
        from rtgp_lab.tui.data import FrameData
        from rtgp_lab.tui.model import DebuggerModel

        frame = self.frame_model
        if frame is None:
            return
        if which == "frame":
            self.shown_pass, self.model = None, frame
        else:
            k = int(which)
            if k not in self.pass_models:
                t = frame.passes[k]
                data = FrameData.from_trace(t, f"{t.scene().name} {t.width}x{t.height}")
                self.pass_models[k] = DebuggerModel(data)
            self.shown_pass, self.model = k, self.pass_models[k]
        self.title = f"rtgp · {self.model.data.title}"
        self.apply_layout(self.size.width, self.size.height)
        self.refresh_views()

    def on_stage_navigator_chosen(self, message: StageNavigator.Chosen) -> None:
        if message.key.startswith("pass:"):
            self.show_pass(message.key.removeprefix("pass:"))
            return
        if self.model is not None:
            self.model.set_stage(message.key)
            self.refresh_views()

    def on_framebuffer_view_pixel_moved(self, message: FramebufferView.PixelMoved) -> None:
        if self.model is not None:
            self.model.move_pixel(message.dx, message.dy)
            self.refresh_views(table=False)

    def on_framebuffer_view_pixel_picked(self, message: FramebufferView.PixelPicked) -> None:
        if self.model is not None:
            self.model.set_pixel(message.x, message.row)
            self.model.select_pixel()
            self.refresh_views()

    # Command palette ----------------------------------------------------------------------
    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        # Imported here: the palette's overlays import the pipeline (numba), which the first
        # screen must not wait for.
        from rtgp_lab.tui.palette import debugger_commands

        yield from super().get_system_commands(screen)
        if self.model is not None:
            yield from debugger_commands(self, self.model.painter.gbuffer is not None)


#: The debugger's actions that belong to its main screen (everything but quit and help).
_SCREEN_ACTIONS = frozenset(
    b.action.split("(")[0]
    for b in DebuggerApp.BINDINGS
    if isinstance(b, Binding) and b.action not in ("quit", "help")
)


def _set_title(widget: Widget, title: str) -> None:
    """Set a panel's border title only when it changes (each change redraws the panel)."""
    if str(widget.border_title or "") != title:
        widget.border_title = title


def _texture_bindings() -> list[Binding]:
    from rtgp_lab.tui.screens.texture_screen import TextureScreen

    return [b for b in TextureScreen.BINDINGS if isinstance(b, Binding)]


def _snapshot_bindings() -> list[Binding]:
    from rtgp_lab.tui.screens.snapshot_screen import SnapshotScreen

    return [b for b in SnapshotScreen.BINDINGS if isinstance(b, Binding)]
