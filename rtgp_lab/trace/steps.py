"""Tables recorded step by step: the storage the collision and physics traces share.

A world records one batch of rows per table per step (``record``); reading a table
concatenates its batches once (``table``), and the rows of one step are a contiguous run
found by the ``step`` column (``rows``, ``step_table``). A subclass names its tables and
their columns (``TABLES``: column -> (dtype, ...)) and what kind of trace it is (``KIND``,
for messages); saving and loading stay with it (trace/store.py does the file).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np


class StepTables:
    """Per-step batches of named tables, and the trace's metadata."""

    #: table -> column -> (dtype, ...): the schema of the subclass's trace.
    TABLES: ClassVar[Mapping[str, Mapping[str, tuple[str, ...]]]] = {}
    #: What the trace is, for messages ("collision", "physics").
    KIND: ClassVar[str] = "step"

    def __init__(self, meta: dict[str, Any]) -> None:
        self.meta: dict[str, Any] = dict(meta)
        self._batches: dict[str, list[dict[str, np.ndarray]]] = {t: [] for t in self.TABLES}
        self._cache: dict[str, dict[str, np.ndarray]] = {}
        self._starts: dict[str, np.ndarray] = {}

    def record(self, table: str, batch: dict[str, np.ndarray]) -> None:
        """Append a copy of one batch (equal-length columns named as in TABLES[table]).

        Copies: a batch's columns may be views of state the world changes in place later.
        """
        expected = set(self.TABLES[table])
        if set(batch) != expected:
            raise ValueError(
                f"{type(self).__name__}.record({table!r}): columns "
                f"{sorted(set(batch) ^ expected)} missing or unknown"
            )
        self._batches[table].append(
            {c: np.array(v, dtype=self.TABLES[table][c][0]) for c, v in batch.items()}
        )
        self._cache.pop(table, None)
        self._starts.pop(table, None)

    def _set_table(self, name: str, columns: dict[str, np.ndarray]) -> None:
        """Put a whole table in place (a loaded file's)."""
        self._batches[name] = [columns]
        self._cache.pop(name, None)
        self._starts.pop(name, None)

    def table(self, name: str) -> dict[str, np.ndarray]:
        """All rows of one table, concatenated over the steps."""
        if name not in self.TABLES:
            raise KeyError(
                f"no {self.KIND} trace table {name!r}; tables are {', '.join(self.TABLES)}"
            )
        if name not in self._cache:
            parts = self._batches[name]
            columns = self.TABLES[name]
            self._cache[name] = (
                {c: np.concatenate([p[c] for p in parts]) for c in columns}
                if parts
                else {c: np.zeros(0, dtype=spec[0]) for c, spec in columns.items()}
            )
        return self._cache[name]

    @property
    def tables(self) -> dict[str, dict[str, np.ndarray]]:
        """Every table by name."""
        return {name: self.table(name) for name in self.TABLES}

    @property
    def n_steps(self) -> int:
        """Steps recorded (rows of the ``steps`` table)."""
        return len(self.table("steps")["step"])

    def rows(self, name: str, step: int) -> slice:
        """The rows of table ``name`` that belong to ``step`` (a contiguous run)."""
        starts = self._starts.get(name)
        if starts is None:
            steps = self.table(name)["step"]
            starts = np.searchsorted(steps, np.arange(self.n_steps + 1), side="left")
            self._starts[name] = starts
        if not 0 <= step < self.n_steps:
            raise IndexError(f"step {step}: the trace has steps 0..{self.n_steps - 1}")
        return slice(int(starts[step]), int(starts[step + 1]))

    def step_table(self, name: str, step: int) -> dict[str, np.ndarray]:
        """The rows of table ``name`` for one step (views, not copies)."""
        rows = self.rows(name, step)
        return {c: v[rows] for c, v in self.table(name).items()}
