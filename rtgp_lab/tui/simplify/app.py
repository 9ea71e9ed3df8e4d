"""SimplifyApp: step through a recorded simplification, collapse by collapse.

    ┌ title bar: the mesh, collapse k/N, faces at k ──────────────────────────────────────┐
    │ timeline: a bar per step (the collapse's quadric cost), • a boundary collapse       │
    │ collapses: one line per collapse    │ collapse k: edge, cost, new position, faces    │
    │ around k                            │ removed; the next collapse                     │
    │                                     │ the mesh at k: faces, vertices                 │
    └ footer: main keys ──────────────────────────────────────────────────────────────────┘

The sibling of the physics screen (``tui.physics``; both are ``tui.step_app.StepApp``s): keys
become SimplifyModel calls, then every panel redraws; the mesh at step k is the input with the
first k collapses applied.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import BindingType
from textual.containers import Grid, Vertical
from textual.widgets import Footer, Static

from rtgp_lab.tui.app import _set_title
from rtgp_lab.tui.keymap import key
from rtgp_lab.tui.simplify.model import SimplifyModel
from rtgp_lab.tui.step_app import STEP_CSS, StepApp, step_keys
from rtgp_lab.tui.widgets.step_strip import StepStrip
from rtgp_lab.tui.widgets.text_view import TextView

#: The CSS of this screen beside the step screens' (``STEP_CSS``).
CSS = """
#body { height: 1fr; grid-size: 2 2; grid-columns: 1fr 1fr; grid-rows: 3fr 1fr; }
#collapses { row-span: 2; }
"""

INTRO = (
    "rtgp simplify: a quadric-error simplification, collapse by collapse. Step k is the "
    "input mesh with the record's first k collapses applied: n applies collapse k + 1, N "
    "undoes collapse k, g / G go to the input / the result. The timeline has a bar per step "
    "(the collapse's cost v̄ᵀ (Q_a + Q_b) v̄); • marks a collapse on the boundary (one face "
    "removed). s makes a 3D picture of the mesh at step k (pyvista), the new vertex in yellow."
)


class SimplifyApp(StepApp[SimplifyModel]):
    """The simplification screen on a SimplifyModel."""

    TITLE = "rtgp simplify"
    CSS = STEP_CSS + CSS
    INTRO = INTRO
    BINDINGS: ClassVar[list[BindingType]] = [
        *step_keys("the next collapse", "undo the collapse", "the input mesh", "the result"),
        key("s", "snapshot", "3D snapshot of the mesh at this step (pyvista)"),
    ]

    def __init__(self, model: SimplifyModel) -> None:
        super().__init__(model)
        self.model: SimplifyModel = model

    def compose(self) -> ComposeResult:
        yield Static("rtgp simplify", id="titlebar")
        with Vertical(id="strip-box", classes="panel"):
            yield StepStrip(id="strip")
            yield Static("", id="totals")
        with Grid(id="body"):
            yield TextView(id="collapses", classes="panel")
            yield TextView(id="collapse", classes="panel")
            yield TextView(id="stats", classes="panel")
        yield Footer()

    def on_mount(self) -> None:
        self.title = f"rtgp simplify · {self.model.title}"
        self.query_one("#collapses").focus()
        self.refresh_views()

    def refresh_views(self) -> None:
        m = self.model
        self._status(m.status())
        costs = np.array([0.0] + [c.cost for c in m.record.collapses])
        rim = [k + 1 for k, c in enumerate(m.record.collapses) if len(c.faces_removed) == 1]
        _set_title(self.query_one("#strip-box"), "timeline · bars: cost · • boundary · ▲ here")
        self.query_one(StepStrip).show(costs, np.array(rim, dtype=np.int64), m.step)
        self.query_one("#totals", Static).update(m.stats_text(), layout=False)
        table = self.query_one("#collapses", TextView)
        _set_title(table, f"collapses ({m.n_collapses})")
        table.show(m.collapse_table())
        detail = self.query_one("#collapse", TextView)
        _set_title(detail, f"collapse {m.step} · edge, cost, new position, faces removed")
        detail.show(m.collapse_text())
        stats = self.query_one("#stats", TextView)
        _set_title(stats, f"the mesh at step {m.step}")
        stats.show(Text(m.stats_text().replace(" · ", "\n")))

    def action_goto(self, end: int) -> None:
        self._apply(lambda m: m.step_to(m.n_collapses if end else 0))

    def action_snapshot(self) -> None:
        """The mesh at the step in 3D (``snapshot.mesh``), made in a worker."""
        from rtgp_lab.tui.screens.snapshot_screen import SnapshotScreen

        m = self.model
        if isinstance(self.screen, SnapshotScreen):
            return
        vertices, faces = m.mesh()
        point = m.record.collapses[m.step - 1].position if m.step else None

        def picture(view: str):
            from rtgp_lab.snapshot.mesh import mesh_picture

            return mesh_picture(vertices, faces, point, size=(960, 720))

        self.push_screen(SnapshotScreen(picture, f"{m.title}-collapse{m.step}", "world"))
