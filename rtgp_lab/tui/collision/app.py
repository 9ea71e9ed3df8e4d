"""CollisionApp: step through a recorded collision world, pair by pair and phase by phase.

    ┌ title bar: the world, step i/N, t, the broad-phase method, the filter ────────────────┐
    │ timeline: a bar per step (contact points, or another metric), • events, ▲ the step    │
    │ pairs: one line per pair, a column per phase  │ the selected pair's tests, as formulas │
    │ (kept, or why it was dropped)                 │ the step's counters and the cost model │
    └ footer: main keys ────────────────────────────────────────────────────────────────────┘

Below 120 columns the pair panel and the counters share the lower panel (``i`` switches).
The keys it shares with the debugger (n N ] [ g G / o i s m q ?) come from ``tui/keymap.py``.
The screen appears at once; the world is stepped (or a trace loaded) in a worker thread with
a progress bar. Keys become CollisionModel calls, then every panel redraws from the model.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any, ClassVar

import numpy as np
from textual import work
from textual.app import ComposeResult, SystemCommand
from textual.binding import Binding, BindingType
from textual.containers import Grid, Vertical
from textual.screen import Screen
from textual.widgets import Footer, Static

from rtgp_lab.collision.record import WorldTrace
from rtgp_lab.tui.app import _set_title
from rtgp_lab.tui.collision.model import EVENT_WINDOW, FILTERS, STRIP_METRICS, CollisionModel
from rtgp_lab.tui.keymap import key, keymap_rows
from rtgp_lab.tui.screens.help_screen import binding_rows
from rtgp_lab.tui.step_app import STEP_CSS, StepApp, step_keys
from rtgp_lab.tui.widgets.loading_panel import LoadingPanel, load_then_install
from rtgp_lab.tui.widgets.row_table import RowTable
from rtgp_lab.tui.widgets.step_strip import StepStrip
from rtgp_lab.tui.widgets.text_view import TextView

#: load(progress) -> the trace to show; progress(message, done, total).
Loader = Callable[[Callable[[str, int, int], None]], WorldTrace]

#: The CSS of this screen beside the step screens' (``STEP_CSS``).
CSS = """
#strip-box { display: none; }
#body { height: 1fr; display: none; }
#column-help { height: 1; color: $text-muted; text-wrap: nowrap; text-overflow: ellipsis; }
#pairs { height: 1fr; }
Screen.-narrow #strip-box { height: 3; }
Screen.-narrow #strip { height: 2; }
Screen.-narrow #body { grid-size: 1 2; grid-rows: 1fr 9; }
Screen.-narrow #counters { display: none; }
Screen.-narrow.-counters #counters { display: block; }
Screen.-narrow.-counters #detail { display: none; }
Screen.-wide #body { grid-size: 2 2; grid-columns: 1fr 52; grid-rows: 1fr 17; }
Screen.-wide #table-box { row-span: 2; }
"""

INTRO = (
    "rtgp collide: a recorded collision world, step by step. The timeline has a bar per "
    "step; n / N step, ] / [ jump to the next / previous step where a pair starts "
    "touching after 10 or more steps apart (a landing, an impact). The pair table lists every "
    "pair of bodies (all of them for worlds of up to 64 bodies) with what each phase made of "
    "it: kept, or the test and the numbers that dropped it (pair: the index in the step's "
    "broad-phase list, — when the broad phase dropped it; ← → (h / l) move the column cursor over "
    "the phases). The panel beside it shows the "
    "selected pair's tests as formulas; the one below, the step's counters and the cost "
    "model t = n_v c_v + n_p c_p + n_u c_u. s makes a 3D picture of the step (pyvista): "
    "AABBs, the pair's volumes, contacts and normals."
)


class CollisionApp(StepApp[CollisionModel]):
    """The collision screen; give it a model, or a loader and a name to show while loading."""

    TITLE = "rtgp collide"
    CSS = STEP_CSS + CSS
    INTRO = INTRO
    HORIZONTAL_BREAKPOINTS = [(0, "-narrow"), (120, "-wide")]  # noqa: RUF012
    # The keys shared with the debugger come from the one keymap (tui/keymap.py).
    BINDINGS: ClassVar[list[BindingType]] = [
        *step_keys("the next step", "the previous step", "the first step", "the last step"),
        key("right_square_bracket", "event(1)",
            "the next step where a pair starts touching (after 10+ steps apart)"),
        key("left_square_bracket", "event(-1)",
            "the previous step where a pair starts touching (after 10+ steps apart)"),
        key("slash", "cycle_filter", "list: " + " / ".join(FILTERS.values())),
        key("o", "cycle_metric", show=False, tooltip="timeline bars: "
            + " / ".join(label for _, label in STRIP_METRICS.values())),
        key("i", "toggle_counters", show=False,
            tooltip="below 120 columns: the step's counters in place of the pair's tests"),
        key("s", "snapshot", "3D snapshot of the step: bodies, AABBs, the selected pair's "
            "volumes, contacts and normals (pyvista)"),
        key("m", "screen.maximize", show=False),
        key("y", "studies", show=False),
        Binding("escape", "screen.minimize", "restore", show=False,
                tooltip="restore a maximized panel"),
    ]  # fmt: skip

    def __init__(
        self,
        model: CollisionModel | None = None,
        loader: Loader | None = None,
        name: str = "world",
    ) -> None:
        super().__init__(model)
        if model is None and loader is None:
            raise ValueError("CollisionApp needs a model or a loader")
        self.loader = loader
        self.source_name = name if model is None else model.title
        self.load_error: str | None = None

    # Layout -------------------------------------------------------------------------------
    def compose(self) -> ComposeResult:
        yield Static("rtgp collide", id="titlebar")
        yield LoadingPanel(id="loading")
        with Vertical(id="strip-box", classes="panel"):
            yield StepStrip(id="strip")
        with Grid(id="body"):
            with Vertical(id="table-box", classes="panel"):
                yield RowTable(id="pairs")
                yield Static("", id="column-help")
            yield TextView(id="detail", classes="panel")
            yield TextView(id="counters", classes="panel")
        yield Footer()

    def on_mount(self) -> None:
        self.query_one("#counters").border_title = "step counters · cost model"
        if self.model is not None:
            self.install(self.model)
        else:
            self._status(f"loading {self.source_name}")
            self.call_after_refresh(self.load_world)

    @work(thread=True, exclusive=True, group="load")
    def load_world(self) -> None:
        """Step the world (or read the trace) off the UI thread, with a progress bar."""
        from rtgp_lab.trace.store import TraceError

        loader = self.loader
        assert loader is not None
        name = self.source_name
        load_then_install(self, name, lambda progress: CollisionModel(loader(progress), name),
                          self.install, (TraceError, ValueError, KeyError, OSError))  # fmt: skip

    def install(self, model: CollisionModel) -> None:
        """Show ``model``: hide the loading panel, draw every panel."""
        self.model = model
        method = model.trace.settings().broad_phase
        self.title = f"rtgp collide · {model.title} · {method}"
        self.query_one(LoadingPanel).display = False
        self.query_one("#strip-box").display = True
        self.query_one("#body").display = True
        self.query_one(RowTable).focus()
        self.refresh_views()

    # Drawing ------------------------------------------------------------------------------
    def refresh_views(self) -> None:
        """Redraw every panel from the model."""
        from rtgp_lab.tui.collision.formulas import pair_text, step_text
        from rtgp_lab.tui.collision.pair_table import PairSource

        m = self.model
        if m is None:
            return
        status = f"step {m.step}/{m.n_steps - 1} · t = {m.time:.3f} s · {FILTERS[m.filter]}"
        self._status(status + (f" · {m.message}" if m.message else ""))
        label = STRIP_METRICS[m.metric][1]
        peak = int(m.series().max())
        _set_title(
            self.query_one("#strip-box"),
            f"timeline · bars: {label} per step (max {peak}) · • a pair starts touching "
            f"(after {EVENT_WINDOW}+ steps apart) · ▲ this step",
        )
        self.query_one(StepStrip).show(m.series(), m.events, m.step)
        src = PairSource(m)
        self.query_one(RowTable).show(src)
        _set_title(self.query_one("#table-box"), src.title())
        self.query_one("#column-help", Static).update(src.column_help(), layout=False)
        row = m.current
        detail = self.query_one("#detail", TextView)
        _set_title(detail, "pair · " + (m.pair_name(row) if row is not None else "none"))
        detail.show(pair_text(m))
        self.query_one("#counters", TextView).show(step_text(m))

    # Actions ------------------------------------------------------------------------------
    def _apply(self, change: Callable[[CollisionModel], Any]) -> None:
        """The model changed and redrawn; an open 3D snapshot follows the step."""
        from rtgp_lab.tui.screens.collision_snapshot_screen import CollisionSnapshotScreen

        super()._apply(change)
        if self.model is not None and isinstance(self.screen, CollisionSnapshotScreen):
            self.screen.show_step(self.model.step, self._selected_pair())

    def action_event(self, direction: int) -> None:
        self._apply(lambda m: m.next_event(direction))

    def action_goto(self, end: int) -> None:
        self._apply(lambda m: m.goto(bool(end)))

    def action_cycle_filter(self) -> None:
        self._apply(lambda m: m.cycle_filter())

    def action_set_filter(self, name: str) -> None:
        self._apply(lambda m: m.set_filter(name))

    def action_cycle_metric(self) -> None:
        self._apply(lambda m: m.cycle_metric())

    def action_toggle_counters(self) -> None:
        self.screen.toggle_class("-counters")

    def action_studies(self) -> None:
        """The study screen (its keys are its own)."""
        from rtgp_lab.tui.screens.study_screen import StudyScreen

        if not isinstance(self.screen, StudyScreen):
            self.push_screen(StudyScreen())

    def key_rows(self) -> list[tuple[str, str, str]]:
        """Every binding of the app and its widgets, for the help screen."""
        from rtgp_lab.tui.screens.collision_snapshot_screen import CollisionSnapshotScreen

        rows = keymap_rows()
        rows += binding_rows(
            [
                ("everywhere", self.BINDINGS),
                ("pair table", [b for b in RowTable.BINDINGS if "choose" not in str(b)]),
                ("text panels", TextView.BINDINGS),
                ("3D snapshot", CollisionSnapshotScreen.BINDINGS),
            ]
        )
        rows += [
            ("everywhere", "Tab ⇧Tab", "move the focus between panels"),
            ("everywhere", "^p", "command palette: filters, timeline bars, jumps, snapshot"),
            ("mouse", "click", "select a pair; click the timeline to go to that step"),
            ("mouse", "wheel", "move in the table or scroll a text panel"),
        ]
        return rows

    def _selected_pair(self) -> tuple[int, int] | None:
        m = self.model
        row = None if m is None else m.current
        if m is None or row is None:
            return None
        return int(m.pairs.body_a[row]), int(m.pairs.body_b[row])

    def action_snapshot(self) -> None:
        from rtgp_lab.tui.screens.collision_snapshot_screen import CollisionSnapshotScreen

        m = self.model
        if m is None or isinstance(self.screen, CollisionSnapshotScreen):
            return
        trace = m.trace

        def picture(step: int, pair: tuple[int, int] | None, view: str) -> np.ndarray:
            from rtgp_lab.snapshot.collision import collision_picture

            return collision_picture(trace, step, pair, view, size=(960, 720)).image

        self.push_screen(CollisionSnapshotScreen(picture, m.title, m.step, self._selected_pair()))

    # Widget messages ----------------------------------------------------------------------
    def on_row_table_moved(self, message: RowTable.Moved) -> None:
        self._apply(lambda m: m.move_row(message.delta, message.to))

    def on_row_table_column_moved(self, message: RowTable.ColumnMoved) -> None:
        from rtgp_lab.tui.collision.pair_table import COLUMNS

        self._apply(lambda m: m.move_column(message.delta, len(COLUMNS)))

    # Command palette ----------------------------------------------------------------------
    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        yield from super().get_system_commands(screen)
        if self.model is None:
            return
        for name, what in FILTERS.items():
            yield SystemCommand(
                f"Filter: {what}",
                f"list {what} (/)",
                lambda name=name: self.action_set_filter(name),
            )
        yield SystemCommand("Timeline bars: next metric", "o", self.action_cycle_metric)
        yield SystemCommand("Step: first", "g", lambda: self.action_goto(0))
        yield SystemCommand("Step: last", "G", lambda: self.action_goto(1))
        yield SystemCommand("Step: next contact event", "]", lambda: self.action_event(1))
        yield SystemCommand("Step: previous contact event", "[", lambda: self.action_event(-1))
        yield SystemCommand("3D snapshot of the step", "s", self.action_snapshot)
        yield SystemCommand("Help: key bindings", "?", self.action_help)
