"""Where the debugger's panels go at a terminal size: the table first, the rest around it.

    ┌ title ───────────────────────────────────────────────────────────────────┐
    │ stage list │ stage table (fixed id columns │ the preset's key columns …)  │  top
    │ framebuffer │ formula panel                       │ pixel inspector       │  bottom
    └ footer ──────────────────────────────────────────────────────────────────┘

The rules, in the order they give up room:

- the table always gets at least ``TABLE_MIN`` cells, the widest stage's fixed and key
  columns (``views.key_width``), so every stage's key columns are on screen at every width
  from 80 columns;
- the stage list sits beside the table when both fit (``NAV_W`` more), otherwise it folds
  into a one-line strip above it;
- the framebuffer's width follows the bottom panel's height (the frame's aspect ratio), not
  the terminal's width, so it does not jump at any width;
- the pixel inspector gets its own panel at the right of the bottom row when the formula
  keeps ``FORMULA_MIN`` cells beside it; otherwise ``i`` swaps it with the formula.

``plan(width, height, aspect)`` is a pure function of the size, so tests check every width.
"""

from __future__ import annotations

from dataclasses import dataclass

from rtgp_lab.tui.views import VIEWS, key_width

#: The widest stage's fixed and key columns (the table's minimum width).
TABLE_MIN: int = max(key_width(v) for v in VIEWS.values())
NAV_W = 27  # the stage list beside the table: "▶ triangle traversal 10.8k"
NAV_LINES = 15  # its lines (groups and stages) and its border
INSPECTOR_W = 40
FORMULA_MIN = 60
FB_MIN = 20


@dataclass(frozen=True)
class Plan:
    """Sizes in terminal cells; ``inspector`` is False when it shares the formula's place."""

    strip: bool  # the stage list folded into one line above the table
    nav_w: int
    table_w: int
    bottom_h: int
    fb_w: int
    formula_w: int
    inspector: bool


def plan(width: int, height: int, aspect: float = 4 / 3) -> Plan:
    """The panels' sizes for a ``width`` x ``height`` terminal and a frame ``aspect`` (w / h).

    ``height`` counts the title bar and the footer (one line each).
    """
    body = max(height - 2, 4)
    bottom = min(max(round(height * 0.45), 11), 24, body - 3)
    top = body - bottom
    strip = width - NAV_W < TABLE_MIN or top < NAV_LINES
    nav_w = width if strip else NAV_W
    table_w = width if strip else width - NAV_W
    # The frame's rows: the bottom panel less its border, the status and the legend line.
    rows = max(bottom - 3, 1)
    fb_w = round(2 * rows * aspect)
    fb_w = min(max(fb_w, FB_MIN), max(width * 2 // 5, FB_MIN))
    inspector = width - fb_w - INSPECTOR_W >= FORMULA_MIN
    formula_w = width - fb_w - (INSPECTOR_W if inspector else 0)
    return Plan(strip, nav_w, table_w, bottom, fb_w, formula_w, inspector)
