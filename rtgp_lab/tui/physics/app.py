"""PhysicsApp: step through a recorded physics world, body by body and joint by joint.

    ┌ title bar: the world, frame i/N, t, the method, the solver ─────────────────────────┐
    │ timeline: a bar per frame (energy, |Σ m v| or the worst joint error), • energy rose │
    │ bodies: one line per body         │ the selected body's step as formulas, numbers   │
    │                                   │ the selected joint's solver iterations          │
    └ footer: main keys ──────────────────────────────────────────────────────────────────┘

The sibling of the collision screen (``tui.collision``; both are ``tui.step_app.StepApp``s, as
the simplification screen is): the world is stepped (or a trace loaded) in a worker thread;
keys become PhysicsModel calls, then every panel redraws.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import ClassVar

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Grid, Vertical
from textual.widgets import Footer, Static

from rtgp_lab.physics.record import PhysicsTrace
from rtgp_lab.tui.app import _set_title
from rtgp_lab.tui.keymap import key
from rtgp_lab.tui.physics.model import METRICS, PhysicsModel
from rtgp_lab.tui.step_app import STEP_CSS, StepApp, step_keys
from rtgp_lab.tui.widgets.loading_panel import LoadingPanel, load_then_install
from rtgp_lab.tui.widgets.step_strip import StepStrip
from rtgp_lab.tui.widgets.text_view import TextView

#: load(progress) -> the trace to show; progress(message, done, total).
Loader = Callable[[Callable[[str, int, int], None]], PhysicsTrace]

#: The CSS of this screen beside the step screens' (``STEP_CSS``).
CSS = """
#strip-box { display: none; }
#body { height: 1fr; display: none; grid-size: 2 2; grid-columns: 1fr 1fr; grid-rows: 3fr 2fr; }
#bodies { row-span: 2; }
"""

INTRO = (
    "rtgp physics: a recorded physics world, frame by frame. The timeline has a bar per "
    "frame (o cycles energy, momentum and the worst joint error); • marks a frame where the "
    "total energy rose. b / B select the next / previous body: its panel shows the forces of "
    "every term, the method's stages (RK4's k1..k4) and the update as formulas with its "
    "numbers. j / J select a joint: its panel shows every solver iteration's residual "
    "|J u + b|, the position error it would leave, the impulse and the accumulated impulse. "
    "s makes a 3D picture of the frame (pyvista): bodies, joints, springs, the selected "
    "body's force and the contacts."
)


class PhysicsApp(StepApp[PhysicsModel]):
    """The physics screen; give it a model, or a loader and a name to show while loading."""

    TITLE = "rtgp physics"
    CSS = STEP_CSS + CSS
    INTRO = INTRO
    BINDINGS: ClassVar[list[BindingType]] = [
        *step_keys("the next frame", "the previous frame", "the first frame", "the last frame"),
        Binding("b", "body(1)", "body", tooltip="the next body"),
        Binding("B", "body(-1)", "body ◀", show=False, tooltip="the previous body"),
        Binding("j", "joint(1)", "joint", tooltip="the next joint"),
        Binding("J", "joint(-1)", "joint ◀", show=False, tooltip="the previous joint"),
        key("o", "metric", "the timeline's bars: " + " / ".join(METRICS)),
        key("s", "snapshot", "3D snapshot of the frame: bodies, joints, springs, the selected "
            "body's force, contacts (pyvista)"),
    ]  # fmt: skip

    def __init__(self, model: PhysicsModel | None = None, loader: Loader | None = None,
                 name: str = "world") -> None:  # fmt: skip
        super().__init__(model)
        if model is None and loader is None:
            raise ValueError("PhysicsApp needs a model or a loader")
        self.loader = loader
        self.source_name = name if model is None else model.title
        self.load_error: str | None = None

    def compose(self) -> ComposeResult:
        yield Static("rtgp physics", id="titlebar")
        yield LoadingPanel(id="loading")
        with Vertical(id="strip-box", classes="panel"):
            yield StepStrip(id="strip")
            yield Static("", id="totals")
        with Grid(id="body"):
            yield TextView(id="bodies", classes="panel")
            yield TextView(id="detail", classes="panel")
            yield TextView(id="joint", classes="panel")
        yield Footer()

    def on_mount(self) -> None:
        if self.model is not None:
            self.install(self.model)
        else:
            self._status(f"loading {self.source_name}")
            self.call_after_refresh(self.load_world)

    @work(thread=True, exclusive=True, group="load")
    def load_world(self) -> None:
        from rtgp_lab.trace.store import TraceError

        loader = self.loader
        assert loader is not None
        name = self.source_name
        load_then_install(self, name, lambda progress: PhysicsModel(loader(progress), name),
                          self.install, (TraceError, ValueError, KeyError, OSError))  # fmt: skip

    def install(self, model: PhysicsModel) -> None:
        self.model = model
        self.title = f"rtgp physics · {model.title}"
        self.query_one(LoadingPanel).display = False
        self.query_one("#strip-box").display = True
        self.query_one("#body").display = True
        self.query_one("#bodies").focus()
        self.refresh_views()

    def refresh_views(self) -> None:
        m = self.model
        if m is None:
            return
        self._status(m.status())
        title = f"timeline · bars: {METRICS[m.metric]} · • energy rose · ▲ this frame"
        _set_title(self.query_one("#strip-box"), title)
        self.query_one(StepStrip).show(m.series(), m.events, m.step)
        self.query_one("#totals", Static).update(m.step_text(), layout=False)
        bodies = self.query_one("#bodies", TextView)
        _set_title(bodies, f"bodies ({len(m.names)})")
        bodies.show(m.body_table())
        detail = self.query_one("#detail", TextView)
        _set_title(detail, f"body · {m.names[m.body]} · the step as formulas")
        detail.show(m.body_text())
        joint = self.query_one("#joint", TextView)
        name = m.joint_names[m.joint] if m.joint_names else "none"
        _set_title(joint, f"joint · {name} · solver iterations")
        joint.show(m.joint_text())

    def action_goto(self, end: int) -> None:
        self._apply(lambda m: m.step_to(m.n_steps - 1 if end else 0))

    def action_body(self, delta: int) -> None:
        self._apply(lambda m: m.body_by(delta))

    def action_joint(self, delta: int) -> None:
        self._apply(lambda m: m.joint_by(delta))

    def action_metric(self) -> None:
        self._apply(lambda m: m.cycle_metric())

    def action_snapshot(self) -> None:
        """The frame in 3D (``snapshot.physics``), made in a worker; ``w`` writes a PNG."""
        from rtgp_lab.tui.screens.snapshot_screen import SnapshotScreen

        m = self.model
        if m is None or isinstance(self.screen, SnapshotScreen):
            return
        trace, step, body = m.trace, m.step, m.body

        def picture(view: str):
            from rtgp_lab.snapshot.physics import physics_picture

            return physics_picture(trace, step, body, size=(960, 720))

        self.push_screen(SnapshotScreen(picture, f"{m.title}-frame{step}", "world"))
