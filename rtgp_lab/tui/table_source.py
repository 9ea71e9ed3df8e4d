"""ViewSource: the current stage's table as the RowTable widget draws it (model → cells)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rtgp_lab.tui.model import DebuggerModel
from rtgp_lab.tui.views import Column, describe
from rtgp_lab.tui.widgets.row_table import ColumnLike


class ViewSource:
    """Adapts the model's current view for RowTable: columns, cells, cursor and marks."""

    def __init__(self, model: DebuggerModel):
        self.model = model
        self.view = model.view

    @property
    def fixed(self) -> Sequence[Column]:
        return self.view.fixed

    @property
    def columns(self) -> Sequence[Column]:
        return self.model.value_columns(self.view)

    @property
    def n_rows(self) -> int:
        shown = self.model.shown
        return self.model.n_rows(self.view) if shown is None else len(shown)

    @property
    def cursor(self) -> int:
        return self.model.shown_position()

    def _rows(self, positions: np.ndarray) -> np.ndarray:
        """Table rows of the positions drawn (the same, unless only matches are shown)."""
        shown = self.model.shown
        return positions if shown is None else shown[positions]

    @property
    def column(self) -> int:
        return self.model.columns[self.view.name]

    def cells(self, column: ColumnLike, rows: np.ndarray) -> list[str]:
        assert isinstance(column, Column)
        return self.model.formatter.cells(self.view, column, self._rows(rows))

    def marks(self, rows: np.ndarray) -> tuple[np.ndarray, int | None, int | None]:
        """(related mask, the step cursor's row, rows done) for the visible rows."""
        m = self.model
        shown = m.shown
        step = m.step_row(self.view)
        if shown is None:
            return m.related_mask(rows), step, m.rows_done(self.view)
        # Only matches shown: positions, not rows (and no dimming by the step cursor).
        at = None
        if step is not None:
            k = int(np.searchsorted(shown, step))
            at = k if k < len(shown) and int(shown[k]) == step else None
        return m.related_mask(shown[rows]), at, None

    def title(self) -> str:
        """``vertex shading · row 12/654 · 3 related``."""
        m = self.model
        n = self.n_rows
        empty = "no rows"
        if self.view.table == "texture_samples":
            empty = "no rows: the frame has no textured draws"
        parts = [m.stage.title, f"row {m.row}/{m.n_rows(self.view)}" if n else empty]
        if m.shown is not None and m.search is not None:
            parts.append(f"only the {n} where {m.search.text}")
        parts.append(f"cols {m.preset.name}")
        if m.selection is not None:
            parts.append(
                f"{m.related.count(self.view.name)} related to {m.selection.label(m.data.width)}"
            )
        return " · ".join(parts)

    def column_help(self) -> str:
        cols = (*self.view.fixed, *self.columns)
        return describe(self.view, cols[min(self.column, len(cols) - 1)])
