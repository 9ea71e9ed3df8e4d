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
        return self.model.n_rows(self.view)

    @property
    def cursor(self) -> int:
        return self.model.rows[self.view.name]

    @property
    def column(self) -> int:
        return self.model.columns[self.view.name]

    def cells(self, column: ColumnLike, rows: np.ndarray) -> list[str]:
        assert isinstance(column, Column)
        return self.model.formatter.cells(self.view, column, rows)

    def marks(self, rows: np.ndarray) -> tuple[np.ndarray, int | None, int | None]:
        """(related mask, the step cursor's row, rows done) for the visible rows."""
        return (
            self.model.related_mask(rows),
            self.model.step_row(self.view),
            self.model.rows_done(self.view),
        )

    def title(self) -> str:
        """``vertex shading · row 12/654 · 3 related``."""
        m = self.model
        n = self.n_rows
        empty = "no rows"
        if self.view.table == "texture_samples":
            empty = "no rows: the frame has no textured draws"
        parts = [m.stage.title, f"row {self.cursor}/{n}" if n else empty, f"cols {m.preset.name}"]
        if m.selection is not None:
            parts.append(
                f"{m.related.count(self.view.name)} related to {m.selection.label(m.data.width)}"
            )
        return " · ".join(parts)

    def column_help(self) -> str:
        cols = (*self.view.fixed, *self.columns)
        return describe(self.view, cols[min(self.column, len(cols) - 1)])
