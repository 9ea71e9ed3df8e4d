"""The debugger's entries in Textual's command palette (ctrl+p): every stage, overlay and
step unit by name, stepping to the start or end, following, the texture view, 3D snapshots
and help."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Protocol

from textual.app import SystemCommand

from rtgp_lab.tui.overlays import GBUFFER_OVERLAYS, OVERLAYS
from rtgp_lab.tui.stages import STAGES
from rtgp_lab.tui.timeline import UNITS


class DebuggerActions(Protocol):
    """The actions of the debugger (``tui/app.py``'s DebuggerApp) that the commands call."""

    def action_show_stage(self, key: str) -> None: ...
    def action_set_overlay(self, mode: str) -> None: ...
    def action_set_unit(self, unit: str) -> None: ...
    def action_goto(self, end: int) -> None: ...
    def action_follow(self, direction: int) -> None: ...
    def action_texture(self) -> None: ...
    def action_snapshot(self, view: str) -> None: ...
    def action_help(self) -> None: ...


def debugger_commands(app: DebuggerActions, deferred: bool = False) -> Iterator[SystemCommand]:
    """The commands, each calling one of ``app``'s actions (``deferred``: the frame's
    G-buffer overlays too)."""
    for s in STAGES:
        yield SystemCommand(
            f"Stage: {s.title}",
            f"show the {s.title} table ({s.group})",
            lambda key=s.key: app.action_show_stage(key),
        )
    for mode in OVERLAYS + (GBUFFER_OVERLAYS if deferred else ()):
        yield SystemCommand(
            f"Overlay: {mode}",
            f"framebuffer view shows {mode}",
            lambda mode=mode: app.action_set_overlay(mode),
        )
    for unit in UNITS:
        yield SystemCommand(
            f"Step unit: {unit}",
            f"n / N step one {unit}",
            lambda unit=unit: app.action_set_unit(unit),
        )
    yield SystemCommand("Step to the start", "nothing done yet", lambda: app.action_goto(0))
    yield SystemCommand("Step to the end", "the finished frame", lambda: app.action_goto(1))
    yield SystemCommand(
        "Follow products", "next stage with related rows (f)", lambda: app.action_follow(1)
    )
    yield SystemCommand(
        "Follow sources", "previous stage with related rows (b)", lambda: app.action_follow(-1)
    )
    yield SystemCommand(
        "Texture view",
        "mip chain and the selected sample's footprint (t)",
        app.action_texture,
    )
    yield SystemCommand(
        "3D snapshot: world space",
        "meshes, frustum and selection (s)",
        lambda: app.action_snapshot("world"),
    )
    yield SystemCommand(
        "3D snapshot: NDC",
        "canonical view volume and clipping (S)",
        lambda: app.action_snapshot("ndc"),
    )
    yield SystemCommand("Help: key bindings", "every key (?)", app.action_help)
