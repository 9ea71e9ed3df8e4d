"""Repaint only the lines that changed (for the Line-API widgets).

Textual re-renders a whole widget on ``refresh()``, and its per-line work (styles, colour
filters) grows with the segments of a line: a half-block picture line has dozens. A step
usually changes a few lines of the framebuffer and of the table, so these widgets build their
lines eagerly, compare them with the last ones and refresh just the changed line regions.
"""

from __future__ import annotations

from textual.geometry import Region
from textual.strip import Strip
from textual.widget import Widget


def refresh_changed(widget: Widget, old: list[Strip], new: list[Strip]) -> None:
    """Mark the lines of ``widget`` where ``new`` differs from ``old`` for repaint."""
    n = max(len(old), len(new))
    changed = [
        y
        for y in range(n)
        if y >= len(old) or y >= len(new) or (old[y] is not new[y] and old[y] != new[y])
    ]
    if not changed:
        return
    if len(changed) == n:
        widget.refresh()
        return
    width = widget.size.width
    widget.refresh(*(Region(0, y, width, 1) for y in changed))
