"""TextureScreen: the selected texture sample's mip chain and its footprint on a level.

    ┌ caption: the sample, its fragment and draw, the level shown ───────────────────────┐
    │ mip chain (every level,  │ the level around the footprint:   │ the sample's numbers │
    │ sizes, memory, Σ vs L0)  │ parallelogram, taps, probes, EWA  │ (formula panel text) │
    └ footer: keys ──────────────────────────────────────────────────────────────────────┘

Below 120 columns the numbers go under the chain and the level. ← → (or [ ]) change the
level shown, ``r`` goes back to the level the sample read, ``z`` toggles between the level
zoomed around the footprint and the whole level, n / N move to the next / previous
textured fragment (the debugger's selection follows), escape goes back, q quits. The state is
a ``texture_view.TextureView``; this screen turns keys into its calls and redraws.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Grid
from textual.screen import Screen
from textual.widgets import Footer, Static

from rtgp_lab.tui.texture_view import TextureView
from rtgp_lab.tui.widgets.level_view import LevelView
from rtgp_lab.tui.widgets.mip_chain import MipChain
from rtgp_lab.tui.widgets.text_view import TextView

if TYPE_CHECKING:
    from rtgp_lab.tui.model import DebuggerModel

LEGEND = (
    "[#28e6fa]▬[/] footprint (the pixel in texel space)  [#ff3cc8]▬[/] taps read  "
    "[#ffff3c]●[/] uv  [#3cff5a]●[/] probes  [#ffa028]▬[/] EWA ellipse  "
    "dimmed: outside the level (wrapped)"
)


class TextureScreen(Screen[None]):
    """The texture view of one texture sample; the model's selection follows it."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "dismiss", "back", tooltip="back to the debugger"),
        Binding("q", "app.quit", "quit", tooltip="quit"),
        Binding("right,l,right_square_bracket", "level(1)", "level ▶",
                tooltip="show the next (smaller) mip level"),
        Binding("left,h,left_square_bracket", "level(-1)", "◀ level",
                tooltip="show the previous (larger) mip level"),
        Binding("r", "reset_level", "read level", tooltip="show the level the sample read"),
        Binding("z", "zoom", "zoom / whole",
                tooltip="the level zoomed around the footprint, or the whole level"),
        Binding("n", "sample(1)", "next frag", tooltip="the next textured fragment"),
        Binding("N", "sample(-1)", "prev frag", tooltip="the previous textured fragment"),
    ]  # fmt: skip

    DEFAULT_CSS = """
    TextureScreen #tex-caption { height: 1; background: $panel; padding: 0 1; }
    TextureScreen #tex-legend { height: 1; color: $text-muted; padding: 0 1; }
    TextureScreen #tex-body { height: 1fr; }
    TextureScreen .panel { border-top: solid $panel-lighten-2; border-title-color: $text; }
    TextureScreen.-wide #tex-body { grid-size: 3 1; grid-columns: 44 1fr 64; }
    TextureScreen.-narrow #tex-body { grid-size: 2 2; grid-columns: 34 1fr; grid-rows: 1fr 7; }
    TextureScreen.-narrow #tex-numbers { column-span: 2; }
    """

    def __init__(self, model: DebuggerModel, row: int) -> None:
        super().__init__()
        self.model = model
        self.view = TextureView(model.data, row)

    def compose(self) -> ComposeResult:
        yield Static("", id="tex-caption")
        with Grid(id="tex-body"):
            yield MipChain(id="tex-chain", classes="panel")
            yield LevelView(id="tex-level", classes="panel")
            yield TextView(id="tex-numbers", classes="panel")
        yield Static(LEGEND, id="tex-legend")
        yield Footer()

    def on_mount(self) -> None:
        self.query_one("#tex-chain").border_title = "mip chain"
        self.query_one("#tex-numbers").border_title = "the sample's numbers"
        self.query_one(TextView).focus()
        self.redraw()

    def redraw(self) -> None:
        """Follow the view in the model's selection and redraw every panel."""
        from rtgp_lab.tui.formulas import explain

        v, m = self.view, self.model
        m.select_sample(v.row)
        level = self.query_one(LevelView)
        cols, rows2 = level.size.width, 2 * level.size.height
        fp = v.footprint()
        read = v.levels_read()
        mode = "zoomed" if v.zoomed(cols, rows2) else "whole"
        what = f"read {read[v.level]}" if v.level in read else "not read"
        level.border_title = f"level {v.level} {fp.size[0]}×{fp.size[1]} · {what} · {mode}"
        level.show(v)
        self.query_one(MipChain).show(v)
        self.query_one(TextView).show(explain(m))
        name = m.data.draw_name(v.draw)
        self.query_one("#tex-caption", Static).update(
            f"texture · sample {v.row} of {v.n_samples} · fragment {v.frag} · draw {v.draw} "
            f"{name} · {v.texture.name} · level {v.level} of 0..{v.texture.n_levels - 1}"
        )

    def on_resize(self) -> None:
        self.call_after_refresh(self.redraw)

    def action_level(self, delta: int) -> None:
        self.view.step_level(delta)
        self.redraw()

    def action_reset_level(self) -> None:
        self.view.reset_level()
        self.redraw()

    def action_zoom(self) -> None:
        level = self.query_one(LevelView)
        self.view.toggle_zoom(level.size.width, 2 * level.size.height)
        self.redraw()

    def action_sample(self, delta: int) -> None:
        self.view.step_sample(delta)
        self.redraw()
